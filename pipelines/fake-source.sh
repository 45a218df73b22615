#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Test pipeline with fake sources: a phoneme file drives the mouth, videotestsrc is
# the background (placement from mouthcompositor's properties), and a 1 s beep of
# audiotestsrc stands in for the speech. avsync ends the two together: the beep is
# padded with silence to the end of the phonemes (or the last frame repeated, for a
# file shorter than 1 s). No TTS, no real speaker needed.
#   pipelines/fake-source.sh speech.TextGrid [out.mkv]
set -euo pipefail
source "$(dirname "$0")/common.sh"
phonemes=${1:-$top/tests/fixtures/formats/textgrid/mfa-words-and-ipa-phones.TextGrid}
out=${2:-}
vsink="fakesink" asink="fakesink" mux=""
if [[ -n $out ]]; then
  vsink="x264enc speed-preset=ultrafast ! queue ! mux."
  asink="flacenc ! queue ! mux."
  mux="matroskamux name=mux ! filesink location=$out"
fi
gst-launch-1.0 -q phonemesrc location="$phonemes" name=p \
  p.phonemes ! unitselect database="$database" ! m.units \
  videotestsrc pattern=smpte num-buffers=250 ! video/x-raw,format=I420,width=640,height=480,framerate=25/1 ! m.video \
  mouthcompositor name=m database="$database" mouth-x=320 mouth-y=360 mouth-width=160 ! av.vsink \
  audiotestsrc wave=sine freq=440 volume=0.3 samplesperbuffer=441 num-buffers=100 ! av.asink \
  avsync name=av av.vsrc ! videoconvert ! $vsink av.asrc ! audioconvert ! $asink $mux \
  p.audio ! fakesink
