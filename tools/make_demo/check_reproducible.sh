#!/bin/sh
# check_reproducible.sh BIN_DIR REPO
#
# Regenerates the demo data with BIN_DIR/make_demo into a temporary directory and
# compares it with the committed REPO/data/demo (README.md and .gitattributes excluded:
# they are written by hand). Exits 0 when they are identical, 1 on any difference (or if
# make_demo fails), 2 on bad usage. BIN_DIR may also be the make_demo executable itself.
set -u

if [ $# -ne 2 ]; then
  echo "usage: $0 BIN_DIR REPO" >&2
  exit 2
fi
if [ -f "$1" ] && [ -x "$1" ]; then
  make_demo=$1
else
  make_demo=$1/make_demo
fi
committed=$2/data/demo
if [ ! -x "$make_demo" ]; then
  echo "check_reproducible: no executable $make_demo" >&2
  exit 2
fi
if [ ! -d "$committed" ]; then
  echo "check_reproducible: no directory $committed" >&2
  exit 1
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/make_demo_check.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT INT TERM

if ! "$make_demo" --out "$tmp/demo" >"$tmp/log" 2>&1; then
  echo "check_reproducible: make_demo failed:" >&2
  cat "$tmp/log" >&2
  exit 1
fi

if diff -r -q -x README.md -x .gitattributes "$tmp/demo" "$committed" >"$tmp/diff" 2>&1; then
  echo "check_reproducible: $committed matches make_demo output"
  exit 0
fi
echo "check_reproducible: $committed differs from make_demo output:" >&2
head -n 20 "$tmp/diff" >&2
# Show the first differing lines of the first differing file, to tell a rounding change
# (last digit) from a real change.
first=$(sed -n 's/^Files \(.*\) and \(.*\) differ$/\1/p' "$tmp/diff" | head -n 1)
if [ -n "$first" ]; then
  rel=${first#"$tmp/demo/"}
  echo "first lines that differ in $rel:" >&2
  diff "$first" "$committed/$rel" | head -n 10 >&2
fi
echo "regenerate with: $make_demo --out $committed" >&2
exit 1
