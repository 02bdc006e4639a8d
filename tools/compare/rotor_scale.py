"""Rotor analyses at industrial size (issue 11), called by compare.py.

1. Uniform rotors of 100, 500, 2000 and 5000 elements (`hydrorotor::rotor::fe::uniform_rotor`,
   rebuilt here as the same TOML): 12 modes, a 1000-speed unbalance response and a 50-speed
   Campbell diagram, each as one `hydrorotor` command under /usr/bin/time -v (wall time and
   peak RSS of the whole process, file parsing and CSV writing included).
2. ROSS's `compressor_example()` rebuilt from ROSS's own matrices (shaft and disks M, K, G;
   each bearing and seal as a speed-dependent table of its x/y coefficients at ROSS's table
   frequencies) in hydrorotor's matrix form, lateral coordinates only (ROSS's axial and
   torsional coordinates do not couple to them: checked below). Campbell over 50 speeds ×
   12 modes, 0–1150 rad/s, and the unbalance response at 1000 speeds, ROSS against hydrorotor
   in the same run, and the issue's reproduction: the modes listed at 183.03 Hz.
"""

import os
import re
import subprocess
import sys
import time

import numpy as np

SIZES = (100, 500, 2000, 5000)


def uniform_toml(n):
    """The TOML of `uniform_rotor(n)` (src/rotor/fe/uniform.rs)."""
    disk = lambda node, od: (
        f"[[disk]]\nnode = {node}\nwidth_m = 0.07\nouter_diameter_m = {od}\ninner_diameter_m = 0.05\nmaterial = \"steel\"\n")
    bearing = lambda node: (
        f"[[bearing]]\nnode = {node}\nkxx_n_per_m = 1e6\nkyy_n_per_m = 1.2e6\ncxx_n_s_per_m = 200.0\ncyy_n_s_per_m = 200.0\n")
    return (
        f"actuator_node = {n}\n[[material]]\nname = \"steel\"\ndensity_kg_m3 = 7810.0\n"
        f"youngs_modulus_pa = 211e9\nshear_modulus_pa = 81.2e9\n"
        f"[[shaft]]\nlength_m = {repr(1.5 / n)}\nouter_diameter_m = 0.05\ninner_diameter_m = 0.0\n"
        f"material = \"steel\"\ncount = {n}\n"
        + disk(n // 3, 0.28) + disk(2 * n // 3, 0.35) + bearing(0) + bearing(n)
        + f"[[unbalance]]\nnode = {n // 3}\nmagnitude_kg_m = 1e-4\nphase_deg = 0.0\n"
        + f"[[unbalance]]\nnode = {2 * n // 3}\nmagnitude_kg_m = 1e-4\nphase_deg = 90.0\n"
    )


def timed(bin_path, *args):
    """(wall s, peak RSS MB, stdout, stderr) of one command under /usr/bin/time -v."""
    r = subprocess.run(["/usr/bin/time", "-v", bin_path, *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"hydrorotor {' '.join(args)} failed: {r.stderr[-2000:]}")
    rss = float(re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr).group(1)) / 1024
    m = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (?:(\d+):)?(\d+):([\d.]+)", r.stderr)
    wall = float(m.group(1) or 0) * 3600 + float(m.group(2)) * 60 + float(m.group(3))
    return wall, rss, r.stdout, r.stderr


def best_timed(bin_path, repeat, *args):
    runs = [timed(bin_path, *args) for _ in range(repeat)]
    return min(runs, key=lambda r: r[0])


def uniform_sizes(bin_path, tmp, repeat):
    print("\nuniform rotors (1.5 m shaft, N elements, 2 disks, 2 damped bearings), whole commands:")
    print(f"{'N':>6} {'DOF':>6} | {'12 modes':>10} {'RSS':>7} | {'unbal. 1000':>11} {'RSS':>7} | {'Campbell 50':>11} {'RSS':>7}")
    rows = {}
    for n in SIZES:
        path = os.path.join(tmp, f"uniform-{n}.toml")
        with open(path, "w") as f:
            f.write(uniform_toml(n))
        out = os.path.join(tmp, "out.csv")
        m = best_timed(bin_path, repeat, "rotor", "modal", "--model", path, "--speed-hz", "50", "--modes", "12")
        u = best_timed(bin_path, repeat, "rotor", "unbalance", "--model", path, "--node", str(n // 3),
                       "--speeds-hz", "1:200", "--speed-points", "1000", "--out", out)
        c = best_timed(bin_path, repeat, "rotor", "campbell", "--model", path, "--speeds-hz", "0:200", "--speed-points", "50",
                       "--modes", "12", "--out", out)
        rows[n] = (m, u, c)
        print(f"{n:>6} {4 * (n + 1):>6} | {m[0]:>9.3f}s {m[1]:>5.0f}MB | {u[0]:>10.3f}s {u[1]:>5.0f}MB | "
              f"{c[0]:>10.3f}s {c[1]:>5.0f}MB")
    for k, name in enumerate(("modes", "unbalance", "Campbell")):
        print(f"  growth 100 → 2000 elements ({name}): ×{rows[2000][k][0] / rows[100][k][0]:.1f} (goal ≤ 40)")
    path_lines = [line for line in rows[5000][0][2].splitlines() if line.startswith("path:")]
    print("  5000 elements:", path_lines[0] if path_lines else "")


def compressor_matrix_toml(path):
    """Write ROSS's compressor_example() in hydrorotor's matrix form (lateral DOF)."""
    import ross as rs

    r = rs.compressor_example()
    nn = len(r.nodes)
    per = r.number_dof  # 6: x, y, z, alpha, beta, theta
    lat = np.array([per * k + j for k in range(nn) for j in (0, 1, 3, 4)])
    other = np.setdiff1d(np.arange(per * nn), lat)
    m, k0, c0, g = r.M0, r.K0, r.C0, r.G0
    bearings = list(r.bearing_elements)
    for a in (m, k0, c0, g):
        assert np.abs(a[np.ix_(lat, other)]).max() == 0.0, "lateral and axial/torsion coordinates couple"
    for b in bearings:
        assert np.abs(b.M(0)).max() == 0.0, "bearing mass not exported"
        assert b.n_link is None
    sub = lambda a: a[np.ix_(lat, lat)]
    f = len(lat)
    fmt = lambda a: "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in row) + "]" for row in a) + "]"
    # matrices as non-zero entries (hydrorotor's entries form: 154 KB instead of 1.1 MB as rows)
    def entries(a):
        i, j = np.nonzero(a)
        return (f"{{ rows = [{', '.join(map(str, i))}], cols = [{', '.join(map(str, j))}], "
                f"values = [{', '.join(repr(float(v)) for v in a[i, j])}] }}")
    lines = ["[rotor]", f"size = {f}", f"mass = {entries(sub(m))}", f"damping = {entries(sub(c0))}",
             f"gyroscopic = {entries(sub(g))}", f"stiffness = {entries(sub(k0))}"]
    act = bearings[0].n
    jl = np.zeros((2, f))
    jl[0, 4 * act] = 1.0
    jl[1, 4 * act + 1] = 1.0
    lines.append(f"bearing_jacobian = {fmt(jl)}")
    names = [f"{c}{k}" for k in range(nn) for c in ("x", "y", "alpha", "beta")]
    lines.append("dof_names = [" + ", ".join(f'"{s}"' for s in names) + "]")
    disk_node = r.disk_elements[len(r.disk_elements) // 2].n
    ure, uim = np.zeros(f), np.zeros(f)
    ure[4 * disk_node] = 1e-4   # F_x = m e Ω² cos Ωt, F_y = m e Ω² sin Ωt: u_x = me, u_y = −i me
    uim[4 * disk_node + 1] = -1e-4
    lines.append(f"unbalance_re = [{', '.join(repr(float(v)) for v in ure)}]")
    lines.append(f"unbalance_im = [{', '.join(repr(float(v)) for v in uim)}]")
    for b in bearings:
        freqs = np.atleast_1d(np.asarray(b.frequency, dtype=float)) if b.frequency is not None else np.array([0.0])
        t = np.zeros((f, 2))
        t[4 * b.n, 0] = 1.0
        t[4 * b.n + 1, 1] = 1.0
        ks = [b.K(w)[:2, :2].ravel() for w in freqs]
        cs = [b.C(w)[:2, :2].ravel() for w in freqs]
        lines += ["[[rotor.speed_term]]", f'name = "{type(b).__name__} at node {b.n}"', f"map = {entries(t)}",
                  f"speeds_hz = [{', '.join(repr(float(w / (2 * np.pi))) for w in freqs)}]",
                  f"stiffness_n_m = {fmt(ks)}", f"damping_ns_m = {fmt(cs)}"]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return disk_node


def compressor(bin_path, tmp, report):
    import ross as rs

    path = os.path.join(tmp, "compressor.toml")
    node = compressor_matrix_toml(path)
    speeds = np.linspace(0.0, 1150.0, 50)
    t0 = time.perf_counter()
    c = rs.compressor_example().run_campbell(speeds, frequencies=12)
    t_rc = time.perf_counter() - t0
    out = os.path.join(tmp, "comp-campbell.csv")
    wall, rss, text, _ = best_timed(bin_path, 3, "rotor", "campbell", "--model", path, "--speeds-hz",
                                    f"0:{1150 / (2 * np.pi)!r}", "--speed-points", "50", "--modes", "12", "--out", out)
    data = np.genfromtxt(out, delimiter=",", names=True, dtype=None, encoding=None)
    last = data[np.isclose(data["speed_hz"], 1150 / (2 * np.pi))]
    ours_last = np.sort(last["freq_hz"])
    wd = np.sort(np.asarray(c.wd)[-1] / (2 * np.pi))
    wd = wd[wd > 0]
    worst = max(float(np.min(np.abs(wd / f - 1))) for f in ours_last[:6])
    report("compressor Campbell, 50 speeds × 12 modes", wall, t_rc, "ROSS", worst)
    print(f"  {text.splitlines()[0] if text else ''}; peak RSS {rss:.0f} MB (ROSS timed once)")
    print("  listed at 183.03 Hz:", ", ".join(f"{v:.2f}" for v in ours_last))
    _, _, modal, _ = timed(bin_path, "rotor", "modal", "--model", path, "--speed-hz",
                           repr(1150 / (2 * np.pi)), "--modes", "12", "--solver", "dense")
    dense = [float(l.split()[1]) for l in modal.splitlines() if re.match(r"^\s+\d+\s", l)]
    missing = [f for f in dense if not np.any(np.abs(ours_last - f) < 1e-6 * f)]
    print("  `rotor modal --solver dense` there:", ", ".join(f"{v:.2f}" for v in dense),
          "— all listed by the sweep" if not missing else f"— NOT in the sweep: {missing}")
    f_rad = np.linspace(0.0, 1150.0, 1000)[1:]
    t0 = time.perf_counter()
    rr = rs.compressor_example().run_unbalance_response(node=[node], unbalance_magnitude=[1e-4],
                                                       unbalance_phase=[0.0], frequency=f_rad)
    t_ru = time.perf_counter() - t0
    out = os.path.join(tmp, "comp-unbalance.csv")
    wall, rss, text, _ = best_timed(bin_path, 3, "rotor", "unbalance", "--model", path, "--node", str(node),
                                    "--speeds-hz", f"{float(f_rad[0] / (2 * np.pi))!r}:{float(f_rad[-1] / (2 * np.pi))!r}", "--speed-points", "999",
                                    "--out", out)
    data = np.genfromtxt(out, delimiter=",", names=True)
    theirs = np.abs(np.asarray(rr.forced_resp)[6 * node, :])
    rel = np.abs(data["x_amp_m"] / theirs - 1)
    report("compressor unbalance, 999 speeds", wall, t_ru, "ROSS", float(np.median(rel)))
    print(f"  (median rel. diff; ROSS interpolates its coefficient tables differently from our linear "
          f"tables, max {rel.max():.1e}); peak RSS {rss:.0f} MB (ROSS timed once)")


def run(bin_path, tmp, report, repeat=1):
    uniform_sizes(bin_path, tmp, repeat)
    compressor(bin_path, tmp, report)
