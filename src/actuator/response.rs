//! Frequency response of the actuator on the test rig: x_L/U_V and ΔP_V/U_V (eq. 16–17, Fig. 7),
//! and the characteristic frequencies read off the computed curves.

use super::chamber::{actuator_state_space, ActuatorOutputs};
use super::params::ActuatorParams;
use super::transfer::{f_p, f_x, s_of_hz, ModelKind};
use crate::error::{Error, Result};
use crate::io::CsvTable;
use crate::large_alloc::vec_with_capacity_huge;
use crate::lti::freq_response::{tracked_phase_deg, FreqResponseEvaluator};
use num_complex::Complex64;
use std::mem::MaybeUninit;

/// How the frequency response is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodeRoute {
    /// Closed-form eq. 16–17.
    ClosedForm,
    /// State-space model of eq. 13/14 through the Hessenberg frequency-response solver.
    StateSpace,
}

/// x_L/U_V and ΔP_V/U_V at a list of frequencies, with continuous phases.
#[derive(Debug, Clone)]
pub struct BodeTable {
    /// Frequencies, Hz, as requested.
    pub freqs_hz: Vec<f64>,
    /// x_L/U_V, m/V.
    pub x: Vec<Complex64>,
    /// ΔP_V/U_V, Pa/V.
    pub p: Vec<Complex64>,
    /// Phase of x_L/U_V, degrees, unwrapped from ~0° at low frequency.
    pub x_phase_deg: Vec<f64>,
    /// Phase of ΔP_V/U_V, degrees, unwrapped from ~0° at low frequency.
    pub p_phase_deg: Vec<f64>,
}

/// The CSV header of [`BodeTable::to_csv`].
pub const BODE_HEADER: [&str; 5] = [
    "freq_hz",
    "x_mag_m_per_v",
    "x_phase_deg",
    "p_mag_pa_per_v",
    "p_phase_deg",
];

impl BodeTable {
    /// As a CSV table with the header [`BODE_HEADER`].
    pub fn to_csv(&self) -> CsvTable {
        let mut t = CsvTable::new(&BODE_HEADER);
        for k in 0..self.freqs_hz.len() {
            t.push(vec![
                self.freqs_hz[k],
                self.x[k].norm(),
                self.x_phase_deg[k],
                self.p[k].norm(),
                self.p_phase_deg[k],
            ]);
        }
        t
    }
}

/// Frequencies per rayon task of [`closed_form_response`]: 4096 points take ~0.1 ms, enough to
/// pay for the dispatch (a few µs) and few enough to spread 10⁴ points over the cores.
const CLOSED_FORM_CHUNK: usize = 4096;

/// x_L/U_V (eq. 16) and ΔP_V/U_V (eq. 17) at `freqs_hz` (Hz) by the closed form, in parallel
/// chunks of frequencies. With s = iω the arithmetic is real: the valve denominator of eq. 1,
/// `(1 − ω²/ω_v²) + i·2ξ_v ω/ω_v`, times the characteristic polynomial of eq. 16,
/// `(c_L − m ω²) + i·(d_L − C_K m ω²)·ω`, is one complex product D, then
/// `F_x = b·D̄/|D|²` (one real division per point) and `F_P = (c_L − m ω²)/A* · F_x` (real
/// factor). The same formulas as [`f_x`]/[`f_p`] in another association: they agree to a few
/// ulps (the test holds them to 1e-14; `c_L − m ω²` is rounded as there, which matters at the
/// ω_β notch where it cancels). No checks here: [`bode`] validates the parameters and
/// frequencies.
///
/// The two output vectors are allocated by [`crate::large_alloc::vec_with_capacity_huge`]
/// (advised for 2 MiB pages before the first write, as numpy advises its arrays) and filled in
/// place by the same chunk loop as [`closed_form_response_into`]: at 10⁶ points the 4 KiB page
/// faults of fresh memory cost ~35 ms against ~3 ms of arithmetic; with huge pages the call
/// took 7.9 ms (criterion median, one thread, 2026-12-22; the first one or two calls of a
/// process take 10–50 ms while the kernel assembles the huge pages).
pub fn closed_form_response(
    p: &ActuatorParams,
    kind: ModelKind,
    freqs_hz: &[f64],
) -> (Vec<Complex64>, Vec<Complex64>) {
    let one = point_fn(p, kind);
    if freqs_hz.len() <= CLOSED_FORM_CHUNK {
        return freqs_hz.iter().map(|&f| one(f)).unzip();
    }
    // Fresh outputs advised for 2 MiB pages before the first write (crate::large_alloc: the
    // 4 KiB page faults of 2 × 16 MB cost several times the arithmetic), filled in place by
    // the same chunk loop as closed_form_response_into.
    let n = freqs_hz.len();
    let (mut x, mut pr) = (vec_with_capacity_huge(n), vec_with_capacity_huge(n));
    fill_chunks(
        &one,
        freqs_hz,
        &mut x.spare_capacity_mut()[..n],
        &mut pr.spare_capacity_mut()[..n],
        |slot: &mut MaybeUninit<Complex64>, v| {
            slot.write(v);
        },
    );
    // SAFETY: both vectors have capacity ≥ n (vec_with_capacity_huge(n)), and fill_chunks wrote
    // every one of the first n slots of each: the zipped chunks of `freqs_hz` (length n) and of
    // the two n-slot spare-capacity slices cover the same indices, and the closure writes each
    // slot it is given exactly once.
    unsafe {
        x.set_len(n);
        pr.set_len(n);
    }
    (x, pr)
}

/// [`closed_form_response`] into caller-provided buffers (`x_out`, `p_out`, each as long as
/// `freqs_hz`), for callers that evaluate again and again: a reused buffer has no page faults
/// and no zeroing by the kernel left (2.7 ms for 10⁶ points on one thread, against 7.9 ms into
/// fresh huge-page vectors). Buffers of another length are refused.
pub fn closed_form_response_into(
    p: &ActuatorParams,
    kind: ModelKind,
    freqs_hz: &[f64],
    x_out: &mut [Complex64],
    p_out: &mut [Complex64],
) -> Result<()> {
    if x_out.len() != freqs_hz.len() || p_out.len() != freqs_hz.len() {
        return Err(Error::invalid(
            "closed-form output buffers",
            format!(
                "{} and {} entries for {} frequencies (must be equal)",
                x_out.len(),
                p_out.len(),
                freqs_hz.len()
            ),
        ));
    }
    let one = point_fn(p, kind);
    fill_chunks(&one, freqs_hz, x_out, p_out, |slot: &mut Complex64, v| *slot = v);
    Ok(())
}

/// The closed form at one frequency (Hz): (x_L/U_V, ΔP_V/U_V).
fn point_fn(p: &ActuatorParams, kind: ModelKind) -> impl Fn(f64) -> (Complex64, Complex64) + Sync {
    let (b, m, c_l, d_l) = (p.b_n_per_v(), p.mass_kg, p.c_l_n_per_m, p.d_l_ns_per_m());
    let ckm = p.c_k_s() * m;
    let (c1, c2) = match kind {
        ModelKind::Full => (
            2.0 * p.xi_v / p.omega_v_rad_s,
            1.0 / (p.omega_v_rad_s * p.omega_v_rad_s),
        ),
        ModelKind::Simplified => (0.0, 0.0),
    };
    let inv_a = 1.0 / p.a_star_m2;
    move |f: f64| {
        let w = 2.0 * std::f64::consts::PI * f;
        let w2 = w * w;
        let (vr, vi) = (1.0 - c2 * w2, c1 * w);
        // (m ω)·ω, not m·ω²: the rounding of f_x's Horner form, which matters in the
        // cancellation c_L − m ω² at the ω_β notch.
        let (dr, di) = (c_l - (m * w) * w, (d_l - (ckm * w) * w) * w);
        let (er, ei) = (vr * dr - vi * di, vr * di + vi * dr);
        let k = b / (er * er + ei * ei);
        let x = Complex64::new(k * er, -k * ei);
        (x, x * (dr * inv_a))
    }
}

/// The closed form at `freqs_hz` into the slots `x` and `pr` (each as long as `freqs_hz`), in
/// rayon chunks of [`CLOSED_FORM_CHUNK`]; `put` stores a value in a slot (plain or
/// uninitialised memory).
fn fill_chunks<F, S, P>(one: &F, freqs_hz: &[f64], x: &mut [S], pr: &mut [S], put: P)
where
    F: Fn(f64) -> (Complex64, Complex64) + Sync,
    S: Send,
    P: Fn(&mut S, Complex64) + Sync,
{
    use rayon::prelude::*;
    debug_assert!(x.len() == freqs_hz.len() && pr.len() == freqs_hz.len());
    freqs_hz
        .par_chunks(CLOSED_FORM_CHUNK)
        .zip(x.par_chunks_mut(CLOSED_FORM_CHUNK))
        .zip(pr.par_chunks_mut(CLOSED_FORM_CHUNK))
        .for_each(|((fs, xs), ps)| {
            for ((&f, xo), po) in fs.iter().zip(xs).zip(ps) {
                let (a, b) = one(f);
                put(xo, a);
                put(po, b);
            }
        });
}

fn eval_route(
    p: &ActuatorParams,
    kind: ModelKind,
    route: BodeRoute,
    evaluator: Option<&FreqResponseEvaluator>,
    freqs_hz: &[f64],
) -> Result<(Vec<Complex64>, Vec<Complex64>)> {
    match route {
        BodeRoute::ClosedForm => Ok(closed_form_response(p, kind, freqs_hz)),
        BodeRoute::StateSpace => {
            let ev = evaluator.expect("evaluator built for the state-space route");
            let fr = ev.eval_hz(freqs_hz)?;
            Ok((
                fr.series(ActuatorOutputs::X_L, 0),
                fr.series(ActuatorOutputs::DP_V, 0),
            ))
        }
    }
}

/// Bode data of x_L/U_V and ΔP_V/U_V at `freqs_hz` for the given model and route.
///
/// Frequencies must be finite and > 0 Hz. Phases are tracked continuously from a frequency
/// far below the low-frequency cut-off c_L/d_L, where both phases are 0°.
pub fn bode(p: &ActuatorParams, kind: ModelKind, route: BodeRoute, freqs_hz: &[f64]) -> Result<BodeTable> {
    p.validate()?;
    if freqs_hz.is_empty() {
        return Err(Error::invalid("frequencies", "the list is empty"));
    }
    if let Some(f) = freqs_hz.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(Error::out_of_range(
            "frequency (Hz)",
            *f,
            "must be finite and > 0",
        ));
    }
    let evaluator = match route {
        BodeRoute::StateSpace => Some(FreqResponseEvaluator::new(&actuator_state_space(p, kind)?)),
        BodeRoute::ClosedForm => None,
    };
    let (x, pr) = eval_route(p, kind, route, evaluator.as_ref(), freqs_hz)?;
    // Phase anchoring uses the closed form (cheap, exact) whichever route computed the values.
    let anchor_hz = p.cutoff_rad_s() / (2.0 * std::f64::consts::PI) * 1e-4;
    let x_phase_deg = tracked_phase_deg(freqs_hz, anchor_hz, |fs| {
        eval_route(p, kind, route, evaluator.as_ref(), fs).map(|r| r.0)
    })?;
    let p_phase_deg = tracked_phase_deg(freqs_hz, anchor_hz, |fs| {
        eval_route(p, kind, route, evaluator.as_ref(), fs).map(|r| r.1)
    })?;
    Ok(BodeTable {
        freqs_hz: freqs_hz.to_vec(),
        x,
        p: pr,
        x_phase_deg,
        p_phase_deg,
    })
}

pub use crate::lti::freq_response::log_space_hz;

/// Characteristic frequencies located numerically on the computed responses (not from the
/// formulas of eq. 19/21), for checking the paper's statements.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FoundFrequencies {
    /// Frequency of the maximum of |F_x| above 100 Hz (the ω_α resonance), Hz.
    pub x_peak_hz: f64,
    /// Frequency of the minimum of |F_P| between 10 Hz and 250 Hz (the ω_β notch), Hz.
    pub p_notch_hz: f64,
    /// Frequency where |F_x| has fallen to 1/√2 of its static value (the −3 dB cut-off), Hz.
    pub x_minus3db_hz: f64,
}

/// Golden-section search for the maximum of `g` on `[a, b]` (unimodal there).
fn golden_max(mut a: f64, mut b: f64, g: impl Fn(f64) -> f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut gc, mut gd) = (g(c), g(d));
    while (b - a).abs() > 1e-12 * b.abs().max(1.0) {
        if gc > gd {
            b = d;
            d = c;
            gd = gc;
            c = b - r * (b - a);
            gc = g(c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + r * (b - a);
            gd = g(d);
        }
    }
    0.5 * (a + b)
}

/// Locate the peak of |F_x| above 100 Hz, the notch of |F_P| and the −3 dB frequency of |F_x|
/// on the closed-form curves: a coarse log grid brackets each extremum, golden-section search
/// refines it to 1e-12 relative.
pub fn find_characteristic_frequencies(p: &ActuatorParams, kind: ModelKind) -> FoundFrequencies {
    let bracket_refine = |lo: f64, hi: f64, g: &dyn Fn(f64) -> f64| {
        let n = 2000;
        let grid: Vec<f64> = (0..=n)
            .map(|k| lo * (hi / lo).powf(k as f64 / n as f64))
            .collect();
        let (imax, _) = grid
            .iter()
            .enumerate()
            .map(|(i, &f)| (i, g(f)))
            .fold((0, f64::NEG_INFINITY), |acc, v| if v.1 > acc.1 { v } else { acc });
        let a = grid[imax.saturating_sub(1)];
        let b = grid[(imax + 1).min(n)];
        golden_max(a, b, g)
    };
    let x_peak_hz = bracket_refine(100.0, 2000.0, &|f| f_x(p, kind, s_of_hz(f)).norm());
    let p_notch_hz = bracket_refine(10.0, 250.0, &|f| -f_p(p, kind, s_of_hz(f)).norm());
    // −3 dB: bisection on |F_x(f)| − |F_x(0)|/√2 between 1e-3·cut-off and 100 Hz.
    let target = p.static_gain_m_per_v() / 2f64.sqrt();
    let (mut a, mut b) = (1e-3_f64, 100.0_f64);
    for _ in 0..200 {
        let mid = (a * b).sqrt();
        if f_x(p, kind, s_of_hz(mid)).norm() > target {
            a = mid;
        } else {
            b = mid;
        }
    }
    FoundFrequencies {
        x_peak_hz,
        p_notch_hz,
        x_minus3db_hz: (a * b).sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_closed_form_equals_the_pointwise_formulas() {
        // 3 full chunks and a ragged one (parallel path), and a short list (serial path), over
        // 6 decades through the valve, ω_α and ω_β features. Same formulas, other association
        // (real arithmetic, one division): a few ulps apart; 1e-14 relative allows ~50 ulps.
        // Near the ω_β notch both sides compute c_L − m ω² in the same order, so the relative
        // error of F_P does not grow there.
        let p = ActuatorParams::paper_fig6();
        for n in [3 * CLOSED_FORM_CHUNK + 17, 10] {
            let freqs = log_space_hz(0.01, 1e4, n).unwrap();
            for kind in [ModelKind::Full, ModelKind::Simplified] {
                let (x, pr) = closed_form_response(&p, kind, &freqs);
                assert_eq!(x.len(), n);
                for (k, &f) in freqs.iter().enumerate() {
                    let s = s_of_hz(f);
                    let (fx, fp) = (f_x(&p, kind, s), f_p(&p, kind, s));
                    assert!((x[k] - fx).norm() <= 1e-14 * fx.norm(), "x at {f} Hz");
                    assert!((pr[k] - fp).norm() <= 1e-14 * fp.norm(), "p at {f} Hz");
                }
            }
        }
    }

    #[test]
    fn into_buffers_equal_the_allocating_form_and_refuse_other_lengths() {
        // 2 chunks and a ragged one; 300 000 points (4.8 MB per output: the huge-page advice
        // of crate::large_alloc applies).
        let p = ActuatorParams::paper_fig6();
        let zero = Complex64::new(0.0, 0.0);
        let mut pb = Vec::new();
        for n in [2 * CLOSED_FORM_CHUNK + 5, 300_000] {
            let freqs = log_space_hz(0.1, 2000.0, n).unwrap();
            let (x, pr) = closed_form_response(&p, ModelKind::Full, &freqs);
            let mut xb = vec![zero; n];
            pb = vec![zero; n];
            closed_form_response_into(&p, ModelKind::Full, &freqs, &mut xb, &mut pb).unwrap();
            assert_eq!((x.len(), pr.len()), (n, n));
            assert_eq!((&x, &pr), (&xb, &pb), "bit for bit: the same point function");
        }
        let mut short = vec![zero; 3];
        let freqs = log_space_hz(0.1, 2000.0, pb.len()).unwrap();
        let err = closed_form_response_into(&p, ModelKind::Full, &freqs, &mut short, &mut pb).unwrap_err();
        assert!(err.to_string().contains("3 and"), "{err}");
    }
}
