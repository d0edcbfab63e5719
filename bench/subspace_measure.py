#!/usr/bin/env python3
"""How much predicting a window's band from the block's own past decoded frames would save
over codec v5 (issue 12 item 1; docs/results.md "Frames predicted from the block's past
frames: measured, not built").

Reads both dumps of a measurement build (src/encode/winenc.c, dump_band() and dump_values():
meson setup B -Dc_args=-DRPL_WIN_DUMP, then RPL_WIN_DUMP=S.res RPL_WIN_DUMP_U=S.bin
B/cli/ripple encode S/anim.pc2 --mesh S/mesh.obj -o S.rpl --step X --window-search off
--hierarchy static --threads 1): per coded band of a window, S.res holds the residual
trajectories D = u - pred of the mode v5 chose (3 count x L, in steps of the band's
quantiser) and S.bin the same band's values: q1 (the frame before the window, decoded), the
inputs u and the reconstructed values (what the decoder has once the window is decoded).

The history of a band is the block's decoded frames before the window: q1 of the block's
first window (its I-frame) and the reconstructed frames of the earlier windows, the last
`--history` H of them (the decoder would hold them: 12 H bytes per coefficient). A window's
frame is predicted only from that history, never from the window's own frames (what a
decoder can form before decoding the window). The references are the history's frames minus
the window's q1 (p_s - q1: a shape the band was in, relative to where the window starts; the
mode's residual D is relative to q1 too for delta / linear / long) or the frames themselves
for an intra band.

Per band and window (the rows of D: n = 3 count trajectories of L frames; a frame is the
band's N = 3 count values), the rate proxy of winbasis_measure.py: sum of log2(1 + |c|)
over the transform coefficients in steps (DCT-II or DST-VII over the window, the cheaper of
the two per band as v5 chooses), plus the side information at `--bits` B bits per number:
  - v5: D as the codec codes it.
  - (A) multi-reference: D's frame t ~ sum_k w_k(t) g_k, g_k = K <= 8 reference frames of the
    history chosen by the encoder (orthogonal matching pursuit on the window's frames), the
    weights a trajectory of P DCT-II terms per reference (P = 1: constant in the window, 2, 3),
    least squares, then quantised (B bits over +-2 per weight trajectory term, the
    reconstruction uses the quantised weights); side: K P weights of B bits, K lags of
    ceil(log2 H) bits, 3 bits for K; the residual D - prediction as v5 codes D.
  - (B) backward subspace: both sides take the top K eigenvectors of the history's references
    (the SVD of the H x N matrix, no side information; a codec would need it bit-exact); the
    window codes each frame's K coordinates (an orthonormal basis: coordinates in steps) as K
    trajectories through the window's transform at the proxy (the codec would code them as
    it codes values), and the residual D - U U^T D as v5 codes D; side: 3 bits for K.
  - each against v5 where it pays (per band and window, the encoder's choice with a bin of
    1 bit more), K (and P) chosen per band and window by the proxy.
The history holds the reconstructed values, the decoder's own at the measured step (not the
inputs u). Band 0's coefficients are taken minus their earlier neighbours' mean, as the codec
predicts them (rpl_win_tpred(), unrounded; --no-neighbours: without, winbasis_measure.py's
proxy, which overstates band 0's gains); the coordinates of (B) are unquantised, and no
coder's contexts are modelled: an optimistic proxy for both forms. (A)'s K is at most 8 and
does not depend on --kmax.

usage: subspace_measure.py [--history H] [--kmax K] [--bits B] [--no-neighbours] [--per-window]
                           [--bands all|coarse|detail] S.res S.bin
       (pairs: S.res S.bin T.res T.bin ...)
"""
import argparse
import math
import struct
import sys

import numpy as np


def dct_basis(L):
    t = np.arange(L)
    return np.array([math.sqrt((1.0 if k == 0 else 2.0) / L) *
                     np.cos(math.pi * (2 * t + 1) * k / (2 * L)) for k in range(L)])


def dst_basis(L):
    t = np.arange(L)
    return np.array([2.0 / math.sqrt(2 * L + 1) *
                     np.sin(math.pi * (2 * k + 1) * (t + 1) / (2 * L + 1)) for k in range(L)])


BASES = {}


def bases(L):
    if L not in BASES:
        BASES[L] = (dct_basis(L), dst_basis(L))
    return BASES[L]


def proxy(C):
    return float(np.log2(1.0 + np.abs(C)).sum())


def v5_proxy(D, M=None):
    """D: trajectories as rows (n x L). The cheaper of DCT-II and DST-VII, as v5 chooses;
    with M (band 0's neighbour mean, n x n), the coefficients minus M's prediction of them."""
    Bc, Bs = bases(D.shape[1])
    return min(proxy(tpred(D @ Bc.T, M)), proxy(tpred(D @ Bs.T, M)))


def tpred(C, M):
    """Band 0's transform-domain prediction (rpl_win_tpred(), unrounded): each coarsest
    vertex's coefficients minus the mean of its earlier neighbours' (M @ C)."""
    return C if M is None else C - M @ C


def neighbour_mean(count, nstart, nbr):
    M = np.zeros((3 * count, 3 * count))
    for j in range(count):
        a, e = nstart[j], nstart[j + 1]
        for x in range(a, e):
            for c in range(3):
                M[3 * j + c, 3 * nbr[x] + c] += 1.0 / (e - a)
    return M


def read_pairs(res_path, bin_path):
    """Yields (band, mode, L, t0, D (n x L), q1 (n), rec (n x L), M) per coded band (M: band
    0's neighbour mean, else None)."""
    with open(res_path, 'rb') as fr, open(bin_path, 'rb') as fb:
        while True:
            h1 = fr.read(20)
            h2 = fb.read(24)
            if len(h1) < 20 or len(h2) < 24:
                return
            band, count, L, mode, kind = struct.unpack('<5I', h1)
            b2, c2, L2, m2, k2, t0 = struct.unpack('<6I', h2)
            if (band, count, L, mode, kind) != (b2, c2, L2, m2, k2):
                raise SystemExit(f'{res_path} / {bin_path}: records out of step')
            n = 3 * count
            M = None
            if band == 0:
                nstart = np.frombuffer(fb.read(4 * (count + 1)), dtype='<u4')
                nbr = np.frombuffer(fb.read(4 * int(nstart[count])), dtype='<u4')
                key = (count, nstart.tobytes(), nbr.tobytes())
                if key not in NBR:
                    NBR[key] = neighbour_mean(count, nstart, nbr)
                M = NBR[key]
            D = np.frombuffer(fr.read(8 * n * L), dtype='<f8').reshape(n, L)
            q1 = np.frombuffer(fb.read(8 * n), dtype='<f8')
            fb.read(8 * n * L)  # u: the encoder's input, not a decoder's
            rec = np.frombuffer(fb.read(8 * n * L), dtype='<f8').reshape(n, L)
            yield band, mode, L, t0, D, q1, rec, M


NBR = {}


KS = (1, 2, 4, 8)
KS_B = (1, 2, 4, 8, 16, 32, 64)  # --kmax bounds it
PS = (1, 2, 3)


def eigvecs(G):
    """The eigenvectors of G^T G as rows, largest first (the right singular vectors of the
    references G, H x n; numpy's SVD: a measurement, a codec would need its own
    deterministic one)."""
    if G.shape[0] == 0:
        return np.zeros((0, G.shape[1]))
    return np.linalg.svd(G, full_matrices=False)[2]


def subspace(D, Vt, kmax, M):
    """(B): the proxy of D (n x L) coded as its coordinates in the first K rows of Vt and the
    residual, for each K of KS_B up to kmax. Returns {K: proxy} (side bits excluded)."""
    out = {}
    Bc, Bs = bases(D.shape[1])
    for K in KS_B:
        if K > min(kmax, Vt.shape[0]):
            break
        U = Vt[:K]                      # K x n, orthonormal rows
        C = U @ D                       # K x L: coordinates of each frame
        R = D - U.T @ C
        best = math.inf
        for B in (Bc, Bs):             # one transform for the band, coordinates included
            best = min(best, proxy(C @ B.T) + proxy(tpred(R @ B.T, M)))
        out[K] = best
    return out


def multiref(D, G, bits, M):
    """(A): K references of G (H x n) chosen greedily, weights of P DCT-II terms quantised to
    `bits` bits over +-2. Returns {(K, P): (proxy of the residual, side bits)}."""
    out = {}
    H = G.shape[0]
    if H == 0:
        return out
    L = D.shape[1]
    Bc, _ = bases(L)
    norms = np.sqrt((G ** 2).sum(axis=1))
    ok = norms > 1e-9
    wstep = 4.0 / (1 << int(bits)) if bits >= 1 else 0.0
    lagbits = math.ceil(math.log2(H)) if H > 1 else 0
    for P in PS:
        if P > L:
            break
        T = D @ Bc[:P].T                # n x P: the window's frames' first P DCT terms
        chosen = []
        R = T.copy()
        for K in range(1, max(KS) + 1):
            if K > H:
                break
            score = np.where(ok, ((G @ R) ** 2).sum(axis=1) / np.maximum(norms, 1e-9) ** 2, -1)
            for c in chosen:
                score[c] = -1
            j = int(np.argmax(score))
            if score[j] <= 0:
                break
            chosen.append(j)
            Gk = G[chosen]              # K x n
            # least squares: a (K x P) = argmin ||T - Gk^T a||, per DCT term
            a, *_ = np.linalg.lstsq(Gk.T, T, rcond=None)
            # the weight trajectory w_k(t) = sum_p a_kp Bc[p, t]; its terms scaled to the
            # weight's own range (Bc[0] = 1 / sqrt(L)) and quantised
            sc = math.sqrt(L)
            if wstep:
                a = np.clip(np.round(a / sc / wstep), -(1 << int(bits - 1)),
                            (1 << int(bits - 1)) - 1) * wstep * sc
            R = T - Gk.T @ a
            if K in KS:
                pred = (Gk.T @ a) @ Bc[:P]  # n x L
                out[(K, P)] = (v5_proxy(D - pred, M), K * P * bits + K * lagbits)
    return out


def measure(res_path, bin_path, H, bits, which, kmax, nbpred):
    tot = dict(v5=0.0, A=0.0, B=0.0, AB=0.0)
    nwin = 0
    taken = dict(A=0, B=0, AB=0)
    nb = 0
    hist = {}    # band -> list of decoded frames (n-vectors), oldest first
    perwin = {}  # the window's first frame -> [history frames, v5, (B), energy, energy in (B)'s span]
    for band, mode, L, t0, D, q1, rec, M in read_pairs(res_path, bin_path):
        if not nbpred:
            M = None
        if t0 == 1 or band not in hist:  # a block's first window: its I-frame only
            hist[band] = [q1.copy()]
        if band == 0:
            nwin += 1
        use = not ((which == 'coarse' and band != 0) or (which == 'detail' and band == 0))
        if use:
            nb += 1
            frames = np.array(hist[band][-H:])
            G = frames if mode == 0 else frames - q1[None, :]
            v5 = v5_proxy(D, M)
            side = 1.0  # the bin: v5 or the new prediction
            a = multiref(D, G, bits, M)
            Vt = eigvecs(G)
            b = subspace(D, Vt, kmax, M)
            pa = min([r + s for r, s in a.values()], default=math.inf) + 3 + side
            pb = min(b.values(), default=math.inf) + 3 + side
            tot['v5'] += v5
            tot['A'] += min(v5 + side, pa)
            tot['B'] += min(v5 + side, pb)
            tot['AB'] += min(v5 + 2 * side, pa + side, pb + side)
            taken['A'] += pa < v5 + side
            taken['B'] += pb < v5 + side
            taken['AB'] += min(pa, pb) < v5 + side
            w = perwin.setdefault(t0, [len(hist[band]), 0.0, 0.0, 0.0, 0.0])
            w[1] += v5
            w[2] += min(v5 + side, pb)
            w[3] += float((D ** 2).sum())
            w[4] += float(((Vt[:kmax] @ D) ** 2).sum())
        for t in range(L):
            hist[band].append(rec[:, t].copy())
        del hist[band][:-H]
    return tot, taken, nwin, nb, perwin


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--history', type=int, default=64, help='past frames kept (default 64)')
    ap.add_argument('--bits', type=float, default=8.0, help='bits per coded weight (default 8)')
    ap.add_argument('--kmax', type=int, default=8, help='(B): most basis vectors (default 8)')
    ap.add_argument('--no-neighbours', action='store_true',
                    help="band 0 without its neighbours' prediction (winbasis_measure.py's proxy)")
    ap.add_argument('--per-window', action='store_true',
                    help="(B)'s change and the energy in its span per window of the block")
    ap.add_argument('--bands', choices=('all', 'coarse', 'detail'), default='all')
    ap.add_argument('dumps', nargs='+')
    a = ap.parse_args()
    if len(a.dumps) % 2:
        ap.error('dumps come in pairs: S.res S.bin')
    print(f'history {a.history}, {a.bits:g} bits per weight, (B) K <= {a.kmax}, bands {a.bands}, '
          f'band 0 neighbour prediction {"off" if a.no_neighbours else "on"}')
    print()
    print('| dump | windows / bands | v5 proxy bits | (A) where it pays | (B) where it pays | '
          'either | bands taken A / B / either |')
    print('|---|---:|---:|---:|---:|---:|---:|')
    per = []
    for i in range(0, len(a.dumps), 2):
        tot, taken, nwin, nb, perwin = measure(a.dumps[i], a.dumps[i + 1], a.history, a.bits, a.bands, a.kmax,
                                       not a.no_neighbours)
        v5 = tot['v5']
        pct = {k: 100 * (tot[k] / v5 - 1) if v5 else 0.0 for k in ('A', 'B', 'AB')}
        print(f"| {a.dumps[i + 1]} | {nwin} / {nb} | {v5:.0f} | {pct['A']:+.1f} % | "
              f"{pct['B']:+.1f} % | {pct['AB']:+.1f} % | {taken['A']} / {taken['B']} / "
              f"{taken['AB']} |")
        if a.per_window:
            per.append((a.dumps[i + 1], perwin))
    for p, perwin in per:
        print()
        print(f"{p}, per window (its first frame in the block; its history's frames): (B)'s proxy change where it "
              f"pays, and the share of the window residual's energy in the span of (B)'s first "
              f"{a.kmax} vectors")
        print()
        for w in sorted(perwin):
            h, v5, b, e, eb = perwin[w]
            print(f"- frame {w} ({h}): {100 * (b / v5 - 1) if v5 else 0.0:+.1f} %, "
                  f"{100 * eb / e if e else 0.0:.1f} %")
    return 0


if __name__ == '__main__':
    sys.exit(main())
