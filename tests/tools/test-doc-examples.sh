#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Runs every gst-launch-1.0 example of the elements' gtk-doc blocks
# (/** SECTION:element-NAME ... */ in plugins/*.c) as written, in a folder that has
# what they name: speaker.thdb (a random database), speech.TextGrid, hello.wav,
# tests/ (the project's), and the default speaker in the cache (a random database
# under its name: the talkinghead examples use it). Without a display or a sound
# card, autovideosink and autoaudiosink fall back to fakesink (the window and
# audio sinks are ranked out: DirectFB would crash). Examples that end, must end
# with exit 0; live ones are stopped after a while and must have reached PLAYING.
#   test-doc-examples.sh BUILD_ROOT SOURCE_ROOT
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/th-shell-env.sh" "$1"
src=$2

work=$dir/examples
mkdir -p "$work" "$TH_CACHE_DIR"
cp "$TH_DATABASE" "$work/speaker.thdb"
cp "$src/tests/fixtures/formats/textgrid/mfa-words-and-ipa-phones.TextGrid" "$work/speech.TextGrid"
ln -s "$src/tests" "$work/tests"
version=$(awk '/#define TH_SYNTH_MODEL_VERSION/ { print $3 }' "$src/lib/th-synth-version.h")
cp "$TH_DATABASE" "$TH_CACHE_DIR/default-speaker-$version.thdb"
gst-launch-1.0 -q audiotestsrc num-buffers=20 ! audio/x-raw,rate=22050,channels=1 ! wavenc ! \
  filesink location="$work/hello.wav"

ranked_out=""
for sink in dfbvideosink ximagesink xvimagesink glimagesink waylandsink gtkwaylandsink kmssink fbdevsink \
    gtksink gtkglsink vulkansink aasink cacasink v4l2sink sdlvideosink pulsesink alsasink \
    jackaudiosink osssink oss4sink openalsink a2dpsink pipewiresink; do
  ranked_out+="${ranked_out:+,}$sink:NONE"
done
export GST_PLUGIN_FEATURE_RANK=$ranked_out

# the examples: lines " * gst-launch-1.0 ..." inside the SECTION blocks
examples=$dir/examples.txt
for f in "$src"/plugins/*.c; do
  awk -v file="$(basename "$f")" '
    /^\/\*\*$/ { doc = 1; next }
    doc && /SECTION:element-/ { section = 1 }
    doc && /\*\// { doc = 0; section = 0 }
    section && /^ \* gst-launch-1\.0 / { sub(/^ \* /, ""); print file "\t" $0 }
  ' "$f"
done > "$examples"
n=$(wc -l < "$examples")
# every element documents itself with examples: at least two per element
[[ $n -ge 12 ]] || fail "only $n gst-launch examples in SECTION blocks (gtk-doc /** comments)"

i=0
while IFS=$'\t' read -r file line; do
  i=$((i + 1))
  out=$dir/example-$i.log
  rc=0
  limit=60
  [[ $line == *is-live=true* ]] && limit=10
  (cd "$work" && timeout -s INT "$limit" bash -c "$line" > "$out" 2>&1) || rc=$?
  if [[ $rc -ne 0 ]]; then
    # a live example runs until stopped: it must have been playing
    if [[ $line == *is-live=true* ]] && grep -q "Setting pipeline to PLAYING" "$out" &&
        ! grep -q "^ERROR" "$out"; then
      echo "ok $i ($file, live, stopped): $line"
      continue
    fi
    cat "$out" >&2
    fail "$file example $i exits $rc: $line"
  fi
  grep -q "^ERROR" "$out" && { cat "$out" >&2; fail "$file example $i: an error: $line"; }
  echo "ok $i ($file): $line"
done < "$examples"
echo "all $n examples ran"

# talkinghead without a database and no default speaker made: an error that says what to do
msg=$(TH_CACHE_DIR=$dir/empty-cache gst-launch-1.0 talkinghead name=th text=Hi th.video ! fakesink \
  th.audio ! fakesink 2>&1) && fail "talkinghead ran without any database"
grep -q "th-say --default-speaker" <<< "$msg" || fail "talkinghead without a database: $msg"
echo "talkinghead without a default speaker: ok"
