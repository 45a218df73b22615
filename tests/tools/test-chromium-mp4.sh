#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# th-say's default output (MP4: H.264 + Opus) as a browser plays it: headless
# Chromium plays it in a <video> element to its end and decodes its audio (Web
# Audio); what it plays and decodes lasts what ffmpeg decodes, within a frame.
# The control: the same file with the Opus header byte-swapped back as mp4mux
# 1.22 writes it loses the first 0.3 s of audio in Chromium, so the check can
# fail. Skips (77) without chromium, chromium-driver or python3-selenium.
#   test-chromium-mp4.sh BUILD_ROOT
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [[ ! -x /usr/bin/chromium || ! -x /usr/bin/chromedriver ]] ||
    ! /usr/bin/python3 -c 'import selenium' 2>/dev/null; then
  echo "skip: chromium, chromium-driver or python3-selenium is not installed (scripts/debian-packages.txt)"
  exit 77
fi
source "$here/th-shell-env.sh" "$1"
command -v ffmpeg >/dev/null || fail "ffmpeg missing (Debian package ffmpeg, scripts/debian-packages.txt)"
# chromium's profile and caches stay in the test's folder
export HOME=$dir XDG_CONFIG_HOME=$dir/config XDG_CACHE_HOME=$dir/cache

"$build/tools/th-say" "Hello, my name is Bob. Maybe we will meet at the bus stop." \
  --database "$TH_DATABASE" -o "$dir/say.mp4" >/dev/null
python3 - "$dir/say.mp4" "$dir/swapped.mp4" <<'EOF'
import sys
# the dOps fields (PreSkip 16, InputSampleRate 32, OutputGain 16) little-endian again
b = bytearray(open(sys.argv[1], "rb").read())
i = b.find(b"dOps")
assert i > 0, "no Opus header in th-say's MP4"
p = i + 4
for a, n in ((p + 2, 2), (p + 4, 4), (p + 8, 2)):
    b[a:a + n] = b[a:a + n][::-1]
open(sys.argv[2], "wb").write(b)
EOF

rc=0
# (not with a sanitizer build's runtime preloaded: chromedriver aborts)
played=$(env -u LD_PRELOAD -u ASAN_OPTIONS -u UBSAN_OPTIONS timeout -k 10 170 /usr/bin/python3 \
  "$here/chromium-play.py" "$dir/say.mp4" "$dir/swapped.mp4") || rc=$?
[[ $rc == 77 ]] && exit 77
[[ $rc == 0 ]] || fail "chromium did not play the files to their end (exit $rc): $played"
echo "$played"
frames=$(ffprobe -v error -select_streams v:0 -count_packets -show_entries stream=nb_read_packets \
  -of csv=p=0 "$dir/say.mp4")
python3 - "$played" "$(ffmpeg_audio "$dir/say.mp4")" "$(video_seconds "$dir/say.mp4")" "$frames" <<'EOF'
import json, sys
lines = [json.loads(l) for l in sys.argv[1].splitlines() if l.strip()]
good, swapped = lines
audio, video, frames = float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
frame = 0.04
def check(ok, what):
    if not ok:
        sys.exit("FAIL: " + what)
check(good.get("ended"), "say.mp4 did not play to its end")
check(abs(good["played_s"] - video) < frame, "played %.3f s of %.3f s of video" % (good["played_s"], video))
check(abs(good["frames"] - frames) <= 1, "chromium decoded %d frames of %d" % (good["frames"], frames))
check(good["audio_bytes"] > 0, "chromium decoded no audio while playing")
check(abs(good["decoded_audio_s"] - audio) < frame,
      "chromium decodes %.3f s of audio, ffmpeg %.3f s" % (good["decoded_audio_s"], audio))
check(abs(good["decoded_audio_s"] - video) < frame,
      "chromium decodes %.3f s of audio under %.3f s of video" % (good["decoded_audio_s"], video))
check(swapped["decoded_audio_s"] < audio - 0.2,
      "the control (byte-swapped Opus header) decodes %.3f s: the check cannot tell" % swapped["decoded_audio_s"])
print("ok: chromium played %.3f s (%d frames) and decodes %.3f s of audio (ffmpeg: %.3f s, video %.3f s); "
      "byte-swapped header: %.3f s" % (good["played_s"], good["frames"], good["decoded_audio_s"], audio,
                                       video, swapped["decoded_audio_s"]))
EOF
