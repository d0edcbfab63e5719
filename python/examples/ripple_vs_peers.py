#!/usr/bin/env python3
"""ripple against its peers on one sequence: the table of docs/results.md ("Codec v1 against
the peers"), without a notebook.

    python3 python/examples/ripple_vs_peers.py dance
    python3 python/examples/ripple_vs_peers.py cloth-flag --ripple build/cli/ripple

What it does, as docs/results.md describes it:

1. ``ripple rd DATA/SEQ/anim.pc2 --steps 5e-05,...,0.0032 -o CSV`` (relative steps doubling,
   every point encoded, decoded by the library and measured: one tidy CSV row each);
2. reads the peers' rows of the peer harness (``../shared/bench/results/SEQ.csv``);
3. for each target (KG 0.25 and 0.5 %, mean normal error 1 and 3 degrees) finds the rate at
   which each codec reaches it, interpolating log(bpvf) linearly in log(error) between the
   two settings around the target; "best peer" is the smallest of Draco (edgebreaker, per
   frame), meshopt abs / delta + zstd and quant + delta (1st / 2nd order) + zstd; the PCA
   trajectory codec (a block codec, not streamable) is reported beside them at KG 0.25;
4. prints the row, and the row docs/results.md has for the sequence, to compare.

Only the standard library and the ripple program are needed. When the shared data or the
peers' results are not there (a checkout without ../shared), it says so and exits 0.
"""
import argparse
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile
from typing import Dict, List, Optional, Sequence, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SHARED = os.path.join(os.path.dirname(ROOT), "shared")
STEPS = [5e-5 * 2 ** k for k in range(7)]  # 5e-5 ... 3.2e-3
STREAMABLE_PEERS = ("draco_edgebreaker", "meshopt_abs_zstd", "meshopt_delta_zstd",
                    "quant_delta_zstd", "quant_delta2_zstd")
PCA = "pca_traj"
TARGETS = (("kg", 0.25), ("kg", 0.5), ("normal_mean_deg", 1.0), ("normal_mean_deg", 3.0))

Point = Tuple[float, float]  # (bpvf, error)


def rate_at(points: Sequence[Point], target: float) -> Optional[float]:
    """The rate at which error reaches target: log(bpvf) linear in log(error) between the two
    settings around it (adjacent in error). None when no pair of settings brackets it (or an
    error is not positive)."""
    pts = sorted((e, b) for b, e in points if b > 0 and e > 0 and math.isfinite(e))
    for (e0, b0), (e1, b1) in zip(pts, pts[1:]):
        if e0 <= target <= e1:
            if e1 == e0:
                return min(b0, b1)
            t = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(b0) + t * (math.log(b1) - math.log(b0)))
    return None


def read_rows(path: str) -> List[Dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def series(rows: Sequence[Dict[str, str]], key: str, name: str, metric: str) -> List[Point]:
    return [(float(r["bpvf"]), float(r[metric])) for r in rows
            if r[key] == name and r[metric] not in ("", "nan")]


def best_peer(peers: Sequence[Dict[str, str]], metric: str,
              target: float) -> Tuple[Optional[float], Optional[str]]:
    best: Tuple[Optional[float], Optional[str]] = (None, None)
    for name in STREAMABLE_PEERS:
        r = rate_at(series(peers, "peer", name, metric), target)
        if r is not None and (best[0] is None or r < best[0]):
            best = (r, name)
    return best


def table_row(seq: str, ours: Sequence[Dict[str, str]],
              peers: Sequence[Dict[str, str]]) -> List[str]:
    """The cells of docs/results.md's row: for each target ripple's bpvf, the best peer's and
    their ratio; then pca_traj at KG 0.25."""
    cells = [seq]
    for metric, target in TARGETS:
        mine = rate_at(series(ours, "codec", "ripple", metric), target)
        theirs, _ = best_peer(peers, metric, target)
        ripple_max = max((b for b, _ in series(ours, "codec", "ripple", metric)), default=0)
        cells.append(f"{mine:.2f}" if mine is not None else f"> {ripple_max:.2f}")
        cells.append(f"{theirs:.2f}" if theirs is not None else "n/a")
        cells.append(f"{mine / theirs:.2f}" if mine is not None and theirs else "n/a")
    pca = rate_at(series(peers, "peer", PCA, "kg"), 0.25)
    cells.append(f"{pca:.2f}" if pca is not None else "n/a")
    return cells


HEADER = ["sequence", "ripple KG 0.25", "best peer", "ratio", "ripple KG 0.5", "best peer",
          "ratio", "ripple normal 1°", "best peer", "ratio", "ripple 3°", "best peer", "ratio",
          "PCA-traj KG 0.25"]


def documented_row(seq: str) -> Optional[str]:
    """The row of docs/results.md's "Codec v1 against the peers" table for seq."""
    try:
        text = open(os.path.join(ROOT, "docs", "results.md")).read()
    except OSError:
        return None
    part = text.split("### Codec v1 against the peers", 1)
    if len(part) < 2:
        return None
    for line in part[1].splitlines():
        if line.startswith(f"| {seq} |"):
            return line
    return None


def find_ripple(given: Optional[str]) -> Optional[str]:
    for p in (given, os.environ.get("RPL_RIPPLE"), os.path.join(ROOT, "build", "cli", "ripple"),
              shutil.which("ripple")):
        if p and os.access(p, os.X_OK):
            return p
    return None


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sequence", nargs="?", default="dance")
    ap.add_argument("--data", default=os.path.join(SHARED, "data"),
                    help="folder of the sequences (SEQ/anim.pc2 + SEQ/mesh.obj)")
    ap.add_argument("--peers", default=os.path.join(SHARED, "bench", "results"),
                    help="folder of the peer harness's results (SEQ.csv)")
    ap.add_argument("--ripple", help="the ripple program (default: $RPL_RIPPLE, build/, PATH)")
    ap.add_argument("--steps", default=",".join(f"{s:g}" for s in STEPS),
                    help="ripple's relative steps (default 5e-05 ... 0.0032, doubling)")
    ap.add_argument("--csv", help="keep ripple's rd CSV here")
    args = ap.parse_args(argv)

    anim = os.path.join(args.data, args.sequence, "anim.pc2")
    peer_csv = os.path.join(args.peers, args.sequence + ".csv")
    for what, path in (("the sequence", anim), ("the peers' results", peer_csv)):
        if not os.path.exists(path):
            print(f"skip: {what} ({path}) is not there; nothing to compare")
            return 0
    prog = find_ripple(args.ripple)
    if prog is None:
        print("ripple_vs_peers: the ripple program was not found (give --ripple)",
              file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        out = args.csv or os.path.join(tmp, "rd.csv")
        cmd = [prog, "rd", anim, "--steps", args.steps, "-o", out, "-q", "-f"]
        r = subprocess.run(cmd)
        if r.returncode != 0:
            print(f"ripple_vs_peers: {' '.join(cmd)} exited with {r.returncode}",
                  file=sys.stderr)
            return 1
        ours = read_rows(out)
    peers = read_rows(peer_csv)
    cells = table_row(args.sequence, ours, peers)
    print("| " + " | ".join(HEADER) + " |")
    print("|" + "---|" * len(HEADER))
    print("| " + " | ".join(cells) + " |")
    doc = documented_row(args.sequence)
    if doc:
        print("\ndocs/results.md (ripple KG 0.25 | best peer | ratio | KG 0.5 | ratio | 1° | "
              "best peer | ratio | 3° | ratio | PCA-traj):")
        print(doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
