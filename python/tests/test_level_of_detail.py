"""Level of detail: frames decoded at a pyramid level hold the level's vertices, whose
positions are bit for bit the full decode's at the level's vertex ids, with the level's
triangles; the level can change on any frame of the streaming decoder, and a time-varying
hierarchy changes a level's mesh between blocks."""

import numpy as np
import pytest

import ripple
from conftest import grid


def bits(a):
    """The float32 array's bit patterns: equal means bit for bit equal (-0.0, NaN)."""
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def morph(n=16, frames=14):
    """A grid whose parameterisation crowds to one side and that bulges as it goes: the
    adaptive hierarchy follows it with new level meshes (as tests/synth.c's synth_morph)."""
    a = grid(n=n, frames=frames)
    p = a.positions.copy()
    t = np.linspace(0, 1, frames)[:, None]
    p[..., 0] = p[..., 0] ** (1 + 1.5 * t)
    p[..., 2] += 0.3 * t * np.sin(5 * p[..., 0]) * np.cos(3 * p[..., 1])
    return ripple.Animation(p, a.triangles, 25.0)


@pytest.fixture(scope="module")
def static():
    a = grid(n=32, frames=12)
    data = ripple.encode(a.positions, a.triangles, step=1e-3, keyframe_interval=4)
    return data, ripple.decode(data)


@pytest.fixture(scope="module")
def adaptive():
    a = morph()
    # every proposal starts a block (no trials, which may refuse them): the level meshes
    # change between blocks
    data = ripple.encode(a.positions, a.triangles, step=2e-3, hierarchy="adaptive",
                         block_threshold=0.01, min_block=2, adapt_first_level=0,
                         block_trial=False)
    return data, ripple.decode(data)


def check_level_frame(xyz, mesh, full_frame):
    n = len(mesh.vertex_ids)
    assert xyz.shape == (n, 3) and xyz.dtype == np.float32
    assert mesh.vertex_ids.dtype == np.uint32 and mesh.triangles.dtype == np.uint32
    assert np.all(np.diff(mesh.vertex_ids.astype(np.int64)) > 0)  # increasing
    assert mesh.triangles.ndim == 2 and mesh.triangles.shape[1] == 3
    assert mesh.triangles.size and mesh.triangles.max() < n
    np.testing.assert_array_equal(bits(xyz), bits(full_frame[mesh.vertex_ids]))


def test_decode_at_every_level(static):
    data, full = static
    levels = full.info["levels"]
    assert levels >= 3 and full.info["level"] == 0 and "meshes" not in full.info
    counts = []
    for k in range(levels + 2):  # and beyond the coarsest: the coarsest
        a = ripple.decode(data, level=k)
        want = min(k, levels - 1)
        assert a.info["level"] == want
        if want == 0:
            np.testing.assert_array_equal(bits(a.positions), bits(full.positions))
            np.testing.assert_array_equal(a.triangles, full.triangles)
            continue
        (mesh,) = a.info["meshes"]  # a static hierarchy: one mesh for the whole stream
        assert mesh.level == want and mesh.first_frame == 0
        assert a.positions.shape == (full.nframes, len(mesh.vertex_ids), 3)
        np.testing.assert_array_equal(a.triangles, mesh.triangles)
        for f in range(full.nframes):
            check_level_frame(a.positions[f], mesh, full.positions[f])
        counts.append(a.nverts)
    assert counts[:levels - 1] == sorted(counts[:levels - 1], reverse=True)
    assert counts[0] < full.nverts and counts[-1] == counts[-2]


def test_streaming_level_changes_on_any_frame(static):
    data, full = static
    levels = full.info["levels"]
    # up, down, beyond the coarsest, the same twice
    schedule = [levels - 1, 0, 2, 1, levels + 3, 1, 1, 0]
    dec = ripple.Decoder(level=schedule[0])
    assert dec.level == levels - 1 and dec.mesh is None
    dec.feed(data)
    seen = {}
    f, prev = 0, None
    normals = np.empty((full.nverts, 3), np.float32)
    out = np.empty((full.nverts, 3), np.float32)
    while (xyz := dec.read_frame(out=out, normals=normals)) is not None:
        assert dec.last_frame == f
        m = dec.mesh
        want = schedule[f % len(schedule)]
        assert m.level == min(want, levels - 1)
        check_level_frame(xyz, m, full.positions[f])
        n = len(m.vertex_ids)
        assert xyz.base is out or xyz is out  # written into out: out itself, or out[:n]
        nrm = np.linalg.norm(normals[:n], axis=1)
        assert np.all((nrm == 0) | (np.abs(nrm - 1) < 1e-5))
        first = seen.setdefault(m.level, m)  # a static hierarchy: one mesh per level
        np.testing.assert_array_equal(m.vertex_ids, first.vertex_ids)
        np.testing.assert_array_equal(m.triangles, first.triangles)
        if f > 0 and m.level == prev.level:
            assert m is prev  # kept while the level stays
        prev = m
        f += 1
        dec.set_level(schedule[f % len(schedule)])
    dec.finish()
    assert dec.ended and f == full.nframes
    assert set(seen) == {min(k, levels - 1) for k in schedule}
    np.testing.assert_array_equal(seen[0].vertex_ids, np.arange(full.nverts))
    np.testing.assert_array_equal(seen[0].triangles, full.triangles)
    # after a seek, at a level: the frame asked for, at that level
    dec.set_level(1)
    off = dec.seek(7)
    assert dec.mesh is None
    dec.feed(data[off:])
    xyz = dec.read_frame()
    assert dec.last_frame == 7 and dec.mesh.level == 1
    check_level_frame(xyz, dec.mesh, full.positions[7])


def test_time_varying_hierarchy_changes_the_level_mesh(adaptive):
    data, full = adaptive
    assert full.info["levels"] >= 2
    a = ripple.decode(data, level=1)
    meshes = a.info["meshes"]
    assert len(meshes) > 1, "the adaptive hierarchy changes level 1 between blocks"
    assert [m.first_frame for m in meshes] == sorted({m.first_frame for m in meshes})
    assert meshes[0].first_frame == 0
    assert len({m.generation for m in meshes}) == len(meshes)
    np.testing.assert_array_equal(a.triangles, meshes[0].triangles)
    starts = [m.first_frame for m in meshes] + [full.nframes]
    for m, lo, hi in zip(meshes, starts, starts[1:]):
        for f in range(lo, hi):
            check_level_frame(a.positions[f], m, full.positions[f])
    # the streaming decoder makes a new mesh object at the same frames
    dec = ripple.Decoder(level=1)
    dec.feed(data)
    changes, last = [], None
    for f, xyz in enumerate(dec):
        if dec.mesh is not last:
            changes.append(f)
            last = dec.mesh
        check_level_frame(xyz, dec.mesh, full.positions[f])
    assert changes == starts[:-1]


def test_level_arguments():
    a = grid(n=8, frames=3)
    data = ripple.encode(a.positions, a.triangles)
    for bad in (-1, 1.5, "1", True, 1 << 32):
        with pytest.raises(ripple.InvalidArgumentError):
            ripple.decode(data, level=bad)
        with pytest.raises(ripple.InvalidArgumentError):
            ripple.Decoder(level=bad)
        with pytest.raises(ripple.InvalidArgumentError):
            ripple.Decoder().set_level(bad)
    dec = ripple.Decoder(level=1)
    dec.feed(data)
    with pytest.raises(ripple.InvalidArgumentError) as e:  # fewer rows than the level's
        dec.read_frame(out=np.empty((2, 3), np.float32))
    assert "at least" in e.value.message
    full = ripple.decode(data)
    xyz = dec.read_frame()  # the frame stayed waiting
    assert dec.last_frame == 0
    check_level_frame(xyz, dec.mesh, full.positions[0])
