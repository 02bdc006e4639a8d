//! The finite-element form of a rotor model file and its assembly into a
//! [`RotorModel`] (eq. 22: M, D, G, Q; eq. 24: J_L of the actuator bearing).
//!
//! ```toml
//! actuator_node = 6                 # node whose bearing carries the active chamber system
//!
//! [[material]]
//! name = "steel"
//! density_kg_m3 = 7810.0
//! youngs_modulus_pa = 211e9
//! shear_modulus_pa = 81.2e9         # or poisson_ratio = 0.3 (exactly one of the two)
//!
//! [[shaft]]                         # elements in order: element k joins nodes k and k+1
//! length_m = 0.25
//! outer_diameter_m = 0.05
//! inner_diameter_m = 0.0
//! material = "steel"
//! count = 6                         # optional: this many identical elements (default 1)
//! # optional: outer_diameter_right_m, inner_diameter_right_m (linear taper, default uniform),
//! # shear_deformation, rotary_inertia, gyroscopic (default true; gyroscopic defaults to
//! # rotary_inertia), shear_method = "cowper" | "hutchinson",
//! # node = k: the element's left node; the same node as the previous element stacks it on
//! # the same span (layered sections), the next node (the default) starts a new span
//!
//! [[disk]]                          # either mass_kg, ip_kg_m2, id_kg_m2 ...
//! node = 2
//! width_m = 0.07                    # ... or width_m, outer/inner_diameter_m, material
//! outer_diameter_m = 0.28
//! inner_diameter_m = 0.05
//! material = "steel"
//!
//! [[point_mass]]
//! node = 3
//! mass_kg = 1.5                     # in x (and y unless mass_y_kg is given)
//!
//! [[bearing]]                       # kxx_n_per_m, kyy_n_per_m required; cross terms (kxy, kyx),
//! node = 0                          # damping (cxx_n_s_per_m …) 0 if absent; the old keys
//! kxx_n_per_m = 1e6                 # k_xx_n_m, c_xx_ns_m … are still read
//! kyy_n_per_m = 1e6
//! # speeds_hz = [0, 50, 100]           # optional: then every coefficient may be a list of
//! # kxx_n_per_m = [1e6, 1.2e6, 1.5e6]  # that length, interpolated in speed by
//! # interpolation = "linear"           # "linear" (default, held outside) or "ross" (see
//! #                                    # rotor::table); mxx_kg … myy_kg: constant added mass
//! # Direct stiffness may be negative (magnetic bearings, seals): `notes` says so.
//!
//! [[unbalance]]                     # F_x = m e Ω² cos(Ωt + φ), F_y = m e Ω² sin(Ωt + φ)
//! node = 2
//! magnitude_kg_m = 1e-4
//! phase_deg = 0.0
//! ```

use super::element::{Disk, Material, ShaftElement, ShearMethod};
use crate::error::fmt_value;
use crate::error::{Error, Result};
use crate::rotor::model::{RotorModel, SpeedTerm};
use crate::rotor::sparse::{Part, SparseRotor, Triplets};
use crate::rotor::table::Interpolation;
use faer::Mat;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Coordinates per node: x, y, α, β.
pub const DOF_PER_NODE: usize = 4;

/// The FE form of a rotor file (top-level keys).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeRotorSpec {
    /// Node whose bearing carries the active chamber system (J_L picks its x, y).
    pub actuator_node: usize,
    /// Materials, referenced by name.
    pub material: Vec<MaterialSpec>,
    /// Shaft elements in axial order.
    pub shaft: Vec<ShaftSpec>,
    /// Rigid disks.
    #[serde(default)]
    pub disk: Vec<DiskSpec>,
    /// Point masses (translation only).
    #[serde(default)]
    pub point_mass: Vec<PointMassSpec>,
    /// Bearings (translational springs and dampers to ground).
    #[serde(default)]
    pub bearing: Vec<BearingSpec>,
    /// Unbalances.
    #[serde(default)]
    pub unbalance: Vec<UnbalanceSpec>,
}

/// A material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Name used by shafts and disks.
    pub name: String,
    /// ρ, kg/m³.
    pub density_kg_m3: f64,
    /// E, Pa.
    pub youngs_modulus_pa: f64,
    /// G, Pa (give this or `poisson_ratio`).
    pub shear_modulus_pa: Option<f64>,
    /// ν (give this or `shear_modulus_pa`); G = E/(2(1+ν)).
    pub poisson_ratio: Option<f64>,
}

/// One or `count` identical shaft elements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftSpec {
    /// Element length, m.
    pub length_m: f64,
    /// Outer diameter, m.
    pub outer_diameter_m: f64,
    /// Inner diameter, m (0 for solid).
    pub inner_diameter_m: f64,
    /// Material name.
    pub material: String,
    /// Number of identical elements (default 1).
    pub count: Option<usize>,
    /// Shear deformation (default true: Timoshenko).
    pub shear_deformation: Option<bool>,
    /// Rotary inertia in the mass matrix (default true).
    pub rotary_inertia: Option<bool>,
    /// Gyroscopic terms (default: the value of `rotary_inertia`).
    pub gyroscopic: Option<bool>,
    /// Outer diameter at the right node, m (default `outer_diameter_m`: uniform).
    pub outer_diameter_right_m: Option<f64>,
    /// Inner diameter at the right node, m (default `inner_diameter_m`).
    pub inner_diameter_right_m: Option<f64>,
    /// `cowper` (default) or `hutchinson`.
    pub shear_method: Option<String>,
    /// Left node of the (first) element; equal to the previous element's left node it stacks
    /// this element on the same span. Default: the node after the previous element's.
    pub node: Option<usize>,
}

/// A rigid disk, by inertia or by geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiskSpec {
    /// Node.
    pub node: usize,
    /// Mass, kg.
    pub mass_kg: Option<f64>,
    /// Polar moment of inertia, kg·m².
    pub ip_kg_m2: Option<f64>,
    /// Diametral moment of inertia, kg·m².
    pub id_kg_m2: Option<f64>,
    /// Width (axial), m.
    pub width_m: Option<f64>,
    /// Outer diameter, m.
    pub outer_diameter_m: Option<f64>,
    /// Inner (bore) diameter, m.
    pub inner_diameter_m: Option<f64>,
    /// Material name.
    pub material: Option<String>,
}

/// A point mass (x and y only).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassSpec {
    /// Node.
    pub node: usize,
    /// Mass, kg (in x, and in y unless `mass_y_kg` is given).
    pub mass_kg: f64,
    /// Mass in y, kg (default `mass_kg`).
    pub mass_y_kg: Option<f64>,
}

/// A bearing coefficient: one value, or a list over `speeds_hz`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Coefficient {
    /// Constant.
    Value(f64),
    /// One value per entry of `speeds_hz`.
    Table(Vec<f64>),
}

/// A bearing (or seal) between a node's x, y and ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSpec {
    /// Name for messages (default `bearing at node k`).
    pub name: Option<String>,
    /// Node.
    pub node: usize,
    /// Interpolation of the tables in speed (default linear).
    pub interpolation: Option<Interpolation>,
    /// Constant added mass m_xx, kg.
    pub mxx_kg: Option<f64>,
    /// Constant added mass m_xy, kg.
    pub mxy_kg: Option<f64>,
    /// Constant added mass m_yx, kg.
    pub myx_kg: Option<f64>,
    /// Constant added mass m_yy, kg.
    pub myy_kg: Option<f64>,
    /// Speeds of the coefficient tables, Hz, strictly increasing.
    pub speeds_hz: Option<Vec<f64>>,
    /// k_xx, N/m.
    #[serde(rename = "kxx_n_per_m", alias = "k_xx_n_m")]
    pub k_xx_n_m: Coefficient,
    /// k_xy, N/m (force in x per displacement in y).
    #[serde(rename = "kxy_n_per_m", alias = "k_xy_n_m")]
    pub k_xy_n_m: Option<Coefficient>,
    /// k_yx, N/m.
    #[serde(rename = "kyx_n_per_m", alias = "k_yx_n_m")]
    pub k_yx_n_m: Option<Coefficient>,
    /// k_yy, N/m.
    #[serde(rename = "kyy_n_per_m", alias = "k_yy_n_m")]
    pub k_yy_n_m: Coefficient,
    /// c_xx, N·s/m.
    #[serde(rename = "cxx_n_s_per_m", alias = "c_xx_ns_m")]
    pub c_xx_ns_m: Option<Coefficient>,
    /// c_xy, N·s/m.
    #[serde(rename = "cxy_n_s_per_m", alias = "c_xy_ns_m")]
    pub c_xy_ns_m: Option<Coefficient>,
    /// c_yx, N·s/m.
    #[serde(rename = "cyx_n_s_per_m", alias = "c_yx_ns_m")]
    pub c_yx_ns_m: Option<Coefficient>,
    /// c_yy, N·s/m.
    #[serde(rename = "cyy_n_s_per_m", alias = "c_yy_ns_m")]
    pub c_yy_ns_m: Option<Coefficient>,
}

impl BearingSpec {
    /// An orthotropic bearing at `node`: stiffness `[k_xx, k_yy]` N/m, damping `[c_xx, c_yy]`
    /// N·s/m, constant over speed, no cross terms, no added mass.
    pub fn orthotropic(node: usize, k_n_per_m: [f64; 2], c_ns_per_m: [f64; 2]) -> Self {
        BearingSpec {
            name: None,
            node,
            interpolation: None,
            mxx_kg: None,
            mxy_kg: None,
            myx_kg: None,
            myy_kg: None,
            speeds_hz: None,
            k_xx_n_m: Coefficient::Value(k_n_per_m[0]),
            k_xy_n_m: None,
            k_yx_n_m: None,
            k_yy_n_m: Coefficient::Value(k_n_per_m[1]),
            c_xx_ns_m: Some(Coefficient::Value(c_ns_per_m[0])),
            c_xy_ns_m: None,
            c_yx_ns_m: None,
            c_yy_ns_m: Some(Coefficient::Value(c_ns_per_m[1])),
        }
    }
}

/// A rotating unbalance at a node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnbalanceSpec {
    /// Node.
    pub node: usize,
    /// m·e, kg·m.
    pub magnitude_kg_m: f64,
    /// φ, degrees.
    pub phase_deg: f64,
}

/// Largest magnitude of any number in an FE rotor file, SI units (stiff bearings are ~1e10
/// N/m, steel 2e11 Pa): above it a value is a unit error, and the assembled matrices lose
/// every other entry to rounding (a bearing k_yy = 1e308 made M look singular).
const MAX_MAGNITUDE: f64 = 1e15;

fn positive(item: &str, field: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 && v <= MAX_MAGNITUDE {
        Ok(v)
    } else {
        Err(Error::invalid(
            item,
            format!("`{field}` = {} must be > 0 and ≤ 1e15 (SI units)", fmt_value(v)),
        ))
    }
}

fn finite(item: &str, field: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v.abs() <= MAX_MAGNITUDE {
        Ok(v)
    } else {
        Err(Error::invalid(
            item,
            format!(
                "`{field}` = {} must be finite with |value| ≤ 1e15 (SI units)",
                fmt_value(v)
            ),
        ))
    }
}

impl FeRotorSpec {
    fn material(&self, item: &str, name: &str) -> Result<Material> {
        let m = self.material.iter().find(|m| m.name == name).ok_or_else(|| {
            let names: Vec<&str> = self.material.iter().map(|m| m.name.as_str()).collect();
            Error::invalid(
                item,
                format!("material `{name}` is not defined (defined: {names:?})"),
            )
        })?;
        let what = format!("`[[material]]` `{}`", m.name);
        let rho = positive(&what, "density_kg_m3", m.density_kg_m3)?;
        let e = positive(&what, "youngs_modulus_pa", m.youngs_modulus_pa)?;
        let g = match (m.shear_modulus_pa, m.poisson_ratio) {
            (Some(g), None) => positive(&what, "shear_modulus_pa", g)?,
            (None, Some(nu)) => {
                if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
                    return Err(Error::invalid(
                        &what,
                        format!("`poisson_ratio` = {nu} must be in (-1, 0.5)"),
                    ));
                }
                e / (2.0 * (1.0 + nu))
            }
            _ => {
                return Err(Error::invalid(
                    &what,
                    "give exactly one of `shear_modulus_pa` and `poisson_ratio`",
                ))
            }
        };
        Ok(Material {
            density_kg_m3: rho,
            youngs_modulus_pa: e,
            shear_modulus_pa: g,
        })
    }

    /// The shaft elements in order (with `count` expanded), validated.
    pub fn elements(&self) -> Result<Vec<ShaftElement>> {
        Ok(self.placed_elements()?.into_iter().map(|(_, e)| e).collect())
    }

    /// The shaft elements with their left node (element on nodes k, k+1), validated:
    /// the first starts at node 0, each later one on the previous one's span (stacked) or
    /// the next.
    pub fn placed_elements(&self) -> Result<Vec<(usize, ShaftElement)>> {
        if self.shaft.is_empty() {
            return Err(Error::invalid(
                "`[[shaft]]`",
                "the rotor needs at least one shaft element",
            ));
        }
        let mut out: Vec<(usize, ShaftElement)> = Vec::new();
        for (k, s) in self.shaft.iter().enumerate() {
            let item = format!("`[[shaft]]` #{}", k + 1);
            let length_m = positive(&item, "length_m", s.length_m)?;
            let outer = positive(&item, "outer_diameter_m", s.outer_diameter_m)?;
            let inner = s.inner_diameter_m;
            let annulus = |o_name: &str, o: f64, i_name: &str, i: f64| -> Result<()> {
                if !(i.is_finite() && i >= 0.0 && i < o) {
                    return Err(Error::invalid(
                        &item,
                        format!(
                            "`{i_name}` = {} must be in [0, {o_name} = {})",
                            fmt_value(i),
                            fmt_value(o)
                        ),
                    ));
                }
                Ok(())
            };
            annulus("outer_diameter_m", outer, "inner_diameter_m", inner)?;
            let outer_r = match s.outer_diameter_right_m {
                Some(v) => positive(&item, "outer_diameter_right_m", v)?,
                None => outer,
            };
            let inner_r = s.inner_diameter_right_m.unwrap_or(inner);
            annulus(
                "outer_diameter_right_m",
                outer_r,
                "inner_diameter_right_m",
                inner_r,
            )?;
            let count = s.count.unwrap_or(1);
            let max = crate::limits::MAX_SHAFT_ELEMENTS;
            if count == 0 || count > max - out.len() {
                return Err(Error::invalid(
                    &item,
                    format!(
                        "`count` = {count}: must be 1…{} (at most {max} shaft elements in all; {} before this one)",
                        max - out.len(),
                        out.len()
                    ),
                ));
            }
            let shear_method = match s.shear_method.as_deref() {
                None | Some("cowper") => ShearMethod::Cowper,
                Some("hutchinson") => ShearMethod::Hutchinson,
                Some(other) => {
                    return Err(Error::invalid(
                        &item,
                        format!("`shear_method` = \"{other}\": expected \"cowper\" or \"hutchinson\""),
                    ))
                }
            };
            let rotary_inertia = s.rotary_inertia.unwrap_or(true);
            let el = ShaftElement {
                length_m,
                outer_diameter_m: outer,
                inner_diameter_m: inner,
                outer_diameter_right_m: outer_r,
                inner_diameter_right_m: inner_r,
                material: self.material(&item, &s.material)?,
                shear_deformation: s.shear_deformation.unwrap_or(true),
                rotary_inertia,
                gyroscopic: s.gyroscopic.unwrap_or(rotary_inertia),
                shear_method,
            };
            let next = out.last().map_or(0, |(n, _)| n + 1);
            let first = match (s.node, out.last()) {
                (None, _) => next,
                (Some(0), None) => 0,
                (Some(n), Some(&(prev, _))) if n == prev || n == prev + 1 => n,
                (Some(n), _) => {
                    return Err(Error::invalid(
                        &item,
                        format!(
                            "`node` = {n}: an element starts on the previous element's left node \
                             (stacked) or the next one ({}); the first starts at node 0",
                            if out.is_empty() {
                                "0".to_string()
                            } else {
                                format!("{} or {next}", next - 1)
                            }
                        ),
                    ))
                }
            };
            for c in 0..count {
                // `count` copies on a stacked start go on successive spans from `first`.
                out.push((first + c, el));
            }
        }
        Ok(out)
    }

    /// Remarks on the model that are not errors: negative direct bearing stiffness
    /// (magnetic bearings, seals), which makes the rotor's own stiffness indefinite.
    pub fn notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        for (k, b) in self.bearing.iter().enumerate() {
            let negative = [&b.k_xx_n_m, &b.k_yy_n_m].iter().any(|c| match c {
                Coefficient::Value(v) => *v < 0.0,
                Coefficient::Table(vs) => vs.iter().any(|v| *v < 0.0),
            });
            if negative {
                notes.push(format!(
                    "`[[bearing]]` #{} ({}) has negative direct stiffness: accepted (magnetic \
                     bearing or seal); the rotor alone may then be unstable at low speed",
                    k + 1,
                    bearing_name(b)
                ));
            }
        }
        notes
    }

    fn disk(&self, item: &str, d: &DiskSpec) -> Result<Disk> {
        let inertia = [d.mass_kg, d.ip_kg_m2, d.id_kg_m2];
        let geometry = [d.width_m, d.outer_diameter_m, d.inner_diameter_m];
        let has_inertia = inertia.iter().any(Option::is_some);
        let has_geometry = geometry.iter().any(Option::is_some) || d.material.is_some();
        match (has_inertia, has_geometry) {
            (true, false) => {
                let (Some(m), Some(ip), Some(id)) = (d.mass_kg, d.ip_kg_m2, d.id_kg_m2) else {
                    return Err(Error::invalid(
                        item,
                        "give all of `mass_kg`, `ip_kg_m2`, `id_kg_m2`",
                    ));
                };
                Ok(Disk {
                    mass_kg: positive(item, "mass_kg", m)?,
                    ip_kg_m2: non_negative(item, "ip_kg_m2", ip)?,
                    id_kg_m2: non_negative(item, "id_kg_m2", id)?,
                })
            }
            (false, true) => {
                let (Some(w), Some(od), Some(idia), Some(mat)) = (
                    d.width_m,
                    d.outer_diameter_m,
                    d.inner_diameter_m,
                    d.material.as_ref(),
                ) else {
                    return Err(Error::invalid(
                        item,
                        "give all of `width_m`, `outer_diameter_m`, `inner_diameter_m`, `material`",
                    ));
                };
                let w = positive(item, "width_m", w)?;
                let od = positive(item, "outer_diameter_m", od)?;
                if !(idia.is_finite() && idia >= 0.0 && idia < od) {
                    return Err(Error::invalid(
                        item,
                        format!("`inner_diameter_m` = {idia} must be in [0, outer_diameter_m = {od})"),
                    ));
                }
                let mat = self.material(item, mat)?;
                Ok(Disk::from_geometry(mat.density_kg_m3, w, od, idia))
            }
            _ => Err(Error::invalid(
                item,
                "give either `mass_kg`, `ip_kg_m2`, `id_kg_m2` or `width_m`, `outer_diameter_m`, \
                 `inner_diameter_m`, `material` (not both, not neither)",
            )),
        }
    }

    /// Assemble M, D, G, Q, J_L, the unbalance and the speed-dependent bearing terms as a
    /// dense [`RotorModel`] (through [`FeRotorSpec::assemble_sparse`]; refused by the size
    /// guard when the dense matrices would not fit in memory).
    pub fn assemble(&self) -> Result<RotorModel> {
        self.assemble_sparse()?.to_dense()
    }

    /// Assemble into a [`SparseRotor`]: memory and time O(number of elements).
    pub fn assemble_sparse(&self) -> Result<SparseRotor> {
        let elements = self.placed_elements()?;
        let n_nodes = elements.last().map_or(0, |(n, _)| n + 2);
        let f = DOF_PER_NODE * n_nodes;
        let check_node = |item: &str, node: usize| -> Result<()> {
            if node < n_nodes {
                Ok(())
            } else {
                Err(Error::invalid(
                    item,
                    format!(
                        "node {node} does not exist: the shaft's {} elements have nodes 0..={}",
                        elements.len(),
                        n_nodes - 1
                    ),
                ))
            }
        };
        let mut t = Triplets::default();
        let mut last: Option<(ShaftElement, super::element::ElementMatrices)> = None;
        for (node, el) in &elements {
            // runs of identical elements (`count`) share one evaluation of the matrices
            if last.as_ref().is_none_or(|(e, _)| e != el) {
                last = Some((*el, el.matrices()));
            }
            let em = &last.as_ref().expect("set above").1;
            let o = DOF_PER_NODE * node;
            for i in 0..8 {
                for j in 0..8 {
                    t.add(Part::Mass, o + i, o + j, em.mass[(i, j)]);
                    t.add(Part::Stiffness, o + i, o + j, em.stiffness[(i, j)]);
                    t.add(Part::Gyroscopic, o + i, o + j, em.gyroscopic[(i, j)]);
                }
            }
        }
        for (k, d) in self.disk.iter().enumerate() {
            let item = format!("`[[disk]]` #{} (node {})", k + 1, d.node);
            check_node(&item, d.node)?;
            let (dm, dg) = self.disk(&item, d)?.matrices();
            let o = DOF_PER_NODE * d.node;
            for i in 0..4 {
                for j in 0..4 {
                    t.add(Part::Mass, o + i, o + j, dm[(i, j)]);
                    t.add(Part::Gyroscopic, o + i, o + j, dg[(i, j)]);
                }
            }
        }
        for (k, p) in self.point_mass.iter().enumerate() {
            let item = format!("`[[point_mass]]` #{} (node {})", k + 1, p.node);
            check_node(&item, p.node)?;
            let m = positive(&item, "mass_kg", p.mass_kg)?;
            let my = match p.mass_y_kg {
                Some(v) => positive(&item, "mass_y_kg", v)?,
                None => m,
            };
            let o = DOF_PER_NODE * p.node;
            t.add(Part::Mass, o, o, m);
            t.add(Part::Mass, o + 1, o + 1, my);
        }
        let mut speed_terms = Vec::new();
        for (k, b) in self.bearing.iter().enumerate() {
            let item = match &b.name {
                Some(n) => format!("`[[bearing]]` #{} (`{n}`, node {})", k + 1, b.node),
                None => format!("`[[bearing]]` #{} (node {})", k + 1, b.node),
            };
            check_node(&item, b.node)?;
            let o = DOF_PER_NODE * b.node;
            let table = bearing_table(&item, b)?;
            let added = [b.mxx_kg, b.mxy_kg, b.myx_kg, b.myy_kg];
            for (idx, (i, j)) in [(0, 0), (0, 1), (1, 0), (1, 1)].into_iter().enumerate() {
                if let Some(v) = added[idx] {
                    let names = ["mxx_kg", "mxy_kg", "myx_kg", "myy_kg"];
                    t.add(Part::Mass, o + i, o + j, finite(&item, names[idx], v)?);
                }
            }
            match table {
                BearingTable::Constant(kc, cc) => {
                    for (idx, (i, j)) in [(0, 0), (0, 1), (1, 0), (1, 1)].into_iter().enumerate() {
                        t.add(Part::Stiffness, o + i, o + j, kc[idx]);
                        t.add(Part::Damping, o + i, o + j, cc[idx]);
                    }
                }
                BearingTable::Speeds(speeds_rad_s, ks, cs) => {
                    let mut map = Mat::<f64>::zeros(f, 2);
                    map[(o, 0)] = 1.0;
                    map[(o + 1, 1)] = 1.0;
                    let interpolation = b.interpolation.unwrap_or_default();
                    crate::rotor::table::check(interpolation, speeds_rad_s.len(), &item)?;
                    speed_terms.push(SpeedTerm {
                        name: bearing_name(b),
                        map,
                        speeds_rad_s,
                        stiffness: ks,
                        damping: cs,
                        interpolation,
                    });
                }
            }
        }
        let mut unbalance = vec![Complex64::new(0.0, 0.0); f];
        for (k, u) in self.unbalance.iter().enumerate() {
            let item = format!("`[[unbalance]]` #{} (node {})", k + 1, u.node);
            check_node(&item, u.node)?;
            let me = non_negative(&item, "magnitude_kg_m", u.magnitude_kg_m)?;
            let phi = finite(&item, "phase_deg", u.phase_deg)?.to_radians();
            let c = Complex64::from_polar(me, phi);
            let o = DOF_PER_NODE * u.node;
            // F_x = Re(c e^{iΩt}) Ω², F_y = Re(−i c e^{iΩt}) Ω² = me Ω² sin(Ωt + φ)
            unbalance[o] += c;
            unbalance[o + 1] += Complex64::new(0.0, -1.0) * c;
        }
        check_node("`actuator_node`", self.actuator_node)?;
        let mut bearing_jacobian = Mat::<f64>::zeros(2, f);
        bearing_jacobian[(0, DOF_PER_NODE * self.actuator_node)] = 1.0;
        bearing_jacobian[(1, DOF_PER_NODE * self.actuator_node + 1)] = 1.0;
        let dof_names = (0..n_nodes)
            .flat_map(|n| {
                [
                    format!("x{n}"),
                    format!("y{n}"),
                    format!("alpha{n}"),
                    format!("beta{n}"),
                ]
            })
            .collect();
        SparseRotor::from_triplets(f, t, bearing_jacobian, unbalance, dof_names, speed_terms)
    }
}

fn non_negative(item: &str, field: &str, v: f64) -> Result<f64> {
    if v.is_finite() && (0.0..=MAX_MAGNITUDE).contains(&v) {
        Ok(v)
    } else {
        Err(Error::invalid(
            item,
            format!("`{field}` = {} must be 0…1e15 (SI units)", fmt_value(v)),
        ))
    }
}

fn bearing_name(b: &BearingSpec) -> String {
    b.name
        .clone()
        .unwrap_or_else(|| format!("bearing at node {}", b.node))
}

enum BearingTable {
    Constant([f64; 4], [f64; 4]),
    Speeds(Vec<f64>, Vec<[f64; 4]>, Vec<[f64; 4]>),
}

fn bearing_table(item: &str, b: &BearingSpec) -> Result<BearingTable> {
    let names = [
        "kxx_n_per_m",
        "kxy_n_per_m",
        "kyx_n_per_m",
        "kyy_n_per_m",
        "cxx_n_s_per_m",
        "cxy_n_s_per_m",
        "cyx_n_s_per_m",
        "cyy_n_s_per_m",
    ];
    let zero = Coefficient::Value(0.0);
    let coefs = [
        &b.k_xx_n_m,
        b.k_xy_n_m.as_ref().unwrap_or(&zero),
        b.k_yx_n_m.as_ref().unwrap_or(&zero),
        &b.k_yy_n_m,
        b.c_xx_ns_m.as_ref().unwrap_or(&zero),
        b.c_xy_ns_m.as_ref().unwrap_or(&zero),
        b.c_yx_ns_m.as_ref().unwrap_or(&zero),
        b.c_yy_ns_m.as_ref().unwrap_or(&zero),
    ];
    let n = match &b.speeds_hz {
        None => 1,
        Some(s) => {
            if s.is_empty()
                || !s.iter().all(|v| v.is_finite() && *v >= 0.0)
                || !s.windows(2).all(|w| w[1] > w[0])
            {
                let bad = s
                    .iter()
                    .enumerate()
                    .find(|(i, v)| !(v.is_finite() && **v >= 0.0) || (*i > 0 && **v <= s[i - 1]))
                    .map(|(i, v)| format!(" (entry {i} = {})", fmt_value(*v)))
                    .unwrap_or_default();
                return Err(Error::invalid(
                    item,
                    format!(
                        "`speeds_hz` ({} entries) must be non-empty, finite, >= 0 and strictly increasing{bad}",
                        s.len()
                    ),
                ));
            }
            s.len()
        }
    };
    let mut rows = vec![[0.0f64; 8]; n];
    for (c, (coef, name)) in coefs.iter().zip(names).enumerate() {
        match coef {
            Coefficient::Value(v) => {
                finite(item, name, *v)?;
                for r in rows.iter_mut() {
                    r[c] = *v;
                }
            }
            Coefficient::Table(vs) => {
                if b.speeds_hz.is_none() || vs.len() != n {
                    return Err(Error::invalid(
                        item,
                        format!(
                            "`{name}` is a list of {} values: lists need `speeds_hz` of the same length{}",
                            vs.len(),
                            b.speeds_hz
                                .as_ref()
                                .map(|s| format!(" (has {})", s.len()))
                                .unwrap_or_default()
                        ),
                    ));
                }
                for (r, v) in rows.iter_mut().zip(vs) {
                    r[c] = finite(item, name, *v)?;
                }
            }
        }
    }
    for r in &rows {
        if r[4] < 0.0 || r[7] < 0.0 {
            return Err(Error::invalid(
                item,
                format!(
                    "direct damping c_xx = {}, c_yy = {} must be >= 0 (direct stiffness may be \
                     negative)",
                    r[4], r[7]
                ),
            ));
        }
    }
    let split = |r: &[f64; 8]| ([r[0], r[1], r[2], r[3]], [r[4], r[5], r[6], r[7]]);
    match &b.speeds_hz {
        Some(s) if s.len() > 1 => {
            let (ks, cs) = rows.iter().map(split).unzip();
            Ok(BearingTable::Speeds(
                s.iter().map(|h| h * 2.0 * std::f64::consts::PI).collect(),
                ks,
                cs,
            ))
        }
        _ => {
            let (k, c) = split(&rows[0]);
            Ok(BearingTable::Constant(k, c))
        }
    }
}
