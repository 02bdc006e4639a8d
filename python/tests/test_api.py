"""Every Python entry point against the CLI command it mirrors, on the shipped examples.

Both sides run the same library code; the CLI's CSV and JSON numbers are written in shortest
round-trip form, so agreement is expected to the last bit. The tolerance 1e-12 (relative to
each column's scale) is the issue's, and leaves room only for a parser's last-ulp rounding.
"""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import hydrorotor as hr
from conftest import assert_json_close, assert_tables_equal, read_csv


def test_actuator_info_equals_cli(cli):
    _, out, _ = cli("actuator", "info", "--json")
    assert_json_close(hr.Actuator.fig6().info(), json.loads(out))


def test_actuator_from_toml_and_fields(examples, cli):
    a = hr.Actuator.from_toml(examples / "paper-actuator.toml")
    _, out, _ = cli("actuator", "info", "--json", "--params", examples / "paper-actuator.toml")
    assert_json_close(a.info(), json.loads(out))
    b = hr.Actuator.with_fields(c_l_n_per_m=2.0e6)
    assert b.params()["c_l_n_per_m"] == 2.0e6
    assert b.params()["k_pq_m5_per_n_s"] == 4.23e-12


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_bode_equals_cli(cli, model):
    f = np.array([0.1, 1.0, 2.2, 50.0, 110.0, 294.0, 1000.0, 2000.0])
    _, out, _ = cli("actuator", "bode", "--model", model, "--freqs-hz", ",".join(repr(float(v)) for v in f))
    assert_tables_equal(hr.Actuator.fig6().bode(f, model=model), read_csv(out))


def test_simulate_equals_cli(cli, tmp, examples):
    csv = tmp / "run.csv"
    cli("actuator", "simulate", "--params", examples / "paper-actuator-nonlinear.toml",
        "--input", "sine", "--freq-hz", "50", "--duration-s", "0.02", "--out", csv)
    a = hr.Actuator.from_toml(examples / "paper-actuator-nonlinear.toml")
    got, report = a.simulate_with_report("sine", freq_hz=50.0, duration_s=0.02)
    assert_tables_equal(got, read_csv(csv))
    assert "linear_valid" in json.dumps(report) or isinstance(report, dict)


def test_state_space_equals_cli(cli, tmp):
    out = tmp / "a.json"
    cli("actuator", "ss", "--out", out)
    ref = json.loads(out.read_text())
    d = hr._native.Actuator.fig6().state_space("full", None)
    np.testing.assert_array_equal(d["a"], np.array(ref["a"], dtype=float))
    np.testing.assert_array_equal(d["b"], np.array(ref["b"], dtype=float))
    np.testing.assert_array_equal(d["c"], np.array(ref["c"], dtype=float))


def test_state_space_is_a_control_statespace_when_installed():
    control = pytest.importorskip("control")
    sys = hr.Actuator.fig6().state_space()
    assert isinstance(sys, control.StateSpace)
    # DC gain of x_L/U_V: b/c_L (eq. 16 at s = 0).
    info = hr.Actuator.fig6().info()
    g = control.dcgain(sys)
    assert abs(np.ravel(g)[0] - info["static_gain_m_per_v"]) < 1e-12 * info["static_gain_m_per_v"]


def test_rotor_modal_equals_cli(cli, examples):
    path = examples / "rotor-friswell-5-9-1.toml"
    _, out, _ = cli("rotor", "modal", "--model", path, "--speed-hz", "66.6667", "--modes", "8", "--json")
    ref = json.loads(out)["modes"]
    got = hr.Rotor.from_file(path).modal(66.6667, modes=8)
    assert_json_close(got, ref)


def test_rotor_campbell_and_unbalance_equal_cli(cli, examples):
    path = examples / "rotor-friswell-5-9-1.toml"
    r = hr.Rotor.from_file(path)
    speeds = np.linspace(0.0, 100.0, 11)
    _, out, _ = cli("rotor", "campbell", "--model", path, "--speeds-hz", "0:100", "--speed-points", "11", "--modes", "4")
    assert_tables_equal(r.campbell(speeds, modes=4), read_csv(out))
    _, out, _ = cli("rotor", "unbalance", "--model", path, "--node", "2", "--speeds-hz", "1:100", "--speed-points", "25")
    assert_tables_equal(r.unbalance(2, np.linspace(1.0, 100.0, 25)), read_csv(out))


def test_critical_speeds_are_refined_and_equal_cli(cli, examples, tmp):
    """Issue 13: critical speeds refined on the exact eigenvalues, as ``rotor campbell
    --critical-out``; a 21-point grid gives the 201-point values to 1e-10 (the grid only brackets)."""
    path = examples / "rotor-friswell-5-9-1.toml"
    r = hr.Rotor.from_file(path)
    crit = tmp / "crit.csv"
    cli("rotor", "campbell", "--model", path, "--speeds-hz", "0:200", "--speed-points", "21", "--modes", "10",
        "--out", tmp / "c.csv", "--critical-out", crit)
    ref = read_csv(crit)
    got = r.critical_speeds(np.linspace(0.0, 200.0, 21), modes=10)
    np.testing.assert_allclose([c["speed_hz"] for c in got], ref["speed_hz"], rtol=1e-12, atol=0)
    fine = r.critical_speeds(np.linspace(0.0, 200.0, 201), modes=10)
    np.testing.assert_allclose(sorted(c["speed_hz"] for c in fine), sorted(ref["speed_hz"]), rtol=1e-10, atol=0)


def test_rotor_from_arrays_reproduces_the_file(examples):
    r = hr.Rotor.from_file(examples / "rotor-default.toml")
    m = r.matrices()
    r2 = hr.Rotor.from_arrays(m["m"], m["d"], m["g"], m["k"], m["j_l"], dof_names=r.dof_names)
    a, b = r.modal(30.0, 6), r2.modal(30.0, 6)
    for x, y in zip(a, b):
        assert abs(x["freq_hz"] - y["freq_hz"]) <= 1e-12 * x["freq_hz"]


@pytest.fixture(scope="module")
def designed(tmp_path_factory, cli):
    d = tmp_path_factory.mktemp("design")
    g = d / "g.toml"
    cli("system", "design", "--rotor", "example", "--speed-hz", "100", "--out", g)
    return g


def test_design_equals_cli(designed):
    py = hr.System.example().design(speed_hz=100.0)
    ref = hr.Gain.load(designed)
    np.testing.assert_allclose(py.k, ref.k, rtol=1e-12, atol=0)
    assert py.design_speed_hz == ref.design_speed_hz == 100.0


def test_system_unbalance_modal_margins_equal_cli(cli, tmp, designed):
    s = hr.System.example()
    out = tmp / "u.csv"
    cli("system", "unbalance", "--rotor", "example", "--gain", designed, "--node", "2",
        "--speeds-hz", "1:250", "--speed-points", "40", "--out", out)
    got = s.unbalance(np.linspace(1.0, 250.0, 40), node=2, gain=designed)
    assert_tables_equal(got, read_csv(out))
    _, out2, _ = cli("system", "modal", "--rotor", "example", "--speed-hz", "100", "--gain", designed)
    assert_tables_equal(s.modal(100.0, gain=designed), read_csv(out2))
    _, out3, _ = cli("system", "margins", "--rotor", "example", "--gain", designed,
                     "--speed-hz", "100", "--json")
    assert_json_close(s.margins(100.0, designed), json.loads(out3))


def test_system_state_space_equals_cli(cli, tmp, designed):
    out = tmp / "p.json"
    cli("system", "ss", "--rotor", "example", "--speed-hz", "50", "--gain", designed, "--out", out)
    ref = json.loads(out.read_text())
    d = hr._native.system_state_space(
        hr.Rotor.from_file("example")._r, hr.Actuator.fig6()._a, 50.0, hr.Gain.load(designed).k, None, None
    )
    np.testing.assert_array_equal(d["a"], np.array(ref["a"], dtype=float))


def test_runup_equals_cli(cli, tmp, designed):
    out = tmp / "r.csv"
    cli("system", "runup", "--rotor", "example", "--gain", designed, "--to-hz", "20",
        "--duration-s", "0.05", "--node", "2", "--actuator-model", "linear", "--out", out)
    got = hr.System.example().runup(20.0, 0.05, gain=designed, node=2, actuator_model="linear")
    assert_tables_equal(got, read_csv(out))


def test_identify_equals_cli(cli, tmp):
    paper = tmp / "paper"
    cli("paper", "--out", paper)
    frf = paper / "fig8-frf.csv"
    rep = tmp / "rep.json"
    cli("identify", "--frf", frf, "--out", tmp / "fit.toml", "--report", rep)
    got = hr.identify(frf=frf)
    ref = json.loads(rep.read_text())
    fitted = got.pop("actuator")
    assert_json_close(got, ref)
    assert fitted.params()["c_l_n_per_m"] == ref["fitted"]["c_l_n_per_m"]


def test_membrane_equals_cli(cli, examples):
    _, out, _ = cli("membrane", "--design", examples / "membrane-design.toml", "--json")
    assert_json_close(hr.membrane(examples / "membrane-design.toml"), json.loads(out))


def test_bad_input_raises_value_error_with_the_cli_message(cli, tmp):
    bad = tmp / "bad.toml"
    bad.write_text("[actuator]\nxi_v = -1.0\n")
    code, _, err = cli("actuator", "info", "--params", bad, check=False)
    assert code == 2
    with pytest.raises(ValueError) as e:
        hr.Actuator.from_toml(bad)
    assert str(e.value) == err.strip().removeprefix("error: ")
    with pytest.raises(ValueError, match="speeds_hz"):
        hr.System.example().unbalance([-1.0], node=2)
    with pytest.raises(ValueError, match="not an actuator field"):
        hr.Actuator.with_fields(c_l=1.0)


def test_objects_pickle():
    a = hr.Actuator.with_fields(c_l_n_per_m=1.7e6)
    a2 = pickle.loads(pickle.dumps(a))
    assert a2.params() == a.params()
    r = hr.Rotor.from_file("example")
    r2 = pickle.loads(pickle.dumps(r))
    assert r2.modal(10.0, 3) == r.modal(10.0, 3)
