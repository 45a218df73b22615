#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# The main command's real-time factor: th-say on a ~10 s text into MP4 at the default
# speaker's 640x480, wall time over the output's duration (target <= 0.2).
#   tools/bench-say.sh [BUILD_DIR] [-- th-say options, e.g. --database DB]
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$top/build}
shift || true
[[ ${1:-} == -- ]] && shift
export GST_PLUGIN_PATH=$build/plugins${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}
text="The quick brown fox jumps over the lazy dog. Peter Piper picked a peck of pickled \
peppers. My mother bought me a bamboo basket, and maybe we will meet by the lamp post at \
the bus stop. Bring me the map, please."
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$build/tools/th-say" --default-speaker >/dev/null   # made once, not timed
for ext in mp4 webm; do
  start=$(date +%s.%N)
  "$build/tools/th-say" "$text" -o "$dir/out.$ext" "$@" >/dev/null
  end=$(date +%s.%N)
  dur=$(gst-discoverer-1.0 "$dir/out.$ext" | sed -n 's/^ *Duration: \([0-9]*\):\([0-9]*\):\([0-9.]*\)$/\1 \2 \3/p' |
        awk '{ print $1 * 3600 + $2 * 60 + $3 }')
  size=$(gst-discoverer-1.0 "$dir/out.$ext" | sed -n 's/^ *Width: //p;s/^ *Height: //p' | paste -sd x)
  awk -v s="$start" -v e="$end" -v d="$dur" -v x="$ext" -v z="$size" -v n="$(nproc)" 'BEGIN {
    printf "th-say .%s %s: %.2f s of video in %.2f s wall on %d cores: real-time factor %.3f (target <= 0.2: %s)\n",
      x, z, d, e - s, n, (e - s) / d, (e - s) / d <= 0.2 ? "PASS" : "FAIL" }'
done
