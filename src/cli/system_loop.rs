//! `hydrorotor system support|margins`: the control loop seen from the bearing and from the
//! valve — the actuator as a frequency-dependent support k(f), c(f) (passive, under a gain, or
//! synthesised for a target; `system::support`) and the loop's gain, phase and disk margins
//! (`system::margins`).

use super::common::{load_actuator, progress, write_or_stdout};
use super::system::ModelArgs;
use clap::Args;
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::io::CsvTable;
use hydrorotor::system::control::StaticGain;
use hydrorotor::{Error, Result};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct MarginsArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Controller file: a static gain (`u = −K y`), a gain schedule or a dynamic controller
    /// (see `system modal --gain`); the loop is broken at the valve inputs.
    #[arg(long, visible_alias = "controller")]
    gain: PathBuf,
    /// Rotor speed, Hz (a table on stdout, or JSON with --json).
    #[arg(
        allow_negative_numbers = true,
        long,
        default_value_t = 100.0,
        conflicts_with = "speeds_hz"
    )]
    speed_hz: f64,
    /// Rotor speeds, Hz, one row of margins per speed (to --out, else stdout): a range `A:B`
    /// with --speed-points N, or a list `a,b,c`.
    #[arg(allow_hyphen_values = true, long)]
    speeds_hz: Option<String>,
    /// Number of equally spaced speeds of an `A:B` --speeds-hz range.
    #[arg(allow_negative_numbers = true, long, requires = "speeds_hz")]
    speed_points: Option<usize>,
    /// Lowest frequency of the loop-transfer grid, Hz.
    #[arg(allow_negative_numbers = true, long, default_value_t = 0.1)]
    fmin_hz: f64,
    /// Highest frequency of the grid, Hz (well beyond the valve's natural frequency).
    #[arg(allow_negative_numbers = true, long, default_value_t = 1e4)]
    fmax_hz: f64,
    /// Initial log-spaced grid points; the grid is then refined wherever the loop turns by more
    /// than 10° or changes by 20 % between neighbours, and crossings are solved between them.
    #[arg(allow_negative_numbers = true, long, default_value_t = 400)]
    points: usize,
    /// JSON instead of the table (one speed).
    #[arg(long)]
    json: bool,
    /// Output table of a --speeds-hz sweep, `.csv` or `.json` by extension; CSV on stdout when
    /// absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// SVG (one speed): Bode plot of the loop-at-a-time transfers l_x, l_y with the crossovers.
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct SupportArgs {
    /// Actuator parameter file (TOML `[actuator]`); default: Fig. 6 data.
    #[arg(long)]
    actuator: Option<PathBuf>,
    /// Controller file: a static gain (`u = −K y`), a gain schedule (needs --speed-hz) or a
    /// dynamic controller, whose transfer G_c(iω) acts as the gain −K(iω) (see
    /// `system modal --gain`); the passive actuator (u = 0) when absent.
    #[arg(long, visible_alias = "controller", conflicts_with = "target")]
    gain: Option<PathBuf>,
    /// Rotor speed whose gain a --gain schedule gives, Hz.
    #[arg(allow_negative_numbers = true, long)]
    speed_hz: Option<f64>,
    /// Synthesise the gain instead: the support `K_N_PER_M,C_N_S_PER_M` (stiffness, damping) to
    /// reach exactly at --target-hz (decentralised, both axes alike); needs --gain-out.
    #[arg(long, allow_hyphen_values = true, requires_all = ["target_hz", "gain_out"])]
    target: Option<String>,
    /// Vibration frequency the --target support is met at, Hz (e.g. a critical speed).
    #[arg(long, allow_negative_numbers = true)]
    target_hz: Option<f64>,
    /// Pressure gain K_p of the synthesised gain, V/Pa (a throttle between the ports, §3.1.5).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    pressure_gain_v_per_pa: f64,
    /// Where to write the synthesised gain (TOML, for --gain of the other commands).
    #[arg(long)]
    gain_out: Option<PathBuf>,
    /// Excitation frequencies, Hz (> 0): a range `A:B` with --points N equally spaced, or a
    /// list `a,b,c`.
    #[arg(allow_hyphen_values = true, long, default_value = "1:500")]
    freqs_hz: String,
    /// Number of equally spaced frequencies of an `A:B` --freqs-hz range.
    #[arg(allow_negative_numbers = true, long, default_value_t = 500)]
    points: usize,
    /// CSV output: freq_hz, kxx…kyy (N/m), cxx…cyy (N·s/m), F = −(k + iωc)·[x_L, y_L];
    /// stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// SVG: stiffness and damping against frequency (with --gain: passive dashed).
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
    /// Also print k_xx and c_xx, passive and with the gain, at these frequencies (Hz,
    /// comma-separated), e.g. the critical speeds.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    at_hz: Vec<f64>,
    /// Also write the coefficients as a ROSS `BearingElement` TOML block (frequency in rad/s)
    /// to add to a ROSS rotor file; see docs/ross.md.
    #[arg(long)]
    ross_out: Option<PathBuf>,
    /// Node of the ROSS bearing written by --ross-out.
    #[arg(long, default_value_t = 0, requires = "ross_out")]
    ross_node: usize,
}

pub fn margins(a: MarginsArgs) -> anyhow::Result<()> {
    use hydrorotor::lti::margins::{disk_gain_range, disk_phase_deg, AtFrequency};
    use hydrorotor::system::margins::loop_margins_with;
    let ctl = hydrorotor::system::controller::Controller::load(&a.gain)?;
    let top_hz = match &a.speeds_hz {
        Some(spec) => super::system::top_speed(&super::common::parse_speeds(
            "--speeds-hz",
            spec,
            a.speed_points,
            "--speed-points",
        )?),
        None => a.speed_hz,
    };
    let sm = super::system::load_model_at(&a.model, top_hz.max(0.0))?;
    sm.state_reduction(a.out.is_some());
    let (ex, act) = (sm.ex, sm.act);
    if !(10..=1_000_000).contains(&a.points) {
        return Err(Error::out_of_range("--points", a.points as f64, "10…1000000").into());
    }
    for (flag, f) in [("--fmin-hz", a.fmin_hz), ("--fmax-hz", a.fmax_hz)] {
        hydrorotor::error::require_magnitude(flag, f, 1e-9, 1e12)?;
    }
    let grid = hydrorotor::system::margins::MarginGrid {
        lo_hz: a.fmin_hz,
        hi_hz: a.fmax_hz,
        base_points: a.points,
        ..Default::default()
    };
    let opt = |m: Option<AtFrequency>, none: f64| m.map(|m| (m.value, m.freq_hz)).unwrap_or((none, f64::NAN));
    if let Some(spec) = &a.speeds_hz {
        let speeds = super::common::parse_speeds("--speeds-hz", spec, a.speed_points, "--speed-points")?;
        super::common::check_table_out("--out", a.out.as_deref())?;
        let pb = progress(speeds.len() as u64, "loop margins");
        let mut t = CsvTable::new(&[
            "speed_hz",
            "max_re_per_s",
            "gm_x",
            "gm_x_freq_hz",
            "pm_x_deg",
            "pm_x_freq_hz",
            "disk_x",
            "gm_y",
            "gm_y_freq_hz",
            "pm_y_deg",
            "pm_y_freq_hz",
            "disk_y",
            "disk_mimo",
            "disk_mimo_freq_hz",
        ]);
        use rayon::prelude::*;
        let rows: Vec<Result<Vec<f64>>> = speeds
            .par_iter()
            .map(|&sp| {
                let m = loop_margins_with(&ex.rotor, &act, &ctl, sp, &grid)?;
                let mut row = vec![sp, m.closed_loop_max_re_per_s];
                for c in &m.channels {
                    let (g, gf) = opt(c.upper_gain_margin, f64::INFINITY);
                    // No crossover: the margin is unbounded (`inf`) and has no frequency (`nan`).
                    let (p, pf) = opt(c.phase_margin_deg, f64::INFINITY);
                    row.extend([g, gf, p, pf, c.disk_margin.value]);
                }
                row.extend([m.mimo_disk_margin.value, m.mimo_disk_margin.freq_hz]);
                pb.inc(1);
                Ok(row)
            })
            .collect();
        for r in rows {
            t.push(r?);
        }
        pb.finish_and_clear();
        super::common::write_table("--out", a.out.as_deref(), &t)?;
        return Ok(());
    }
    hydrorotor::error::require_non_negative("--speed-hz", a.speed_hz)?;
    let m = loop_margins_with(&ex.rotor, &act, &ctl, a.speed_hz, &grid)?;
    if let Some(p) = &a.plot {
        let sys = hydrorotor::system::margins::loop_transfer_with(&ex.rotor, &act, &ctl, a.speed_hz)?;
        let freqs = hydrorotor::actuator::response::log_space_hz(a.fmin_hz, a.fmax_hz, 4000)?;
        let fr = sys.freq_response(&freqs)?;
        let mut curves = Vec::new();
        for (i, name) in ["l_x (at U_Vx)", "l_y (at U_Vy)"].into_iter().enumerate() {
            let l: Vec<num_complex::Complex64> = (0..freqs.len())
                .map(|k| {
                    let lk = [
                        [fr.get(k, 0, 0), fr.get(k, 0, 1)],
                        [fr.get(k, 1, 0), fr.get(k, 1, 1)],
                    ];
                    hydrorotor::system::margins::one_loop(lk, i)
                })
                .collect();
            curves.push(hydrorotor::plot::bode::BodeCurve {
                name: name.into(),
                freqs_hz: freqs.clone(),
                mag: l.iter().map(|v| v.norm()).collect(),
                phase_deg: hydrorotor::lti::freq_response::unwrap_deg(
                    &l.iter().map(|v| v.arg().to_degrees()).collect::<Vec<_>>(),
                ),
                dashed: i == 1,
                markers: false,
            });
        }
        let c = &m.channels[0];
        let mut marks = Vec::new();
        if let Some(g) = c.upper_gain_margin {
            marks.push((g.freq_hz, format!("GM {:.2}", g.value)));
        }
        if let Some(p) = c.phase_margin_deg {
            marks.push((p.freq_hz, format!("PM {:.1}°", p.value)));
        }
        let [mag, phase] = hydrorotor::plot::bode::bode_panels("loop transfer", "|l| (–)", &curves, &marks);
        // The crossover references: |l| = 1 (gain crossover, phase margin) and −180° (and every
        // further turn the unwrapped phase reaches: phase crossovers, gain margin).
        let mut phase = phase;
        let lowest = curves
            .iter()
            .flat_map(|c| c.phase_deg.iter().copied())
            .filter(|v| v.is_finite())
            .fold(0.0, f64::min);
        let mut k = 0;
        while -180.0 - 360.0 * k as f64 >= lowest - 180.0 && k < 8 {
            let v = -180.0 - 360.0 * k as f64;
            phase = phase.hline(v, format!("{v}°"));
            k += 1;
        }
        let panels = [mag.hline(1.0, "|l| = 1"), phase];
        hydrorotor::plot::write_svg(
            p,
            &format!(
                "Loop-at-a-time transfers at {} Hz rotor speed, {} from {}",
                a.speed_hz,
                ctl.describe(),
                a.gain.display()
            ),
            &panels,
            1,
        )?;
    }
    if a.json {
        write_or_stdout(None, &format!("{}\n", serde_json::to_string_pretty(&m)?))?;
        return Ok(());
    }
    let at = |v: Option<AtFrequency>, f: &dyn Fn(f64) -> String| match v {
        Some(v) => format!("{} at {:.2} Hz", f(v.value), v.freq_hz),
        None => "—".into(),
    };
    let disk = |d: AtFrequency| {
        let (lo, hi) = disk_gain_range(d.value);
        format!(
            "{:.3} at {:.2} Hz (gain ×{lo:.3}…×{hi:.3}, phase ±{:.1}°)",
            d.value,
            d.freq_hz,
            disk_phase_deg(d.value)
        )
    };
    let mut out = format!(
        "loop margins at {} Hz rotor speed, loop broken at the valve inputs ({} frequency samples); closed loop {} (max Re λ = {:.4} 1/s)\n",
        a.speed_hz,
        m.samples,
        if m.closed_loop_max_re_per_s < 0.0 { "stable" } else { "UNSTABLE — margins are not meaningful" },
        m.closed_loop_max_re_per_s
    );
    for (name, c) in ["U_Vx", "U_Vy"].iter().zip(&m.channels) {
        out.push_str(&format!(
            "{name} (other loop closed): gain margin {}, lower {}; phase margin {}; disk margin {}; \
             sensitivity peak M_s {:.3} at {:.2} Hz\n",
            at(c.upper_gain_margin, &|v| format!(
                "×{v:.3} ({:.2} dB)",
                20.0 * v.log10()
            )),
            at(c.lower_gain_margin, &|v| format!(
                "×{v:.3} ({:.2} dB)",
                20.0 * v.log10()
            )),
            at(c.phase_margin_deg, &|v| format!("{v:.2}°")),
            disk(c.disk_margin),
            c.sensitivity_peak.value,
            c.sensitivity_peak.freq_hz
        ));
        let list = |v: &[AtFrequency], f: &dyn Fn(f64) -> String| {
            v.iter()
                .map(|x| format!("{} @ {:.2} Hz", f(x.value), x.freq_hz))
                .collect::<Vec<_>>()
                .join(", ")
        };
        out.push_str(&format!(
            "  phase crossovers: {}\n  gain crossovers: {}\n",
            list(&c.gain_margins, &|v| format!("×{v:.3}")),
            list(&c.phase_margins_deg, &|v| format!("{v:.1}°"))
        ));
    }
    out.push_str(&format!(
        "both inputs at once (MIMO): disk margin {}\n",
        disk(m.mimo_disk_margin)
    ));
    write_or_stdout(None, &out)?;
    Ok(())
}

pub fn support(a: SupportArgs) -> anyhow::Result<()> {
    use hydrorotor::plot::support_panels;
    use hydrorotor::system::controller::{Controller, Frozen};
    use hydrorotor::system::support::{support_coefficients_with, support_table};
    // The frequencies first: a bad --freqs-hz fails before anything is computed or written.
    let freqs = super::common::parse_freqs_hz(
        "--freqs-hz",
        &a.freqs_hz,
        a.freqs_hz.contains(':').then_some(a.points),
        "--points",
    )?;
    super::common::check_table_out("--out", a.out.as_deref())?;
    if let Some(p) = &a.ross_out {
        super::common::out_format("--ross-out", p, &[super::common::OutFormat::Toml])?;
    }
    let (lo, hi) = hydrorotor::system::support::FREQ_RANGE_HZ;
    for &f in &freqs {
        hydrorotor::error::require_magnitude("--freqs-hz", f, lo, hi)?;
    }
    let act = load_actuator(a.actuator.as_ref())?;
    let ctl = super::system::load_controller(a.gain.as_ref())?;
    let mut frozen = match (&ctl, a.speed_hz) {
        (Some(c @ Controller::Scheduled(_)), Some(s)) => {
            hydrorotor::error::require_non_negative("--speed-hz", s)?;
            Some(c.frozen_at(s))
        }
        (Some(Controller::Scheduled(_)), None) => {
            return Err(Error::invalid(
                "--speed-hz",
                "a gain schedule gives the support at one rotor speed: give --speed-hz",
            )
            .into())
        }
        (Some(c), _) => Some(c.frozen_at(a.speed_hz.unwrap_or(0.0))),
        (None, _) => None,
    };
    if let (Some(t), Some(f), Some(out)) = (&a.target, a.target_hz, &a.gain_out) {
        let bad = || {
            Error::invalid(
                "--target",
                format!("`{t}`: expected K_N_PER_M,C_N_S_PER_M, e.g. 5e6,2e4"),
            )
        };
        let v: Vec<f64> = t
            .split(',')
            .map(|x| x.trim().parse::<f64>().map_err(|_| bad()))
            .collect::<Result<_>>()?;
        let [k, c] = v.as_slice() else {
            return Err(bad().into());
        };
        let (lo, hi) = hydrorotor::system::support::FREQ_RANGE_HZ;
        hydrorotor::error::require_magnitude("--target-hz", f, lo, hi)?;
        let g = hydrorotor::system::support::gain_for_support(&act, f, *k, *c, a.pressure_gain_v_per_pa)?;
        let sg = StaticGain::given(g)?;
        hydrorotor::io::write_atomic(out, sg.to_toml_string()?.as_bytes())?;
        eprintln!(
            "gain for k = {k:e} N/m, c = {c:e} N·s/m at {f} Hz: K_x = {:.4e} V/m, K_v = {:.4e} V·s/m, K_p = {:.4e} V/Pa; \
             wrote {} — check it on the rotor with `hydrorotor system stability --gain {}`",
            sg.gain[(0, 0)],
            sg.gain[(0, 2)],
            sg.gain[(0, 4)],
            out.display(),
            out.display()
        );
        frozen = Some(Frozen::Gain(sg.gain));
    }
    for &f in &a.at_hz {
        hydrorotor::error::require_magnitude("--at-hz", f, lo, hi)?;
    }
    let coeffs = support_coefficients_with(&act, frozen.as_ref(), &freqs)?;
    if let Some(p) = &a.plot {
        let passive;
        let panels = if frozen.is_some() {
            passive = support_coefficients_with(&act, None, &freqs)?;
            support_panels(&passive, Some(&coeffs))
        } else {
            support_panels(&coeffs, None)
        };
        let what = match (&a.gain, &a.gain_out, &a.target) {
            (Some(g), _, _) => format!(
                "with the {} {}",
                ctl.as_ref().map(|c| c.describe()).unwrap_or_default(),
                g.display()
            ),
            (None, Some(g), Some(t)) => format!("with the gain {} synthesised for k,c = {t}", g.display()),
            _ => "passive".into(),
        };
        hydrorotor::plot::write_svg(p, &format!("Actuator as a bearing support, {what}"), &panels, 2)?;
    }
    super::common::write_table("--out", a.out.as_deref(), &support_table(&coeffs))?;
    if let Some(p) = &a.ross_out {
        use hydrorotor::rotor::ross::{ross_bearing_toml, RossBearingTable};
        let flat = |m: &[[f64; 2]; 2]| [m[0][0], m[0][1], m[1][0], m[1][1]];
        let table = RossBearingTable {
            tag: "actuator".into(),
            node: a.ross_node,
            freqs_hz: coeffs.iter().map(|c| c.freq_hz).collect(),
            stiffness_n_per_m: coeffs.iter().map(|c| flat(&c.stiffness_n_per_m)).collect(),
            damping_n_s_per_m: coeffs.iter().map(|c| flat(&c.damping_n_s_per_m)).collect(),
        };
        hydrorotor::io::write_atomic(p, ross_bearing_toml(&table)?.as_bytes())?;
        eprintln!(
            "wrote the actuator as ROSS BearingElement `actuator` on node {} to {} (ROSS evaluates \
             it at frequency = rotor speed: exact for synchronous response, an approximation for \
             modes whose frequency differs from the speed)",
            a.ross_node,
            p.display()
        );
    }
    print_support_reading(&act, frozen.as_ref(), &a.at_hz, "the --at-hz frequencies")?;
    // Signs a rotordynamicist checks first: where the support pushes along with the motion.
    let z0 = hydrorotor::system::support::dynamic_stiffness_with(
        &act,
        frozen.as_ref(),
        num_complex::Complex64::new(0.0, 0.0),
    )?;
    if z0[0][0].re < 0.0 {
        eprintln!(
            "note: static support stiffness Z(0) = {:.4e} N/m < 0 — the rotor must be held by its other bearings",
            z0[0][0].re
        );
    }
    let range = |bad: &dyn Fn(&hydrorotor::system::support::SupportCoefficients) -> bool| {
        let f: Vec<f64> = coeffs.iter().filter(|c| bad(c)).map(|c| c.freq_hz).collect();
        f.first().map(|lo| (*lo, *f.last().unwrap_or(lo), f.len()))
    };
    if let Some((lo, hi, n)) = range(&|c| c.stiffness_n_per_m[0][0] < 0.0) {
        eprintln!(
            "note: k_xx < 0 at {n} of {} frequencies, {lo}–{hi} Hz",
            coeffs.len()
        );
    }
    if let Some((lo, hi, n)) = range(&|c| c.damping_n_s_per_m[0][0] < 0.0) {
        eprintln!(
            "note: c_xx < 0 at {n} of {} frequencies, {lo}–{hi} Hz — the support feeds energy into vibrations there",
            coeffs.len()
        );
    }
    Ok(())
}

/// What a gain does at the bearing, on stderr: support k_xx, c_xx passive → with the gain at
/// `freqs_hz` (described by `what`), and the pressure feedback read as a throttle (paper §3.1.5).
pub(super) fn print_support_reading(
    act: &ActuatorParams,
    controller: Option<&hydrorotor::system::controller::Frozen>,
    freqs_hz: &[f64],
    what: &str,
) -> Result<()> {
    use hydrorotor::system::controller::Frozen;
    use hydrorotor::system::support::{support_coefficients_with, throttle_reading};
    if freqs_hz.is_empty() {
        return Ok(());
    }
    let passive = support_coefficients_with(act, None, freqs_hz)?;
    let controlled = controller
        .map(|k| support_coefficients_with(act, Some(k), freqs_hz))
        .transpose()?;
    let gain = match controller {
        Some(Frozen::Gain(k)) => Some(k),
        _ => None,
    };
    eprintln!(
        "actuator support at {what}, x axis (F = −(k + iωc)·x_L){}:",
        if controller.is_some() {
            ", passive → with the controller"
        } else {
            ""
        }
    );
    eprintln!("  {:>9}  {:>25}  {:>27}", "freq_hz", "k_xx, N/m", "c_xx, N·s/m");
    for (i, p) in passive.iter().enumerate() {
        let (k0, c0) = (p.stiffness_n_per_m[0][0], p.damping_n_s_per_m[0][0]);
        let (ks, cs) = match &controlled {
            Some(c) => (
                format!("{k0:.4e} → {:.4e}", c[i].stiffness_n_per_m[0][0]),
                format!("{c0:.4e} → {:.4e}", c[i].damping_n_s_per_m[0][0]),
            ),
            None => (format!("{k0:.4e}"), format!("{c0:.4e}")),
        };
        eprintln!("  {:>9.3}  {ks:>25}  {cs:>27}", p.freq_hz);
    }
    if let Some(k) = gain {
        let t = throttle_reading(act, k, 0)?;
        if t.added_leakage_m5_per_n_s != 0.0 {
            eprintln!(
                "pressure feedback acts as a throttle between the chamber ports: leakage K_pq + K_v·K_p = \
                 {:.4e} + {:.4e} m⁵/(N·s), ω_K = {:.2} → {:.2} Hz (valve taken ideal)",
                t.valve_leakage_m5_per_n_s,
                t.added_leakage_m5_per_n_s,
                t.omega_k_open_hz,
                t.omega_k_closed_hz
            );
        }
    }
    Ok(())
}
