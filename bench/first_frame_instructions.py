#!/usr/bin/env python3
"""The decoder's first frame against a later frame, in instructions counted by callgrind.

usage: first_frame_instructions.py [--bench BUILD/bench/bench_decoder] [--top N] [--prepare]
                                   [--json] STREAM.rpl...

Runs `bench_decoder --decode STREAM --frames 1` and `bench_decoder --decode STREAM` under
`valgrind --tool=callgrind`, counting only the decode itself (bench_decoder's decode_stream:
a new decoder, 4 KiB pushes, positions into the caller's buffer; not the file reading nor the
head read that sizes the buffers). The first run is the first frame as an engine sees it
(header, MESH, HIER, the codec's set-up, the first I-frame and what follows it); the
difference of the two runs divided by the frames after the first is a later frame's mean.
Their ratio is what issue 11's "first frame <= 4x the median" is about, without the noise of
times on a shared machine. --top N lists the N functions with the most inclusive
instructions in the first-frame run. --prepare decodes with `bench_decoder --prepare` (pushes
and rpl_decoder_prepare() before the first frame, as an engine's load time) and splits the
first run at each prepare call (callgrind --dump-after): the prepare's instructions, and the
first frame's after it.
"""
import argparse
import glob
import json
import os
import re
import subprocess
import sys
import tempfile


def prepare_parts(out):
    """The instructions of the parts of a run dumped after each rpl_decoder_prepare() call:
    (their sum, the instructions after the last of them)."""
    prep = rest = 0
    for path in [out] + glob.glob(out + ".*"):  # out: the part after the last dump
        with open(path) as f:
            ours = False
            for line in f:
                if line.startswith("desc: Trigger:"):
                    ours = "rpl_decoder_prepare" in line
                if line.startswith("summary:"):
                    n = int(line.split()[1])
                    if ours:
                        prep += n
                    else:
                        rest += n
                    break
    return prep, rest


def callgrind(bench, stream, frames, prepare=False):
    """(instructions of decode_stream, annotate text, frames decoded, prepare's instructions
    (0 without prepare))."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "cg.out")
        cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out,
               "--collect-atstart=no", "--toggle-collect=decode_stream*", bench, "--decode",
               stream]
        if frames:
            cmd += ["--frames", str(frames)]
        if prepare:
            cmd[2:2] = ["--dump-after=rpl_decoder_prepare"]
            cmd.append("--prepare")
        run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"first_frame_instructions: {stream}: bench_decoder failed:\n"
                     f"{run.stderr[-2000:]}")
        m = re.search(r"^frames (\d+)$", run.stdout, re.M)
        nframes = int(m.group(1))
        if prepare:
            prep, rest = prepare_parts(out)
            return prep + rest, "", nframes, prep
        ann = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=99.9", out],
                             capture_output=True, text=True, check=True).stdout
    total = None
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+)\s+(?:\([ \d.]+%\)\s+)?PROGRAM TOTALS", line)
        if m:
            total = int(m.group(1).replace(",", ""))
    return total, ann, nframes, 0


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
    ap.add_argument("--prepare", action="store_true",
                    help="rpl_decoder_prepare() first: its instructions counted apart")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("streams", nargs="+")
    a = ap.parse_args()
    res = []
    for s in a.streams:
        first, ann, _, prep = callgrind(a.bench, s, 1, a.prepare)
        whole, _, frames, _ = callgrind(a.bench, s, 0, a.prepare)
        later = (whole - first) / (frames - 1) if frames > 1 else float("nan")
        first -= prep
        res.append({"stream": s, "frames": frames, "first": first, "later": later,
                    "ratio": first / later if later == later else None, "prepare": prep,
                    "top": top_functions(ann, a.top)})
    if a.json:
        print(json.dumps(res))
        return
    for r in res:
        prep = f"prepare {r['prepare'] / 1e6:.1f} M, then " if a.prepare else ""
        print(f"{r['stream']}: {r['frames']} frames, {prep}first frame {r['first'] / 1e6:.1f} M "
              f"instructions, a later frame {r['later'] / 1e6:.2f} M (mean), first / later "
              f"{r['ratio']:.1f}x")
        for f, ir in r["top"]:
            print(f"    {ir / 1e6:9.2f} M  {f}")


if __name__ == "__main__":
    main()
