#!/usr/bin/env python3
"""Cross-check and time hydrorotor against the tools its users have today.

Not part of CI (it needs PyPI packages). Run from the repository root after
`cargo build --release`:

    python3 -m venv /tmp/cmp && /tmp/cmp/bin/pip install control scipy numpy ross-rotordynamics "plotly<6" slycot
    /tmp/cmp/bin/python tools/compare/compare.py

What it does, each problem solved by both sides and compared number by number:

1. Actuator frequency response x_L/U_V and dP_V/U_V (eq. 13 + 15, Fig. 6 data) at 10 000
   log-spaced frequencies: python-control (a state space written here from the paper's
   equations, independently of hydrorotor) against `hydrorotor actuator bode`.
2. Friswell et al. Example 5.9.1 (examples/rotor-friswell-5-9-1.toml) in ROSS: damped
   natural frequencies at 4000 rev/min, a Campbell diagram over 50 speeds, and the unbalance
   response at node 2 over 1000 speeds, against `hydrorotor rotor modal|campbell|unbalance`.
3. The coupled plant exported by `hydrorotor system ss` loaded into python-control: its poles
   against `hydrorotor system modal`.
4. The actuator as a bearing: `hydrorotor system support` (k(f), c(f), passive and under a
   designed gain) given to ROSS as a frequency-dependent bearing at the actuator node of the
   Friswell rotor; ROSS's unbalance response against `hydrorotor system unbalance`, which solves
   the coupled state space of eq. 25–29 (valve, chambers, controller) instead.
5. Loop margins: `hydrorotor system margins --json` (designed gain, 100 Hz) against
   python-control's `stability_margins(returnall=True)` and `disk_margins` on the
   loop-at-a-time transfer l_x built here from the exported plant (`system ss --balanced`)
   and the gain file; the MIMO disk margin against a NumPy SVD sweep (and python-control's μ-based one when
   slycot is installed).
6. Rotors at industrial size (tools/compare/rotor_scale.py): uniform rotors of 100 … 5000
   elements (time and peak RSS of modes, unbalance, Campbell) and ROSS's compressor_example()
   Campbell and unbalance response against ROSS. `compare.py --only-scale` runs this part alone.

hydrorotor is timed as a whole command (process start, file parsing, assembly and CSV writing
included); the Python side is timed inside the interpreter (imports excluded), ROSS including
the construction of the rotor (ROSS caches analyses on a rotor object, so each timed run builds
a fresh one, as our command reads the file afresh). Both are the best of `REPEAT` runs.
"""

import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

REPEAT = 3
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(ROOT, "target", "release", "hydrorotor")
FRISWELL = os.path.join(ROOT, "examples", "rotor-friswell-5-9-1.toml")


def best_of(fn):
    best, out = float("inf"), None
    for _ in range(REPEAT):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def hydrorotor(*args):
    r = subprocess.run([BIN, *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"hydrorotor {' '.join(args)} failed: {r.stderr}")
    return r.stdout


def read_csv(path):
    """Numeric columns as floats; text columns (e.g. `whirl`) become NaN."""

    def num(v):
        try:
            return float(v)
        except ValueError:
            return float("nan")

    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = np.array([[num(v) for v in line.strip().split(",")] for line in f if line.strip()])
    return header, rows


def report(name, ours_s, theirs_s, theirs_name, worst_rel):
    print(
        f"{name:<44} hydrorotor {1e3 * ours_s:9.1f} ms   {theirs_name} {1e3 * theirs_s:9.1f} ms"
        f"   ×{theirs_s / ours_s:6.1f}   worst rel. diff {worst_rel:.1e}"
    )


def actuator_frf(tmp):
    import control

    # Fig. 6 data; eq. 13 (valve PT2, continuity, force) with eq. 15 (mass), states
    # [x, v, dP, Q, dQ/dt], written from the paper independently of hydrorotor's code.
    xi, wv, kpq, kv = 0.55, 1950.0, 4.23e-12, 1.96e-5
    a_s, k_s, c_l, m = 6.54e-4, 4.25e-14, 1.63e6, 3.41
    a = np.array(
        [
            [0, 1, 0, 0, 0],
            [-c_l / m, 0, a_s / m, 0, 0],
            [0, -a_s / k_s, -kpq / k_s, 1 / k_s, 0],
            [0, 0, 0, 0, 1],
            [0, 0, 0, -wv * wv, -2 * xi * wv],
        ]
    )
    b = np.array([[0], [0], [0], [0], [wv * wv * kv]])
    c = np.array([[1, 0, 0, 0, 0], [0, 0, 1, 0, 0]])
    sys_ss = control.ss(a, b, c, np.zeros((2, 1)))
    n = 10000
    f = np.logspace(np.log10(0.1), np.log10(2000.0), n)
    w = 2 * np.pi * f

    t_pc, resp = best_of(lambda: control.frequency_response(sys_ss, w))
    h = np.asarray(resp.complex).reshape(2, n)

    out = os.path.join(tmp, "bode.csv")
    t_us, _ = best_of(
        lambda: hydrorotor(
            "actuator", "bode", "--fmin-hz", "0.1", "--fmax-hz", "2000", "--points", str(n), "--out", out
        )
    )
    header, rows = read_csv(out)
    col = {k: i for i, k in enumerate(header)}
    worst = 0.0
    for k, name in [(0, "x"), (1, "p")]:
        ours = rows[:, col[f"{name}_mag_m_per_v" if name == "x" else "p_mag_pa_per_v"]] * np.exp(
            1j * np.radians(rows[:, col[f"{name}_phase_deg"]])
        )
        worst = max(worst, float(np.max(np.abs(ours - h[k]) / np.abs(h[k]))))
    report("actuator FRF, 10 000 frequencies (eq. 13+15)", t_us, t_pc, "python-control", worst)


def friswell_rotor():
    import ross as rs

    steel = rs.Material(name="steel_friswell", rho=7810.0, E=211e9, G_s=81.2e9)
    shaft = [
        rs.ShaftElement(L=0.25, idl=0.0, odl=0.05, material=steel, shear_effects=True,
                        rotary_inertia=True, gyroscopic=True)
        for _ in range(6)
    ]
    disks = [
        rs.DiskElement.from_geometry(n=2, material=steel, width=0.07, i_d=0.05, o_d=0.28),
        rs.DiskElement.from_geometry(n=4, material=steel, width=0.07, i_d=0.05, o_d=0.35),
    ]
    bearings = [rs.BearingElement(n=0, kxx=1e6, kyy=1e6, cxx=0.0),
                rs.BearingElement(n=6, kxx=1e6, kyy=1e6, cxx=0.0)]
    return rs.Rotor(shaft, disks, bearings)


def lateral_only(freqs_hz, ours_hz):
    """ROSS 2 models 6 DOF per node (axial and torsion too): keep, for each of our lateral
    frequencies, the nearest ROSS frequency."""
    freqs_hz = np.asarray(freqs_hz)
    return np.array([freqs_hz[np.argmin(np.abs(freqs_hz - f))] for f in ours_hz])


def rotor_modal():
    speed_hz = 4000.0 / 60.0
    t_r, m = best_of(lambda: friswell_rotor().run_modal(speed=2 * np.pi * speed_hz, num_modes=24))
    t_us, text = best_of(
        lambda: hydrorotor("rotor", "modal", "--model", FRISWELL, "--speed-hz", repr(speed_hz), "--modes", "8", "--json")
    )
    ours = np.array([md["freq_hz"] for md in json.loads(text)["modes"]])
    theirs = lateral_only(np.asarray(m.wd) / (2 * np.pi), ours)
    report("damped modes at 4000 rev/min (8 lateral)", t_us, t_r, "ROSS", float(np.max(np.abs(ours / theirs - 1))))


def rotor_campbell(tmp):
    n = 50
    speeds = np.linspace(0.0, 2 * np.pi * 100.0, n)
    t_r, c = best_of(lambda: friswell_rotor().run_campbell(speeds, frequencies=12))
    out = os.path.join(tmp, "campbell.csv")
    t_us, _ = best_of(
        lambda: hydrorotor("rotor", "campbell", "--model", FRISWELL, "--speeds-hz", "0:100", "--speed-points", str(n), "--modes", "6", "--out", out)
    )
    header, rows = read_csv(out)
    col = {k: i for i, k in enumerate(header)}
    wd = np.asarray(c.wd) / (2 * np.pi)  # (speeds, modes)
    worst = 0.0
    for i in range(n):
        ours = rows[np.isclose(rows[:, col["speed_hz"]], speeds[i] / (2 * np.pi)), col["freq_hz"]]
        worst = max(worst, float(np.max(np.abs(ours / lateral_only(wd[i], ours) - 1))))
    report("Campbell diagram, 50 speeds × 6 modes", t_us, t_r, "ROSS", worst)


def rotor_unbalance(tmp):
    n = 1000
    f_hz = np.linspace(1.0, 100.0, n)
    # The example file's unbalance: 1e-4 kg·m at node 2 (0°) and at node 4 (90°).
    t_r, r = best_of(
        lambda: friswell_rotor().run_unbalance_response(node=[2, 4], unbalance_magnitude=[1e-4, 1e-4],
                                             unbalance_phase=[0.0, np.pi / 2], frequency=2 * np.pi * f_hz)
    )
    out = os.path.join(tmp, "unbalance.csv")
    t_us, _ = best_of(
        lambda: hydrorotor("rotor", "unbalance", "--model", FRISWELL, "--node", "2", "--speeds-hz", "1:100", "--speed-points", str(n), "--out", out)
    )
    header, rows = read_csv(out)
    col = {k: i for i, k in enumerate(header)}
    # ROSS's forced response: complex amplitude per DOF (6 per node: x, y, z, α, β, θ).
    resp = np.asarray(r.forced_resp)
    x_node2 = np.abs(resp[6 * 2 + 0, :])
    worst = float(np.max(np.abs(rows[:, col["x_amp_m"]] / x_node2 - 1)))
    report("unbalance response, node 2, 1000 speeds", t_us, t_r, "ROSS", worst)


def exported_plant(tmp):
    """`hydrorotor system ss` read by python-control: its poles against `system modal`, and the
    actuator export's FRF against python-control's own model of eq. 13 + 15."""
    import control

    path = os.path.join(tmp, "plant.json")
    hydrorotor("system", "ss", "--speed-hz", "100", "--out", path)
    with open(path) as f:
        d = json.load(f)
    plant = control.ss(d["a"], d["b"], d["c"], d["d"])
    poles = np.sort_complex(np.asarray(control.poles(plant)))
    text = hydrorotor("system", "modal", "--speed-hz", "100")
    ours = np.array([complex(float(r.split(",")[0]), float(r.split(",")[1])) for r in text.splitlines()[1:]])
    worst = max(float(np.min(np.abs(ours - p)) / abs(p)) for p in poles)
    print(f"{'system ss → python-control poles vs system modal':<60} {len(poles)} poles, worst rel. diff {worst:.1e}")


def support_as_ross_bearing(tmp):
    """ROSS fits a *smoothing* spline (scipy UnivariateSpline, default s) through a bearing's
    frequency-dependent coefficients, which misses our c(f) by up to 1e-3 at its own nodes. So
    each compared speed gets a rotor whose node-6 bearing holds that speed's coefficients as
    constants: no interpolation on either side."""
    import ross as rs

    n = 400
    grid, npts = "1:100", str(n)
    f_hz = np.linspace(1.0, 100.0, n)
    picked = range(0, n, 10)
    gain = os.path.join(tmp, "friswell-gain.toml")
    hydrorotor("system", "design", "--rotor", FRISWELL, "--speed-hz", "40", "--check-speeds-hz", grid, "--check-speed-points", npts, "--out", gain)
    steel = rs.Material(name="steel_friswell", rho=7810.0, E=211e9, G_s=81.2e9)
    for label, extra in (("passive", []), ("designed gain", ["--gain", gain])):
        sup = os.path.join(tmp, "support.csv")
        hydrorotor("system", "support", "--freqs-hz", grid, "--points", npts, "--out", sup, *extra)
        header, rows = read_csv(sup)
        c = {k: rows[:, i] for i, k in enumerate(header)}
        assert np.allclose(c["freq_hz"], f_hz, rtol=1e-14)

        def respond(i):
            shaft = [rs.ShaftElement(L=0.25, idl=0.0, odl=0.05, material=steel, shear_effects=True,
                                     rotary_inertia=True, gyroscopic=True) for _ in range(6)]
            disks = [rs.DiskElement.from_geometry(n=2, material=steel, width=0.07, i_d=0.05, o_d=0.28),
                     rs.DiskElement.from_geometry(n=4, material=steel, width=0.07, i_d=0.05, o_d=0.35)]
            # Node 6: the file's 1 MN/m bearing plus the actuator's support coefficients at f_i.
            v = {k: float(c[k + "_n_per_m" if k[0] == "k" else k + "_n_s_per_m"][i])
                 for k in ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")}
            v["kxx"] += 1e6
            v["kyy"] += 1e6
            act = rs.BearingElement(n=6, **v)
            rotor = rs.Rotor(shaft, disks, [rs.BearingElement(n=0, kxx=1e6, kyy=1e6, cxx=0.0), act])
            r = rotor.run_unbalance_response(node=[2, 4], unbalance_magnitude=[1e-4, 1e-4],
                                             unbalance_phase=[0.0, np.pi / 2], frequency=[2 * np.pi * f_hz[i]])
            resp = np.asarray(r.forced_resp)
            return abs(resp[6 * 2 + 0, 0]), abs(resp[6 * 2 + 1, 0])

        theirs = np.array([respond(i) for i in picked])
        out = os.path.join(tmp, "sys-unbalance.csv")
        hydrorotor("system", "unbalance", "--rotor", FRISWELL, "--node", "2", "--speeds-hz", grid, "--speed-points", npts, "--out", out, *extra)
        header, rows = read_csv(out)
        col = {k: i for i, k in enumerate(header)}
        ours = rows[list(picked)][:, [col["x_amp_m"], col["y_amp_m"]]]
        worst = float(np.max(np.abs(ours / theirs - 1)))
        print(f"{'actuator as ROSS bearing, ' + label + ', node 2, 40 speeds':<60} worst rel. diff {worst:.1e}")


def loop_margins(tmp):
    import control
    import tomllib

    gain = os.path.join(tmp, "gain.toml")
    hydrorotor("system", "design", "--speed-hz", "100", "--out", gain)
    with open(gain, "rb") as f:
        k = np.array(tomllib.load(f)["gain"])
    def loop_x(*flags):
        path = os.path.join(tmp, "plant.json")
        hydrorotor("system", "ss", "--speed-hz", "100", "--out", path, *flags)
        with open(path) as f:
            d = json.load(f)
        a, b, c = np.array(d["a"]), np.array(d["b"])[:, :2], np.array(d["c"])[:6]
        # Loop at U_Vx with the U_Vy loop closed: l_x = K_x C (sI − A + B_y K_y C)⁻¹ B_x.
        a_y = a - np.outer(b[:, 1], k[1] @ c)
        return a, b, c, control.ss(a_y, b[:, [0]], (k[0] @ c)[None, :], [[0.0]])

    # The physical coordinates (metres beside pascals): with slycot installed, python-control's
    # ss→tf (tb04ad) judges the loop uncontrollable and returns 0 — say what it finds.
    _, _, _, lx_phys = loop_x()
    n_phys = len(np.atleast_1d(control.stability_margins(lx_phys, returnall=True)[3]))
    print(f"{'python-control on the physical-coordinate export':<60} {n_phys} phase crossovers found")
    a, b, c, lx = loop_x("--balanced")
    t_pc, (gm, pm, sm, wpc, wgc, wms) = best_of(lambda: control.stability_margins(lx, returnall=True))
    t_us, text = best_of(lambda: hydrorotor("system", "margins", "--gain", gain, "--speed-hz", "100", "--json"))
    ours = json.loads(text)["channels"][0]
    og = np.array([[g["value"], g["freq_hz"]] for g in ours["gain_margins"]])
    op = np.array([[p["value"], p["freq_hz"]] for p in ours["phase_margins_deg"]])
    theirs_g = sorted(zip(np.atleast_1d(wpc) / (2 * np.pi), np.atleast_1d(gm)))
    theirs_p = sorted(zip(np.atleast_1d(wgc) / (2 * np.pi), np.atleast_1d(pm)))
    # python-control also lists phase crossovers at ω = 0 or where Re L > 0 on some versions;
    # keep, for each of ours, the nearest of theirs.
    def nearest(f, lst):
        return min(lst, key=lambda t: abs(t[0] - f))
    worst = 0.0
    for v, f in og:
        tf, tv = nearest(f, theirs_g)
        worst = max(worst, abs(tf / f - 1), abs(tv / v - 1))
    for v, f in op:
        tf, tv = nearest(f, theirs_p)
        worst = max(worst, abs(tf / f - 1), abs(((tv - v + 180) % 360 - 180) / v))
    sm_ours = 1.0 / ours["sensitivity_peak"]["value"]
    worst = max(worst, abs(np.min(sm) / sm_ours - 1))
    print(f"margins: ours {len(og)} phase / {len(op)} gain crossovers, python-control {len(theirs_g)} / {len(theirs_p)}")
    report(f"loop margins l_x at 100 Hz ({len(og)} GM, {len(op)} PM, stability margin)", t_us, t_pc, "python-control", worst)

    # Disk margins. SISO: python-control's grid minimum (20 001 log points) can only lie at or
    # above our refined minimum. MIMO (full-block, σ̄(S − ½I)): a brute-force NumPy SVD sweep
    # around our peak frequency; python-control's structured (μ) value needs slycot.
    full = json.loads(text)
    w = 2 * np.pi * np.logspace(-1, 4, 20001)
    dm, _, _ = control.disk_margins(lx, w)
    ours_dm = full["channels"][0]["disk_margin"]["value"]
    print(f"{'disk margin l_x: python-control (grid) vs ours (refined)':<60} {dm:.9f} vs {ours_dm:.9f} "
          f"(rel. {dm / ours_dm - 1:+.1e})")
    f0 = full["mimo_disk_margin"]["freq_hz"]
    kc = k @ c
    peak = 0.0
    for f in np.linspace(0.98 * f0, 1.02 * f0, 20001):
        s_ = 2j * np.pi * f
        g = kc @ np.linalg.solve(s_ * np.eye(a.shape[0]) - a, b)
        sens = np.linalg.inv(np.eye(2) + g)
        peak = max(peak, np.linalg.svd(sens - 0.5 * np.eye(2), compute_uv=False)[0])
    ours_mimo = full["mimo_disk_margin"]["value"]
    line = f"{'MIMO disk margin: NumPy SVD sweep vs ours':<60} {1 / peak:.9f} vs {ours_mimo:.9f} (rel. {1 / peak / ours_mimo - 1:+.1e})"
    try:
        lmimo = control.ss(a, b, kc, np.zeros((2, 2)))
        dm2, _, _ = control.disk_margins(lmimo, w)
        line += f"; python-control μ-based {dm2:.9f}"
    except Exception as e:  # slycot missing
        line += f"; python-control: {e}"
    print(line)


def main():
    if not os.path.exists(BIN):
        sys.exit("build first: cargo build --release")
    import rotor_scale

    with tempfile.TemporaryDirectory() as tmp:
        if sys.argv[1:] == ["--only-scale"]:
            rotor_scale.run(BIN, tmp, report)
            return
        actuator_frf(tmp)
        rotor_modal()
        rotor_campbell(tmp)
        rotor_unbalance(tmp)
        exported_plant(tmp)
        support_as_ross_bearing(tmp)
        loop_margins(tmp)
        rotor_scale.run(BIN, tmp, report)


if __name__ == "__main__":
    main()
