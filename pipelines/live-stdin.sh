#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# A live talking head that says each line read from stdin (or a FIFO), in a window;
# between lines it keeps looking at you. -o FILE.mkv records instead.
#   echo "Hello there" | pipelines/live-stdin.sh
# From a FIFO, hold one writer open for as long as you speak: each `echo > FIFO`
# opens and closes it, and the head ends when the last writer closes (end of input).
#   mkfifo /tmp/say
#   pipelines/live-stdin.sh < /tmp/say &
#   exec 3> /tmp/say                       # open it once
#   echo "Hi" >&3; sleep 3; echo "Still here." >&3
#   exec 3>&-                              # close: the head finishes and ends
set -euo pipefail
source "$(dirname "$0")/common.sh"
if [[ $# -gt 0 ]]; then
  exec "$build/tools/th-say" --live --database "$database" "$@"
fi
exec "$build/tools/th-say" --live --database "$database" --play
