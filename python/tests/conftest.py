"""Shared fixtures: small synthetic animations and the ripple program (for the checks
against `ripple eval --json` and `ripple edit`)."""

import os
import shutil
import subprocess

import numpy as np
import pytest

import ripple


def grid(n: int = 24, frames: int = 10, seed: float = 0.0) -> ripple.Animation:
    """A waving (n+1) x (n+1) grid with texture coordinates, deterministic."""
    u, v = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    t = np.arange(frames)[:, None, None]
    z = 0.05 * np.sin(6 * u[None] + 0.4 * t + seed) * np.cos(4 * v[None] - 0.2 * t)
    pos = np.stack([np.broadcast_to(u, z.shape), np.broadcast_to(v, z.shape), z], -1)
    q = (np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]).ravel()
    tris = np.concatenate([np.stack([q, q + 1, q + n + 2], 1),
                           np.stack([q, q + n + 2, q + n + 1], 1)])
    uvs = np.stack([u.ravel(), v.ravel()], 1)
    return ripple.Animation(pos.reshape(frames, -1, 3), tris, 25.0, uvs, tris)


@pytest.fixture
def anim() -> ripple.Animation:
    return grid()


def _ripple_program():
    p = os.environ.get("RPL_RIPPLE") or shutil.which("ripple")
    return p if p and os.access(p, os.X_OK) else None


@pytest.fixture
def ripple_cli():
    """Runs the ripple program: returns (exit code, stdout, stderr)."""
    prog = _ripple_program()
    if prog is None:
        if os.environ.get("RPL_REQUIRE_PYTHON") == "1":
            pytest.fail("RPL_RIPPLE is not set and ripple is not on PATH")
        pytest.skip("the ripple program is not available (set RPL_RIPPLE)")

    def run(*args, cwd=None):
        r = subprocess.run([prog, *map(str, args)], capture_output=True, text=True, cwd=cwd)
        return r.returncode, r.stdout, r.stderr
    return run
