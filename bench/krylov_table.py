#!/usr/bin/env python3
"""The table of docs/results.md "Fewer passes to the same fixed point" from bench_krylov's
outputs, one per sequence (DIR/SEQ.txt, as `bench_krylov --every 20 S/anim.pc2 > DIR/SEQ.txt`
writes them).

usage: krylov_table.py DIR

Cells: the distance to the fixed point / the prediction error, each against 9 x 1.3 (the
codec's σ), all levels. A family with a parameter (Chebyshev's lower bound, the two-level
aggregates) appears at each iteration count with the one parameter whose geometric mean of
the prediction-error ratio over the sequences is lowest: one value for every sequence, as a
decoder-side rule or a stream field would fix it."""
import math
import os
import re
import sys

LINE = re.compile(r"^(.*?)\s+cost\s+([\d.]+) fixed (\S+) fixed0 (\S+) pred (\S+) pred0 (\S+)")

# (family prefix, the part of the name that is the iteration count); the rest is the parameter
FAMILIES = [
    ("gs", r"gs (\d+)x1\.3$"),
    ("sgs", r"sgs (\d+)x1$"),
    ("jcheb", r"jcheb n(\d+) a/b=(\S+)$"),
    ("scheb", r"scheb n(\d+) (w\S+ a=\S+)$"),
    ("cg", r"cg n(\d+) \(nonlinear\)$"),
    ("pcg", r"pcg-ssor n(\d+) \(nonlinear\)$"),
    ("tl", r"tl nu(\d+) (depth\d \w+)$"),
    ("tlnone", r"tl nu(\d+) (none)$"),
    ("defl", r"defl (m4 [4-8]\+0|m(?:16|64) [48]\+0)$"),
    ("fixed", r"(fixed point)$"),
]

LABEL = {
    "gs": "Gauss-Seidel {n} x 1.3",
    "sgs": "symmetric Gauss-Seidel {n} x 1.0",
    "jcheb": "Chebyshev-Jacobi, {n} products ({p})",
    "scheb": "Chebyshev-SSOR, {n} iterations ({p})",
    "cg": "CG, {n} iterations (nonlinear)",
    "pcg": "PCG-SSOR(1.3), {n} iterations (nonlinear)",
    "tl": "two-level, {n}+{n} sweeps, exact coarse solve ({p})",
    "tlnone": "the same {n}+{n} sweeps without the correction",
    "defl": "deflation, {n}",
    "fixed": "the fixed point",
}


def read(path):
    out = {}
    for line in open(path):
        m = LINE.match(line)
        if m:
            name = m.group(1).strip()
            out[name] = tuple(float(m.group(i)) for i in range(2, 7))
    return out


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: krylov_table.py DIR")
    d = sys.argv[1]
    seqs = sorted(f[:-4] for f in os.listdir(d) if f.endswith(".txt"))
    data = {s: read(os.path.join(d, s + ".txt")) for s in seqs}
    names = [n for n in data[seqs[0]] if all(n in data[s] for s in seqs)]

    def ratio(s, n, i):
        return data[s][n][i] / data[s]["lib 9x1.3"][i]

    def geo(n, i):
        r = [ratio(s, n, i) for s in seqs]
        if min(r) <= 0:
            return 0.0
        return math.exp(sum(math.log(x) for x in r) / len(r))

    rows = []
    for fam, pat in FAMILIES:
        groups = {}
        for n in names:
            m = re.match(pat, n)
            if m:
                key = int(m.group(1)) if m.group(1).isdigit() else m.group(1)
                groups.setdefault(key, []).append((n, m.group(2) if m.lastindex > 1 else ""))
        order = (lambda g: (int(g.split()[0][1:]), g)) if fam == "defl" else None
        for it in sorted(groups, key=order):
            best = min(groups[it], key=lambda c: geo(c[0], 3))
            rows.append((fam, it, best[0], best[1]))
    print("| σ | cost | " + " | ".join(seqs) + " | geo. mean |")
    print("|---|---|" + "---|" * (len(seqs) + 1))
    for fam, it, name, par in rows:
        cost = data[seqs[0]][name][0]
        cells = ["%.2f / %.3f" % (ratio(s, name, 1), ratio(s, name, 3)) for s in seqs]
        cells.append("%.2f / %.3f" % (geo(name, 1), geo(name, 3)))
        label = LABEL[fam].format(n=it, p=par)
        print("| %s | %.1f | %s |" % (label, cost, " | ".join(cells)))
    print()
    print("9 x 1.3 absolute (fixed-point distance / prediction error, RMS / diagonal): " +
          ", ".join("%s %.2e / %.2e" % (s, data[s]["lib 9x1.3"][1], data[s]["lib 9x1.3"][3])
                    for s in seqs))


if __name__ == "__main__":
    main()
