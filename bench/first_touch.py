"""What the first write to fresh memory costs: MIB MiB of anonymous memory written one byte per
4 KiB page, as ordinary pages and as a 2 MiB-aligned block advised for huge pages
(madvise(MADV_HUGEPAGE)); the fastest and slowest of RUNS, the loop's own time included (about
2 ms for 88 MiB). docs/BENCHMARKS.md ("Before and after: huge pages") quotes it.

Usage: first_touch.py [MIB (default 88)] [RUNS (default 5)]
"""

import ctypes
import mmap
import sys
import time

MIB = float(sys.argv[1]) if len(sys.argv) > 1 else 88.0
RUNS = int(sys.argv[2]) if len(sys.argv) > 2 else 5
HUGE = 2 << 20
size = -(-int(MIB * (1 << 20)) // HUGE) * HUGE


def address(m):
    """Where the mapping @a m starts."""
    c = ctypes.c_char.from_buffer(m)
    a = ctypes.addressof(c)
    del c
    return a


def touch(advise):
    # One huge page more than needed, so that an aligned block of `size` lies inside.
    m = mmap.mmap(-1, size + HUGE, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS)
    a = address(m)
    start = -(-a // HUGE) * HUGE - a
    if advise:
        m.madvise(mmap.MADV_HUGEPAGE, start, size)
    t = time.perf_counter()
    for off in range(start, start + size, 4096):
        m[off] = 1
    dt = time.perf_counter() - t
    m.close()
    return dt


for advise in (False, True):
    times = sorted(touch(advise) for _ in range(RUNS))
    print("%-24s %6.1f MiB: %7.1f-%7.1f ms" % ("advised for huge pages" if advise else "4 KiB pages",
                                            size / (1 << 20), 1e3 * times[0], 1e3 * times[-1]))
