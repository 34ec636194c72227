"""Memory of a long-running `scanvdb view`: 60 frames of random sizes (256^2 to 1024^2),
iso-values and azimuths (a fixed seed, so every run asks the same), then the viewer's resident
set (VmRSS) and its peak (VmHWM) from /proc/PID/status. docs/BENCHMARKS.md ("Before and after:
huge pages") compares allocators with it.

  /usr/bin/python3 bench/view_rss.py build/scanvdb head.vdb
"""

import os
import random
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "view"))
from viewtest import Viewer, fail  # noqa: E402

exe, vdb = sys.argv[1], os.path.abspath(sys.argv[2])
v = Viewer(exe, [vdb])
try:
    rng = random.Random(1)
    for _ in range(60):
        s = rng.choice([256, 512, 768, 1024])
        st, _, _ = v.get("/api/frame", {"mode": "phong", "iso": 0.2 + 0.3 * rng.random(),
                                        "w": s, "h": s, "az": 360 * rng.random()})
        if st != 200:
            fail("frame: status %d" % st)
    status = dict(line.split(":", 1) for line in open("/proc/%d/status" % v.proc.pid))
    print("%s: VmRSS %s, VmHWM %s" % (exe, status["VmRSS"].strip(), status["VmHWM"].strip()))
finally:
    v.stop()
