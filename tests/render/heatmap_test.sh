#!/usr/bin/env bash
# eval --heatmap on the demo target (rotated, in mm): files, size, content,
# and pixel properties that a wrong colour scale, a camera from behind or
# upside down, or a missing mask would break. Runs under xvfb-run (ctest);
# the no-display case unsets DISPLAY itself.
# Usage: heatmap_test.sh FACETRANSFER FT_PNG_STATS REPO_DIR
set -u
ft=$1
stats=$2
repo=$3
demo=$repo/data/demo
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; passes=0
ok() { echo "ok   $1"; passes=$((passes+1)); }
bad() { echo "FAIL $1"; fails=$((fails+1)); }
expect() { if eval "$2"; then ok "$1"; else bad "$1 ($2)"; fi; }  # expect NAME TEST-EXPRESSION
# The renderer's layout (app/render/heatmap.h): the face viewport is the left
# 80 % below the top 12 %; everything there is the face, not the colour bar.
W=1024; H=1024
box=(0 $((H * 12 / 100 + 2)) $((W * 80 / 100 - 2)) $H)
st() { "$stats" "$1" "${box[@]}" | sed -n "s/^$2=//p"; }  # st FILE KEY

E=(--case "$demo/target" --target-landmarks "$demo/target/landmarks.json")
names=$(cd "$demo/target/truth" && ls *.obj | sed 's/\.obj$//')

# 1. Predictions made the way scripts/demo.sh makes them.
"$ft" -q transfer --base "$demo/base/neutral.obj" --base-shapes "$demo/base/shapes" \
  --base-landmarks "$demo/base/landmarks.json" --target "$demo/target/neutral.obj" \
  --target-landmarks "$demo/target/landmarks.json" --out-dir "$tmp/pred" || bad transfer
"$ft" -q eval "${E[@]}" --pred "$tmp/pred" --heatmap "$tmp/heat" >"$tmp/out" 2>"$tmp/err"
rc=$?
expect "eval --heatmap exits 0" '[ $rc = 0 ] || { cat "$tmp/err"; false; }'
expect "the E_rel table is still printed" 'grep -q "pooled E_rel=" "$tmp/out"'
for n in $names; do
  f=$tmp/heat/$n.png
  if [ ! -s "$f" ]; then bad "$n.png exists"; continue; fi
  all=$("$stats" "$f")
  w=$(sed -n 's/^width=//p' <<<"$all"); h=$(sed -n 's/^height=//p' <<<"$all")
  expect "$n.png is ${W}x${H}" '[ "$w" = $W ] && [ "$h" = $H ]'
  face=$(st "$f" face); colours=$(st "$f" colours); grey=$(st "$f" grey)
  # Not blank: the face covers a good part of its viewport, shaded and coloured.
  expect "$n.png shows the face ($face pixels, $colours colours)" '[ "$face" -gt 150000 ] && [ "$colours" -gt 500 ]'
  expect "$n.png has grey outside the mask ($grey)" '[ "$grey" -gt 5000 ]'
done
expect "no temporary files are left" '[ -z "$(ls "$tmp/heat" | grep -v "\.png$")" ]'

# 2. A prediction equal to the truth: every error is 0, nothing is hot.
cp -r "$demo/target/truth" "$tmp/perfect"
"$ft" -q eval "${E[@]}" --pred "$tmp/perfect" --heatmap "$tmp/heat_perfect" >"$tmp/out" 2>"$tmp/err"
rc=$?
expect "perfect prediction: eval exits 0" '[ $rc = 0 ] || { cat "$tmp/err"; false; }'
expect "perfect prediction: E_rel 0" 'grep -q "pooled E_rel=0.000" "$tmp/out"'
for n in jawOpen eyeBlink_L; do
  f=$tmp/heat_perfect/$n.png
  hot=$(st "$f" hot); cold=$(st "$f" cold)
  expect "perfect $n: no hot pixels ($hot), the face all cold ($cold)" '[ "$hot" = 0 ] && [ "$cold" -gt 100000 ]'
done

# 3. A prediction equal to the neutral: the error is the whole motion, hot
# where the face moves. Where it moves tells the camera's orientation.
mkdir -p "$tmp/still"
for n in $names; do cp "$demo/target/neutral.obj" "$tmp/still/$n.obj"; done
"$ft" -q eval "${E[@]}" --pred "$tmp/still" --heatmap "$tmp/heat_still" >"$tmp/out" 2>"$tmp/err"
rc=$?
expect "neutral prediction: eval exits 0" '[ $rc = 0 ] || { cat "$tmp/err"; false; }'
f=$tmp/heat_still/jawOpen.png
hot=$(st "$f" hot); hy=$(st "$f" hot_cy); fy=$(st "$f" face_cy)
expect "neutral jawOpen: hot pixels ($hot)" '[ "$hot" -gt 20000 ]'
expect "neutral jawOpen: the heat is below the face's middle (y $hy > $fy): head up" '[ "$hy" -gt "$((fy + 60))" ]'
f=$tmp/heat_still/eyeBlink_L.png
hot=$(st "$f" hot); hx=$(st "$f" hot_cx); hy=$(st "$f" hot_cy); fx=$(st "$f" face_cx); fy=$(st "$f" face_cy)
expect "neutral eyeBlink_L: hot pixels ($hot)" '[ "$hot" -gt 500 ]'
# The subject's left eye is on the viewer's right in a front view.
expect "neutral eyeBlink_L: the heat is right of the middle (x $hx > $fx): seen from the front" '[ "$hx" -gt "$((fx + 60))" ]'
expect "neutral eyeBlink_L: the heat is above the middle (y $hy < $fy)" '[ "$hy" -lt "$fy" ]'

# 4. --heatmap-max sets the scale: a huge top makes the same errors cold.
"$ft" -q eval "${E[@]}" --pred "$tmp/still" --heatmap "$tmp/heat_max" --heatmap-max 1000 >/dev/null 2>"$tmp/err"
hot=$(st "$tmp/heat_max/jawOpen.png" hot)
expect "--heatmap-max 1000: nothing hot ($hot)" '[ "$hot" = 0 ]'
"$ft" -q eval "${E[@]}" --pred "$tmp/still" --heatmap "$tmp/x" --heatmap-max -1 >/dev/null 2>&1
rc=$?
expect "--heatmap-max -1 is a usage error" '[ $rc = 2 ]'
"$ft" -q eval --case "$demo/target" --pred "$tmp/still" --heatmap-max 1 >/dev/null 2>&1
rc=$?
expect "--heatmap-max without --heatmap is a usage error" '[ $rc = 2 ]'

# 5. Without landmarks the view falls back to +z and still renders.
"$ft" -q eval --case "$demo/target" --pred "$tmp/pred" --heatmap "$tmp/heat_z" >/dev/null 2>"$tmp/err"
rc=$?
expect "without --target-landmarks: exits 0 and writes" '[ $rc = 0 ] && [ -s "$tmp/heat_z/jawOpen.png" ]'

# 6. No display: one line, exit 1, nothing written; eval alone still works.
env -u DISPLAY "$ft" eval "${E[@]}" --pred "$tmp/pred" --heatmap "$tmp/heat_nodisplay" >"$tmp/out" 2>"$tmp/err"
rc=$?
expect "no display: exit 1 ($rc)" '[ $rc = 1 ]'
expect "no display: the message says so" 'grep -q -- "--heatmap needs a display; run under xvfb-run" "$tmp/err" && [ "$(wc -l <"$tmp/err")" = 1 ]'
expect "no display: nothing written" '[ ! -e "$tmp/heat_nodisplay" ]'
env -u DISPLAY "$ft" eval --case "$demo/target" --pred "$tmp/pred" >"$tmp/out" 2>&1
rc=$?
expect "no display: eval without --heatmap works" '[ $rc = 0 ] && grep -q "pooled E_rel=" "$tmp/out"'

echo "$passes passed, $fails failed"
[ "$fails" = 0 ]
