#!/usr/bin/env python3
"""`ripple decode --level K` on streams: the median of 3 process CPU times (user + system of
the child, getrusage) and wall times per level, to a PC2 and to an OBJ sequence.

usage: time_levels_cli.py RIPPLE STREAM_DIR OUT.json [NAME ...]
STREAM_DIR holds NAME.rpl (e.g. `ripple encode ../shared/data/NAME/anim.pc2 --bpvf 2 -o
STREAM_DIR/NAME.rpl`); the outputs go to a scratch folder inside it. docs/results.md has the
table ("ripple decode --level K")."""
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time


def run(args):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(args, capture_output=True, text=True)
    t1 = time.perf_counter()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return p.returncode, cpu, t1 - t0, p.stdout


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    ripple, sdir, out_json = sys.argv[1], sys.argv[2], sys.argv[3]
    names = sys.argv[4:] or sorted(f[:-4] for f in os.listdir(sdir) if f.endswith(".rpl"))
    scratch = os.path.join(sdir, "time_levels_out")
    os.makedirs(scratch, exist_ok=True)
    seq = os.path.join(scratch, "seq")
    out = {}
    for name in names:
        stream = os.path.join(sdir, name + ".rpl")
        info = json.loads(subprocess.run([ripple, "info", stream, "--json"], check=True,
                                         capture_output=True, text=True).stdout)
        row = {"frames": info["frames"], "levels": []}
        for k in range(info["levels"]):
            lv = {"level": k}
            for fmt, target in (("pc2", os.path.join(scratch, "t.pc2")),
                                ("objseq", os.path.join(seq, "f%04d.obj"))):
                cpus, walls, rc, js = [], [], 0, ""
                for _ in range(3):
                    shutil.rmtree(seq, ignore_errors=True)
                    os.makedirs(seq)
                    rc, cpu, wall, js = run([ripple, "decode", stream, "--level", str(k), "-o",
                                             target, "-f", "--json"])
                    if rc != 0:
                        break
                    cpus.append(cpu)
                    walls.append(wall)
                if rc != 0:
                    lv[fmt] = None
                    continue
                j = json.loads(js)
                lv["vertices"], lv["triangles"] = j["vertices"], j["triangles"]
                lv[fmt] = {"cpu": statistics.median(cpus), "wall": statistics.median(walls),
                           "mesh_changes": j["mesh_changes"], "held_from": j["held_from"]}
            row["levels"].append(lv)
        out[name] = row
        print(name, json.dumps(row), flush=True)
    with open(out_json, "w") as f:
        json.dump(out, f, indent=1)
    shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
