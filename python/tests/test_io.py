"""Animation files: round trips, zero-copy loading, errors with their places."""

import numpy as np
import pytest

import ripple
from conftest import grid


@pytest.mark.parametrize("name", ["a.pc2", "a.mdd", "f_%03d.obj"])
def test_round_trip(tmp_path, anim, name):
    path = tmp_path / name
    ripple.save(anim, str(path))
    back = ripple.load(str(path))
    assert back.positions.shape == anim.positions.shape
    np.testing.assert_array_equal(back.triangles, anim.triangles)
    if name.endswith(".obj"):  # text: printed to float precision
        np.testing.assert_allclose(back.positions, anim.positions, atol=1e-6)
        assert back.uvs is not None and back.uv_triangles is not None
    else:
        np.testing.assert_array_equal(back.positions, anim.positions)
        assert (tmp_path / "a.obj").exists()  # the connectivity beside the cache


def test_load_is_zero_copy(tmp_path, anim):
    ripple.save(anim, tmp_path / "a.pc2")  # os.PathLike works too
    back = ripple.load(tmp_path / "a.pc2")
    # the reader's own buffer, owned through a capsule, not a numpy copy
    assert not back.positions.flags["OWNDATA"]
    assert type(back.positions.base).__name__ == "PyCapsule"
    assert back.positions.dtype == np.float32 and back.triangles.dtype == np.uint32


def test_animation_converts_only_when_needed(anim):
    a = ripple.Animation(anim.positions, anim.triangles)
    assert a.positions is anim.positions  # already float32, C order: no copy
    b = ripple.Animation(anim.positions.astype(np.float64), anim.triangles.astype(np.int64))
    assert b.positions.dtype == np.float32 and b.triangles.dtype == np.uint32
    with pytest.raises(ripple.InvalidArgumentError):
        ripple.Animation(anim.positions, -anim.triangles.astype(np.int64))
    with pytest.raises(ValueError):  # InvalidArgumentError is a ValueError too
        ripple.Animation(anim.positions[..., :2], anim.triangles)


def test_exists_and_force(tmp_path, anim):
    ripple.save(anim, tmp_path / "a.pc2")
    with pytest.raises(ripple.ExistsError) as e:
        ripple.save(anim, tmp_path / "a.pc2")
    assert e.value.code == -10 and ("a.obj" in str(e.value) or "a.pc2" in str(e.value))
    assert isinstance(e.value, FileExistsError)
    ripple.save(grid(seed=1.0), tmp_path / "a.pc2", force=True)


def test_errors_name_the_place(tmp_path, anim):
    with pytest.raises(ripple.FileError) as e:
        ripple.load(tmp_path / "missing.pc2")
    assert e.value.code == -3 and "missing" in e.value.message
    ripple.save(anim, tmp_path / "a.pc2")
    data = (tmp_path / "a.pc2").read_bytes()
    (tmp_path / "cut.pc2").write_bytes(data[: len(data) // 2])
    (tmp_path / "cut.obj").write_bytes((tmp_path / "a.obj").read_bytes())
    with pytest.raises(ripple.Error) as e:
        ripple.load(tmp_path / "cut.pc2")
    assert isinstance(e.value, (ripple.TruncatedError, ripple.FormatError))
    assert "cut.pc2" in e.value.message
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(ripple.RangeError) as e:
        ripple.load(bad)
    assert e.value.line == 4
    nan = anim.positions.copy()
    nan[3, 7, 1] = np.nan
    with pytest.raises(ripple.NonFiniteError) as e:
        ripple.save(ripple.Animation(nan, anim.triangles), tmp_path / "nan.pc2")
    assert e.value.frame == 3 and e.value.vertex == 7
    assert not (tmp_path / "nan.pc2").exists() and not (tmp_path / "nan.obj").exists()
