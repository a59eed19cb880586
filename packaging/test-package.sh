#!/usr/bin/env bash
# Builds the Debian package from an existing build dir and checks it the way a
# user meets it: lintian, apt-get install, the installed CLI on the installed
# demo, the desktop entry and metainfo, the installed app on screen (Xvfb),
# then a purge that must leave none of the package's files behind.
#
# Usage (as root: it installs and purges the package, and first purges any
# facetransfer already installed):
#   bash packaging/test-package.sh [BUILD_DIR]      # default: build
# Leaves its logs and the screenshot in BUILD_DIR/package-test/.
set -euo pipefail

src=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$src/build}" && pwd)
out=$build/package-test
pkg=facetransfer

step() { echo "== [package] $*"; }
fail() {
  echo "FAIL [package]: $*" >&2
  exit 1
}
installed() { dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; }
purge() { DEBIAN_FRONTEND=noninteractive apt-get remove --purge -y -q "$pkg" >"$out/purge.log" 2>&1; }

[ "$(id -u)" = 0 ] || fail "run as root: the test installs and purges the package"
for tool in cpack lintian dpkg-shlibdeps desktop-file-validate xvfb-run xwininfo import identify; do
  command -v "$tool" >/dev/null || fail "$tool is missing (bash scripts/install-deps.sh installs it)"
done
rm -rf "$out"
mkdir -p "$out"
if installed; then
  step "purging a facetransfer left installed by an earlier run"
  purge || fail "cannot purge the installed facetransfer (see $out/purge.log)"
fi
# A failed check must not leave the package on the machine.
trap 'if installed; then echo "== [package] purging after the failure"; purge || true; fi' EXIT

step "build is up to date (man pages, icons)"
cmake --build "$build" -j2 >"$out/build.log" 2>&1 || fail "build failed (see $out/build.log)"

step "cpack -G DEB"
rm -f "$build"/${pkg}_*.deb
(cd "$build" && cpack -G DEB) >"$out/cpack.log" 2>&1 || { cat "$out/cpack.log"; fail "cpack failed"; }
debs=("$build"/${pkg}_*.deb)
[ ${#debs[@]} = 1 ] && [ -f "${debs[0]}" ] || fail "expected one ${pkg}_*.deb in $build, found: ${debs[*]}"
deb=${debs[0]}
echo "   $(basename "$deb") ($(du -h "$deb" | cut -f1))"
version=$(dpkg-deb -f "$deb" Version)
depends=$(dpkg-deb -f "$deb" Depends)
[ -n "$depends" ] || fail "the package has no Depends (dpkg-shlibdeps did not run?)"
if grep -Eq '(^|[ ,])[^ ,]*-dev([ ,(]|$)' <<<"$depends"; then fail "Depends names a -dev package: $depends"; fi

step "lintian"
rc=0
lintian --tag-display-limit 0 --display-info "$deb" >"$out/lintian.log" 2>&1 || rc=$?
sed 's/^/   /' "$out/lintian.log"
if grep -q '^E: ' "$out/lintian.log"; then fail "lintian reports errors (E:) above"; fi
[ "$rc" = 0 ] || fail "lintian exited with $rc"
echo "   errors: 0, warnings: $(grep -c '^W: ' "$out/lintian.log" || true), infos: $(grep -c '^I: ' "$out/lintian.log" || true)"

step "apt-get install $(basename "$deb")"
DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$deb" >"$out/install.log" 2>&1 ||
  { cat "$out/install.log"; fail "apt-get install failed"; }
installed || fail "dpkg does not list $pkg as installed"
dpkg -L "$pkg" | sort >"$out/files.txt"

step "installed CLI"
[ "$(command -v facetransfer)" = /usr/bin/facetransfer ] || fail "facetransfer on PATH is not /usr/bin/facetransfer"
got=$(/usr/bin/facetransfer --version)
[ "$got" = "facetransfer $version" ] || fail "--version says '$got', the package is $version"
echo "   $got"
demo=/usr/share/facetransfer/demo
work=$out/transfer
mkdir -p "$work"
(cd "$work" && /usr/bin/facetransfer -q transfer \
  --base "$demo/base/neutral.obj" --base-shapes "$demo/base/shapes" --base-landmarks "$demo/base/landmarks.json" \
  --target "$demo/target/neutral.obj" --target-landmarks "$demo/target/landmarks.json" \
  --out-dir poses --glb poses.glb) >"$out/transfer.log" 2>&1 ||
  { cat "$out/transfer.log"; fail "transfer on the installed demo failed"; }
want=$(find "$demo/base/shapes" -name '*.obj' | wc -l)
got=$(find "$work/poses" -name '*.obj' | wc -l)
[ "$got" = "$want" ] && [ -s "$work/poses.glb" ] || fail "transfer wrote $got of $want poses (or no poses.glb)"
/usr/bin/facetransfer eval --case "$demo/target" --pred "$work/poses" >"$out/eval.log" 2>&1 ||
  { cat "$out/eval.log"; fail "eval of the transfer failed"; }
echo "   $want poses transferred on $demo, eval ran"
for page in facetransfer FaceTransfer; do
  [ -f "/usr/share/man/man1/$page.1.gz" ] || fail "no man page $page(1)"
done

step "desktop entry, MIME type, metainfo"
desktop=/usr/share/applications/facetransfer.desktop
[ -f "$desktop" ] || fail "no $desktop"
desktop-file-validate "$desktop" || fail "desktop-file-validate rejects $desktop"
echo "   desktop-file-validate: ok"
grep -qx 'MimeType=application/x-facetransfer-project;' "$desktop" || fail "$desktop does not claim the project MIME type"
[ -f /usr/share/mime/packages/facetransfer.xml ] || fail "no MIME package file"
if command -v update-mime-database >/dev/null; then
  # dpkg's trigger has rebuilt the database: our type must be in it.
  [ -f /usr/share/mime/application/x-facetransfer-project.xml ] ||
    fail "shared-mime-info did not register application/x-facetransfer-project"
  grep -q '^application/x-facetransfer-project' /usr/share/mime/globs ||
    fail "*.ftproj is not in /usr/share/mime/globs"
  echo "   MIME type registered (*.ftproj)"
fi
metainfo=/usr/share/metainfo/facetransfer.metainfo.xml
[ -f "$metainfo" ] || fail "no $metainfo"
if command -v appstreamcli >/dev/null; then
  # It exits non-zero on warnings too; only errors (E:) fail the test.
  appstreamcli validate --no-net "$metainfo" >"$out/appstream.log" 2>&1 || true
  sed 's/^/   /' "$out/appstream.log"
  if grep -q '^E: ' "$out/appstream.log"; then fail "appstreamcli reports errors (E:) above"; fi
  grep -Eq '^(W|I): |Validation was successful' "$out/appstream.log" ||
    fail "appstreamcli gave no verdict (see $out/appstream.log)"
  echo "   appstreamcli: no errors"
fi
for size in 16 32 48 64 128 256; do
  icon=/usr/share/icons/hicolor/${size}x${size}/apps/facetransfer.png
  [ -f "$icon" ] || fail "no $icon"
  [ "$(identify -format '%wx%h' "$icon")" = "${size}x${size}" ] || fail "$icon is not ${size}x${size}"
done
[ -f /usr/share/icons/hicolor/scalable/apps/facetransfer.svg ] || fail "no scalable icon"

step "installed app on screen (Xvfb), opening the installed demo project"
# A home of its own: recent files and settings stay out of root's.
export HOME=$out/home
mkdir -p "$HOME"
unset XDG_CONFIG_HOME XDG_DATA_HOME XDG_CACHE_HOME XDG_RUNTIME_DIR
xvfb-run -a -s "-screen 0 1600x900x24" bash -c '
  out=$1
  /usr/bin/FaceTransfer /usr/share/facetransfer/demo.ftproj >"$out/app.log" 2>&1 &
  app=$!
  # The title names the project once it has opened; give a loaded machine time.
  for i in $(seq 1 40); do
    sleep 0.5
    kill -0 $app 2>/dev/null || { echo "the app exited early:"; cat "$out/app.log"; exit 1; }
    xwininfo -root -tree 2>/dev/null | grep -q "demo.ftproj" && break
  done
  sleep 2  # let both views render
  kill -0 $app 2>/dev/null || { echo "the app died after opening:"; cat "$out/app.log"; exit 1; }
  xwininfo -root -tree | grep "FaceTransfer" | sed "s/^ */   window: /" | head -n 3
  xwininfo -root -tree | grep -q "demo.ftproj" || { echo "no window titled after demo.ftproj"; kill $app; exit 1; }
  import -window root "$out/screenshot.png"
  kill $app
  wait $app 2>/dev/null || true
' _ "$out" || fail "the installed app did not come up on the demo project (see $out/app.log)"
colours=$(identify -format '%k' "$out/screenshot.png")
# Shaded meshes give thousands of colours; an empty or black screen a handful.
[ "$colours" -gt 1000 ] || fail "the screenshot has only $colours colours: the window looks blank ($out/screenshot.png)"
echo "   screenshot $out/screenshot.png: $colours colours"

step "apt-get remove --purge"
purge || { cat "$out/purge.log"; fail "purge failed"; }
status=$(dpkg-query -W -f='${db:Status-Abbrev}' "$pkg" 2>/dev/null || true)
[ -z "$status" ] || [ "${status:0:2}" = "un" ] || [ "${status:0:2}" = "pn" ] || fail "dpkg still knows $pkg after the purge: '$status'"
left=0
while read -r f; do
  [ -e "$f" ] || [ -L "$f" ] || continue
  if [ -d "$f" ] && [ ! -L "$f" ] && dpkg-query -S "$f" >/dev/null 2>&1; then continue; fi
  echo "   left behind: $f" >&2
  left=$((left + 1))
done <"$out/files.txt"
[ "$left" = 0 ] || fail "$left of the package's paths survive the purge"
if command -v update-mime-database >/dev/null && [ -e /usr/share/mime/application/x-facetransfer-project.xml ]; then
  fail "the MIME database still has application/x-facetransfer-project after the purge"
fi
echo "   $(wc -l <"$out/files.txt") paths checked: all gone except directories shared with other packages"
step "ok: $(basename "$deb")"
