#!/usr/bin/env python3
"""How much a temporal basis learned from the window (its KLT) would save over the fixed
DCT-II / DST-VII bases of codec v5 (issue 12, docs/results.md "A basis learned from the
window: measured before building").

Reads the residual trajectories the encoder's window coder transforms, as a measurement
build dumps them (src/encode/winenc.c, dump_band(): meson setup B -Dc_args=-DRPL_WIN_DUMP,
then RPL_WIN_DUMP=S.bin B/cli/ripple encode ... --window-search off --hierarchy static
--step X): per coded band of a window a head (u32 band, count, L, mode, kind), then
count x 3 trajectories of L doubles, in steps of the band's quantiser.

For each band of each window (n = 3 count trajectories of L frames, the rows of D) it
compares, per basis B (orthonormal, L x L):
  - the energy captured by r basis vectors, r = 1, 2, 4, 8, L / 2: the first r frequencies
    for DCT-II and DST-VII (the codec codes frequencies from 0 up), the r largest
    eigenvalues for the KLT (the eigenvectors of D^T D, the best any r vectors can do);
  - a rate proxy: sum over the coefficients C = D B^T of log2(1 + |C|) bits (step 1: the
    values are in steps), plus for a learned basis its own cost: each vector of it that
    carries a coefficient of magnitude >= 1/2 (the others would be dropped) sent as L - 1
    values of `--basis-bits` bits (the last follows from the norm).
Bases: "dct", "dst", "v5" (the cheaper of the two per band: what codec v5 chooses),
"klt_band" (a KLT per band and window), "klt_win" (one KLT per window, from every band's
trajectories), each learned basis against "v5"; and "klt_win" only in the windows where
its proxy, basis included, is below v5's (an encoder's choice per window). Needs numpy (/tmp/tvenv/bin/python3 here).

--bands: all (default), coarse (band 0 only: the coarsest positions, which the codec also
predicts from their neighbours in the transform domain, a gain this proxy does not see) or
detail (the other bands).

usage: winbasis_measure.py [--basis-bits B] [--bands all|coarse|detail] DUMP.bin...
"""
import argparse
import math
import struct
import sys

import numpy as np


def dct_basis(L):
    t = np.arange(L)
    B = np.array([math.sqrt((1.0 if k == 0 else 2.0) / L) *
                  np.cos(math.pi * (2 * t + 1) * k / (2 * L)) for k in range(L)])
    return B


def dst_basis(L):
    t = np.arange(L)
    return np.array([2.0 / math.sqrt(2 * L + 1) *
                     np.sin(math.pi * (2 * k + 1) * (t + 1) / (2 * L + 1)) for k in range(L)])


def read_records(path):
    """Yields (band, mode, kind, D) with D of shape (3 count, L)."""
    with open(path, 'rb') as f:
        while True:
            head = f.read(20)
            if len(head) < 20:
                return
            band, count, L, mode, kind = struct.unpack('<5I', head)
            n = 3 * count * L
            raw = f.read(8 * n)
            if len(raw) < 8 * n:
                raise SystemExit(f'{path}: truncated record')
            yield band, mode, kind, np.frombuffer(raw, dtype='<f8').reshape(3 * count, L)


def klt(D):
    """Eigenvectors of D^T D as rows, largest eigenvalue first (numpy's symmetric solver:
    a measurement; a codec would need a deterministic Jacobi of its own)."""
    w, V = np.linalg.eigh(D.T @ D)
    order = np.argsort(w)[::-1]
    return V[:, order].T


def proxy(C):
    return float(np.log2(1.0 + np.abs(C)).sum())


def learned_cost(C, L, bits):
    used = int((np.abs(C).max(axis=0) >= 0.5).sum()) if C.size else 0
    return used * (L - 1) * bits, used


RS = (1, 2, 4, 8, 16)


def measure(path, bits, which):
    tot = {k: 0.0 for k in ('dct', 'dst', 'v5', 'klt_band', 'klt_win', 'klt_band_basis',
                            'klt_win_basis', 'klt_win_or_v5')}
    win_v5 = [0.0]  # the current window's v5 proxy
    energy = {k: np.zeros(len(RS)) for k in ('dct', 'dst', 'klt_band', 'klt_win')}
    etotal = 0.0
    bases = {}
    windows = 0
    bands = 0
    win = []  # the current window's records

    def flush_window():
        nonlocal windows
        if not win:
            return
        windows += 1
        L = win[0][3].shape[1]
        allD = np.vstack([r[3] for r in win])
        K = klt(allD)
        Cw = allD @ K.T
        cost, _ = learned_cost(Cw, L, bits)
        tot['klt_win'] += proxy(Cw) + cost
        tot['klt_win_basis'] += cost
        # the encoder's choice per window (a flag's bit aside): the learned basis where it
        # pays, else v5's bases
        tot['klt_win_or_v5'] += min(proxy(Cw) + cost, win_v5[0])
        win_v5[0] = 0.0
        e = (Cw ** 2).sum(axis=0)
        for i, r in enumerate(RS):
            energy['klt_win'][i] += e[:min(r, L)].sum()
        win.clear()

    for band, mode, kind, D in read_records(path):
        if band == 0:
            flush_window()
        if (which == 'coarse' and band != 0) or (which == 'detail' and band == 0):
            continue
        bands += 1
        L = D.shape[1]
        if L not in bases:
            bases[L] = (dct_basis(L), dst_basis(L))
        Bc, Bs = bases[L]
        Cc, Cs = D @ Bc.T, D @ Bs.T
        pc, ps = proxy(Cc), proxy(Cs)
        tot['dct'] += pc
        tot['dst'] += ps
        tot['v5'] += min(pc, ps)
        win_v5[0] += min(pc, ps)
        K = klt(D)
        Ck = D @ K.T
        cost, _ = learned_cost(Ck, L, bits)
        tot['klt_band'] += proxy(Ck) + cost
        tot['klt_band_basis'] += cost
        etotal += float((D ** 2).sum())
        for name, C in (('dct', Cc), ('dst', Cs), ('klt_band', Ck)):
            e = (C ** 2).sum(axis=0)
            for i, r in enumerate(RS):
                energy[name][i] += e[:min(r, L)].sum()
        win.append((band, mode, kind, D))
    flush_window()
    return tot, energy, etotal, windows, bands


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--basis-bits', type=float, default=8.0,
                    help='bits per value of a learned basis vector (default 8)')
    ap.add_argument('--bands', choices=('all', 'coarse', 'detail'), default='all')
    ap.add_argument('dumps', nargs='+')
    a = ap.parse_args()
    print('| dump | windows / bands | proxy bits: DCT-II | DST-VII | v5 (per band) | KLT per band '
          '(basis) | KLT per window (basis) | KLT band vs v5 | KLT window vs v5 | KLT window '
          'where it pays vs v5 |')
    print('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|')
    rows = []
    for p in a.dumps:
        tot, energy, etotal, windows, bands = measure(p, a.basis_bits, a.bands)
        v5 = tot['v5']
        print(f"| {p} | {windows} / {bands} | {tot['dct']:.0f} | {tot['dst']:.0f} | {v5:.0f} | "
              f"{tot['klt_band']:.0f} ({tot['klt_band_basis']:.0f}) | "
              f"{tot['klt_win']:.0f} ({tot['klt_win_basis']:.0f}) | "
              f"{100 * (tot['klt_band'] / v5 - 1):+.1f} % | "
              f"{100 * (tot['klt_win'] / v5 - 1):+.1f} % | "
              f"{100 * (tot['klt_win_or_v5'] / v5 - 1):+.1f} % |")
        rows.append((p, energy, etotal))
    print()
    print('Energy captured by r vectors (share of the residuals\' energy):')
    print()
    print('| dump | basis | ' + ' | '.join(f'r = {r}' for r in RS) + ' |')
    print('|---|---|' + '---:|' * len(RS))
    for p, energy, etotal in rows:
        for name in ('dct', 'dst', 'klt_band', 'klt_win'):
            print(f'| {p} | {name} | ' +
                  ' | '.join(f'{100 * x / etotal:.2f} %' for x in energy[name]) + ' |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
