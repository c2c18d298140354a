#!/usr/bin/env bash
# run.sh SCENE.json OUT_DIR — splinetess vs Cairo on the same vertices.
#   1. splinetess tessellate SCENE --columns curve,x,y -o OUT_DIR/verts.npy
#      (backend $TESS_BACKEND, default: gpu, falling back to cpu if that fails)
#   2. scene_to_cairo.py -> OUT_DIR/cairo.bin
#   3. $RUNS (default 3) interleaved runs of each, whole process wall time:
#        splinetess render SCENE -o OUT_DIR/splinetess.png
#        cairo-stroke OUT_DIR/cairo.bin OUT_DIR/cairo.png   (its own draw_s/png_s per run)
#   4. medians, ratios, compare.py OUT_DIR/splinetess.png OUT_DIR/cairo.png
# Env: SPLINETESS (binary, default target/release/splinetess), RUNS, TESS_BACKEND.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
SCENE="$1"; OUT="$2"
BIN="${SPLINETESS:-target/release/splinetess}"
RUNS="${RUNS:-3}"
mkdir -p "$OUT"
[ -x "$HERE/cairo-stroke" ] || cc -O2 "$HERE/stroke.c" $(pkg-config --cflags --libs cairo) -lm -o "$HERE/cairo-stroke"

backend="${TESS_BACKEND:-gpu}"
if ! "$BIN" tessellate "$SCENE" --columns curve,x,y --backend "$backend" -o "$OUT/verts.npy" 2>"$OUT/tessellate.err"; then
    if [ "$backend" = gpu ]; then
        echo "tessellate --backend gpu failed ($(grep -m1 -i 'panicked\|error' "$OUT/tessellate.err" || true)); using --backend cpu" >&2
        backend=cpu
        "$BIN" tessellate "$SCENE" --columns curve,x,y --backend cpu -o "$OUT/verts.npy"
    else
        cat "$OUT/tessellate.err" >&2; exit 1
    fi
fi
python3 "$HERE/scene_to_cairo.py" "$SCENE" "$OUT/verts.npy" "$OUT/cairo.bin"

python3 - "$BIN" "$SCENE" "$OUT" "$RUNS" "$HERE" "$backend" <<'EOF'
import re, statistics as st, subprocess, sys, time
bin_, scene, out, runs, here, backend = sys.argv[1:7]
runs = int(runs)
s_wall, c_wall, c_draw, c_png = [], [], [], []
for _ in range(runs):
    t = time.monotonic()
    subprocess.run([bin_, "render", scene, "-o", f"{out}/splinetess.png"], check=True,
                   stdout=subprocess.DEVNULL)
    s_wall.append(time.monotonic() - t)
    t = time.monotonic()
    p = subprocess.run([f"{here}/cairo-stroke", f"{out}/cairo.bin", f"{out}/cairo.png"],
                       check=True, capture_output=True, text=True)
    c_wall.append(time.monotonic() - t)
    m = re.search(r"draw_s=(\S+) png_s=(\S+)", p.stderr)
    c_draw.append(float(m.group(1))); c_png.append(float(m.group(2)))
    info = p.stderr.splitlines()[1]
med = st.median
sw, cw, cd, cp = med(s_wall), med(c_wall), med(c_draw), med(c_png)
print(f"scene: {scene}  ({info.split(' repeat')[0]}; vertices from tessellate --backend {backend})")
print(f"splinetess render (process, median of {runs}): {sw:.3f} s   runs: {' '.join(f'{x:.3f}' for x in s_wall)}")
print(f"cairo draw (median): {cd:.3f} s  png: {cp:.3f} s  draw+png: {cd+cp:.3f} s  "
      f"process (read+draw+png): {cw:.3f} s   runs: {' '.join(f'{x:.3f}' for x in c_wall)}")
print(f"ratio splinetess/cairo: vs draw {sw/cd:.2f}  vs draw+png {sw/(cd+cp):.2f}  vs process {sw/cw:.2f}")
EOF
echo -n "compare splinetess.png cairo.png: "
python3 "$HERE/compare.py" "$OUT/splinetess.png" "$OUT/cairo.png"
