#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Sets everything up (scripts/setup.sh) and runs every test.
#   scripts/test.sh              build/ , the normal build
#   scripts/test.sh --sanitize   build-asan/ , the whole suite under ASan + UBSan
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"

if [[ ${1:-} == --sanitize ]]; then
  "$top/scripts/setup.sh" build-asan -Db_sanitize=address,undefined -Db_lundef=false \
    -Dbuildtype=debug -Dc_args=-fno-sanitize-recover=undefined \
    -Dcpp_args=-fno-sanitize-recover=undefined
  # any report is fatal; leaks of GLib's one-time type and quark tables are not ours
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$top/tests/lsan.supp:print_suppressions=0}
  exec meson test -C build-asan --print-errorlogs --timeout-multiplier 4
fi

"$top/scripts/setup.sh" build
exec meson test -C build --print-errorlogs
