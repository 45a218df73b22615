#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Receives pipelines/rtp-send.sh: shows it, or with OUT records it to a Matroska file.
#   pipelines/rtp-receive.sh            # window + speakers
#   OUT=received.mkv TIMEOUT=10 pipelines/rtp-receive.sh
# VIDEO_PORT / AUDIO_PORT replace the ports 5000 / 5002.
set -euo pipefail
source "$(dirname "$0")/common.sh" 2>/dev/null || true
vcaps='application/x-rtp,media=video,clock-rate=90000,encoding-name=H264,payload=96'
acaps='application/x-rtp,media=audio,clock-rate=48000,encoding-name=OPUS,payload=97'
if [[ -n ${OUT:-} ]]; then
  # stops after TIMEOUT seconds; SIGINT lets gst-launch -e finish the file
  timeout -s INT "${TIMEOUT:-30}" gst-launch-1.0 -q -e \
    udpsrc port="${VIDEO_PORT:-5000}" caps="$vcaps" timeout=3000000000 ! rtpjitterbuffer ! rtph264depay ! h264parse ! queue ! mux. \
    udpsrc port="${AUDIO_PORT:-5002}" caps="$acaps" ! rtpjitterbuffer ! rtpopusdepay ! opusparse ! queue ! mux. \
    matroskamux name=mux ! filesink location="$OUT" || true
else
  gst-launch-1.0 udpsrc port="${VIDEO_PORT:-5000}" caps="$vcaps" ! rtpjitterbuffer ! rtph264depay ! avdec_h264 ! videoconvert ! autovideosink \
    udpsrc port="${AUDIO_PORT:-5002}" caps="$acaps" ! rtpjitterbuffer ! rtpopusdepay ! opusdec ! audioconvert ! autoaudiosink
fi
