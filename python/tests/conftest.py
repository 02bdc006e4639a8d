"""Shared fixtures: the CLI binary (to compare every Python entry point with the command it
mirrors), the repository's examples, and a scratch folder."""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"


def _binary() -> Path:
    env = os.environ.get("HYDROROTOR_BIN")
    if env:
        return Path(env)
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "hydrorotor"
        if p.exists():
            return p
    found = shutil.which("hydrorotor")
    if found:
        return Path(found)
    pytest.skip("the hydrorotor CLI binary is not built (cargo build --release)")


@pytest.fixture(scope="session")
def cli():
    """Run the CLI; returns (exit code, stdout, stderr)."""
    exe = _binary()

    def run(*args: str, check: bool = True, cwd: Path | None = None):
        p = subprocess.run(
            [str(exe), *map(str, args)],
            capture_output=True,
            text=True,
            cwd=cwd,
            stdin=subprocess.DEVNULL,
        )
        if check and p.returncode != 0:
            raise AssertionError(f"hydrorotor {' '.join(map(str, args))} failed: {p.stderr}")
        return p.returncode, p.stdout, p.stderr

    return run


def read_csv(path_or_text) -> dict:
    """A CSV table (ours: a header line, then numbers; `nan` allowed) as a dict of arrays."""
    text = Path(path_or_text).read_text() if isinstance(path_or_text, Path) else path_or_text
    rows = list(csv.reader([l for l in text.splitlines() if l and not l.startswith("#")]))
    header, body = rows[0], rows[1:]
    out = {}
    for i, h in enumerate(header):
        col = [r[i] for r in body]
        try:
            out[h] = np.array([float(v) for v in col], dtype=float)
        except ValueError:
            out[h] = np.array(col, dtype=str)
    return out


def assert_tables_equal(a: dict, b: dict, rtol: float = 1e-12):
    """Same columns, same values to `rtol` (relative to each column's largest magnitude: a
    column that crosses zero is compared on its own scale)."""
    assert list(a) == list(b), (list(a), list(b))
    for k in a:
        if np.asarray(a[k]).dtype.kind in "US":
            assert list(a[k]) == list(b[k]), k
            continue
        x, y = np.asarray(a[k], float), np.asarray(b[k], float)
        assert x.shape == y.shape, (k, x.shape, y.shape)
        scale = max(np.nanmax(np.abs(x)) if x.size else 0.0, 1e-300)
        np.testing.assert_allclose(x, y, rtol=0, atol=rtol * scale, equal_nan=True, err_msg=k)


def assert_json_close(a, b, rtol: float = 1e-12, path: str = ""):
    """Recursive comparison of decoded JSON: numbers to `rtol`, everything else equal."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), (path, set(a) ^ set(b))
        for k in a:
            assert_json_close(a[k], b[k], rtol, f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_json_close(x, y, rtol, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        if a is None or b is None:
            assert a == b, path
        else:
            assert abs(a - b) <= rtol * max(abs(a), abs(b), 1e-300), (path, a, b)
    else:
        assert a == b, (path, a, b)


@pytest.fixture
def tmp(tmp_path: Path) -> Path:
    return tmp_path


@pytest.fixture(scope="session")
def examples() -> Path:
    return EXAMPLES
