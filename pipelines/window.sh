#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Text to a window and the speakers. VIDEOSINK / AUDIOSINK replace the sinks
# (the test runs it with fakesink).
#   pipelines/window.sh "Hello there"
set -euo pipefail
source "$(dirname "$0")/common.sh"
text=${1:-Hello, I am a talking head.}
gst-launch-1.0 -q talkinghead name=th database="$database" text="$text" \
  th.video ! queue ! videoconvert ! ${VIDEOSINK:-autovideosink} \
  th.audio ! queue ! audioconvert ! audioresample ! ${AUDIOSINK:-autoaudiosink}
