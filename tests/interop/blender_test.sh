#!/usr/bin/env bash
# Our exports opened by Blender, headless: the glb, the OBJ frames and the
# point caches (see the blender_*.py scripts). Skipped (ctest code 77) when
# Blender is not installed. Usage: blender_test.sh FACETRANSFER REPO_DIR WORK_DIR CHECK
# where CHECK is gltf, obj_seq or point_cache.
set -u
ft=$1; repo=$2; work=$3; what=$4
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v blender >/dev/null; then
  echo "SKIP: blender not installed (apt-get install blender python3-numpy): Blender import test skipped"; exit 77
fi
demo=$repo/data/demo
out=$work/blender-$what; rm -rf "$out"; mkdir -p "$out"
B=(--base "$demo/base/neutral.obj" --base-shapes "$demo/base/shapes" --base-landmarks "$demo/base/landmarks.json")
T=(--target "$demo/target/neutral.obj" --target-landmarks "$demo/target/landmarks.json")
bl() { blender -b --factory-startup --python-exit-code 1 --python "$here/blender_$what.py" -- "$@" 2>&1 |
         grep -E '^(ok|FAIL|[0-9]+ passed|Error|Traceback|  )'; return "${PIPESTATUS[0]}"; }
case $what in
  gltf)
    "$ft" -q transfer "${B[@]}" "${T[@]}" --out-dir "$out/poses" --glb "$out/poses.glb" || exit 1
    "$ft" -q sequence "${B[@]}" "${T[@]}" --timeline "$repo/data/demo-timeline.json" --glb "$out/anim.glb" || exit 1
    bl "$out/poses.glb" "$demo/target/neutral.obj" "$out/poses" "$out/anim.glb" ;;
  obj_seq)
    "$ft" -q sequence "${B[@]}" "${T[@]}" --livelink "$repo/tests/data/livelink_take.csv" --obj-seq "$out/seq" || exit 1
    bl "$out/seq/frame_0001.obj" "$out/seq/frame_0006.obj" ;;
  point_cache)
    "$ft" -q sequence "${B[@]}" "${T[@]}" --livelink "$repo/tests/data/livelink_take.csv" --start-frame 1 \
      --obj-seq "$out/seq" --pc2 "$out/take.pc2" --mdd "$out/take.mdd" || exit 1
    bl "$demo/target/neutral.obj" "$out/seq" 1 "$out/take.pc2" "$out/take.mdd" ;;
  *) echo "unknown check $what"; exit 2 ;;
esac
