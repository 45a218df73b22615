#!/usr/bin/env bash
# Text to RTP on 127.0.0.1: H.264 on port 5000, Opus on port 5002 (pipelines/rtp-receive.sh
# plays it). Live: the head keeps time between utterances.
#   pipelines/rtp-send.sh "Hello over RTP" [HOST]
# VIDEO_PORT / AUDIO_PORT replace the ports (the test picks free ones).
set -euo pipefail
source "$(dirname "$0")/common.sh"
text=${1:-Hello over RTP.}
host=${2:-127.0.0.1}
gst-launch-1.0 -q -e talkinghead name=th database="$database" text="$text" \
  th.video ! queue ! videoconvert ! x264enc tune=zerolatency speed-preset=ultrafast key-int-max=25 ! rtph264pay config-interval=1 pt=96 ! udpsink host="$host" port="${VIDEO_PORT:-5000}" \
  th.audio ! queue ! audioconvert ! audioresample ! audio/x-raw,rate=48000 ! opusenc ! rtpopuspay pt=97 ! udpsink host="$host" port="${AUDIO_PORT:-5002}"
