//! `hydrorotor membrane …`: actuator constants from a membrane design (plate theory, §3) and
//! the permitted-stress/strain check of an operating point or a simulated run.

use super::common::{parse_list, progress, write_or_stdout};
use clap::Args;
use hydrorotor::actuator::membrane::{
    design_report, CheckReport, DesignReport, MembraneDesign, SampleResult, StressChecker,
};
use hydrorotor::io::{read_csv_columns, CsvTable};
use hydrorotor::plot::{Panel, Series};
use hydrorotor::Error;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct MembraneArgs {
    /// Membrane design file (TOML: [membrane], [material], [chamber], [valve], [load]).
    #[arg(long)]
    design: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Write the derived actuator parameter file (`[actuator]` table) here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Check a simulated time series (CSV with columns t_s, x_m, p_pa = ΔP_V at least).
    #[arg(long)]
    check: Option<PathBuf>,
    /// Check one operating point `X_M,DP_PA` (bearing displacement, chamber pressure difference).
    #[arg(long, allow_hyphen_values = true)]
    at: Option<String>,
    /// With --check: the time, bearing displacement and chamber pressure difference columns,
    /// `T,X,DP`. `t_s,x_l_m,dp_vx_pa` (or `…y…`) checks an axis of a `system runup` CSV.
    #[arg(long, default_value = "t_s,x_m,p_pa")]
    columns: String,
    /// With --check: per-sample CSV (t_s, sigma_vm_pa, strain, safety_factor, w_over_h).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// With --check: SVG plot of stress, strain and safety factor over the run.
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
}

pub fn run(a: MembraneArgs) -> anyhow::Result<()> {
    if a.check.is_none() && (a.csv.is_some() || a.plot.is_some()) {
        return Err(Error::invalid("--csv/--plot", "need --check TS.csv (they describe a run)").into());
    }
    {
        use super::common::{out_format, OutFormat};
        for (flag, p, f) in [
            ("--out", &a.out, OutFormat::Toml),
            ("--csv", &a.csv, OutFormat::Csv),
        ] {
            if let Some(p) = p {
                out_format(flag, p, &[f])?;
            }
        }
    }
    let design = MembraneDesign::load(&a.design)?;
    let report = design_report(&design)?;
    if let Some(out) = &a.out {
        design.actuator_params()?.save(out)?;
    }
    let derived = design.derive()?;
    let mut json = serde_json::json!({ "design": &report });
    let mut text = table(&a, &report);
    if let Some(at) = &a.at {
        let v = parse_list("--at", at)?;
        if v.len() != 2 {
            return Err(
                Error::invalid("--at", format!("expected X_M,DP_PA, got {} numbers", v.len())).into(),
            );
        }
        let checker = StressChecker::new(&design, &derived)?;
        checker.check_point("--at X_M", v[0], "--at DP_PA", v[1])?;
        let (r, theory) = checker.eval(0.0, v[0], v[1]);
        if !(r.sigma_vm_pa.is_finite() && r.strain.is_finite() && r.w_over_h.is_finite()) {
            return Err(
                Error::numerical("membrane check", format!("--at {at}: the stress is not finite")).into(),
            );
        }
        text.push_str(&format!(
            "\noperating point x_L = {:e} m, ΔP_V = {:e} Pa:\n  peak von Mises {:.4e} Pa (chamber {}, r = {:.4e} m{}), peak strain {:.4e}, safety factor {:.3}, max |w|/h {:.3}\n  theory: {}\n",
            v[0], v[1], r.sigma_vm_pa, r.chamber, r.r_m, if r.in_free_membrane { ", free membrane" } else { "" },
            r.strain, r.safety_factor, r.w_over_h, theory.describe()
        ));
        json["operating_point"] =
            serde_json::json!({"x_m": v[0], "dp_pa": v[1], "result": r, "theory": theory});
    }
    if let Some(ts) = &a.check {
        let names: Vec<&str> = a.columns.split(',').map(str::trim).collect();
        if names.len() != 3 || names.iter().any(|n| n.is_empty()) {
            return Err(Error::invalid(
                "--columns",
                format!(
                    "`{}`: need three column names T,X,DP (e.g. t_s,x_l_m,dp_vx_pa)",
                    a.columns
                ),
            )
            .into());
        }
        let cols = read_csv_columns(ts, &names)?;
        let checker = StressChecker::new(&design, &derived)?;
        for (i, (&x, &p)) in cols[1].iter().zip(&cols[2]).enumerate() {
            // Data row i is on line i + 2 (after the header) when the file has no comment lines.
            checker
                .check_point(names[1], x, names[2], p)
                .map_err(|e| Error::Parse {
                    file: format!("{}:{}", ts.display(), i + 2),
                    message: e.to_string(),
                })?;
        }
        let pb = progress(cols[0].len() as u64, "membrane check");
        let (rep, rows) = checker.run(&cols[0], &cols[1], &cols[2], &pb)?;
        pb.finish_and_clear();
        if let Some(csv) = &a.csv {
            let mut t = CsvTable::new(&["t_s", "sigma_vm_pa", "strain", "safety_factor", "w_over_h"]);
            for r in &rows {
                t.push(vec![r.t_s, r.sigma_vm_pa, r.strain, r.safety_factor, r.w_over_h]);
            }
            t.write(csv)?;
        }
        if let Some(plot) = &a.plot {
            plot_run(plot, &rep, &rows)?;
        }
        let first = match rep.first_exceeded_t_s {
            Some(t) => format!(
                "first exceeded at t = {t:.6} s ({} of {} samples)",
                rep.exceeded_samples, rep.samples
            ),
            None => format!("never exceeded ({} samples)", rep.samples),
        };
        text.push_str(&format!(
            "\nrun {}:\n  peak von Mises {:.4e} Pa (permitted {:.4e}), peak strain {:.4e} (permitted {:.4e})\n  minimum safety factor {:.3} at t = {:.6} s (chamber {}, r = {:.4e} m); {}\n  max |w|/h {:.3}; theory: {}\n",
            ts.display(), rep.peak_sigma_vm_pa, rep.permitted_stress_pa, rep.peak_strain, rep.permitted_strain,
            rep.worst.safety_factor, rep.worst.t_s, rep.worst.chamber, rep.worst.r_m, first,
            rep.max_w_over_h, rep.theory.describe()
        ));
        if let Some(t) = rep.first_beyond_supply_t_s {
            text.push_str(&format!(
                "  warning: |ΔP_V| exceeds the supply pressure ΔP_S in {} samples (first at t = {t:.6} s): \
                 a chamber would be below return pressure; the run is not physical\n",
                rep.beyond_supply_samples
            ));
        }
        json["check"] = serde_json::to_value(&rep)?;
    }
    if a.json {
        write_or_stdout(None, &format!("{}\n", serde_json::to_string_pretty(&json)?))?;
    } else {
        write_or_stdout(None, &text)?;
    }
    Ok(())
}

fn plot_run(path: &std::path::Path, rep: &CheckReport, rows: &[SampleResult]) -> hydrorotor::Result<()> {
    let t: Vec<f64> = rows.iter().map(|r| r.t_s).collect();
    let col = |f: fn(&SampleResult) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    // Limits are reference lines labelled on the line (a legend sat on them).
    let panels = [
        Panel::new("peak von Mises stress", "t (s)", "σ_vM (Pa)")
            .with(Series::line("σ_vM", t.clone(), col(|r| r.sigma_vm_pa)))
            .hline(rep.permitted_stress_pa, "permitted"),
        Panel::new("peak surface strain", "t (s)", "ε")
            .with(Series::line("ε", t.clone(), col(|r| r.strain)))
            .hline(rep.permitted_strain, "permitted"),
        Panel::new("safety factor", "t (s)", "min(σ_perm/σ, ε_perm/ε)")
            .with(Series::line("safety factor", t.clone(), col(|r| r.safety_factor)))
            .hline(1.0, "1 (limit)"),
        Panel::new("deflection / thickness", "t (s)", "max |w|/h")
            .with(Series::line("|w|/h", t.clone(), col(|r| r.w_over_h)))
            .hline(0.5, "h/2 limit"),
    ];
    hydrorotor::plot::write_svg(path, "Membrane check", &panels, 2)
}

fn table(a: &MembraneArgs, r: &DesignReport) -> String {
    let m = &r.per_membrane;
    let x = &r.axis;
    let mut s = format!(
        "membrane design: {}\nattached membrane ({}), {} per chamber, 2 chambers per axis\n",
        a.design.display(),
        r.attachment,
        r.membranes_per_chamber
    );
    let rows: Vec<(&str, f64, &str, &str)> = vec![
        (
            "a_m_force_m2",
            m.a_m_force_m2,
            "m²",
            "A_m per membrane, force relation",
        ),
        (
            "a_m_volume_m2",
            m.a_m_volume_m2,
            "m²",
            "A_m per membrane, volume relation",
        ),
        (
            "reciprocity_rel_diff",
            m.reciprocity_rel_diff,
            "–",
            "|A_m,F − A_m,V| / A_m,F",
        ),
        ("c_m_n_per_m", m.c_m_n_per_m, "N/m", "c_m per membrane"),
        (
            "k_m_m5_per_n",
            m.k_m_m5_per_n,
            "m⁵/N",
            "K_m per membrane (attachment held)",
        ),
        ("a_star_m2", x.a_star_m2, "m²", "A* = n·A_m (eq. 6, 8)"),
        ("c_l_n_per_m", x.c_l_n_per_m, "N/m", "c_L = 2n·c_m (eq. 8)"),
        (
            "k_m_axis_m5_per_n",
            x.k_m_m5_per_n,
            "m⁵/N",
            "K_M = (n·K_m + n_f·K_f)/2 (eq. 7)",
        ),
        (
            "k_oil_m5_per_n",
            x.k_oil_m5_per_n,
            "m⁵/N",
            "V_L/(4·β_eff) (eq. 7)",
        ),
        (
            "k_star_m5_per_n",
            x.k_star_m5_per_n,
            "m⁵/N",
            "K* = V_L/(4β_K) + K_M (eq. 7)",
        ),
        (
            "beta_eff_pa",
            x.effective_bulk_modulus_pa,
            "Pa",
            "effective bulk modulus",
        ),
        (
            "linear_range_x_m",
            r.linear_range_x_m,
            "m",
            "|x_L| ≤ h/2: small-deflection range",
        ),
    ];
    for (k, v, u, meaning) in rows {
        s.push_str(&format!("{k:<22} {v:>14.6e} {u:<5} {meaning}\n"));
    }
    if let Some(k) = r.stiffening_kappa {
        s.push_str(&format!(
            "{:<22} {k:>14.6e} {:<5} c_L(x_L) = c_L·(1 + κ·(x_L/h)²), membrane stretching\n",
            "stiffening_kappa", "–"
        ));
    }
    if let Some(k) = r.free_membrane_k_m5_per_n {
        s.push_str(&format!(
            "{:<22} {k:>14.6e} {:<5} K_f per free membrane\n",
            "k_f_m5_per_n", "m⁵/N"
        ));
    }
    s.push_str("stress per unit x (Pa/m) and per unit membrane pressure q (Pa/Pa), oil-side surface:\n");
    s.push_str(&format!(
        "  {:<13} {:>11} {:>12} {:>12} {:>12} {:>12}\n",
        "location", "r_m", "σ_r/x", "σ_t/x", "σ_r/q", "σ_t/q"
    ));
    for c in &r.stress_coefficients {
        s.push_str(&format!(
            "  {:<13} {:>11.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e}\n",
            c.location, c.r_m, c.per_x.sigma_r_pa, c.per_x.sigma_t_pa, c.per_q.sigma_r_pa, c.per_q.sigma_t_pa
        ));
    }
    if let (Some(rest), Some(th)) = (&r.at_rest, &r.at_rest_theory) {
        s.push_str(&format!(
            "at rest (x_L = 0, both chambers at p0 = {:e} Pa): peak von Mises {:.4e} Pa, strain {:.4e}, safety factor {:.3}, max |w|/h {:.3}\n  theory: {}\n",
            r.mean_pressure_pa, rest.sigma_vm_pa, rest.strain, rest.safety_factor, rest.w_over_h, th.describe()
        ));
    }
    if let Some(out) = &a.out {
        s.push_str(&format!("actuator parameters written to {}\n", out.display()));
    }
    s
}
