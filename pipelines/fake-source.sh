#!/usr/bin/env bash
# Test pipeline with fake sources: a phoneme file drives the mouth, videotestsrc is
# the background (placement from mouthcompositor's properties), audiotestsrc stands
# in for the speech. No TTS, no real speaker needed.
#   pipelines/fake-source.sh speech.TextGrid [out.mkv]
set -euo pipefail
source "$(dirname "$0")/common.sh"
phonemes=${1:-$top/tests/fixtures/formats/textgrid/mfa-words-and-ipa-phones.TextGrid}
out=${2:-}
sink="fakesink"
[[ -n $out ]] && sink="x264enc speed-preset=ultrafast ! matroskamux ! filesink location=$out"
gst-launch-1.0 -q phonemesrc location="$phonemes" name=p \
  p.phonemes ! unitselect database="$database" ! m.units \
  videotestsrc pattern=smpte num-buffers=250 ! video/x-raw,format=I420,width=640,height=480,framerate=25/1 ! m.video \
  mouthcompositor name=m database="$database" mouth-x=320 mouth-y=360 mouth-width=160 ! videoconvert ! $sink \
  p.audio ! fakesink
