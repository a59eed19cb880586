#!/usr/bin/env bash
# Installs what is missing, builds, runs every test (ctest), then builds the
# Debian package and checks it installed (packaging/test-package.sh). Tests on
# ../shared/data (real faces) skip with a message when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --test-tools
bash scripts/build.sh
(cd build && ctest --output-on-failure -j2 --timeout 900)
bash packaging/test-package.sh build
