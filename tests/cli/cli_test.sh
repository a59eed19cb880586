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
same() {  # same NAME A B: the two values agree
  if [ "$2" = "$3" ]; then echo "ok   $1"; passes=$((passes+1)); else echo "FAIL $1: '$2' != '$3'"; fails=$((fails+1)); fi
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
# Hostile files from tests/data/bad: exit 1 and exactly one line naming the file.
bad=$repo/tests/data/bad
one_line() {  # one_line NAME PATTERN -- command...
  local name=$1 pat=$2; shift 3
  "$@" >"$tmp/out" 2>"$tmp/err"; local got=$?
  if [ "$got" = 1 ] && [ "$(wc -l < "$tmp/err")" = 1 ] && grep -qF -- "$pat" "$tmp/err"; then
    echo "ok   $name"; passes=$((passes+1))
  else
    echo "FAIL $name: exit $got, wanted 1 and one line with '$pat'"; cat "$tmp/err"; fails=$((fails+1))
  fi
}
one_line bad-ply-count "huge_vertex_count.ply: PLY element 'vertex': count 999999999999" -- "$ft" info "$bad/huge_vertex_count.ply"
one_line bad-glb-chunk "glb_bin_chunk_longer_than_file.glb: GLB: BIN chunk length" -- "$ft" info "$bad/glb_bin_chunk_longer_than_file.glb"
one_line bad-gltf-count "gltf_accessor_count_beyond_buffer.gltf: accessor 0:" -- "$ft" info "$bad/gltf_accessor_count_beyond_buffer.gltf"
one_line bad-landmarks "landmarks_int_overflow.json: landmark 1 (outer_right_eyebrow) vertex 4294967301 is out of range" -- \
  "$ft" regions --mesh "$demo/target_coarse/neutral.obj" --landmarks "$bad/landmarks_int_overflow.json" --out "$tmp/r.json"
one_line bad-timeline "timeline_huge_end.json: clip 1 (jawOpen): times must be within" -- \
  "$ft" -q sequence "${B[@]}" "${T[@]}" --timeline "$bad/timeline_huge_end.json" --glb "$tmp/never.glb"
odd=$(printf '%s/caf\351_\377.obj' "$tmp")
cp "$bad/face_index_out_of_range.obj" "$odd"
one_line non-utf8-name "$odd: line 4: face 1 references vertex 7 of 3" -- "$ft" info "$odd"
# A pose named by a non-UTF-8 file name still exports to glTF (UTF-8 only).
mkdir -p "$tmp/odd_shapes"
cp "$demo/base/shapes/jawOpen.obj" "$(printf '%s/odd_shapes/jaw\351.obj' "$tmp")"
check non-utf8-pose 0 "" -- "$ft" -q transfer --base "$demo/base/neutral.obj" --base-shapes "$tmp/odd_shapes" \
  --base-landmarks "$demo/base/landmarks.json" "${T[@]}" --glb "$tmp/odd.glb"
check non-utf8-pose-info 0 "morph_targets: 1" -- "$ft" info "$tmp/odd.glb"
check unknown-pose 1 "has no pose 'smirk'" -- "$ft" transfer "${B[@]}" "${T[@]}" --poses smirk --out-dir "$tmp/p"
# The pose names are checked once the base is read, before the target and
# the setup: with a broken target too, the pose is what gets reported.
check unknown-pose-first 1 "has no pose 'smirk'" -- "$ft" transfer "${B[@]}" --target "$tmp/bad.obj" \
  --target-landmarks "$demo/target/landmarks.json" --poses smirk --out-dir "$tmp/p"
check transfer 0 "" -- "$ft" -q transfer "${B[@]}" "${T[@]}" --poses jawOpen,eyeBlink_L --out-dir "$tmp/p"
n=$(grep -c '^v ' "$tmp/p/jawOpen.obj"); want=$(grep -c '^v ' "$demo/target/neutral.obj")
if [ "$n" = "$want" ]; then echo "ok   vertex-count"; passes=$((passes+1)); else echo "FAIL vertex-count $n != $want"; fails=$((fails+1)); fi
cp "$demo/target/neutral.obj" "$tmp/jawOpen.obj"
sum=$(md5sum < "$tmp/jawOpen.obj")
check no-overwrite 1 "refusing to overwrite an input" -- "$ft" -q transfer "${B[@]}" --target "$tmp/jawOpen.obj" --target-landmarks "$demo/target/landmarks.json" --poses jawOpen --out-dir "$tmp"
if [ "$(md5sum < "$tmp/jawOpen.obj")" = "$sum" ]; then echo "ok   input-untouched"; passes=$((passes+1)); else echo "FAIL input modified"; fails=$((fails+1)); fi
check transfer-all 0 "" -- "$ft" -q transfer "${B[@]}" "${T[@]}" --out-dir "$tmp/all" --glb "$tmp/all.glb"
check eval 0 "pooled E_rel=" -- "$ft" eval --case "$demo/target" --pred "$tmp/all"
full_jaw=$(grep '^jawOpen ' "$tmp/out" | tr -s ' ')
# $tmp/p holds two of the case's eight: an error that says how to score a subset...
check eval-missing 1 "p/browInnerUp_L.obj: not found: the case has truth for browInnerUp_L; transfer it too, or score only some expressions with --expressions" -- \
  "$ft" eval --case "$demo/target" --pred "$tmp/p"
# ...and the subset scores as the same rows of the whole case.
check eval-subset 0 "shapes=2 (of the 8 the case has)" -- "$ft" eval --case "$demo/target" --pred "$tmp/p" --expressions jawOpen,eyeBlink_L
same eval-subset-row "$full_jaw" "$(grep '^jawOpen ' "$tmp/out" | tr -s ' ')"
check eval-unknown-expression 1 "truth: has no smirk.obj: --expressions asks for 'smirk'" -- \
  "$ft" eval --case "$demo/target" --pred "$tmp/p" --expressions jawOpen,smirk
check info-glb 0 "morph_targets: 8" -- "$ft" info "$tmp/all.glb"
printf '{"format": "facetransfer-timeline/1", "fps": 24, "clips": [{"pose": "jawOpen", "start": 0, "end": 1}, {"pose": "mouthSmile_L", "start": 0.5, "end": 1.5}]}' > "$tmp/tl.json"
check sequence 0 "" -- "$ft" -q sequence "${B[@]}" "${T[@]}" --timeline "$tmp/tl.json" --obj-seq "$tmp/seq" --glb "$tmp/seq.glb"
check info-seq 0 "frames: 37" -- "$ft" info "$tmp/seq"
nv=$(grep -c '^v ' "$demo/target/neutral.obj")

# Point caches and info on them.
check nowhere 1 "nowhere to write" -- "$ft" -q sequence "${B[@]}" "${T[@]}" --timeline "$tmp/tl.json"
check seq-pc2 0 "" -- "$ft" -q sequence "${B[@]}" "${T[@]}" --timeline "$tmp/tl.json" --pc2 "$tmp/tl.pc2" --mdd "$tmp/tl.mdd"
check info-pc2 0 "frames: 37" -- "$ft" info "$tmp/tl.pc2"
check info-pc2-points 0 "points: $nv" -- "$ft" info "$tmp/tl.pc2"
check info-mdd 0 "fps: 24" -- "$ft" info "$tmp/tl.mdd"
head -c 40 "$tmp/tl.pc2" > "$tmp/cut.pc2"
check info-truncated-pc2 1 "cut.pc2: truncated: the header says $nv points x 37 frames" -- "$ft" info "$tmp/cut.pc2"

# A Live Link Face take as the animation.
LL=$repo/tests/data/livelink_take.csv
check livelink 0 "match no pose of the base and are dropped: .*TongueOut" -- "$ft" sequence "${B[@]}" "${T[@]}" --livelink "$LL" --obj-seq "$tmp/ll" --pc2 "$tmp/ll.pc2" --glb "$tmp/ll.glb" --gltf-normals
check livelink-rotations 0 "head/eye rotation channels ignored (poses cannot rotate): HeadYaw" -- "$ft" sequence "${B[@]}" "${T[@]}" --livelink "$LL" --pc2 "$tmp/ll.pc2"
check livelink-frames 0 "frames: 6" -- "$ft" info "$tmp/ll.pc2"
check livelink-glb 0 "morph_targets: 8" -- "$ft" info "$tmp/ll.glb"
check livelink-wrong-fps 1 "frame 58, not below the frame rate 30 (give the take's rate with --fps)" -- "$ft" -q sequence "${B[@]}" "${T[@]}" --livelink "$LL" --fps 30 --pc2 "$tmp/ll30.pc2"
check livelink-60fps 0 "wrote 6 frame(s) at 60 fps" -- "$ft" sequence "${B[@]}" "${T[@]}" --livelink "$LL" --fps 60 --pc2 "$tmp/ll60.pc2"
printf '{"JawOpen": "", "MouthRight": "mouthLeft"}' > "$tmp/map.json"
check livelink-map 0 "ignored by the map: JawOpen" -- "$ft" sequence "${B[@]}" "${T[@]}" --livelink "$LL" --livelink-map "$tmp/map.json" --pc2 "$tmp/llm.pc2"
printf '{"JawOpen": "smirk"}' > "$tmp/badmap.json"
check livelink-badmap 1 "badmap.json: entry 'JawOpen': the base has no pose 'smirk'" -- "$ft" -q sequence "${B[@]}" "${T[@]}" --livelink "$LL" --livelink-map "$tmp/badmap.json" --pc2 "$tmp/x.pc2"
check livelink-map-alone 2 "" -- "$ft" -q sequence "${B[@]}" "${T[@]}" --livelink-map "$tmp/map.json" --pc2 "$tmp/x.pc2"
check two-sources 2 "" -- "$ft" -q sequence "${B[@]}" "${T[@]}" --livelink "$LL" --timeline "$tmp/tl.json" --pc2 "$tmp/x.pc2"
printf 'Time,JawOpen\n0,1\n' > "$tmp/notc.csv"
check livelink-no-timecode 1 "notc.csv: line 1: no Timecode column" -- "$ft" -q sequence "${B[@]}" "${T[@]}" --livelink "$tmp/notc.csv" --pc2 "$tmp/x.pc2"
printf 'Timecode,BlendShapeCount,JawOpen\n00:00:00:01,1,0.5\n00:00:00:02,1,zero\n' > "$tmp/nan.csv"
check livelink-not-number 1 "nan.csv: line 3: column 'JawOpen': 'zero' is not a number" -- "$ft" -q sequence "${B[@]}" "${T[@]}" --livelink "$tmp/nan.csv" --pc2 "$tmp/x.pc2"
[ ! -e "$tmp/x.pc2" ] && same no-partial-output yes yes || same no-partial-output yes no

# Base frames as OBJ files: vertex animation without blendshapes. Frame 1 is
# the base's jawOpen shape, so it must come out as the transferred jawOpen pose.
mkdir -p "$tmp/bseq"
cp "$demo/base/shapes/jawOpen.obj" "$tmp/bseq/take_0001.obj"
cp "$demo/base/shapes/eyeBlink_L.obj" "$tmp/bseq/take_0002.obj"
cp "$demo/base/neutral.obj" "$tmp/bseq/take_0003.obj"
BN=(--base "$demo/base/neutral.obj" --base-landmarks "$demo/base/landmarks.json")
check info-base-seq 0 "name: take" -- "$ft" info "$tmp/bseq"
check base-obj-seq 0 "" -- "$ft" -q sequence "${BN[@]}" "${T[@]}" --base-obj-seq "$tmp/bseq" --fps 24 --obj-seq "$tmp/bout" --mdd "$tmp/bout.mdd" --glb "$tmp/bout.glb"
check base-obj-seq-frames 0 "frames: 3" -- "$ft" info "$tmp/bout.mdd"
check base-obj-seq-glb 0 "morph_target_names: key_0 key_1 key_2" -- "$ft" info "$tmp/bout.glb"
same base-obj-seq-frame-is-pose "$(grep '^v ' "$tmp/p/jawOpen.obj" | md5sum)" "$(grep '^v ' "$tmp/bout/frame_0001.obj" | md5sum)"
same base-obj-seq-rest-is-neutral "$(grep '^v ' "$demo/target/neutral.obj" | awk '{print $2+0, $3+0, $4+0}' | md5sum)" \
  "$(grep '^v ' "$tmp/bout/frame_0003.obj" | awk '{print $2+0, $3+0, $4+0}' | md5sum)"
cp "$demo/target/neutral.obj" "$tmp/bseq/take_0004.obj"
check base-obj-seq-count 1 "take_0004.obj: has $nv vertices but the base has" -- "$ft" -q sequence "${BN[@]}" "${T[@]}" --base-obj-seq "$tmp/bseq" --pc2 "$tmp/y.pc2"
check transfer-normals 0 "" -- "$ft" -q transfer "${B[@]}" "${T[@]}" --poses jawOpen --gltf-normals --glb "$tmp/n.glb"
echo "$passes passed, $fails failed"
[ "$fails" = 0 ]
