# SPDX-License-Identifier: LGPL-2.1-or-later
# Sourced by the shell tests that run GStreamer pipelines (test-pipelines.sh,
# test-th-say.sh): a private registry, our plugin, a small random speaker database,
# and what a sanitizer build needs.
#   source th-shell-env.sh BUILD_ROOT
# Sets: build (the build root), dir (a temporary folder, removed at exit), TH_BUILD,
# TH_DATABASE (random, 300 units), fail, count_buffers, avcheck_json, json_value.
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
