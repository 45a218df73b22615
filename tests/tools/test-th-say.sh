#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# th-say end to end on a small random speaker database: MP4, WebM, Matroska and MOV
# outputs with their durations checked by th-avcheck, and clear errors (message and
# nonzero exit) on bad input: no database file, empty text, an unknown output
# extension, caps that do not fit (gst-launch-1.0, th-test-launch), a database of another
# frame rate.
#   test-th-say.sh BUILD_ROOT SOURCE_ROOT
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/th-shell-env.sh" "$1"
say=$build/tools/th-say
text="Hello, my name is Bob. Maybe we will meet at the bus stop."

# The lines that expect an error run in th-test-launch, not gst-launch-1.0: 1.22 quits
# its main loop from its bus sync handler, so an error posted before that loop runs
# is lost and it waits forever (now and then under load: "units without a framerate"
# hung 3 times in 20 suite runs). They run with every main loop started 300 ms late
# (late-main-loop.c), which makes gst-launch-1.0 hang there every time.
launch=$build/tests/th-test-launch
late_loop=$build/tests/liblate-main-loop.so
expect_error () { # STATUS PATTERN DESCRIPTION...: expect with th-test-launch, main loops late
  local want=$1 pattern=$2
  shift 2
  LD_PRELOAD="${LD_PRELOAD:+$LD_PRELOAD }$late_loop" expect "$want" "$pattern" "$launch" "$@"
}

expect () { # STATUS PATTERN COMMAND...: exit status STATUS ('nonzero': any but 0), message
  local want=$1 pattern=$2 rc=0 err
  shift 2
  err=$(timeout -k 10 60 "$@" 2>&1) || rc=$?
  if [[ $want == nonzero ]]; then
    [[ $rc != 0 && $rc != 124 && $rc != 137 ]] || fail "$* exited $rc, expected an error ($err)"
  else
    [[ $rc == "$want" ]] || fail "$* exited $rc, expected $want ($err)"
  fi
  grep -q -- "$pattern" <<<"$err" || fail "$*: message “$err” lacks “$pattern”"
  echo "ok: $* -> $rc: $(grep -m1 -- "$pattern" <<<"$err")"
}

# durations FILE MAX_FRAMES: audio and video of FILE differ by at most MAX_FRAMES
durations () {
  local json diff frames
  [[ -s $1 ]] || fail "$1 missing or empty"
  json=$(avcheck_json "$1")
  frames=$(json_value "$json" video_frames)
  diff=$(json_value "$json" duration_diff_frames)
  [[ -n $frames && $frames -gt 25 ]] || fail "$1: ${frames:-no} frames ($json)"
  awk -v d="$diff" -v m="$2" 'BEGIN { exit !(d <= m && -d <= m) }' ||
    fail "$1: audio and video differ by $diff frames (at most $2) ($json)"
  echo "ok: $1: $frames frames, audio - video = $diff frames"
}

for ext in webm mkv mp4 mov; do
  out=$("$say" "$text" --database "$TH_DATABASE" -o "$dir/out.$ext")
  [[ $out == "$dir/out.$ext" ]] || fail "th-say printed “$out”, not the output file"
done
durations "$dir/out.webm" 1
durations "$dir/out.mkv" 1
# MP4 carries Opus (mp4mux 1.22 would leave AAC's encoder delay in, 1.16 frames)
durations "$dir/out.mp4" 1
# MOV carries PCM (qtmux has the AAC delay too and no Opus)
durations "$dir/out.mov" 1

# a database at 30 fps: everything follows its rate
python3 - "$TH_DATABASE" "$dir/random30.thdb" <<'EOF'
import struct, sys, zlib
# header: fps_n at byte 116, the CRC-32 of bytes 0-187 at 188 (docs/database-format.md)
b = bytearray(open(sys.argv[1], "rb").read())
struct.pack_into("<I", b, 116, 30)
struct.pack_into("<I", b, 188, zlib.crc32(bytes(b[:188])) & 0xffffffff)
open(sys.argv[2], "wb").write(b)
EOF
"$say" "Hello there" --database "$dir/random30.thdb" -o "$dir/out30.webm" >/dev/null
json=$(avcheck_json "$dir/out30.webm")
[[ $(json_value "$json" fps) == 30* ]] || fail "a 30 fps database did not give 30 fps video ($json)"
[[ $(json_value "$json" duration_ok) == true ]] || fail "30 fps: durations ($json)"
echo "ok: a 30 fps database gives 30 fps video"
# ... and forced to another rate, unitselect refuses with a clear error
tg=$2/tests/fixtures/formats/textgrid/mfa-words-and-ipa-phones.TextGrid
expect_error 1 "recorded at 30/1 fps, but downstream wants 25/1" phonemesrc location="$tg" name=p \
  p.phonemes ! unitselect database="$dir/random30.thdb" ! application/x-th-mouth-units,framerate=25/1 ! fakesink \
  p.audio ! fakesink

# bad input
expect 1 "does not exist" "$say" "Hello" --database "$dir/missing.thdb" -o "$dir/x.mp4"
expect 2 "text is empty" "$say" "   " --database "$TH_DATABASE" -o "$dir/x.mp4"
expect 2 "no text given" "$say" --database "$TH_DATABASE" -o "$dir/x.mp4"
expect 2 "Unknown output format" "$say" "Hello" --database "$TH_DATABASE" -o "$dir/x.avi"
expect 2 "give an output file" "$say" "Hello" --database "$TH_DATABASE"
head -c 3000 "$TH_DATABASE" >"$dir/short.thdb"
# a damaged database: exit 1 with the element's message
expect 1 "Could not open the speaker database" "$say" "Hello" --database "$dir/short.thdb" -o "$dir/x.webm"
[[ ! -s $dir/x.webm ]] || fail "a truncated database made a video"
# caps that do not fit: GRAY8 into mouthcompositor (a link error while parsing: gst-launch-1.0
# exits before its main loop)
expect nonzero "can't handle caps" gst-launch-1.0 videotestsrc num-buffers=10 \
  ! video/x-raw,format=GRAY8,width=320,height=240 ! m.video \
  mouthcompositor name=m database="$TH_DATABASE" mouth-x=160 mouth-y=180 mouth-width=80 ! fakesink \
  phonemesrc text=Hi name=p p.phonemes ! unitselect database="$TH_DATABASE" ! m.units p.audio ! fakesink
# ... and units without a framerate
expect_error 1 "without a framerate" videotestsrc num-buffers=10 \
  ! video/x-raw,format=I420,width=320,height=240 ! m.video \
  mouthcompositor name=m database="$TH_DATABASE" mouth-x=160 mouth-y=180 mouth-width=80 ! fakesink \
  phonemesrc text=Hi name=p p.phonemes ! unitselect database="$TH_DATABASE" ! capssetter replace=true \
  caps=application/x-th-mouth-units ! m.units p.audio ! fakesink
# th-avcheck on bad input
expect 2 "no such file" "$build/tools/th-avcheck" "$dir/missing.mp4"
expect 2 "empty" "$build/tools/th-avcheck" "$dir/out.webm" --text " "
echo "all th-say checks ok"
