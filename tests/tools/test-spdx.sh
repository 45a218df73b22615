#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Every source file (C, C++, headers, shell, meson, the CI script) names the
# project's licence in its first three lines: "SPDX-License-Identifier:
# LGPL-2.1-or-later" (COPYING has the text). Test data (tests/fixtures) and docs are
# no source files.
#   test-spdx.sh SOURCE_ROOT
set -euo pipefail
cd "$1"
id="SPDX-License-Identifier: LGPL-2.1-or-later"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  files=$(git ls-files)
else
  files=$(find . -path ./build -prune -o -path './build-*' -prune -o -type f -print | sed 's|^\./||')
fi
missing=0 checked=0
while IFS= read -r f; do
  case $f in
    tests/fixtures/*) continue ;;
    *.c | *.h | *.cpp | *.sh | meson.build | */meson.build | meson_options.txt | .ci/run) ;;
    *) continue ;;
  esac
  [[ -f $f ]] || continue
  checked=$((checked + 1))
  if ! head -n 3 "$f" | grep -q "$id"; then
    echo "no licence header: $f (add a line \"$id\" at the top)" >&2
    missing=$((missing + 1))
  fi
done <<< "$files"
[[ $checked -gt 100 ]] || { echo "only $checked source files found in $1" >&2; exit 1; }
[[ $missing -eq 0 ]] || { echo "$missing of $checked source files without an SPDX header" >&2; exit 1; }
[[ -s COPYING ]] || { echo "COPYING (the licence text) is missing" >&2; exit 1; }
echo "all $checked source files carry \"$id\""
