#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# th-avcheck's A/V offset on real recordings of the synthetic speaker, which are in
# sync by construction: the estimate's own lag is small, a known shift of the audio
# moves the estimate by that shift, the recordings pooled as --reference cancel it,
# and the picture is written.
#   test-avcheck.sh BUILD_ROOT
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/th-shell-env.sh" "$1"
avcheck=$build/tools/th-avcheck

"$build/tools/th-record-synthetic" -o "$dir/rec" -n 3 -q -W 320 -H 240 \
  -t "Peter Piper picked a peck of pickled peppers, maybe by the bay." \
  -t "My mother made me a map of the moon before lunch." \
  -t "A big black bug bit a big black bear." >/dev/null
clip=$dir/rec/s001.mkv
offset () { # FILE ARGS...: the fractional offset in frames
  local json
  json=$("$avcheck" "$@" --json || true)
  json_value "$json" offset_frames_fractional
}
# within [lo, hi]
within () { awk -v x="$1" -v lo="$2" -v hi="$3" 'BEGIN { exit !(x != "" && x >= lo && x <= hi) }'; }

base=$(offset "$clip")
within "$base" -1.5 2.5 || fail "own lag of an in-sync recording: $base frames"
echo "ok: in-sync recording reads $base frames"
for shift in -120 80; do
  moved=$(offset "$clip" --shift-audio "$shift")
  # audio SHIFT ms late: the video leads by SHIFT/40 frames more
  want=$(awk -v b="$base" -v s="$shift" 'BEGIN { print b - s / 40 }')
  within "$moved" "$(awk -v w="$want" 'BEGIN { print w - 0.25 }')" \
    "$(awk -v w="$want" 'BEGIN { print w + 0.25 }')" ||
    fail "audio $shift ms late: $moved frames, expected $want"
  echo "ok: audio $shift ms late reads $moved frames (expected $want)"
done
# against the recordings themselves the offset is near zero, and passes
json=$("$avcheck" "$clip" --reference "$dir/rec" --plot "$dir/curve.png" --json) ||
  fail "an in-sync recording against its own references fails: $json"
rel=$(json_value "$json" offset_vs_reference_frames)
[[ $(json_value "$json" reference_clips) == 3 ]] || fail "references: $json"
within "$rel" -1 1 || fail "against the references: $rel frames"
[[ -s $dir/curve.png ]] || fail "no plot"
echo "ok: against 3 references $rel frames, plot written"
# ... and a shifted one fails
if "$avcheck" "$clip" --reference "$dir/rec" --shift-audio 160 >/dev/null; then
  fail "audio 4 frames late passed the offset check"
fi
echo "ok: audio 160 ms late fails"
# bad references
"$avcheck" "$clip" --reference "$dir/missing" >/dev/null 2>&1 && fail "a missing reference passed"
echo "all th-avcheck checks ok"
