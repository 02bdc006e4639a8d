//! State-space models as JSON files, for other tools (python-control, MATLAB, Julia) and for
//! versioning: `{"format", "description", "domain", "dt_s", "states", "inputs", "outputs",
//! "a", "b", "c", "d"}` with row-major matrices (`a[i][j]` = A_ij) and SI names with units.
//!
//! - `domain = "continuous"`: `ẋ = A x + B u, y = C x + D u`, `dt_s = null`.
//! - `domain = "discrete"`: `x_{k+1} = A x_k + B u_k` (A = Φ, B = Γ of the zero-order hold),
//!   `y_k = C x_k + D u_k`, sample time `dt_s`.
//!
//! An optional `state_scale` (written by `--balanced`) says the stored state is scaled:
//! `x = state_scale ⊙ x̃`; inputs, outputs and transfer functions are those of the physical model.
//!
//! Numbers are written in the shortest form that reads back to the same `f64` (serde_json), so
//! a file round-trips bit for bit. Reading checks the format tag, the dimensions, the names and
//! that every entry is finite, and says which field is wrong.
//!
//! ```text
//! python:  d = json.load(open("plant.json")); sys = control.ss(d["a"], d["b"], d["c"], d["d"], d["dt_s"] or 0)
//! MATLAB:  s = jsondecode(fileread("plant.json")); sys = ss(s.a, s.b, s.c, s.d);
//! ```

use super::matrix_rows::{from_rows, to_rows as rows, RowsDefect};
use crate::error::{Error, Result};
use crate::lti::{DiscreteStateSpace, StateSpace};
use faer::Mat;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format tag written into every file.
pub const FORMAT: &str = "hydrorotor-state-space-1";

/// Time domain of a stored model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Domain {
    /// Continuous time.
    Continuous,
    /// Discrete time with sample time `dt_s`.
    Discrete,
}

/// The file form of a state-space model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSpaceFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// What the model is (free text: source, parameters, speed, gain).
    pub description: String,
    /// Continuous or discrete.
    pub domain: Domain,
    /// Sample time, s (discrete only).
    pub dt_s: Option<f64>,
    /// State names with units.
    pub states: Vec<String>,
    /// Input names with units.
    pub inputs: Vec<String>,
    /// Output names with units.
    pub outputs: Vec<String>,
    /// A (or Φ), n rows of n.
    pub a: Vec<Vec<f64>>,
    /// B (or Γ), n rows of m.
    pub b: Vec<Vec<f64>>,
    /// C, p rows of n.
    pub c: Vec<Vec<f64>>,
    /// D, p rows of m.
    pub d: Vec<Vec<f64>>,
    /// Scale of the stored state when it is not the physical one (`--balanced`): the physical
    /// state is `x_i = state_scale_i · x̃_i` (the names and units in `states` are those of x).
    /// Absent: the stored state is the physical one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub state_scale: Option<Vec<f64>>,
}

/// A model read from a file.
#[derive(Debug, Clone)]
pub enum StoredModel {
    /// A continuous-time model.
    Continuous(StateSpace),
    /// A discrete-time model.
    Discrete(DiscreteStateSpace),
}

impl StateSpaceFile {
    /// The file form of a continuous model.
    pub fn continuous(sys: &StateSpace, description: &str) -> Self {
        let names = [&sys.state_names, &sys.input_names, &sys.output_names];
        Self::from_parts(description, None, names, [&sys.a, &sys.b, &sys.c, &sys.d])
    }

    /// The file form of a discrete model.
    pub fn discrete(sys: &DiscreteStateSpace, description: &str) -> Self {
        let names = [&sys.state_names, &sys.input_names, &sys.output_names];
        Self::from_parts(
            description,
            Some(sys.dt_s),
            names,
            [&sys.phi, &sys.gamma, &sys.c, &sys.d],
        )
    }

    fn from_parts(description: &str, dt_s: Option<f64>, names: [&Vec<String>; 3], m: [&Mat<f64>; 4]) -> Self {
        StateSpaceFile {
            format: FORMAT.into(),
            description: description.into(),
            domain: if dt_s.is_some() {
                Domain::Discrete
            } else {
                Domain::Continuous
            },
            dt_s,
            states: names[0].clone(),
            inputs: names[1].clone(),
            outputs: names[2].clone(),
            a: rows(m[0]),
            b: rows(m[1]),
            c: rows(m[2]),
            d: rows(m[3]),
            state_scale: None,
        }
    }

    /// The file form of `sys` in power-of-two balanced state coordinates
    /// ([`StateSpace::balanced`]), continuous or zero-order-hold discretised, with the scale in
    /// `state_scale`. The same input–output behaviour, better conditioned for other tools.
    pub fn from_model_balanced(
        sys: &StateSpace,
        sample_rate_hz: Option<f64>,
        description: &str,
    ) -> Result<Self> {
        let (b, t) = sys.balanced()?;
        let mut f = Self::from_model(
            &b,
            sample_rate_hz,
            &format!("{description}; state in balanced coordinates x = state_scale ⊙ x̃"),
        )?;
        f.state_scale = Some(t);
        Ok(f)
    }

    /// The file form of `sys`, continuous, or zero-order-hold discretised when
    /// `sample_rate_hz` is given (> 0, finite).
    pub fn from_model(sys: &StateSpace, sample_rate_hz: Option<f64>, description: &str) -> Result<Self> {
        match sample_rate_hz {
            None => Ok(Self::continuous(sys, description)),
            Some(fs) => {
                crate::error::require_positive("sample_rate_hz", fs)?;
                let z = crate::lti::zoh(sys, 1.0 / fs)?;
                Ok(Self::discrete(
                    &z,
                    &format!("{description}; zero-order hold at {fs} Hz"),
                ))
            }
        }
    }

    /// JSON text, one matrix row per line (ends with a newline).
    pub fn to_json_string(&self) -> Result<String> {
        let js = |v: &dyn erased::Json| v.json();
        let matrix = |m: &Vec<Vec<f64>>| -> Result<String> {
            if m.is_empty() {
                return Ok("[]".into());
            }
            let rows = m.iter().map(|r| js(r)).collect::<Result<Vec<_>>>()?;
            Ok(format!("[\n    {}\n  ]", rows.join(",\n    ")))
        };
        let mut fields = vec![
            ("format", js(&self.format)?),
            ("description", js(&self.description)?),
            ("domain", js(&self.domain)?),
            ("dt_s", js(&self.dt_s)?),
            ("states", js(&self.states)?),
            ("inputs", js(&self.inputs)?),
            ("outputs", js(&self.outputs)?),
            ("a", matrix(&self.a)?),
            ("b", matrix(&self.b)?),
            ("c", matrix(&self.c)?),
            ("d", matrix(&self.d)?),
        ];
        if let Some(t) = &self.state_scale {
            fields.push(("state_scale", js(t)?));
        }
        let body: Vec<String> = fields.iter().map(|(k, v)| format!("  \"{k}\": {v}")).collect();
        Ok(format!("{{\n{}\n}}\n", body.join(",\n")))
    }

    /// Write atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic(path, self.to_json_string()?.as_bytes())
    }

    /// Parse JSON text; `origin` names it in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| Error::Parse {
            file: format!("{origin}:{}:{}", e.line(), e.column()),
            message: e.to_string(),
        })
    }

    /// Check the file and build the model.
    pub fn to_model(&self, origin: &str) -> Result<StoredModel> {
        let bad = |field: &str, msg: String| Error::Parse {
            file: origin.into(),
            message: format!("field `{field}`: {msg}"),
        };
        if self.format != FORMAT {
            return Err(bad("format", format!("`{}` is not `{FORMAT}`", self.format)));
        }
        let (n, m, p) = (self.states.len(), self.inputs.len(), self.outputs.len());
        let mat = |field: &str, v: &Vec<Vec<f64>>, r: usize, c: usize| -> Result<Mat<f64>> {
            from_rows(v, r, c).map_err(|d| {
                bad(
                    field,
                    match d {
                        RowsDefect::Rows { found } => format!("has {found} rows, expected {r}"),
                        RowsDefect::RowLength { row, found } => {
                            format!("row {row} has {found} entries, expected {c}")
                        }
                        RowsDefect::NonFinite { row, col, value } => {
                            format!("entry [{row}][{col}] = {value} is not finite")
                        }
                    },
                )
            })
        };
        let a = mat("a", &self.a, n, n)?;
        let b = mat("b", &self.b, n, m)?;
        let c = mat("c", &self.c, p, n)?;
        let d = mat("d", &self.d, p, m)?;
        if let Some(t) = &self.state_scale {
            if t.len() != n {
                return Err(bad(
                    "state_scale",
                    format!("has {} entries, expected {n}", t.len()),
                ));
            }
            if let Some((i, v)) = t.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v > 0.0)) {
                return Err(bad(
                    "state_scale",
                    format!("entry [{i}] = {v} must be finite and > 0"),
                ));
            }
        }
        match (self.domain, self.dt_s) {
            (Domain::Continuous, None) => Ok(StoredModel::Continuous(
                StateSpace::new(a, b, c, d)?.with_names(&self.states, &self.inputs, &self.outputs)?,
            )),
            (Domain::Continuous, Some(dt)) => Err(bad(
                "dt_s",
                format!("{dt} given for a continuous model (use null)"),
            )),
            (Domain::Discrete, Some(dt)) if dt.is_finite() && dt > 0.0 => {
                Ok(StoredModel::Discrete(DiscreteStateSpace {
                    phi: a,
                    gamma: b,
                    c,
                    d,
                    dt_s: dt,
                    state_names: self.states.clone(),
                    input_names: self.inputs.clone(),
                    output_names: self.outputs.clone(),
                }))
            }
            (Domain::Discrete, dt) => Err(bad(
                "dt_s",
                format!("{dt:?}: a discrete model needs a finite sample time > 0"),
            )),
        }
    }
}

mod erased {
    //! Compact JSON of any serialisable value, behind one object-safe trait.
    use crate::error::{Error, Result};

    pub trait Json {
        fn json(&self) -> Result<String>;
    }

    impl<T: serde::Serialize> Json for T {
        fn json(&self) -> Result<String> {
            serde_json::to_string(self).map_err(|e| Error::invalid("state-space file", e.to_string()))
        }
    }
}

/// Read and check a model file: JSON, or TOML when the name ends in `.toml` (the same fields).
pub fn load(path: &Path) -> Result<StoredModel> {
    let origin = path.display().to_string();
    let text = crate::io::read_text(path)?;
    let file = if path.extension().is_some_and(|e| e == "toml") {
        crate::io::from_toml_str(&text, &origin)?
    } else {
        StateSpaceFile::from_json_str(&text, &origin)?
    };
    file.to_model(&origin)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sys() -> StateSpace {
        let a = Mat::from_fn(3, 3, |i, j| {
            if i == j {
                -1.0 - i as f64
            } else {
                0.1 * (i + 2 * j) as f64 / 3.0
            }
        });
        let b = Mat::from_fn(3, 2, |i, j| (i + j) as f64 * 1e-7 + 1.0 / 3.0);
        let c = Mat::from_fn(1, 3, |_, j| std::f64::consts::PI * j as f64);
        let d = Mat::from_fn(1, 2, |_, j| j as f64);
        StateSpace::new(a, b, c, d)
            .unwrap()
            .with_names(&["x_m", "v_m_s", "p_pa"], &["u_v", "f_n"], &["y_m"])
            .unwrap()
    }

    #[test]
    fn continuous_and_discrete_round_trip_bit_for_bit() {
        let s = sys();
        let text = StateSpaceFile::continuous(&s, "test").to_json_string().unwrap();
        let StoredModel::Continuous(back) = StateSpaceFile::from_json_str(&text, "t.json")
            .unwrap()
            .to_model("t.json")
            .unwrap()
        else {
            panic!("not continuous")
        };
        assert_eq!(
            (back.a, back.b, back.c, back.d),
            (s.a.clone(), s.b.clone(), s.c.clone(), s.d.clone())
        );
        assert_eq!(back.state_names, s.state_names);
        assert_eq!(back.input_names, s.input_names);
        let z = crate::lti::zoh(&s, 1e-3).unwrap();
        let text = StateSpaceFile::discrete(&z, "zoh").to_json_string().unwrap();
        let StoredModel::Discrete(zb) = StateSpaceFile::from_json_str(&text, "z.json")
            .unwrap()
            .to_model("z.json")
            .unwrap()
        else {
            panic!("not discrete")
        };
        assert_eq!((zb.phi, zb.gamma, zb.dt_s), (z.phi, z.gamma, 1e-3));
    }

    #[test]
    fn bad_files_name_the_field() {
        let good = StateSpaceFile::continuous(&sys(), "t");
        let err = |f: StateSpaceFile| f.to_model("m.json").unwrap_err().to_string();
        let mut f = good.clone();
        f.a[1].pop();
        let e = err(f);
        assert!(
            e.contains("m.json") && e.contains("`a`") && e.contains("row 1"),
            "{e}"
        );
        let mut f = good.clone();
        f.format = "other".into();
        assert!(err(f).contains("`format`"));
        let mut f = good.clone();
        f.dt_s = Some(0.1);
        assert!(err(f).contains("`dt_s`"));
        let mut f = good.clone();
        f.domain = Domain::Discrete;
        f.dt_s = Some(-1.0);
        assert!(err(f).contains("sample time"));
        let mut f = good.clone();
        f.outputs.push("extra".into());
        assert!(err(f).contains("`c`"));
        // NaN cannot be written in JSON; a non-finite entry from elsewhere is refused.
        let mut f = good;
        f.b[0][0] = f64::INFINITY;
        assert!(err(f).contains("not finite"));
        let e = StateSpaceFile::from_json_str("{\"format\": 1}", "x.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.json:1:"), "{e}");
    }
}
