#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Builds the fuzz targets (fuzz/) in build-fuzz/, replays the seed corpus through every
# target, then (with clang's libFuzzer) fuzzes each one for a bounded time.
#   scripts/fuzz.sh                 corpus replay + 12 s per target (what CI runs)
#   scripts/fuzz.sh --seconds 600   longer runs; --runs N: N executions per target instead
#   scripts/fuzz.sh --replay-only   only the corpus replay
#   scripts/fuzz.sh --target fuzz-db --seconds 3600   one target
# Findings (crash-*, leak-*, timeout-* inputs) land in build-fuzz/findings/TARGET/; the
# script then exits 1. docs/fuzzing.md says more.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"

seconds=12 runs= replay_only=false only=
while [[ $# -gt 0 ]]; do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --replay-only) replay_only=true; shift ;;
    --target) only=$2; shift 2 ;;
    *) echo "fuzz.sh: unknown option $1 (see the head of $0)" >&2; exit 2 ;;
  esac
done

build=build-fuzz
if [[ ! -f $build/build.ninja ]]; then
  opts=(-Dfuzz=enabled -Dtests=disabled -Dbench=disabled -Dgstreamer=disabled
        -Despeak=disabled -Dosmesa=disabled -Dopencv=disabled -Dbuildtype=debugoptimized
        -Db_sanitize=address,undefined -Db_lundef=false)
  if command -v clang >/dev/null && command -v clang++ >/dev/null; then
    # coverage instrumentation of the whole library, so libFuzzer sees inside it
    CC=clang CXX=clang++ meson setup "$build" "${opts[@]}" \
      -Dc_args='-fsanitize=fuzzer-no-link -fno-sanitize-recover=undefined' \
      -Dcpp_args='-fsanitize=fuzzer-no-link -fno-sanitize-recover=undefined'
  else
    echo "fuzz.sh: no clang: standalone drivers, corpus replay only" >&2
    meson setup "$build" "${opts[@]}" -Dc_args=-fno-sanitize-recover=undefined
  fi
fi

mapfile -t targets < <(sed -n "s/^ *'\([a-z0-9-]*\)',\$/fuzz-timing-\1/p" fuzz/meson.build)
targets+=(fuzz-db fuzz-stream)
meson compile -C "$build" "${targets[@]}" fuzz-list-readers >/dev/null

# every reader of the library has its target (a new reader: one line in fuzz/meson.build)
missing=
for r in $("$build/fuzz/fuzz-list-readers"); do
  [[ " ${targets[*]} " == *" fuzz-timing-$r "* ]] || missing+=" $r"
done
if [[ -n $missing ]]; then
  echo "fuzz.sh: timing readers without a fuzz target:$missing (add them to fuzz_timing_readers in fuzz/meson.build)" >&2
  exit 1
fi

# seed corpus: tests/fixtures (timing files of every format, the reproducers of
# tests/fixtures/hostile, a small database, stream records)
seeds_of () {
  case $1 in
    fuzz-timing-*) echo tests/fixtures/timing tests/fixtures/formats tests/fixtures/grid tests/fixtures/hostile ;;
    fuzz-db) echo tests/fixtures/db ;;
    fuzz-stream) echo tests/fixtures/stream ;;
  esac
}

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
libfuzzer=false
[[ $(cat "$build/fuzz/driver.txt") == libfuzzer ]] && libfuzzer=true

status=0
for t in "${targets[@]}"; do
  [[ -z $only || $t == "$only" ]] || continue
  bin=$build/fuzz/$t
  seeds=$(seeds_of "$t")
  # 1. the corpus, always: every seed must pass. Files, not folders: given a folder
  # libFuzzer would fuzz and write its finds into it.
  mapfile -t files < <(find $seeds -type f | sort)
  if "$bin" "${files[@]}" >"$build/$t.replay.log" 2>&1; then
    echo "$t: corpus replayed (${#files[@]} files), no finding"
  else
    echo "FINDING in the corpus: $t (see $build/$t.replay.log)"
    status=1
    continue
  fi
  $libfuzzer && ! $replay_only || continue
  # 2. fuzzing, bounded: in a scratch corpus (seeds + what it finds), never in the tree
  work=$build/corpus/$t findings=$build/findings/$t
  mkdir -p "$work" "$findings"
  limit=(-max_total_time="$seconds")
  [[ -n $runs ]] && limit=(-runs="$runs")
  max_len=4096
  [[ $t == fuzz-db ]] && max_len=16384
  if "$bin" "${limit[@]}" -max_len=$max_len -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="$findings/" -print_final_stats=1 "$work" $seeds \
       >"$build/$t.log" 2>&1; then
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/$t.log")
    echo "$t: ${execs:-?} executions, no finding"
  else
    echo "FINDING: $t (input in $findings/, log $build/$t.log)"
    status=1
  fi
done
exit $status
