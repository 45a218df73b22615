#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Runs every example in pipelines/ as it stands, on a small random speaker database,
# and checks what each produced: exit status 0, a non-empty file, video frames and
# audio (th-avcheck, gst-launch-1.0 decoding), MP4 that ffmpeg decodes completely.
#   test-pipelines.sh BUILD_ROOT SOURCE_ROOT
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/th-shell-env.sh" "$1"
pipelines=$2/pipelines
text="Hello, I am a talking head."
command -v ffmpeg >/dev/null || fail "ffmpeg missing (Debian package ffmpeg, scripts/debian-packages.txt)"

# check_av FILE MIN_FRAMES: decodable, video frames and audio, durations within a frame
check_av () {
  local f=$1 min=$2 json frames audio ok
  [[ -s $f ]] || fail "$f is missing or empty"
  json=$(avcheck_json "$f")
  frames=$(json_value "$json" video_frames)
  audio=$(json_value "$json" audio_s)
  ok=$(json_value "$json" duration_ok)
  [[ -n $frames && $frames -ge $min ]] || fail "$f: ${frames:-no} video frames, wanted >= $min ($json)"
  awk -v a="${audio:-0}" 'BEGIN { exit !(a > 0.2) }' || fail "$f: ${audio:-no} s of audio"
  echo "$f: $frames frames, $audio s of audio, durations within a frame: $ok"
  [[ ${3:-} == no-duration ]] || [[ $ok == true ]] || fail "$f: audio and video durations differ by more than a frame ($json)"
}

# every script is covered: a new one must be added here
for s in "$pipelines"/*.sh; do
  case $(basename "$s") in
    common.sh | file.sh | window.sh | fake-source.sh | live-stdin.sh | rtp-send.sh | rtp-receive.sh) ;;
    *) fail "pipelines/$(basename "$s") is not run by this test" ;;
  esac
done

# file.sh: MP4, H.264 + Opus (AAC's encoder delay, 1.16 frames, would stay in)
bash "$pipelines/file.sh" "$text" "$dir/file.mp4"
check_av "$dir/file.mp4" 25

# MP4 as ffmpeg (and browsers) decode it: mp4mux 1.22 writes the Opus header
# byte-swapped and ffmpeg dropped the first 0.3 s; mp4opusfix repairs it in
# file.sh and in the talkinghead example, so the audio ffmpeg decodes lasts the
# video within a frame
within_frame "$dir/file.mp4"
timeout -k 10 60 gst-launch-1.0 -q -e talkinghead name=th database="$TH_DATABASE" text="$text" \
  th.video ! queue ! videoconvert ! x264enc ! mp4mux name=mux ! mp4opusfix ! filesink location="$dir/bin.mp4" \
  th.audio ! queue ! audioconvert ! audioresample ! opusenc ! mux. || fail "the talkinghead MP4 example: exit $?"
within_frame "$dir/bin.mp4"

# the talkinghead bin on speech of another TTS 10 s longer than its timing, with
# x264enc's lookahead (1.6 s: more than the queue before the muxer holds of the
# audio), and on a timing file without audio: both end, the streams together
timeout -k 10 60 gst-launch-1.0 -q audiotestsrc wave=sine volume=0.3 samplesperbuffer=2205 num-buffers=130 ! \
  audio/x-raw,rate=22050,channels=1 ! wavenc ! filesink location="$dir/13s.wav"
grid=$2/tests/fixtures/grid/bbaf2n.align   # 2.98 s
timeout -k 10 60 gst-launch-1.0 -q -e talkinghead name=th database="$TH_DATABASE" location="$grid" \
  audio-location="$dir/13s.wav" th.video ! queue ! videoconvert ! x264enc ! mp4mux name=mux ! mp4opusfix ! \
  filesink location="$dir/longer.mp4" th.audio ! queue ! audioconvert ! audioresample ! opusenc ! mux. ||
  fail "talkinghead, audio 10 s longer than its timing, to MP4: exit $? (hung?)"
within_frame "$dir/longer.mp4"
v=$(video_seconds "$dir/longer.mp4")
awk -v v="$v" 'BEGIN { exit !(v > 12.9) }' || fail "audio 10 s longer: the video lasts only $v s"
timeout -k 10 60 gst-launch-1.0 -q -e talkinghead name=th database="$TH_DATABASE" location="$grid" \
  th.video ! queue ! videoconvert ! x264enc ! matroskamux name=mux ! filesink location="$dir/no-audio.mkv" \
  th.audio ! queue ! audioconvert ! audioresample ! opusenc ! mux. ||
  fail "talkinghead, a timing file without audio: exit $? (hung in PAUSED?)"
within_frame "$dir/no-audio.mkv"

# window.sh with fake sinks
VIDEOSINK=fakesink AUDIOSINK=fakesink bash "$pipelines/window.sh" "$text"
echo "window.sh: ok"

# fake-source.sh: videotestsrc background, a TextGrid's phonemes (1.36 s: 34 frames)
bash "$pipelines/fake-source.sh" "$2/tests/fixtures/formats/textgrid/mfa-words-and-ipa-phones.TextGrid" \
  "$dir/fake.mkv"
[[ -s $dir/fake.mkv ]] || fail "fake-source.sh wrote nothing"
n=$(count_buffers "$dir/fake.mkv" video/x-raw)
[[ $n -eq 34 ]] || fail "fake-source.sh: $n frames, wanted 34 (1.358685 s at 25 fps)"
echo "fake-source.sh: $n frames"
# the audiotestsrc beep its header promises (1 s), padded with silence to the video's
# end: 1.36 s of 44.1 kHz mono S16 (th-avcheck needs the database's background size)
timeout -k 10 60 gst-launch-1.0 -q filesrc location="$dir/fake.mkv" ! decodebin ! audioconvert ! \
  audio/x-raw,format=S16LE,rate=44100,channels=1 ! wavenc ! filesink location="$dir/fake.wav"
bytes=$(stat -c %s "$dir/fake.wav")
awk -v b="$bytes" 'BEGIN { s = (b - 44) / 88200; exit !(s > 1.34 && s < 1.40) }' ||
  fail "fake-source.sh: $bytes bytes of WAV, not 1.36 s of audio"
echo "fake-source.sh: audio $(( (bytes - 44) / 882 )) centiseconds"
bash "$pipelines/fake-source.sh" >/dev/null   # defaults: the fixture into fakesink

# live-stdin.sh: two lines, recorded. The durations hold to a frame on a slow
# machine too (the sanitizers): avsync starts the video where the audio starts,
# though the live sources start at different running times
printf 'Hello\nBye\n' | bash "$pipelines/live-stdin.sh" -o "$dir/live.mkv" >/dev/null
check_av "$dir/live.mkv" 10

# live-stdin.sh from a FIFO as its header shows it: one writer held open across two
# lines 3 s apart; the head speaks both (it would end after the first echo if each
# echo opened the FIFO itself) and ends when the writer closes
mkfifo "$dir/say"
bash "$pipelines/live-stdin.sh" -o "$dir/fifo.mkv" < "$dir/say" >/dev/null &
speaker=$!
exec 3> "$dir/say"
echo "Hi" >&3
sleep 3
echo "Still here." >&3
exec 3>&-
wait "$speaker" || fail "live-stdin.sh from a FIFO failed"
check_av "$dir/fifo.mkv" 75   # both lines: more than the 3 s between them

# The pipeline of the element docs as written: two branches, no queues, sinks that
# sync; phonemesrc's pads each have a thread, so both sinks preroll and it ends
for sync in false true; do
  timeout -k 10 60 gst-launch-1.0 -q phonemesrc text="$text" name=p \
    p.phonemes ! unitselect database="$TH_DATABASE" ! fakesink sync=$sync \
    p.audio ! fakesink sync=$sync || fail "phonemesrc ! unitselect without queues (sync=$sync): exit $?"
done
echo "phonemesrc without queues: ok"

# RTP on loopback: the receiver records, the sender sends. Free ports (a test run
# beside another one must not receive its stream).
free_port_pair () {
  python3 - <<'EOF'
import random, socket
for _ in range(200):
    p = random.randrange(20000, 60000, 2)
    try:
        socks = []
        for q in (p, p + 2):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.bind(("0.0.0.0", q))
            socks.append(s)
        print(p)
        break
    except OSError:
        pass
    finally:
        for s in socks:
            s.close()
EOF
}
port=$(free_port_pair)
[[ -n $port ]] || fail "no free UDP ports"
export VIDEO_PORT=$port AUDIO_PORT=$((port + 2))
# the receiver runs for TIMEOUT seconds: the sender's 2 s of speech in real time,
# plus start-up (a sanitizer build is slower)
timeout_s=12
[[ -z $asan_libs ]] || timeout_s=25
OUT=$dir/rtp.mkv TIMEOUT=$timeout_s bash "$pipelines/rtp-receive.sh" &
receiver=$!
sleep 1
# live: it streams on after its 2 s of speech, until DURATION ends it with EOS
DURATION=8 bash "$pipelines/rtp-send.sh" "Hello over RTP, on the loopback." 127.0.0.1 ||
  fail "rtp-send.sh: exit $?"
wait "$receiver" || fail "rtp-receive.sh failed"
# the receiver is stopped by timeout(1): the file is not finalized, but playable;
# the first frames may be lost before the first key frame reached it. More than the
# speech's 2 s (50 frames): the live sender kept time after it
check_av "$dir/rtp.mkv" 60 no-duration
echo "all pipelines ok"
