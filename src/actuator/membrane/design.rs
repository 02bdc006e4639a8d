//! Membrane design file and its mapping to the actuator constants A*, c_L, K_M, K* (eq. 6–8, 7).
//!
//! ## Convention (derived from eq. 6–8)
//! One actuator axis has two opposing chambers, 1 and 2. Each chamber is sealed by
//! `per_chamber` attached membranes (point or boss, moving with the bearing housing) and
//! optionally by free membranes (case (a), sealing only). With the mean chamber pressure
//! p₀ = ΔP_S/2 (return ≈ 0) the chambers see p₁ = p₀ + ΔP_V/2 and p₂ = p₀ − ΔP_V/2, and
//! chamber 1's attachments move by +x_L, chamber 2's by −x_L. Per membrane
//! F_m = A_m q − c_m x and V_m = A_m x + K_m q, so
//!
//! - force (eq. 8): F* = n A_m (p₁ − p₂) − 2 n c_m x_L ⇒ **A* = n A_m, c_L = 2 n c_m**
//!   (p₀ cancels);
//! - continuity (eq. 6) for the load flow Q into 1 (= out of 2), oil volume V_L/2 per side:
//!   Q = n A_m ẋ_L + (n K_m + n_f K_f + V_L/(2 β_K)) ΔṖ_V / 2 ⇒ the same A* (reciprocity) and
//!   **K* = V_L/(4 β_K) + K_M with K_M = (n K_m + n_f K_f)/2** — eq. 7 with V_L the total oil
//!   volume of both sides.
//!
//! The effective bulk modulus with entrained air (optional) is
//! 1/β_eff = (1 − φ)/β_oil + φ/(κ p), φ the gas volume fraction at the mean absolute chamber
//! pressure p and κ the polytropic exponent (1 isothermal … 1.4 adiabatic).

use super::plate::{Attachment, AttachmentKind, Plate, PlateSolution};
use crate::actuator::ActuatorParams;
use crate::error::{require_in_range, require_magnitude, Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Atmospheric pressure used to turn the gauge mean chamber pressure into an absolute one, Pa.
pub const ATMOSPHERE_PA: f64 = 101_325.0;

/// The membrane design file (TOML). Every physical field is required.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MembraneDesign {
    /// The attached membranes (moving with the bearing housing).
    pub membrane: MembraneSpec,
    /// Optional free (sealing-only) membranes, case (a).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_membrane: Option<FreeMembraneSpec>,
    /// Membrane material.
    pub material: Material,
    /// Oil and chamber data.
    pub chamber: ChamberSpec,
    /// Servo valve data copied to the actuator file.
    pub valve: ValveSpec,
    /// Test-rig load copied to the actuator file.
    pub load: LoadSpec,
}

/// Attached membrane geometry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MembraneSpec {
    /// a, clamped outer radius, m.
    pub radius_m: f64,
    /// h, thickness, m.
    pub thickness_m: f64,
    /// `point` (b) or `boss` (c).
    pub attachment: AttachmentKind,
    /// b, boss radius, m (required for `boss`, not allowed otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boss_radius_m: Option<f64>,
    /// n, attached membranes per chamber.
    pub per_chamber: u32,
}

/// Free membrane (solid plate under pressure, not attached), same material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeMembraneSpec {
    /// Clamped outer radius, m.
    pub radius_m: f64,
    /// Thickness, m.
    pub thickness_m: f64,
    /// n_f, free membranes per chamber.
    pub per_chamber: u32,
}

/// Membrane material and its permitted values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// A label, e.g. `"spring steel 1.4310"`.
    pub name: String,
    /// E, Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// ν, Poisson's ratio.
    pub poisson_ratio: f64,
    /// Permitted von Mises stress, Pa.
    pub permitted_stress_pa: f64,
    /// Permitted surface strain (principal, absolute).
    pub permitted_strain: f64,
}

/// Oil and supply data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChamberSpec {
    /// V_L, total oil volume of both chambers and their lines (eq. 7), m³.
    pub oil_volume_m3: f64,
    /// β_K, bulk modulus of the oil, Pa.
    pub bulk_modulus_pa: f64,
    /// ΔP_S, supply pressure difference; the chambers sit at ΔP_S/2 at rest, Pa.
    pub supply_pressure_pa: f64,
    /// Optional entrained air.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub air: Option<AirSpec>,
}

/// Entrained air in the oil.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirSpec {
    /// φ, gas volume fraction at the mean chamber pressure, in [0, 1).
    pub volume_fraction: f64,
    /// κ, polytropic exponent, in [1, 1.67].
    pub polytropic_exponent: f64,
}

/// Servo valve data (eq. 1, 5), copied into the actuator file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValveSpec {
    /// ξ_v.
    pub xi_v: f64,
    /// ω_v, rad/s.
    pub omega_v_rad_s: f64,
    /// K_pq, m⁵/(N·s).
    pub k_pq_m5_per_n_s: f64,
    /// K_v, m³/(V·s).
    pub k_v_m3_per_v_s: f64,
}

/// Test-rig load (eq. 15).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// m, kg.
    pub mass_kg: f64,
    /// U_V0, V.
    pub u_v0_v: f64,
}

/// Name a plate-validation error by its place in the design file (`membrane.thickness_m`,
/// `material.poisson_ratio`, …).
fn in_section(e: Error, section: &str) -> Error {
    match e {
        Error::OutOfRange {
            file,
            field,
            value,
            allowed,
        } => {
            let sec = match field.as_str() {
                "youngs_modulus_pa" | "poisson_ratio" => "material",
                _ => section,
            };
            Error::OutOfRange {
                file,
                field: format!("{sec}.{field}"),
                value,
                allowed,
            }
        }
        other => other,
    }
}

fn count(field: &str, n: u32) -> Result<()> {
    if n == 0 {
        return Err(Error::out_of_range(field, 0.0, "must be an integer >= 1"));
    }
    Ok(())
}

impl MembraneDesign {
    /// Parse and validate a design held in memory; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let d: MembraneDesign = crate::io::from_toml_str(text, origin)?;
        d.validate().map_err(|e| e.in_file(Path::new(origin)))?;
        Ok(d)
    }

    /// Load and validate a design file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::io::read_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Check every field; errors name the field, the value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        self.attached_plate()?;
        self.free_plate()?;
        count("membrane.per_chamber", self.membrane.per_chamber)?;
        if let Some(f) = &self.free_membrane {
            count("free_membrane.per_chamber", f.per_chamber)?;
        }
        let m = &self.material;
        // Plausible magnitudes in SI units: outside them a value is a unit error (a supply of
        // 1e308 Pa made every stress overflow to a printed 0 Pa).
        require_magnitude("material.permitted_stress_pa", m.permitted_stress_pa, 1e3, 1e12)?;
        require_in_range("material.permitted_strain", m.permitted_strain, 0.0, 0.5)?;
        let c = &self.chamber;
        require_magnitude("chamber.oil_volume_m3", c.oil_volume_m3, 1e-12, 1.0)?;
        require_magnitude("chamber.bulk_modulus_pa", c.bulk_modulus_pa, 1e5, 1e12)?;
        require_magnitude("chamber.supply_pressure_pa", c.supply_pressure_pa, 1e3, 1e9)?;
        if let Some(air) = &c.air {
            if !(air.volume_fraction.is_finite() && (0.0..1.0).contains(&air.volume_fraction)) {
                return Err(Error::out_of_range(
                    "chamber.air.volume_fraction",
                    air.volume_fraction,
                    "must be in [0, 1)",
                ));
            }
            if !(air.polytropic_exponent.is_finite() && (1.0..=1.67).contains(&air.polytropic_exponent)) {
                return Err(Error::out_of_range(
                    "chamber.air.polytropic_exponent",
                    air.polytropic_exponent,
                    "must be in [1, 1.67] (isothermal … monatomic adiabatic)",
                ));
            }
        }
        // Valve and load: the actuator's own validation, with the design's field names.
        self.valve_and_load_params(1.0, 1.0, 1.0).validate()
    }

    /// The attached membrane as a [`Plate`].
    pub fn attached_plate(&self) -> Result<Plate> {
        let s = &self.membrane;
        let m = &self.material;
        let attachment = match (s.attachment, s.boss_radius_m) {
            (AttachmentKind::Boss, Some(b)) => Attachment::Boss { radius_m: b },
            (AttachmentKind::Boss, None) => {
                return Err(Error::invalid(
                    "membrane.boss_radius_m",
                    "attachment = \"boss\" needs boss_radius_m (m)",
                ))
            }
            (AttachmentKind::Point, None) => Attachment::Point,
            (AttachmentKind::Point, Some(_)) => {
                return Err(Error::invalid(
                    "membrane.boss_radius_m",
                    "given with attachment = \"point\"; use attachment = \"boss\" or remove it",
                ))
            }
            (AttachmentKind::Free, _) => {
                return Err(Error::invalid(
                    "membrane.attachment",
                    "the [membrane] must be attached to the housing (\"point\" or \"boss\"); \
                     put sealing-only membranes in [free_membrane]",
                ))
            }
        };
        Plate::new(
            s.radius_m,
            s.thickness_m,
            m.youngs_modulus_pa,
            m.poisson_ratio,
            attachment,
        )
        .map_err(|e| in_section(e, "membrane"))
    }

    /// The free membrane as a [`Plate`], if any.
    pub fn free_plate(&self) -> Result<Option<Plate>> {
        self.free_membrane
            .map(|f| {
                Plate::new(
                    f.radius_m,
                    f.thickness_m,
                    self.material.youngs_modulus_pa,
                    self.material.poisson_ratio,
                    Attachment::Free,
                )
                .map_err(|e| in_section(e, "free_membrane"))
            })
            .transpose()
    }

    /// Mean gauge chamber pressure p₀ = ΔP_S/2, Pa.
    pub fn mean_pressure_pa(&self) -> f64 {
        0.5 * self.chamber.supply_pressure_pa
    }

    /// β_eff, effective bulk modulus (with entrained air if given), Pa.
    pub fn effective_bulk_modulus_pa(&self) -> f64 {
        let b = self.chamber.bulk_modulus_pa;
        match self.chamber.air {
            Some(air) if air.volume_fraction > 0.0 => {
                let p = self.mean_pressure_pa() + ATMOSPHERE_PA;
                let phi = air.volume_fraction;
                1.0 / ((1.0 - phi) / b + phi / (air.polytropic_exponent * p))
            }
            _ => b,
        }
    }

    fn valve_and_load_params(&self, a_star: f64, k_star: f64, c_l: f64) -> ActuatorParams {
        ActuatorParams {
            xi_v: self.valve.xi_v,
            omega_v_rad_s: self.valve.omega_v_rad_s,
            k_pq_m5_per_n_s: self.valve.k_pq_m5_per_n_s,
            k_v_m3_per_v_s: self.valve.k_v_m3_per_v_s,
            a_star_m2: a_star,
            k_star_m5_per_n: k_star,
            c_l_n_per_m: c_l,
            mass_kg: self.load.mass_kg,
            u_v0_v: self.load.u_v0_v,
        }
    }

    /// Solve the plates and derive the actuator constants.
    pub fn derive(&self) -> Result<MembraneDerived> {
        let attached = self.attached_plate()?.solve()?;
        let free = self.free_plate()?.map(|p| p.solve()).transpose()?;
        let n = self.membrane.per_chamber as f64;
        let a_m = attached.area_from_force_m2();
        let a_m_vol = attached.area_from_volume_m2();
        let c_m = attached.stiffness_n_per_m();
        let k_m = attached.volume_compliance_m5_per_n();
        let (n_f, k_f) = match (&self.free_membrane, &free) {
            (Some(s), Some(f)) => (s.per_chamber as f64, f.volume_compliance_m5_per_n()),
            _ => (0.0, 0.0),
        };
        let beta_eff = self.effective_bulk_modulus_pa();
        let k_oil = self.chamber.oil_volume_m3 / (4.0 * beta_eff);
        let k_membrane = 0.5 * (n * k_m + n_f * k_f);
        for (what, v) in [
            ("A*", n * a_m),
            ("c_L", 2.0 * n * c_m),
            ("K* = V_L/(4β) + K_M", k_oil + k_membrane),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::numerical(
                    "membrane design",
                    format!("the derived {what} = {v:e} is not a finite positive number; check the geometry, material and chamber values"),
                ));
            }
        }
        Ok(MembraneDerived {
            axis: AxisConstants {
                a_star_m2: n * a_m,
                c_l_n_per_m: 2.0 * n * c_m,
                k_m_m5_per_n: k_membrane,
                k_oil_m5_per_n: k_oil,
                k_star_m5_per_n: k_oil + k_membrane,
                effective_bulk_modulus_pa: beta_eff,
            },
            per_membrane: PerMembrane {
                a_m_force_m2: a_m,
                a_m_volume_m2: a_m_vol,
                reciprocity_rel_diff: ((a_m - a_m_vol) / a_m).abs(),
                c_m_n_per_m: c_m,
                k_m_m5_per_n: k_m,
                flexural_rigidity_nm: attached.plate.flexural_rigidity_nm(),
            },
            free_membrane_k_m5_per_n: free.map(|_| k_f),
            attached,
            free,
        })
    }

    /// The actuator parameters of eq. 13 from this design (valve and load copied).
    pub fn actuator_params(&self) -> Result<ActuatorParams> {
        let d = self.derive()?;
        let x = &d.axis;
        let p = self.valve_and_load_params(x.a_star_m2, x.k_star_m5_per_n, x.c_l_n_per_m);
        p.validate()?;
        Ok(p)
    }
}

/// The derived constants of one design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MembraneDerived {
    /// Constants of the actuator axis.
    pub axis: AxisConstants,
    /// Constants of one attached membrane.
    pub per_membrane: PerMembrane,
    /// K_f of one free membrane, m⁵/N.
    pub free_membrane_k_m5_per_n: Option<f64>,
    /// Solved attached membrane.
    pub attached: PlateSolution,
    /// Solved free membrane.
    pub free: Option<PlateSolution>,
}

/// Constants of one attached membrane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PerMembrane {
    /// A_m from the force relation, m².
    pub a_m_force_m2: f64,
    /// A_m from the volume relation, m² (equal by Maxwell–Betti reciprocity).
    pub a_m_volume_m2: f64,
    /// |A_m,force − A_m,volume| / A_m,force.
    pub reciprocity_rel_diff: f64,
    /// c_m, N/m.
    pub c_m_n_per_m: f64,
    /// K_m (attachment held), m⁵/N.
    pub k_m_m5_per_n: f64,
    /// D, N·m.
    pub flexural_rigidity_nm: f64,
}

/// Actuator constants of one axis (eq. 6–8, 7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisConstants {
    /// A* = n A_m, m².
    pub a_star_m2: f64,
    /// c_L = 2 n c_m, N/m.
    pub c_l_n_per_m: f64,
    /// K_M = (n K_m + n_f K_f)/2, m⁵/N.
    pub k_m_m5_per_n: f64,
    /// V_L/(4 β_eff), m⁵/N.
    pub k_oil_m5_per_n: f64,
    /// K* = V_L/(4 β_eff) + K_M, m⁵/N.
    pub k_star_m5_per_n: f64,
    /// β_eff, Pa.
    pub effective_bulk_modulus_pa: f64,
}
