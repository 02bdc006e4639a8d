//! How accurate a simulation is: the global error of its outputs, estimated by repeating the run
//! at a tighter tolerance (rtol/100) and taking the largest difference of x_L and ΔP_V as a
//! fraction of their peaks. The integrator's own error control is local (per step); the error
//! that reaches the output accumulates over the run and is typically 10–2000× rtol (on the
//! 50 Hz, 1 V sine: 2.4e-3 of the peak ΔP_V at rtol 1e-6, 5.1e-5 at 1e-8). The reference run
//! is ~100^(1/5) ≈ 2.5× more steps for the fifth-order method, so its own error is ~1 % of
//! the estimate's.

use super::actuator::ActuatorRun;
use crate::error::Result;
use crate::io::CsvTable;
use crate::verdict::{Bound, Check, Hint, Verdict};

/// Relative tolerance that meets [`ERROR_LIMIT`] on the 50 Hz sine (measured 5.1e-5).
pub const DEFAULT_RTOL: f64 = 1e-8;
/// Largest acceptable output error, as a fraction of the output's peak.
pub const ERROR_LIMIT: f64 = 1e-4;
/// Tightest reference tolerance (the solver's floor).
const MIN_RTOL: f64 = 1e-13;

/// The estimated error of a run's outputs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Accuracy {
    /// Tolerance of the run judged.
    pub rtol: f64,
    /// Tolerance of the reference run.
    pub reference_rtol: f64,
    /// max |x_L − x_L,ref| / max |x_L,ref|.
    pub x_error_of_peak: f64,
    /// max |ΔP_V − ΔP_V,ref| / max |ΔP_V,ref|.
    pub p_error_of_peak: f64,
}

/// Largest difference of column `name` between `run` and `reference`, as a fraction of the
/// reference's peak (the absolute difference when the peak is 0).
fn error_of_peak(run: &CsvTable, reference: &CsvTable, name: &str) -> f64 {
    let (x, y) = (
        run.column(name).unwrap_or_default(),
        reference.column(name).unwrap_or_default(),
    );
    let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = x.iter().zip(&y).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    if peak > 0.0 {
        err / peak
    } else {
        err
    }
}

impl Accuracy {
    /// Compare `run` (made at `rtol`) with `reference` (made at `reference_rtol`).
    pub fn compare(run: &ActuatorRun, rtol: f64, reference: &ActuatorRun, reference_rtol: f64) -> Self {
        Accuracy {
            rtol,
            reference_rtol,
            x_error_of_peak: error_of_peak(&run.table, &reference.table, "x_m"),
            p_error_of_peak: error_of_peak(&run.table, &reference.table, "p_pa"),
        }
    }

    /// The verdict: each output's error against [`ERROR_LIMIT`] of its peak.
    pub fn verdict(&self) -> Verdict {
        let mut v = Verdict::new("simulation accuracy");
        for (name, e) in [
            ("x_L error / peak", self.x_error_of_peak),
            ("ΔP_V error / peak", self.p_error_of_peak),
        ] {
            v.push(Check::new(
                name,
                e,
                Bound::AtMost,
                ERROR_LIMIT,
                format!(
                    "largest difference from a run at rtol {:e}, as a fraction of the peak",
                    self.reference_rtol
                ),
            ));
        }
        if !v.passed() {
            v.hint(Hint::about(
                "rtol",
                format!(
                    "the relative tolerance {:e} is too loose for this run ({DEFAULT_RTOL:e} meets {ERROR_LIMIT:e} of the peak on a 50 Hz sine)",
                    self.rtol
                ),
            ));
        }
        v
    }
}

/// The error of `run` (made at `rtol`), estimated against a second run at rtol/100 (at least
/// 1e-13) made by `rerun(rtol)` — e.g. `|tol| simulate_actuator(p, nl, model, input, t, tol,
/// &NoProgress)` with the run's own arguments.
pub fn estimate_accuracy(
    run: &ActuatorRun,
    rtol: f64,
    rerun: impl Fn(f64) -> Result<ActuatorRun>,
) -> Result<Accuracy> {
    let tight = (rtol / 100.0).max(MIN_RTOL);
    Ok(Accuracy::compare(run, rtol, &rerun(tight)?, tight))
}

#[cfg(test)]
mod tests {
    use super::super::actuator::{simulate_actuator, SimModel};
    use super::super::Signal;
    use super::*;
    use crate::actuator::nonlinear::NonlinearParams;
    use crate::actuator::ActuatorParams;
    use crate::progress::NoProgress;

    #[test]
    fn the_estimate_matches_the_error_against_a_much_tighter_run() {
        // 20 ms of a 50 Hz sine on the linear model: the estimate (reference rtol/100) is
        // within a factor 2 of the error against rtol 1e-12.
        let p = ActuatorParams::paper_fig6();
        let nl = NonlinearParams::assumed_defaults();
        let sig = Signal::Sine {
            amplitude: 1.0,
            freq_hz: 50.0,
        };
        let t: Vec<f64> = (0..=200).map(|k| 1e-4 * k as f64).collect();
        let run = simulate_actuator(&p, &nl, SimModel::Linear, &sig, &t, 1e-6, &NoProgress).unwrap();
        let est = estimate_accuracy(&run, 1e-6, |tol| {
            simulate_actuator(&p, &nl, SimModel::Linear, &sig, &t, tol, &NoProgress)
        })
        .unwrap();
        let truth_run = simulate_actuator(&p, &nl, SimModel::Linear, &sig, &t, 1e-12, &NoProgress).unwrap();
        let truth = Accuracy::compare(&run, 1e-6, &truth_run, 1e-12);
        let (e, t) = (est.p_error_of_peak, truth.p_error_of_peak);
        assert!(e > 0.5 * t && e < 2.0 * t, "estimate {e:e} vs {t:e}");
        assert!(!est.verdict().passed() || e <= ERROR_LIMIT);
    }
}
