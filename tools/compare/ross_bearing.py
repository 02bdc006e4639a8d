"""Load hydrorotor's actuator-as-bearing block into ROSS (not run in CI).

  hydrorotor system support --freqs-hz 1:300 --points 60 --out /tmp/s.csv --ross-out /tmp/act.toml --ross-node 6
  /opt/cmp/bin/python tools/compare/ross_bearing.py /tmp/act.toml

Replaces the bearing on node 6 of tests/data/ross/rotor_example.toml by the block, loads the
result with ross.Rotor.load, checks that ROSS's bearing reproduces the block's rows (within its
smoothing spline's miss), and runs ROSS's modal and unbalance analyses on it.
"""
import pathlib
import sys
import tempfile

import numpy as np
import ross as rs
from ross.utils import load_data, dump_data

root = pathlib.Path(__file__).resolve().parents[2]
block = load_data(sys.argv[1])
(key, brg), = block.items()
data = load_data(root / "tests/data/ross/rotor_example.toml")
del data["BearingElement_Bearing 1"]
data[key] = brg
with tempfile.TemporaryDirectory() as d:
    path = pathlib.Path(d) / "with_actuator.toml"
    dump_data(data, path)
    rotor = rs.Rotor.load(path)
act = [b for b in rotor.bearing_elements if b.tag == "actuator"][0]
f = np.array(brg["frequency"])
miss = 0.0
for name in ["kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"]:
    want = np.array(brg[name])
    scale = np.max(np.abs(want))
    if scale == 0.0:
        continue
    got = getattr(act, f"{name}_interpolated")(f)
    m = np.max(np.abs(got - want)) / scale
    print(f"  {name}: spline miss {m:.2e} of max |{name}|")
    miss = max(miss, m)
print(f"ROSS loaded {key} on node {act.n}: {len(f)} rows, worst spline miss {miss:.2e}")
modal = rotor.run_modal(speed=0.5 * (f[0] + f[-1]))
print("ROSS modes (Hz):", np.round(modal.wd[:6] / (2 * np.pi), 3))
resp = rotor.run_unbalance_response(node=2, unbalance_magnitude=1e-4, unbalance_phase=0.0,
                                    frequency=np.linspace(f[0], f[-1], 20))
print("ROSS unbalance response: ok,", resp.forced_resp.shape)
assert miss < 1e-2
