#!/usr/bin/env python3
"""The decoder's first frame against a later frame, in instructions counted by callgrind.

usage: first_frame_instructions.py [--bench BUILD/bench/bench_decoder] [--top N] [--json]
                                   STREAM.rpl...

Runs `bench_decoder --decode STREAM --frames 1` and `bench_decoder --decode STREAM` under
`valgrind --tool=callgrind`, counting only the decode itself (bench_decoder's decode_stream:
a new decoder, 4 KiB pushes, positions into the caller's buffer; not the file reading nor the
head read that sizes the buffers). The first run is the first frame as an engine sees it
(header, MESH, HIER, the codec's set-up, the first I-frame and what follows it); the
difference of the two runs divided by the frames after the first is a later frame's mean.
Their ratio is what issue 11's "first frame <= 4x the median" is about, without the noise of
times on a shared machine. --top N lists the N functions with the most inclusive
instructions in the first-frame run.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile


def callgrind(bench, stream, frames):
    """(instructions of decode_stream, annotate text, frames decoded)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "cg.out")
        cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out,
               "--collect-atstart=no", "--toggle-collect=decode_stream*", bench, "--decode",
               stream]
        if frames:
            cmd += ["--frames", str(frames)]
        run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"first_frame_instructions: {stream}: bench_decoder failed:\n"
                     f"{run.stderr[-2000:]}")
        m = re.search(r"^frames (\d+)$", run.stdout, re.M)
        nframes = int(m.group(1))
        ann = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=99.9", out],
                             capture_output=True, text=True, check=True).stdout
    total = None
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+)\s+(?:\([ \d.]+%\)\s+)?PROGRAM TOTALS", line)
        if m:
            total = int(m.group(1).replace(",", ""))
    return total, ann, nframes


def top_functions(ann, n):
    best = {}  # a function may be listed under more than one file name: its largest count
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+)\s+(?:\([ \d.]+%\)\s+)?(\S.*?):(\S+)(?: \[.*\])?$", line)
        if m and "PROGRAM TOTALS" not in line:
            f, ir = m.group(3), int(m.group(1).replace(",", ""))
            best[f] = max(best.get(f, 0), ir)
    return sorted(best.items(), key=lambda kv: -kv[1])[:n]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default="build/bench/bench_decoder")
    ap.add_argument("--top", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("streams", nargs="+")
    a = ap.parse_args()
    res = []
    for s in a.streams:
        first, ann, _ = callgrind(a.bench, s, 1)
        whole, _, frames = callgrind(a.bench, s, 0)
        later = (whole - first) / (frames - 1) if frames > 1 else float("nan")
        res.append({"stream": s, "frames": frames, "first": first, "later": later,
                    "ratio": first / later if later == later else None,
                    "top": top_functions(ann, a.top)})
    if a.json:
        print(json.dumps(res))
        return
    for r in res:
        print(f"{r['stream']}: {r['frames']} frames, first frame {r['first'] / 1e6:.1f} M "
              f"instructions, a later frame {r['later'] / 1e6:.2f} M (mean), first / later "
              f"{r['ratio']:.1f}x")
        for f, ir in r["top"]:
            print(f"    {ir / 1e6:9.2f} M  {f}")


if __name__ == "__main__":
    main()
