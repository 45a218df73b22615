#!/usr/bin/env bash
# A live talking head that says each line read from stdin (or a FIFO), in a window;
# between lines it keeps looking at you. -o FILE.mkv records instead.
#   echo "Hello there" | pipelines/live-stdin.sh
#   mkfifo /tmp/say; pipelines/live-stdin.sh < /tmp/say &  echo "Hi" > /tmp/say
set -euo pipefail
source "$(dirname "$0")/common.sh"
if [[ $# -gt 0 ]]; then
  exec "$build/tools/th-say" --live --database "$database" "$@"
fi
exec "$build/tools/th-say" --live --database "$database" --play
