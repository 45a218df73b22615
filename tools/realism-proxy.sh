#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Does th-train's parameter-level objective agree with realism on the output video?
# For a handful of weight settings: th-eval's parameter-level similarity (what
# th-train optimizes) and th-eval --video's opening correlation and machine-Turing
# CIR on the rendered frames, then the rank correlation of the two over the settings.
#   tools/realism-proxy.sh DB RECORDINGS_DIR [BUILD_DIR [MAX_SENTENCES]]
set -euo pipefail
db=$1 rec=$2 build=${3:-build} max=${4:-0}
eval=$build/tools/th-eval
export GST_PLUGIN_PATH=$build/plugins
settings=(
  "--wtc 10 --wcc 1 --wccf 1 --wccg 1"
  "--wtc 10 --wcc 0.1 --wccf 1 --wccg 1"
  "--wtc 10 --wcc 10 --wccf 1 --wccg 1"
  "--wtc 10 --wcc 1 --wccf 10 --wccg 1"
  "--wtc 10 --wcc 1 --wccf 1 --wccg 10"
  "--wtc 1 --wcc 1 --wccf 1 --wccg 0.1"
)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-40s %10s %10s %8s\n' "weights" "param_sim" "video_r" "CIR"
for i in "${!settings[@]}"; do
  # shellcheck disable=SC2086
  "$eval" "$db" ${settings[i]} --max-sentences "$max" --json "$tmp/p$i.json" >/dev/null
  # shellcheck disable=SC2086
  "$eval" "$db" ${settings[i]} --max-sentences "$max" --video "$rec" --json "$tmp/v$i.json" \
    >/dev/null 2>&1
  python3 - "$tmp/p$i.json" "$tmp/v$i.json" "${settings[i]}" >>"$tmp/rows" <<'PY'
import json, sys
p = json.load(open(sys.argv[1])); v = json.load(open(sys.argv[2]))["summary"]
print(sys.argv[3], p["mean"]["similarity"], v["opening_r"], v["turing"]["cir"], sep="\t")
PY
  tail -n 1 "$tmp/rows" | awk -F'\t' '{ printf "%-40s %10.4f %10.4f %7.1f%%\n", $1, $2, $3, 100 * $4 }'
done
python3 - "$tmp/rows" <<'PY'
import sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])]
def ranks(v):
    order = sorted(range(len(v)), key=lambda i: v[i])
    r = [0] * len(v)
    for k, i in enumerate(order):
        r[i] = k
    return r
def spearman(a, b):
    ra, rb = ranks(a), ranks(b); n = len(a)
    d = sum((x - y) ** 2 for x, y in zip(ra, rb))
    return 1 - 6 * d / (n * (n * n - 1))
sim = [float(r[1]) for r in rows]; vr = [float(r[2]) for r in rows]
print("rank correlation of the parameter-level similarity with the output's opening r: %.2f"
      % spearman(sim, vr))
PY
