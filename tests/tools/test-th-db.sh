#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# The th-db tool end to end: make-random, info, verify, export, contact-sheet, bench,
# and clear failures (exit 1 or 2 with a message) on bad input.
#   test-th-db.sh PATH/TO/th-db
set -euo pipefail
db_tool=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

fail () { echo "FAIL: $*" >&2; exit 1; }
png_ok () { [[ $(head -c 8 "$1" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "$1 is not a PNG"; }

"$db_tool" --help | grep -q make-random || fail "--help"
"$db_tool" make-random "$dir/r.thdb" --units 300 --seed 5 --mouth 40x30 >/dev/null
info=$("$db_tool" info "$dir/r.thdb")
grep -q "units            300:" <<<"$info" || fail "info units: $info"
grep -q "bytes per unit" <<<"$info" || fail "info bytes per unit"
grep -q "40x30 RGB24" <<<"$info" || fail "info image size"
grep -q "p_b_m" <<<"$info" || fail "info per-viseme counts"
"$db_tool" verify "$dir/r.thdb" | grep -q OK || fail "verify"
"$db_tool" export "$dir/r.thdb" 7 "$dir/u7.png"
png_ok "$dir/u7.png"
"$db_tool" contact-sheet "$dir/r.thdb" "$dir/sheet.png" --columns 4 | grep -q "row  0" || fail "legend"
png_ok "$dir/sheet.png"
"$db_tool" bench "$dir/r.thdb" --repeat 2 | grep -q "images/s" || fail "bench"

# bad input: exit status and a message
expect () { # STATUS PATTERN COMMAND...
  local want=$1 pattern=$2 rc=0 err
  shift 2
  err=$("$@" 2>&1 >/dev/null) || rc=$?
  [[ $rc == "$want" ]] || fail "$* exited $rc, expected $want ($err)"
  grep -q -- "$pattern" <<<"$err" || fail "$*: message “$err” lacks “$pattern”"
}
expect 2 "unknown command" "$db_tool" frobnicate
expect 2 "not a number" "$db_tool" export "$dir/r.thdb" 300 "$dir/x.png"
expect 1 "No such file" "$db_tool" info "$dir/missing.thdb"
head -c 1000 "$dir/r.thdb" >"$dir/short.thdb"
expect 1 "Truncated" "$db_tool" verify "$dir/short.thdb"
cp "$dir/r.thdb" "$dir/flip.thdb"
size=$(stat -c %s "$dir/flip.thdb")
printf '\x5a' | dd of="$dir/flip.thdb" bs=1 seek=$((size - 100)) conv=notrunc status=none
expect 1 "FAILED" "$db_tool" verify "$dir/flip.thdb"

# never a partial file: a stale temporary of a killed run goes, a failed run keeps the old file
printf 'killed mid-write' >"$dir/r.thdb.tmp-AbC123"
"$db_tool" make-random "$dir/r.thdb" --units 300 --seed 5 --mouth 40x30 >/dev/null
[[ ! -e $dir/r.thdb.tmp-AbC123 ]] || fail "make-random left a stale temporary"
cp "$dir/u7.png" "$dir/keep.png"
expect 2 "not a number" "$db_tool" export "$dir/r.thdb" 300 "$dir/u7.png"
cmp -s "$dir/u7.png" "$dir/keep.png" || fail "a failed export changed the existing output"
printf 'x' >"$dir/sheet.png.tmp-zzzzzz"
"$db_tool" contact-sheet "$dir/r.thdb" "$dir/sheet.png" >/dev/null
[[ ! -e $dir/sheet.png.tmp-zzzzzz ]] || fail "contact-sheet left a stale temporary"
png_ok "$dir/sheet.png"
expect 1 "folder" "$db_tool" export "$dir/r.thdb" 7 "$dir"
ls "$dir" | grep -q '\.tmp-' && fail "temporaries left: $(ls "$dir")"
echo "th-db: all checks passed"
