#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# The main command's speed: th-say on an ~8 s text into MP4, against x264 encoding th-say's
# own frames alone with th-say's settings (the limit: encoding has to happen), measured in
# the same run, and where th-say's CPU time goes, stage by stage:
#
#   tools/bench-say.sh [BUILD_DIR] [--size WxH] [--runs N] [--cpus LIST] [-- th-say options]
#
# Without --size the default speaker (640x480) speaks. --size 1280x720 (or 1920x1080) makes
# a synthetic speaker of that size once (th-record-synthetic -W -H, 8 sentences, then
# th-build-db; a few minutes) into the speaker cache, as th-say's default speaker is:
# $TH_CACHE_DIR, else $XDG_CACHE_HOME/talkinghead, named by size and renderer version.
# Each pipeline runs --runs times (default 3) and the medians are printed; the process
# runs on the CPUs of --cpus (default 0,1: the 2 cores the figures are quoted for).
#
# The stages are pipelines that each add one part to the one before (gst-launch-1.0, all
# sinks unsynchronized); the differences of their CPU times (user + system, all threads)
# are the parts' costs:
#   TTS             phonemesrc (espeak-ng): audio and phonemes
#   unit selection  + unitselect
#   head            talkinghead in I420, as th-say negotiates it: + speakersrc (background
#                   frames, decoded and converted once each), mouth decoding,
#                   mouthcompositor, avsync, the bin's queues
#   conversion      + videoconvert (th-say's; passes I420 through)
#   encoding        + x264enc and opusenc, th-say's settings
#   mux + file      th-say itself: + mp4mux, filesink, the Opus header repair
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=$top/build
if [[ $# -gt 0 && $1 != -* ]]; then build=$(cd "$1" && pwd); shift; fi
size="" runs=3 cpus=0,1
while [[ $# -gt 0 ]]; do
  case $1 in
    --size) size=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "bench-say: unknown option $1 (--size WxH, --runs N, --cpus LIST, -- th-say options)" >&2
       exit 2 ;;
  esac
done
if [[ -n $size && ! $size =~ ^[0-9]+x[0-9]+$ ]]; then
  echo "bench-say: --size wants WIDTHxHEIGHT, e.g. 1280x720 (got $size)" >&2
  exit 2
fi
if ! [[ $runs =~ ^[1-9][0-9]*$ ]]; then
  echo "bench-say: --runs wants a positive number (got $runs)" >&2
  exit 2
fi
export GST_PLUGIN_PATH=$build/plugins${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}
for tool in th-say th-record-synthetic th-build-db; do
  [[ -x $build/tools/$tool ]] || { echo "bench-say: $build/tools/$tool is not built" >&2; exit 1; }
done
text="The quick brown fox jumps over the lazy dog. Peter Piper picked a peck of pickled \
peppers. My mother bought me a bamboo basket, and maybe we will meet by the lamp post at \
the bus stop. Bring me the map, please."
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

# the speaker (made once, never timed)
if [[ -z $size ]]; then
  db=$("$build/tools/th-say" --default-speaker)
else
  cache=${TH_CACHE_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/talkinghead}
  version=$(sed -n 's/^#define TH_SYNTH_MODEL_VERSION \([0-9]*\).*/\1/p' "$top/lib/th-synth-version.h")
  db=$cache/bench-speaker-$size-$version.thdb
  if [[ ! -f $db ]]; then
    echo "bench-say: making the ${size} speaker once into $db (a few minutes)" >&2
    mkdir -p "$cache"
    "$build/tools/th-record-synthetic" -q -W "${size%x*}" -H "${size#*x}" -n 8 --out "$dir/rec" >&2
    "$build/tools/th-build-db" "$dir/rec" -o "$dir/speaker.thdb" >&2
    mv "$dir/speaker.thdb" "$db"
    rm -rf "$dir/rec"
  fi
fi

# CPU seconds (user + system of the command and its threads) and wall seconds of one run
measure () {
  local out
  out=$( { TIMEFORMAT='%R %U %S'; time taskset -c "$cpus" "$@" >/dev/null 2>"$dir/err"; } 2>&1 ) ||
    { echo "bench-say: failed: $*" >&2; cat "$dir/err" >&2; exit 1; }
  awk '{ printf "%.3f %.3f\n", $1, $2 + $3 }' <<<"$out"
}
median () { sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# the stages' pipelines, as gst-launch-1.0 arguments (one argument per word: the text is one)
sink=(fakesink sync=false)
x264=(x264enc speed-preset=veryfast tune=zerolatency key-int-max=50)
head=(talkinghead name=th "database=$db" "text=$text")
run_stage () {
  local video=(th.video ! video/x-raw,format=I420 ! queue) audio=(th.audio ! queue)
  case $1 in
    1tts) measure gst-launch-1.0 -q phonemesrc name=p "text=$text" p.audio ! queue ! "${sink[@]}" \
            p.phonemes ! queue ! "${sink[@]}" ;;
    2select) measure gst-launch-1.0 -q phonemesrc name=p "text=$text" p.audio ! queue ! "${sink[@]}" \
               p.phonemes ! queue ! unitselect "database=$db" ! "${sink[@]}" ;;
    3head) measure gst-launch-1.0 -q "${head[@]}" "${video[@]}" ! "${sink[@]}" \
             "${audio[@]}" ! "${sink[@]}" ;;
    4convert) measure gst-launch-1.0 -q "${head[@]}" "${video[@]}" ! videoconvert ! \
                video/x-raw,format=I420 ! "${sink[@]}" "${audio[@]}" ! "${sink[@]}" ;;
    5encode) measure gst-launch-1.0 -q "${head[@]}" "${video[@]}" ! videoconvert ! \
               video/x-raw,format=I420 ! "${x264[@]}" ! "${sink[@]}" "${audio[@]}" ! audioconvert ! \
               audioresample ! opusenc ! "${sink[@]}" ;;
    6say) measure "$build/tools/th-say" "$text" --database "$db" -o "$dir/run.mp4" "${say_options[@]}" ;;
    0alone) measure gst-launch-1.0 -q filesrc "location=$dir/frames.yuv" ! rawvideoparse \
              "width=$width" "height=$height" format=i420 framerate=25/1 ! "${x264[@]}" ! "${sink[@]}" ;;
  esac
}
say_options=("$@")

# th-say's own frames, raw, for the encoder alone
"$build/tools/th-say" "$text" --database "$db" -o "$dir/out.mp4" "$@" >/dev/null
gst-launch-1.0 -q filesrc location="$dir/out.mp4" ! qtdemux ! h264parse ! avdec_h264 ! \
  videoconvert ! video/x-raw,format=I420 ! filesink location="$dir/frames.yuv" >/dev/null
info=$(gst-discoverer-1.0 "$dir/out.mp4")
width=$(sed -n 's/^ *Width: //p' <<<"$info" | head -1)
height=$(sed -n 's/^ *Height: //p' <<<"$info" | head -1)
duration=$(sed -n 's/^ *Duration: \([0-9]*\):\([0-9]*\):\([0-9.]*\)$/\1 \2 \3/p' <<<"$info" |
           awk '{ print $1 * 3600 + $2 * 60 + $3 }')
frames=$(( $(stat -c %s "$dir/frames.yuv") / (width * height * 3 / 2) ))

# the runs, interleaved so that a change of the machine's load hits every pipeline alike
for ((r = 0; r < runs; r++)); do
  for k in 6say 0alone 1tts 2select 3head 4convert 5encode; do
    run_stage $k >>"$dir/$k"
  done
done
for f in 0alone 1tts 2select 3head 4convert 5encode 6say; do
  wall[${f:0:1}]=$(awk '{ print $1 }' "$dir/$f" | median)
  cpu[${f:0:1}]=$(awk '{ print $2 }' "$dir/$f" | median)
done

awk -v z="${width}x$height" -v n="$frames" -v d="$duration" -v runs="$runs" -v cpus="$cpus" \
    -v w0="${wall[0]}" -v w6="${wall[6]}" \
    -v c0="${cpu[0]}" -v c1="${cpu[1]}" -v c2="${cpu[2]}" -v c3="${cpu[3]}" -v c4="${cpu[4]}" \
    -v c5="${cpu[5]}" -v c6="${cpu[6]}" 'BEGIN {
  printf "th-say %s, %d frames, %.2f s of speech, medians of %d runs on CPUs %s\n", z, n, d, runs, cpus
  printf "  th-say:               %6.2f s wall, %6.2f s CPU: %5.1fx real time\n", w6, c6, d / w6
  printf "  x264 alone, its frames: %4.2f s wall, %6.2f s CPU: %5.1fx real time (the bound)\n", w0, c0, d / w0
  printf "  th-say / x264 alone:  %6.2fx the wall time, %.2fx the CPU time (goal: <= 1.2x)\n",
    w6 / w0, c6 / c0
  printf "  where th-say'\''s CPU goes (each stage minus the one before):\n"
  split("TTS (phonemesrc, espeak-ng)|unit selection|head: background, mouths, compositing, A/V sync|conversion (videoconvert)|encoding (x264, opus)|mux, file, header repair", name, "|")
  c[0] = 0; c[1] = c1; c[2] = c2; c[3] = c3; c[4] = c4; c[5] = c5; c[6] = c6
  for (i = 1; i <= 6; i++)
    printf "    %-48s %6.2f s %5.1f%%  %6.2f ms/frame\n", name[i], c[i] - c[i - 1],
      100 * (c[i] - c[i - 1]) / c6, 1000 * (c[i] - c[i - 1]) / n
  printf "    %-48s %6.2f s %5.1f%%\n", "of which not encoding (th-say minus x264 alone)", c6 - c0,
    100 * (c6 - c0) / c6
}'
