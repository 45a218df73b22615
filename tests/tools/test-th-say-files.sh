#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# th-say's files as other players see them: every format's audio decoded by ffmpeg
# lasts the stream's duration within one frame (mp4mux 1.22's byte-swapped Opus
# header lost 0.3 s); interrupts ("/stop", SIGUSR1) and SIGINT/SIGTERM leave valid
# files; a failed run never touches an existing output; the speech of another TTS
# (--audio with --timing, --transcript or word-only marks), 10 s longer or 2 s
# shorter than its timing, never hangs, in any format.
#   test-th-say-files.sh BUILD_ROOT SOURCE_ROOT
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/th-shell-env.sh" "$1"
src=$2
say=$build/tools/th-say
db=$TH_DATABASE
command -v ffmpeg >/dev/null || fail "ffmpeg missing (Debian package ffmpeg, scripts/debian-packages.txt)"

text="Hello, my name is Bob. Maybe we will meet at the bus stop."
for ext in mp4 webm mkv mov; do
  "$say" "$text" --database "$db" -o "$dir/out.$ext" >/dev/null
  within_frame "$dir/out.$ext"
done

# a failed run leaves the existing output as it was, and no temporary
echo "keep me" >"$dir/keep.mp4"
python3 - "$db" "$dir/badbg.thdb" <<'EOF'
import struct, sys
# corrupt bytes at the end of the background frames (section 14, found in the
# section table: u32 count at 152, entries of 32 bytes from 192)
b = bytearray(open(sys.argv[1], "rb").read())
n = struct.unpack_from("<I", b, 152)[0]
for e in range(192, 192 + 32 * n, 32):
    kind, _, offset, size = struct.unpack_from("<IIQQ", b, e)
    if kind == 14:
        break
else:
    sys.exit("no background data section")
for i in range(offset + size - 3000, offset + size - 2000):
    b[i] ^= 0x5A
open(sys.argv[2], "wb").write(b)
EOF
rc=0
"$say" "$text" --database "$dir/badbg.thdb" -o "$dir/keep.mp4" 2>"$dir/err" >/dev/null || rc=$?
[[ $rc == 1 ]] || fail "a damaged background frame exited $rc: $(cat "$dir/err")"
grep -q "Damaged background frame" "$dir/err" || fail "no reason given: $(cat "$dir/err")"
[[ $(cat "$dir/keep.mp4") == "keep me" ]] || fail "a failed run changed the existing output"
! ls -a "$dir" | grep -q 'keep.mp4.tmp' || fail "a temporary was left: $(ls -a "$dir")"
echo "ok: a damaged background frame: exit 1, the existing file untouched, no temporary"

# live runs read from a FIFO held open on fd 3, so th-say is $! and nothing lingers
live_start () { # OUTPUT ARGS...: th-say --live ARGS -o OUTPUT in the background
  local out=$1
  shift
  rm -f "$dir/fifo"
  mkfifo "$dir/fifo"
  "$say" --live "$@" --database "$db" -o "$out" <"$dir/fifo" >/dev/null 2>"$dir/err" &
  pid=$!
  exec 3>"$dir/fifo"
}
live_end () { # the input ends; waits for th-say; sets rc
  exec 3>&-
  rc=0
  wait "$pid" || rc=$?
}

# SIGTERM (and SIGINT) in the middle of a file: EOS, a finished file with what was said
long="$text $text $text $text $text $text"
for sig in TERM INT; do
  live_start "$dir/sig$sig.mp4" "$long"
  sleep 2.5
  kill -"$sig" "$pid"
  live_end
  [[ $rc == $((128 + $(kill -l "$sig"))) ]] || fail "SIG$sig: exit $rc ($(cat "$dir/err"))"
  [[ -s $dir/sig$sig.mp4 ]] || fail "SIG$sig: no file ($(cat "$dir/err"))"
  within_frame "$dir/sig$sig.mp4"
done

# barge-in: "/stop" and SIGUSR1 in live mode drop what is being said and what was
# not said yet; Matroska lost its header at the first interrupt (the flush reached
# filesink, which truncates its file)
for ext in mkv webm; do
  live_start "$dir/stop.$ext"
  printf '%s\n' "$long" >&3
  sleep 1.2
  printf '/stop\nAnd now something else.\n' >&3
  sleep 0.5
  live_end
  [[ $rc == 0 ]] || fail "live /stop ($ext): exit $rc: $(cat "$dir/err")"
  ! grep -q "before segment" "$dir/err" || fail "data before a segment after /stop: $(cat "$dir/err")"
  a=$(ffmpeg_audio "$dir/stop.$ext")
  awk -v a="$a" 'BEGIN { exit !(a > 1.5 && a < 5) }' || fail "/stop ($ext): $a s (not interrupted?)"
  within_frame "$dir/stop.$ext"
done
live_start "$dir/usr1.mkv" "$long"
sleep 1.5
kill -USR1 "$pid"
sleep 0.5
live_end
[[ $rc == 0 ]] || fail "SIGUSR1: exit $rc: $(cat "$dir/err")"
a=$(ffmpeg_audio "$dir/usr1.mkv")
awk -v a="$a" 'BEGIN { exit !(a > 1.2 && a < 4) }' || fail "SIGUSR1: $a s of audio (not interrupted?)"
echo "ok: SIGUSR1 interrupts: $a s"

# the speech of another TTS: espeak's own audio as a WAV (4 s), aligned to its
# transcript, then 10 s longer and 2 s shorter than its timing, in every format
# (qtmux hung with the longer: avsync held the ended video back while the audio's
# thread waited in the full queue before the muxer, which waited for video)
said="Hello there, my name is Bob. I live in a small house near the bus stop."
timeout -k 10 60 gst-launch-1.0 -q phonemesrc text="$said" name=p p.audio ! \
  audioconvert ! wavenc ! filesink location="$dir/speech.wav" p.phonemes ! fakesink
"$build/tools/th-align" "$dir/speech.wav" -t "$said" -o "$dir/speech.TextGrid" >/dev/null
python3 - "$dir" <<'EOF'
import sys, wave
d = sys.argv[1]
w = wave.open(d + "/speech.wav"); p = w.getparams(); data = w.readframes(w.getnframes())
second = p.framerate * p.sampwidth * p.nchannels
assert len(data) > 3 * second, "the speech is too short to cut 2 s off"
for name, frames in (("longer", data + b"\0" * (10 * second)), ("shorter", data[: len(data) - 2 * second])):
    o = wave.open(d + "/speech-" + name + ".wav", "wb"); o.setparams(p); o.writeframes(frames); o.close()
EOF
"$say" --audio "$dir/speech.wav" --transcript "$said" --database "$db" -o "$dir/tr.mp4" >/dev/null
within_frame "$dir/tr.mp4"
for ext in mp4 mkv mov webm; do
  timeout -k 10 60 "$say" --audio "$dir/speech-longer.wav" --timing "$dir/speech.TextGrid" --database "$db" \
    -o "$dir/longer.$ext" >/dev/null || fail "audio 10 s longer than its timing ($ext) did not end"
  within_frame "$dir/longer.$ext"
  v=$(video_seconds "$dir/longer.$ext")
  awk -v v="$v" 'BEGIN { exit !(v > 13.8) }' || fail "audio 10 s longer ($ext): the video lasts only $v s"
  # the timing goes on past the audio's end: silence under the rest of it
  timeout -k 10 60 "$say" --audio "$dir/speech-shorter.wav" --timing "$dir/speech.TextGrid" --database "$db" \
    -o "$dir/shorter.$ext" >/dev/null || fail "audio 2 s shorter than its timing ($ext) did not end"
  within_frame "$dir/shorter.$ext"
  v=$(video_seconds "$dir/shorter.$ext")
  awk -v v="$v" 'BEGIN { exit !(v > 3.8) }' || fail "audio 2 s shorter ($ext): the video lasts only $v s"
done
# word-only marks (Polly word marks, as a voice agent gets them): phonemes aligned inside
python3 - "$dir/speech.TextGrid" "$dir/words.marks" <<'EOF'
import re, sys
# the word tier of the TextGrid as Polly word marks (time in ms, no visemes)
tg = open(sys.argv[1]).read()
words = tg[tg.index('name = "words"'):]
out = []
for xmin, text in re.findall(r'xmin = ([0-9.]+)\s+xmax = [0-9.]+\s+text = "([^"]*)"', words):
    if text.strip() and text not in ("_", "sil"):
        out.append('{"time":%d,"type":"word","start":0,"end":0,"value":"%s"}' % (float(xmin) * 1000, text))
open(sys.argv[2], "w").write("\n".join(out) + "\n")
EOF
[[ $(wc -l <"$dir/words.marks") -ge 5 ]] || fail "no word marks made: $(cat "$dir/words.marks")"
"$say" --audio "$dir/speech.wav" --timing "$dir/words.marks" --database "$db" -o "$dir/words.mkv" >/dev/null
within_frame "$dir/words.mkv"
echo "all th-say file checks ok"
