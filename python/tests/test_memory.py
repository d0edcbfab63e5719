"""The extension does not leak: encode, decode, stream and edit in a loop, the process's
resident memory and Python's traced allocations stay flat."""

import ctypes
import gc
import os
import tracemalloc

import ripple
from conftest import grid


def rss_kib() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


def pin_mmap_threshold():
    """glibc moves its mmap threshold up to the largest block freed so far, so which tests
    ran before decides whether a decoder's 16 MiB input buffer is mmapped (given back on
    free) or carved from the heap (kept resident, and written all over under meson's
    MALLOC_PERTURB_): a one-off RSS step that is no leak. A fixed threshold (128 KiB, the
    default) keeps large blocks mmapped whatever ran before."""
    try:
        libc = ctypes.CDLL(None)
        libc.mallopt(-3, 128 * 1024)  # M_MMAP_THRESHOLD
    except (OSError, AttributeError):  # not glibc: nothing to pin
        pass


def cycle(a, data):
    ripple.decode(data)
    ripple.encode(a.positions, a.triangles)
    d = ripple.Decoder()
    d.feed(data)
    for _ in d:
        pass
    ripple.metrics(a, a)
    ripple.edit(a, {"edits": [{"type": "band", "gains": [0.5]}]}, basis_frames=0)
    try:
        ripple.decode(data[:-20])
    except ripple.TruncatedError:
        pass


def test_flat_memory():
    a = grid(n=40, frames=6)  # 1681 vertices: one leaked frame array is 120 KiB
    data = ripple.encode(a.positions, a.triangles)
    pin_mmap_threshold()
    for _ in range(3):  # warm up: allocator pools, caches
        cycle(a, data)
    gc.collect()
    tracemalloc.start()
    rss = [rss_kib()]
    snap0 = tracemalloc.take_snapshot()
    for _ in range(2):  # two phases of 15 cycles: a leak grows both, a one-off step one
        for _ in range(15):
            cycle(a, data)
        gc.collect()
        rss.append(rss_kib())
    grown = sum(s.size_diff for s in tracemalloc.take_snapshot().compare_to(snap0, "filename"))
    tracemalloc.stop()
    rss_growth = min(rss[1] - rss[0], rss[2] - rss[1])
    # one frame array (or animation) leaked per cycle would be 15 x 120 KiB (1.8 MiB) in each
    # phase; a single step of the allocator (an arena, a page run kept, seen at 1.2 MiB on a
    # loaded machine) lands in one phase only, so the smaller phase's growth is the measure
    assert grown < 2 * 256 * 1024, f"Python allocations grew by {grown} bytes"
    assert rss_growth < 1024, f"RSS grew by {rss[1] - rss[0]} and {rss[2] - rss[1]} KiB"
