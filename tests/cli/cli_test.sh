#!/usr/bin/env bash
# The command-line contract: exit codes, messages that name the file, outputs
# that never overwrite inputs. Usage: cli_test.sh FACETRANSFER REPO_DIR
set -u
ft=$1
repo=$2
demo=$repo/data/demo
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; passes=0
check() {  # check NAME EXPECTED_CODE GREP_PATTERN -- command...
  local name=$1 want=$2 pat=$3; shift 4
  "$@" >"$tmp/out" 2>"$tmp/err"; local got=$?
  if [ "$got" != "$want" ]; then echo "FAIL $name: exit $got, wanted $want"; cat "$tmp/err"; fails=$((fails+1)); return; fi
  if [ -n "$pat" ] && ! grep -q -- "$pat" "$tmp/out" "$tmp/err"; then echo "FAIL $name: no '$pat' in output"; cat "$tmp/out" "$tmp/err"; fails=$((fails+1)); return; fi
  echo "ok   $name"; passes=$((passes+1))
}
B=(--base "$demo/base/neutral.obj" --base-shapes "$demo/base/shapes" --base-landmarks "$demo/base/landmarks.json")
T=(--target "$demo/target/neutral.obj" --target-landmarks "$demo/target/landmarks.json")

check version 0 "facetransfer 0." -- "$ft" --version
check help 0 "transfer" -- "$ft" --help
check sub-help 0 "--smooth-depth" -- "$ft" transfer --help
check no-subcommand 2 "" -- "$ft"
check bad-option 2 "" -- "$ft" transfer --bogus
check bad-method 2 "" -- "$ft" transfer "${B[@]}" "${T[@]}" --method magic --out-dir "$tmp/x"
check missing-file 1 "nope.obj: file not found" -- "$ft" info "$tmp/nope.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n' > "$tmp/bad.obj"
check bad-index 1 "bad.obj: line 4: face 1 references vertex 7 of 3" -- "$ft" info "$tmp/bad.obj"
check unknown-pose 1 "has no pose 'smirk'" -- "$ft" transfer "${B[@]}" "${T[@]}" --poses smirk --out-dir "$tmp/p"
check transfer 0 "" -- "$ft" -q transfer "${B[@]}" "${T[@]}" --poses jawOpen,eyeBlink_L --out-dir "$tmp/p"
n=$(grep -c '^v ' "$tmp/p/jawOpen.obj"); want=$(grep -c '^v ' "$demo/target/neutral.obj")
if [ "$n" = "$want" ]; then echo "ok   vertex-count"; passes=$((passes+1)); else echo "FAIL vertex-count $n != $want"; fails=$((fails+1)); fi
cp "$demo/target/neutral.obj" "$tmp/jawOpen.obj"
sum=$(md5sum < "$tmp/jawOpen.obj")
check no-overwrite 1 "refusing to overwrite an input" -- "$ft" -q transfer "${B[@]}" --target "$tmp/jawOpen.obj" --target-landmarks "$demo/target/landmarks.json" --poses jawOpen --out-dir "$tmp"
if [ "$(md5sum < "$tmp/jawOpen.obj")" = "$sum" ]; then echo "ok   input-untouched"; passes=$((passes+1)); else echo "FAIL input modified"; fails=$((fails+1)); fi
check transfer-all 0 "" -- "$ft" -q transfer "${B[@]}" "${T[@]}" --out-dir "$tmp/all" --glb "$tmp/all.glb"
check eval 0 "pooled E_rel=" -- "$ft" eval --case "$demo/target" --pred "$tmp/all"
check info-glb 0 "morph_targets: 8" -- "$ft" info "$tmp/all.glb"
printf '{"format": "facetransfer-timeline/1", "fps": 24, "clips": [{"pose": "jawOpen", "start": 0, "end": 1}, {"pose": "mouthSmile_L", "start": 0.5, "end": 1.5}]}' > "$tmp/tl.json"
check sequence 0 "" -- "$ft" -q sequence "${B[@]}" "${T[@]}" --timeline "$tmp/tl.json" --obj-seq "$tmp/seq" --glb "$tmp/seq.glb"
check info-seq 0 "frames: 37" -- "$ft" info "$tmp/seq"
echo "$passes passed, $fails failed"
[ "$fails" = 0 ]
