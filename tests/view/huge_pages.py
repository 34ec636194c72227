"""The scanvdb executable's memory comes from mimalloc with 2 MiB pages asked for
(tools/HugePages.cpp), read from the kernel's own record of a running process: a `scanvdb
view` that has rendered a frame holds anonymous mappings advised for huge pages ("hg" in
their VmFlags in /proc/PID/smaps). glibc's malloc never gives that advice (nor does the
sanitizer build's allocator), and `MIMALLOC_LARGE_OS_PAGES=0` in the environment turns it off.

Usage: huge_pages.py SCANVDB WORKDIR ALLOCATOR (mimalloc or system: what CMake built)
"""

import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from viewtest import Viewer, fail  # noqa: E402

exe, work, allocator = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
if allocator not in ("mimalloc", "system"):
    fail("unknown allocator %r" % allocator)
N = 48
raw = os.path.join(work, "ramp.raw")
with open(raw, "wb") as f:
    f.write(struct.pack("<%df" % N ** 3, *[(i % N) / (N - 1.0) for i in range(N ** 3)]))


def advised_mappings(pid):
    """Anonymous mappings of PID whose VmFlags carry hg, as their "start-end" in hex."""
    found, head = [], None
    with open("/proc/%d/smaps" % pid) as smaps:
        for line in smaps:
            first = line.split(None, 1)[0]
            if "-" in first and not first.endswith(":"):
                parts = line.split()
                # start-end perms offset dev inode [path]: anonymous when no path follows
                head = (first, len(parts) < 6)
            elif first == "VmFlags:" and head and head[1] and "hg" in line.split()[1:]:
                found.append(head[0])
    return found


def run(env):
    v = Viewer(exe, [raw, "--raw", "%d,%d,%d" % (N, N, N), "--type", "f32"], cwd=work, env=env)
    try:
        st, _, body = v.get("/api/frame", {"mode": "phong", "iso": 0.5, "w": 256, "h": 256})
        if st != 200 or not body:
            fail("frame: status %d" % st)
        return advised_mappings(v.proc.pid)
    finally:
        if v.stop() != 0:
            fail("scanvdb view did not exit 0 on SIGTERM")


# The kernel's mode: "[always] madvise never" and the like; absent without THP support.
mode_file = "/sys/kernel/mm/transparent_hugepage/enabled"
mode = open(mode_file).read().strip() if os.path.exists(mode_file) else "absent"
thp = mode != "absent" and "[never]" not in mode
default = run({})
off = run({"MIMALLOC_LARGE_OS_PAGES": "0"})
if allocator == "mimalloc" and thp:
    if not default:
        fail("no mapping of the running viewer is advised for huge pages (THP: %s)" % mode)
    print("huge pages: %d advised mappings, e.g. %s" % (len(default), default[0]))
elif allocator == "mimalloc":
    # mimalloc may or may not advise memory the kernel will not back with huge pages.
    print("transparent huge pages are off in this kernel (%s): only the opt-out is checked" % mode)
elif default:
    fail("system build holds advised mappings (THP: %s): %s" % (mode, default[:3]))
if off:
    fail("MIMALLOC_LARGE_OS_PAGES=0 still gave advised mappings: %s" % off[:3])
print("ok")
