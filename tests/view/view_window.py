"""`scanvdb view` display windows through its HTTP API: slice and mip grey is the windowed
value, x-ray integrates the windowed grey, the iso modes ignore the window, the command line
carries it, `--window` sets the default of requests that give none, bad windows are refused.

The volume: a Gaussian blob f = exp(-r^2 / (2 * 7^2)) on a 32^3 cube (values in (0, 1]).
The unwindowed frame maps the grid's value range [min, max] to grey 0..255, so each of its
pixels gives back the value v shown there (to 1/255 of the range); with window L,W the same
pixel must hold 255 * clamp((v - (L - W/2)) / W), computed here.

Usage: view_window.py SCANVDB WORKDIR
"""

import json
import math
import os
import shlex
import struct
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from viewtest import Viewer, fail, read_png  # noqa: E402

exe, work = os.path.abspath(sys.argv[1]), sys.argv[2]
N, S = 32, 7.0
C = (N - 1) / 2.0
raw = os.path.join(work, "blob.raw")
with open(raw, "wb") as f:
    f.write(struct.pack("<%df" % N ** 3, *[
        math.exp(-((i - C) ** 2 + (j - C) ** 2 + (k - C) ** 2) / (2 * S * S))
        for k in range(N) for j in range(N) for i in range(N)]))
blob = [raw, "--raw", "%d,%d,%d" % (N, N, N), "--type", "f32"]
LEVEL, WIDTH = 0.5, 0.4


def grey(png):
    w, h, ch, rows = read_png(png)
    return [rows[y][x * ch] for y in range(h) for x in range(w)]


v = Viewer(exe, blob, cwd=work)
try:
    info = json.loads(v.get("/api/info")[2])
    lo, hi = info["min"], info["max"]
    if info["window"] != "":
        fail("default window %r without --window" % info["window"])

    def frame(**params):
        st, h, body = v.get("/api/frame", params)
        if st != 200:
            fail("frame %r: status %d %s" % (params, st, body[:200]))
        return body

    window = "%g,%g" % (LEVEL, WIDTH)
    for mode, extra in (("slice", {"axis": "z"}), ("slice", {"axis": "x", "slice": 12}),
                        ("mip", {"az": 30, "el": 20})):
        base = dict(mode=mode, w=80, h=80, **extra)
        plain, win = grey(frame(**base)), grey(frame(window=window, **base))
        worst = changed = 0
        for a, b in zip(plain, win):
            value = lo + a / 255.0 * (hi - lo)
            want = 255.0 * min(1.0, max(0.0, (value - (LEVEL - WIDTH / 2)) / WIDTH))
            worst = max(worst, abs(b - want))
            changed = max(changed, abs(b - a))
        # 8-bit rounding of the plain frame, scaled by range / width, and of the windowed one.
        tol = 0.5 * (hi - lo) / WIDTH + 1.0
        if worst > tol or changed < 60:
            fail("%s %r: windowed grey off by %.2f (tolerance %.2f), largest change %d"
                 % (mode, extra, worst, tol, changed))
        print("%s %r: windowed grey within %.2f of the window formula (tolerance %.2f)"
              % (mode, extra, worst, tol))

    # X-ray integrates the windowed grey: a window above every value leaves nothing to add.
    if max(grey(frame(mode="xray", w=48, h=48))) < 200:
        fail("the plain x-ray is dark")
    if max(grey(frame(mode="xray", w=48, h=48, window="3,1"))) != 0:
        fail("x-ray through a window above the data is not black")
    # A preset is its level and width (docs/RENDER.md: bone is 400,1800 HU).
    if frame(mode="slice", w=48, h=48, window="bone") != frame(mode="slice", w=48, h=48, window="400,1800"):
        fail("the bone window is not 400,1800")
    # The iso modes ignore it.
    if frame(mode="phong", iso=0.3, w=48, h=48, window=window) != frame(mode="phong", iso=0.3, w=48, h=48):
        fail("the window changed a phong frame")

    # The command line carries the window and renders the same pixels.
    view = {"mode": "slice", "axis": "y", "slice": 9, "w": 64, "h": 48, "window": window}
    st, h, line = v.get("/api/command", view)
    line = line.decode().strip()
    if st != 200 or "--window %s" % window not in line:
        fail("command %d %r lacks the window" % (st, line))
    outdir = os.path.join(work, "cmd")
    os.mkdir(outdir)
    for part in line.split(" && "):
        words = shlex.split(part)
        subprocess.run([exe] + words[1:], cwd=outdir, check=True, stdout=subprocess.DEVNULL)
    if read_png(open(os.path.join(outdir, "view.png"), "rb").read()) != read_png(frame(**view)):
        fail("`%s` does not reproduce the windowed slice" % line)
    print("command:", line)
    st, h, line = v.get("/api/command", {"mode": "iso", "iso": 0.3, "window": window})
    if b"--window" in line:
        fail("an iso command carries the window: %r" % line)

    for bad in ("liver", "0.5,0", "0.5,-1", "0.5", "a,b", "0.5,nan"):
        st, h, body = v.get("/api/frame", {"mode": "slice", "window": bad})
        text = body.decode()
        if st != 400 or text.count("\n") != 1 or "window" not in text:
            fail("window %r: status %d, body %r" % (bad, st, text))
    plain_slice = frame(mode="slice", w=64, h=64)
    windowed_slice = frame(mode="slice", w=64, h=64, window=window)
finally:
    code = v.stop()
if code != 0:
    fail("exit %d after SIGTERM" % code)

# --window: the default of every request without a window field; `window=` asks for none.
d = Viewer(exe, blob + ["--window", window], cwd=work)
try:
    info = json.loads(d.get("/api/info")[2])
    if info["window"] != window:
        fail("info window %r, expected %r" % (info["window"], window))
    st, h, got = d.get("/api/frame", {"mode": "slice", "w": 64, "h": 64})
    if st != 200 or read_png(got) != read_png(windowed_slice):
        fail("--window is not the default window of a slice")
    st, h, got = d.get("/api/frame", {"mode": "slice", "w": 64, "h": 64, "window": ""})
    if st != 200 or read_png(got) != read_png(plain_slice):
        fail("window= does not ask for the value range")
finally:
    d.stop()

r = subprocess.run([exe, "view"] + blob + ["--window", "liver"], cwd=work, capture_output=True,
                   text=True, timeout=120)
lines = r.stderr.strip().splitlines()
if r.returncode == 0 or len(lines) != 1 or "--window" not in lines[0] or r.stdout:
    fail("view --window liver: exit %d, stderr %r" % (r.returncode, r.stderr))
print("ok")
