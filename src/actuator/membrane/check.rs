//! Design check (§3: "the permitted strain … may not be exceeded in any area"): peak stress and
//! strain of every membrane of both chambers at an operating point or at every sample of a
//! simulated time series, against the material's permitted values.
//!
//! For a sample (x_L, ΔP_V) chamber 1's attached membranes sit at (+x_L, p₀ + ΔP_V/2) and
//! chamber 2's at (−x_L, p₀ − ΔP_V/2), p₀ = ΔP_S/2 (see [`super::design`]); free membranes see
//! the pressure only. Stresses are evaluated on a radial grid from the boss edge to the clamped
//! edge (both included), so an interior maximum of a combined load is not missed, on both
//! surfaces: bending (±) plus the membrane stretching stress of [`super::stretching`] (held
//! edges; negligible, O((w/h)²), in the small-deflection range, dominant beyond it). Free
//! membranes beyond h/2 use Roark's relation ([`super::large`]). The safety factor is
//! min(σ_perm/σ_vM,max, ε_perm/ε_max).

use super::design::{MembraneDerived, MembraneDesign};
use super::large::{
    roark_centre_deflection_m, roark_stresses_pa, Theory, SMALL_DEFLECTION_LIMIT, STRETCHING_LIMIT,
};
use super::plate::{Attachment, PlateSolution};
use super::stress::{radial_grid, StressCoefficients, SurfaceState};
use super::stretching::StretchingField;
use crate::error::{Error, Result};
use crate::progress::Progress;
use serde::Serialize;

/// Radii per membrane on which stresses are evaluated.
pub const GRID_POINTS: usize = 97;

/// Result of one sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampleResult {
    /// Time, s (0 for a single operating point).
    pub t_s: f64,
    /// Peak von Mises stress over all membranes and radii, Pa.
    pub sigma_vm_pa: f64,
    /// Peak principal surface strain.
    pub strain: f64,
    /// min(σ_perm/σ, ε_perm/ε).
    pub safety_factor: f64,
    /// Largest |w|/h over all membranes.
    pub w_over_h: f64,
    /// Chamber (1 or 2) holding the stress peak.
    pub chamber: u8,
    /// Radius of the stress peak, m.
    pub r_m: f64,
    /// `true` when the peak is in a free membrane.
    pub in_free_membrane: bool,
}

/// Summary of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    /// Number of samples checked.
    pub samples: usize,
    /// Sample with the smallest safety factor.
    pub worst: SampleResult,
    /// Peak strain over the run.
    pub peak_strain: f64,
    /// Peak von Mises stress over the run, Pa.
    pub peak_sigma_vm_pa: f64,
    /// First time the safety factor fell below 1, s: between the last sample at or above 1 and
    /// the first below, where the linearly interpolated utilisation 1/SF reaches 1 (the sample
    /// time itself when the run starts beyond the limit).
    pub first_exceeded_t_s: Option<f64>,
    /// Samples with safety factor < 1.
    pub exceeded_samples: usize,
    /// Largest |w|/h of the run.
    pub max_w_over_h: f64,
    /// Samples with |ΔP_V| > ΔP_S: one chamber would be below the return pressure, which the
    /// valve cannot produce (the input run is not physical; eq. 5 holds for |ΔP_V| ≤ ΔP_S/2).
    pub beyond_supply_samples: usize,
    /// First time |ΔP_V| exceeded ΔP_S, s.
    pub first_beyond_supply_t_s: Option<f64>,
    /// Theory used (the least favourable over the run).
    pub theory: Theory,
    /// Permitted stress, Pa.
    pub permitted_stress_pa: f64,
    /// Permitted strain.
    pub permitted_strain: f64,
}

/// In-plane grid intervals per stress-grid interval for the stretching solve.
const STRETCH_REFINE: usize = 10;

struct Grid {
    coef: Vec<StressCoefficients>,
    /// (w per unit x, w per unit q) at each grid radius.
    defl: Vec<(f64, f64)>,
    /// Membrane stretching field (attached membranes), sampled every `STRETCH_REFINE` points.
    stretch: Option<StretchingField>,
}

impl Grid {
    fn new(sol: &PlateSolution, stretching: bool) -> Result<Self> {
        let coef = radial_grid(sol, GRID_POINTS, 0.0);
        let stretch = if stretching {
            Some(StretchingField::new(sol, (GRID_POINTS - 1) * STRETCH_REFINE)?)
        } else {
            None
        };
        let defl = coef
            .iter()
            .map(|c| {
                let rho = c.r_m / sol.plate.radius_m;
                (sol.deflection_m(rho, 1.0, 0.0), sol.deflection_m(rho, 0.0, 1.0))
            })
            .collect();
        Ok(Grid { coef, defl, stretch })
    }
}

/// Precomputed per-unit stress fields of a design; evaluates samples at O(grid) cost.
pub struct StressChecker {
    attached: Grid,
    free: Option<(Grid, PlateSolution)>,
    h_attached_m: f64,
    p0_pa: f64,
    nu: f64,
    e_pa: f64,
    permitted_stress_pa: f64,
    permitted_strain: f64,
}

struct Peak {
    vm: f64,
    strain: f64,
    w_over_h: f64,
    chamber: u8,
    r_m: f64,
    free: bool,
    theory: Theory,
}

impl StressChecker {
    /// Build from a validated design. A point attachment is refused: its centre stress is
    /// unbounded in plate theory (concentrated load); model the real attachment as a boss.
    pub fn new(design: &MembraneDesign, derived: &MembraneDerived) -> Result<Self> {
        if matches!(derived.attached.plate.attachment, Attachment::Point) {
            return Err(Error::invalid(
                "membrane.attachment",
                "the stress check needs attachment = \"boss\": a point attachment has an unbounded \
                 centre stress in plate theory; give the real attachment radius as boss_radius_m",
            ));
        }
        Ok(StressChecker {
            attached: Grid::new(&derived.attached, true)?,
            free: match derived.free {
                Some(f) => Some((Grid::new(&f, false)?, f)),
                None => None,
            },
            h_attached_m: derived.attached.plate.thickness_m,
            p0_pa: design.mean_pressure_pa(),
            nu: design.material.poisson_ratio,
            e_pa: design.material.youngs_modulus_pa,
            permitted_stress_pa: design.material.permitted_stress_pa,
            permitted_strain: design.material.permitted_strain,
        })
    }

    fn scan(grid: &Grid, h: f64, (x, q): (f64, f64), (chamber, free): (u8, bool), pk: &mut Peak) {
        for (j, (c, (wx, wq))) in grid.coef.iter().zip(&grid.defl).enumerate() {
            let b = c.at(x, q);
            // Bending is ± on the two surfaces; membrane stretching is the same on both.
            let (m_sr, m_st, m_er, m_et) = match &grid.stretch {
                Some(f) => {
                    let m = j * STRETCH_REFINE;
                    let (sr, st) = f.stress_pa(m, x, q);
                    let (er, et) = f.strain(m, x, q);
                    (sr, st, er, et)
                }
                None => (0.0, 0.0, 0.0, 0.0),
            };
            for sign in [1.0, -1.0] {
                let s = SurfaceState {
                    sigma_r_pa: sign * b.sigma_r_pa + m_sr,
                    sigma_t_pa: sign * b.sigma_t_pa + m_st,
                    eps_r: sign * b.eps_r + m_er,
                    eps_t: sign * b.eps_t + m_et,
                };
                let vm = s.von_mises_pa();
                if vm > pk.vm {
                    pk.vm = vm;
                    pk.chamber = chamber;
                    pk.r_m = c.r_m;
                    pk.free = free;
                }
                pk.strain = pk.strain.max(s.max_strain());
            }
            pk.w_over_h = pk.w_over_h.max((wx * x + wq * q).abs() / h);
        }
    }

    /// Free membrane beyond h/2: Roark's large-deflection relation replaces the linear values.
    fn free_large(&self, sol: &PlateSolution, q: f64, chamber: u8, pk: &mut Peak) {
        let p = &sol.plate;
        let y = roark_centre_deflection_m(q.abs(), p.radius_m, p.thickness_m, self.e_pa, self.nu);
        let (edge, centre) = roark_stresses_pa(y, p.radius_m, p.thickness_m, self.e_pa, self.nu);
        let nu = self.nu;
        // Clamped, held edge: ε_t = 0 ⇒ σ_t = ν σ_r; centre: equi-biaxial σ_r = σ_t.
        let vm_edge = edge * (1.0 - nu + nu * nu).sqrt();
        let strain_edge = edge * (1.0 - nu * nu) / self.e_pa;
        let strain_centre = centre * (1.0 - nu) / self.e_pa;
        for (vm, r) in [(vm_edge, p.radius_m), (centre, 0.0)] {
            if vm > pk.vm {
                pk.vm = vm;
                pk.chamber = chamber;
                pk.r_m = r;
                pk.free = true;
            }
        }
        pk.strain = pk.strain.max(strain_edge).max(strain_centre);
        pk.w_over_h = pk.w_over_h.max(y / p.thickness_m);
        pk.theory = Theory::LargeDeflectionRoark.max_with(pk.theory);
    }

    /// Largest |x_L| (m) and |ΔP_V| (Pa) the check accepts: 100 membrane thicknesses and 100
    /// supply pressures. Beyond them no plate theory applies (the large-deflection relations
    /// hold to a few thicknesses) and the stresses overflow or cancel to nonsense (x = 1e308
    /// gave a von Mises stress of 0 Pa).
    pub fn input_limits(&self) -> (f64, f64) {
        (100.0 * self.h_attached_m, 100.0 * 2.0 * self.p0_pa)
    }

    /// Check an operating point against [`Self::input_limits`]; the error names `x_field` or
    /// `dp_field`.
    pub fn check_point(&self, x_field: &str, x_m: f64, dp_field: &str, dp_pa: f64) -> Result<()> {
        let (x_max, dp_max) = self.input_limits();
        let fmt = crate::error::fmt_value;
        if !(x_m.is_finite() && x_m.abs() <= x_max) {
            return Err(Error::out_of_range(
                x_field,
                x_m,
                format!("|x_L| must be ≤ {} m (100 membrane thicknesses)", fmt(x_max)),
            ));
        }
        if !(dp_pa.is_finite() && dp_pa.abs() <= dp_max) {
            return Err(Error::out_of_range(
                dp_field,
                dp_pa,
                format!("|ΔP_V| must be ≤ {} Pa (100 × the supply pressure)", fmt(dp_max)),
            ));
        }
        Ok(())
    }

    /// Evaluate one operating point: bearing displacement x_L (m), chamber pressure
    /// difference ΔP_V (Pa), at time `t_s`.
    pub fn eval(&self, t_s: f64, x_m: f64, dp_pa: f64) -> (SampleResult, Theory) {
        let mut pk = Peak {
            vm: 0.0,
            strain: 0.0,
            w_over_h: 0.0,
            chamber: 1,
            r_m: 0.0,
            free: false,
            theory: Theory::SmallDeflection,
        };
        for (chamber, sign) in [(1u8, 1.0), (2u8, -1.0)] {
            let x = sign * x_m;
            let q = self.p0_pa + sign * 0.5 * dp_pa;
            let before = pk.w_over_h;
            pk.w_over_h = 0.0;
            Self::scan(
                &self.attached,
                self.h_attached_m,
                (x, q),
                (chamber, false),
                &mut pk,
            );
            let th = if pk.w_over_h > STRETCHING_LIMIT {
                Theory::OutsideValidity
            } else if pk.w_over_h > SMALL_DEFLECTION_LIMIT {
                Theory::LargeDeflectionStretching
            } else {
                Theory::SmallDeflection
            };
            pk.theory = th.max_with(pk.theory);
            pk.w_over_h = pk.w_over_h.max(before);
            if let Some((grid, sol)) = &self.free {
                let h = sol.plate.thickness_m;
                let w_lin = sol.deflection_m(0.0, 0.0, q).abs() / h;
                if w_lin > SMALL_DEFLECTION_LIMIT {
                    self.free_large(sol, q, chamber, &mut pk);
                } else {
                    Self::scan(grid, h, (0.0, q), (chamber, true), &mut pk);
                }
            }
        }
        let sf = (self.permitted_stress_pa / pk.vm).min(self.permitted_strain / pk.strain);
        (
            SampleResult {
                t_s,
                sigma_vm_pa: pk.vm,
                strain: pk.strain,
                safety_factor: sf,
                w_over_h: pk.w_over_h,
                chamber: pk.chamber,
                r_m: pk.r_m,
                in_free_membrane: pk.free,
            },
            pk.theory,
        )
    }

    /// Check every sample of a time series (t_s, x_m, ΔP_V in Pa). Columns must have equal,
    /// non-zero length; values must be finite.
    pub fn run(
        &self,
        t_s: &[f64],
        x_m: &[f64],
        dp_pa: &[f64],
        progress: &dyn Progress,
    ) -> Result<(CheckReport, Vec<SampleResult>)> {
        if t_s.is_empty() || t_s.len() != x_m.len() || t_s.len() != dp_pa.len() {
            return Err(Error::invalid(
                "time series",
                format!(
                    "needs equal, non-zero column lengths (t_s {}, x_m {}, p_pa {})",
                    t_s.len(),
                    x_m.len(),
                    dp_pa.len()
                ),
            ));
        }
        let mut rows = Vec::with_capacity(t_s.len());
        let mut theory = Theory::SmallDeflection;
        for (i, ((&t, &x), &p)) in t_s.iter().zip(x_m).zip(dp_pa).enumerate() {
            if !t.is_finite() {
                return Err(Error::invalid(
                    "time series",
                    format!("sample {i}: time is not finite"),
                ));
            }
            self.check_point("x_m", x, "p_pa", p)
                .map_err(|e| Error::invalid("time series", format!("sample {i}: {e}")))?;
            let (r, th) = self.eval(t, x, p);
            if !(r.sigma_vm_pa.is_finite() && r.strain.is_finite() && r.w_over_h.is_finite()) {
                return Err(Error::numerical(
                    "membrane check",
                    format!("sample {i} (x_L = {x:e} m, ΔP_V = {p:e} Pa) gives a non-finite stress"),
                ));
            }
            theory = th.max_with(theory);
            rows.push(r);
            if i % 1024 == 1023 {
                progress.inc(1024);
            }
        }
        progress.inc((rows.len() % 1024) as u64);
        let worst = *rows
            .iter()
            .min_by(|a, b| a.safety_factor.total_cmp(&b.safety_factor))
            .expect("non-empty");
        let exceeded: Vec<&SampleResult> = rows.iter().filter(|r| r.safety_factor < 1.0).collect();
        let supply = 2.0 * self.p0_pa;
        let beyond: Vec<f64> = t_s
            .iter()
            .zip(dp_pa)
            .filter(|(_, p)| p.abs() > supply)
            .map(|(t, _)| *t)
            .collect();
        let report = CheckReport {
            samples: rows.len(),
            worst,
            peak_strain: rows.iter().map(|r| r.strain).fold(0.0, f64::max),
            peak_sigma_vm_pa: rows.iter().map(|r| r.sigma_vm_pa).fold(0.0, f64::max),
            first_exceeded_t_s: rows.iter().position(|r| r.safety_factor < 1.0).map(|i| {
                if i == 0 {
                    rows[0].t_s
                } else {
                    // Utilisation u = 1/SF is linear in the stress, which is linear in (x, ΔP).
                    let (a, b) = (&rows[i - 1], &rows[i]);
                    let (ua, ub) = (1.0 / a.safety_factor, 1.0 / b.safety_factor);
                    a.t_s + (b.t_s - a.t_s) * ((1.0 - ua) / (ub - ua)).clamp(0.0, 1.0)
                }
            }),
            exceeded_samples: exceeded.len(),
            max_w_over_h: rows.iter().map(|r| r.w_over_h).fold(0.0, f64::max),
            beyond_supply_samples: beyond.len(),
            first_beyond_supply_t_s: beyond.first().copied(),
            theory,
            permitted_stress_pa: self.permitted_stress_pa,
            permitted_strain: self.permitted_strain,
        };
        Ok((report, rows))
    }
}
