#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Text to RTP on 127.0.0.1: H.264 on port 5000, Opus on port 5002 (pipelines/rtp-receive.sh
# plays it). Live: the talking head says the text, then keeps streaming (silence and
# the resting face, paced by the clock) until Ctrl-C, or for DURATION seconds; either
# way it ends with EOS.
#   pipelines/rtp-send.sh "Hello over RTP" [HOST]
#   DURATION=10 pipelines/rtp-send.sh "Hello over RTP"
# VIDEO_PORT / AUDIO_PORT replace the ports (the test picks free ones).
set -euo pipefail
source "$(dirname "$0")/common.sh"
text=${1:-Hello over RTP.}
host=${2:-127.0.0.1}
# timeout(1) only when DURATION is set; SIGINT makes gst-launch -e send EOS. One
# SIGINT: --foreground signals gst-launch alone, not its process group as well (a
# second SIGINT while it waits for the EOS aborts it with exit 130)
stop=()
[[ -n ${DURATION:-} ]] && stop=(timeout --foreground --preserve-status -s INT "$DURATION")
"${stop[@]}" gst-launch-1.0 -q -e talkinghead name=th database="$database" text="$text" is-live=true \
  th.video ! queue ! videoconvert ! x264enc tune=zerolatency speed-preset=ultrafast key-int-max=25 ! rtph264pay config-interval=1 pt=96 ! udpsink host="$host" port="${VIDEO_PORT:-5000}" \
  th.audio ! queue ! audioconvert ! audioresample ! audio/x-raw,rate=48000 ! opusenc ! rtpopuspay pt=97 ! udpsink host="$host" port="${AUDIO_PORT:-5002}"
