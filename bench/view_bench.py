"""Latency of `scanvdb view` as a browser sees it: request sent to last image byte received,
over HTTP on 127.0.0.1 with a kept-alive connection, one request at a time (as the page
sends them).

  /usr/bin/python3 bench/view_bench.py build/scanvdb samples/data/mri-mosaic.png

- iso change: full-size frames at alternating iso-values (what u/d and the iso slider ask for);
- drag: frames at a stepping azimuth, at full size and at the reduced sizes the page uses
  while the pointer moves. Frames per second = frames / wall time of the sequence.
Prints a Markdown table (median and 90th percentile, with the server's render and encode
time medians from the response headers).
"""

import http.client
import os
import statistics
import sys
import time
import urllib.parse

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "view"))
from viewtest import Viewer  # noqa: E402

exe, mosaic = sys.argv[1], os.path.abspath(sys.argv[2])
FRAMES = int(os.environ.get("FRAMES", "30"))
VIEW = {"mode": "phong", "az": 180, "el": 89, "iso": 0.15}

v = Viewer(exe, [mosaic, "--tile", "128x128", "--slices", "84"])
conn = http.client.HTTPConnection("127.0.0.1", v.port, timeout=120)


def fetch(params):
    q = dict(VIEW)
    q.update(params)
    q["token"] = v.token
    t0 = time.perf_counter()
    conn.request("GET", "/api/frame?" + urllib.parse.urlencode(q))
    res = conn.getresponse()
    body = res.read()
    ms = (time.perf_counter() - t0) * 1e3
    if res.status != 200 or not body:
        raise SystemExit("frame %r: status %d" % (params, res.status))
    return ms, float(res.getheader("X-Render-Ms")), float(res.getheader("X-Encode-Ms")), \
        float(res.getheader("X-Mrays")), len(body)


def series(name, make):
    fetch(make(0))  # warm (caches, connection)
    t0 = time.perf_counter()
    rows = [fetch(make(i)) for i in range(FRAMES)]
    wall = time.perf_counter() - t0
    ms = sorted(r[0] for r in rows)
    p90 = ms[min(len(ms) - 1, int(0.9 * len(ms)))]
    print("| %s | %.0f | %.0f | %.0f | %.0f | %.2f | %.0f | %.1f |" % (
        name, statistics.median(ms), p90, statistics.median(r[1] for r in rows),
        statistics.median(r[2] for r in rows), statistics.median(r[3] for r in rows),
        statistics.median(r[4] for r in rows) / 1024, FRAMES / wall))


print("| sequence | request to bytes, median ms | p90 ms | render ms | encode ms | Mrays/s | KiB | frames/s |")
print("|---|---|---|---|---|---|---|---|")
isos = [0.13, 0.15, 0.17, 0.19]
try:
    series("iso change, 512x512 PNG", lambda i: {"w": 512, "h": 512, "iso": isos[i % 4], "format": "png"})
    series("iso change, 512x512 JPEG", lambda i: {"w": 512, "h": 512, "iso": isos[i % 4], "format": "jpeg"})
    for w in (512, 384, 256):
        series("drag, %dx%d JPEG" % (w, w), lambda i, w=w: {"w": w, "h": w, "az": 180 - 2 * i, "format": "jpeg"})
finally:
    conn.close()
    v.stop()
print()
print("load average (1, 5, 15 min) after the run: %s; %d CPUs" % (
    " ".join(open("/proc/loadavg").read().split()[:3]), os.cpu_count()))
