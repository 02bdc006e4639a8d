//! The verdict on a controller design (any design method: it judges the gain, not the
//! optimiser): did the design change anything, does the loop it closes keep classical margins,
//! does the pressure feedback leave the actuator's passive damping in place, is the closed loop
//! stable over the checked speeds — with hints where a known cause fits.
//!
//! Checks and limits (each a common rule of thumb for a loop that tolerates model error):
//! - cost reduction 1 − J/J₀ ≥ 1 % (a descent that stops at once has not designed anything);
//! - gain margin ≥ 6 dB and phase margin ≥ 30° of each loop broken at a valve input with the
//!   other closed ([`super::margins`]);
//! - disk margin ≥ 0.3 of each loop and of both inputs at once (MIMO);
//! - passive damping kept: the pressure gain adds the leakage K_v·K_p to K_pq (§3.1.5), so
//!   ω_K = (K_pq + K_v K_p)/K* — a ratio to the passive ω_K below 0.1 means the feedback has
//!   cancelled the leakage that damps the chambers (the oil damper A*²/K_pq turns into a spring);
//! - closed-loop stability: max Re λ < 0 over the checked speeds;
//! - damping floor: every closed-loop mode with damped frequency up to
//!   [`DAMPING_BAND_FACTOR`] × the top checked speed has ζ ≥ [`MIN_DAMPING_RATIO`] (0.005: a
//!   resonance amplification 1/(2ζ) of at most 100). A mode just left of the imaginary axis
//!   (Re λ = −4e-8 1/s) is stable by the letter and undamped in practice; a run through the
//!   speeds excites it. Modes far above the band (an FE model's 8 kHz bending modes, which no
//!   run-up reaches) are not judged.

use super::margins::{loop_margins, LoopMargins, MarginGrid};
use super::response::{eigenvalue_sweep, least_damped_below, stability_points, LeastDamped, StabilityPoint};
use super::support::throttle_reading;
use crate::actuator::ActuatorParams;
use crate::error::Result;
use crate::rotor::RotorModel;
use crate::verdict::{Bound, Check, Hint, Verdict};
use faer::Mat;

/// Smallest relative cost reduction that counts as a design.
pub const MIN_COST_REDUCTION: f64 = 0.01;
/// Smallest gain margin, dB.
pub const MIN_GAIN_MARGIN_DB: f64 = 6.0;
/// Smallest phase margin, degrees.
pub const MIN_PHASE_MARGIN_DEG: f64 = 30.0;
/// Smallest disk margin.
pub const MIN_DISK_MARGIN: f64 = 0.3;
/// Smallest ω_K with the gain / passive ω_K.
pub const MIN_OMEGA_K_RATIO: f64 = 0.1;
/// Smallest damping ratio of the closed-loop modes in the band (amplification 1/(2ζ) ≤ 100).
pub const MIN_DAMPING_RATIO: f64 = 0.005;
/// The damping floor applies to modes up to this multiple of the top checked speed (twice the
/// running speed: synchronous and 2× excitation).
pub const DAMPING_BAND_FACTOR: f64 = 2.0;
/// Rotor models with more coordinates than this get the hint to design on a reduced model.
pub const REDUCE_HINT_DOF: usize = 12;

/// What the verdict is computed from (all cheap to obtain after a design; see
/// [`assess_design`] to compute them).
#[derive(Debug, Clone)]
pub struct DesignEvidence {
    /// Cost of the designed gain and of the start (`None` for a given gain).
    pub cost: Option<f64>,
    /// Cost of the starting gain.
    pub initial_cost: Option<f64>,
    /// Descent iterations used.
    pub iterations: usize,
    /// Loop margins at the design speed.
    pub margins: LoopMargins,
    /// ω_K with the gain / passive ω_K, per axis.
    pub omega_k_ratio: [f64; 2],
    /// The least stable point of the stability sweep.
    pub worst: Option<StabilityPoint>,
    /// Speeds checked, Hz (first, last).
    pub checked_hz: Option<(f64, f64)>,
    /// The least damped closed-loop mode up to [`DAMPING_BAND_FACTOR`] × the top checked speed.
    pub least_damped: Option<LeastDamped>,
    /// Coordinates of the rotor model.
    pub n_dof: usize,
}

/// ω_K with the gain / passive ω_K, both axes.
pub fn omega_k_ratios(actuator: &ActuatorParams, gain: &Mat<f64>) -> Result<[f64; 2]> {
    let r = |axis| -> Result<f64> {
        let t = throttle_reading(actuator, gain, axis)?;
        Ok(t.omega_k_closed_hz / t.omega_k_open_hz)
    };
    Ok([r(0)?, r(1)?])
}

/// The least stable point of a stability sweep.
pub fn least_stable(points: &[StabilityPoint]) -> Option<StabilityPoint> {
    points
        .iter()
        .copied()
        .fold(None, |b: Option<StabilityPoint>, p| match b {
            Some(bp) if bp.max_re_per_s >= p.max_re_per_s => Some(bp),
            _ => Some(p),
        })
}

/// The verdict from the evidence.
pub fn design_verdict(e: &DesignEvidence) -> Verdict {
    let mut v = Verdict::new("system design");
    if let (Some(j), Some(j0)) = (e.cost, e.initial_cost) {
        let red = if j0.is_finite() { 1.0 - j / j0 } else { 1.0 };
        v.push(Check::new(
            "cost reduction",
            red,
            Bound::AtLeast,
            MIN_COST_REDUCTION,
            format!(
                "J = {j:.4e} from {j0:.4e} at the start in {} iterations ({:+.2} %)",
                e.iterations,
                -100.0 * red
            ),
        ));
    }
    let m = &e.margins;
    let gm_db = m
        .channels
        .iter()
        .map(|c| {
            c.upper_gain_margin
                .map(|g| 20.0 * g.value.log10())
                .unwrap_or(f64::INFINITY)
        })
        .fold(f64::INFINITY, f64::min);
    v.push(Check::new(
        "gain margin (dB)",
        gm_db,
        Bound::AtLeast,
        MIN_GAIN_MARGIN_DB,
        format!(
            "smaller of the two loops at {} Hz (`inf`: no gain increase destabilises)",
            m.speed_hz
        ),
    ));
    let pm = m
        .channels
        .iter()
        .map(|c| c.phase_margin_deg.map(|p| p.value.abs()).unwrap_or(f64::INFINITY))
        .fold(f64::INFINITY, f64::min);
    v.push(Check::new(
        "phase margin (deg)",
        pm,
        Bound::AtLeast,
        MIN_PHASE_MARGIN_DEG,
        "smaller of the two loops (`inf`: no gain crossover)",
    ));
    let disk = m
        .channels
        .iter()
        .map(|c| c.disk_margin.value)
        .fold(f64::INFINITY, f64::min);
    v.push(Check::new(
        "disk margin",
        disk,
        Bound::AtLeast,
        MIN_DISK_MARGIN,
        "smaller of the two loops (simultaneous gain and phase change one loop tolerates)",
    ));
    v.push(Check::new(
        "MIMO disk margin",
        m.mimo_disk_margin.value,
        Bound::AtLeast,
        MIN_DISK_MARGIN,
        format!(
            "both valve inputs perturbed at once (worst at {:.2} Hz)",
            m.mimo_disk_margin.freq_hz
        ),
    ));
    let ratio = e.omega_k_ratio[0].min(e.omega_k_ratio[1]);
    v.push(Check::new(
        "ω_K with the gain / passive",
        ratio,
        Bound::AtLeast,
        MIN_OMEGA_K_RATIO,
        "the pressure gain's added leakage K_v·K_p against the valve's K_pq: below 0.1 the feedback cancels the leakage that gives the chambers their passive damping",
    ));
    if let Some(w) = e.worst {
        let (a, b) = e.checked_hz.unwrap_or((w.speed_hz, w.speed_hz));
        v.push(Check::new(
            "closed-loop max Re λ (1/s)",
            w.max_re_per_s,
            Bound::AtMost,
            0.0,
            format!("least stable over {a}–{b} Hz at {} Hz", w.speed_hz),
        ));
        if let Some(c) = damping_check(e.least_damped, b) {
            v.push(c);
        }
    }
    if !v.passed() {
        if e.n_dof > REDUCE_HINT_DOF {
            v.hint(Hint::about(
                "reduced_model",
                format!(
                    "the rotor model has {} coordinates: design on a reduced model (modal reduction to a few modes with static correction) and check the gain on the full model (loop margins, stability sweep)",
                    e.n_dof
                ),
            ));
        }
        if e.iterations <= 3 || v.checks.iter().any(|c| c.name == "cost reduction" && !c.pass) {
            v.hint(Hint::about(
                "start_gain",
                "the descent stopped almost at once: give it another starting gain (e.g. one designed on the reduced model or at another speed)",
            ));
        }
    }
    v
}

/// The damping-floor check (module docs) on the least damped mode up to
/// [`DAMPING_BAND_FACTOR`] × `top_speed_hz`; `None` when no mode lies in that band.
pub fn damping_check(least: Option<LeastDamped>, top_speed_hz: f64) -> Option<Check> {
    least.map(|l| {
        Check::new(
            "closed-loop min damping ratio",
            l.damping_ratio,
            Bound::AtLeast,
            MIN_DAMPING_RATIO,
            format!(
                "the least damped mode up to {} Hz ({DAMPING_BAND_FACTOR}× the top checked speed): {:.2} Hz at {} Hz rotor speed (amplification 1/(2ζ) = {:.3e}); below the floor it is practically undamped",
                DAMPING_BAND_FACTOR * top_speed_hz,
                l.freq_hz,
                l.speed_hz,
                0.5 / l.damping_ratio.max(f64::MIN_POSITIVE)
            ),
        )
    })
}

/// Compute the evidence for `gain` (margins at `speed_hz`, stability over `check_speeds_hz`)
/// and judge it.
pub fn assess_design(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    design: &super::control::StaticGain,
    speed_hz: f64,
    check_speeds_hz: &[f64],
) -> Result<(Verdict, DesignEvidence)> {
    let margins = loop_margins(rotor, actuator, &design.gain, speed_hz, &MarginGrid::default())?;
    let ev = eigenvalue_sweep(rotor, actuator, Some(&design.gain), check_speeds_hz)?;
    let sweep = stability_points(check_speeds_hz, &ev);
    let top = check_speeds_hz.iter().copied().fold(0.0, f64::max);
    let e = DesignEvidence {
        cost: design.cost,
        initial_cost: design.initial_cost,
        iterations: design.iterations,
        margins,
        omega_k_ratio: omega_k_ratios(actuator, &design.gain)?,
        worst: least_stable(&sweep),
        checked_hz: check_speeds_hz
            .first()
            .zip(check_speeds_hz.last())
            .map(|(a, b)| (*a, *b)),
        least_damped: least_damped_below(check_speeds_hz, &ev, DAMPING_BAND_FACTOR * top),
        n_dof: rotor.n_dof(),
    };
    Ok((design_verdict(&e), e))
}
