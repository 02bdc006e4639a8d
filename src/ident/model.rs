//! The frequency-response model fitted to measurements: F_x and F_P of eq. 16–17 with their
//! analytic derivatives with respect to the logarithms of any actuator parameters, optionally
//! "as measured" — through a zero-order-hold input and a Welch spectral window.
//!
//! Multiplying numerator and denominator of eq. 16 by K_pq gives forms that are polynomial in
//! every parameter:
//! ```text
//! D(s)  = K* m s³ + K_pq m s² + (A*² + K* c_L) s + K_pq c_L
//! V(s)  = 1 + 2ξ_v s/ω_v + s²/ω_v²        (1 for the simplified model, F_valve = 1/V)
//! F_x   = A* K_v / (V D)                  (eq. 16)
//! F_P   = K_v (m s² + c_L) / (V D)         (eq. 17)
//! ```
//! so ∂F/∂ln θ = θ ∂F/∂θ follows from the product rule (see [`frf_and_log_derivatives`]).
//!
//! Measurement effects (both optional, both linear in F so the derivatives go through):
//! - **zero-order-hold input** sampled at fs: the sampled FRF is the Poisson sum
//!   G_d(e^{iωT}) = Σ_n G(iω_n) e^{−iω_nT/2} sinc(ω_nT/2), ω_n = ω + 2πn·fs, truncated at
//!   |n| ≤ [`ALIAS_TERMS`] (the terms fall as |n|⁻⁴ for F_P, faster for F_x);
//! - **window smoothing**: the expected Welch H1 of a white input is the FRF convolved with the
//!   normalised spectral window, H + ½H''σ² + O(σ⁴); the two-point rule ½[H(f+σ) + H(f−σ)]
//!   matches it to the same order ([`super::spectral::Window::spectral_sigma_hz`]).

use crate::actuator::{ActuatorParams, ModelKind};
use crate::error::{Error, Result};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Alias terms on each side in the zero-order-hold Poisson sum.
pub const ALIAS_TERMS: i32 = 6;

/// An actuator parameter that can be fitted (the field names of the `[actuator]` table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Param {
    /// ξ_v.
    XiV,
    /// ω_v.
    OmegaV,
    /// K_pq.
    KPq,
    /// K_v.
    KV,
    /// A*.
    AStar,
    /// K*.
    KStar,
    /// c_L.
    CL,
    /// m.
    Mass,
}

impl Param {
    /// Every fittable parameter.
    pub const ALL: [Param; 8] = [
        Param::XiV,
        Param::OmegaV,
        Param::KPq,
        Param::KV,
        Param::AStar,
        Param::KStar,
        Param::CL,
        Param::Mass,
    ];
    /// The parameters the paper determines in §5: c_L, K_pq, K_v, K*.
    pub const PAPER_FREE: [Param; 4] = [Param::CL, Param::KPq, Param::KV, Param::KStar];

    /// The TOML field name.
    pub fn field(self) -> &'static str {
        match self {
            Param::XiV => "xi_v",
            Param::OmegaV => "omega_v_rad_s",
            Param::KPq => "k_pq_m5_per_n_s",
            Param::KV => "k_v_m3_per_v_s",
            Param::AStar => "a_star_m2",
            Param::KStar => "k_star_m5_per_n",
            Param::CL => "c_l_n_per_m",
            Param::Mass => "mass_kg",
        }
    }

    /// Short name without unit (`c_l`, `k_pq`, …), also accepted on the command line.
    pub fn short(self) -> &'static str {
        match self {
            Param::XiV => "xi_v",
            Param::OmegaV => "omega_v",
            Param::KPq => "k_pq",
            Param::KV => "k_v",
            Param::AStar => "a_star",
            Param::KStar => "k_star",
            Param::CL => "c_l",
            Param::Mass => "mass",
        }
    }

    /// The value in `p`.
    pub fn get(self, p: &ActuatorParams) -> f64 {
        match self {
            Param::XiV => p.xi_v,
            Param::OmegaV => p.omega_v_rad_s,
            Param::KPq => p.k_pq_m5_per_n_s,
            Param::KV => p.k_v_m3_per_v_s,
            Param::AStar => p.a_star_m2,
            Param::KStar => p.k_star_m5_per_n,
            Param::CL => p.c_l_n_per_m,
            Param::Mass => p.mass_kg,
        }
    }

    /// Set the value in `p`.
    pub fn set(self, p: &mut ActuatorParams, v: f64) {
        match self {
            Param::XiV => p.xi_v = v,
            Param::OmegaV => p.omega_v_rad_s = v,
            Param::KPq => p.k_pq_m5_per_n_s = v,
            Param::KV => p.k_v_m3_per_v_s = v,
            Param::AStar => p.a_star_m2 = v,
            Param::KStar => p.k_star_m5_per_n = v,
            Param::CL => p.c_l_n_per_m = v,
            Param::Mass => p.mass_kg = v,
        }
    }

    /// Parse a comma-separated list of field or short names (`c_l,k_pq,k_v,k_star`).
    pub fn parse_list(text: &str) -> Result<Vec<Param>> {
        let mut out: Vec<Param> = Vec::new();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let p = Param::ALL
                .into_iter()
                .find(|p| p.field() == item || p.short() == item)
                .ok_or_else(|| {
                    Error::invalid(
                        "free",
                        format!(
                            "`{item}` is not a fittable parameter; use any of {}",
                            Param::ALL.map(|p| p.short()).join(", ")
                        ),
                    )
                })?;
            if out.contains(&p) {
                return Err(Error::invalid("free", format!("`{item}` is listed twice")));
            }
            out.push(p);
        }
        if out.is_empty() {
            return Err(Error::invalid("free", "no parameter given"));
        }
        Ok(out)
    }
}

/// A measured output of the actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Output {
    /// x_L / U_V, m/V (eq. 16).
    X,
    /// ΔP_V / U_V, Pa/V (eq. 17).
    P,
}

/// F_x and F_P at `s` and, for each parameter in `free`, ∂F/∂ln θ (same order as `free`).
/// Returns `([F_x, F_P], [dF_x, dF_P])`.
pub fn frf_and_log_derivatives(
    p: &ActuatorParams,
    kind: ModelKind,
    s: Complex64,
    free: &[Param],
) -> ([Complex64; 2], [Vec<Complex64>; 2]) {
    let (ks, kpq, a, cl, m, kv) = (
        p.k_star_m5_per_n,
        p.k_pq_m5_per_n_s,
        p.a_star_m2,
        p.c_l_n_per_m,
        p.mass_kg,
        p.k_v_m3_per_v_s,
    );
    let s2 = s * s;
    let s3 = s2 * s;
    let d = ks * m * s3 + kpq * m * s2 + (a * a + ks * cl) * s + kpq * cl;
    let (v, dv_dxi, dv_dw) = match kind {
        ModelKind::Full => {
            let w = p.omega_v_rad_s;
            let xi = p.xi_v;
            (
                1.0 + 2.0 * xi * s / w + s2 / (w * w),
                2.0 * s / w,
                -2.0 * xi * s / (w * w) - 2.0 * s2 / (w * w * w),
            )
        }
        ModelKind::Simplified => (
            Complex64::new(1.0, 0.0),
            Complex64::new(0.0, 0.0),
            Complex64::new(0.0, 0.0),
        ),
    };
    let vd = v * d;
    let bsum = m * s2 + cl;
    let hx = a * kv / vd;
    let hp = kv * bsum / vd;
    let mut dx = Vec::with_capacity(free.len());
    let mut dp = Vec::with_capacity(free.len());
    for &q in free {
        // ∂ln D/∂θ, ∂ln V/∂θ and the direct numerator terms, times θ.
        let theta = q.get(p);
        let dd = match q {
            Param::KStar => m * s3 + cl * s,
            Param::KPq => m * s2 + cl,
            Param::AStar => 2.0 * a * s,
            Param::CL => ks * s + kpq,
            Param::Mass => ks * s3 + kpq * s2,
            _ => Complex64::new(0.0, 0.0),
        };
        let dvq = match q {
            Param::XiV => dv_dxi,
            Param::OmegaV => dv_dw,
            _ => Complex64::new(0.0, 0.0),
        };
        let common = -(dd / d + dvq / v) * theta; // −θ(∂ln D + ∂ln V)
        let (num_x, num_p) = match q {
            Param::KV => (hx, hp),
            Param::AStar => (hx, Complex64::new(0.0, 0.0)),
            // θ ∂(m s² + c_L)/∂θ · K_v/(V D), written without dividing by m s² + c_L (zero at ω_β).
            Param::CL => (Complex64::new(0.0, 0.0), kv * cl / vd),
            Param::Mass => (Complex64::new(0.0, 0.0), kv * m * s2 / vd),
            _ => (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0)),
        };
        dx.push(num_x + hx * common);
        dp.push(num_p + hp * common);
    }
    ([hx, hp], [dx, dp])
}

/// How the input was applied during the measurement.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum InputHold {
    /// The recorded input is the continuous input (analogue signal sampled with the outputs).
    Continuous,
    /// The input was a zero-order-hold staircase of the recorded samples at this rate (a DAC
    /// output recorded as its command).
    ZeroOrderHold {
        /// Sample rate, Hz.
        sample_rate_hz: f64,
    },
}

/// The model "as measured": F_x, F_P and their log-derivatives at `freq_hz`, through the input
/// hold and the window smoothing `sigma_hz` (0 for none).
pub fn measured_model(
    p: &ActuatorParams,
    kind: ModelKind,
    hold: InputHold,
    sigma_hz: f64,
    freq_hz: f64,
    free: &[Param],
) -> ([Complex64; 2], [Vec<Complex64>; 2]) {
    let mut h = [Complex64::new(0.0, 0.0); 2];
    let mut dh = [
        vec![Complex64::new(0.0, 0.0); free.len()],
        vec![Complex64::new(0.0, 0.0); free.len()],
    ];
    let points: &[(f64, f64)] = if sigma_hz > 0.0 {
        &[(1.0, 0.5), (-1.0, 0.5)]
    } else {
        &[(0.0, 1.0)]
    };
    for &(side, weight) in points {
        let f = freq_hz + side * sigma_hz;
        let mut add = |nu: f64, factor: Complex64| {
            let (v, dv) = frf_and_log_derivatives(p, kind, Complex64::new(0.0, 2.0 * PI * nu), free);
            for o in 0..2 {
                h[o] += weight * factor * v[o];
                for (acc, d) in dh[o].iter_mut().zip(&dv[o]) {
                    *acc += weight * factor * d;
                }
            }
        };
        match hold {
            InputHold::Continuous => add(f, Complex64::new(1.0, 0.0)),
            InputHold::ZeroOrderHold { sample_rate_hz } => {
                for n in -ALIAS_TERMS..=ALIAS_TERMS {
                    let nu = f + n as f64 * sample_rate_hz;
                    let x = PI * nu / sample_rate_hz; // ω_n T / 2
                    let sinc = if x == 0.0 { 1.0 } else { x.sin() / x };
                    add(nu, Complex64::from_polar(sinc, -x));
                }
            }
        }
    }
    (h, dh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::transfer::{f_p, f_x, s_of_hz};

    #[test]
    fn polynomial_form_equals_eq16_17() {
        let p = ActuatorParams::paper_fig6();
        for kind in [ModelKind::Full, ModelKind::Simplified] {
            for f in [0.3, 2.2, 50.0, 110.0, 287.0, 900.0] {
                let s = s_of_hz(f);
                let (h, _) = frf_and_log_derivatives(&p, kind, s, &[]);
                let rx = (h[0] - f_x(&p, kind, s)).norm() / f_x(&p, kind, s).norm();
                assert!(rx < 1e-13, "{f} Hz x: {rx}");
                let scale = f_p(&p, kind, s_of_hz(1.0)).norm();
                let rp = (h[1] - f_p(&p, kind, s)).norm() / scale;
                assert!(rp < 1e-13, "{f} Hz p: {rp}");
            }
        }
    }

    #[test]
    fn log_derivatives_match_central_differences() {
        // Central difference in ln θ with step 1e-5: truncation O(h²) ≈ 1e-10 relative,
        // rounding ≈ 1e-16/1e-5 = 1e-11; tolerance 1e-7 of the largest derivative.
        let p = ActuatorParams::paper_fig6();
        for kind in [ModelKind::Full, ModelKind::Simplified] {
            for f in [1.0, 40.0, 110.0, 287.0, 700.0] {
                let s = s_of_hz(f);
                let (_, dh) = frf_and_log_derivatives(&p, kind, s, &Param::ALL);
                for (j, q) in Param::ALL.iter().enumerate() {
                    let h = 1e-5;
                    let eval = |sign: f64| {
                        let mut pp = p;
                        q.set(&mut pp, q.get(&p) * (sign * h).exp());
                        frf_and_log_derivatives(&pp, kind, s, &[]).0
                    };
                    let (hp, hm) = (eval(1.0), eval(-1.0));
                    for o in 0..2 {
                        let fd = (hp[o] - hm[o]) / (2.0 * h);
                        let scale = dh[o].iter().map(|v| v.norm()).fold(0.0, f64::max);
                        let err = (fd - dh[o][j]).norm() / scale;
                        assert!(err < 1e-7, "{kind:?} {f} Hz output {o} param {q:?}: {err:e}");
                    }
                }
            }
        }
    }

    #[test]
    fn parse_free_list() {
        assert_eq!(
            Param::parse_list("c_l, k_pq,k_v_m3_per_v_s,k_star").unwrap(),
            Param::PAPER_FREE.to_vec()
        );
        assert!(Param::parse_list("c_l,c_l").is_err());
        let e = Param::parse_list("k_q").unwrap_err().to_string();
        assert!(e.contains("k_q") && e.contains("k_pq"), "{e}");
    }
}
