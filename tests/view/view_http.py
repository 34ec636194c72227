"""`scanvdb view` through its HTTP API, without a browser, on 127.0.0.1 only.

The volume is an ellipsoidal Gaussian f = exp(-(x^2/sx^2 + y^2/sy^2 + z^2/sz^2) / 2) on a
40^3 cube, converted in memory from a raw file. Its iso-surface f = c is the ellipsoid of
semi-axes s * sqrt(-2 ln c), so an orthographic picture has an exactly known silhouette:
from the front (azimuth 0, looking along +y) an ellipse of area pi sx sz (-2 ln c), from the
side (azimuth 90) one of width 2 sy sqrt(-2 ln c). The orthographic frame fits the box with
a margin of 5% per side, so one world unit is W / (40 * 1.1) pixels.

Usage: view_http.py SCANVDB WORKDIR
"""

import json
import math
import os
import shlex
import struct
import subprocess
import sys
import threading

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from viewtest import Viewer, fail, lit_pixels, read_png  # noqa: E402

exe, work = os.path.abspath(sys.argv[1]), sys.argv[2]
N, SX, SY, SZ = 40, 8.0, 4.0, 6.0
C = (N - 1) / 2.0
raw = os.path.join(work, "blob.raw")
vals = []
for k in range(N):
    for j in range(N):
        for i in range(N):
            q = ((i - C) / SX) ** 2 + ((j - C) / SY) ** 2 + ((k - C) / SZ) ** 2
            vals.append(math.exp(-0.5 * q))
with open(raw, "wb") as f:
    f.write(struct.pack("<%df" % len(vals), *vals))

W = 200
PX = W / (N * 1.1)  # pixels per world unit


def expected_area(c, zoom=1.0):
    return math.pi * SX * SZ * (-2.0 * math.log(c)) * (PX * zoom) ** 2


v = Viewer(exe, [raw, "--raw", "%d,%d,%d" % (N, N, N), "--type", "f32"], cwd=work)
try:
    # The page and the volume's description.
    st, h, body = v.get("/")
    if st != 200 or b"view.js?token=" + v.token.encode() not in body:
        fail("the page: status %d" % st)
    st, h, body = v.get("/api/info")
    info = json.loads(body)
    if st != 200 or not 0.9 < info["max"] <= 1.0 or info["min"] > 0.05:
        fail("info: %r" % info)
    if info["indexBox"] != [[0, 0, 0], [N - 1, N - 1, N - 1]]:
        fail("info index box %r" % info["indexBox"])

    def frame(**params):
        p = {"mode": "iso", "w": W, "h": W}
        p.update(params)
        st, h, body = v.get("/api/frame", p)
        if st != 200 or h.get("content-type") != "image/png":
            fail("frame %r: status %d %s" % (params, st, body[:200]))
        return body, h

    def extent(pixels):
        xs = [p[0] for p in pixels]
        ys = [p[1] for p in pixels]
        return max(xs) - min(xs) + 1, max(ys) - min(ys) + 1, sum(xs) / len(xs), sum(ys) / len(ys)

    # A higher iso-value shrinks the disc, by the exact area ratio ln(c1) / ln(c2).
    areas = {}
    for c in (0.2, 0.35, 0.5):
        png, h = frame(iso=c)
        areas[c] = len(lit_pixels(png))
        want = expected_area(c)
        if abs(areas[c] - want) > 0.03 * want + 20:
            fail("iso %g: disc of %d pixels, expected %.0f" % (c, areas[c], want))
        if h.get("x-frame-size") != "%dx%d" % (W, W) or float(h.get("x-mrays", "0")) <= 0:
            fail("frame headers %r" % h)
    if not areas[0.2] > areas[0.35] > areas[0.5]:
        fail("a higher iso did not shrink the disc: %r" % areas)
    print("disc areas", {c: (a, round(expected_area(c))) for c, a in areas.items()})

    # Camera: the side view shows the y semi-axis (half as wide), the same height.
    front = extent(lit_pixels(frame(iso=0.3)[0]))
    side = extent(lit_pixels(frame(iso=0.3, az=90)[0]))
    r = math.sqrt(-2 * math.log(0.3)) * PX
    for got, want, what in ((front[0], 2 * SX * r, "front width"), (side[0], 2 * SY * r, "side width"),
                            (front[1], 2 * SZ * r, "front height"), (side[1], 2 * SZ * r, "side height")):
        if abs(got - want) > 2.5:
            fail("%s %d pixels, expected %.1f" % (what, got, want))
    # Zoom 2 doubles every length; a pan of 0.1 bounding radii moves the picture left.
    zoomed = lit_pixels(frame(iso=0.5, zoom=2)[0])
    if abs(len(zoomed) - expected_area(0.5, 2.0)) > 0.03 * expected_area(0.5, 2.0):
        fail("zoom 2: %d pixels, expected %.0f" % (len(zoomed), expected_area(0.5, 2.0)))
    panned = extent(lit_pixels(frame(iso=0.3, panx=0.1)[0]))
    shift = 0.1 * 0.5 * math.sqrt(3) * N * PX
    if abs((front[2] - panned[2]) - shift) > 0.5 or abs(front[3] - panned[3]) > 0.5:
        fail("pan moved the centroid by %.2f, %.2f pixels, expected %.2f, 0" %
             (front[2] - panned[2], panned[3] - front[3], shift))

    # The command box's line renders exactly the same picture (here: convert, then render).
    view = {"mode": "phong", "iso": 0.4, "w": 96, "h": 80, "az": 33.5, "el": -12.25,
            "zoom": 1.3, "panx": 0.05, "pany": -0.1, "filter": "catmullrom", "gradient": "cd4",
            "proj": "persp", "fov": 35}
    st, h, line = v.get("/api/command", view)
    line = line.decode().strip()
    if st != 200 or "\n" in line or not line.startswith("scanvdb convert"):
        fail("command: %d %r" % (st, line))
    outdir = os.path.join(work, "cmd")
    os.mkdir(outdir)
    for part in line.split(" && "):
        words = shlex.split(part)
        if words[0] != "scanvdb":
            fail("command word %r" % words[0])
        subprocess.run([exe] + words[1:], cwd=outdir, check=True, stdout=subprocess.DEVNULL)
    batch = read_png(open(os.path.join(outdir, "view.png"), "rb").read())
    served = read_png(frame(**view)[0])
    if batch != served:
        fail("`%s` does not reproduce the served frame" % line)
    slice_view = {"mode": "slice", "axis": "x", "slice": 11, "w": 64, "h": 48}
    st, h, line = v.get("/api/command", slice_view)
    words = shlex.split(line.decode().split(" && ")[1])
    subprocess.run([exe] + words[1:] + ["--force"], cwd=outdir, check=True)
    if read_png(open(os.path.join(outdir, "view.png"), "rb").read()) != read_png(frame(**slice_view)[0]):
        fail("the slice command does not reproduce the served slice")
    print("command reproduces the frame:", line.decode().strip())

    # Every request needs the token, and a Host this machine's own address would send.
    for token, host, what in ((None, None, "no token"), ("0" * 32, None, "wrong token"),
                              (True, "evil.example:%d" % v.port, "rebinding Host"),
                              (True, "127.0.0.1.evil.example:%d" % v.port, "rebinding Host"),
                              (True, "127.0.0.1:80x", "bad port")):
        for path in ("/", "/api/info", "/api/frame", "/view.js"):
            st, h, body = v.get(path, token=token, host=host)
            if st != 403:
                fail("%s on %s: status %d, expected 403" % (what, path, st))
    # An SSH tunnel may forward another local port: the name matters, not the port.
    for host in ("localhost:%d" % v.port, "127.0.0.1:9999", "[::1]:8080"):
        st, h, body = v.get("/api/info", host=host)
        if st != 200:
            fail("Host %s refused: %d" % (host, st))

    # Every field is checked; the answer is one line naming it.
    bad = [({"iso": "nan"}, "iso"), ({"iso": "1e9"}, "iso"), ({"iso": "-0.5"}, "iso"),
           ({"w": "5000"}, "w"), ({"h": "0"}, "h"), ({"w": "12.5"}, "w"),
           ({"mode": "bogus"}, "mode"), ({"az": "abc"}, "az"), ({"el": "90"}, "el"),
           ({"zoom": "inf"}, "zoom"), ({"zoom": "0"}, "zoom"), ({"proj": "fisheye"}, "proj"),
           ({"axis": "w"}, "axis"), ({"slice": "40"}, "slice"), ({"filter": "sinc"}, "filter"),
           ({"gradient": "sobel"}, "gradient"), ({"format": "gif"}, "format"),
           ({"path": "/etc/passwd"}, "path"), ({"seq": "3"}, "seq"), ({"client": "a b", "seq": "1"}, "client"),
           ({"panx": "11"}, "panx"), ({"fov": "180"}, "fov")]
    for params, field in bad:
        st, h, body = v.get("/api/frame", params)
        text = body.decode()
        if st != 400 or text.count("\n") != 1 or field not in text:
            fail("bad %r: status %d, body %r" % (params, st, text))
    st, h, body = v.get("/api/frame", [("iso", "0.3"), ("iso", "0.4")])
    if st != 400:
        fail("a repeated field was accepted")

    # Latest wins: a request older than one already seen from the same client is dropped.
    st, h, body = v.get("/api/frame", {"w": 16, "h": 16, "client": "t1", "seq": 10})
    if st != 200:
        fail("seq 10: %d" % st)
    st, h, body = v.get("/api/frame", {"w": 16, "h": 16, "client": "t1", "seq": 5})
    if st != 204 or body:
        fail("an outdated request was rendered (status %d)" % st)

    # A bounded burst of concurrent requests, newest-first and anonymous, is all answered.
    results = []
    lock = threading.Lock()

    def worker(i):
        p = {"mode": "phong", "w": 128, "h": 128, "az": i * 7, "client": "burst", "seq": 100 + i}
        if i % 3 == 0:
            p = {"mode": "mip", "w": 64, "h": 64}
        try:
            st, h, body = v.get("/api/frame", p, timeout=60)
        except Exception as e:  # noqa: BLE001
            st = repr(e)
        with lock:
            results.append(st)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(40)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(90)
    if len(results) != 40 or any(s not in (200, 204, 503) for s in results):
        fail("burst answers %r" % results)
    if results.count(200) < 14:  # the 14 anonymous ones always render
        fail("burst rendered only %d frames" % results.count(200))
    print("burst:", {s: results.count(s) for s in set(results)})
    st, h, body = v.get("/api/info")
    if st != 200:
        fail("server unhealthy after the burst")

    # Command-line errors: one stderr line naming the problem, a non-zero exit, no hang.
    def expect_error(args, needle):
        r = subprocess.run([exe, "view"] + args, cwd=work, capture_output=True, text=True, timeout=120)
        lines = r.stderr.strip().splitlines()
        if r.returncode == 0 or len(lines) != 1 or needle not in lines[0] or r.stdout:
            fail("view %r: exit %d, stderr %r" % (args, r.returncode, r.stderr))
    blob = [raw, "--raw", "%d,%d,%d" % (N, N, N), "--type", "f32"]
    expect_error(blob + ["--port", str(v.port)], "127.0.0.1:%d" % v.port)
    expect_error([os.path.join(work, "missing.vdb")], "missing.vdb")
    expect_error(blob + ["--grid", "density"], "--grid")
    expect_error(blob + ["--port", "70000"], "--port")
    expect_error(["blob.vdb", "--tile", "8x8"], "--tile")
finally:
    code = v.stop()
err = v.proc.stderr.read().decode()
if code != 0:
    fail("exit code %d after SIGTERM (stderr %r)" % (code, err))
if "warning" in err:
    fail("unexpected warning: %r" % err)

# Any address but 127.0.0.1 is warned about (localhost: still this machine only).
w = Viewer(exe, [os.path.join(work, "cmd", "blob.vdb"), "--host", "localhost"], host_ok=("localhost",))
st, h, body = w.get("/api/info")
code = w.stop()
err = w.proc.stderr.read().decode()
if st != 200 or code != 0 or "warning: listening on localhost" not in err:
    fail("--host localhost: status %d, exit %d, stderr %r" % (st, code, err))
print("ok")
