#!/usr/bin/env bash
# scanvdb render end to end: every mode writes a picture; a slice PNG holds the grid's values
# (grey = round(255 * (v - min) / (max - min))); stats, AOVs and animations; the same bytes
# for 1 and 2 threads; an iso-value outside the data warns and renders empty.
set -euo pipefail
SCANVDB="$1"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# A 16x12x8 float volume: a soft ball off centre plus a ramp, written x fastest.
python3 - "$T/vol.raw" <<'PY'
import math, struct, sys
nx, ny, nz = 16, 12, 8
vals = []
for k in range(nz):
    for j in range(ny):
        for i in range(nx):
            r2 = (i - 7.0) ** 2 + (j - 6.0) ** 2 + (k - 4.0) ** 2
            vals.append(math.exp(-r2 / 18.0) + 0.01 * i)
open(sys.argv[1], "wb").write(struct.pack("<%df" % len(vals), *vals))
PY
"$SCANVDB" convert --raw 16,12,8 --type f32 "$T/vol.raw" -o "$T/vol.vdb" >/dev/null

# The tests' own PNG reader (8-bit, no interlace): width, height, channels, rows.
PNGDIR="$(cd "$(dirname "$0")/../support" && pwd)"

# Slice z = 3: 16x12 pixels, world +y up, grey linear in the value.
"$SCANVDB" render "$T/vol.vdb" -o "$T/slice.png" --mode slice --axis z --index 3
python3 - "$T" "$PNGDIR" <<'PY' || fail "slice PNG does not hold the grid values"
import math, struct, sys
sys.path.insert(0, sys.argv[2])
from pngread import read_png_file as read_png
nx, ny, nz = 16, 12, 8
v = struct.unpack("<%df" % (nx * ny * nz), open(sys.argv[1] + "/vol.raw", "rb").read())
lo, hi = min(v), max(min(v), max(v))
lo = min(lo, 0.0)  # the background (0) is part of the grid's value range
w, h, ch, rows = read_png(sys.argv[1] + "/slice.png")
assert (w, h) == (nx, ny), (w, h)
for y in range(h):
    for x in range(w):
        j, k = ny - 1 - y, 3
        want = round(255 * (v[(k * ny + j) * nx + x] - lo) / (hi - lo))
        got = rows[y][x * ch]
        assert abs(got - want) <= 1, (x, y, got, want)
PY

for mode in xray mip iso normals phong; do
    "$SCANVDB" render "$T/vol.vdb" -o "$T/$mode.png" --mode "$mode" --iso 0.5 --size 64x48 \
        --azimuth 30 --elevation 20
    python3 -c "
import sys; sys.path.insert(0, '$PNGDIR'); from pngread import read_png_file as read_png
w, h, ch, rows = read_png('$T/$mode.png')
assert (w, h) == (64, 48)
assert any(any(r[x] > 40 for x in range(0, len(r), ch)) for r in rows), 'picture is black'
" || fail "$mode picture"
done

# Stats: one JSON line on stderr; AOVs beside the picture.
"$SCANVDB" render "$T/vol.vdb" -o "$T/p.exr" --iso 0.5 --size 32x32 --stats --aov "$T/aov.exr" \
    2> "$T/stats.txt"
python3 - "$T/stats.txt" <<'PY' || fail "--stats JSON"
import json, sys
lines = open(sys.argv[1]).read().splitlines()
assert len(lines) == 1, lines
j = json.loads(lines[0])
for key in ("rays", "hits", "trace_s", "mrays_per_s", "samples_per_ray", "zero_gradients"):
    assert key in j, key
# The parts of the run are wall times inside it: each non-negative, together at most the run.
parts = [j[k] for k in ("read_s", "scene_s", "setup_s", "trace_s", "write_s")]
assert all(p >= 0 for p in parts) and sum(parts) <= j["run_s"] * 1.0001 + 1e-6, j
assert j["rays"] == 32 * 32 and 0 < j["hits"] < j["rays"], j
assert j["leaves"] == 4 and 0 < j["leaves_decoded"] <= 4, j
# The phong render made B-spline coefficients where its rays went.
assert j["bspline_superblocks"] >= j["bspline_superblocks_built"] > 0 and j["bspline_mib"] > 0, j
PY
# An x-ray samples the grid trilinearly: it makes no coefficients, and its stats say none.
"$SCANVDB" render "$T/vol.vdb" -o "$T/x.png" --mode xray --size 32x32 --stats 2> "$T/xstats.txt"
python3 - "$T/xstats.txt" <<'PY' || fail "--stats of an x-ray"
import json, sys
j = json.loads(open(sys.argv[1]).read().splitlines()[0])
assert j["bspline_superblocks"] is None and j["bspline_superblocks_built"] is None, j
assert j["bspline_mib"] is None and j["rays"] == 32 * 32, j
PY
# The smoothing filter and its automatic normal read the voxels themselves: a phong render
# with it makes no coefficients either, and finds the same object.
"$SCANVDB" render "$T/vol.vdb" -o "$T/s.png" --iso 0.5 --size 32x32 --filter smooth --stats \
    2> "$T/sstats.txt"
python3 - "$T/sstats.txt" "$T/stats.txt" <<'PY' || fail "--stats of a smooth render"
import json, sys
j = json.loads(open(sys.argv[1]).read().splitlines()[0])
d = json.loads(open(sys.argv[2]).read().splitlines()[0])
assert j["bspline_superblocks"] is None and j["bspline_superblocks_built"] is None, j
assert 0 < j["hits"] < j["rays"] and abs(j["hits"] - d["hits"]) < 0.2 * d["hits"], (j, d)
PY
[ -s "$T/aov.exr" ] || fail "no AOV file"

# A file scanvdb wrote records its value range: a render decodes only the leaves its rays
# reach (a zoomed view of the middle of a bar 32 leaves long; cd2 normals, since the automatic
# normal's noise estimate samples leaves all over a small grid). Saved as half floats, it
# records none, and every leaf is read.
python3 -c "
import struct, sys
nx, ny, nz = 256, 8, 8
vals = [float(i % 7) / 6.0 for k in range(nz) for j in range(ny) for i in range(nx)]
open(sys.argv[1], 'wb').write(struct.pack('<%df' % len(vals), *vals))
" "$T/bar.raw"
for half in "" --half; do
    "$SCANVDB" convert --raw 256,8,8 --type f32 $half "$T/bar.raw" -o "$T/bar$half.vdb" \
        --threshold none >/dev/null || fail "bar$half convert"
    "$SCANVDB" render "$T/bar$half.vdb" -o "$T/bar$half.png" --iso 0.5 --size 32x32 --zoom 8 \
        --gradient cd2 --stats 2> "$T/bar$half.txt" || fail "bar$half render"
done
python3 - "$T" <<'PY' || fail "leaves decoded where rays reach"
import json, sys
read = lambda name: json.loads(open(sys.argv[1] + "/" + name).read().splitlines()[0])
lazy, eager = read("bar.txt"), read("bar--half.txt")
# The view holds under 64 of the bar's 256 voxels (8 leaves); beyond them a render decodes at
# most the B-spline window of their 32^3 super-blocks (rounding out to 4 leaves, then 2 more)
# on each side: 8 + 2 * 6 = 20.
assert lazy["leaves"] == 32 and 4 <= lazy["leaves_decoded"] <= 20, lazy
assert lazy["hits"] > 0, lazy
assert eager["leaves"] == 32 and eager["leaves_decoded"] == 32, eager
PY

# --background R,G,B,A: misses take that colour and alpha (sRGB-encoded), hits are opaque;
# the stats' hit count is the number of opaque pixels.
"$SCANVDB" render "$T/vol.vdb" -o "$T/bg.png" --iso 0.5 --size 32x32 --stats \
    --background 0.2,0.4,0.6,0 2> "$T/bgstats.txt"
python3 - "$T" <<PY || fail "--background alpha"
import json, sys; sys.path.insert(0, '$PNGDIR'); from pngread import read_png_file as read_png
w, h, ch, rows = read_png('$T/bg.png')
assert ch == 4, ch
hits = json.loads(open('$T/bgstats.txt').read().splitlines()[0])["hits"]
srgb = lambda v: round(255 * (12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055))
miss = [r[4 * x:4 * x + 4] for r in rows for x in range(w) if r[4 * x + 3] == 0]
opaque = sum(1 for r in rows for x in range(w) if r[4 * x + 3] == 255)
assert opaque == hits and len(miss) == w * h - hits, (opaque, len(miss), hits)
assert all(list(m) == [srgb(0.2), srgb(0.4), srgb(0.6), 0] for m in miss), miss[:3]
PY
# Half transparent: PNG keeps the colour apart from alpha (it is not divided by alpha).
"$SCANVDB" render "$T/vol.vdb" -o "$T/bg.png" --force --iso 0.5 --size 32x32 \
    --background 0.2,0.4,0.6,0.5
python3 - "$T" <<PY || fail "--background alpha 0.5"
import sys; sys.path.insert(0, '$PNGDIR'); from pngread import read_png_file as read_png
w, h, ch, rows = read_png('$T/bg.png')
srgb = lambda v: round(255 * (12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055))
miss = [list(r[4 * x:4 * x + 4]) for r in rows for x in range(w) if r[4 * x + 3] != 255]
assert miss and all(m == [srgb(0.2), srgb(0.4), srgb(0.6), 128] for m in miss), miss[:3]
PY
"$SCANVDB" render "$T/vol.vdb" -o "$T/bg.png" --force --background 0.2,0.4,0.6,1.5 2> "$T/err.txt" \
    && fail "alpha 1.5 accepted"
grep -q "alpha must lie in \[0, 1\]" "$T/err.txt" || fail "alpha error: $(cat "$T/err.txt")"

# The same bytes for any thread count.
# (PNG: an EXR carries its creation time.)
for mode in phong xray; do
    for n in 1 2; do
        "$SCANVDB" render "$T/vol.vdb" -o "$T/$mode$n.png" --mode $mode --iso 0.4 --size 40x40 \
            --azimuth 60 --threads $n
    done
    cmp -s "$T/${mode}1.png" "$T/${mode}2.png" || fail "$mode: 1 and 2 threads differ"
done

# Animations: an animated GIF and a numbered sequence.
"$SCANVDB" render "$T/vol.vdb" -o "$T/spin.gif" --size 32x32 --frames 4 --sweep azimuth 0,90
[ "$(head -c 6 "$T/spin.gif" | tr -d '\0')" = "GIF89a" ] || fail "not a GIF"
"$SCANVDB" render "$T/vol.vdb" -o "$T/iso_###.png" --size 32x32 --frames 3 --sweep iso 0.3,0.7
for f in iso_000.png iso_001.png iso_002.png; do [ -s "$T/$f" ] || fail "missing $f"; done

# A preview from the coarse level: the same ball, in the same frame within a coarse voxel,
# from an eighth of the voxels; a level beyond the coarsest is refused naming the option.
for lod in 0 1; do
    "$SCANVDB" render "$T/vol.vdb" -o "$T/lod$lod.png" --iso 0.4 --size 64x64 --lod $lod --stats \
        2> "$T/lod$lod.txt"
done
python3 - "$T/lod0.txt" "$T/lod1.txt" <<'PY' || fail "--lod 1 hits"
import json, sys
h0, h1 = (json.loads(open(p).read().strip().splitlines()[-1])["hits"] for p in sys.argv[1:])
assert h0 > 300 and abs(h1 - h0) < 0.2 * h0, (h0, h1)
print("lod hits:", h0, h1)
PY
cmp -s "$T/lod0.png" "$T/lod1.png" && fail "--lod 1 drew the full-resolution picture"
"$SCANVDB" render "$T/vol.vdb" -o "$T/lod5.png" --lod 5 2> "$T/err.txt" && fail "--lod 5 accepted"
[ "$(wc -l < "$T/err.txt")" = 1 ] && grep -q -- "--lod" "$T/err.txt" || fail "--lod 5: $(cat "$T/err.txt")"
[ -e "$T/lod5.png" ] && fail "--lod 5 left a picture"

# An iso-value outside the data: a warning, an empty picture, success.
"$SCANVDB" render "$T/vol.vdb" -o "$T/empty.png" --iso 5 --size 16x16 2> "$T/warn.txt"
grep -q "warning" "$T/warn.txt" || fail "no warning for an iso-value outside the data"
[ -s "$T/empty.png" ] || fail "no picture for an iso-value outside the data"
echo "render_modes: ok"
