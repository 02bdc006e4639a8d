//! Identification from a CSV record (paper §5, Fig. 8): Welch H1 estimate of x_L/U_V and
//! ΔP_V/U_V from the noise-excited record `examples/rig.csv` (synthetic, 4 s at 1024 Hz, see
//! docs/identify.md), then the fit of c_L, K_pq, K_v, K* with 95 % intervals.
//!
//! `cargo run --release --example identify_csv [path/to/record.csv]`

use hydrorotor::actuator::ActuatorParams;
use hydrorotor::ident::data::TimeRecord;
use hydrorotor::ident::fit::{fit, FitOptions};
use hydrorotor::ident::model::InputHold;
use hydrorotor::ident::spectral::WelchOptions;
use hydrorotor::progress::NoProgress;
use std::path::PathBuf;

fn main() -> hydrorotor::Result<()> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/rig.csv"));
    let rec = TimeRecord::load_csv(&path, &["t_s", "u_v", "x_m", "p_pa"])?;
    let fs = rec.sample_rate_hz()?;
    let welch = WelchOptions::new(512);
    let (_spectra, frf) = rec.estimate_frf(&welch)?;
    let opts = FitOptions {
        fmin_hz: Some(2.0),
        fmax_hz: Some(450.0),
        hold: InputHold::ZeroOrderHold { sample_rate_hz: fs },
        ..FitOptions::default()
    };
    let truth = ActuatorParams::paper_fig6();
    let res = fit(&frf, &truth, &opts, &NoProgress)?;
    println!(
        "{}: {} frequencies in {:?} Hz",
        path.display(),
        res.n_frequencies,
        res.band_hz
    );
    for e in &res.estimates {
        println!(
            "{:>8} = {:.5e} ± {:.2} % (95 %: {:.4e} … {:.4e})",
            e.name,
            e.estimate,
            100.0 * e.rel_std_error,
            e.ci95[0],
            e.ci95[1]
        );
    }
    println!(
        "rms weighted residual {:.3} (≈ 1: misfit at the noise level)",
        res.rms_weighted_residual
    );
    for w in &res.warnings {
        println!("warning: {w}");
    }
    Ok(())
}
