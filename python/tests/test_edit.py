"""ripple.edit: scripts as dicts, text or files, the same result as `ripple edit`, streams
edited on their own hierarchies, errors naming the edit and the member."""

import json

import numpy as np
import pytest

import ripple
from conftest import grid

SCRIPT = {"edits": [
    {"type": "band", "gains": [0.5, 1.5], "keys": [[0, 0], [9, 1]]},
    {"type": "drag", "vertex": 40, "level": 1, "frame": 2, "offset": [0, 0, 0.05]},
    {"type": "brush", "uv": [0.1, 0.1, 0.5, 0.6], "amount": 0.02},
    {"type": "constraint", "vertex": 7, "target": [0, 0, 0.1]},
]}


def test_identity_and_script_forms(tmp_path, anim):
    same = ripple.edit(anim, {"edits": [{"type": "band", "gains": [1]}]})
    np.testing.assert_allclose(same.positions, anim.positions, atol=1e-6)
    a = ripple.edit(anim, SCRIPT)
    b = ripple.edit(anim, json.dumps(SCRIPT))
    (tmp_path / "s.json").write_text(json.dumps(SCRIPT))
    c = ripple.edit(anim, tmp_path / "s.json")
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.positions, c.positions)
    assert np.abs(a.positions - anim.positions).max() > 0.01
    assert a.info["bands"] == 1 and a.info["replicator_groups"] == 2
    assert a.info["constraints"] == 1 and a.info["blocks"] == 1
    np.testing.assert_allclose(a.positions[:, 7], np.broadcast_to([0, 0, 0.1], (10, 3)),
                               atol=1e-6)  # a hard constraint is exact


def test_equals_the_cli(tmp_path, anim, ripple_cli):
    ripple.save(anim, tmp_path / "g.pc2")
    (tmp_path / "s.json").write_text(json.dumps(SCRIPT))
    code, _, err = ripple_cli("edit", tmp_path / "g.pc2", "-o", tmp_path / "e.pc2", "--script",
                              tmp_path / "s.json", "--basis-smoothing", 1, "-q")
    assert code == 0, err
    cli = ripple.load(tmp_path / "e.pc2")
    mine = ripple.edit(anim, tmp_path / "s.json", basis_smoothing=1)
    np.testing.assert_array_equal(mine.positions, cli.positions)


def test_adaptive_and_streams(anim):
    a = grid(n=24, frames=12)
    opts = dict(block_threshold=0.001, min_block=2, adapt_first_level=0)
    # a stream holds no texture coordinates: a disc brush instead of the uv one
    script = {"edits": [e if e["type"] != "brush" else
                        {"type": "brush", "vertex": 300, "radius": 0.2, "amount": 0.02}
                        for e in SCRIPT["edits"]]}
    planned = ripple.edit(a, script, hierarchy="adaptive", basis_smoothing=2, **opts)
    # every planned block in the stream (trials would keep only those that pay)
    data = ripple.encode(a.positions, a.triangles, hierarchy="adaptive", block_trial=False,
                         **opts)
    streamed = ripple.edit(data, script, basis_smoothing=2)
    assert planned.info["blocks"] > 1
    assert streamed.info["blocks"] == planned.info["blocks"]
    assert streamed.positions.shape == a.positions.shape
    assert streamed.info["bases_used"] >= streamed.info["frames_edited"]
    with pytest.raises(ripple.InvalidArgumentError):
        ripple.edit(data, SCRIPT, hierarchy="adaptive")
    with pytest.raises(ripple.InvalidArgumentError):
        ripple.edit(a, SCRIPT, min_block=3)  # adaptive-only


def test_errors(tmp_path, anim):
    bad = {"edits": [{"type": "drag", "vertex": 1, "level": 40, "offset": [0, 0, 1]}]}
    with pytest.raises(ripple.FormatError) as e:
        ripple.edit(anim, bad)
    assert "edits[0] (drag): 'level' 40 out of range" in str(e.value)
    with pytest.raises(ripple.FormatError) as e:
        ripple.edit(anim, '{"edits": [\n  {"type": "band" "gains": [1]}]}')
    assert e.value.line == 2 and e.value.column is not None
    with pytest.raises(ripple.FileError):
        ripple.edit(anim, tmp_path / "missing.json")
    img = {"edits": [{"type": "emboss", "image": "nope.png", "depth": 0.01, "vertex": 3,
                      "radius": 0.3}]}
    (tmp_path / "em.json").write_text(json.dumps(img))
    with pytest.raises(ripple.FileError) as e:
        ripple.edit(anim, tmp_path / "em.json")
    assert "nope.png" in str(e.value)
    far = {"edits": [{"type": "drag", "vertex": 5, "level": 0, "offset": [0, 0, 1e300]}]}
    with pytest.raises(ripple.NonFiniteError) as e:
        ripple.edit(anim, far)
    assert e.value.frame == 0 and e.value.vertex == 5
    with pytest.raises(ripple.RangeError):
        ripple.edit(anim, SCRIPT, frame=50)
