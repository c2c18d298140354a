#!/usr/bin/env bash
# run_all.sh [OUT_ROOT]: run.sh on golden/random_10k.json and every scene here, sequentially;
# everything to OUT_ROOT/all.log (default out/).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
OUT="${1:-$HERE/out}"
mkdir -p "$OUT"
[ -f "$HERE/scenes/track_1e6.json" ] || python3 "$HERE/gen_track.py" 1000000 1 "$HERE/scenes/track_1e6.json"
{
  date; uptime
  for s in golden/random_10k.json "$HERE"/scenes/{hairpin,figure8,far_cross,seam,glyphs,track_1e5,track_1e6}.json; do
    n=$(basename "$s" .json)
    echo "=== $n"
    "$HERE/run.sh" "$s" "$OUT/$n" 2>&1 | grep -v 'backend gpu failed' || echo "FAILED: $n"
  done
  date; uptime
} | tee "$OUT/all.log"
