//! `hydrorotor rotor …`: modal analysis, Campbell diagram, unbalance response and Ritz
//! reduction of a rotor model file (matrix form or FE form).

use super::common::load_rotor_noting;
use super::common::{progress, write_or_stdout};
use clap::{Args, Subcommand};
use hydrorotor::rotor::campbell::{campbell, campbell_sparse};
use hydrorotor::rotor::modal::modes_at;
use hydrorotor::rotor::reduction::{ritz_reduce, ritz_reduce_static_corrected};
use hydrorotor::rotor::size::{self, auto_path, Analysis, SolverPath};
use hydrorotor::rotor::sparse_modal::{modes_sparse, ModeTarget};
use hydrorotor::rotor::unbalance::{
    self, node_probe, node_probe_sparse, unbalance_response, unbalance_response_sparse,
};
use hydrorotor::rotor::{load_rotor_sparse_noted, to_matrix_toml, RotorModel, SparseRotor};
use hydrorotor::{Error, Result};
use std::path::PathBuf;

#[derive(Debug, Subcommand)]
pub enum RotorCmd {
    /// Damped modes at one speed: frequency, damping ratio, log dec, whirl.
    Modal(ModalArgs),
    /// Campbell diagram over a speed range (modes tracked by shape), critical speeds.
    Campbell(CampbellArgs),
    /// Steady unbalance response vs speed at a node (amplitude, phase, orbit).
    Unbalance(UnbalanceArgs),
    /// Ritz reduction to the lowest undamped modes; writes a matrix-form rotor file.
    Reduce(ReduceArgs),
    /// Write a rotor model file (any form: FE, ROSS, matrix) in matrix form, its matrices as
    /// non-zero entries (any size) or as rows.
    Export(ExportArgs),
}

/// `--form` of `rotor export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportForm {
    /// Non-zero entries `{ rows, cols, values }`: O(non-zeros), for any size.
    Entries,
    /// Every entry, row by row (dense: refused when the model is too large for memory).
    Rows,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Rotor model file (TOML: matrix form, FE form or a ROSS 2.x rotor).
    #[arg(long)]
    model: PathBuf,
    /// How the matrices are written.
    #[arg(long, value_enum, default_value_t = ExportForm::Entries)]
    form: ExportForm,
    /// Output: the model in matrix form (TOML); stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `--solver`: which implementation runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverArg {
    /// Dense up to 100 coordinates (unbalance: 16), sparse above.
    Auto,
    /// Dense matrices (the reference; O(f³) per speed).
    Dense,
    /// Sparse LU and shift-invert Krylov–Schur (O(f) per speed for an FE rotor).
    Sparse,
}

/// The model in the form the chosen path uses.
enum Loaded {
    Dense(RotorModel),
    Sparse(SparseRotor),
}

impl Loaded {
    fn path(&self) -> SolverPath {
        match self {
            Loaded::Dense(_) => SolverPath::Dense,
            Loaded::Sparse(_) => SolverPath::Sparse,
        }
    }
    fn n_dof(&self) -> usize {
        match self {
            Loaded::Dense(m) => m.n_dof(),
            Loaded::Sparse(m) => m.n_dof(),
        }
    }
}

/// Load `path` sparse, then keep it sparse or make it dense as `solver` (or its size) says;
/// the size guard checks `analysis` on that path before anything large is allocated.
/// The file's notes go to stderr (`speeds_hz`: the speeds the analysis runs at, for the notes
/// on bearing tables they leave).
fn load(path: &std::path::Path, solver: SolverArg, analysis: Analysis, speeds_hz: &[f64]) -> Result<Loaded> {
    let (sp, notes) = load_rotor_sparse_noted(path)?;
    super::common::print_rotor_notes(path, &notes, &sp.speed_terms, speeds_hz);
    let chosen = match solver {
        SolverArg::Auto => auto_path(sp.n_dof(), analysis),
        SolverArg::Dense => SolverPath::Dense,
        SolverArg::Sparse => SolverPath::Sparse,
    };
    size::check_analysis(sp.n_dof(), sp.nnz(), chosen, analysis)?;
    Ok(match chosen {
        SolverPath::Dense => Loaded::Dense(sp.to_dense()?),
        SolverPath::Sparse => Loaded::Sparse(sp),
    })
}

/// One line naming the path that ran (printed with every result).
fn path_line(l: &Loaded, what: &str) -> String {
    match l.path() {
        SolverPath::Dense => format!("path: dense ({} coordinates; {what})", l.n_dof()),
        SolverPath::Sparse => {
            let lu = match l {
                Loaded::Sparse(m) => match m.band() {
                    Some((kl, ku)) => format!("banded LU, {kl} + {ku} diagonals"),
                    None => "general sparse LU".to_string(),
                },
                Loaded::Dense(_) => unreachable!("the sparse path holds a sparse model"),
            };
            format!(
                "path: sparse ({} coordinates; {what}; {lu}, shift-invert Krylov–Schur for modes)",
                l.n_dof()
            )
        }
    }
}

#[derive(Debug, Args)]
pub struct ModalArgs {
    /// Rotor model file (TOML: matrix form, FE form or a ROSS 2.x rotor).
    #[arg(long)]
    model: PathBuf,
    /// Spin speed, Hz.
    #[arg(allow_negative_numbers = true, long)]
    speed_hz: f64,
    /// Number of modes to list.
    #[arg(allow_negative_numbers = true, long, default_value_t = 8)]
    modes: usize,
    /// Print JSON (with mode shapes `shape_re`/`shape_im` per coordinate) instead of a table.
    #[arg(long)]
    json: bool,
    /// List the modes nearest this frequency (Hz) instead of the lowest.
    #[arg(allow_negative_numbers = true, long)]
    near_hz: Option<f64>,
    /// Implementation: dense, sparse, or auto (by size).
    #[arg(long, value_enum, default_value_t = SolverArg::Auto)]
    solver: SolverArg,
}

#[derive(Debug, Args)]
pub struct CampbellArgs {
    /// Rotor model file (TOML).
    #[arg(long)]
    model: PathBuf,
    /// Speeds, Hz: a range `A:B` with --speed-points N (N equally spaced speeds from A to B),
    /// or a list `a,b,c`.
    #[arg(allow_hyphen_values = true, long)]
    speeds_hz: String,
    /// Number of equally spaced speeds of an `A:B` --speeds-hz range.
    #[arg(allow_negative_numbers = true, long)]
    speed_points: Option<usize>,
    /// Number of modes to track.
    #[arg(allow_negative_numbers = true, long, default_value_t = 6)]
    modes: usize,
    /// CSV output (`speed_hz,mode,freq_hz,damping_ratio,log_dec,whirl`; `.csv`); stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// SVG plot of the Campbell diagram.
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
    /// CSV of the critical speeds refined on the exact eigenvalues, full precision
    /// (`mode,whirl,speed_hz,speed_rpm,grid_speed_hz,bracket_hz,damping_ratio`).
    #[arg(long)]
    critical_out: Option<PathBuf>,
    /// JSON file with the verdict on the critical speeds (refinement, modes tracked high enough).
    #[arg(long)]
    verdict: Option<PathBuf>,
    /// Implementation: dense, sparse, or auto (by size).
    #[arg(long, value_enum, default_value_t = SolverArg::Auto)]
    solver: SolverArg,
}

#[derive(Debug, Args)]
pub struct UnbalanceArgs {
    /// Rotor model file (TOML).
    #[arg(long)]
    model: PathBuf,
    /// Node number (coordinates `x<N>`, `y<N>`), or `bearing` for the actuator bearing (J_L).
    #[arg(long)]
    node: String,
    /// Speeds, Hz: a range `A:B` with --speed-points N (N equally spaced speeds from A to B),
    /// or a list `a,b,c`.
    #[arg(allow_hyphen_values = true, long)]
    speeds_hz: String,
    /// Number of equally spaced speeds of an `A:B` --speeds-hz range.
    #[arg(allow_negative_numbers = true, long)]
    speed_points: Option<usize>,
    /// Output table (`speed_hz,x_amp_m,x_phase_deg,y_amp_m,y_phase_deg,major_m,major_angle_rad`),
    /// `.csv` or `.json` by extension; CSV on stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// SVG plot of amplitude and phase.
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
    /// Operating speed range `MIN:MAX` (or one speed), Hz: check every resonance peak of the
    /// orbit's major semi-axis against API 617's required separation margin.
    #[arg(long, allow_hyphen_values = true)]
    operating_hz: Option<String>,
    /// JSON file with the API 617 verdict (with --operating-hz).
    #[arg(long)]
    verdict: Option<PathBuf>,
    /// Implementation: dense, sparse, or auto (by size).
    #[arg(long, value_enum, default_value_t = SolverArg::Auto)]
    solver: SolverArg,
}

#[derive(Debug, Args)]
pub struct ReduceArgs {
    /// Rotor model file (TOML).
    #[arg(long)]
    model: PathBuf,
    /// Number of modes to keep.
    #[arg(allow_negative_numbers = true, long)]
    modes: usize,
    /// Reference speed of the undamped modes, Hz.
    #[arg(allow_negative_numbers = true, long, default_value_t = 0.0)]
    ref_speed_hz: f64,
    /// Add the static shapes of the two actuator forces (Q⁻¹J_Lᵀ) to the basis, so the
    /// reduced model (modes + 2 coordinates, fewer where a shape already lies in the modes'
    /// span) keeps the bearing's static compliance exactly.
    #[arg(long)]
    static_correction: bool,
    /// Output: the reduced model in matrix form (TOML); stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(cmd: RotorCmd) -> anyhow::Result<()> {
    match cmd {
        RotorCmd::Modal(a) => modal(a),
        RotorCmd::Campbell(a) => return campbell_cmd(a),
        RotorCmd::Unbalance(a) => return unbalance_cmd(a),
        RotorCmd::Reduce(a) => reduce(a),
        RotorCmd::Export(a) => export(a),
    }?;
    Ok(())
}

/// A rotor speed flag: 0…[`hydrorotor::limits::MAX_SPEED_HZ`] Hz.
fn check_speed(flag: &str, s: f64) -> Result<()> {
    let max = hydrorotor::limits::MAX_SPEED_HZ;
    if s.is_finite() && (0.0..=max).contains(&s) {
        Ok(())
    } else {
        Err(Error::out_of_range(
            flag,
            s,
            format!("must be 0…{} Hz", hydrorotor::error::fmt_value(max)),
        ))
    }
}

fn modal(a: ModalArgs) -> Result<()> {
    check_speed("--speed-hz", a.speed_hz)?;
    if a.modes == 0 {
        return Err(Error::invalid("--modes", "0: must be at least 1"));
    }
    if let Some(h) = a.near_hz {
        if !(h.is_finite() && h >= 0.0) {
            return Err(Error::invalid(
                "--near-hz",
                format!("{h}: must be finite and >= 0"),
            ));
        }
    }
    let loaded = load(
        &a.model,
        a.solver,
        Analysis::Modal { n_modes: a.modes },
        &[a.speed_hz],
    )?;
    let target = a.near_hz.map_or(ModeTarget::Lowest, ModeTarget::NearHz);
    let mut modes = match &loaded {
        Loaded::Dense(m) => {
            let mut all = modes_at(m, hydrorotor::units::Hz(a.speed_hz))?;
            if let Some(h) = a.near_hz {
                all.sort_by(|x, y| (x.freq_hz - h).abs().total_cmp(&(y.freq_hz - h).abs()));
                all.truncate(a.modes);
                all.sort_by(|x, y| x.freq_hz.total_cmp(&y.freq_hz));
            }
            all
        }
        Loaded::Sparse(m) => modes_sparse(m, hydrorotor::units::Hz(a.speed_hz), a.modes, target)?,
    };
    modes.truncate(a.modes);
    let worst = modes.iter().map(|m| m.residual).fold(0.0, f64::max);
    let dof_names = match &loaded {
        Loaded::Dense(m) => &m.dof_names,
        Loaded::Sparse(m) => &m.dof_names,
    };
    if a.json {
        let list: Vec<serde_json::Value> = modes
            .iter()
            .map(|m| {
                let mut v = serde_json::to_value(m).unwrap_or_default();
                v["shape_re"] = m.shape.iter().map(|c| c.re).collect();
                v["shape_im"] = m.shape.iter().map(|c| c.im).collect();
                v
            })
            .collect();
        let v = serde_json::json!({
            "speed_hz": a.speed_hz,
            "n_dof": loaded.n_dof(),
            "path": loaded.path().as_str(),
            "dof_names": dof_names,
            "modes": list,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&v).map_err(|e| Error::invalid("JSON", e.to_string()))?
        );
    } else {
        println!(
            "rotor: {} ({} coordinates), speed {} Hz",
            a.model.display(),
            loaded.n_dof(),
            a.speed_hz
        );
        println!(
            "{}; worst backward error of a listed mode {worst:.1e}",
            path_line(&loaded, &format!("{} modes", modes.len()))
        );
        println!(
            "{:>4} {:>14} {:>12} {:>12} {:>9} {:>14}",
            "mode", "freq_hz", "damping", "log_dec", "whirl", "re_1_s"
        );
        // |ζ| below this is the rounding of an undamped mode (≈ 1e-13 here), not damping: shown
        // as 0 in the table; --json keeps the raw values.
        const ZETA_ROUNDING: f64 = 1e-9;
        let mut zeroed = false;
        for (k, m) in modes.iter().enumerate() {
            let undamped = m.damping_ratio.abs() < ZETA_ROUNDING;
            zeroed |= undamped;
            let (z, d, re) = if undamped {
                (0.0, 0.0, 0.0)
            } else {
                (m.damping_ratio, m.log_dec, m.eigenvalue_re)
            };
            println!(
                "{:>4} {:>14.6} {:>12.4e} {:>12.4e} {:>9} {:>14.6e}",
                k + 1,
                m.freq_hz,
                z,
                d,
                m.whirl.as_str(),
                re
            );
        }
        if zeroed {
            println!("(|damping| < {ZETA_ROUNDING:e} is rounding of an undamped mode, shown as 0; --json has the raw values)");
        }
    }
    Ok(())
}

fn campbell_cmd(a: CampbellArgs) -> anyhow::Result<()> {
    let speeds = super::common::parse_speeds("--speeds-hz", &a.speeds_hz, a.speed_points, "--speed-points")?;
    for (flag, p) in [("--out", &a.out), ("--critical-out", &a.critical_out)] {
        if let Some(p) = p {
            super::common::out_format(flag, p, &[super::common::OutFormat::Csv])?;
        }
    }
    super::common::check_verdict_out(a.verdict.as_deref())?;
    let loaded = load(
        &a.model,
        a.solver,
        Analysis::Campbell {
            n_modes: a.modes + hydrorotor::rotor::campbell::SPARE_MODES,
            threads: rayon::current_num_threads(),
        },
        &speeds,
    )?;
    let pb = progress(speeds.len() as u64, "campbell");
    let c = match &loaded {
        Loaded::Dense(m) => campbell(m, &speeds, a.modes, &pb)?,
        Loaded::Sparse(m) => campbell_sparse(m, &speeds, a.modes, &pb)?,
    };
    pb.finish_and_clear();
    let line = path_line(
        &loaded,
        &format!("{} speeds, {} tracks", speeds.len(), c.tracks.len()),
    );
    if a.out.is_some() {
        println!("{line}");
    } else {
        eprintln!("{line}");
    }
    let n_eig = a.modes + hydrorotor::rotor::campbell::SPARE_MODES;
    let crit = match &loaded {
        Loaded::Dense(m) => hydrorotor::rotor::critical::refined_critical_speeds(&c, &|s| {
            modes_at(m, hydrorotor::units::Hz(s))
        })?,
        Loaded::Sparse(m) => hydrorotor::rotor::critical::refined_critical_speeds_guided(&c, &|s, guide| {
            hydrorotor::rotor::critical::modes_near_crossing_from(m, s, n_eig, guide)
        })?,
    };
    super::common::finish_verdict(
        hydrorotor::rotor::critical::campbell_verdict(&c, &crit),
        a.verdict.as_deref(),
    )?;
    write_or_stdout(a.out.as_deref(), &c.to_csv_string())?;
    if let Some(p) = &a.plot {
        hydrorotor::plot::write_svg(
            p,
            &format!("Campbell diagram: {}", a.model.display()),
            &hydrorotor::plot::campbell_panels(&c),
            1,
        )?;
    }
    if let Some(p) = &a.critical_out {
        use hydrorotor::io::csv_table::format_number;
        let mut t = String::from("mode,whirl,speed_hz,speed_rpm,grid_speed_hz,bracket_hz,damping_ratio\n");
        for cs in &crit {
            t.push_str(&format!(
                "{},{},{},{},{},{},{}\n",
                cs.mode,
                cs.whirl.as_str(),
                format_number(cs.speed_hz),
                format_number(cs.speed_hz * 60.0),
                format_number(cs.grid_speed_hz),
                format_number(cs.bracket_hz),
                format_number(cs.damping_ratio)
            ));
        }
        hydrorotor::io::write_atomic(p, t.as_bytes())?;
    }
    if a.out.is_some() {
        if crit.is_empty() {
            println!(
                "no critical speed (1× crossing) in {}–{} Hz",
                speeds[0],
                speeds[speeds.len() - 1]
            );
        }
        // Full precision (shortest round trip); refined by Brent on the eigenvalues to 1e-12.
        for cs in crit {
            println!(
                "critical speed {} Hz ({} rpm): mode {} {} (refined on the exact eigenvalues, bracket {:.1e} Hz; grid estimate {} Hz)",
                cs.speed_hz,
                cs.speed_hz * 60.0,
                cs.mode,
                cs.whirl.as_str(),
                cs.bracket_hz,
                cs.grid_speed_hz
            );
        }
    }
    Ok(())
}

fn unbalance_cmd(a: UnbalanceArgs) -> anyhow::Result<()> {
    let speeds = super::common::parse_speeds("--speeds-hz", &a.speeds_hz, a.speed_points, "--speed-points")?;
    super::common::check_table_out("--out", a.out.as_deref())?;
    super::common::check_verdict_out(a.verdict.as_deref())?;
    let range = super::common::operating_range("--operating-hz", a.operating_hz.as_deref())?;
    let loaded = load(
        &a.model,
        a.solver,
        Analysis::Unbalance {
            threads: rayon::current_num_threads(),
        },
        &speeds,
    )?;
    let name = if a.node == "bearing" {
        "actuator bearing".to_string()
    } else {
        format!("node {}", a.node)
    };
    let pb = progress(speeds.len() as u64, "unbalance");
    let probe = match (&loaded, a.node == "bearing") {
        (Loaded::Dense(m), true) => m.bearing_jacobian.clone(),
        (Loaded::Dense(m), false) => node_probe(m, &a.node)?,
        (Loaded::Sparse(m), true) => m.bearing_jacobian.clone(),
        (Loaded::Sparse(m), false) => node_probe_sparse(m, &a.node)?,
    };
    let r = match &loaded {
        Loaded::Dense(m) => unbalance_response(m, &probe, &speeds, &pb)?,
        Loaded::Sparse(m) => unbalance_response_sparse(m, &probe, &speeds, &pb)?,
    };
    pb.finish_and_clear();
    let line = path_line(
        &loaded,
        &format!("{} speeds, exact solve per speed", speeds.len()),
    );
    if a.out.is_some() {
        println!("{line}");
    } else {
        eprintln!("{line}");
    }
    let table = unbalance::to_csv_table(&r);
    let major: Vec<f64> = r.iter().map(|p| p.major_m()).collect();
    let exact = |s: f64| -> Result<f64> {
        let none = &hydrorotor::progress::NoProgress;
        Ok(match &loaded {
            Loaded::Dense(m) => unbalance_response(m, &probe, &[s], none)?,
            Loaded::Sparse(m) => unbalance_response_sparse(m, &probe, &[s], none)?,
        }[0]
        .major_m())
    };
    let verdict = super::common::report_sweep(
        &speeds,
        &major,
        &exact,
        range,
        &format!("the {name} orbit"),
        true,
        a.out.is_none(),
    )?;
    super::common::finish_verdict(verdict, a.verdict.as_deref())?;
    super::common::write_table("--out", a.out.as_deref(), &table)?;
    if let Some(p) = &a.plot {
        hydrorotor::plot::write_svg(
            p,
            &format!("Unbalance response: {}", a.model.display()),
            &hydrorotor::plot::unbalance_panels(&r, &name),
            1,
        )?;
    }
    Ok(())
}

fn export(a: ExportArgs) -> Result<()> {
    if let Some(p) = &a.out {
        super::common::out_format("--out", p, &[super::common::OutFormat::Toml])?;
    }
    let (sp, notes) = load_rotor_sparse_noted(&a.model)?;
    super::common::print_rotor_notes(&a.model, &notes, &sp.speed_terms, &[]);
    let body = match a.form {
        ExportForm::Entries => hydrorotor::rotor::to_matrix_entries_toml(&sp)?,
        ExportForm::Rows => to_matrix_toml(&sp.to_dense()?)?,
    };
    let header = format!(
        "# {} in matrix form ({} coordinates, {} stored entries; written by hydrorotor {})\n",
        a.model.display(),
        sp.n_dof(),
        sp.nnz(),
        env!("CARGO_PKG_VERSION")
    );
    write_or_stdout(a.out.as_deref(), &(header + &body))
}

fn reduce(a: ReduceArgs) -> Result<()> {
    if let Some(p) = &a.out {
        super::common::out_format("--out", p, &[super::common::OutFormat::Toml])?;
    }
    check_speed("--ref-speed-hz", a.ref_speed_hz)?;
    let model = load_rotor_noting(&a.model, &[a.ref_speed_hz])?;
    let w = hydrorotor::units::Hz(a.ref_speed_hz);
    let red = if a.static_correction {
        ritz_reduce_static_corrected(&model, a.modes, w)?
    } else {
        ritz_reduce(&model, a.modes, w)?
    };
    let freqs: Vec<String> = red.freqs_hz.iter().map(|f| format!("{f:.4}")).collect();
    let header = format!(
        "# Ritz reduction of {} ({} coordinates) to {} undamped modes at {} Hz{}\n# kept mode frequencies (Hz): {}\n",
        a.model.display(),
        model.n_dof(),
        a.modes,
        a.ref_speed_hz,
        if a.static_correction {
            format!(
                " + {} static shape(s) of the actuator forces (Rayleigh–Ritz on the augmented basis)",
                red.model.n_dof() - a.modes
            )
        } else {
            String::new()
        },
        freqs.join(", ")
    );
    write_or_stdout(a.out.as_deref(), &(header + &to_matrix_toml(&red.model)?))
}
