#!/usr/bin/env python3
"""Instructions per frame of the decoder, counted by callgrind (valgrind): the hitches.

usage: frame_instructions.py [--bench BUILD/bench/bench_decoder] [--prepare] [--json]
                             STREAM.rpl...

Runs `bench_decoder --decode STREAM` (one decode as an engine does it: before each frame is
read, 4 KiB pieces are pushed for as long as the decoder takes them, so it reads ahead while
frames wait) under `valgrind --tool=callgrind --dump-after=rpl_decoder_read_frame`, so that
each part of the profile holds what one frame cost, from handing out the frame before it to
handing it out (the pushes included), and prints per stream the median, the 99th percentile
and the maximum of the frames after the first, as ratios to the median, and the first
frame's (which also counts starting the process and reading the file). Instruction counts
are exact and repeatable, unlike frame times on a loaded machine: they say where the work
falls, not how long a cache miss takes. With --prepare the decode calls rpl_decoder_prepare()
before its first frame (`bench_decoder --decode STREAM --prepare`: pushes and prepare until it
says RPL_OK, as an engine's load time), callgrind dumps after each prepare call too, and those
parts are left out: the first frame is then what reading it costs after prepare.
"""
import argparse
import glob
import json
import math
import os
import subprocess
import sys
import tempfile


def frames(bench, stream, prepare):
    """The instructions of each frame of one decode of stream, in order."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "cg.out")
        cmd = ["valgrind", "--tool=callgrind", "--dump-after=rpl_decoder_read_frame",
               "--callgrind-out-file=" + out, bench, "--decode", stream]
        if prepare:
            cmd[2:2] = ["--dump-after=rpl_decoder_prepare"]
            cmd.append("--prepare")
        run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"frame_instructions: {stream}: bench_decoder failed:\n{run.stderr[-2000:]}")
        parts = {}
        for path in glob.glob(out + ".*"):
            n = int(path.rsplit(".", 1)[1])
            with open(path) as f:
                ours = True  # a part that ends with a frame (or the end), not a prepare
                for line in f:
                    if line.startswith("desc: Trigger:"):
                        ours = "rpl_decoder_prepare" not in line
                    if line.startswith("summary:"):
                        if ours:
                            parts[n] = int(line.split()[1])
                        break
    # one part per call: the frames, then the call that found the end
    return [parts[k] for k in sorted(parts)][:-1]


def percentile(v, p):
    v = sorted(v)
    i = math.ceil(p * len(v)) - 1
    return v[max(0, min(len(v) - 1, i))]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default="build/bench/bench_decoder")
    ap.add_argument("--prepare", action="store_true",
                    help="rpl_decoder_prepare() before the first frame, not counted in it")
    ap.add_argument("--json", action="store_true", help="one JSON object per stream")
    ap.add_argument("streams", nargs="+")
    a = ap.parse_args()
    for s in a.streams:
        f = frames(a.bench, s, a.prepare)
        if len(f) < 2:
            sys.exit(f"frame_instructions: {s}: fewer than two frames")
        rest = f[1:]
        p50, p99, top = percentile(rest, 0.5), percentile(rest, 0.99), max(rest)
        worst = 1 + rest.index(top)
        if a.json:
            print(json.dumps({"stream": s, "frames": len(f), "first": f[0], "p50": p50,
                              "p99": p99, "max": top, "max_frame": worst}))
            continue
        print(f"{s}: {len(f)} frames, instructions per frame p50 {p50 / 1e6:.2f} M, "
              f"p99 {p99 / 1e6:.2f} M ({p99 / p50:.1f}x), max {top / 1e6:.2f} M "
              f"({top / p50:.1f}x, frame {worst}), first {f[0] / 1e6:.1f} M ({f[0] / p50:.0f}x)")


if __name__ == "__main__":
    main()
