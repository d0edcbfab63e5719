#!/usr/bin/env python3
"""Popping of an edit: the temporal second difference of the edit displacement D = EDITED -
INPUT (PC2 files of the same vertices and frames), per frame the mean over vertices of
|D(f+1) - 2 D(f) + D(f-1)|, divided by the input's bounding-box diagonal; prints its maximum
and median over the frames for each EDITED (docs/editing.md, "Time-varying hierarchy").

usage: bench/edit_pop.py INPUT.pc2 EDITED.pc2 [EDITED.pc2 ...]   (needs python3-numpy)"""
import sys

import numpy as np


def pc2(path):
    b = open(path, 'rb').read()
    if b[:12] != b'POINTCACHE2\0':
        sys.exit('%s: not a PC2 file' % path)
    nv = int.from_bytes(b[16:20], 'little')
    nf = int.from_bytes(b[28:32], 'little')
    return np.frombuffer(b[32:32 + 12 * nv * nf], dtype='<f4').reshape(nf, nv, 3).astype(np.float64)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    x = pc2(sys.argv[1])
    pts = x.reshape(-1, 3)
    diag = np.linalg.norm(pts.max(0) - pts.min(0))
    for p in sys.argv[2:]:
        e = pc2(p)
        if e.shape != x.shape:
            sys.exit('%s: %s frames x vertices, the input has %s' % (p, e.shape[:2], x.shape[:2]))
        d = e - x
        s = np.linalg.norm(d[2:] - 2 * d[1:-1] + d[:-2], axis=2).mean(1) / diag
        print('%s: max %.3g, median %.3g of the diagonal' % (p, s.max(), np.median(s)))


main()
