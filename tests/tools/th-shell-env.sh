# SPDX-License-Identifier: LGPL-2.1-or-later
# Sourced by the shell tests that run GStreamer pipelines (test-pipelines.sh,
# test-th-say.sh): a private registry, our plugin, a small random speaker database,
# and what a sanitizer build needs.
#   source th-shell-env.sh BUILD_ROOT
# Sets: build (the build root), dir (a temporary folder, removed at exit), TH_BUILD,
# TH_DATABASE (random, 300 units), fail, count_buffers, avcheck_json, json_value,
# ffmpeg_audio, video_seconds, within_frame.
build=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
export TH_BUILD=$build
export GST_PLUGIN_PATH_1_0=$build/plugins GST_PLUGIN_PATH=$build/plugins
export GST_REGISTRY_1_0=$dir/registry.bin GST_REGISTRY=$dir/registry.bin
# never the 70 s default speaker: a random database of 300 units
export TH_CACHE_DIR=$dir/cache
"$build/tools/th-db" make-random "$dir/random.thdb" --units 300 >/dev/null
export TH_DATABASE=$dir/random.thdb

# A sanitizer build's plugin loads into gst-launch-1.0 (not instrumented) only with the
# runtime preloaded; GStreamer and the system plugins never free what they keep, so
# leak detection is off here (as for the element tests); ASan and UBSan errors still
# abort.
asan_libs=$(ldd "$build/plugins/libgsttalkinghead.so" | awk '/lib(a|ub)san/ { print $3 }' | tr '\n' ' ')
if [[ -n $asan_libs ]]; then
  export LD_PRELOAD="$asan_libs"
  export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:verify_asan_link_order=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export GST_REGISTRY_FORK=no
fi

fail () { echo "FAIL: $*" >&2; exit 1; }

# count_buffers FILE CAPS: the number of decoded buffers of the stream CAPS matches
# (video/x-raw: frames)
count_buffers () {
  gst-launch-1.0 -v filesrc location="$1" ! decodebin ! "$2" ! fakesink silent=false sync=false 2>&1 |
    grep -c 'last-message = chain' || true
}

# avcheck_json FILE: th-avcheck --json on FILE (mouth images from the database's
# placement: the random speaker's drawn face is no face for Haar)
avcheck_json () {
  "$build/tools/th-avcheck" "$1" --json --database "$TH_DATABASE" --mouth-source database || true
}
json_value () { # JSON KEY: the value of a top-level number or boolean member
  sed -n "s/^ *\"$2\" *: *\([^,]*\),\{0,1\} *$/\1/p" <<<"$1"
}

# ffmpeg_audio FILE: seconds of audio ffmpeg decodes from FILE (fails on a bad file)
ffmpeg_audio () {
  ffmpeg -v error -i "$1" -f wav -y "$dir/decoded.wav" || fail "ffmpeg cannot decode $1"
  python3 -c 'import sys, wave; w = wave.open(sys.argv[1]); print(w.getnframes() / w.getframerate())' "$dir/decoded.wav"
}
# video_seconds FILE: frames / frame rate (Matroska streams carry no duration)
video_seconds () {
  ffprobe -v error -select_streams v:0 -count_packets \
    -show_entries stream=nb_read_packets,r_frame_rate -of csv=p=0 "$1" |
    awk -F, '{ split($1, r, "/"); printf "%.4f\n", $2 * r[2] / r[1] }'
}
# within_frame FILE: ffmpeg's audio lasts as long as the video, within 1 frame (40 ms)
within_frame () {
  local a v
  a=$(ffmpeg_audio "$1")
  v=$(video_seconds "$1")
  awk -v a="$a" -v v="$v" 'BEGIN { d = a - v; exit !(v > 0.5 && d < 0.04 && -d < 0.04) }' ||
    fail "$1: ffmpeg decodes $a s of audio, the video lasts $v s"
  echo "ok: $1: ffmpeg audio $a s, video $v s"
}
