//! `hydrorotor report`: the design review of a user's rotor on one self-contained page —
//! geometry, Campbell diagram with refined critical speeds, modes, unbalance response with the
//! API 617 verdicts, and with an actuator the coupled system: response open and closed loop,
//! stability, loop margins over speed, valve voltage and pressure demand, membrane safety.
//!
//! Every analysis is the library's own (the same functions as `rotor campbell`, `rotor
//! unbalance`, `system unbalance`, `system stability`, `system margins`); this module only runs
//! them and writes what they return, each number with how far it can be trusted where the
//! library says so (verdict checks, refined or range-edge flags, backward errors).

use super::geometry::Geometry;
use super::html::{Cell, Mark, Page};
use crate::actuator::membrane::MembraneDesign;
use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use crate::plot::Panel;
use crate::progress::{NoProgress, Progress};
use crate::rotor::campbell::campbell;
use crate::rotor::critical::{campbell_verdict, refined_critical_speeds, RefinedCritical};
use crate::rotor::file::RotorFile;
use crate::rotor::modal::{modes_at, Mode};
use crate::rotor::unbalance::{node_probe, unbalance_response as rotor_unbalance, Probe};
use crate::rotor::RotorModel;
use crate::standards::peaks::{
    api617_amplitude_check, api617_report_exact, api617_verdict, refined_peaks, sweep_verdict, Exact,
};
use crate::units::Hz;
use crate::verdict::{Bound, Verdict};

/// Largest rotor (generalised coordinates) the report analyses: it runs the dense paths
/// (eigen-decomposition per speed, the coupled state-space system).
pub const MAX_DOF: usize = 240;

/// Modes tracked in the Campbell diagram beyond the listed ones.
pub const SPARE_TRACKS: usize = 4;

/// |ζ| below this is the eigen-solver's rounding on an undamped mode, shown as 0.
const ZETA_ROUNDING: f64 = 1e-9;

/// The example membrane design (`examples/membrane-design.toml`), used when none is given.
pub(super) const MEMBRANE_EXAMPLE: &str = include_str!("../../examples/membrane-design.toml");

/// What to analyse and how finely.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOptions {
    /// Speed range of every sweep, Hz; default 0 … 1.3 × the top of `operating_hz`, or
    /// 1.25 × the `n_modes`-th natural frequency at standstill.
    pub speeds_hz: Option<(f64, f64)>,
    /// Speeds of the Campbell diagram.
    pub campbell_points: usize,
    /// Speeds of the unbalance sweeps.
    pub speed_points: usize,
    /// Speeds at which the loop margins are computed.
    pub margin_points: usize,
    /// Operating speed range (min, max), Hz: API 617 separation margins and amplitude limit.
    pub operating_hz: Option<(f64, f64)>,
    /// Node whose orbit is reported; default the node with the largest translational mass.
    pub node: Option<usize>,
    /// Modes tracked and listed.
    pub n_modes: usize,
    /// ISO 21940 balance grade (mm/s) of the unbalance used when the file has none.
    pub balance_grade_mm_s: f64,
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            speeds_hz: None,
            campbell_points: 61,
            speed_points: 301,
            margin_points: 12,
            operating_hz: None,
            node: None,
            n_modes: 6,
            balance_grade_mm_s: 2.5,
        }
    }
}

/// The inputs of the report: the rotor file as read, its model, and optionally the actuator,
/// a gain and a membrane design (each with the name of its source, shown on the page).
#[derive(Debug, Clone)]
pub struct ReportInput<'a> {
    /// Name of the rotor file (shown).
    pub origin: &'a str,
    /// The file as read (geometry for the FE and ROSS forms).
    pub file: &'a RotorFile,
    /// The assembled model.
    pub model: &'a RotorModel,
    /// The file's notes (ROSS import decisions, negative stiffness).
    pub notes: &'a [String],
    /// The actuator at the rotor's actuator bearing, and its source.
    pub actuator: Option<(&'a ActuatorParams, &'a str)>,
    /// Controller (static gain, gain schedule or dynamic; [`crate::system::controller`]), and
    /// its source.
    pub gain: Option<(&'a crate::system::controller::Controller, &'a str)>,
    /// Membrane design, and its source; the example design when absent.
    pub membrane: Option<(&'a MembraneDesign, &'a str)>,
    /// Options.
    pub options: ReportOptions,
}

/// The numbers the page states, for the caller (and the tests) to check.
#[derive(Debug, Clone)]
pub struct RotorReport {
    /// The page.
    pub html: String,
    /// Campbell speeds, Hz.
    pub campbell_speeds_hz: Vec<f64>,
    /// Critical speeds refined on the exact eigenvalues.
    pub critical_speeds: Vec<RefinedCritical>,
    /// Unbalance sweep speeds, Hz.
    pub unbalance_speeds_hz: Vec<f64>,
    /// The node whose orbit is reported.
    pub node: usize,
    /// Figures on the page.
    pub n_figures: usize,
    /// Every verdict on the page (in page order).
    pub verdicts: Vec<Verdict>,
}

/// Work units of [`rotor_report`] (for a progress bar).
pub fn work_units(input: &ReportInput) -> u64 {
    let o = &input.options;
    let mut n = (o.campbell_points + o.speed_points) as u64;
    if input.actuator.is_some() {
        n += o.speed_points as u64;
        if input.gain.is_some() {
            n += (o.speed_points + o.margin_points) as u64;
        }
    }
    n
}

pub(super) fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![hi];
    }
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

/// A round number ≥ `v` (two significant digits).
fn round_up(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return 100.0;
    }
    let p = 10f64.powf(v.log10().floor() - 1.0);
    (v / p).ceil() * p
}

fn g4(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:.4e}")
    } else {
        format!("{v:.4}")
    }
}

/// The node numbers of the `x<N>` coordinates and their translational mass M[x, x].
fn x_nodes(model: &RotorModel) -> Vec<(usize, usize, f64)> {
    model
        .dof_names
        .iter()
        .enumerate()
        .filter_map(|(i, n)| {
            let node: usize = n.strip_prefix('x')?.parse().ok()?;
            Some((node, i, model.mass[(i, i)]))
        })
        .collect()
}

/// Mass moving in x: uᵀ M u with u = 1 on every `x…` coordinate (the rigid translation; exact
/// for consistent FE mass matrices).
fn translational_mass(model: &RotorModel) -> f64 {
    let idx: Vec<usize> = model
        .dof_names
        .iter()
        .enumerate()
        .filter(|(_, n)| n.starts_with('x'))
        .map(|(i, _)| i)
        .collect();
    let mut m = 0.0;
    for &i in &idx {
        for &j in &idx {
            m += model.mass[(i, j)];
        }
    }
    m
}

pub(super) fn mark_of(pass: Option<bool>) -> Mark {
    match pass {
        Some(true) => Mark::Pass,
        Some(false) => Mark::Fail,
        None => Mark::Unknown,
    }
}

/// A verdict as a table (one row per check) and its hints.
pub(super) fn verdict_block(page: &mut Page, v: &Verdict) {
    page.heading3(&format!(
        "Verdict: {} — {}",
        v.subject,
        if v.passed() { "all checks pass" } else { "FAILS" }
    ));
    let rows: Vec<Vec<Cell>> = v
        .checks
        .iter()
        .map(|c| {
            vec![
                Cell::Text(c.name.clone()),
                Cell::Num(g4(c.value)),
                Cell::Num(format!(
                    "{} {}",
                    match c.bound {
                        Bound::AtMost => "≤",
                        Bound::AtLeast => "≥",
                    },
                    g4(c.limit)
                )),
                Cell::Marked(if c.pass { "pass" } else { "FAIL" }.into(), mark_of(Some(c.pass))),
                Cell::Text(c.detail.clone()),
            ]
        })
        .collect();
    page.table(&["check", "value", "limit", "verdict", "what it means"], &rows);
    let hints: Vec<(String, Option<Mark>)> = v
        .hints
        .iter()
        .map(|h| (format!("hint: {}", h.text), None))
        .collect();
    page.marked_list(&hints);
}

pub(super) fn render(title: &str, panels: &[Panel], cols: usize) -> Result<String> {
    crate::plot::render_svg(title, panels, cols)
}

/// Peaks of `amp` with their amplification factors and, with an operating range, the API 617
/// separation-margin verdict per peak; returns the verdict (range-edge check, API 617).
pub(super) fn peaks_block(
    page: &mut Page,
    speeds: &[f64],
    amp: &[f64],
    exact: Exact,
    op: Option<(f64, f64)>,
    curve: &str,
) -> Result<Verdict> {
    let mut v = sweep_verdict(speeds, amp, exact, curve)?;
    match op {
        Some((lo, hi)) => {
            let checks = api617_report_exact(speeds, amp, exact, lo, hi)?;
            let rows: Vec<Vec<Cell>> = checks
                .iter()
                .map(|c| {
                    vec![
                        Cell::Num(format!("{:.4} Hz", c.speed_hz)),
                        Cell::Num(format!("{:.4e} m", c.peak)),
                        Cell::Num(
                            c.amplification_factor
                                .map(|a| format!("{a:.3}"))
                                .unwrap_or("– (half-power point beyond the range)".into()),
                        ),
                        Cell::Text(format!("{:?}", c.side).to_lowercase()),
                        Cell::Num(format!("{:.1} %", 100.0 * c.actual_margin)),
                        Cell::Num(match (c.amplification_factor, c.required_margin) {
                            (Some(a), _) if a < 2.5 => "none (AF < 2.5)".into(),
                            (_, Some(r)) => format!("{:.1} %", 100.0 * r),
                            _ => "–".into(),
                        }),
                        Cell::Marked(
                            match c.pass {
                                Some(true) => "pass",
                                Some(false) => "FAIL",
                                None => "AF unknown",
                            }
                            .into(),
                            mark_of(c.pass),
                        ),
                    ]
                })
                .collect();
            page.table(
                &[
                    "critical speed",
                    "peak (0-pk)",
                    "AF",
                    "position",
                    "SM",
                    "SM required",
                    "API 617",
                ],
                &rows,
            );
            let amp_check = api617_amplitude_check(speeds, amp, exact, lo, hi)?;
            let api = api617_verdict(&checks, Some(&amp_check), curve);
            v.subject = api.subject.clone();
            v.merge(api);
        }
        None => {
            let peaks = refined_peaks(speeds, amp, exact)?;
            let rows: Vec<Vec<Cell>> = peaks
                .iter()
                .map(|p| {
                    vec![
                        Cell::Num(format!("{:.4} Hz", p.speed_hz)),
                        Cell::Num(format!("{:.4e} m", p.peak)),
                        Cell::Num(
                            p.amplification_factor()
                                .map(|a| format!("{a:.3}"))
                                .unwrap_or("– (half-power point beyond the range)".into()),
                        ),
                    ]
                })
                .collect();
            page.table(
                &["resonance peak (refined)", "peak (0-pk)", "AF (half-power)"],
                &rows,
            );
            page.note(
                "No operating speed range given: the API 617 separation margins and amplitude limit are not judged (give `--operating-hz MIN:MAX`).",
            );
        }
    }
    Ok(v)
}

/// The design review page of the rotor (and actuator, gain) in `input`.
pub fn rotor_report(input: &ReportInput, progress: &dyn Progress) -> Result<RotorReport> {
    let model = input.model;
    let o = &input.options;
    let f = model.n_dof();
    if f > MAX_DOF {
        return Err(Error::invalid(
            "report",
            format!(
                "{}: the rotor has {f} coordinates; the report runs the dense analyses up to {MAX_DOF} \
                 (reduce it first: `rotor reduce --modes 12 --static-correction`)",
                input.origin
            ),
        ));
    }
    if o.n_modes == 0 || o.campbell_points < 2 || o.speed_points < 3 || o.margin_points == 0 {
        return Err(Error::invalid(
            "report",
            "need at least 1 mode, 2 Campbell speeds, 3 unbalance speeds and 1 margin speed",
        ));
    }
    let mut verdicts = Vec::new();
    let short = std::path::Path::new(input.origin)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| input.origin.to_string());
    let mut page = Page::new(&format!("Design review: {short}"));
    let form = match input.file {
        RotorFile::Matrix(_) => "matrix form",
        RotorFile::Fe(_) => "hydrorotor FE form",
        RotorFile::Ross(_) => "ROSS 2.x rotor",
    };
    page.subtitle(&format!(
        "Rotor `{}` ({form}, {f} coordinates). Actuator: {}. Gain: {}. hydrorotor {}.",
        input.origin,
        input
            .actuator
            .map(|a| format!("`{}`", a.1))
            .unwrap_or_else(|| "none".into()),
        input
            .gain
            .map(|g| format!("`{}`", g.1))
            .unwrap_or_else(|| "none".into()),
        env!("CARGO_PKG_VERSION")
    ));
    if input.actuator.is_none() {
        page.subtitle(
            "No actuator given: this review is of the rotor on its own bearings (open loop) only — no coupled \
             system, no closed loop, no loop margins, no actuator demand. Give `--actuator FILE` (and `--gain FILE`) for those.",
        );
    } else if input.gain.is_none() {
        page.subtitle(
            "No gain given: the actuator is analysed passive (open loop: valve voltage zero); closed loop, loop \
             margins and valve voltage need `--gain FILE`.",
        );
    }

    // Speed range.
    let standstill = modes_at(model, Hz(0.0))?;
    let f_top = standstill
        .get(o.n_modes.min(standstill.len()).saturating_sub(1))
        .map(|m| m.freq_hz)
        .unwrap_or(100.0);
    let (lo, hi) = match (o.speeds_hz, o.operating_hz) {
        (Some(r), _) => r,
        (None, Some((_, op_hi))) => (0.0, round_up(1.3 * op_hi)),
        (None, None) => (0.0, round_up(1.25 * f_top)),
    };
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo && hi <= crate::limits::MAX_SPEED_HZ) {
        return Err(Error::out_of_range(
            "speeds_hz",
            hi,
            format!(
                "the speed range {lo}…{hi} Hz must satisfy 0 ≤ min < max ≤ {} Hz",
                crate::limits::MAX_SPEED_HZ
            ),
        ));
    }
    let cs = linspace(lo, hi, o.campbell_points);
    let us = linspace(lo.max(hi / o.speed_points as f64), hi, o.speed_points);

    // Node of the orbit and the unbalance.
    let xs = x_nodes(model);
    let heaviest = xs.iter().max_by(|a, b| a.2.total_cmp(&b.2)).map(|x| x.0);
    let node = match o.node.or(heaviest) {
        Some(n) => n,
        None => {
            return Err(Error::invalid(
                "report",
                format!(
                    "{}: the rotor has no `x<N>` coordinate to report an orbit at",
                    input.origin
                ),
            ))
        }
    };
    let probe: Probe = node_probe(model, &node.to_string())?;
    let mass = translational_mass(model);
    let mut model_u = model.clone();
    let unbalance_text = if model.unbalance.iter().all(|c| c.norm() == 0.0) {
        let (_, ix, _) = xs
            .iter()
            .copied()
            .find(|x| x.0 == node)
            .ok_or_else(|| Error::invalid("node", format!("node {node} has no x coordinate")))?;
        let iy = model
            .dof_index(&format!("y{node}"))
            .ok_or_else(|| Error::invalid("node", format!("node {node} has no y coordinate")))?;
        let u_top = o.operating_hz.map(|r| r.1).unwrap_or(hi);
        let u = crate::standards::iso21940_permissible_unbalance_kg_m(o.balance_grade_mm_s, mass, u_top)?;
        model_u.unbalance[ix] = num_complex::Complex64::new(u, 0.0);
        model_u.unbalance[iy] = num_complex::Complex64::new(0.0, -u);
        format!(
            "The file gives no unbalance: the ISO 21940 permissible residual unbalance of grade G {} for the \
             rotor's {mass:.3} kg at {u_top:.1} Hz, U = {u:.4e} kg·m, is placed at node {node}.",
            o.balance_grade_mm_s
        )
    } else {
        let total: f64 = model.unbalance.iter().map(|c| c.norm()).sum::<f64>() / 2.0;
        format!("Unbalance as given in the file (total magnitude {total:.4e} kg·m).")
    };

    // --- Geometry
    page.section("geometry", "Rotor geometry");
    let geometry = match input.file {
        RotorFile::Fe(s) => Some(Geometry::of(s)?),
        RotorFile::Ross(r) => Some(Geometry::of(&r.spec)?),
        RotorFile::Matrix(_) => None,
    };
    match &geometry {
        Some(g) => {
            page.figure(
                &g.svg(),
                "side view: shaft elements (blue, bores white), disks (orange), point masses (purple), bearings (green), the actuator's bearing (red); diameters on their own scale, node numbers below",
            )?;
            page.para(&format!(
                "Length {:.4} m, {} shaft elements, {} nodes; shaft mass {:.4} kg; disks {:.4} kg; point masses {:.4} kg; \
                 mass moving in x (rigid translation of M) {mass:.4} kg. Actuator at node {}.",
                g.length_m(),
                g.elements.len(),
                g.node_z_m.len(),
                g.shaft_mass_kg(),
                g.disks.iter().map(|d| d.1).fold(0.0, |a, b| a + b),
                g.point_masses.iter().map(|p| p.1).fold(0.0, |a, b| a + b),
                g.actuator_node
            ));
            let rows: Vec<Vec<Cell>> = g
                .elements
                .iter()
                .map(|e| {
                    vec![
                        Cell::Num(e.number.to_string()),
                        Cell::Num(format!("{}–{}", e.node, e.node + 1)),
                        Cell::Num(format!("{:.4}", e.z_m)),
                        Cell::Num(format!("{:.4}", e.length_m)),
                        Cell::Num(if e.outer_m[0] == e.outer_m[1] {
                            format!("{:.4}", e.outer_m[0])
                        } else {
                            format!("{:.4} → {:.4}", e.outer_m[0], e.outer_m[1])
                        }),
                        Cell::Num(if e.inner_m[0] == e.inner_m[1] {
                            format!("{:.4}", e.inner_m[0])
                        } else {
                            format!("{:.4} → {:.4}", e.inner_m[0], e.inner_m[1])
                        }),
                        Cell::Num(format!("{:.0}", e.density_kg_m3)),
                        Cell::Num(format!("{:.3e}", e.youngs_pa)),
                        Cell::Num(format!("{:.4}", e.mass_kg)),
                    ]
                })
                .collect();
            page.table(
                &["element", "nodes", "z (m)", "length (m)", "outer Ø (m)", "inner Ø (m)", "ρ (kg/m³)", "E (Pa)", "mass (kg)"],
                &rows,
            );
            let rows: Vec<Vec<Cell>> = g
                .bearings
                .iter()
                .map(|b| {
                    vec![
                        Cell::Text(b.1.clone()),
                        Cell::Num(b.0.to_string()),
                        Cell::Num(format!("{:.4e}", b.2)),
                        Cell::Text(if b.0 == g.actuator_node { "actuator bearing" } else { "" }.into()),
                    ]
                })
                .collect();
            page.table(&["bearing / seal", "node", "k_xx (N/m, first row)", ""], &rows);
        }
        None => page.note(&format!(
            "Matrix form: the file holds matrices, not geometry, so there is no drawing. {f} coordinates ({}); mass moving in x {mass:.4} kg.",
            model.dof_names.join(", ")
        )),
    }
    if !input.notes.is_empty() {
        let notes: Vec<(String, Option<Mark>)> =
            input.notes.iter().map(|n| (format!("note: {n}"), None)).collect();
        page.marked_list(&notes);
    }

    // --- Campbell
    page.section("campbell", "Campbell diagram and critical speeds");
    // Tracked: the listed modes and SPARE_TRACKS more, so that a higher mode's crossing in the
    // range is seen (the Campbell verdict checks that the highest tracked mode stays above 1×).
    let n_track = (o.n_modes + SPARE_TRACKS).min(standstill.len()).max(1);
    let c = campbell(model, &cs, n_track, progress)?;
    let crit = refined_critical_speeds(&c, &|s| modes_at(model, Hz(s)))?;
    page.figure(
        &render(&format!("Campbell diagram: {short}"), &crate::plot::campbell_panels(&c), 1)?,
        "damped natural frequencies over speed (forward solid, backward dashed), the 1× line and the critical speeds; damping ratios below",
    )?;
    let step = cs[1] - cs[0];
    let rows: Vec<Vec<Cell>> = crit
        .iter()
        .map(|r| {
            let edge = r.speed_hz > hi - step || r.speed_hz < lo + step;
            vec![
                Cell::Num(r.mode.to_string()),
                Cell::Text(r.whirl.as_str().into()),
                Cell::Num(format!("{:.6} Hz", r.speed_hz)),
                Cell::Num(format!("{:.1} rpm", 60.0 * r.speed_hz)),
                Cell::Num(format!(
                    "{:.4e}",
                    if r.damping_ratio.abs() < ZETA_ROUNDING {
                        0.0
                    } else {
                        r.damping_ratio
                    }
                )),
                Cell::Num(format!("{:.1e} Hz", r.bracket_hz)),
                Cell::Num(format!("{:.4} Hz", r.grid_speed_hz)),
                if edge {
                    Cell::Marked(
                        "at the range edge (within one Campbell step)".into(),
                        Mark::Unknown,
                    )
                } else {
                    Cell::Marked("refined, interior".into(), Mark::Pass)
                },
            ]
        })
        .collect();
    page.para(&format!(
        "{} speeds from {lo} to {hi} Hz, {} modes tracked by shape (MAC; the {} listed below and the next ones). Critical speeds are the 1× crossings, refined by Brent's \
         method on the exact eigenvalues (bracket = the refinement's own uncertainty; grid = the linear estimate between sweep speeds).",
        cs.len(),
        n_track,
        o.n_modes.min(n_track)
    ));
    if crit.is_empty() {
        page.note(&format!("No critical speed (1× crossing) in {lo}–{hi} Hz."));
    }
    page.table(
        &[
            "mode",
            "whirl",
            "critical speed",
            "",
            "ζ",
            "bracket",
            "grid estimate",
            "trust",
        ],
        &rows,
    );
    let cv = campbell_verdict(&c, &crit);
    verdict_block(&mut page, &cv);
    verdicts.push(cv);

    // --- Modes
    page.section("modes", "Modes");
    let top = modes_at(model, Hz(hi))?;
    for (speed, modes) in [(0.0, &standstill), (hi, &top)] {
        page.heading3(&format!("At {speed} Hz"));
        let rows: Vec<Vec<Cell>> = modes
            .iter()
            .take(o.n_modes)
            .enumerate()
            .map(|(k, m): (usize, &Mode)| {
                let und = m.damping_ratio.abs() < ZETA_ROUNDING;
                vec![
                    Cell::Num((k + 1).to_string()),
                    Cell::Num(format!("{:.4} Hz", m.freq_hz)),
                    Cell::Num(format!("{:.4} Hz", m.natural_freq_hz)),
                    Cell::Num(format!("{:.4e}", if und { 0.0 } else { m.damping_ratio })),
                    Cell::Num(format!("{:.4e}", if und { 0.0 } else { m.log_dec })),
                    Cell::Text(m.whirl.as_str().into()),
                    Cell::Num(format!("{:.1e}", m.residual)),
                ]
            })
            .collect();
        page.table(
            &[
                "mode",
                "damped freq.",
                "undamped freq.",
                "ζ",
                "log dec",
                "whirl",
                "backward error",
            ],
            &rows,
        );
    }
    page.para(
        "Backward error: the relative change of M, P, Q for which the eigenpair is exact (≈ 1e-16 × a small factor when fully accurate). \
         |ζ| below 1e-9 is rounding of an undamped mode and is shown as 0.",
    );

    // --- Unbalance, rotor alone
    page.section("unbalance", "Unbalance response on the rotor's own bearings");
    page.para(&unbalance_text);
    let pts = rotor_unbalance(&model_u, &probe, &us, progress)?;
    let major: Vec<f64> = pts.iter().map(|p| p.major_m()).collect();
    let exact_rotor =
        |s: f64| -> Result<f64> { Ok(rotor_unbalance(&model_u, &probe, &[s], &NoProgress)?[0].major_m()) };
    page.figure(
        &render(
            &format!("Unbalance response at node {node}: {short}"),
            &crate::plot::unbalance_panels(&pts, &format!("node {node}")),
            1,
        )?,
        &format!("orbit at node {node}: x, y amplitudes and the major semi-axis (0-peak), phases"),
    )?;
    let v = peaks_block(
        &mut page,
        &us,
        &major,
        &exact_rotor,
        o.operating_hz,
        &format!("the node {node} orbit"),
    )?;
    verdict_block(&mut page, &v);
    verdicts.push(v);

    // --- Coupled system
    if let Some((act, act_name)) = input.actuator {
        super::coupled::coupled_sections(
            &mut page,
            &mut verdicts,
            input,
            &model_u,
            act,
            act_name,
            node,
            &us,
            progress,
        )?;
    }

    let n_figures = page.n_figures();
    let html = page.finish(
        "Written by `hydrorotor report`. Self-contained: no script, no external file or address. Every analysis is the library's \
         own; verdict tables say what each number was checked against.",
    );
    Ok(RotorReport {
        html,
        campbell_speeds_hz: cs,
        critical_speeds: crit,
        unbalance_speeds_hz: us,
        node,
        n_figures,
        verdicts,
    })
}
