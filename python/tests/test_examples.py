"""python/examples/ripple_vs_peers.py: its interpolation, its clean skip without the shared
data, and a whole run on a synthetic sequence against made-up peer rows."""

import csv
import importlib.util
import math
import os

import pytest

import ripple
from conftest import _ripple_program, grid

EXAMPLE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                       "examples", "ripple_vs_peers.py")


def _load():
    spec = importlib.util.spec_from_file_location("ripple_vs_peers", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_rate_at_is_log_log():
    ex = _load()
    pts = [(1.0, 1.0), (4.0, 0.0625), (16.0, 0.01)]
    assert ex.rate_at(pts, 0.25) == pytest.approx(2.0, rel=1e-12)
    assert ex.rate_at(pts, 0.5) == pytest.approx(math.sqrt(2.0), rel=1e-12)
    assert ex.rate_at(pts, 1.0) == pytest.approx(1.0)
    assert ex.rate_at(pts, 2.0) is None      # never that coarse
    assert ex.rate_at(pts, 0.001) is None    # never that fine
    assert ex.rate_at([(1.0, 0.0), (2.0, 0.5)], 0.25) is None  # 0 cannot be on a log axis


def test_skips_without_shared_data(tmp_path, capsys):
    ex = _load()
    assert ex.main(["dance", "--data", str(tmp_path), "--peers", str(tmp_path)]) == 0
    assert "skip:" in capsys.readouterr().out


def _peer_rows(path):
    rows = [("quant_delta_zstd", 1.0, 1.0, 8.0), ("quant_delta_zstd", 4.0, 0.0625, 0.5),
            ("meshopt_delta_zstd", 2.0, 2.0, 20.0), ("meshopt_delta_zstd", 8.0, 0.2, 2.0),
            ("pca_traj", 0.5, 1.0, 9.0), ("pca_traj", 2.0, 0.0625, 1.0)]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["peer", "setting", "bytes", "bpvf", "kg", "normal_mean_deg"])
        for i, (peer, b, kg, nd) in enumerate(rows):
            w.writerow([peer, f"s{i}", 100, b, kg, nd])


def test_whole_run_on_a_synthetic_sequence(tmp_path, capsys):
    prog = _ripple_program()
    if prog is None:
        if os.environ.get("RPL_REQUIRE_PYTHON") == "1":
            pytest.fail("RPL_RIPPLE is not set and ripple is not on PATH")
        pytest.skip("the ripple program is not available (set RPL_RIPPLE)")
    ex = _load()
    (tmp_path / "data" / "wave").mkdir(parents=True)
    (tmp_path / "peers").mkdir()
    ripple.save(grid(16, 12), tmp_path / "data" / "wave" / "anim.pc2")
    _peer_rows(tmp_path / "peers" / "wave.csv")
    kept = tmp_path / "rd.csv"
    assert ex.main(["wave", "--data", str(tmp_path / "data"), "--peers", str(tmp_path / "peers"),
                    "--ripple", prog, "--steps", "0.02,0.005,0.00125,0.0003", "--csv",
                    str(kept)]) == 0
    out = capsys.readouterr().out.splitlines()
    row = [c.strip() for c in out[2].strip("|").split("|")]
    assert len(row) == len(ex.HEADER) and row[0] == "wave"
    # the best peer at KG 0.25 is quant_delta_zstd at exactly 2 (log-log between its
    # settings); at 3 degrees the smaller of the two peers; PCA at KG 0.25: 1
    assert row[2] == "2.00"
    assert row[5] == f"{math.sqrt(2):.2f}"
    best3 = min(ex.rate_at([(1.0, 8.0), (4.0, 0.5)], 3.0), ex.rate_at([(2.0, 20.0), (8.0, 2.0)], 3.0))
    assert row[11] == f"{best3:.2f}"
    assert row[13] == "1.00"
    # ripple's cells come from its rd rows: 4 steps of one sequence
    with open(kept, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["setting"] for r in rows] == ["step=0.02", "step=0.005", "step=0.00125",
                                           "step=0.0003"]
    pts = [(float(r["bpvf"]), float(r["kg"])) for r in rows]
    want = ex.rate_at(pts, 0.25)
    assert row[1] == (f"{want:.2f}" if want is not None else
                      f"> {max(b for b, _ in pts):.2f}")
