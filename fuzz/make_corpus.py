#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz targets into fuzz/corpus/{obj,pc2,mdd}/: a few tiny
valid files and the invalid cases the parsers must reject. Run once from anywhere; the output
is checked in (crashers found later are added beside these by hand)."""
import os
import struct

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def put(kind, name, data):
    os.makedirs(os.path.join(HERE, kind), exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(HERE, kind, name), "wb") as f:
        f.write(data)


TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
obj = {
    "tri.obj": TRI + "f 1 2 3\n",
    "quad_uv_normals.obj": "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n"
                           "vt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n",
    "normals_only.obj": TRI + "vn 0 0 1\nf 1//1 2//1 3//1\n",
    "negative.obj": TRI + "f -3 -2 -1\nv 1 1 0\nf -4 -2 -1\n",
    "polygons.obj": "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nv 2 0 0\n"
                    "f 1 2 3 4\nf 1 2 3 5 4\nf 2 6 3\n",
    "crlf_comments.obj": "# c\r\nmtllib a.mtl\r\no x\r\nv\t0 0 0 # t\r\nv 1 0 0 1\r\n"
                         "v 0 1 0 .5 .5 .5\r\ng g\r\ns 1\r\nusemtl m\r\n f 1 2 3 \r\nf 3 2 1",
    "numbers.obj": "v 1e-45 -0 3.4028234e38\nv .5 -2. +1E+3\nv 0.000000000000000000000000000000"
                   "0000000000000000000001 1.00000005960464477539062500000001 123456789012345"
                   "678901234567890\nf 1 2 3\n",
    "forward.obj": "f 1 2 3\n" + TRI,
    "mixed_uv.obj": TRI + "vt 0 0\nf 1/1 2/1 3\n",
    # invalid
    "empty.obj": "",
    "comment_only.obj": "# nothing\n\n",
    "no_faces.obj": TRI,
    "index0.obj": TRI + "f 0 1 2\n",
    "range.obj": TRI + "f 1 2 4\n",
    "range_neg.obj": TRI + "f 1 2 -4\n",
    "range_vt.obj": TRI + "vt 0 0\nf 1/1 2/1 3/2\n",
    "two_verts.obj": TRI + "f 1 2\n",
    "v_two_coords.obj": "v 0 0\n",
    "garbage.obj": "v 0 0 x\n",
    "nan.obj": "v 0 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "inf.obj": "v 0 0 1e39\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "bad_corner.obj": TRI + "f 1/ 2 3\nf 1/2/3/4 2 3\n",
    "nul.obj": "v 0 0 0\0\n",
    "huge_index.obj": TRI + "f 1 2 999999999999999999999999\n",
}
for k, v in obj.items():
    put("obj", k, v)


def pc2(points, samples, frames, version=1, magic=b"POINTCACHE2\0", values=None):
    h = magic + struct.pack("<iiffi", version, points, 0.0, 1.0, samples)
    n = 3 * max(points, 0) * frames
    vals = values if values is not None else [float(i) for i in range(n)]
    return h + struct.pack("<%df" % len(vals), *vals)


put("pc2", "valid_2x2.pc2", pc2(2, 2, 2))
put("pc2", "valid_3x1.pc2", pc2(3, 1, 1))
put("pc2", "header_only.pc2", pc2(2, 2, 0))
put("pc2", "short_header.pc2", pc2(2, 2, 0)[:20])
put("pc2", "mid_frame.pc2", pc2(2, 2, 2)[:32 + 30])
put("pc2", "trailing.pc2", pc2(2, 2, 2) + b"xx")
put("pc2", "bad_magic.pc2", pc2(2, 2, 2, magic=b"POINTCACHE3\0"))
put("pc2", "version2.pc2", pc2(2, 2, 2, version=2))
put("pc2", "zero_points.pc2", pc2(0, 2, 2))
put("pc2", "negative_samples.pc2", pc2(2, -1, 2))
put("pc2", "huge_points.pc2", pc2(2, 2, 0)[:16] + struct.pack("<i", 2**31 - 1) +
    pc2(2, 2, 0)[20:] + b"\0" * 8)
put("pc2", "huge_both.pc2", pc2(2, 2, 0)[:16] + struct.pack("<iffi", 2**31 - 1, 0, 1, 2**31 - 1))
put("pc2", "nan.pc2", pc2(2, 2, 2, values=[0.0] * 7 + [float("nan")] + [0.0] * 4))
put("pc2", "inf.pc2", pc2(2, 2, 2, values=[0.0] * 11 + [float("-inf")]))
put("pc2", "empty.pc2", b"")


def mdd(frames, points, nblocks, times=None, values=None):
    t = times if times is not None else [f / 25.0 for f in range(max(frames, 0))]
    h = struct.pack(">ii", frames, points) + struct.pack(">%df" % len(t), *t)
    n = 3 * max(points, 0) * nblocks
    vals = values if values is not None else [float(i) for i in range(n)]
    return h + struct.pack(">%df" % len(vals), *vals)


put("mdd", "valid_2x2.mdd", mdd(2, 2, 2))
put("mdd", "valid_1x3.mdd", mdd(1, 3, 1))
put("mdd", "rest_frame.mdd", mdd(3, 2, 4))
put("mdd", "zero_times.mdd", mdd(3, 2, 3, times=[0.0, 0.0, 0.0]))
put("mdd", "nan_time.mdd", mdd(2, 2, 2, times=[0.0, float("nan")]))
put("mdd", "short_header.mdd", mdd(2, 2, 2)[:6])
put("mdd", "short_times.mdd", mdd(2, 2, 2)[:12])
put("mdd", "mid_frame.mdd", mdd(2, 2, 2)[:16 + 30])
put("mdd", "trailing.mdd", mdd(2, 2, 2) + b"xyz")
put("mdd", "zero_frames.mdd", struct.pack(">ii", 0, 2))
put("mdd", "negative_points.mdd", mdd(1, -2, 0))
put("mdd", "huge_frames.mdd", struct.pack(">ii", 2**31 - 1, 2) + b"\0" * 32)
put("mdd", "nan.mdd", mdd(2, 2, 2, values=[0.0] * 13 + [float("nan")] + [0.0] * 10))
put("mdd", "empty.mdd", b"")

# Two files for fuzz_obj: a sequence's first file, "~~~", then a later frame.
Q = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
seq = {
    "seq_same.obj": Q + "f 1 2 3 4\n~~~" + Q + "f 1 2 3 4\n",
    "seq_split_faces.obj": Q + "f 1 2 3 4\n~~~" + Q + "f 1 2 3\nf 1 3 4\n",
    "seq_fewer_verts.obj": Q + "f 1 2 3\n~~~v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n",
    "seq_more_faces.obj": Q + "f 1 2 3\n~~~" + Q + "f 1 2 3\nf 1 3 4\n",
    "seq_nan.obj": Q + "f 1 2 3\n~~~" + Q.replace("v 1 1 0", "v 1 nan 0") + "f 1 2 3\n",
}
for k, v in seq.items():
    put("obj", k, v)
