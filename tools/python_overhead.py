"""Python call overhead per analysis: the same analysis through the Python package and as the
bare native call, and a call that does almost nothing (the fixed cost of crossing into Rust and
building the result). Run: PYTHONPATH=python/pysrc python tools/python_overhead.py (or with the
package installed). Timings are best of 5 repeats of N calls."""

import time

import numpy as np

import hydrorotor as hr
from hydrorotor import _hydrorotor as native


def best(f, n):
    t = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        t.append((time.perf_counter() - t0) / n)
    return min(t)


act = hr.Actuator.fig6()
sys = hr.System.example()
gain = sys.design(100.0)
k = gain.k
speeds = np.linspace(5.0, 250.0, 50)
rows = [
    ("fixed cost: Actuator.params() (tiny JSON)", best(lambda: act.params(), 2000), None),
    ("Actuator.bode, 8 frequencies", best(lambda: act.bode(speeds[:8]), 500),
     best(lambda: act._a.bode(speeds[:8], "full"), 500)),
    ("System.modal at 100 Hz (18 states)", best(lambda: sys.modal(100.0, gain), 500),
     best(lambda: native.system_modal(sys.rotor._r, act._a, 100.0, k), 500)),
    ("System.unbalance, 50 speeds, node 2", best(lambda: sys.unbalance(speeds, node=2, gain=gain), 100),
     best(lambda: native.system_unbalance(sys.rotor._r, act._a, speeds, 2, None, k), 100)),
]
print(f"{'call':<42} {'Python API':>12} {'native':>12} {'wrapper':>10}")
for name, py, nat in rows:
    if nat is None:
        print(f"{name:<42} {py*1e6:>10.1f}µs")
    else:
        print(f"{name:<42} {py*1e6:>10.1f}µs {nat*1e6:>10.1f}µs {(py-nat)*1e6:>8.1f}µs")
