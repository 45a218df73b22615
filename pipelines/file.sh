#!/usr/bin/env bash
# Text to an MP4 file (H.264 + AAC), with gst-launch-1.0 and the talkinghead bin.
#   pipelines/file.sh "Hello there" hello.mp4
set -euo pipefail
source "$(dirname "$0")/common.sh"
text=${1:-Hello, I am a talking head.}
out=${2:-talkinghead.mp4}
gst-launch-1.0 -q talkinghead name=th database="$database" text="$text" \
  th.video ! queue ! videoconvert ! x264enc speed-preset=veryfast ! queue ! mp4mux name=mux ! filesink location="$out" \
  th.audio ! queue ! audioconvert ! audioresample ! avenc_aac ! queue ! mux.
