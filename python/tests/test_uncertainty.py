"""The uncertainty sweep: local run against the CLI, against Dask on a LocalCluster (bit for
bit), and its statistics against independent computations."""

from __future__ import annotations

import json

import numpy as np
import pytest

import hydrorotor as hr
from conftest import assert_tables_equal, read_csv

RANGES = """
[uncertainty]
c_l_n_per_m = { min = 1.4e6, max = 1.9e6 }
k_pq_m5_per_n_s = { min = 2.0e-12, max = 8.0e-12, spread = "log-uniform" }
"""


@pytest.fixture(scope="module")
def setup(tmp_path_factory, cli):
    d = tmp_path_factory.mktemp("unc")
    g = d / "g.toml"
    cli("system", "design", "--rotor", "example", "--speed-hz", "100", "--out", g)
    r = d / "ranges.toml"
    r.write_text(RANGES)
    return d, g, r


def test_local_run_equals_cli(cli, setup):
    d, g, r = setup
    out, summ = d / "s.csv", d / "s.json"
    cli("system", "uncertainty", "--rotor", "example", "--gain", g, "--ranges", r,
        "--samples", "24", "--seed", "3", "--speeds-hz", "5:250", "--speed-points", "25", "--margin-speeds-hz", "100",
        "--node", "2", "--out", out, "--summary", summ)
    res = hr.uncertainty(hr.System.example(), np.linspace(5.0, 250.0, 25), gain=g, ranges=r,
                         samples=24, seed=3, margin_speeds_hz=[100.0], node=2)
    assert_tables_equal(res.samples, read_csv(out))
    assert res.summary == json.loads(summ.read_text())
    assert res.summary["samples"] == 24
    # Every drawn value lies in its range.
    c = res.samples["c_l_n_per_m"]
    assert c.min() >= 1.4e6 and c.max() <= 1.9e6


def test_statistics_match_numpy(setup):
    d, g, r = setup
    res = hr.uncertainty(hr.System.example(), np.linspace(5.0, 250.0, 15), gain=g, ranges=r,
                         samples=40, seed=5, node=2)
    s = res.samples
    stable = s["stable"] == 1.0
    for m in res.summary["metrics"]:
        name = m["name"]
        col = s[name] if name in s else None
        if col is None:
            continue
        v = col[stable] if name.startswith("peak_") else col
        q = np.quantile(v, [0.05, 0.5, 0.95])
        np.testing.assert_allclose([m["q05"], m["q50"], m["q95"]], q, rtol=1e-14, atol=0)
        assert m["count"] == v.size
    n_unst = int((~stable).sum())
    assert res.summary["unstable"] == n_unst


def test_dask_localcluster_equals_local_bit_for_bit(setup):
    distributed = pytest.importorskip("dask.distributed")
    d, g, r = setup
    system = hr.System.example()
    kw = dict(gain=g, ranges=r, samples=30, seed=11, margin_speeds_hz=[100.0], node=2)
    speeds = np.linspace(5.0, 250.0, 20)
    local = hr.uncertainty(system, speeds, **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = hr.uncertainty(system, speeds, client=client, chunk_size=7, **kw)
    assert local.summary == remote.summary
    assert list(local.samples) == list(remote.samples)
    for k in local.samples:
        assert np.array_equal(local.samples[k], remote.samples[k], equal_nan=True), k
        assert local.samples[k].tobytes() == remote.samples[k].tobytes(), k


def test_from_identify_report(cli, tmp_path):
    paper = tmp_path / "paper"
    cli("paper", "--out", paper)
    rep = hr.identify(frf=paper / "fig8-frf.csv")
    g = hr.System.example().design(speed_hz=100.0)
    res = hr.uncertainty(hr.System.example(), [50.0, 100.0, 200.0], gain=g, report=rep,
                         samples=200, seed=1)
    est = {e["name"]: e for e in rep["estimates"]}
    s = res.samples
    # The drawn ln θ have the report's mean and standard error (4-sigma bounds of the sample
    # mean and of the sample standard deviation over 200 draws).
    for name, e in est.items():
        x = np.log(s[name])
        se = e["rel_std_error"]
        assert abs(x.mean() - np.log(e["estimate"])) < 4 * se / np.sqrt(200), name
        assert abs(x.std(ddof=1) / se - 1) < 4 / np.sqrt(2 * 199), name
    assert res.summary["params"] == [e["name"] for e in rep["estimates"]]


def test_bad_input(setup):
    d, g, r = setup
    with pytest.raises(ValueError, match="give report or ranges"):
        hr.uncertainty(hr.System.example(), [10.0], gain=g, samples=2)
    with pytest.raises(ValueError, match="samples"):
        hr.uncertainty(hr.System.example(), [10.0], gain=g, ranges=r, samples=0)
    bad = d / "bad.toml"
    bad.write_text("[uncertainty]\nc_l = { min = 2.0, max = 1.0 }\n")
    with pytest.raises(ValueError, match="min 2 > max 1"):
        hr.uncertainty(hr.System.example(), [10.0], gain=g, ranges=bad, samples=2)
