//! ROSS 2.x rotor files (`ross.Rotor.save("r.toml")`) read into hydrorotor's FE form
//! ([`FeRotorSpec`]), so that the assembly (eq. 22) is the same whatever wrote the file.
//!
//! A ROSS file is recognised by its content: a top-level `ross_version` or element tables
//! named `<Class>_<tag>` (`ShaftElement_…`, `DiskElement_…`, `BearingElement_…`, …). ROSS
//! has six coordinates per node (x, y, z, α, β, θ); its lateral coordinates x, y, α, β are
//! hydrorotor's (same order and signs), and the axial and torsional ones are uncoupled from
//! them in ROSS's matrices, so dropping them leaves the lateral modes unchanged.
//!
//! What is read, per ROSS element:
//! - `ShaftElement`: `L`, `idl`, `odl`, `idr`, `odr` (hollow, tapered), `n` (elements with the
//!   same `n` are stacked on one span, as ROSS does for layered sections), `shear_effects`,
//!   `rotary_inertia`, `gyroscopic`, `shear_method_calc` (`cowper`, `hutchinson`),
//!   `material` (`rho`, `E`, `G_s`). Refused: non-zero `axial_force`, `torque`, `alpha`, `beta`.
//! - `DiskElement`: `n`, `m`, `Id`, `Ip`.
//! - `PointMass` on a shaft node: `m` or `mx`, `my`.
//! - `BearingElement`, `SealElement` and ROSS's bearing and seal classes that save their
//!   coefficients (`BallBearingElement`, `TiltingPad`, `LabyrinthSeal`, …): `kxx … cyy`,
//!   `frequency` (rad/s), constant `mxx … myy`. Tables of 2–3 rows are interpolated as ROSS
//!   does, of 4 or more linearly (see [`crate::rotor::table`]); the choice is a note.
//!   Axial `kzz`, `czz`, `mzz` are dropped (no axial coordinate) with a note.
//! - Refused, naming the element: `MagneticBearingElement` (a controller, not a coefficient
//!   table), any element with `n_link` (links between nodes, support point masses),
//!   `CouplingElement`, `GearElement`, and any class not listed here.
//!
//! ROSS ignores top-level keys that start with `_`, so a ROSS file may carry a
//! `[_hydrorotor]` table that ROSS loads past:
//! ```toml
//! [_hydrorotor]
//! actuator_node = 6          # default: the node of the first bearing (not a seal)
//! interpolation = "linear"   # tables of 2-3 rows: "ross" (default) or "linear"
//! [[_hydrorotor.unbalance]]  # optional, as `[[unbalance]]` in the FE form
//! node = 2
//! magnitude_kg_m = 1e-4
//! phase_deg = 0.0
//! ```
//!
//! [`ross_bearing_toml`] writes the other direction: a coefficient table (e.g. the actuator
//! as a bearing, `system support`) as a ROSS `BearingElement` block.

use super::fe::assembly::{
    BearingSpec, Coefficient, DiskSpec, FeRotorSpec, MaterialSpec, PointMassSpec, ShaftSpec, UnbalanceSpec,
};
use super::table::{Interpolation, ROSS_MAX_ROWS};
use crate::error::{fmt_value, Error, Result};
use std::f64::consts::PI;
use toml::{Table, Value};

/// A ROSS file read into the FE form, with what the reader had to decide.
#[derive(Debug, Clone, PartialEq)]
pub struct RossImport {
    /// The FE description.
    pub spec: FeRotorSpec,
    /// The ROSS version that wrote the file (`ross_version`), if given.
    pub ross_version: Option<String>,
    /// Decisions and dropped data, one sentence each.
    pub notes: Vec<String>,
}

/// Whether the top-level table of a TOML file is a ROSS rotor.
pub fn is_ross(table: &Table) -> bool {
    table.contains_key("ross_version")
        || table.keys().any(|k| {
            ["ShaftElement_", "DiskElement_", "BearingElement_"]
                .iter()
                .any(|p| k.starts_with(p))
        })
}

/// Bearing and seal classes of ROSS 2.3.0 whose saved files hold the coefficient tables.
const BEARING_CLASSES: [&str; 13] = [
    "BearingElement",
    "SealElement",
    "BallBearingElement",
    "RollerBearingElement",
    "BearingFluidFlow",
    "CylindricalBearing",
    "PlainJournal",
    "TiltingPad",
    "SqueezeFilmDamper",
    "ThrustPad",
    "LabyrinthSeal",
    "HolePatternSeal",
    "HybridSeal",
];

/// Largest magnitude of a number in a ROSS file, SI units (as in the FE form: above it a
/// value is a unit error and the assembled matrices lose every other entry to rounding).
const MAX_MAGNITUDE: f64 = 1e15;

/// A TOML value for a message, cut to a few characters (a long array is not printed whole).
fn shown(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s
    }
}

/// One element table with its key, for typed access with errors naming it.
struct El<'a> {
    /// The element's key in the file.
    key: &'a str,
    /// How messages name it: `ROSS element `ShaftElement_…`` or `[_hydrorotor]`.
    what: String,
    t: &'a Table,
}

impl<'a> El<'a> {
    fn element(key: &'a str, t: &'a Table) -> Self {
        El {
            key,
            what: format!("ROSS element `{key}`"),
            t,
        }
    }

    fn err(&self, msg: impl Into<String>) -> Error {
        Error::invalid(self.what.clone(), msg.into())
    }

    /// A number, finite and within ±1e15.
    fn num(&self, field: &str) -> Result<Option<f64>> {
        let v = match self.t.get(field) {
            None => return Ok(None),
            Some(Value::Float(v)) => *v,
            Some(Value::Integer(v)) => *v as f64,
            Some(other) => return Err(self.err(format!("`{field}` = {} is not a number", shown(other)))),
        };
        if !(v.is_finite() && v.abs() <= MAX_MAGNITUDE) {
            return Err(self.err(format!(
                "`{field}` = {} must be finite with |value| ≤ 1e15 (SI units)",
                fmt_value(v)
            )));
        }
        Ok(Some(v))
    }

    fn req(&self, field: &str) -> Result<f64> {
        self.num(field)?
            .ok_or_else(|| self.err(format!("`{field}` is missing")))
    }

    /// A required number > 0.
    fn pos(&self, field: &str) -> Result<f64> {
        let v = self.req(field)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(format!("`{field}` = {} must be > 0", fmt_value(v))))
        }
    }

    /// A required number >= 0.
    fn nonneg(&self, field: &str) -> Result<f64> {
        let v = self.req(field)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(format!("`{field}` = {} must be >= 0", fmt_value(v))))
        }
    }

    fn node(&self) -> Result<usize> {
        match self.t.get("n") {
            Some(Value::Integer(v)) if *v >= 0 => Ok(*v as usize),
            Some(other) => Err(self.err(format!("`n` = {} must be a node number >= 0", shown(other)))),
            None => Err(self.err("`n` (its node) is missing")),
        }
    }

    fn flag(&self, field: &str, default: bool) -> Result<bool> {
        match self.t.get(field) {
            None => Ok(default),
            Some(Value::Boolean(b)) => Ok(*b),
            Some(other) => Err(self.err(format!("`{field}` = {} is not true/false", shown(other)))),
        }
    }

    /// A coefficient saved as a number or a list of numbers, each finite and within ±1e15.
    fn list(&self, field: &str) -> Result<Option<Vec<f64>>> {
        match self.t.get(field) {
            None => Ok(None),
            Some(Value::Array(a)) => {
                if a.is_empty() {
                    return Err(self.err(format!("`{field}` is an empty list")));
                }
                a.iter()
                    .enumerate()
                    .map(|(i, v)| {
                        let x = match v {
                            Value::Float(x) => *x,
                            Value::Integer(x) => *x as f64,
                            other => {
                                return Err(
                                    self.err(format!("`{field}`[{i}] = {} is not a number", shown(other)))
                                )
                            }
                        };
                        if x.is_finite() && x.abs() <= MAX_MAGNITUDE {
                            Ok(x)
                        } else {
                            Err(self.err(format!(
                                "`{field}`[{i}] = {} must be finite with |value| ≤ 1e15 (SI units)",
                                fmt_value(x)
                            )))
                        }
                    })
                    .collect::<Result<Vec<_>>>()
                    .map(Some)
            }
            Some(_) => self.num(field).map(|v| v.map(|x| vec![x])),
        }
    }

    fn refuse_nonzero(&self, field: &str, why: &str) -> Result<()> {
        match self.num(field)? {
            Some(v) if v != 0.0 => Err(self.err(format!("`{field}` = {}: {why}", fmt_value(v)))),
            _ => Ok(()),
        }
    }
}

/// Read a ROSS rotor from its parsed top-level table.
pub fn from_ross_table(table: &Table) -> Result<RossImport> {
    let mut notes = Vec::new();
    let ross_version = table
        .get("ross_version")
        .and_then(|v| v.as_str())
        .map(String::from);
    let options = match table.get("_hydrorotor") {
        None => Table::new(),
        Some(Value::Table(t)) => t.clone(),
        Some(_) => return Err(Error::invalid("`_hydrorotor`", "must be a table ([_hydrorotor])")),
    };
    let opt = El {
        key: "_hydrorotor",
        what: "`[_hydrorotor]`".into(),
        t: &options,
    };
    for k in options.keys() {
        if !["actuator_node", "interpolation", "unbalance"].contains(&k.as_str()) {
            return Err(opt.err(format!(
                "unknown key `{k}` (known: actuator_node, interpolation, unbalance)"
            )));
        }
    }
    let small_tables = match options.get("interpolation").map(|v| v.as_str()) {
        None => Interpolation::Ross,
        Some(Some("ross")) => Interpolation::Ross,
        Some(Some("linear")) => Interpolation::Linear,
        Some(_) => {
            return Err(opt.err(format!(
                "`interpolation` = {}: expected \"ross\" or \"linear\"",
                shown(&options["interpolation"])
            )))
        }
    };

    let mut shafts: Vec<(usize, &str, ShaftSpec)> = Vec::new();
    let mut materials: Vec<MaterialSpec> = Vec::new();
    let mut disks: Vec<(&str, DiskSpec)> = Vec::new();
    let mut points = Vec::new();
    let mut bearings: Vec<(bool, &str, BearingSpec)> = Vec::new();
    let mut axial_dropped = Vec::new();
    let mut table_rules = Vec::new();
    for (key, value) in table {
        if key == "ross_version" || key == "parameters" || key.starts_with('_') {
            continue;
        }
        let Value::Table(t) = value else {
            return Err(Error::invalid(
                format!("ROSS key `{key}`"),
                "is not an element table",
            ));
        };
        let el = El::element(key, t);
        let class = key.split('_').next().unwrap_or(key);
        if t.get("n_link").is_some() {
            return Err(el.err(
                "has `n_link`: links between nodes (supports with their own point mass) cannot \
                 be expressed in hydrorotor's rotor (a bearing joins a node to ground)",
            ));
        }
        match class {
            "ShaftElement" => {
                let node = el.node()?;
                let spec = shaft(&el, &mut materials)?;
                shafts.push((node, key, spec));
            }
            "DiskElement" => disks.push((
                key.as_str(),
                DiskSpec {
                    node: el.node()?,
                    mass_kg: Some(el.pos("m")?),
                    ip_kg_m2: Some(el.nonneg("Ip")?),
                    id_kg_m2: Some(el.nonneg("Id")?),
                    width_m: None,
                    outer_diameter_m: None,
                    inner_diameter_m: None,
                    material: None,
                },
            )),
            "PointMass" => {
                let m = el.num("m")?;
                let mx = el.num("mx")?.or(m).ok_or_else(|| el.err("needs `m` or `mx`"))?;
                let my = el.num("my")?.or(m).unwrap_or(mx);
                for (field, v) in [("mx", mx), ("my", my)] {
                    if v <= 0.0 {
                        return Err(el.err(format!("`{field}` = {} must be > 0", fmt_value(v))));
                    }
                }
                points.push((
                    key.as_str(),
                    PointMassSpec {
                        node: el.node()?,
                        mass_kg: mx,
                        mass_y_kg: Some(my),
                    },
                ));
            }
            c if BEARING_CLASSES.contains(&c) => {
                let (b, axial, rule) = bearing(&el, small_tables)?;
                if axial {
                    axial_dropped.push(key.clone());
                }
                if let Some(r) = rule {
                    table_rules.push(r);
                }
                bearings.push((c.contains("Seal"), key.as_str(), b));
            }
            "MagneticBearingElement" => {
                return Err(el.err(
                    "is a magnetic bearing with a PID controller: hydrorotor reads coefficient \
                     tables only; give its equivalent kxx … cyy over frequency as a \
                     BearingElement (negative direct stiffness is accepted)",
                ))
            }
            "CouplingElement" | "GearElement" | "GearElementTVMS" => {
                return Err(el.err(format!(
                    "{class} links two shafts or gear meshes: not expressible in hydrorotor's \
                     single-shaft rotor"
                )))
            }
            other => {
                return Err(el.err(format!(
                    "element class `{other}` is not read by hydrorotor (read: ShaftElement, \
                     DiskElement, PointMass, {})",
                    BEARING_CLASSES.join(", ")
                )))
            }
        }
    }
    if shafts.is_empty() {
        return Err(Error::invalid(
            "ROSS file",
            "has no ShaftElement: a rotor needs at least one",
        ));
    }
    // ROSS sorts the shaft elements by n; equal n are layers of one span.
    shafts.sort_by_key(|(n, _, _)| *n);
    let mut prev: Option<usize> = None;
    for (n, key, s) in shafts.iter_mut() {
        let ok = match prev {
            None => *n == 0,
            Some(p) => *n == p || *n == p + 1,
        };
        if !ok {
            return Err(Error::invalid(
                format!("ROSS element `{key}`"),
                format!(
                    "`n` = {n}: shaft elements must number their spans 0, 1, 2, … without gaps \
                     (previous span {})",
                    prev.map_or("none".into(), |p| p.to_string())
                ),
            ));
        }
        s.node = Some(*n);
        prev = Some(*n);
    }
    let last_node = prev.unwrap_or(0) + 1;
    for (key, p) in &points {
        if p.node > last_node {
            return Err(Error::invalid(
                format!("ROSS element `{key}`"),
                format!(
                    "is on node {} beyond the shaft (nodes 0..={last_node}): a support point mass \
                     needs a bearing with n_link, which hydrorotor cannot express",
                    p.node
                ),
            ));
        }
    }
    if !axial_dropped.is_empty() {
        notes.push(format!(
            "axial coefficients (kzz, czz, mzz) of {} dropped: hydrorotor's rotor is lateral \
             only, and they do not couple with the lateral coordinates in ROSS",
            axial_dropped.join(", ")
        ));
    }
    notes.extend(table_rules);
    let off_shaft = disks
        .iter()
        .map(|(k, d)| (*k, d.node))
        .chain(bearings.iter().map(|(_, k, b)| (*k, b.node)))
        .find(|(_, n)| *n > last_node);
    if let Some((key, n)) = off_shaft {
        return Err(Error::invalid(
            format!("ROSS element `{key}`"),
            format!("`n` = {n} is beyond the shaft (nodes 0..={last_node})"),
        ));
    }
    bearings.sort_by_key(|(_, _, b)| b.node);
    let actuator_node = match options.get("actuator_node") {
        Some(Value::Integer(v)) if *v >= 0 => {
            notes.push(format!("actuator node {v} (from [_hydrorotor])"));
            *v as usize
        }
        Some(other) => {
            return Err(opt.err(format!(
                "`actuator_node` = {} must be a node number >= 0",
                shown(other)
            )))
        }
        None => {
            let (_, _, first) = bearings.iter().find(|(seal, _, _)| !seal).ok_or_else(|| {
                Error::invalid(
                    "ROSS file",
                    "has no bearing to put the actuator on: set [_hydrorotor] actuator_node",
                )
            })?;
            notes.push(format!(
                "actuator on node {} (the first bearing, `{}`); set [_hydrorotor] \
                 actuator_node to choose another",
                first.node,
                first.name.as_deref().unwrap_or("?")
            ));
            first.node
        }
    };
    let unbalance: Vec<UnbalanceSpec> = match options.get("unbalance") {
        None => Vec::new(),
        Some(v) => v
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| opt.err(format!("`unbalance`: {}", e.message())))?,
    };
    let spec = FeRotorSpec {
        actuator_node,
        material: materials,
        shaft: shafts.into_iter().map(|(_, _, s)| s).collect(),
        disk: disks.into_iter().map(|(_, d)| d).collect(),
        point_mass: points.into_iter().map(|(_, p)| p).collect(),
        bearing: bearings.into_iter().map(|(_, _, b)| b).collect(),
        unbalance,
    };
    notes.extend(spec.notes());
    Ok(RossImport {
        spec,
        ross_version,
        notes,
    })
}

fn shaft(el: &El, materials: &mut Vec<MaterialSpec>) -> Result<ShaftSpec> {
    for (field, why) in [
        ("axial_force", "axial load stiffening is not modelled"),
        ("torque", "torque stiffening is not modelled"),
        ("alpha", "proportional shaft damping is not modelled"),
        ("beta", "proportional shaft damping is not modelled"),
    ] {
        el.refuse_nonzero(field, why)?;
    }
    let Some(Value::Table(mt)) = el.t.get("material") else {
        return Err(el.err("`material` table is missing"));
    };
    let m = El {
        key: el.key,
        what: format!("{} `material`", el.what),
        t: mt,
    };
    let name = mt
        .get("name")
        .and_then(|v| v.as_str())
        .unwrap_or("material")
        .to_string();
    let spec = MaterialSpec {
        name: name.clone(),
        density_kg_m3: m.pos("rho")?,
        youngs_modulus_pa: m.pos("E")?,
        shear_modulus_pa: Some(m.pos("G_s")?),
        poisson_ratio: None,
    };
    // One MaterialSpec per distinct material; a name reused with other values gets a suffix.
    let same = |a: &MaterialSpec| {
        a.density_kg_m3 == spec.density_kg_m3
            && a.youngs_modulus_pa == spec.youngs_modulus_pa
            && a.shear_modulus_pa == spec.shear_modulus_pa
    };
    let material = match materials.iter().find(|a| same(a) && a.name.starts_with(&name)) {
        Some(a) => a.name.clone(),
        None => {
            let taken = materials.iter().filter(|a| a.name.starts_with(&name)).count();
            let unique = if taken == 0 {
                name
            } else {
                format!("{name}#{}", taken + 1)
            };
            materials.push(MaterialSpec {
                name: unique.clone(),
                ..spec
            });
            unique
        }
    };
    let shear_method = match el.t.get("shear_method_calc") {
        None => None,
        Some(Value::String(s)) if s == "cowper" || s == "hutchinson" => Some(s.clone()),
        Some(other) => {
            return Err(el.err(format!(
                "`shear_method_calc` = {}: expected \"cowper\" or \"hutchinson\"",
                shown(other)
            )))
        }
    };
    let odl = el.pos("odl")?;
    let idl = el.nonneg("idl")?;
    let odr = match el.num("odr")? {
        Some(_) => el.pos("odr")?,
        None => odl,
    };
    let idr = match el.num("idr")? {
        Some(_) => el.nonneg("idr")?,
        None => idl,
    };
    for (i_name, i, o_name, o) in [("idl", idl, "odl", odl), ("idr", idr, "odr", odr)] {
        if i >= o {
            return Err(el.err(format!(
                "`{i_name}` = {} must be less than `{o_name}` = {}",
                fmt_value(i),
                fmt_value(o)
            )));
        }
    }
    Ok(ShaftSpec {
        length_m: el.pos("L")?,
        outer_diameter_m: odl,
        inner_diameter_m: idl,
        material,
        count: None,
        shear_deformation: Some(el.flag("shear_effects", true)?),
        rotary_inertia: Some(el.flag("rotary_inertia", true)?),
        gyroscopic: Some(el.flag("gyroscopic", true)?),
        outer_diameter_right_m: Some(odr),
        inner_diameter_right_m: Some(idr),
        shear_method,
        node: None,
    })
}

/// A ROSS bearing or seal: the spec, whether non-zero axial coefficients were dropped, and a
/// note on how its table is interpolated (when it has one).
fn bearing(el: &El, small_tables: Interpolation) -> Result<(BearingSpec, bool, Option<String>)> {
    let freq = el.list("frequency")?;
    let rows = freq.as_ref().map_or(1, Vec::len);
    let get = |field: &str, default: Option<&str>| -> Result<Vec<f64>> {
        let v = match el.list(field)? {
            Some(v) => v,
            None => match default {
                Some(d) => return el.list(d).map(|v| v.unwrap_or_else(|| vec![0.0])),
                None => vec![0.0],
            },
        };
        match v.len() {
            1 => Ok(vec![v[0]; rows]),
            n if n == rows => Ok(v),
            n => Err(el.err(format!("`{field}` has {n} values but `frequency` has {rows}"))),
        }
    };
    if el.t.get("kxx").is_none() {
        return Err(el.err("`kxx` is missing (a ROSS bearing or seal always has it)"));
    }
    let kxx = get("kxx", None)?;
    let coefs = [
        kxx.clone(),
        get("kxy", None)?,
        get("kyx", None)?,
        get("kyy", Some("kxx"))?,
        get("cxx", None)?,
        get("cxy", None)?,
        get("cyx", None)?,
        get("cyy", Some("cxx"))?,
    ];
    for (field, v) in [("cxx", &coefs[4]), ("cyy", &coefs[7])] {
        if let Some(i) = v.iter().position(|x| *x < 0.0) {
            return Err(el.err(format!(
                "`{field}`[{i}] = {}: direct damping must be >= 0 (direct stiffness may be \
                 negative)",
                fmt_value(v[i])
            )));
        }
    }
    let mut added = [None; 4];
    for (i, (field, default)) in [("mxx", None), ("mxy", None), ("myx", None), ("myy", Some("mxx"))]
        .into_iter()
        .enumerate()
    {
        let v = get(field, default)?;
        if let Some(i) = v.iter().position(|x| *x != v[0]) {
            return Err(el.err(format!(
                "`{field}` varies with frequency ([0] = {}, [{i}] = {}): a speed-dependent added \
                 mass cannot be expressed (hydrorotor's mass matrix does not depend on speed)",
                fmt_value(v[0]),
                fmt_value(v[i])
            )));
        }
        if (field == "mxx" || field == "myy") && v[0] < 0.0 {
            return Err(el.err(format!(
                "`{field}` = {}: direct added mass must be >= 0 (the mass matrix must stay \
                 positive definite)",
                fmt_value(v[0])
            )));
        }
        if v[0] != 0.0 {
            added[i] = Some(v[0]);
        }
    }
    let axial = ["kzz", "czz", "mzz"]
        .iter()
        .map(|f| el.list(f))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .flatten()
        .flatten()
        .any(|x| x != 0.0);
    let speeds_hz = match &freq {
        Some(f) if f.len() > 1 => {
            if let Some(i) = f.windows(2).position(|w| w[1] <= w[0]) {
                return Err(el.err(format!(
                    "`frequency` must be strictly increasing: [{i}] = {}, [{}] = {} (rad/s)",
                    fmt_value(f[i]),
                    i + 1,
                    fmt_value(f[i + 1])
                )));
            }
            Some(f.iter().map(|w| w / (2.0 * PI)).collect::<Vec<f64>>())
        }
        _ => None,
    };
    let tag =
        el.t.get("tag")
            .and_then(|v| v.as_str())
            .map(String::from)
            .unwrap_or_else(|| el.key.to_string());
    let (interpolation, rule) = match &speeds_hz {
        None => (None, None),
        Some(_) if rows > ROSS_MAX_ROWS => (
            Some(Interpolation::Linear),
            Some(format!(
                "`{tag}`: its {rows}-row table is interpolated linearly (held beyond its ends); \
                 ROSS fits a smoothing spline (FITPACK, s = {rows}) there, which misses the rows \
                 by up to ~1e-3 relative and extrapolates: results near the rows agree to that \
                 order, away from them they can differ more"
            )),
        ),
        Some(_) => (
            Some(small_tables),
            Some(format!(
                "`{tag}`: its {rows}-row table is interpolated {}",
                match small_tables {
                    Interpolation::Ross => format!(
                        "as ROSS does ({}, extrapolated beyond its ends)",
                        if rows == 2 { "linear" } else { "quadratic" }
                    ),
                    Interpolation::Linear => "linearly (held beyond its ends)".to_string(),
                }
            )),
        ),
    };
    let tabled = speeds_hz.is_some();
    let coef = |v: &Vec<f64>| {
        if tabled {
            Coefficient::Table(v.clone())
        } else {
            Coefficient::Value(v[0])
        }
    };
    let spec = BearingSpec {
        name: Some(tag),
        node: el.node()?,
        interpolation,
        mxx_kg: added[0],
        mxy_kg: added[1],
        myx_kg: added[2],
        myy_kg: added[3],
        speeds_hz,
        k_xx_n_m: coef(&coefs[0]),
        k_xy_n_m: Some(coef(&coefs[1])),
        k_yx_n_m: Some(coef(&coefs[2])),
        k_yy_n_m: coef(&coefs[3]),
        c_xx_ns_m: Some(coef(&coefs[4])),
        c_xy_ns_m: Some(coef(&coefs[5])),
        c_yx_ns_m: Some(coef(&coefs[6])),
        c_yy_ns_m: Some(coef(&coefs[7])),
    };
    Ok((spec, axial, rule))
}

/// A bearing coefficient table over frequency, as ROSS's `BearingElement` takes it.
#[derive(Debug, Clone, PartialEq)]
pub struct RossBearingTable {
    /// Element tag (ROSS key `BearingElement_<tag>`).
    pub tag: String,
    /// Node the bearing sits on.
    pub node: usize,
    /// Frequencies, Hz (written in rad/s, ROSS's unit).
    pub freqs_hz: Vec<f64>,
    /// `[k_xx, k_xy, k_yx, k_yy]` per frequency, N/m.
    pub stiffness_n_per_m: Vec<[f64; 4]>,
    /// `[c_xx, c_xy, c_yx, c_yy]` per frequency, N·s/m.
    pub damping_n_s_per_m: Vec<[f64; 4]>,
}

/// The ROSS `BearingElement` TOML block of `t`, in the form `Rotor.save` writes (so that
/// `Rotor.load` reads it when the block is added to a saved rotor file, and
/// `ross.utils.load_data` + `BearingElement.read_toml_data` read it alone). Numbers are
/// written with full precision (shortest round trip).
pub fn ross_bearing_toml(t: &RossBearingTable) -> Result<String> {
    let n = t.freqs_hz.len();
    if n == 0 || t.stiffness_n_per_m.len() != n || t.damping_n_s_per_m.len() != n {
        return Err(Error::invalid(
            "ROSS bearing table",
            format!(
                "needs one stiffness and damping row per frequency ({n} frequencies, {} and {} rows)",
                t.stiffness_n_per_m.len(),
                t.damping_n_s_per_m.len()
            ),
        ));
    }
    if let Some(bad) = t
        .stiffness_n_per_m
        .iter()
        .chain(&t.damping_n_s_per_m)
        .flatten()
        .chain(&t.freqs_hz)
        .find(|v| !v.is_finite())
    {
        return Err(Error::invalid(
            "ROSS bearing table",
            format!("holds {bad}, not finite"),
        ));
    }
    let list =
        |f: &dyn Fn(usize) -> f64| -> Value { Value::Array((0..n).map(|i| Value::Float(f(i))).collect()) };
    let mut b = Table::new();
    b.insert("n".into(), Value::Integer(t.node as i64));
    b.insert("tag".into(), Value::String(t.tag.clone()));
    b.insert("scale_factor".into(), Value::Integer(1));
    b.insert("color".into(), Value::String("#355d7a".into()));
    b.insert("frequency".into(), list(&|i| t.freqs_hz[i] * 2.0 * PI));
    for (k, name) in ["kxx", "kxy", "kyx", "kyy"].iter().enumerate() {
        b.insert((*name).into(), list(&|i| t.stiffness_n_per_m[i][k]));
    }
    for (k, name) in ["cxx", "cxy", "cyx", "cyy"].iter().enumerate() {
        b.insert((*name).into(), list(&|i| t.damping_n_s_per_m[i][k]));
    }
    for name in ["kzz", "czz", "mxx", "mxy", "myx", "myy", "mzz"] {
        b.insert(name.into(), list(&|_| 0.0));
    }
    let mut top = Table::new();
    top.insert(format!("BearingElement_{}", t.tag), Value::Table(b));
    toml::to_string(&top).map_err(|e| Error::invalid("ROSS bearing table", e.to_string()))
}
