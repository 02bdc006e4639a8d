//! The coupled part of `hydrorotor report` ([`super::rotor`]): the rotor with the active chamber
//! system — unbalance response open and closed loop with the API 617 verdicts, stability over
//! speed, loop margins over speed, valve voltage, load pressure and membrane safety.

use super::html::{Cell, Page};
use super::rotor::{linspace, mark_of, peaks_block, render, verdict_block, ReportInput, MEMBRANE_EXAMPLE};
use crate::actuator::membrane::{MembraneDesign, StressChecker};
use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use crate::plot::{Panel, Series};
use crate::progress::{NoProgress, Progress};
use crate::rotor::RotorModel;
use crate::system::controller::Controller;
use crate::system::coupled::node_outputs;
use crate::system::margins::{loop_margins_with, MarginGrid};
use crate::system::response::{
    eigenvalue_sweep_with, ellipse_major, least_damped_below, membrane_safety_factors, stability_points,
    unbalance_response_with,
};
use crate::verdict::Verdict;

/// The major semi-axis of outputs (i, i + 1) of the coupled response at one speed.
fn exact_major<'a>(
    model: &'a RotorModel,
    act: &'a ActuatorParams,
    k: Option<&'a Controller>,
    rows: &'a [crate::system::coupled::OutputRow],
    i: usize,
) -> impl Fn(f64) -> Result<f64> + Sync + 'a {
    move |s: f64| {
        let r = unbalance_response_with(model, act, k, rows, &[s], &NoProgress)?;
        Ok(ellipse_major(r.outputs[0][i], r.outputs[0][i + 1]))
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn coupled_sections(
    page: &mut Page,
    verdicts: &mut Vec<Verdict>,
    input: &ReportInput,
    model: &RotorModel,
    act: &ActuatorParams,
    act_name: &str,
    node: usize,
    us: &[f64],
    progress: &dyn Progress,
) -> Result<()> {
    let o = &input.options;
    let gain = input.gain.map(|g| g.0);
    let extra = node_outputs(model, &[], node)?;
    page.section(
        "coupled",
        "With the actuator: unbalance response open and closed loop",
    );
    page.para(&format!(
        "The active chamber system (`{act_name}`) at the actuator bearing (J_L, the x and y of the actuator node), as `hydrorotor system` \
         models it (eq. 23–30). Open loop: valve voltage zero (the chambers act passively). {}",
        match input.gain {
            Some((c, g)) => match c {
                Controller::Static(_) => format!("Closed loop: U_V = −K y with the gain `{g}`."),
                Controller::Scheduled(_) => format!(
                    "Closed loop: U_V = −K(Ω) y with the {} `{g}`, interpolated at each speed (frozen-speed analyses).",
                    c.describe()
                ),
                Controller::Dynamic(_) => format!(
                    "Closed loop: the {} `{g}` (ẋ_c = A x_c + B y, U_V = C x_c + D y), its state joined to the system's.",
                    c.describe()
                ),
            },
            None => "No gain given: no closed loop.".into(),
        }
    ));
    let open = unbalance_response_with(model, act, None, &extra, us, progress)?;
    let closed = match gain {
        Some(k) => Some(unbalance_response_with(
            model,
            act,
            Some(k),
            &extra,
            us,
            progress,
        )?),
        None => None,
    };
    let major = |r: &crate::system::response::UnbalanceResponse, i: usize| -> Vec<f64> {
        r.outputs.iter().map(|x| ellipse_major(x[i], x[i + 1])).collect()
    };
    let mut panel = Panel::new(
        format!("orbit at node {node}"),
        "speed (Hz)",
        "major semi-axis 0-peak (m)",
    )
    .log(false, true)
    .with(Series::line(
        "open loop (passive actuator)",
        us.to_vec(),
        major(&open, 6),
    ));
    let mut bearing = Panel::new(
        "actuator bearing (x_L, y_L)",
        "speed (Hz)",
        "major semi-axis 0-peak (m)",
    )
    .log(false, true)
    .with(Series::line(
        "open loop (passive actuator)",
        us.to_vec(),
        major(&open, 0),
    ));
    if let Some(c) = &closed {
        panel = panel.with(Series::line("closed loop", us.to_vec(), major(c, 6)).dashed());
        bearing = bearing.with(Series::line("closed loop", us.to_vec(), major(c, 0)).dashed());
    }
    page.figure(
        &render("Unbalance response with the actuator", &[panel, bearing], 1)?,
        &format!(
            "orbit major semi-axis at node {node} and at the actuator bearing, open loop and closed loop"
        ),
    )?;
    page.heading3(&format!("Open loop (passive actuator), node {node}"));
    let e_open = exact_major(model, act, None, &extra, 6);
    let v = peaks_block(
        page,
        us,
        &major(&open, 6),
        &e_open,
        o.operating_hz,
        &format!("the node {node} orbit, open loop"),
    )?;
    verdict_block(page, &v);
    verdicts.push(v);
    if let (Some(c), Some(k)) = (&closed, gain) {
        page.heading3(&format!("Closed loop, node {node}"));
        let e_closed = exact_major(model, act, Some(k), &extra, 6);
        let v = peaks_block(
            page,
            us,
            &major(c, 6),
            &e_closed,
            o.operating_hz,
            &format!("the node {node} orbit, closed loop"),
        )?;
        verdict_block(page, &v);
        verdicts.push(v);
    }

    // Stability.
    page.section("stability", "Stability over speed");
    let mut rows = Vec::new();
    for (name, k) in [("open loop", None), ("closed loop", gain)] {
        if name == "closed loop" && k.is_none() {
            continue;
        }
        let ev = eigenvalue_sweep_with(model, act, k, us)?;
        let sw = stability_points(us, &ev);
        // The damping floor of the design verdicts: modes up to 2× the top speed.
        let band_hz = crate::system::verdict::DAMPING_BAND_FACTOR * us[us.len() - 1];
        let floor = least_damped_below(us, &ev, band_hz);
        let worst = sw
            .iter()
            .max_by(|a, b| a.max_re_per_s.total_cmp(&b.max_re_per_s))
            .copied()
            .ok_or_else(|| Error::numerical("stability", "no speeds"))?;
        let zmin = sw
            .iter()
            .map(|p| p.min_damping_ratio)
            .fold(f64::INFINITY, f64::min);
        // ζ at the eigen-solver's rounding: an undamped mode, neither proven stable nor unstable.
        let marginal = zmin.abs() < 1e-9;
        let stable = worst.max_re_per_s < 0.0;
        let underdamped = floor.is_some_and(|l| l.damping_ratio < crate::system::verdict::MIN_DAMPING_RATIO);
        let (word, mark) = if !stable {
            ("UNSTABLE".to_string(), mark_of(Some(false)))
        } else if marginal {
            (
                "marginal: an undamped mode (ζ at rounding level)".to_string(),
                mark_of(None),
            )
        } else if underdamped {
            (
                format!(
                    "stable, but a mode up to {band_hz:.0} Hz is practically undamped (ζ < {})",
                    crate::system::verdict::MIN_DAMPING_RATIO
                ),
                mark_of(None),
            )
        } else {
            ("stable".to_string(), mark_of(Some(true)))
        };
        rows.push(vec![
            Cell::Text(name.into()),
            Cell::Num(format!("{:.4e} 1/s", worst.max_re_per_s)),
            Cell::Num(format!("{:.2} Hz", worst.speed_hz)),
            Cell::Num(format!("{zmin:.4e}")),
            Cell::Num(match floor {
                Some(l) => format!(
                    "ζ = {:.4e}, {:.2} Hz at {:.2} Hz speed",
                    l.damping_ratio, l.freq_hz, l.speed_hz
                ),
                None => "—".into(),
            }),
            Cell::Marked(word, mark),
        ]);
    }
    page.para(&format!(
        "Largest real part of the coupled system's eigenvalues (valve, chambers, rotor) at the {} sweep speeds {:.2}–{:.2} Hz (< 0: stable), \
         the smallest damping ratio of all modes, and the least damped mode up to {}× the top speed — the band a run excites, \
         judged against the damping floor ζ ≥ {} of the design verdicts (resonance amplification ≤ 100).",
        us.len(),
        us[0],
        us[us.len() - 1],
        crate::system::verdict::DAMPING_BAND_FACTOR,
        crate::system::verdict::MIN_DAMPING_RATIO
    ));
    page.table(
        &[
            "",
            "max Re λ",
            "at",
            "smallest ζ (all modes)",
            "least damped in band",
            "verdict",
        ],
        &rows,
    );

    // Margins.
    if let Some(k) = gain {
        page.section("margins", "Loop margins over speed");
        let grid = MarginGrid::default();
        let ms = linspace(
            us[us.len() - 1] / o.margin_points as f64,
            us[us.len() - 1],
            o.margin_points,
        );
        let mut rows = Vec::new();
        let (mut gm, mut pm, mut dm, mut mimo) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for &s in &ms {
            let m = loop_margins_with(model, act, k, s, &grid)?;
            progress.inc(1);
            let g = m
                .channels
                .iter()
                .filter_map(|c| c.upper_gain_margin.map(|g| g.value))
                .fold(f64::INFINITY, f64::min);
            let p = m
                .channels
                .iter()
                .filter_map(|c| c.phase_margin_deg.map(|p| p.value.abs()))
                .fold(f64::INFINITY, f64::min);
            let d = m
                .channels
                .iter()
                .map(|c| c.disk_margin.value)
                .fold(f64::INFINITY, f64::min);
            gm.push(20.0 * g.log10());
            pm.push(p);
            dm.push(d);
            mimo.push(m.mimo_disk_margin.value);
            rows.push(vec![
                Cell::Num(format!("{s:.2} Hz")),
                Cell::Num(if g.is_finite() {
                    format!("×{g:.3} ({:.1} dB)", 20.0 * g.log10())
                } else {
                    "unbounded".into()
                }),
                Cell::Num(if p.is_finite() {
                    format!("{p:.1}°")
                } else {
                    "— (no crossover)".into()
                }),
                Cell::Num(format!("{d:.3}")),
                Cell::Num(format!(
                    "{:.3} at {:.1} Hz",
                    m.mimo_disk_margin.value, m.mimo_disk_margin.freq_hz
                )),
                Cell::Num(format!("{:.4e} 1/s", m.closed_loop_max_re_per_s)),
                Cell::Num(m.samples.to_string()),
            ]);
        }
        let fin = |v: &[f64]| {
            v.iter()
                .map(|x| if x.is_finite() { *x } else { f64::NAN })
                .collect::<Vec<_>>()
        };
        let panels = [
            Panel::new("disk margins", "rotor speed (Hz)", "disk margin α (–)")
                .with(Series::line(
                    "loop-at-a-time (worse axis)",
                    ms.clone(),
                    dm.clone(),
                ))
                .with(Series::line("MIMO (both inputs)", ms.clone(), mimo.clone()).dashed()),
            Panel::new(
                "gain and phase margins",
                "rotor speed (Hz)",
                "gain margin (dB) / phase margin (deg)",
            )
            .with(Series::line("gain margin (dB)", ms.clone(), fin(&gm)))
            .with(Series::line("phase margin (deg)", ms.clone(), fin(&pm)).dashed()),
        ];
        page.figure(
            &render("Loop margins over rotor speed", &panels, 1)?,
            "loop broken at the valve inputs: disk margins (loop-at-a-time and MIMO), gain and phase margins",
        )?;
        page.para(
            "Loop broken at the valve inputs, one axis with the other closed (loop-at-a-time), and both at once (MIMO balanced disk margin). \
             Each speed's frequency grid (0.1 Hz–10 kHz) is refined adaptively wherever the loop turns or changes fast; the samples column says how many it took.",
        );
        page.table(
            &[
                "rotor speed",
                "gain margin",
                "phase margin",
                "disk margin",
                "MIMO disk margin",
                "closed-loop max Re λ",
                "samples",
            ],
            &rows,
        );
    }

    // Demand and membranes.
    page.section("demand", "Actuator demand and membrane safety");
    let example;
    let (design, design_name) = match input.membrane {
        Some((d, n)) => (d, n.to_string()),
        None => {
            example = MembraneDesign::from_toml_str(MEMBRANE_EXAMPLE, "examples/membrane-design.toml")?;
            (
                &example,
                "examples/membrane-design.toml (the example design — give `--membrane FILE` for yours)"
                    .to_string(),
            )
        }
    };
    let checker = StressChecker::new(design, &design.derive()?)?;
    let mut demand_rows = Vec::new();
    let mut u_panel = Panel::new("valve voltage", "speed (Hz)", "|U_V| 0-peak (V)");
    let mut p_panel = Panel::new("load pressure", "speed (Hz)", "|ΔP_V| 0-peak (Pa)");
    let mut sf_panel = Panel::new(
        "membrane safety factor",
        "speed (Hz)",
        "min(σ_perm/σ, ε_perm/ε) (–)",
    )
    .with(Series::line("permitted (1)", vec![us[0], us[us.len() - 1]], vec![1.0, 1.0]).dashed());
    for (name, r) in [("open loop", Some(&open)), ("closed loop", closed.as_ref())] {
        let Some(r) = r else { continue };
        let u: Vec<f64> = r.voltage.iter().map(|v| v[0].norm().max(v[1].norm())).collect();
        let p: Vec<f64> = r.outputs.iter().map(|x| x[4].norm().max(x[5].norm())).collect();
        let sf: Vec<f64> = membrane_safety_factors(r, &checker, 72)
            .iter()
            .map(|s| s[0].min(s[1]))
            .collect();
        let arg = |v: &[f64], max: bool| {
            v.iter().enumerate().fold(
                (0usize, if max { f64::NEG_INFINITY } else { f64::INFINITY }),
                |a, (k, &x)| {
                    if (max && x > a.1) || (!max && x < a.1) {
                        (k, x)
                    } else {
                        a
                    }
                },
            )
        };
        let (ku, umax) = arg(&u, true);
        let (kp, pmax) = arg(&p, true);
        let (ks, smin) = arg(&sf, false);
        if name == "closed loop" {
            u_panel = u_panel.with(Series::line(name, us.to_vec(), u.clone()));
        }
        p_panel = p_panel.with(if name == "closed loop" {
            Series::line(name, us.to_vec(), p.clone()).dashed()
        } else {
            Series::line(name, us.to_vec(), p.clone())
        });
        sf_panel = sf_panel.with(Series::line(name, us.to_vec(), sf.clone()));
        demand_rows.push(vec![
            Cell::Text(name.into()),
            Cell::Num(if name == "open loop" {
                "0 (valve idle)".into()
            } else {
                format!("{umax:.4} V at {:.2} Hz", us[ku])
            }),
            Cell::Num(format!("{pmax:.4e} Pa at {:.2} Hz", us[kp])),
            Cell::Num(format!("{smin:.3} at {:.2} Hz", us[ks])),
            Cell::Marked(
                if smin >= 1.0 {
                    "within the permitted values"
                } else {
                    "permitted stress/strain EXCEEDED"
                }
                .into(),
                mark_of(Some(smin >= 1.0)),
            ),
        ]);
    }
    let mut panels = vec![p_panel, sf_panel];
    if closed.is_some() {
        panels.insert(0, u_panel);
    }
    page.figure(
        &render("Actuator demand along the unbalance sweep", &panels, 1)?,
        "steady unbalance demand: valve voltage (closed loop), load pressure ΔP_V and the smallest membrane safety factor over a revolution",
    )?;
    page.para(&format!(
        "Largest steady valve voltage and load pressure of either axis along the sweep, and the smallest membrane safety factor \
         min(σ_perm/σ, ε_perm/ε) over one revolution (72 phases) of both axes, membranes `{design_name}`."
    ));
    page.table(
        &[
            "",
            "max |U_V|",
            "max |ΔP_V|",
            "min membrane safety factor",
            "membranes",
        ],
        &demand_rows,
    );
    Ok(())
}
