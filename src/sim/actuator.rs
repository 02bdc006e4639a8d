//! Time-domain run of one actuator axis on the test-rig mass with any of the three models —
//! nonlinear ([`crate::actuator::nonlinear`]), linear full (eq. 13) or simplified (eq. 14) —
//! into one table plus the [`ValidityReport`].
//!
//! Table columns: `t_s, u_v, x_m, p_pa` (x_L and ΔP_V), then the model's other states and
//! outputs with units: nonlinear `v_m_s, p_a_pa, p_b_pa` (absolute), `spool_v, spool_rate_v_s,
//! vol_m3` (∫Q dt), `q_m3_s` (load flow), `f_star_n`; full `v_m_s, q_v_m3_s, dq_v_m3_s2,
//! f_star_n`; simplified `v_m_s, f_star_n`. For the linear models the monitor uses the implied
//! chamber pressures (P+R)/2 ± ΔP_V/2.

use super::monitor::{Excursion, ValidityReport};
use super::ode::{integrate, SimOptions, SimStats, Trajectory};
use super::{LinearOde, Signal};
use crate::actuator::nonlinear::{NlState, NonlinearActuator, NonlinearParams};
use crate::actuator::{actuator_state_space, ActuatorOutputs, ActuatorParams, ModelKind};
use crate::error::{Error, Result};
use crate::io::CsvTable;
use crate::progress::Progress;

/// Which actuator model to integrate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimModel {
    /// Nonlinear valve and chambers ([`NonlinearActuator`]).
    Nonlinear,
    /// Linear full model, eq. 13.
    Linear,
    /// Linear simplified model, eq. 14.
    Simplified,
}

impl std::str::FromStr for SimModel {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "nonlinear" => Ok(SimModel::Nonlinear),
            "linear" => Ok(SimModel::Linear),
            "simplified" => Ok(SimModel::Simplified),
            other => Err(Error::invalid(
                "model",
                format!("`{other}` is not a model; use `nonlinear`, `linear` or `simplified`"),
            )),
        }
    }
}

/// Result of [`simulate_actuator`].
#[derive(Debug, Clone)]
pub struct ActuatorRun {
    /// The sampled run (see the module docs for the columns).
    pub table: CsvTable,
    /// When and how far the run left the linear model's range.
    pub report: ValidityReport,
    /// Solver statistics.
    pub stats: SimStats,
}

/// Integrate `model` from rest under `input` (U_V in V) and sample it at `t_out` (s, starting
/// at 0). Absolute tolerances are `rtol` × each state's magnitude at the input's peak, so the
/// error control is relative for every state however small the signal is.
pub fn simulate_actuator(
    p: &ActuatorParams,
    nl: &NonlinearParams,
    model: SimModel,
    input: &Signal,
    t_out: &[f64],
    rtol: f64,
    progress: &dyn Progress,
) -> Result<ActuatorRun> {
    p.validate()?;
    nl.validate()?;
    if t_out.first() != Some(&0.0) {
        return Err(Error::invalid(
            "sample times",
            "must start at t = 0 (the run starts from rest)",
        ));
    }
    let u_peak = input.peak_estimate();
    let centre = nl.return_pressure_pa + 0.5 * nl.supply_pressure_diff_pa;
    let options = |scales: Vec<f64>| SimOptions {
        max_step_s: input.max_step_hint_s(),
        ..SimOptions::new(rtol, scales.iter().map(|s| s * rtol).collect())
    };
    let u: Vec<f64> = input.sample(t_out);
    let (table, dp, pa, pb, sat, stats) = match model {
        SimModel::Nonlinear => {
            let sys = NonlinearActuator::new(*p, *nl, input)?;
            let traj = integrate(
                &sys,
                &sys.rest_state(),
                t_out,
                &options(sys.state_scales(u_peak)),
                progress,
            )?;
            nonlinear_table(&sys, &traj, &u)
        }
        SimModel::Linear | SimModel::Simplified => {
            let kind = if model == SimModel::Linear {
                ModelKind::Full
            } else {
                ModelKind::Simplified
            };
            let sys = actuator_state_space(p, kind)?;
            let ode = LinearOde::new(&sys, vec![input])?;
            let traj = integrate(
                &ode,
                &vec![0.0; sys.n_states()],
                t_out,
                &options(linear_scales(p, kind, u_peak)),
                progress,
            )?;
            let y = ode.outputs(&traj);
            let mut header = vec!["t_s", "u_v", "x_m", "p_pa", "v_m_s"];
            if kind == ModelKind::Full {
                header.extend(["q_v_m3_s", "dq_v_m3_s2"]);
            }
            header.push("f_star_n");
            let mut table = CsvTable::new(&header);
            let mut dp = Vec::with_capacity(t_out.len());
            for (k, x) in traj.states.iter().enumerate() {
                let mut row = vec![
                    t_out[k],
                    u[k],
                    y[k][ActuatorOutputs::X_L],
                    y[k][ActuatorOutputs::DP_V],
                    x[1],
                ];
                if kind == ModelKind::Full {
                    row.extend([x[3], x[4]]);
                }
                row.push(y[k][ActuatorOutputs::F_STAR]);
                dp.push(y[k][ActuatorOutputs::DP_V]);
                table.push(row);
            }
            let pa = dp.iter().map(|d| centre + 0.5 * d).collect();
            let pb = dp.iter().map(|d| centre - 0.5 * d).collect();
            let sat = u.iter().map(|v| v.abs()).collect();
            (table, dp, pa, pb, sat, traj.stats)
        }
    };
    let abs_dp: Vec<f64> = dp.iter().map(|v| v.abs()).collect();
    let abs_u: Vec<f64> = u.iter().map(|v| v.abs()).collect();
    let pmin: Vec<f64> = pa.iter().zip(&pb).map(|(a, b): (&f64, &f64)| a.min(*b)).collect();
    let pmax: Vec<f64> = pa.iter().zip(&pb).map(|(a, b): (&f64, &f64)| a.max(*b)).collect();
    let un = nl.nominal_voltage_v;
    let supply = nl.return_pressure_pa + nl.supply_pressure_diff_pa;
    let report = ValidityReport {
        pressure_linear_range: Excursion::scan(
            "|ΔP_V| above ΔP_S/2, outside the linearisation of eq. 5",
            "Pa",
            0.5 * nl.supply_pressure_diff_pa,
            false,
            t_out,
            &abs_dp,
        ),
        voltage_linear_range: Excursion::scan(
            "|U_V| above U_N/10, outside the linear range of §3.1.1",
            "V",
            0.1 * un,
            false,
            t_out,
            &abs_u,
        ),
        spool_saturation: Excursion::scan(
            "spool saturated: |U_V| or |spool| above U_N",
            "V",
            un,
            false,
            t_out,
            &sat,
        ),
        pressure_floor: Excursion::scan(
            "chamber pressure at the cavitation floor (floor + band)",
            "Pa",
            nl.cavitation_pressure_pa + nl.pressure_bound_band_pa,
            true,
            t_out,
            &pmin,
        ),
        pressure_ceiling: Excursion::scan(
            "chamber pressure at the supply pressure (P − band)",
            "Pa",
            supply - nl.pressure_bound_band_pa,
            false,
            t_out,
            &pmax,
        ),
    };
    Ok(ActuatorRun { table, report, stats })
}

type Columns = (CsvTable, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, SimStats);

fn nonlinear_table(sys: &NonlinearActuator<'_>, traj: &Trajectory, u: &[f64]) -> Columns {
    let c = sys.centre_pa();
    let p = &sys.params;
    let mut table = CsvTable::new(&[
        "t_s",
        "u_v",
        "x_m",
        "p_pa",
        "v_m_s",
        "p_a_pa",
        "p_b_pa",
        "spool_v",
        "spool_rate_v_s",
        "vol_m3",
        "q_m3_s",
        "f_star_n",
    ]);
    let n = traj.t_s.len();
    let (mut dp, mut pa, mut pb, mut sat) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for (k, x) in traj.states.iter().enumerate() {
        let d = x[NlState::PA] - x[NlState::PB];
        let f_star = p.a_star_m2 * d - p.c_l_n_per_m * x[NlState::X];
        table.push(vec![
            traj.t_s[k],
            u[k],
            x[NlState::X],
            d,
            x[NlState::V],
            c + x[NlState::PA],
            c + x[NlState::PB],
            x[NlState::Y],
            x[NlState::YDOT],
            x[NlState::VOL],
            sys.load_flow(x),
            f_star,
        ]);
        dp.push(d);
        pa.push(c + x[NlState::PA]);
        pb.push(c + x[NlState::PB]);
        sat.push(u[k].abs().max(x[NlState::Y].abs()));
    }
    (table, dp, pa, pb, sat, traj.stats)
}

/// State magnitudes of the linear models at `u` volts: x_L, ẋ_L, then ΔP_V, Q_V, Q̇_V (full) or
/// F* (simplified).
fn linear_scales(p: &ActuatorParams, kind: ModelKind, u: f64) -> Vec<f64> {
    let u = u.abs().max(1e-6);
    let x = p.static_gain_m_per_v() * u;
    let v = x * p.omega_alpha_rad_s().max(p.omega_beta_rad_s());
    match kind {
        ModelKind::Full => vec![
            x,
            v,
            p.k_v_m3_per_v_s / p.k_pq_m5_per_n_s * u,
            p.k_v_m3_per_v_s * u,
            p.k_v_m3_per_v_s * u * p.omega_v_rad_s,
        ],
        ModelKind::Simplified => vec![x, v, p.b_n_per_v() * u],
    }
}
