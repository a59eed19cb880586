#!/usr/bin/env bash
# Builds the libFuzzer targets in build-fuzz/ (clang, RelWithDebInfo, ASan +
# UBSan) and runs each for SECONDS (default 60). Seeds are copied into a work
# folder, so the repository is never written; findings land in
# build-fuzz/fuzz-work/NAME/ as crash-*, timeout-* or oom-* files.
# Usage: fuzz/run.sh [SECONDS] [NAME...]     (NAME: obj, gltf, ..., default all)
# Exit code 1 when any fuzzer found something.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
build=build-fuzz
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DFACETRANSFER_BUILD_FUZZERS=ON -DFACETRANSFER_BUILD_GUI=OFF -DFACETRANSFER_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j2 --target fuzzers

names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for f in "$build"/fuzz-seeds/*.txt; do names+=("$(basename "$f" .txt)"); done
fi
work=$PWD/$build/fuzz-work
bin=$PWD/$build/bin
failed=()
for name in "${names[@]}"; do
  dir=$work/$name
  rm -rf "$dir"
  mkdir -p "$dir/corpus" "$dir/findings"
  while IFS= read -r seed; do
    [ -n "$seed" ] && cp "$seed" "$dir/corpus/$(basename "$seed")"
  done < "$build/fuzz-seeds/$name.txt"
  echo "== fuzz_$name: ${seconds}s, $(ls "$dir/corpus" | wc -l) seeds"
  # One job: CI shares two cores with everything else. Quiet, but keep the
  # last status lines and any report.
  if ! (cd "$dir" && "$bin/fuzz_$name" corpus -max_total_time="$seconds" -rss_limit_mb=2048 \
         -timeout=10 -print_final_stats=1 -artifact_prefix=findings/ >log.txt 2>&1); then
    failed+=("$name")
    grep -E -A40 "ERROR|==[0-9]+==|deadly|timeout|out-of-memory" "$dir/log.txt" | head -60 || true
    echo "!! fuzz_$name found a problem: $(ls "$dir/findings")"
  else
    grep -E "^(stat::number_of_executed_units|Done)" "$dir/log.txt" | tr '\n' ' '; echo
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzzers with findings: ${failed[*]} (inputs in $work/NAME/findings/)"
  exit 1
fi
