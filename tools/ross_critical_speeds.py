"""Critical speeds of Friswell et al. Example 5.9.1 (examples/rotor-friswell-5-9-1.toml) by
ROSS 2.3.0, refined by Brent's method on ROSS's damped natural frequencies, for
tests/data/friswell_5_9_1_critical_speeds_ross.csv (read by tests/rotor_critical.rs).

Run:  /opt/cmp/bin/python tools/ross_critical_speeds.py tests/data/friswell_5_9_1_critical_speeds_ross.csv
(the file is written directly: importing ROSS prints CoolProp/REFPROP notices on stdout).

A critical speed is a root of wd_(i)(Ω) − Ω, where wd_(i) is the i-th smallest *lateral* damped
natural frequency of ROSS's dense modal analysis at spin speed Ω (sorted values are continuous in
Ω, so each 1× crossing of a mode is a sign change of exactly one of them). ROSS models 6 DOF per
node: the axial and torsional frequencies (independent of Ω) are removed by comparing Ω = 0 with
Ω = 200 Hz. Brent: xtol 1e-13 rad/s, rtol 4e-16.
"""
import os
import sys

import numpy as np
from scipy.optimize import brentq

import ross as rs

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "compare"))
from compare import friswell_rotor  # noqa: E402  (the one ROSS model of the example)

SPEED_MAX_HZ = 200.0
ROTOR = friswell_rotor()


def wd_hz(speed_rad_s):
    m = ROTOR.run_modal(speed=speed_rad_s, num_modes=2 * ROTOR.ndof, sparse=False)
    return np.sort(np.asarray(m.wd)) / (2 * np.pi)


F0 = wd_hz(0.0)
F1 = wd_hz(2 * np.pi * SPEED_MAX_HZ)
CONSTANT = [f for f in F0 if np.min(np.abs(F1 - f)) <= 1e-9 * f]


def lateral_hz(speed_rad_s):
    f = wd_hz(speed_rad_s)
    keep = [x for x in f if not any(abs(x - c) <= 1e-7 * c for c in CONSTANT)]
    return np.array(keep)


def main(path):
    lines = []
    grid = np.linspace(0.0, SPEED_MAX_HZ, 201)
    vals = [lateral_hz(2 * np.pi * s) for s in grid]
    n = min(len(v) for v in vals)
    lines.append(f"# ROSS {rs.__version__}: Friswell et al. (2010) Example 5.9.1, lateral critical speeds "
          f"in 0-{SPEED_MAX_HZ:g} Hz (1x crossings), Brent on ROSS's dense modal analysis")
    lines.append("order,speed_hz")
    out = []
    for i in range(n):
        g = [v[i] - s for v, s in zip(vals, grid)]
        for k in range(1, len(grid)):
            if g[k - 1] * g[k] < 0:
                root = brentq(lambda s: lateral_hz(2 * np.pi * s)[i] - s, grid[k - 1], grid[k],
                              xtol=1e-13, rtol=4 * np.finfo(float).eps)
                out.append((i + 1, root))
    for i, s in sorted(out, key=lambda x: x[1]):
        lines.append(f"{i},{s!r}")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
