#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Text to a window and the speakers. VIDEOSINK / AUDIOSINK replace the sinks
# (the test runs it with fakesink).
#   pipelines/window.sh "Hello there"
set -euo pipefail
source "$(dirname "$0")/common.sh"
text=${1:-Hello, I am a talking head.}
# without a display autovideosink picks DirectFB, which crashes: say so instead
if [[ -z ${VIDEOSINK:-} ]]; then
  if [[ -n ${WAYLAND_DISPLAY:-} ]] && gst-inspect-1.0 waylandsink >/dev/null 2>&1; then
    VIDEOSINK=waylandsink
  elif [[ -n ${DISPLAY:-} ]]; then
    for VIDEOSINK in xvimagesink ximagesink glimagesink ""; do
      [[ -n $VIDEOSINK ]] && gst-inspect-1.0 "$VIDEOSINK" >/dev/null 2>&1 && break
    done
  fi
  if [[ -z ${VIDEOSINK:-} ]]; then
    echo "window.sh: no display (DISPLAY, WAYLAND_DISPLAY): use -o FILE (pipelines/file.sh)" >&2
    exit 1
  fi
fi
gst-launch-1.0 -q talkinghead name=th database="$database" text="$text" \
  th.video ! queue ! videoconvert ! $VIDEOSINK \
  th.audio ! queue ! audioconvert ! audioresample ! ${AUDIOSINK:-autoaudiosink}
