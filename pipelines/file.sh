#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Text to an MP4 file (H.264 + Opus), with gst-launch-1.0 and the talkinghead bin.
# (Opus, not AAC: mp4mux 1.22 leaves the AAC encoder's 46 ms delay in the file;
# mp4opusfix rewrites the Opus header mp4mux 1.22 writes byte-swapped, so ffmpeg and
# browsers decode the first 0.3 s too.)
#   pipelines/file.sh "Hello there" hello.mp4
set -euo pipefail
source "$(dirname "$0")/common.sh"
text=${1:-Hello, I am a talking head.}
out=${2:-talkinghead.mp4}
gst-launch-1.0 -q talkinghead name=th database="$database" text="$text" \
  th.video ! queue ! videoconvert ! x264enc speed-preset=veryfast ! queue ! mp4mux name=mux ! mp4opusfix ! filesink location="$out" \
  th.audio ! queue ! audioconvert ! audioresample ! opusenc ! queue ! mux.
