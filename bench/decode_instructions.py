#!/usr/bin/env python3
"""Instructions per vertex-frame of the decoder, counted by callgrind (valgrind).

usage: decode_instructions.py [--bench BUILD/bench/bench_decode] [--top N] [--json]
                              STREAM.rpl...

Runs bench_decode once per stream under `valgrind --tool=callgrind` (one decode, 4 KiB
pushes, positions only) and prints the instructions executed per vertex-frame: the whole
process (reading the file into memory is included, and is a few instructions per byte) and
the N functions with the most instructions of their own, inlined code counted in the function
it was inlined into. Instruction counts are exact and repeatable (unlike times on a shared
machine), so they are what small changes are judged by. Under valgrind the CPU reports no
AVX-512, so the AVX2 kernels run (what most machines run too).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile


def count(bench, stream, top):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "cg.out")
        run = subprocess.run(
            ["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out, bench, "--reps", "1",
             "--json", stream], capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"decode_instructions: {stream}: bench_decode failed:\n{run.stderr[-2000:]}")
        info = json.loads(run.stdout.strip().splitlines()[-1])
        ann = subprocess.run(["callgrind_annotate", "--threshold=100", out], capture_output=True,
                             text=True, check=True).stdout
    total = None
    funcs = {}
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+)\s+(?:\([ \d.]+%\)\s+)?(\S.*)$", line)
        if not m:
            continue
        ir = int(m.group(1).replace(",", ""))
        what = m.group(2)
        if "PROGRAM TOTALS" in what:
            total = ir
            continue
        fm = re.match(r"(.*?):(\S+)(?: \[.*\])?$", what)
        if not fm:
            continue
        name = fm.group(2)
        funcs[name] = funcs.get(name, 0) + ir
    vf = info["vertices"] * info["frames"]
    ranked = sorted(funcs.items(), key=lambda kv: -kv[1])[:top]
    return {"stream": stream, "vertices": info["vertices"], "frames": info["frames"],
            "instructions": total, "per_vertex_frame": total / vf,
            "top": [{"function": f, "per_vertex_frame": ir / vf, "share": ir / total}
                    for f, ir in ranked]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--bench", default=os.path.join(here, "..", "build", "bench", "bench_decode"))
    ap.add_argument("--top", type=int, default=12)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("streams", nargs="+")
    a = ap.parse_args()
    for s in a.streams:
        r = count(a.bench, s, a.top)
        if a.json:
            print(json.dumps(r))
            continue
        print(f"{s}: {r['vertices']} vertices, {r['frames']} frames: "
              f"{r['per_vertex_frame']:.0f} instructions per vertex-frame")
        for t in r["top"]:
            print(f"  {t['per_vertex_frame']:8.1f}  {100 * t['share']:5.1f} %  {t['function']}")


if __name__ == "__main__":
    main()
