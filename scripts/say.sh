#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# The main job: sets everything up (scripts/setup.sh: packages, build) and runs
# th-say, text in, talking-head video out, on the embedded default speaker
# (made on first use and cached). Arguments go to th-say:
#   bash scripts/say.sh "Hello, how are you?" -o hello.mp4
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/scripts/setup.sh" build >&2
exec "$top/build/tools/th-say" "$@"
