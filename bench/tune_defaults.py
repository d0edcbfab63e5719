#!/usr/bin/env python3
"""The quantiser's defaults measured one parameter at a time: bpvf at 1 deg and at KG 0.25.

usage: tune_defaults.py steps --ripple RIPPLE --data DIR --out OUT [--jobs N] [--seqs S,S]
       tune_defaults.py run   --ripple RIPPLE --data DIR --out OUT [--jobs N] [--seqs S,S]
                              CONFIG...
       tune_defaults.py table --out OUT [--seqs S,S] [--base CONFIG] CONFIG...

CONFIG is `default` or options joined by `+`, each NAME=VALUE for `ripple rd --NAME VALUE`:
`level-ratio=0.65`, `tangent-ratio=2+lambda=0.1`.

`steps` encodes every sequence DIR/S/anim.pc2 (mesh DIR/S/mesh.obj) once at --step 0.001
(kept if OUT/probe-S.csv exists) and writes OUT/steps.txt: four relative steps per sequence, log-spaced from 0.7x the smaller
to 1.4x the larger of the two steps that reach 1 deg and KG 0.25 if the error is
proportional to the step (it nearly is; where it is not, a step may be added to the file by
hand, as chicken-crossing's 5.5e-5 was). The same steps then serve every CONFIG, so each
configuration's front is sampled at the same places.

`run` runs `ripple rd ... --steps <those> -o OUT/S--CONFIG.csv -q` for every CONFIG and
sequence not yet measured (an existing CSV is kept: a run can be resumed), at most N at
once, in the order given (so that a grid value can be judged, and dropped, early).

`table` reads each sequence's rate-distortion front (the points no cheaper point beats) and
interpolates the bpvf at mean normal error 1 deg and at KG 0.25 between the two points
around the target, log bpvf linear in log error (as the peer harness's tables are read),
and prints, per CONFIG and sequence, the change against `default` (or --base), with the
worst and the mean over the sequences. A target at most 5 % (in error) beyond the sampled front is read
off the end segment's line, marked "*"; one further out prints as "-" and keeps the
CONFIG's worst and mean out (they would not be over the same sequences).
"""
import argparse
import concurrent.futures
import csv
import math
import os
import subprocess
import sys

SEQS = ["walking-cat", "horse-gallop", "elastic-cow", "dance", "chicken-crossing",
        "cloth-drape", "cloth-flag"]
EXTRAPOLATE = math.log(1.05)  # a target at most 5 % beyond the sampled errors
TARGETS = [("normal_mean_deg", 1.0, "1 deg"), ("kg", 0.25, "KG 0.25")]


def rd(args, seq, steps, extra, csv_path):
    data = os.path.join(args.data, seq)
    cmd = [args.ripple, "rd", os.path.join(data, "anim.pc2"), "--mesh",
           os.path.join(data, "mesh.obj"), "--steps", steps] + extra + ["-o", csv_path, "-q"]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit("tune_defaults: %s failed (exit %d):\n%s" % (" ".join(cmd), run.returncode,
                                                               run.stderr[-2000:]))
    return " ".join(cmd)


def config_options(config):
    if config == "default":
        return []
    out = []
    for item in config.split("+"):
        name, sep, value = item.partition("=")
        if not sep or not name or not value:
            sys.exit("tune_defaults: configuration %r: expected NAME=VALUE[+NAME=VALUE...]"
                     % config)
        out += ["--" + name, value]
    return out


def run_all(args, jobs):
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        for cmd in pool.map(lambda j: rd(args, *j), jobs):
            print(cmd, flush=True)


def cmd_steps(args):
    jobs = [(s, "0.001", [], os.path.join(args.out, "probe-%s.csv" % s)) for s in args.seqs]
    run_all(args, [j for j in jobs if not os.path.exists(j[3])])
    with open(os.path.join(args.out, "steps.txt"), "w") as f:
        for s in args.seqs:
            row = next(csv.DictReader(open(os.path.join(args.out, "probe-%s.csv" % s))))
            want = [0.001 * t / float(row[k]) for k, t, _ in TARGETS]
            lo, hi = 0.7 * min(want), 1.4 * max(want)
            f.write("%s %s\n" % (s, ",".join("%.3g" % (lo * (hi / lo) ** (i / 3))
                                                for i in range(4))))


def read_steps(args):
    path = os.path.join(args.out, "steps.txt")
    try:
        return dict(line.split() for line in open(path) if line.strip())
    except OSError as e:
        sys.exit("tune_defaults: %s: %s (run `steps` first)" % (path, e.strerror))


def cmd_run(args):
    steps = read_steps(args)
    jobs = []
    for config in args.configs:
        for s in args.seqs:
            path = os.path.join(args.out, "%s--%s.csv" % (s, config))
            if not os.path.exists(path):
                jobs.append((s, steps[s], config_options(config), path))
    run_all(args, jobs)


def front(rows, key):
    pts = sorted((float(r["bpvf"]), float(r[key])) for r in rows)
    f, best = [], float("inf")
    for b, e in pts:
        if e < best:
            f.append((b, e))
            best = e
    return f


def at(f, t):
    """(bpvf, extrapolated) at error t on front f, or None; beyond the front's ends by at
    most EXTRAPOLATE (in log error) the end segment's line is extended, and said so."""
    def line(p0, p1):
        (b0, e0), (b1, e1) = p0, p1
        u = (math.log(t) - math.log(e0)) / (math.log(e1) - math.log(e0))
        return math.exp(math.log(b0) + u * (math.log(b1) - math.log(b0)))
    for p0, p1 in zip(f, f[1:]):
        if p0[1] >= t >= p1[1]:
            return line(p0, p1), False
    if len(f) >= 2 and 0 < math.log(f[-1][1] / t) <= EXTRAPOLATE:
        return line(f[-2], f[-1]), True
    if len(f) >= 2 and 0 < math.log(t / f[0][1]) <= EXTRAPOLATE:
        return line(f[0], f[1]), True
    return None


def bpvf_at_targets(path):
    if not os.path.exists(path):
        return None
    rows = list(csv.DictReader(open(path)))
    return [at(front(rows, k), t) for k, t, _ in TARGETS]


def value(v):
    return "%.4f%s" % (v[0], "*" if v[1] else "")


def cmd_table(args):
    base = {s: bpvf_at_targets(os.path.join(args.out, "%s--%s.csv" % (s, args.base)))
            for s in args.seqs}
    print("| configuration | target | " + " | ".join(args.seqs) + " | worst | mean |")
    print("|---|---|" + "---:|" * (len(args.seqs) + 2))
    for i, (_, _, label) in enumerate(TARGETS):
        print("| %s | %s | %s | | |" % (args.base.replace("+", " "), label, " | ".join(
            value(base[s][i]) if base[s] and base[s][i] else "-" for s in args.seqs)))
    for config in args.configs:
        if config == args.base:
            continue
        got = {s: bpvf_at_targets(os.path.join(args.out, "%s--%s.csv" % (s, config)))
               for s in args.seqs}
        for i, (_, _, label) in enumerate(TARGETS):
            cells, changes = [], []
            for s in args.seqs:
                b, g = base[s] and base[s][i], got[s] and got[s][i]
                if b and g:
                    changes.append(100.0 * (g[0] / b[0] - 1.0))
                    cells.append("%+.1f %%%s" % (changes[-1], "*" if b[1] or g[1] else ""))
                else:
                    cells.append("-")
            whole = len(changes) == len(args.seqs)
            print("| %s | %s | %s | %s | %s |" % (
                config.replace("+", " "), label, " | ".join(cells),
                "%+.1f %%" % max(changes) if whole else "-",
                "%+.2f %%" % (sum(changes) / len(changes)) if whole else "-"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["steps", "run", "table"])
    ap.add_argument("configs", nargs="*", default=["default"])
    ap.add_argument("--ripple", default="build/cli/ripple")
    ap.add_argument("--data", default="../shared/data")
    ap.add_argument("--out", required=True)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--base", default="default", help="table: the CONFIG changes are against")
    ap.add_argument("--seqs", default=",".join(SEQS))
    args = ap.parse_intermixed_args()
    args.seqs = args.seqs.split(",")
    os.makedirs(args.out, exist_ok=True)
    {"steps": cmd_steps, "run": cmd_run, "table": cmd_table}[args.what](args)


if __name__ == "__main__":
    main()
