//! Loop margins (`lti::margins`, `system::margins`): textbook loops with closed-form margins,
//! and — second method — the coupled loop's gain margins checked by closing the loop with the
//! gain scaled by the margin (a closed-loop eigenvalue must sit on the imaginary axis at the
//! phase-crossover frequency).

use hydrorotor::actuator::ActuatorParams;
use hydrorotor::lti::margins::{disk_gain_range, disk_phase_deg, sigma_max_2x2, siso_margins};
use hydrorotor::system::control::{design_output_feedback, DesignWeights};
use hydrorotor::system::coupled::CoupledSystem;
use hydrorotor::system::example::default_rotor_two_mode;
use hydrorotor::system::margins::{loop_margins, MarginGrid};
use num_complex::Complex64;
use std::f64::consts::TAU;

fn log_grid(lo_hz: f64, hi_hz: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo_hz * (hi_hz / lo_hz).powf(i as f64 / (n - 1) as f64))
        .collect()
}

fn margins_of(l: impl Fn(Complex64) -> Complex64, freqs: &[f64]) -> hydrorotor::lti::margins::SisoMargins {
    let s = |f: f64| Complex64::new(0.0, TAU * f);
    let values: Vec<Complex64> = freqs.iter().map(|&f| l(s(f))).collect();
    siso_margins(freqs, &values, &|f| Ok(l(s(f)))).unwrap()
}

#[test]
fn third_order_type_one_loop_has_its_textbook_margins() {
    // L = K/(s(s+1)(s+2)), K = 2. Phase crossover where ω² = 2: GM = 6/K = 3 at √2 rad/s.
    // Gain crossover: ω²(ω²+1)(ω²+4) = K², a cubic in x = ω² solved here by Newton;
    // PM = 180° − 90° − atan ω − atan(ω/2).
    let k = 2.0;
    let l = |s: Complex64| k / (s * (s + 1.0) * (s + 2.0));
    let m = margins_of(l, &log_grid(1e-3, 1e2, 500));
    let gm = m.upper_gain_margin.unwrap();
    assert!((gm.value - 3.0).abs() < 1e-9, "{gm:?}");
    assert!(
        (gm.freq_hz - 2f64.sqrt() / TAU).abs() < 1e-9 * gm.freq_hz,
        "{gm:?}"
    );
    assert!(m.lower_gain_margin.is_none());
    let mut x: f64 = 1.0;
    for _ in 0..60 {
        let p = x * x * x + 5.0 * x * x + 4.0 * x - k * k;
        let dp = 3.0 * x * x + 10.0 * x + 4.0;
        x -= p / dp;
    }
    let wc = x.sqrt();
    let pm = 90.0 - wc.atan().to_degrees() - (wc / 2.0).atan().to_degrees();
    let got = m.phase_margin_deg.unwrap();
    assert_eq!(m.phase_margins_deg.len(), 1);
    // Bisection to 1e-12 in frequency: the margin is good to ~1e-10 degrees.
    assert!((got.value - pm).abs() < 1e-8, "{} vs {pm}", got.value);
    assert!((got.freq_hz - wc / TAU).abs() < 1e-10 * got.freq_hz);
    // The disk margin is at most what the gain and phase margins allow alone.
    let a = m.disk_margin.value;
    let (lo, hi) = disk_gain_range(a);
    assert!(hi <= 3.0 + 1e-9 && lo > 0.0 && disk_phase_deg(a) <= pm + 1e-9);
    // The refined extremum is at least the best of a 100× finer grid, and close to it.
    let fine = log_grid(1e-3, 1e2, 50_000);
    let brute = fine
        .iter()
        .map(|&f| {
            let s = Complex64::new(0.0, TAU * f);
            (1.0 / (1.0 + l(s)) - 0.5).norm()
        })
        .fold(0.0, f64::max);
    assert!(
        1.0 / a >= brute * (1.0 - 1e-12) && 1.0 / a <= brute * (1.0 + 1e-6),
        "{} vs {brute}",
        1.0 / a
    );
}

#[test]
fn integrator_and_static_loops_have_closed_form_disk_margins() {
    // L = k/s: |S − ½| = ½|(s − k)/(s + k)| = ½ at every ω, so α = 2 (gain margin ∞, 90°).
    let m = margins_of(|s| 30.0 / s, &log_grid(0.01, 100.0, 300));
    assert!((m.disk_margin.value - 2.0).abs() < 1e-12);
    assert!(m.gain_margins.is_empty() && m.upper_gain_margin.is_none());
    assert!((m.phase_margin_deg.unwrap().value - 90.0).abs() < 1e-9);
    assert!((m.phase_margin_deg.unwrap().freq_hz - 30.0 / TAU).abs() < 1e-9);
    // L = k constant: S − ½ = (1 − k)/(2(1 + k)), α = 2(1 + k)/|1 − k| = 6 for k = ½; M_s = 1/(1+k).
    let m = margins_of(|_| Complex64::new(0.5, 0.0), &log_grid(1.0, 10.0, 10));
    assert!((m.disk_margin.value - 6.0).abs() < 1e-12);
    assert!((m.sensitivity_peak.value - 1.0 / 1.5).abs() < 1e-12);
    assert!(m.phase_margin_deg.is_none());
    // The disk ↔ gain/phase conversions (Seiler et al. 2020, eq. for σ = 0).
    assert_eq!(disk_gain_range(2.0), (0.0, f64::INFINITY));
    let (lo, hi) = disk_gain_range(0.5);
    assert!((lo - 0.6).abs() < 1e-15 && (hi - 5.0 / 3.0).abs() < 1e-15);
    assert!((disk_phase_deg(0.5) - 2.0 * 0.25f64.atan().to_degrees()).abs() < 1e-12);
    // σ̄ of a 2×2 complex matrix: a diagonal one and a rank-one one.
    let c = |r: f64, i: f64| Complex64::new(r, i);
    assert!((sigma_max_2x2([[c(3.0, 0.0), c(0.0, 0.0)], [c(0.0, 0.0), c(0.0, -4.0)]]) - 4.0).abs() < 1e-14);
    // u vᴴ with |u| = √2, |v| = √5: σ̄ = √10.
    let r1 = [
        [c(1.0, 0.0) * c(1.0, 0.0), c(1.0, 0.0) * c(2.0, 0.0)],
        [c(0.0, 1.0), c(0.0, 1.0) * c(2.0, 0.0)],
    ];
    assert!((sigma_max_2x2(r1) - 10f64.sqrt()).abs() < 1e-14);
}

#[test]
fn bad_grids_are_refused() {
    let l = [Complex64::new(1.0, 0.0); 3];
    let ok = |_f: f64| Ok(Complex64::new(1.0, 0.0));
    for grid in [
        vec![1.0, 2.0],
        vec![1.0, 1.0, 2.0],
        vec![0.0, 1.0, 2.0],
        vec![1.0, f64::NAN, 2.0],
    ] {
        assert!(siso_margins(&grid, &l, &ok).is_err(), "{grid:?}");
    }
    let nan = [Complex64::new(f64::NAN, 0.0); 3];
    assert!(siso_margins(&[1.0, 2.0, 3.0], &nan, &ok).is_err());
}

#[test]
fn coupled_loop_gain_margins_put_a_closed_loop_pole_on_the_axis() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let g = design_output_feedback(&ex.rotor, &act, 100.0, &DesignWeights::default(), None).unwrap();
    let speed_hz = 100.0;
    let m = loop_margins(&ex.rotor, &act, &g.gain, speed_hz, &MarginGrid::default()).unwrap();
    assert!(m.closed_loop_max_re_per_s < 0.0);
    let cs = CoupledSystem::new(&ex.rotor, &act, hydrorotor::units::Hz(speed_hz), &[]).unwrap();
    let mut checked = 0;
    for (ch, cm) in m.channels.iter().enumerate() {
        assert!(!cm.gain_margins.is_empty(), "channel {ch}: no phase crossover");
        for gmar in &cm.gain_margins {
            // Scale this channel's row of K by the margin: (A − B K' C) has an eigenvalue at
            // i·2π·f_pc.
            let mut k = g.gain.clone();
            for c in 0..6 {
                k[(ch, c)] *= gmar.value;
            }
            let a = cs.closed_loop_a(&k).unwrap();
            let ev = hydrorotor::system::response::balanced_eigenvalues(&a).unwrap();
            let w = TAU * gmar.freq_hz;
            let d = ev
                .iter()
                .map(|l| (l - Complex64::new(0.0, w)).norm() / w)
                .fold(f64::INFINITY, f64::min);
            // 1e-9: the crossing is refined to 1e-12 in frequency and the eigenvalues of the
            // balanced 18-state matrix are good to ~1e-12; observed ≤ 3.4e-13.
            assert!(
                d < 1e-9,
                "channel {ch}, GM {gmar:?}: nearest eigenvalue {d:e} away"
            );
            checked += 1;
        }
        // A single-channel perturbation is a special case of the full block: the MIMO disk
        // margin cannot exceed a channel's own.
        assert!(m.mimo_disk_margin.value <= cm.disk_margin.value * (1.0 + 1e-9));
    }
    assert!(checked >= 2);
    // The designed gain: both channels alike (the rotor is axisymmetric), upper GM > 2 (6 dB),
    // PM > 30°, a disk margin tolerating ±30° — the usual minimum requirements.
    for cm in &m.channels {
        assert!(cm.upper_gain_margin.unwrap().value > 2.0);
        assert!(cm.phase_margin_deg.unwrap().value.abs() > 30.0);
        assert!(disk_phase_deg(cm.disk_margin.value) > 30.0);
    }
}

#[test]
fn adaptive_sampling_finds_the_crossings_of_a_sharp_resonance() {
    // L = k ωn²/(s² + 2ζωn s + ωn²), k = 0.01, ζ = 10⁻³, fn = 50 Hz: |L| = 1 on both flanks of
    // the peak (|L|max = k/(2ζ) = 5), at the roots x = ω² of
    // x² − 2ωn²(1 − 2ζ²) x + ωn⁴(1 − k²) = 0, ±0.5 % around fn. 20 initial log-spaced points
    // over 0.1 Hz–1 kHz are 62 % apart; the refinement must find both crossings.
    use hydrorotor::lti::margins::adaptive_samples;
    let (k, z, wn) = (0.01, 1e-3, TAU * 50.0);
    let l = move |f: f64| {
        let s = Complex64::new(0.0, TAU * f);
        k * wn * wn / (s * s + 2.0 * z * wn * s + wn * wn)
    };
    let (f, v) = adaptive_samples(
        0.1,
        1000.0,
        20,
        100_000,
        &|fs: &[f64]| Ok(fs.iter().map(|&x| l(x)).collect()),
        &|v: &Complex64| vec![*v],
    )
    .unwrap();
    assert!(f.windows(2).all(|w| w[1] > w[0]));
    assert!(f.len() < 2000, "{} samples", f.len());
    let m = siso_margins(&f, &v, &|x| Ok(l(x))).unwrap();
    let b = 2.0 * wn * wn * (1.0 - 2.0 * z * z);
    let c = wn.powi(4) * (1.0 - k * k);
    let disc = (b * b - 4.0 * c).sqrt();
    let expect = [((b - disc) / 2.0).sqrt() / TAU, ((b + disc) / 2.0).sqrt() / TAU];
    assert_eq!(m.phase_margins_deg.len(), 2, "{:?}", m.phase_margins_deg);
    for (got, want) in m.phase_margins_deg.iter().zip(expect) {
        assert!(
            (got.freq_hz / want - 1.0).abs() < 1e-11,
            "{} vs {want}",
            got.freq_hz
        );
    }
    // A uniform grid of the same initial 20 points sees no crossing at all.
    let coarse = log_grid(0.1, 1000.0, 20);
    let cv: Vec<Complex64> = coarse.iter().map(|&x| l(x)).collect();
    assert!(siso_margins(&coarse, &cv, &|x| Ok(l(x)))
        .unwrap()
        .phase_margins_deg
        .is_empty());
}
