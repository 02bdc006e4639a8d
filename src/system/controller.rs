//! Any controller the closed-loop analyses take (eq. 26 with `u = −K y` generalised): a static
//! gain, a gain schedule over speed, or a dynamic (state-space) controller, read from one file
//! whose kind is recognised by its content.
//!
//! At a frozen rotor speed every controller is linear time-invariant ([`Controller::frozen_at`]):
//! a static gain K, a schedule the gain interpolated at that speed (exact for a slowly varying
//! speed; the run-up simulation covers a fast one), a dynamic controller itself. The frequency
//! responses, eigenvalues, margins and support readings of [`super::response`],
//! [`super::margins`] and [`super::support`] take that frozen form; the run-up
//! ([`super::runup`]) integrates the controller's own state.
//!
//! File kinds:
//! - static gain, TOML: `gain = [[6 numbers], [6 numbers]]` ([`super::control::GainFile`]);
//! - gain schedule, TOML: one `[[point]]` table per design speed, each `speed_hz = …` and
//!   `gain = [[…], […]]` (speeds strictly increasing; linear interpolation between them, clamped
//!   outside — [`super::schedule`]);
//! - dynamic controller, JSON: the continuous state-space file of
//!   [`crate::io::state_space_file`] with inputs [`Measured::NAMES`] and outputs `u_vx_v, u_vy_v`
//!   ([`super::dynamic`]).

use super::control::StaticGain;
use super::coupled::{check_gain_shape, Measured};
use super::dynamic::DynamicController;
use super::schedule::GainSchedule;
use crate::error::{Error, Result};
use faer::Mat;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A controller of the coupled system.
#[derive(Debug, Clone)]
pub enum Controller {
    /// `u = −K y`, K 2×6.
    Static(Mat<f64>),
    /// `u = −K(Ω) y`, K interpolated over speed.
    Scheduled(GainSchedule),
    /// `ẋ_c = A x_c + B y`, `u = C x_c + D y`.
    Dynamic(Box<DynamicController>),
}

/// The controller at one rotor speed.
#[derive(Debug, Clone)]
pub enum Frozen<'a> {
    /// A static gain K (`u = −K y`).
    Gain(Mat<f64>),
    /// A dynamic controller.
    Dynamic(&'a DynamicController),
}

/// One point of a schedule file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SchedulePointFile {
    /// Speed of the point, Hz.
    pub speed_hz: f64,
    /// Gain at that speed, rows U_Vx, U_Vy, columns [`Measured::NAMES`] (SI).
    pub gain: Vec<Vec<f64>>,
}

/// File form of a gain schedule.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleFile {
    /// Column names; when present they must be exactly [`Measured::NAMES`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Vec<String>>,
    /// Schedule points, increasing speed.
    pub point: Vec<SchedulePointFile>,
}

impl Controller {
    /// A static gain, shape and entries checked.
    pub fn gain(k: Mat<f64>) -> Result<Self> {
        check_gain_shape(&k)?;
        Ok(Controller::Static(k))
    }

    /// A schedule, checked (≥ 1 point, speeds finite, ≥ 0 and strictly increasing, gains 2×6).
    pub fn schedule(s: GainSchedule) -> Result<Self> {
        check_schedule(&s)?;
        Ok(Controller::Scheduled(s))
    }

    /// Read a controller file of any kind (module docs), recognised by its content: JSON (the
    /// text starts with `{`) is a dynamic controller, TOML with `[[point]]` a schedule, other
    /// TOML a static gain.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::io::read_text(path)?;
        let origin = path.display().to_string();
        if text.trim_start().starts_with('{') {
            return Ok(Controller::Dynamic(Box::new(DynamicController::load(path)?)));
        }
        let value: toml::Table = crate::io::from_toml_str(&text, &origin)?;
        if value.contains_key("point") {
            Self::schedule_from_toml_str(&text, &origin)
        } else {
            Ok(Controller::Static(
                StaticGain::from_toml_str(&text, &origin)?.gain,
            ))
        }
    }

    /// Parse a schedule file (`origin` names it in errors).
    pub fn schedule_from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let f: ScheduleFile = crate::io::from_toml_str(text, origin)?;
        let parse_err = |message: String| Error::Parse {
            file: origin.into(),
            message,
        };
        if let Some(names) = &f.outputs {
            if names
                .iter()
                .map(String::as_str)
                .ne(Measured::NAMES.iter().copied())
            {
                return Err(parse_err(format!(
                    "`outputs` must be {:?} (in this order), got {names:?}",
                    Measured::NAMES
                )));
            }
        }
        let mut s = GainSchedule {
            speeds_hz: Vec::with_capacity(f.point.len()),
            gains: Vec::with_capacity(f.point.len()),
        };
        for (i, p) in f.point.iter().enumerate() {
            if p.gain.len() != 2 || p.gain.iter().any(|r| r.len() != Measured::COUNT) {
                return Err(parse_err(format!(
                    "point[{i}].gain must be 2 rows (U_Vx, U_Vy) of 6 numbers ({}), got {} rows of {:?}",
                    Measured::NAMES.join(", "),
                    p.gain.len(),
                    p.gain.iter().map(Vec::len).collect::<Vec<_>>()
                )));
            }
            s.speeds_hz.push(p.speed_hz);
            s.gains
                .push(Mat::from_fn(2, Measured::COUNT, |r, c| p.gain[r][c]));
        }
        check_schedule(&s).map_err(|e| parse_err(e.to_string()))?;
        Ok(Controller::Scheduled(s))
    }

    /// What kind of controller this is, for messages ("static gain", "gain schedule of 3
    /// points over 20–200 Hz", "dynamic controller with 18 states").
    pub fn describe(&self) -> String {
        match self {
            Controller::Static(_) => "static gain".into(),
            Controller::Scheduled(s) => format!(
                "gain schedule of {} points over {}–{} Hz",
                s.speeds_hz.len(),
                s.speeds_hz[0],
                s.speeds_hz[s.speeds_hz.len() - 1]
            ),
            Controller::Dynamic(d) => format!("dynamic controller with {} states", d.n_states()),
        }
    }

    /// Number of controller states (0 for static gains and schedules).
    pub fn n_states(&self) -> usize {
        match self {
            Controller::Dynamic(d) => d.n_states(),
            _ => 0,
        }
    }

    /// The controller at rotor speed `speed_hz` (module docs).
    pub fn frozen_at(&self, speed_hz: f64) -> Frozen<'_> {
        match self {
            Controller::Static(k) => Frozen::Gain(k.clone()),
            Controller::Scheduled(s) => Frozen::Gain(s.gain_at(speed_hz)),
            Controller::Dynamic(d) => Frozen::Dynamic(d.as_ref()),
        }
    }

    /// The static gain at `speed_hz`, or `None` for a dynamic controller.
    pub fn gain_at(&self, speed_hz: f64) -> Option<Mat<f64>> {
        match self.frozen_at(speed_hz) {
            Frozen::Gain(k) => Some(k),
            Frozen::Dynamic(_) => None,
        }
    }

    /// The schedule file form (`None` unless this is a schedule).
    pub fn to_schedule_file(&self) -> Option<ScheduleFile> {
        match self {
            Controller::Scheduled(s) => Some(ScheduleFile {
                outputs: Some(Measured::NAMES.iter().map(|s| s.to_string()).collect()),
                point: s
                    .speeds_hz
                    .iter()
                    .zip(&s.gains)
                    .map(|(&speed_hz, k)| SchedulePointFile {
                        speed_hz,
                        gain: (0..2)
                            .map(|i| (0..Measured::COUNT).map(|j| k[(i, j)]).collect())
                            .collect(),
                    })
                    .collect(),
            }),
            _ => None,
        }
    }
}

impl Frozen<'_> {
    /// As a dynamic controller (a static gain is the controller with no state, D = −K).
    pub fn to_dynamic(&self) -> Result<DynamicController> {
        match self {
            Frozen::Gain(k) => DynamicController::from_static(k),
            Frozen::Dynamic(d) => Ok((*d).clone()),
        }
    }
}

/// Check a schedule: at least one point, speeds finite, ≥ 0 and strictly increasing, gains 2×6
/// with bounded entries.
pub fn check_schedule(s: &GainSchedule) -> Result<()> {
    if s.speeds_hz.is_empty() || s.speeds_hz.len() != s.gains.len() {
        return Err(Error::invalid(
            "gain schedule",
            format!(
                "needs one or more points with one gain each, got {} speeds and {} gains",
                s.speeds_hz.len(),
                s.gains.len()
            ),
        ));
    }
    for (i, &v) in s.speeds_hz.iter().enumerate() {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::out_of_range(
                format!("point[{i}].speed_hz"),
                v,
                ">= 0 and finite",
            ));
        }
        if i > 0 && v <= s.speeds_hz[i - 1] {
            return Err(Error::invalid(
                format!("point[{i}].speed_hz"),
                format!(
                    "{v} Hz is not above the previous point's {} Hz: points must be in strictly increasing speed",
                    s.speeds_hz[i - 1]
                ),
            ));
        }
    }
    for (i, k) in s.gains.iter().enumerate() {
        check_gain_shape(k).map_err(|e| Error::invalid(format!("point[{i}].gain"), e.to_string()))?;
    }
    Ok(())
}

/// The closed loop of `cs` with a frozen controller (`None`: the loop open): the system matrix
/// over the state `[z; x_c]` and the rows giving the valve voltages u from that state (zero
/// rows in open loop). A static gain gives `A − B K C_y` and `−K C_y` (no controller state).
pub fn closed_loop_parts(
    cs: &super::coupled::CoupledSystem,
    frozen: Option<&Frozen>,
) -> Result<(Mat<f64>, Mat<f64>)> {
    let n = cs.layout.n();
    match frozen {
        None => Ok((cs.plant.a.clone(), Mat::zeros(2, n))),
        Some(Frozen::Gain(k)) => {
            let cy = cs.plant.c.subrows(0, Measured::COUNT);
            let u = Mat::from_fn(2, n, |r, j| {
                -(0..Measured::COUNT).map(|m| k[(r, m)] * cy[(m, j)]).sum::<f64>()
            });
            Ok((cs.closed_loop_a(k)?, u))
        }
        Some(Frozen::Dynamic(d)) => {
            let (a, _, c) = d.closed_loop(cs)?;
            let p = cs.plant.n_outputs();
            Ok((a, c.subrows(p, 2).to_owned()))
        }
    }
}
