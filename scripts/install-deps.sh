#!/usr/bin/env bash
# Installs the Debian 12 packages FaceTransfer builds and tests with, only
# those missing (run as root). Used by demo.sh and test.sh (--test-tools). help2man and
# rsvg-convert make the man page and icons at build time; the last line is for
# packaging/test-package.sh (cpack's dpkg-shlibdeps, lintian, validators, xwininfo).
set -euo pipefail
pkgs=(cmake g++ ninja-build pkg-config libvtk9-dev libvtk9-qt-dev qtbase5-dev libqt5svg5-dev
      libopenmesh-dev libcgal-dev libnanoflann-dev libgtest-dev libtinygltf-dev nlohmann-json3-dev
      libeigen3-dev libsuitesparse-dev libcli11-dev libboost-dev xvfb xauth libgl1-mesa-dri imagemagick
      help2man librsvg2-bin
      dpkg-dev file lintian desktop-file-utils appstream shared-mime-info x11-utils
      clang libclang-rt-14-dev)  # clang + its runtime libraries: libFuzzer, ASan, UBSan (fuzz/)
# test.sh also wants the real clients the interop tests drive: Blender 3.4
# (glTF, OBJ and point-cache import) and node/npm (the Khronos glTF-Validator).
if [ "${1:-}" = "--test-tools" ]; then
  pkgs+=(blender python3-numpy)
  command -v npm >/dev/null || pkgs+=(nodejs npm)
fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[install-deps] installing: ${missing[*]}"
  [ "$(id -u)" = 0 ] || { echo "install-deps: run as root (or with sudo) to install packages" >&2; exit 1; }
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
