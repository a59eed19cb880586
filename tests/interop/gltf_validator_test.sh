#!/usr/bin/env bash
# Every glTF the CLI writes passes the Khronos glTF-Validator with 0 errors
# and 0 warnings. The validator comes from the npm registry into the build
# tree; without node/npm the test is skipped with a message (ctest code 77).
# Usage: gltf_validator_test.sh FACETRANSFER REPO_DIR WORK_DIR
set -u
ft=$1; repo=$2; work=$3
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "SKIP: node/npm not installed: glTF-Validator test skipped"; exit 77
fi
mkdir -p "$work"
if [ ! -d "$work/node_modules/gltf-validator" ]; then
  (cd "$work" && npm install --silent --no-audit --no-fund gltf-validator@2.0.0-dev.3.10 >/dev/null 2>&1) ||
    { echo "SKIP: could not install gltf-validator from the npm registry"; exit 77; }
fi
demo=$repo/data/demo
out=$work/out; rm -rf "$out"; mkdir -p "$out"
B=(--base "$demo/base/neutral.obj" --base-shapes "$demo/base/shapes" --base-landmarks "$demo/base/landmarks.json")
T=(--target "$demo/target/neutral.obj" --target-landmarks "$demo/target/landmarks.json")
"$ft" -q transfer "${B[@]}" "${T[@]}" --out-dir "$out/poses" --glb "$out/poses.glb" || exit 1
"$ft" -q transfer "${B[@]}" "${T[@]}" --poses jawOpen --out-dir "$out/one" --glb "$out/poses.gltf" || exit 1
"$ft" -q sequence "${B[@]}" "${T[@]}" --timeline "$repo/data/demo-timeline.json" --glb "$out/anim.glb" || exit 1
# Morph targets with NORMAL deltas, from poses and from a Live Link take.
"$ft" -q transfer "${B[@]}" "${T[@]}" --gltf-normals --glb "$out/normals.glb" || exit 1
"$ft" -q sequence "${B[@]}" "${T[@]}" --livelink "$repo/tests/data/livelink_take.csv" --gltf-normals \
  --glb "$out/livelink.gltf" || exit 1
# Targets whose mesh sits under a node transform (TRS; a mirroring matrix):
# the export writes that node back with local data and, for the mirror,
# reversed triangles. The target glb is our own neutral-only export, placed.
"$ft" -q transfer "${B[@]}" "${T[@]}" --poses jawOpen --glb "$out/target.glb" || exit 1
place() { NODE_PATH="$work/node_modules" node "$here/place_glb.js" "$out/target.glb" "$out/$1" "$2" || exit 1; }
place target_trs.glb '{"translation": [0.1, -0.2, 1.5], "rotation": [0, 0.38268343, 0, 0.92387953], "scale": [2, 2, 0.5]}'
place target_mirror.glb '{"matrix": [-0.01, 0, 0, 0, 0, 0.01, 0, 0, 0, 0, 0.01, 0, 0, 1.6, 0, 1]}'
TL=(--target-landmarks "$demo/target/landmarks.json")
"$ft" -q transfer "${B[@]}" --target "$out/target_trs.glb" "${TL[@]}" --gltf-normals --glb "$out/placed_trs.glb" || exit 1
"$ft" -q sequence "${B[@]}" --target "$out/target_mirror.glb" "${TL[@]}" --livelink "$repo/tests/data/livelink_take.csv" \
  --glb "$out/placed_mirror.gltf" || exit 1
for f in placed_trs.glb placed_mirror.gltf; do
  grep -aq '"matrix"\|"translation"' "$out/$f" || { echo "FAIL $f: no node transform written"; exit 1; }
done
files=("$out/poses.glb" "$out/poses.gltf" "$out/anim.glb" "$out/normals.glb" "$out/livelink.gltf"
       "$out/placed_trs.glb" "$out/placed_mirror.gltf")
NODE_PATH="$work/node_modules" node "$here/validate_gltf.js" "${files[@]}"
rc=$?
[ $rc = 0 ] && echo "${#files[@]} passed, 0 failed" || echo "some of ${#files[@]} failed"
exit $rc
