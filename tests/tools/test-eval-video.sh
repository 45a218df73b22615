#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# th-eval --video end to end: a database of a few GRID clips with two held out, the
# held-out sentences rendered through the elements and measured on their frames
# against their recordings with dlib's landmarks. Checks that the figures are what
# the rendering does (rest in silence, closures, an opening that follows the
# recording's), that the JSON and the picture are written, and the errors.
#   test-eval-video.sh BUILD_ROOT
# GRID corpus (TH_GRID_DIR, default ../shared/grid-s1 beside the project; skipped
# without it): M. Cooke, J. Barker, S. Cunningham, X. Shao, "An audio-visual corpus
# for speech perception and automatic speech recognition", J. Acoust. Soc. Am.
# 120(5), 2006, pp. 2421-2424, CC BY 4.0.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/th-shell-env.sh" "$1"
grid=${TH_GRID_DIR:-$here/../../../shared/grid-s1}
if [[ ! -f $grid/transcripts.tsv ]]; then
  echo "SKIP: no GRID clips in $grid (set TH_GRID_DIR)"
  exit 77
fi

# ten clips, two of them held out
rec=$dir/rec
mkdir -p "$rec/video" "$rec/align"
head -n 1 "$grid/transcripts.tsv" > "$rec/transcripts.tsv"
for id in bbaf2n bbal6n bbas1s bbaz4n bbbf6n bbbm1s bbbs4n bbbz9s bgaa6n bgah1s; do
  [[ -f $grid/video/$id.mpg ]] || fail "GRID clip $id missing in $grid"
  ln -s "$grid/video/$id.mpg" "$rec/video/$id.mpg"
  ln -s "$grid/align/$id.align" "$rec/align/$id.align"
  grep -P "^$id\t" "$grid/transcripts.tsv" >> "$rec/transcripts.tsv"
done
"$build/tools/th-build-db" "$rec" -o "$dir/grid.thdb" --held-out 2 -q >/dev/null ||
  fail "th-build-db on 10 GRID clips"

out=$("$build/tools/th-eval" "$dir/grid.thdb" --video "$rec" --json "$dir/v.json" \
  --plot "$dir/v.png" --keep "$dir/videos") || fail "th-eval --video: $out"
echo "$out"
json=$(cat "$dir/v.json")
value () { python3 -c 'import json,sys; d=json.load(open(sys.argv[1]))["summary"]; print(d[sys.argv[2]] if not isinstance(d[sys.argv[2]], dict) else d[sys.argv[2]][sys.argv[3]])' "$dir/v.json" "$@"; }
at_least () { awk -v x="$1" -v lo="$2" 'BEGIN { exit !(x != "None" && x >= lo) }'; }
[[ $(value sentences) == 2 ]] || fail "sentences measured: $(value sentences)"
at_least "$(value rest_share)" 1.0 || fail "silence frames at rest: $(value rest_share)"
at_least "$(value opening_r)" 0.3 || fail "opening correlation: $(value opening_r)"
at_least "$(value sharpness_ratio)" 0.5 || fail "sharpness ratio: $(value sharpness_ratio)"
at_least "$(value turing synthesized)" 2 || fail "Turing test clips: $json"
# every cue's separation is a number (2 sentences: finite unless a cue is constant)
python3 -c 'import json,sys,math; c=json.load(open(sys.argv[1]))["summary"]["cue_separation"]; assert len(c) == 7 and sum(v is not None and math.isfinite(v) for v in c.values()) >= 5, c' "$dir/v.json" ||
  fail "cue separation: $(value cue_separation jerk)"
[[ $out == *"what gives it away"* ]] || fail "no cue separation line"
[[ -s $dir/v.png ]] || fail "no plot"
ls "$dir/videos"/*.mkv >/dev/null || fail "no rendered videos kept"
echo "ok: 2 sentences measured, rest $(value rest_share), r $(value opening_r)"

# errors: recordings that are not there, a landmark model that is not there
if err=$("$build/tools/th-eval" "$dir/grid.thdb" --video "$dir/none" 2>&1); then
  fail "missing recordings passed"
fi
[[ $err == *"no recording of"* ]] || fail "missing recordings: $err"
if err=$("$build/tools/th-eval" "$dir/grid.thdb" --video "$rec" --landmark-model "$dir/no.dat" 2>&1); then
  fail "a missing landmark model passed"
fi
[[ $err == *no.dat* && $err == *libdlib-data* ]] || fail "missing model: $err"
echo "all th-eval --video checks ok"
