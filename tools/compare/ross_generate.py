"""Generate the ROSS test rotors and ROSS's own lateral modes (not run in CI).

Run with the comparison venv:  /opt/cmp/bin/python tools/compare/ross_generate.py [OUT_DIR]
Writes, under OUT_DIR (default tests/data/ross/; give another folder to check the committed
files against a fresh run):
  <name>.toml        the rotor saved by ROSS 2.3.0 (Rotor.save), read by hydrorotor as it is
  <name>.modes.json  ROSS's lateral eigenvalues at several speeds (dense eig, sparse=False)
  elements.json      ROSS's lateral 8x8 element matrices (x, y, alpha, beta per node) of a few
                     shaft elements, to check the element formulas one by one
Lateral modes are the eigenvectors whose axial (z) and torsional (theta) parts are below 1e-6
of the vector's largest entry; the eigenvalues with positive imaginary part are kept, sorted
by imaginary part.
"""
import json
import pathlib
import sys
import numpy as np
import ross as rs
from ross.materials import Material

OUT = (pathlib.Path(sys.argv[1]) if len(sys.argv) > 1
       else pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "ross")
OUT.mkdir(parents=True, exist_ok=True)
SPEEDS_RAD_S = [0.0, 400.0, 1200.0]
steel = Material(name="Steel", rho=7810.0, E=211e9, G_s=81.2e9)
alu = Material(name="Alu", rho=2700.0, E=70e9, G_s=26e9)


def damped():
    """rotor_example with damped bearings whose coefficients depend on speed (2- and 3-point
    tables, which ROSS interpolates linearly and quadratically) and a cross-coupled seal."""
    shaft = [rs.ShaftElement(0.25, idl=0.0, odl=0.05, material=steel) for _ in range(6)]
    disks = [
        rs.DiskElement.from_geometry(n=2, material=steel, width=0.07, i_d=0.05, o_d=0.28),
        rs.DiskElement.from_geometry(n=4, material=steel, width=0.07, i_d=0.05, o_d=0.28),
    ]
    b0 = rs.BearingElement(
        n=0, kxx=[1e6, 1.4e6], kyy=[0.8e6, 1.1e6], cxx=[800.0, 1200.0], cyy=[600.0, 900.0],
        frequency=[0.0, 1500.0], tag="Bearing 0",
    )
    b1 = rs.BearingElement(
        n=6, kxx=[1e6, 1.2e6, 1.5e6], kyy=[0.9e6, 1.0e6, 1.3e6], kxy=[0.0, 5e4, 1e5],
        kyx=[0.0, -5e4, -1e5], cxx=[900.0, 1000.0, 1300.0], cyy=[700.0, 800.0, 1000.0],
        frequency=[0.0, 800.0, 1600.0], tag="Bearing 1",
    )
    seal = rs.SealElement(
        n=3, kxx=-2e4, kyy=-2e4, kxy=3e4, kyx=-3e4, cxx=150.0, cyy=150.0, tag="Seal 0",
    )
    return rs.Rotor(shaft, disks, [b0, b1, seal])


def tapered():
    """A hollow, tapered rotor with a layered span, every element flag and cross-coupled
    bearings. (No PointMass: ROSS 2.3.0 gives a point mass on a shaft node three extra,
    empty coordinates and its eigen-solve then fails on the singular mass matrix.)"""
    sh = []
    sh.append(rs.ShaftElement(0.2, idl=0.01, odl=0.05, idr=0.01, odr=0.06, material=steel, n=0))
    sh.append(rs.ShaftElement(0.2, idl=0.01, odl=0.06, idr=0.02, odr=0.07, material=steel, n=1,
                              shear_method_calc="hutchinson"))
    # layered span: a steel core and an aluminium sleeve on the same nodes 2-3
    sh.append(rs.ShaftElement(0.25, idl=0.02, odl=0.07, material=steel, n=2))
    sh.append(rs.ShaftElement(0.25, idl=0.07, odl=0.09, material=alu, n=2))
    sh.append(rs.ShaftElement(0.25, idl=0.02, odl=0.07, idr=0.015, odr=0.06, material=steel, n=3,
                              shear_effects=False))
    sh.append(rs.ShaftElement(0.2, idl=0.015, odl=0.06, material=steel, n=4, rotary_inertia=False))
    sh.append(rs.ShaftElement(0.2, idl=0.015, odl=0.06, idr=0.0, odr=0.045, material=steel, n=5,
                              gyroscopic=False))
    sh.append(rs.ShaftElement(0.15, idl=0.0, odl=0.045, material=steel, n=6))
    disks = [
        rs.DiskElement(n=2, m=20.0, Id=0.12, Ip=0.22, tag="Disk 0"),
        rs.DiskElement.from_geometry(n=5, material=steel, width=0.05, i_d=0.06, o_d=0.3, tag="Disk 1"),
    ]
    b0 = rs.BearingElement(n=0, kxx=2e7, kyy=1.5e7, kxy=4e6, kyx=-4e6, cxx=3e3, cyy=2.5e3,
                           cxy=200.0, cyx=-200.0, tag="Bearing 0")
    b1 = rs.BearingElement(n=7, kxx=1.8e7, kyy=1.2e7, kxy=-3e6, kyx=5e6, cxx=2e3, cyy=2e3,
                           tag="Bearing 1")
    return rs.Rotor(sh, disks, [b0, b1])


def lateral_modes(rotor, speed):
    evals, evecs = rotor._eigen(speed, sparse=False)
    nd = rotor.ndof
    idx = np.arange(nd)
    axial = (idx % 6 == 2) | (idx % 6 == 5)
    out = []
    for k, lam in enumerate(evals):
        if lam.imag <= 0:
            continue
        v = evecs[:nd, k]
        if np.max(np.abs(v[axial])) > 1e-6 * np.max(np.abs(v)):
            continue
        out.append([lam.real, lam.imag])
    out.sort(key=lambda r: r[1])
    return out


def lateral(mat):
    idx = [0, 1, 3, 4, 6, 7, 9, 10]
    return np.asarray(mat)[np.ix_(idx, idx)].tolist()


def main():
    rotors = {"rotor_example": rs.rotor_example(), "rotor_damped": damped(), "rotor_tapered": tapered()}
    for name, rotor in rotors.items():
        path = OUT / f"{name}.toml"
        rotor.save(path)
        again = rs.Rotor.load(path)
        modes = {
            "ross_version": rs.__version__,
            "speeds_rad_s": SPEEDS_RAD_S,
            "modes": [lateral_modes(again, w) for w in SPEEDS_RAD_S],
        }
        (OUT / f"{name}.modes.json").write_text(json.dumps(modes, indent=1))
        print(name, [len(m) for m in modes["modes"]], "lateral modes")
    elements = []
    for el in tapered().shaft_elements:
        elements.append({"tag": el.tag, "mass": lateral(el.M()), "stiffness": lateral(el.K()),
                         "gyroscopic": lateral(el.G())})
    (OUT / "elements.json").write_text(json.dumps({"ross_version": rs.__version__,
                                                   "elements": elements}, indent=1))


if __name__ == "__main__":
    main()
