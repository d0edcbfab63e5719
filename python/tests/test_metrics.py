"""ripple.metrics gives the numbers of `ripple eval --json`, exactly."""

import json

import numpy as np
import pytest

import ripple


def test_metrics_equal_the_cli(tmp_path, anim, ripple_cli):
    data = ripple.encode(anim.positions, anim.triangles, bpvf=3)
    dec = ripple.decode(data)
    m = ripple.metrics(anim, dec, nbytes=len(data))
    ripple.save(anim, tmp_path / "ref.pc2")
    ripple.save(dec, tmp_path / "dec.pc2", mesh_path=tmp_path / "ref2.obj")
    code, out, err = ripple_cli("eval", tmp_path / "ref.pc2", tmp_path / "dec.pc2",
                                "--mesh", tmp_path / "ref.obj", "--bytes", len(data), "--json")
    assert code == 0, err
    cli = json.loads(out)
    for k, v in m.items():
        assert cli[k] == v, k  # %.17g in the CLI's JSON: the same doubles
    assert set(cli) - set(m) == {"original", "decoded"}


def test_metrics_arrays_and_errors(anim):
    m = ripple.metrics(anim.positions, anim.positions, anim.triangles)
    assert m["rms"] == 0 and m["max_error"] == 0 and m["kg"] == 0 and "bpvf" not in m
    with pytest.raises(ripple.MismatchError):
        ripple.metrics(anim, anim.positions[:3])
    with pytest.raises(ripple.InvalidArgumentError):
        ripple.metrics(anim.positions, anim.positions)  # no triangles
    bad = anim.positions.copy()
    bad[2, 5, 0] = np.inf
    with pytest.raises(ripple.NonFiniteError) as e:
        ripple.metrics(anim, bad)
    assert e.value.frame == 2


def test_per_frame_equals_the_cli(tmp_path, anim, ripple_cli):
    """metrics(per_frame=True) is `ripple eval --per-frame`'s table (the same code), and the
    sequence's numbers do not change with it."""
    data = ripple.encode(anim.positions, anim.triangles, bpvf=3)
    dec = ripple.decode(data)
    whole = ripple.metrics(anim, dec)
    m = ripple.metrics(anim, dec, per_frame=True)
    pf = m.pop("per_frame")
    assert m == whole
    assert set(pf) == set(ripple.PER_FRAME_COLUMNS)
    for col in pf.values():
        assert col.shape == (anim.positions.shape[0],) and col.dtype == np.float64
    assert pf["max_error"].max() == m["max_error"]
    assert pf["sted_t"][0] == 0
    assert pf["normal_count"].sum() == m["normal_count"]
    ripple.save(anim, tmp_path / "ref.pc2")
    (tmp_path / "s.rpl").write_bytes(data)
    code, out, err = ripple_cli("eval", tmp_path / "ref.pc2", tmp_path / "s.rpl",
                                "--per-frame", tmp_path / "pf.csv", "-q")
    assert code == 0, err
    rows = np.genfromtxt(tmp_path / "pf.csv", delimiter=",", names=True)
    assert list(rows["frame"]) == list(range(len(rows)))
    for name in ripple.PER_FRAME_COLUMNS:
        np.testing.assert_allclose(rows[name], pf[name], rtol=1e-8, atol=0)
