#!/usr/bin/env python3
"""Time the LTI core of issue 12 against its peers in ONE run, on the same matrices.

Run from the repository root with the venv that has control, slycot, scipy and numpy:

    /opt/cmp/bin/python tools/compare/lti_bench.py

1. Writes the issue's systems (numpy `default_rng(0)`: `A = randn(n,n) − 1.5·√n·I`,
   `B = randn(n,2)`, `C = randn(2,n)`, n = 100 and 400) to a temporary folder and runs
   `cargo bench --bench lti` with `HYDROROTOR_LTI_BENCH_DIR` pointing there, so criterion times
   hydrorotor on exactly these matrices; then `cargo bench --bench actuator_bode --
   closed_form` (10⁶ closed-form points). Both with `--warm-up-time 1 --measurement-time 3`.
2. Times the peers in this interpreter on the same data: python-control `frequency_response`
   (slycot's TB05AD when slycot is installed) at `logspace(0, 4, 1000)` rad/s, numpy
   `eigvals(A)`, scipy `solve_continuous_are` on tests/data/care_random_n100.json
   (`default_rng(1)`), and eq. 16–17 vectorised in numpy at 10⁶ log-spaced frequencies
   (0.1–2000 Hz, x_L/U_V and ΔP_V/U_V as complex arrays, as `closed_form_response` returns).
3. Prints one table: hydrorotor's criterion median, the peer's median of `REPEAT` runs (after one
   warm-up), and the ratio peer / hydrorotor (> 1: hydrorotor faster).

Both sides run on ONE thread (`RAYON_NUM_THREADS=1` for cargo bench, `OPENBLAS_NUM_THREADS=1`
etc. here; set LTI_BENCH_THREADS to change it): on a shared 2-core machine OpenBLAS's spinning
threads otherwise lose 10× to contention, which says nothing about the algorithms. The machine is
shared: timings move by tens of percent between runs, ratios from one run less.
"""

import os

THREADS = os.environ.get("LTI_BENCH_THREADS", "1")
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = THREADS

import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

REPEAT = 15
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
CRITERION = ["--warm-up-time", "1", "--measurement-time", "3"]


def median_s(fn):
    fn()
    ts = []
    for _ in range(REPEAT):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def criterion_s(group, name):
    path = os.path.join(TARGET, "criterion", group, name, "new", "estimates.json")
    with open(path) as f:
        return json.load(f)["median"]["point_estimate"] * 1e-9


def system(n):
    rng = np.random.default_rng(0)
    a = rng.standard_normal((n, n)) - 1.5 * np.sqrt(n) * np.eye(n)
    b = rng.standard_normal((n, 2))
    c = rng.standard_normal((2, n))
    return a, b, c


def cargo_bench(env, *args):
    cmd = ["nice", "-n", "10", "cargo", "bench", *args]
    print("$", " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, cwd=ROOT, env=env, check=True, stdout=subprocess.DEVNULL)


def closed_form_numpy(f_hz):
    # Fig. 6 data, eq. 1 (valve PT2), eq. 16 (x_L/U_V), eq. 17 (ΔP_V/U_V).
    xi, wv, kpq, kv = 0.55, 1950.0, 4.23e-12, 1.96e-5
    a_s, k_s, c_l, m = 6.54e-4, 4.25e-14, 1.63e6, 3.41
    ck = k_s / kpq
    d_l = a_s * a_s / kpq + ck * c_l
    b = a_s * kv / kpq
    s = 2j * np.pi * f_hz
    valve = 1.0 / (1.0 + 2.0 * xi / wv * s + s * s / (wv * wv))
    x = b * valve / (((ck * m * s + m) * s + d_l) * s + c_l)
    p = (m * s * s + c_l) / a_s * x
    return x, p


def main():
    import control
    import scipy
    import scipy.linalg as sl

    try:
        import slycot  # noqa: F401

        peer = f"python-control {control.__version__} + slycot {slycot.__version__}"
    except ImportError:
        peer = f"python-control {control.__version__} (no slycot)"
    w = np.logspace(0, 4, 1000)
    with open(os.path.join(ROOT, "tests", "data", "care_random_n100.json")) as f:
        d = json.load(f)
    ca, cb, cq, cr = (np.array(d[k]) for k in ("a", "b", "q", "r"))

    with tempfile.TemporaryDirectory() as tmp:
        for n in (100, 400):
            a, b, c = system(n)
            np.concatenate([a.ravel(), b.ravel(), c.ravel()]).astype("<f8").tofile(
                os.path.join(tmp, f"frf_n{n}.bin")
            )
        env = dict(os.environ, HYDROROTOR_LTI_BENCH_DIR=tmp, RAYON_NUM_THREADS=THREADS)
        cargo_bench(env, "--bench", "lti", "--", *CRITERION)
        cargo_bench(env, "--bench", "actuator_bode", "--", "closed_form", *CRITERION)

    rows = []
    for n in (100, 400):
        a, b, c = system(n)
        sys_ss = control.ss(a, b, c, np.zeros((2, 2)))
        t_pc = median_s(lambda: control.frequency_response(sys_ss, w))
        t_eig = median_s(lambda: np.linalg.eigvals(a))
        ours = criterion_s("lti", f"frf_n{n}_2x2_1000_freqs")
        ours_eig = criterion_s("lti", f"eigenvalues_n{n}")
        ours_evd = criterion_s("lti", f"eigendecomposition_n{n}")
        rows.append((f"FRF n = {n}, 2×2, 1000 freqs", ours, peer, t_pc))
        rows.append((f"eigenvalues of A, n = {n}", ours_eig, f"numpy {np.__version__} eigvals", t_eig))
        rows.append((f"FRF n = {n} / one eigenvalue computation", ours / ours_eig, "numpy's", ours / t_eig))
        rows.append((f"eigendecomposition (vectors), n = {n}", ours_evd, "", float("nan")))
    t_care = median_s(lambda: sl.solve_continuous_are(ca, cb, cq, cr))
    rows.append(("CARE n = 100 random (m = 4)", criterion_s("lti", "care_n100_random"), f"scipy {scipy.__version__}", t_care))
    f_hz = np.logspace(np.log10(0.1), np.log10(2000.0), 1_000_000)
    t_np = median_s(lambda: closed_form_numpy(f_hz))
    rows.append(("actuator closed form, 10⁶ freqs", criterion_s("actuator_bode", "closed_form_1e6_freqs_x_and_p"), f"numpy {np.__version__}", t_np))
    rows.append(("actuator closed form, 10⁶ freqs, into reused buffers", criterion_s("actuator_bode", "closed_form_into_1e6_freqs_x_and_p"), f"numpy {np.__version__}", t_np))

    print(f"threads per side: {THREADS}")
    print("| workload | hydrorotor | peer | peer time | peer / hydrorotor |")
    print("|---|---|---|---|---|")
    for name, ours, who, theirs in rows:
        if "/" in name:
            print(f"| {name} | {ours:.2f}× | {who} | {theirs:.2f}× | |")
        elif who == "":
            print(f"| {name} | {1e3 * ours:.1f} ms | | | |")
        else:
            print(f"| {name} | {1e3 * ours:.1f} ms | {who} | {1e3 * theirs:.1f} ms | {theirs / ours:.2f} |")


if __name__ == "__main__":
    main()
