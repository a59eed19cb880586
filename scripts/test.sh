#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (ctest). Tests on
# ../shared/data (real faces) skip with a message when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
cd build
ctest --output-on-failure -j2 --timeout 900
