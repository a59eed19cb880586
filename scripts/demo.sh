#!/usr/bin/env bash
# The main job on the project's own demo data: installs what is missing,
# builds, then opens the desktop app on the demo project, or, with no display,
# runs the command-line demo (transfer, sequence, scores).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
demo=data/demo
out=build/demo-output
if [ -n "${DISPLAY:-}" ] && [ -x build/bin/FaceTransfer ] && [ -f data/demo.ftproj ]; then
  exec build/bin/FaceTransfer data/demo.ftproj
fi
echo "== No display: running the command-line demo (outputs in $out) =="
ft=build/bin/facetransfer
B=(--base "$demo/base/neutral.obj" --base-shapes "$demo/base/shapes" --base-landmarks "$demo/base/landmarks.json")
T=(--target "$demo/target/neutral.obj" --target-landmarks "$demo/target/landmarks.json")
mkdir -p "$out"
"$ft" info "$demo/target/neutral.obj"
"$ft" transfer "${B[@]}" "${T[@]}" --out-dir "$out/poses" --glb "$out/poses.glb"
"$ft" sequence "${B[@]}" "${T[@]}" --timeline data/demo-timeline.json --obj-seq "$out/sequence" --glb "$out/animation.glb"
"$ft" info "$out/animation.glb"
echo "== Accuracy against the demo's ground truth =="
"$ft" eval --case "$demo/target" --pred "$out/poses"
