//! Steady unbalance response vs speed (eq. 22 with h = Ω²·Re(u e^{iΩt})):
//! (Q(Ω) − Ω² M + iΩ P(Ω)) X = Ω² u, q(t) = Re(X e^{iΩt}), one complex LU per speed: dense
//! ([`unbalance_response`], small models and the reference) or sparse
//! ([`unbalance_response_sparse`], O(N) per speed for a banded FE rotor).
//!
//! At a probe (the x, y of a node, or the actuator bearing via J_L) the orbit
//! x = Re(X e^{iΩt}), y = Re(Y e^{iΩt}) is an ellipse: forward radius r_f = |X + iY|/2,
//! backward radius r_b = |X − iY|/2, semi-major axis r_f + r_b, semi-minor |r_f − r_b|, and
//! the major axis at angle (arg(X + iY) + arg(X̄ + iȲ))/2 from the x axis.

use super::model::RotorModel;
use super::sparse::{SparseRotor, ZSolver};
use crate::error::{Error, Result};
use crate::progress::Progress;
use faer::Mat;
use num_complex::Complex64;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The response at one speed at one probe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitPoint {
    /// Speed, Hz.
    pub speed_hz: f64,
    /// Complex amplitude X of x(t) = Re(X e^{iΩt}), m.
    pub x: Complex64,
    /// Complex amplitude Y of y(t), m.
    pub y: Complex64,
}

impl OrbitPoint {
    /// x amplitude, m (0-peak).
    pub fn x_amp_m(&self) -> f64 {
        self.x.norm()
    }
    /// x phase, degrees (x = |X| cos(Ωt + phase)).
    pub fn x_phase_deg(&self) -> f64 {
        self.x.arg().to_degrees()
    }
    /// y amplitude, m (0-peak).
    pub fn y_amp_m(&self) -> f64 {
        self.y.norm()
    }
    /// y phase, degrees.
    pub fn y_phase_deg(&self) -> f64 {
        self.y.arg().to_degrees()
    }
    fn circles(&self) -> (Complex64, Complex64) {
        let i = Complex64::new(0.0, 1.0);
        (
            (self.x + i * self.y) / 2.0,
            (self.x.conj() + i * self.y.conj()) / 2.0,
        )
    }
    /// Semi-major axis of the orbit, m.
    pub fn major_m(&self) -> f64 {
        let (a, b) = self.circles();
        a.norm() + b.norm()
    }
    /// Semi-minor axis of the orbit, m.
    pub fn minor_m(&self) -> f64 {
        let (a, b) = self.circles();
        (a.norm() - b.norm()).abs()
    }
    /// Angle of the major axis from the x axis, rad, in (−π/2, π/2]; 0 for a circular orbit
    /// (r_f or r_b below 1e-9 of r_f + r_b), where no axis exists.
    pub fn tilt_rad(&self) -> f64 {
        let (a, b) = self.circles();
        if a.norm().min(b.norm()) <= 1e-9 * (a.norm() + b.norm()) {
            return 0.0;
        }
        let mut t = (a.arg() + b.arg()) / 2.0;
        while t > PI / 2.0 {
            t -= PI;
        }
        while t <= -PI / 2.0 {
            t += PI;
        }
        t
    }
}

/// A probe: two rows mapping the coordinates to (x, y).
pub type Probe = Mat<f64>;

/// The probe of node `node`: coordinates named `x<node>` and `y<node>`.
pub fn node_probe(model: &RotorModel, node: &str) -> Result<Probe> {
    probe_from_names(model.n_dof(), |n| model.dof_index(n), node)
}

fn probe_from_names(f: usize, index: impl Fn(&str) -> Option<usize>, node: &str) -> Result<Probe> {
    let (ix, iy) = match (index(&format!("x{node}")), index(&format!("y{node}"))) {
        (Some(a), Some(b)) => (a, b),
        _ => {
            return Err(Error::invalid(
                "node",
                format!(
                    "`{node}`: the model has no coordinates `x{node}` and `y{node}` (use `bearing` for the \
                     actuator bearing x_L, y_L)"
                ),
            ))
        }
    };
    let mut p = Mat::<f64>::zeros(2, f);
    p[(0, ix)] = 1.0;
    p[(1, iy)] = 1.0;
    Ok(p)
}

/// Complex response X (f entries) at spin speed `speed_rad_s`.
pub fn response_at(model: &RotorModel, speed: impl Into<crate::units::RadPerS>) -> Result<Vec<Complex64>> {
    response_at_par(model, speed.into().0, faer::get_global_parallelism())
}

/// [`response_at`] with faer's parallelism given explicitly (the sweep passes `Par::Seq`).
fn response_at_par(model: &RotorModel, speed_rad_s: f64, par: faer::Par) -> Result<Vec<Complex64>> {
    let w = speed_rad_s;
    let z = model.dynamic_stiffness(Complex64::new(0.0, w), w);
    let f = model.n_dof();
    let rhs = Mat::<Complex64>::from_fn(f, 1, |i, _| model.unbalance[i] * (w * w));
    let x = crate::lti::dense::lu_solve(z.as_ref(), rhs.as_ref(), par);
    let out: Vec<Complex64> = (0..f).map(|i| x[(i, 0)]).collect();
    if out.iter().any(|c| !(c.re.is_finite() && c.im.is_finite())) {
        return Err(Error::numerical(
            "unbalance response",
            format!(
                "the dynamic stiffness is singular at {:.6} Hz (an undamped critical speed)",
                w / (2.0 * PI)
            ),
        ));
    }
    Ok(out)
}

/// The response at `probe` for every speed of `speeds_hz`, in parallel.
pub fn unbalance_response(
    model: &RotorModel,
    probe: &Probe,
    speeds_hz: &[f64],
    progress: &dyn Progress,
) -> Result<Vec<OrbitPoint>> {
    check_inputs(model.n_dof(), &model.unbalance, probe, speeds_hz)?;
    // Speeds in parallel; each speed's solve sequential (no nested parallelism).
    speeds_hz
        .par_iter()
        .map(|&s| {
            let x = response_at_par(model, 2.0 * PI * s, faer::Par::Seq)?;
            let row = |r: usize| -> Complex64 { (0..x.len()).map(|k| x[k] * probe[(r, k)]).sum() };
            progress.inc(1);
            Ok(OrbitPoint {
                speed_hz: s,
                x: row(0),
                y: row(1),
            })
        })
        .collect()
}

fn check_inputs(f: usize, unbalance: &[Complex64], probe: &Probe, speeds_hz: &[f64]) -> Result<()> {
    if probe.nrows() != 2 || probe.ncols() != f {
        return Err(Error::invalid("probe", format!("must be 2×{f}")));
    }
    if let Some(s) = speeds_hz.iter().find(|s| !s.is_finite() || **s < 0.0) {
        return Err(Error::invalid(
            "speeds",
            format!("{s} Hz must be finite and >= 0"),
        ));
    }
    if unbalance.iter().all(|c| c.norm() == 0.0) {
        return Err(Error::invalid(
            "unbalance",
            "the model has no unbalance (all entries are zero)",
        ));
    }
    Ok(())
}

/// As [`unbalance_response`] for a [`SparseRotor`]: one sparse complex LU of
/// Z(iΩ) = Q(Ω) − Ω²M + iΩP(Ω) per speed (exact, no reduction), the fill-reducing analysis
/// done once; speeds in parallel, each worker holding one factorisation (memory O(N) per
/// worker). Only the probe's entries of X are solved for ([`ZFactor::solve_for`]: the
/// elimination starts at the first unbalanced coordinate, the back substitution stops at the
/// probe; exact, the same values). The size guard runs first.
///
/// [`ZFactor::solve_for`]: super::sparse::ZFactor::solve_for
pub fn unbalance_response_sparse(
    model: &SparseRotor,
    probe: &Probe,
    speeds_hz: &[f64],
    progress: &dyn Progress,
) -> Result<Vec<OrbitPoint>> {
    let f = model.n_dof();
    check_inputs(f, &model.unbalance, probe, speeds_hz)?;
    super::size::check_analysis(
        f,
        model.nnz(),
        super::size::SolverPath::Sparse,
        super::size::Analysis::Unbalance {
            threads: rayon::current_num_threads(),
        },
    )?;
    let solver = ZSolver::new(model)?;
    let rows: [Vec<(usize, f64)>; 2] = [0, 1].map(|r| {
        (0..f)
            .filter(|&k| probe[(r, k)] != 0.0)
            .map(|k| (k, probe[(r, k)]))
            .collect()
    });
    let needed: Vec<usize> = rows.iter().flatten().map(|&(k, _)| k).collect();
    speeds_hz
        .par_iter()
        .map_init(
            || (None, vec![Complex64::new(0.0, 0.0); f]),
            |(lu, x), &s| {
                let w = 2.0 * PI * s;
                solver.factor_into(lu, Complex64::new(0.0, w), w, "unbalance response")?;
                let lu = lu.as_ref().expect("factor_into sets the factor");
                for (xi, u) in x.iter_mut().zip(&model.unbalance) {
                    *xi = u * (w * w);
                }
                if !lu.solve_for(x, &needed) {
                    return Err(Error::numerical(
                        "unbalance response",
                        format!(
                            "the dynamic stiffness is singular at {s:.6} Hz (an undamped critical speed)"
                        ),
                    ));
                }
                let row = |r: usize| -> Complex64 { rows[r].iter().map(|&(k, v)| x[k] * v).sum() };
                progress.inc(1);
                Ok(OrbitPoint {
                    speed_hz: s,
                    x: row(0),
                    y: row(1),
                })
            },
        )
        .collect()
}

/// The probe of node `node` of a sparse model (coordinates `x<node>`, `y<node>`).
pub fn node_probe_sparse(model: &SparseRotor, node: &str) -> Result<Probe> {
    probe_from_names(model.n_dof(), |n| model.dof_index(n), node)
}

/// The columns of the unbalance-response CSV.
pub const CSV_COLUMNS: [&str; 7] = [
    "speed_hz",
    "x_amp_m",
    "x_phase_deg",
    "y_amp_m",
    "y_phase_deg",
    "major_m",
    "major_angle_rad",
];

/// CSV with columns `speed_hz,x_amp_m,x_phase_deg,y_amp_m,y_phase_deg,major_m,major_angle_rad`
/// (`major_angle_rad`: the angle of the orbit's major axis from x, [`OrbitPoint::tilt_rad`]).
pub fn to_csv_table(points: &[OrbitPoint]) -> crate::io::CsvTable {
    let mut t = crate::io::CsvTable::new(&CSV_COLUMNS);
    for p in points {
        t.push(vec![
            p.speed_hz,
            p.x_amp_m(),
            p.x_phase_deg(),
            p.y_amp_m(),
            p.y_phase_deg(),
            p.major_m(),
            p.tilt_rad(),
        ]);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ellipse geometry against hand-worked orbits (rounding only: 1e-12).
    #[test]
    fn orbit_geometry() {
        let c = |re, im| Complex64::new(re, im);
        // in-phase x = y = cos: a line at 45°, semi-axes √2 and 0
        let p = OrbitPoint {
            speed_hz: 1.0,
            x: c(1.0, 0.0),
            y: c(1.0, 0.0),
        };
        assert!((p.tilt_rad() - PI / 4.0).abs() < 1e-12);
        assert!((p.major_m() - 2f64.sqrt()).abs() < 1e-12 && p.minor_m() < 1e-12);
        // x = 2 cos, y = sin: ellipse with major axis on x, semi-axes 2 and 1
        let p = OrbitPoint {
            speed_hz: 1.0,
            x: c(2.0, 0.0),
            y: c(0.0, -1.0),
        };
        assert!(p.tilt_rad().abs() < 1e-12);
        assert!((p.major_m() - 2.0).abs() < 1e-12 && (p.minor_m() - 1.0).abs() < 1e-12);
        // x = −sin, y = −2 sin: a line at atan(2)
        let p = OrbitPoint {
            speed_hz: 1.0,
            x: c(0.0, 1.0),
            y: c(0.0, 2.0),
        };
        assert!((p.tilt_rad() - 2f64.atan()).abs() < 1e-12);
        assert!((p.major_m() - 5f64.sqrt()).abs() < 1e-12);
    }
}
