#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (ctest), in four parts:
#  1. the normal build (build/, Release) and all its tests, GUI and interop
#     (Blender, glTF-Validator) ones included;
#  2. the Debian package: built, linted, installed, run and purged
#     (packaging/test-package.sh);
#  3. the core, CLI and their tests again under ASan + UBSan (build-asan/);
#  4. each libFuzzer target for FT_FUZZ_SECONDS (default 20) from its seeds
#     (fuzz/run.sh, build-fuzz/ with clang).
# Tests on ../shared/data (real faces) skip with a message when it is absent.
# Any failure stops the script with a non-zero exit code.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --test-tools
declare -a timing
lap() { timing+=("$(printf '%-28s %4ds' "$1" $((SECONDS - start)))"); start=$SECONDS; }
summary() { echo "== Timing"; printf '  %s\n' "${timing[@]}"; }
trap summary EXIT

start=$SECONDS
bash scripts/build.sh
lap "build"
(cd build && ctest --output-on-failure -j2 --timeout 900)
lap "ctest"
bash packaging/test-package.sh build
lap "package"

# The sanitized run: -O1 keeps the build short and the stacks readable, and
# clang (which the fuzzers need anyway) builds it in 60% of GCC's time
# (239 s against 405 s on two cores). The
# interop tests (Blender, glTF-Validator) are left out here: they time other
# programs reading our files, ~160 s under ASan, while the CLI runs that write
# those files are in cli_contract, which does run sanitized.
# Leaks count as failures (LeakSanitizer is on by default with ASan).
cmake -S . -B build-asan -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DFACETRANSFER_SANITIZE=ON -DFACETRANSFER_BUILD_GUI=OFF >/dev/null
cmake --build build-asan -j2
lap "asan build"
(cd build-asan && ASAN_OPTIONS=detect_stack_use_after_return=1:strict_string_checks=1 \
   UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j2 --timeout 1800 -LE interop)
lap "asan ctest"

bash fuzz/run.sh "${FT_FUZZ_SECONDS:-20}"
lap "fuzz (build + run)"
