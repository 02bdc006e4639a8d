//! `hydrorotor system …`: the rotor with the active chamber system (eq. 23–30): eigenvalues,
//! unbalance response, controller design and export, stability over speed, run-up.

use super::common::{load_actuator, progress, write_or_stdout};
use clap::{Args, Subcommand};
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::io::CsvTable;
use hydrorotor::rotor::RotorModel;
use hydrorotor::system::control::{
    design_output_feedback, discrete_controller, DesignWeights, GainStructure, StaticGain,
};
use hydrorotor::system::controller::Controller;
use hydrorotor::system::coupled::{node_outputs, OutputRow};
use hydrorotor::system::example::{default_rotor_full, default_rotor_two_mode, ExampleRotor};
use hydrorotor::system::response::{eigenvalues, unbalance_response_with};
use hydrorotor::system::runup::{run_up_streaming_with, RunUpSpec};
use hydrorotor::{Error, Result};
use std::path::PathBuf;

#[derive(Debug, Subcommand)]
pub enum SystemCmd {
    /// Eigenvalues of the coupled system at one speed (open loop, or closed with --gain).
    Modal(ModalArgs),
    /// Steady unbalance response vs rotor speed at a coordinate or a node.
    Unbalance(UnbalanceArgs),
    /// Design a static output-feedback gain at a rotor speed (LQ cost, Levine–Athans).
    Design(DesignArgs),
    /// Design an observer-based (LQG) dynamic controller at a rotor speed: LQR on the
    /// estimated state, Kalman observer from x_L, y_L, ΔP_Vx, ΔP_Vy (velocity estimated).
    DesignLqg(DesignLqgArgs),
    /// Stability margin (max Re λ) and minimum damping over a speed range.
    Stability(StabilityArgs),
    /// Time simulation of a run-up through the critical speeds.
    Runup(RunupArgs),
    /// Write a gain as a discrete-time controller (JSON or TOML by extension).
    Export(ExportArgs),
    /// Write the built-in example rotor in matrix form.
    Example(ExampleArgs),
    /// The coupled plant at one speed (inputs U_Vx, U_Vy and the generalised forces; measured
    /// outputs) as JSON for python-control, MATLAB, …; closed loop with --gain.
    #[command(alias = "state-space")]
    Ss(SsArgs),
    /// The actuator as a bearing: support stiffness k(f) and damping c(f) seen by the bearing
    /// housing, passive or under --gain (a frequency-dependent bearing table for ROSS & co.).
    Support(super::system_loop::SupportArgs),
    /// Gain, phase and disk margins of the control loop at the valve inputs (loop-at-a-time and
    /// MIMO), at one rotor speed or over a speed range.
    Margins(super::system_loop::MarginsArgs),
    /// Closed-loop robustness under actuator-parameter uncertainty: Monte Carlo over an
    /// `identify` report's Gaussian or over ranges (stability, disk margin, unbalance peaks).
    Uncertainty(Box<super::uncertainty::UncertaintyArgs>),
}

#[derive(Debug, Args)]
pub struct SsArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Rotor speed, Hz.
    #[arg(allow_negative_numbers = true, long)]
    speed_hz: f64,
    /// Controller gain file: close the loop u = −K y (the voltage inputs then add to it).
    #[arg(long)]
    gain: Option<PathBuf>,
    /// Also output node N (x<N>, y<N>, alpha<N>, beta<N>) after the six measured outputs.
    #[arg(allow_negative_numbers = true, long)]
    node: Option<usize>,
    #[command(flatten)]
    output: super::common::SsOutputArgs,
}

#[derive(Debug, Args)]
pub struct ModelArgs {
    /// Rotor file (matrix, FE or ROSS 2.x form), or `example` (built-in two-mode rotor of Fig. 9) or
    /// `example-full` (its 10-coordinate model).
    #[arg(long, default_value = "example")]
    rotor: String,
    /// Actuator parameter file (TOML `[actuator]`); default: Fig. 6 data.
    #[arg(long)]
    actuator: Option<PathBuf>,
    /// Craig–Bampton reduction of a large rotor file (the actuator node's x, y kept physical):
    /// `auto` reduces a rotor of more than 400 coordinates (`system unbalance` instead solves
    /// the full model exactly, one sparse LU per speed), `off` keeps the full dense model
    /// (refused when it does not fit in memory), `N` keeps N fixed-interface modes.
    #[arg(long, default_value = "auto", value_parser = parse_reduce)]
    pub(super) reduce: ReduceArg,
}

/// `--reduce`: when the coupled system reduces the rotor by Craig–Bampton.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReduceArg {
    /// Above [`REDUCE_ABOVE_DOF`] coordinates.
    Auto,
    /// Never.
    Off,
    /// Always, with this many fixed-interface modes.
    Modes(usize),
}

fn parse_reduce(s: &str) -> std::result::Result<ReduceArg, String> {
    match s.trim() {
        "auto" => Ok(ReduceArg::Auto),
        "off" | "never" => Ok(ReduceArg::Off),
        n => match n.parse::<usize>() {
            Ok(k) if k > 0 => Ok(ReduceArg::Modes(k)),
            _ => Err(format!("`{s}`: expected auto, off or a number of modes ≥ 1")),
        },
    }
}

/// Rotors with more coordinates than this are reduced (or, for `system unbalance`, solved
/// sparse) under `--reduce auto`. Measured on the uniform rotor (docs/rotor.md, README "Large
/// models"): at 404 coordinates the dense coupled eigen-decomposition (814 states) takes
/// about 1 s and the dense coupled unbalance response about 0.1 s per speed, and both grow
/// as f³; the reduction itself costs a fraction of a second.
pub const REDUCE_ABOVE_DOF: usize = 400;

/// The rotor as loaded: a built-in example or a file, held sparse until the path is chosen.
pub(super) enum FullRotor {
    Example(ExampleRotor),
    File(hydrorotor::rotor::SparseRotor),
}

/// A Craig–Bampton reduction in use, with its accuracy statement.
pub(super) struct Reduced {
    pub cb: hydrorotor::rotor::craig_bampton::CraigBampton,
    pub check: hydrorotor::rotor::craig_bampton::ModeCheck,
    /// Coordinates of the full model.
    pub full_dof: usize,
}

impl Reduced {
    /// The one-line statement printed with every result of a reduced model.
    pub fn line(&self) -> String {
        let c = &self.check;
        format!(
            "rotor reduced by Craig–Bampton to {} coordinates (from {}: the actuator node's x, y and {} fixed-interface modes up to {:.1} Hz); lowest modes within {} % of the full model up to {:.1} Hz ({} modes compared at {} Hz on the actuator's c_L; worst at {:.2} Hz); --reduce off for the full model",
            self.cb.model.n_dof(),
            self.full_dof,
            self.cb.n_modes(),
            self.cb.fixed_interface_hz.last().copied().unwrap_or(0.0),
            {
                let pct = 100.0 * c.worst_rel_error;
                if pct >= 1e-3 {
                    format!("{pct:.3}")
                } else {
                    format!("{pct:.1e}")
                }
            },
            c.band_hz,
            c.full_hz.len(),
            c.speed_hz,
            c.worst_at_hz,
        )
    }
}

/// The coupled system's rotor: the model the dense methods run on, its reduction if any.
pub(super) struct SysModel {
    pub ex: ExampleRotor,
    pub act: ActuatorParams,
    pub reduced: Option<Reduced>,
}

impl SysModel {
    /// The outputs of a node: through the reduction basis for a reduced rotor.
    pub fn node_outputs(&self, node: usize) -> Result<Vec<OutputRow>> {
        match &self.reduced {
            None => node_outputs(&self.ex.rotor, &self.ex.runner, node),
            Some(r) => ["x", "y", "alpha", "beta"]
                .iter()
                .map(|c| {
                    let name = format!("{c}{node}");
                    r.cb.row_of(&name)
                        .map(|row| OutputRow {
                            name: name.clone(),
                            row,
                        })
                        .ok_or_else(|| {
                            Error::invalid(
                                "node",
                                format!("node {node}: the rotor has no coordinate `{name}`"),
                            )
                        })
                })
                .collect(),
        }
    }

    /// Print the reduction statement: on stdout when the result goes to a file (`to_file`), and
    /// on stderr with the notes otherwise (stdout then holds the table).
    pub fn state_reduction(&self, to_file: bool) {
        if let Some(r) = &self.reduced {
            if to_file {
                println!("{}", r.line());
            } else {
                super::common::defer_note(r.line());
            }
        }
    }
}

/// Load `--rotor`: the examples, or a file held sparse (its notes to stderr).
pub(super) fn load_full(m: &ModelArgs) -> Result<FullRotor> {
    Ok(match m.rotor.as_str() {
        "example" => FullRotor::Example(default_rotor_two_mode()?),
        "example-full" => FullRotor::Example(default_rotor_full()),
        path => {
            let p = std::path::Path::new(path);
            let (sp, notes) = hydrorotor::rotor::load_rotor_sparse_noted(p)?;
            super::common::print_rotor_notes(p, &notes, &sp.speed_terms, &[]);
            FullRotor::File(sp)
        }
    })
}

/// Whether `--reduce` reduces a rotor of `f` coordinates.
pub(super) fn reduces(m: &ModelArgs, f: usize) -> bool {
    match m.reduce {
        ReduceArg::Auto => f > REDUCE_ABOVE_DOF,
        ReduceArg::Off => false,
        ReduceArg::Modes(_) => true,
    }
}

/// The band of the reduction's accuracy statement for analyses up to `top_hz`: twice that,
/// at least 200 Hz; the fixed-interface modes kept cover four times the band.
pub fn reduction_band_hz(top_hz: f64) -> f64 {
    (2.0 * top_hz).max(200.0)
}

/// The coupled system's rotor for dense methods at speeds up to `top_hz`: the full model, or
/// its Craig–Bampton reduction (`--reduce`) with the accuracy check at `top_hz`. The full dense
/// coupled system is refused before allocation when its memory estimate exceeds the machine.
pub(super) fn prepare(full: FullRotor, m: &ModelArgs, act: ActuatorParams, top_hz: f64) -> Result<SysModel> {
    use hydrorotor::rotor::craig_bampton::{craig_bampton_sparse, mode_check, CbModes, MAX_COVER_MODES};
    use hydrorotor::rotor::size;
    let sp = match full {
        FullRotor::Example(ex) => {
            if let ReduceArg::Modes(_) = m.reduce {
                return Err(Error::invalid(
                    "--reduce",
                    "the built-in example rotors are reduced already (example) or small (example-full): use --reduce auto",
                ));
            }
            return Ok(SysModel {
                ex,
                act,
                reduced: None,
            });
        }
        FullRotor::File(sp) => sp,
    };
    let f = sp.n_dof();
    if !reduces(m, f) {
        // the dense coupled system: 2f + 6 states, its eigen-decomposition and LU copies
        let bytes = size::dense_model_bytes(f)
            + size::estimate_bytes(
                f + 3,
                0,
                size::SolverPath::Dense,
                size::Analysis::Modal { n_modes: 0 },
            );
        size::check(
            &format!(
                "coupled system with the full rotor ({f} coordinates, {} states; --reduce auto or --reduce N reduces it)",
                2 * f + 6
            ),
            bytes,
        )?;
        return Ok(SysModel {
            ex: ExampleRotor {
                rotor: sp.to_dense()?,
                runner: Vec::new(),
            },
            act,
            reduced: None,
        });
    }
    let band = reduction_band_hz(top_hz);
    let modes = match m.reduce {
        ReduceArg::Modes(n) => CbModes::Count(n),
        _ => CbModes::Cover {
            freq_hz: 4.0 * band,
            max: MAX_COVER_MODES,
        },
    };
    let cb = craig_bampton_sparse(&sp, modes)?;
    let check = mode_check(&sp, &cb, act.c_l_n_per_m, top_hz.max(0.0), band)?;
    Ok(SysModel {
        ex: ExampleRotor {
            rotor: cb.model.clone(),
            runner: Vec::new(),
        },
        act,
        reduced: Some(Reduced {
            cb,
            check,
            full_dof: f,
        }),
    })
}

/// [`load_full`] then [`prepare`] for analyses up to `top_hz`.
pub(super) fn load_model_at(m: &ModelArgs, top_hz: f64) -> Result<SysModel> {
    let act = load_actuator(m.actuator.as_ref())?;
    prepare(load_full(m)?, m, act, top_hz)
}

#[derive(Debug, Args)]
pub struct ModalArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Rotor speed, Hz.
    #[arg(allow_negative_numbers = true, long)]
    speed_hz: f64,
    /// Controller file: a static gain (TOML `gain = [[6], [6]]`), a gain schedule (TOML, one
    /// `[[point]]` with `speed_hz` and `gain` per design speed, interpolated linearly) or a
    /// dynamic controller (continuous state-space JSON, e.g. from `system design-lqg`);
    /// recognised by content. Open loop when absent.
    #[arg(long, visible_alias = "controller")]
    gain: Option<PathBuf>,
    /// Output table (`re_per_s,im_rad_s,freq_hz,damping_ratio`), `.csv` or `.json` by
    /// extension; CSV on stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct UnbalanceArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Controller file: a static gain (TOML `gain = [[6], [6]]`), a gain schedule (TOML, one
    /// `[[point]]` with `speed_hz` and `gain` per design speed, interpolated linearly) or a
    /// dynamic controller (continuous state-space JSON, e.g. from `system design-lqg`);
    /// recognised by content. Open loop when absent.
    #[arg(long, visible_alias = "controller")]
    gain: Option<PathBuf>,
    /// Speeds, Hz: a range `A:B` with --speed-points N (N equally spaced speeds from A to B),
    /// or a list `a,b,c`.
    #[arg(allow_hyphen_values = true, long)]
    speeds_hz: String,
    /// Number of equally spaced speeds of an `A:B` --speeds-hz range.
    #[arg(allow_negative_numbers = true, long)]
    speed_points: Option<usize>,
    /// Generalised coordinate: its name as the rotor file's `dof_names` give it (`x2`,
    /// `beta3`) or its 0-based index.
    #[arg(allow_hyphen_values = true, long, conflicts_with = "node")]
    coordinate: Option<String>,
    /// Node number (coordinates x<N>, y<N>, alpha<N>, beta<N>); the example's runner is 2.
    #[arg(allow_negative_numbers = true, long)]
    node: Option<usize>,
    /// Membrane design file (`hydrorotor membrane --design`): adds the columns
    /// `membrane_sf_x, membrane_sf_y`, the smallest membrane safety factor over a revolution.
    #[arg(long)]
    membrane: Option<PathBuf>,
    /// Output table, `.csv` or `.json` by extension; CSV on stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Operating speed range `MIN:MAX` (or one speed), Hz: check every resonance peak of the
    /// response (orbit major semi-axis with --node, |amplitude| with --coordinate) against
    /// API 617's required separation margin.
    #[arg(long, allow_hyphen_values = true)]
    operating_hz: Option<String>,
    /// JSON file with the API 617 verdict (with --operating-hz).
    #[arg(long)]
    verdict: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct DesignArgs {
    #[command(flatten)]
    pub(super) model: ModelArgs,
    /// Design speed, Hz (the single-speed LQ design).
    #[arg(allow_negative_numbers = true, long, default_value_t = 100.0)]
    speed_hz: f64,
    /// Design one gain over these speeds, Hz: a range `A:B` (with --speed-points) or a list
    /// `a,b,c` (range design: worst unbalance peak of the runner, tilt and bearing relative to
    /// the open loop, with a disk-margin floor and a voltage limit at every speed) instead of
    /// the LQ design at --speed-hz.
    #[arg(allow_hyphen_values = true, long, conflicts_with_all = ["speed_hz", "weights"])]
    pub(super) speeds_hz: Option<String>,
    /// Number of equally spaced speeds of an `A:B` --speeds-hz range.
    #[arg(allow_negative_numbers = true, long, default_value_t = 100)]
    pub(super) speed_points: usize,
    /// Range design: MIMO disk-margin floor at every margin speed.
    #[arg(allow_negative_numbers = true, long, default_value_t = 0.5)]
    pub(super) disk_margin_min: f64,
    /// Range design: limit on the steady unbalance valve voltage |U_V|, V.
    #[arg(allow_negative_numbers = true, long, default_value_t = 1.0)]
    pub(super) voltage_limit_v: f64,
    /// Range design: number of the design speeds (spread evenly) at which the disk margin is
    /// constrained during the design.
    #[arg(allow_negative_numbers = true, long, default_value_t = 12)]
    pub(super) margin_speeds: usize,
    /// Range design: also design the full-state static gain under the same constraints (from
    /// the output-feedback result) — what measuring every state would add.
    #[arg(long)]
    pub(super) full_state_reference: bool,
    /// Range design of a dynamic controller with this many states (1–16): started from the
    /// static range design (which it then cannot do worse than on the design objective) and
    /// optimised under the same constraints; written as a state-space controller file (`.json`)
    /// that every `--gain`/`--controller` takes. 0: the static gain.
    #[arg(
        allow_negative_numbers = true,
        long,
        default_value_t = 0,
        requires = "speeds_hz",
        conflicts_with = "schedule_points_hz"
    )]
    pub(super) controller_states: usize,
    /// What the dynamic controller must improve on the static gain: `every-pair` (each output
    /// pair's peak ratio, measured against the static design's — kept only if every one is
    /// lower) or `worst` (the worst ratio alone, as the static design; another pair may get
    /// worse).
    /// Also the goal of a jointly designed schedule (`--schedule-design joint`). Default
    /// `every-pair`.
    #[arg(long, visible_alias = "goal", value_enum)]
    pub(super) dynamic_goal: Option<DynamicGoalArg>,
    /// How a schedule is designed: `joint` (all points' gains at once over all the speeds,
    /// each speed seeing the interpolated gain, started from the constant range design at
    /// every point and kept only if it beats it — never worse than one constant gain) or
    /// `windows` (each point on the speeds nearest to it, one after the other; the blend is
    /// not optimised).
    #[arg(long, value_enum, default_value_t = ScheduleDesignArg::Joint, requires = "schedule_points_hz")]
    pub(super) schedule_design: ScheduleDesignArg,
    /// Range design of a gain schedule: one gain per point (Hz, comma-separated, increasing),
    /// each designed over the --speeds-hz speeds nearest to it, interpolated linearly between
    /// the points; written as a schedule file (`[[point]]` tables) that every `--gain` takes.
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        requires = "speeds_hz"
    )]
    pub(super) schedule_points_hz: Vec<f64>,
    /// Range design: node whose (x, y) and (α, β) orbits enter the objective besides the
    /// bearing; the example's runner (node 2) by default.
    #[arg(allow_negative_numbers = true, long)]
    pub(super) node: Option<usize>,
    /// Weights file (`[design]` table: displacement_ref_m, voltage_ref_v, equipartition_weight,
    /// structure, max_iterations); defaults when absent.
    #[arg(long)]
    weights: Option<PathBuf>,
    /// Override the gain structure.
    #[arg(long)]
    pub(super) structure: Option<GainStructure>,
    /// Starting gain file (needed when the open loop is unstable at the design speed).
    #[arg(long)]
    pub(super) start: Option<PathBuf>,
    /// Check stability over these speeds after the design (warns where unstable), Hz: a range
    /// `A:B` (with --check-speed-points) or a list `a,b,c`; the range design also verifies the
    /// disk margin at each of these speeds.
    #[arg(allow_hyphen_values = true, long, default_value = "1:250")]
    pub(super) check_speeds_hz: String,
    /// Number of equally spaced speeds of an `A:B` --check-speeds-hz range.
    #[arg(allow_negative_numbers = true, long, default_value_t = 250)]
    pub(super) check_speed_points: usize,
    /// Gain file to write (`.toml`; a dynamic controller of --controller-states: `.json`); on
    /// stdout when absent.
    #[arg(long)]
    pub(super) out: Option<PathBuf>,
    /// JSON file with the design verdict (checks with their numbers, hints).
    #[arg(long)]
    pub(super) verdict: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct DesignLqgArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Design speed, Hz.
    #[arg(allow_negative_numbers = true, long, default_value_t = 100.0)]
    speed_hz: f64,
    /// Sensor noise of the observer relative to each measured signal's scale (smaller: faster
    /// observer).
    #[arg(allow_negative_numbers = true, long, default_value_t = hydrorotor::system::dynamic::DEFAULT_NOISE_RATIO)]
    noise_ratio: f64,
    /// Check closed-loop stability over these speeds after the design, Hz: a range `A:B` (with
    /// --check-speed-points) or a list `a,b,c`.
    #[arg(allow_hyphen_values = true, long, default_value = "1:250")]
    check_speeds_hz: String,
    /// Number of equally spaced speeds of an `A:B` --check-speeds-hz range.
    #[arg(allow_negative_numbers = true, long, default_value_t = 250)]
    check_speed_points: usize,
    /// Controller file to write (continuous state-space `.json`); on stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct StabilityArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Controller file: a static gain (TOML `gain = [[6], [6]]`), a gain schedule (TOML, one
    /// `[[point]]` with `speed_hz` and `gain` per design speed, interpolated linearly) or a
    /// dynamic controller (continuous state-space JSON, e.g. from `system design-lqg`);
    /// recognised by content. Open loop when absent.
    #[arg(long, visible_alias = "controller")]
    gain: Option<PathBuf>,
    /// Speeds, Hz: a range `A:B` with --speed-points N (N equally spaced speeds from A to B),
    /// or a list `a,b,c`.
    #[arg(allow_hyphen_values = true, long)]
    speeds_hz: String,
    /// Number of equally spaced speeds of an `A:B` --speeds-hz range.
    #[arg(allow_negative_numbers = true, long)]
    speed_points: Option<usize>,
    /// Output table (`speed_hz,max_re_per_s,min_damping_ratio`), `.csv` or `.json` by
    /// extension; CSV on stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Every eigenvalue per speed (`speed_hz, freq_hz, damping_ratio, re_per_s`, Im λ ≥ 0):
    /// the closed loop with --gain, else the open loop.
    #[arg(long)]
    modes_out: Option<PathBuf>,
    /// SVG: damped frequencies and damping ratios against speed, open loop and (with --gain)
    /// closed loop, with the 1× line.
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
    /// Highest damped frequency drawn by --plot, Hz (the valve and chamber poles lie far above
    /// the rotor's).
    #[arg(long, allow_negative_numbers = true, default_value_t = 500.0)]
    plot_fmax_hz: f64,
}

#[derive(Debug, Args)]
pub struct RunupArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Controller file: a static gain (TOML `gain = [[6], [6]]`), a gain schedule (TOML, one
    /// `[[point]]` with `speed_hz` and `gain` per design speed, interpolated linearly) or a
    /// dynamic controller (continuous state-space JSON, e.g. from `system design-lqg`);
    /// recognised by content. Open loop when absent.
    #[arg(long, visible_alias = "controller")]
    gain: Option<PathBuf>,
    /// Start speed, Hz.
    #[arg(allow_negative_numbers = true, long, default_value_t = 0.0)]
    from_hz: f64,
    /// End speed, Hz.
    #[arg(allow_negative_numbers = true, long)]
    to_hz: f64,
    /// Duration, s.
    #[arg(allow_negative_numbers = true, long)]
    duration_s: f64,
    /// Valve voltage limit ±V (saturation); unlimited when absent.
    #[arg(allow_negative_numbers = true, long)]
    voltage_limit_v: Option<f64>,
    /// Samples per revolution at the highest speed.
    #[arg(allow_negative_numbers = true, long, default_value_t = 16)]
    samples_per_rev: usize,
    /// Node whose x, y, α, β are recorded (the example's runner is 2).
    #[arg(allow_negative_numbers = true, long)]
    node: Option<usize>,
    /// Actuator model: `nonlinear` (valve √ law, U_N clip, chamber pressure bounds; the
    /// `[nonlinear]` table of --actuator or the assumed defaults) or `linear` (eq. 13).
    #[arg(long, default_value = "nonlinear", value_parser = ["nonlinear", "linear"])]
    actuator_model: String,
    /// Output table (`t_s, speed_hz`, the measured outputs, the node's x/y/alpha/beta,
    /// `u_vx_v, u_vy_v`), `.csv` or `.json` by extension; CSV on stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// SVG plot against time: speed, bearing displacement x_L, y_L, the node's x, y (with --node)
    /// and the valve voltages.
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Controller file: a static gain (TOML), a gain schedule (TOML with `[[point]]` tables,
    /// `system design --schedule-points-hz` writes one) or a dynamic controller (continuous
    /// state-space JSON, inputs the six measured signals, outputs u_vx_v, u_vy_v;
    /// `system design-lqg` and `system design --controller-states` write one).
    #[arg(long, visible_alias = "controller")]
    gain: PathBuf,
    /// Also write C99 code `<NAME>.h` and `<NAME>.c` (functions `<NAME>_init`, `<NAME>_step`)
    /// beside --out. For a schedule, `<NAME>_step` takes the rotor speed in Hz and interpolates
    /// the gain linearly between the points (clamped at the ends), as every analysis does.
    #[arg(long)]
    c_prefix: Option<String>,
    /// Sample rate of the real-time target, Hz (the zero-order-hold discretisation of a dynamic
    /// controller; a static gain or a schedule has no state and is the same at every rate).
    #[arg(allow_negative_numbers = true, long)]
    sample_rate_hz: f64,
    /// Output file, `.json` or `.toml`: the discrete state space (static, dynamic) or the
    /// schedule's points (schedule).
    #[arg(long)]
    out: PathBuf,
}

#[derive(Debug, Args)]
pub struct ExampleArgs {
    /// The 10-coordinate model instead of the two-mode reduction.
    #[arg(long)]
    full: bool,
    /// Output file (matrix-form TOML); stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(cmd: SystemCmd) -> anyhow::Result<()> {
    match cmd {
        SystemCmd::Modal(a) => modal(a),
        SystemCmd::Unbalance(a) => unbalance(a),
        SystemCmd::Design(a) => design(a),
        SystemCmd::DesignLqg(a) => design_lqg_cmd(a),
        SystemCmd::Stability(a) => stability(a),
        SystemCmd::Runup(a) => runup(a),
        SystemCmd::Export(a) => export(a),
        SystemCmd::Example(a) => example(a),
        SystemCmd::Ss(a) => ss(a),
        SystemCmd::Support(a) => super::system_loop::support(a),
        SystemCmd::Margins(a) => super::system_loop::margins(a),
        SystemCmd::Uncertainty(a) => super::uncertainty::run(*a),
    }
}

fn ss(a: SsArgs) -> anyhow::Result<()> {
    let gain = load_gain(a.gain.as_ref())?;
    hydrorotor::error::require_non_negative("--speed-hz", a.speed_hz)?;
    a.output.check()?;
    let sm = load_model_at(&a.model, a.speed_hz)?;
    sm.state_reduction(false);
    let extra = match a.node {
        Some(n) => sm.node_outputs(n)?,
        None => Vec::new(),
    };
    let (ex, act) = (&sm.ex, &sm.act);
    let cs =
        hydrorotor::system::CoupledSystem::new(&ex.rotor, act, hydrorotor::units::Hz(a.speed_hz), &extra)?;
    let sys = cs.plant_with_forces(gain.as_ref().map(|g| &g.gain))?;
    let desc = format!(
        "hydrorotor {} coupled rotor + active chamber system (eq. 25–30), rotor {}, actuator {}, {} Hz, {}",
        env!("CARGO_PKG_VERSION"),
        a.model.rotor,
        a.model
            .actuator
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "Fig. 6 data".into()),
        a.speed_hz,
        match &a.gain {
            Some(g) => format!("closed loop u = −K y + u_ext with K from {}", g.display()),
            None => "open loop".into(),
        }
    );
    a.output.write(&sys, &desc)?;
    Ok(())
}

/// The rotor and its known physical output rows (the example's runner); a large rotor file
/// reduced as [`load_model_at`] at speed 0, the statement with the notes on stderr.
pub(super) fn load_model(m: &ModelArgs) -> Result<(ExampleRotor, ActuatorParams)> {
    let sm = load_model_at(m, 0.0)?;
    sm.state_reduction(false);
    Ok((sm.ex, sm.act))
}

/// The outputs `x<N>, y<N>, alpha<N>, beta<N>` of a node of a sparse (FE) rotor, as rows over
/// its coordinates.
fn sparse_node_outputs(sp: &hydrorotor::rotor::SparseRotor, node: usize) -> Result<Vec<OutputRow>> {
    let f = sp.n_dof();
    ["x", "y", "alpha", "beta"]
        .iter()
        .map(|c| {
            let name = format!("{c}{node}");
            let i = sp.dof_index(&name).ok_or_else(|| {
                Error::invalid(
                    "node",
                    format!("node {node}: the rotor has no coordinate `{name}`; give the coordinate by index instead"),
                )
            })?;
            Ok(OutputRow {
                name,
                row: (0..f).map(|j| if j == i { 1.0 } else { 0.0 }).collect(),
            })
        })
        .collect()
}

/// The index of `--coordinate`: a name of the rotor's `dof_names` (`x2`, `beta3`) or a 0-based
/// index below the number of coordinates.
fn coordinate_index(dof_names: &[String], spec: &str) -> Result<usize> {
    let f = dof_names.len();
    if let Some(i) = dof_names.iter().position(|n| n == spec.trim()) {
        return Ok(i);
    }
    match spec.trim().parse::<usize>() {
        Ok(i) if i < f => Ok(i),
        Ok(i) => Err(Error::invalid(
            "--coordinate",
            format!("{i}: index must be below the number of coordinates {f}"),
        )),
        Err(_) => {
            let names: Vec<&str> = dof_names.iter().map(String::as_str).take(12).collect();
            Err(Error::invalid(
                "--coordinate",
                format!(
                    "`{spec}` is neither a coordinate of the rotor ({}{}) nor an index 0…{}",
                    names.join(", "),
                    if f > names.len() { ", …" } else { "" },
                    f.saturating_sub(1)
                ),
            ))
        }
    }
}

pub(super) fn load_gain(p: Option<&PathBuf>) -> Result<Option<StaticGain>> {
    p.map(|p| StaticGain::load(p)).transpose()
}

/// Any controller file (static gain, schedule, dynamic; [`Controller::load`]).
pub(super) fn load_controller(p: Option<&PathBuf>) -> Result<Option<Controller>> {
    p.map(|p| Controller::load(p)).transpose()
}

fn modal(a: ModalArgs) -> anyhow::Result<()> {
    super::common::check_table_out("--out", a.out.as_deref())?;
    let ctl = load_controller(a.gain.as_ref())?;
    let sm = load_model_at(&a.model, a.speed_hz)?;
    let ev = hydrorotor::system::response::eigenvalues_with(&sm.ex.rotor, &sm.act, ctl.as_ref(), a.speed_hz)?;
    sm.state_reduction(a.out.is_some());
    let mut t = CsvTable::new(&["re_per_s", "im_rad_s", "freq_hz", "damping_ratio"]);
    for l in ev {
        let z = if l.norm() > 0.0 { -l.re / l.norm() } else { 1.0 };
        t.push(vec![l.re, l.im, l.im.abs() / (2.0 * std::f64::consts::PI), z]);
    }
    super::common::write_table("--out", a.out.as_deref(), &t)?;
    Ok(())
}

/// How `system unbalance` solves: dense on the (possibly reduced) model, or exactly on the
/// full sparse model.
enum UnbalancePath {
    Dense(Box<SysModel>),
    Sparse(Box<(hydrorotor::rotor::SparseRotor, ActuatorParams)>),
}

impl UnbalancePath {
    fn names(&self) -> &[String] {
        match self {
            UnbalancePath::Dense(sm) => &sm.ex.rotor.dof_names,
            UnbalancePath::Sparse(b) => &b.0.dof_names,
        }
    }

    /// The response at `speeds` with `extra` outputs; `coordinate` kept (the sparse path keeps
    /// only it, as index 0).
    fn solve(
        &self,
        ctl: Option<&Controller>,
        extra: &[OutputRow],
        coordinate: Option<usize>,
        speeds: &[f64],
        pb: &dyn hydrorotor::progress::Progress,
    ) -> Result<hydrorotor::system::response::UnbalanceResponse> {
        match self {
            UnbalancePath::Dense(sm) => {
                unbalance_response_with(&sm.ex.rotor, &sm.act, ctl, extra, speeds, pb)
            }
            UnbalancePath::Sparse(b) => hydrorotor::system::sparse_response::unbalance_response_sparse(
                &b.0,
                &b.1,
                ctl,
                extra,
                &coordinate.into_iter().collect::<Vec<_>>(),
                speeds,
                pb,
            ),
        }
    }

    /// The column of the kept coordinate in [`UnbalancePath::solve`]'s response.
    fn coordinate_column(&self, coordinate: usize) -> usize {
        match self {
            UnbalancePath::Dense(_) => coordinate,
            UnbalancePath::Sparse(..) => 0,
        }
    }
}

fn unbalance(a: UnbalanceArgs) -> anyhow::Result<()> {
    let ctl = load_controller(a.gain.as_ref())?;
    let speeds = super::common::parse_speeds("--speeds-hz", &a.speeds_hz, a.speed_points, "--speed-points")?;
    super::common::check_table_out("--out", a.out.as_deref())?;
    super::common::check_verdict_out(a.verdict.as_deref())?;
    let range = super::common::operating_range("--operating-hz", a.operating_hz.as_deref())?;
    let act = load_actuator(a.model.actuator.as_ref())?;
    let path = match load_full(&a.model)? {
        FullRotor::File(sp) if a.model.reduce == ReduceArg::Auto && sp.n_dof() > REDUCE_ABOVE_DOF => {
            let line = format!(
                "path: sparse exact ({} coordinates, not reduced; the actuator as its frequency-dependent support at the bearing, one {} per speed)",
                sp.n_dof(),
                match sp.band() {
                    Some((kl, ku)) => format!("banded LU with {kl} + {ku} diagonals"),
                    None => "general sparse LU".to_string(),
                }
            );
            if a.out.is_some() {
                println!("{line}");
            } else {
                super::common::defer_note(line);
            }
            UnbalancePath::Sparse(Box::new((sp, act)))
        }
        full => {
            let sm = prepare(full, &a.model, act, top_speed(&speeds))?;
            sm.state_reduction(a.out.is_some());
            UnbalancePath::Dense(Box::new(sm))
        }
    };
    let coordinate = match &a.coordinate {
        Some(c) => Some(coordinate_index(path.names(), c)?),
        None => None,
    };
    let (extra, node_mode): (Vec<OutputRow>, bool) = match (coordinate, a.node) {
        (Some(_), None) => (vec![], false),
        (None, Some(n)) => (
            match &path {
                UnbalancePath::Dense(sm) => sm.node_outputs(n)?,
                UnbalancePath::Sparse(b) => sparse_node_outputs(&b.0, n)?,
            },
            true,
        ),
        _ => return Err(Error::invalid("unbalance", "give --coordinate I or --node N").into()),
    };
    let pb = progress(speeds.len() as u64, "unbalance response");
    let r = path.solve(ctl.as_ref(), &extra, coordinate, &speeds, &pb)?;
    pb.finish_and_clear();
    let mut table = if node_mode {
        r.node_table()
    } else {
        r.coordinate_table(path.coordinate_column(coordinate.unwrap_or(0)))
    }
    .ok_or_else(|| Error::invalid("unbalance", "the response lacks the requested outputs"))?;
    if let Some(path) = &a.membrane {
        let design = hydrorotor::actuator::membrane::design::MembraneDesign::load(path)?;
        let derived = design.derive()?;
        let checker = hydrorotor::actuator::membrane::check::StressChecker::new(&design, &derived)?;
        let sf = hydrorotor::system::response::membrane_safety_factors(&r, &checker, 72);
        table
            .header
            .extend(["membrane_sf_x".to_string(), "membrane_sf_y".to_string()]);
        for (row, s) in table.rows.iter_mut().zip(&sf) {
            row.extend(s);
        }
        let (k, worst) = sf
            .iter()
            .enumerate()
            .map(|(k, s)| (k, s[0].min(s[1])))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        eprintln!(
            "membrane: smallest safety factor {worst:.3} at {:.2} Hz{}",
            speeds[k],
            if worst < 1.0 {
                " — PERMITTED STRESS/STRAIN EXCEEDED"
            } else {
                ""
            }
        );
    }
    {
        // Column 5 is major_m in node mode, column 1 the amplitude of one coordinate.
        let (col, curve) = if node_mode {
            (5, format!("the node {} orbit", a.node.unwrap_or(0)))
        } else {
            (
                1,
                format!("coordinate {}", a.coordinate.as_deref().unwrap_or("0")),
            )
        };
        let amp: Vec<f64> = table.rows.iter().map(|r| r[col]).collect();
        let ci = path.coordinate_column(coordinate.unwrap_or(0));
        let exact = |s: f64| -> hydrorotor::Result<f64> {
            let r = path.solve(
                ctl.as_ref(),
                &extra,
                coordinate,
                &[s],
                &hydrorotor::progress::NoProgress,
            )?;
            // The same column of the same table as the sweep, at one speed.
            if node_mode {
                r.node_table()
            } else {
                r.coordinate_table(ci)
            }
            .map(|t| t.rows[0][col])
            .ok_or_else(|| Error::invalid("unbalance", "the response lacks the requested outputs"))
        };
        let verdict =
            super::common::report_sweep(&speeds, &amp, &exact, range, &curve, node_mode, a.out.is_none())?;
        super::common::finish_verdict(verdict, a.verdict.as_deref())?;
    }
    super::common::write_table("--out", a.out.as_deref(), &table)?;
    Ok(())
}

fn design(a: DesignArgs) -> anyhow::Result<()> {
    if let Some(p) = &a.out {
        // A dynamic range controller is a state-space file; system_range checks its format.
        if a.controller_states == 0 {
            super::common::out_format("--out", p, &[super::common::OutFormat::Toml])?;
        }
    }
    super::common::check_verdict_out(a.verdict.as_deref())?;
    // Every flag is checked before the (long) design; the gain is written only when all succeeded.
    let check_speeds = super::common::parse_speeds(
        "--check-speeds-hz",
        &a.check_speeds_hz,
        a.check_speeds_hz.contains(':').then_some(a.check_speed_points),
        "--check-speed-points",
    )?;
    if a.speeds_hz.is_some() {
        return super::system_range::design(&a, &check_speeds);
    }
    if !(a.speed_hz.is_finite() && a.speed_hz >= 0.0 && a.speed_hz <= hydrorotor::limits::MAX_SPEED_HZ) {
        return Err(Error::out_of_range("--speed-hz", a.speed_hz, "must be 0…1e5 Hz").into());
    }
    let sm = load_model_at(&a.model, a.speed_hz.max(top_speed(&check_speeds)))?;
    sm.state_reduction(true);
    let (ex, act) = (sm.ex, sm.act);
    let mut w = match &a.weights {
        Some(p) => DesignWeights::load(p)?,
        None => DesignWeights::default(),
    };
    if let Some(s) = a.structure {
        w.structure = s;
    }
    let start = load_gain(a.start.as_ref())?;
    let g = design_output_feedback(&ex.rotor, &act, a.speed_hz, &w, start.as_ref().map(|g| &g.gain))?;
    eprintln!(
        "designed at {} Hz: cost {:.4e} (start {:.4e}) in {} iterations",
        a.speed_hz,
        g.cost.unwrap_or(f64::NAN),
        g.initial_cost.unwrap_or(f64::NAN),
        g.iterations,
    );
    // What the gain does at the bearing, at the lightly damped open-loop modes (ζ < 0.2)
    // below the valve's natural frequency.
    let mut modes_hz: Vec<f64> = eigenvalues(&ex.rotor, &act, None, a.speed_hz)?
        .into_iter()
        .filter(|l| l.im > 0.0 && -l.re / l.norm() < 0.2)
        .map(|l| l.im / std::f64::consts::TAU)
        .filter(|f| *f < act.omega_v_rad_s / std::f64::consts::TAU)
        .collect();
    modes_hz.sort_by(f64::total_cmp);
    modes_hz.dedup_by(|b, a| (*b - *a).abs() <= 5e-3 * *a);
    super::system_loop::print_support_reading(
        &act,
        Some(&hydrorotor::system::controller::Frozen::Gain(g.gain.clone())),
        &modes_hz,
        "the open-loop modes",
    )?;
    // The classical margins of the designed loop at the design speed (details: `system margins`).
    let m = hydrorotor::system::margins::loop_margins(
        &ex.rotor,
        &act,
        &g.gain,
        a.speed_hz,
        &hydrorotor::system::margins::MarginGrid::default(),
    )?;
    let c = &m.channels[0];
    eprintln!(
        "loop margins at {} Hz (U_Vx, U_Vy closed): gain margin {}, phase margin {}, disk margin {:.3}; MIMO disk margin {:.3}",
        a.speed_hz,
        c.upper_gain_margin
            .map(|g| format!("×{:.3} ({:.2} dB) at {:.2} Hz", g.value, 20.0 * g.value.log10(), g.freq_hz))
            .unwrap_or_else(|| "unbounded".into()),
        c.phase_margin_deg
            .map(|p| format!("{:.2}° at {:.2} Hz", p.value, p.freq_hz))
            .unwrap_or_else(|| "— (no gain crossover)".into()),
        c.disk_margin.value,
        m.mimo_disk_margin.value
    );
    let speeds = check_speeds;
    let ev = hydrorotor::system::response::eigenvalue_sweep(&ex.rotor, &act, Some(&g.gain), &speeds)?;
    let sweep = hydrorotor::system::response::stability_points(&speeds, &ev);
    let least_damped = least_damped_in_band(&speeds, &ev);
    let worst = hydrorotor::system::verdict::least_stable(&sweep);
    if let Some(p) = worst {
        if p.max_re_per_s >= 0.0 {
            eprintln!(
                "warning: the closed loop is UNSTABLE at {} Hz (max Re λ = {:.4e} 1/s)",
                p.speed_hz, p.max_re_per_s
            );
        } else {
            eprintln!(
                "closed loop stable over {}–{} Hz: stability margin max Re λ = {:.4e} 1/s (at {} Hz)",
                speeds[0],
                speeds[speeds.len() - 1],
                p.max_re_per_s,
                p.speed_hz
            );
        }
    }
    use hydrorotor::system::verdict::{design_verdict, omega_k_ratios, DesignEvidence};
    let verdict = super::spell_hints(design_verdict(&DesignEvidence {
        cost: g.cost,
        initial_cost: g.initial_cost,
        iterations: g.iterations,
        margins: m,
        omega_k_ratio: omega_k_ratios(&act, &g.gain)?,
        worst,
        checked_hz: Some((speeds[0], speeds[speeds.len() - 1])),
        least_damped,
        n_dof: ex.rotor.n_dof(),
    }));
    if let Some(p) = &a.verdict {
        hydrorotor::io::write_atomic(p, serde_json::to_string_pretty(&verdict)?.as_bytes())?;
    }
    super::common::judge(&verdict)?;
    write_or_stdout(a.out.as_deref(), &g.to_toml_string()?)?;
    if let Some(p) = &a.out {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// The largest of the check speeds, Hz.
pub(super) fn top_speed(speeds_hz: &[f64]) -> f64 {
    speeds_hz.iter().copied().fold(0.0, f64::max)
}

/// The least damped closed-loop mode of an eigenvalue sweep in the damping floor's band
/// ([`hydrorotor::system::verdict::DAMPING_BAND_FACTOR`] × the top check speed).
pub(super) fn least_damped_in_band(
    speeds_hz: &[f64],
    ev: &[Vec<num_complex::Complex64>],
) -> Option<hydrorotor::system::response::LeastDamped> {
    hydrorotor::system::response::least_damped_below(
        speeds_hz,
        ev,
        hydrorotor::system::verdict::DAMPING_BAND_FACTOR * top_speed(speeds_hz),
    )
}

fn design_lqg_cmd(a: DesignLqgArgs) -> anyhow::Result<()> {
    use hydrorotor::system::dynamic::{design_lqg, eigenvalues_dynamic};
    use hydrorotor::system::verdict::damping_check;
    use hydrorotor::verdict::{Bound, Check, Verdict};
    if let Some(p) = &a.out {
        super::common::out_format("--out", p, &[super::common::OutFormat::Json])?;
    }
    let speeds = super::common::parse_speeds(
        "--check-speeds-hz",
        &a.check_speeds_hz,
        a.check_speeds_hz.contains(':').then_some(a.check_speed_points),
        "--check-speed-points",
    )?;
    if !(a.speed_hz.is_finite() && a.speed_hz >= 0.0 && a.speed_hz <= hydrorotor::limits::MAX_SPEED_HZ) {
        return Err(Error::out_of_range("--speed-hz", a.speed_hz, "must be 0…1e5 Hz").into());
    }
    let sm = load_model_at(&a.model, a.speed_hz.max(top_speed(&speeds)))?;
    sm.state_reduction(a.out.is_some());
    let (ex, act) = (sm.ex, sm.act);
    let k = design_lqg(
        &ex.rotor,
        &act,
        a.speed_hz,
        &DesignWeights::default(),
        a.noise_ratio,
    )
    .map_err(|e| anyhow::anyhow!("--noise-ratio/--speed-hz: {e}"))?;
    let text = k
        .to_file(&format!(
            "hydrorotor LQG controller designed at {} Hz, observer noise ratio {}",
            a.speed_hz, a.noise_ratio
        ))
        .to_json_string()?;
    let mut worst = (f64::NAN, f64::NEG_INFINITY);
    let mut ev = Vec::with_capacity(speeds.len());
    for &s in &speeds {
        let e = eigenvalues_dynamic(&ex.rotor, &act, &k, s)?;
        let re = e.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
        if re > worst.1 {
            worst = (s, re);
        }
        ev.push(e);
    }
    eprintln!(
        "LQG controller ({} states) at {} Hz; closed loop over {}–{} Hz: max Re λ = {:.4e} 1/s at {} Hz",
        k.n_states(),
        a.speed_hz,
        speeds[0],
        speeds[speeds.len() - 1],
        worst.1,
        worst.0,
    );
    let mut v = Verdict::new("system design-lqg");
    v.push(Check::new(
        "closed-loop max Re λ over the check speeds (1/s)",
        worst.1,
        Bound::AtMost,
        0.0,
        format!(
            "the least stable closed-loop eigenvalue over {}–{} Hz, at {} Hz; ≥ 0 means the plant with this controller is unstable there",
            speeds[0],
            speeds[speeds.len() - 1],
            worst.0
        ),
    ));
    if let Some(c) = damping_check(least_damped_in_band(&speeds, &ev), top_speed(&speeds)) {
        v.push(c);
    }
    super::common::judge(&v)?;
    write_or_stdout(a.out.as_deref(), &text)?;
    if let Some(p) = &a.out {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

fn stability(a: StabilityArgs) -> anyhow::Result<()> {
    let ctl = load_controller(a.gain.as_ref())?;
    let speeds = super::common::parse_speeds("--speeds-hz", &a.speeds_hz, a.speed_points, "--speed-points")?;
    super::common::check_table_out("--out", a.out.as_deref())?;
    let sm = load_model_at(&a.model, top_speed(&speeds))?;
    sm.state_reduction(a.out.is_some());
    let (ex, act) = (sm.ex, sm.act);
    if let Some(p) = &a.modes_out {
        super::common::check_table_out("--modes-out", Some(p))?;
    }
    hydrorotor::error::require_positive("--plot-fmax-hz", a.plot_fmax_hz)?;
    use hydrorotor::system::response::{eigenvalue_sweep_with, eigenvalue_table, stability_points};
    // One eigenvalue sweep serves the summary, --modes-out and --plot.
    let ev = eigenvalue_sweep_with(&ex.rotor, &act, ctl.as_ref(), &speeds)?;
    let sweep = stability_points(&speeds, &ev);
    if a.modes_out.is_some() || a.plot.is_some() {
        if let Some(p) = &a.modes_out {
            super::common::write_table("--modes-out", Some(p), &eigenvalue_table(&speeds, &ev))?;
        }
        if let Some(p) = &a.plot {
            let (open, closed) = if ctl.is_some() {
                (eigenvalue_sweep_with(&ex.rotor, &act, None, &speeds)?, Some(ev))
            } else {
                (ev, None)
            };
            hydrorotor::plot::write_svg(
                p,
                &format!("Coupled system eigenvalues over speed: rotor {}", a.model.rotor),
                &hydrorotor::plot::eigenvalue_panels(&speeds, &open, closed.as_deref(), a.plot_fmax_hz),
                1,
            )?;
        }
    }
    let mut t = CsvTable::new(&["speed_hz", "max_re_per_s", "min_damping_ratio"]);
    for p in &sweep {
        t.push(vec![p.speed_hz, p.max_re_per_s, p.min_damping_ratio]);
    }
    let unstable: Vec<f64> = sweep
        .iter()
        .filter(|p| p.max_re_per_s >= 0.0)
        .map(|p| p.speed_hz)
        .collect();
    if let (Some(lo), Some(hi)) = (unstable.first(), unstable.last()) {
        eprintln!(
            "warning: unstable at {} of {} speeds, between {lo} and {hi} Hz",
            unstable.len(),
            sweep.len()
        );
    }
    super::common::write_table("--out", a.out.as_deref(), &t)?;
    Ok(())
}

/// The library's run-up field names and the flags that set them.
const RUNUP_FLAGS: &[(&str, &str)] = &[
    ("start_hz", "--from-hz"),
    ("end_hz", "--to-hz"),
    ("duration_s", "--duration-s"),
    ("samples_per_rev", "--samples-per-rev"),
    ("voltage_limit_v", "--voltage-limit-v"),
];

fn runup(a: RunupArgs) -> anyhow::Result<()> {
    use super::common::{in_flags, out_format, OutFormat};
    let format = match &a.out {
        Some(p) => out_format("--out", p, &[OutFormat::Csv, OutFormat::Json])?,
        None => OutFormat::Csv,
    };
    let spec = RunUpSpec {
        start_hz: a.from_hz,
        end_hz: a.to_hz,
        duration_s: a.duration_s,
        samples_per_rev: a.samples_per_rev,
        voltage_limit_v: a.voltage_limit_v,
        rtol: 1e-6,
        nonlinear: None,
    };
    // The flags first, before any file is read.
    spec.validate().map_err(|e| in_flags(e, RUNUP_FLAGS))?;
    let n = (a.duration_s * a.from_hz.max(a.to_hz) * a.samples_per_rev as f64).ceil() as u64 + 2;
    // A JSON table and a plot need every sample at once; a CSV (file or stdout) is streamed.
    let keep = format == OutFormat::Json || a.plot.is_some();
    if keep && n > MAX_KEPT_RUNUP_SAMPLES {
        return Err(Error::invalid(
            if a.plot.is_some() { "--plot" } else { "--out" },
            format!(
                "a run-up of about {n} samples is held in memory for --plot or a .json --out (at most {MAX_KEPT_RUNUP_SAMPLES}); write it as .csv (or to stdout) without --plot, which streams it, or lower --samples-per-rev/--duration-s"
            ),
        )
        .into());
    }
    let ctl = load_controller(a.gain.as_ref())?;
    let sm = load_model_at(&a.model, a.from_hz.max(a.to_hz))?;
    sm.state_reduction(a.out.is_some());
    let extra = match a.node {
        Some(n) => sm.node_outputs(n)?,
        None => vec![],
    };
    let (ex, act) = (sm.ex, sm.act);
    let mut notes = Vec::new();
    let spec = RunUpSpec {
        nonlinear: match a.actuator_model.as_str() {
            "nonlinear" => {
                let (_, nl, note) = super::simulate::load(a.model.actuator.as_ref(), true)?;
                notes.extend(note);
                Some(nl)
            }
            _ => None,
        },
        ..spec
    };
    for n in &notes {
        eprintln!("{n}");
    }
    let pb = progress(n, "run-up");
    // CSV rows go out as they are computed (an hour-long run-up is not held in memory): to a
    // temporary file that replaces --out only when the run has succeeded, or to stdout.
    let mut file = match (&a.out, format) {
        (Some(p), OutFormat::Csv) => Some(hydrorotor::io::output::StreamedFile::create(p)?),
        _ => None,
    };
    let to_stdout = a.out.is_none();
    // Buffered: a locked stdout alone flushes at every line, one write call per sample.
    let mut stdout = std::io::BufWriter::new(std::io::stdout().lock());
    let mut stdout_open = true;
    let mut kept: Option<CsvTable> = None;
    let mut line = String::new();
    let mut header_done = false;
    let summary = run_up_streaming_with(&ex.rotor, &act, ctl.as_ref(), &extra, &spec, &pb, &mut |s| {
        line.clear();
        let header = || {
            let mut h = vec!["t_s".to_string(), "speed_hz".to_string()];
            h.extend(
                s.output_names
                    .iter()
                    .map(|s| hydrorotor::system::coupled::output_name_with_unit(s)),
            );
            h.extend(["u_vx_v".to_string(), "u_vy_v".to_string()]);
            h
        };
        if keep {
            let t = kept.get_or_insert_with(|| CsvTable::new(&header()));
            let mut row = vec![s.t_s, s.speed_hz];
            row.extend(s.outputs);
            row.extend(s.voltage);
            t.push(row);
        }
        if file.is_none() && !to_stdout {
            return Ok(());
        }
        if !header_done {
            line.push_str(&header().join(","));
            line.push('\n');
            header_done = true;
        }
        let mut first = true;
        for v in [s.t_s, s.speed_hz]
            .iter()
            .chain(s.outputs.iter())
            .chain(s.voltage.iter())
        {
            if !first {
                line.push(',');
            }
            first = false;
            line.push_str(&hydrorotor::io::csv_table::format_number(*v));
        }
        line.push('\n');
        match &mut file {
            Some(f) => f.write_all(line.as_bytes()),
            None => {
                use std::io::Write;
                // A closed pipe (e.g. `| head`) stops the printing, not the run.
                if stdout_open && stdout.write_all(line.as_bytes()).is_err() {
                    stdout_open = false;
                }
                Ok(())
            }
        }
    })
    .map_err(|e| in_flags(e, RUNUP_FLAGS))?;
    pb.finish_and_clear();
    {
        use std::io::Write;
        let _ = stdout.flush();
    }
    if let Some(f) = file {
        f.finish()?;
    }
    if let Some(t) = &kept {
        if let Some(p) = &a.plot {
            hydrorotor::io::write_atomic(p, runup_svg(t, &a)?.as_bytes())?;
        }
        if let (Some(p), OutFormat::Json) = (&a.out, format) {
            hydrorotor::io::write_atomic(p, t.to_json_string().as_bytes())?;
        }
    }
    eprintln!(
        "{} samples, {} solver steps{}",
        summary.samples,
        summary.steps,
        a.out
            .as_ref()
            .map(|p| format!("; wrote {}", p.display()))
            .unwrap_or_default()
    );
    Ok(())
}

/// Most run-up samples held in memory at once (for `--plot` or a JSON `--out`): about 1 GB with
/// the node's outputs. A CSV output has no such limit; it is streamed.
const MAX_KEPT_RUNUP_SAMPLES: u64 = 5_000_000;

/// The run-up plot, from the result table: speed, x_L/y_L, the node's x/y and the voltages.
fn runup_svg(t: &CsvTable, a: &RunupArgs) -> Result<String> {
    use hydrorotor::plot::{Panel, Series};
    let col = |n: &str| t.column(n);
    let time = col("t_s").unwrap_or_default();
    let mut panels = vec![
        Panel::new("rotor speed", "t (s)", "speed (Hz)").with(Series::line(
            "speed",
            time.clone(),
            col("speed_hz").unwrap_or_default(),
        )),
    ];
    let mut bearing = Panel::new("bearing displacement", "t (s)", "x_L, y_L (m)");
    for (name, c) in [("x_L", "x_l_m"), ("y_L", "y_l_m")] {
        if let Some(v) = col(c) {
            bearing = bearing.with(Series::line(name, time.clone(), v));
        }
    }
    panels.push(bearing);
    if let Some(n) = a.node {
        let mut p = Panel::new(format!("node {n}"), "t (s)", "x, y (m)");
        for axis in ["x", "y"] {
            if let Some(v) = col(&format!("{axis}{n}_m")) {
                p = p.with(Series::line(format!("{axis}{n}"), time.clone(), v));
            }
        }
        panels.push(p);
    }
    let mut u = Panel::new("valve voltages", "t (s)", "U_V (V)");
    for (name, c) in [("U_Vx", "u_vx_v"), ("U_Vy", "u_vy_v")] {
        if let Some(v) = col(c) {
            u = u.with(Series::line(name, time.clone(), v));
        }
    }
    panels.push(u);
    hydrorotor::plot::render_svg(
        &format!(
            "Run-up {}–{} Hz in {} s, rotor {}, {} actuator, {}",
            a.from_hz,
            a.to_hz,
            a.duration_s,
            a.model.rotor,
            a.actuator_model,
            match &a.gain {
                Some(g) => format!("gain {}", g.display()),
                None => "open loop".into(),
            }
        ),
        &panels,
        2,
    )
}

fn export(a: ExportArgs) -> anyhow::Result<()> {
    use super::common::OutFormat;
    use hydrorotor::system::dynamic::{DynamicController, OUTPUT_NAMES};
    hydrorotor::error::require_positive("--sample-rate-hz", a.sample_rate_hz)?;
    let format = super::common::out_format("--out", &a.out, &[OutFormat::Json, OutFormat::Toml])?;
    if let Some(prefix) = &a.c_prefix {
        hydrorotor::lti::c_code::check_prefix(prefix)
            .map_err(|e| Error::invalid("--c-prefix", e.to_string()))?;
    }
    let ctl = Controller::load(&a.gain)?;
    // (file text, C code) of the controller at the sample rate.
    let comment = format!("controller sampled at {} Hz (u = C x + D y)", a.sample_rate_hz);
    let c_code = |ctrl: &DynamicController| -> anyhow::Result<Option<hydrorotor::lti::c_code::CCode>> {
        a.c_prefix
            .as_deref()
            .map(|prefix| {
                hydrorotor::lti::c_code::discrete_to_c(&ctrl.discretise(a.sample_rate_hz)?, prefix, &comment)
                    .map_err(|e| anyhow::Error::from(Error::invalid("--c-prefix", e.to_string())))
            })
            .transpose()
    };
    let (text, code) = match &ctl {
        Controller::Static(k) => {
            let d = discrete_controller(&StaticGain::given(k.clone())?, a.sample_rate_hz)?;
            let text = match format {
                OutFormat::Toml => hydrorotor::io::to_toml_string(&d)?,
                _ => d.to_json_string()?,
            };
            (text, c_code(&DynamicController::from_static(k)?)?)
        }
        Controller::Dynamic(k) => {
            let d = hydrorotor::io::state_space_file::StateSpaceFile::discrete(
                &k.discretise(a.sample_rate_hz)?,
                &format!(
                    "hydrorotor dynamic controller, zero-order hold at {} Hz",
                    a.sample_rate_hz
                ),
            );
            let text = match format {
                OutFormat::Toml => hydrorotor::io::to_toml_string(&d)?,
                _ => d.to_json_string()?,
            };
            (text, c_code(k)?)
        }
        Controller::Scheduled(s) => {
            let file = ctl
                .to_schedule_file()
                .ok_or_else(|| anyhow::anyhow!("internal: a schedule without its file form"))?;
            let text = match format {
                OutFormat::Toml => hydrorotor::io::to_toml_string(&file)?,
                _ => serde_json::to_string_pretty(&file)? + "\n",
            };
            let code = a
                .c_prefix
                .as_deref()
                .map(|prefix| {
                    // out = D(σ) y with D = −K(σ): u = −K y at the interpolated gain.
                    let d: Vec<faer::Mat<f64>> = s
                        .gains
                        .iter()
                        .map(|k| faer::Mat::from_fn(k.nrows(), k.ncols(), |i, j| 0.0 - k[(i, j)]))
                        .collect();
                    let inputs: Vec<String> = hydrorotor::system::Measured::NAMES
                        .iter()
                        .map(|n| n.to_string())
                        .collect();
                    let outputs: Vec<String> = OUTPUT_NAMES.iter().map(|n| n.to_string()).collect();
                    hydrorotor::lti::c_code::schedule_to_c(
                        &s.speeds_hz,
                        &d,
                        "rotor speed, Hz",
                        &inputs,
                        &outputs,
                        prefix,
                        &format!(
                            "gain schedule over rotor speed ({} points), u = D(speed_hz) y, called at {} Hz",
                            s.speeds_hz.len(),
                            a.sample_rate_hz
                        ),
                    )
                    .map_err(|e| anyhow::Error::from(Error::invalid("--c-prefix", e.to_string())))
                })
                .transpose()?;
            (text, code)
        }
    };
    // Every file is formed before the first is written: all three files or none.
    hydrorotor::io::write_atomic(&a.out, text.as_bytes())?;
    if let (Some(prefix), Some(code)) = (&a.c_prefix, code) {
        let dir = a.out.parent().unwrap_or(std::path::Path::new(""));
        let h = dir.join(format!("{prefix}.h"));
        let c = dir.join(format!("{prefix}.c"));
        hydrorotor::io::write_atomic(&h, code.header.as_bytes())?;
        hydrorotor::io::write_atomic(&c, code.source.as_bytes())?;
        eprintln!(
            "wrote the {} as {}, {}, {}",
            ctl.describe(),
            a.out.display(),
            h.display(),
            c.display()
        );
    } else {
        eprintln!("wrote the {} as {}", ctl.describe(), a.out.display());
    }
    Ok(())
}

fn example(a: ExampleArgs) -> anyhow::Result<()> {
    if let Some(p) = &a.out {
        super::common::out_format("--out", p, &[super::common::OutFormat::Toml])?;
    }
    let ex: ExampleRotor = if a.full {
        default_rotor_full()
    } else {
        default_rotor_two_mode()?
    };
    let r: &RotorModel = &ex.rotor;
    write_or_stdout(a.out.as_deref(), &hydrorotor::rotor::to_matrix_toml(r)?)?;
    Ok(())
}

/// `--dynamic-goal` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DynamicGoalArg {
    /// Every output pair's peak no worse than the static gain's.
    EveryPair,
    /// The worst peak ratio alone.
    Worst,
}

impl From<DynamicGoalArg> for hydrorotor::system::range::DynamicGoal {
    fn from(g: DynamicGoalArg) -> Self {
        match g {
            DynamicGoalArg::EveryPair => hydrorotor::system::range::DynamicGoal::EveryPair,
            DynamicGoalArg::Worst => hydrorotor::system::range::DynamicGoal::Worst,
        }
    }
}

/// `--schedule-design` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ScheduleDesignArg {
    /// All points at once, from the constant gain.
    Joint,
    /// Point by point on its window of speeds.
    Windows,
}
