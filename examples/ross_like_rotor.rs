//! A rotor built in code, ROSS style (Friswell et al. 2010, Example 5.9.1: a 1.5 m steel shaft
//! of six elements, two disks, two isotropic bearings), then its modes at 0 and 4000 rev/min and
//! a Campbell diagram's critical speeds.
//!
//! `cargo run --release --example ross_like_rotor`

use hydrorotor::progress::NoProgress;
use hydrorotor::rotor::campbell::campbell;
use hydrorotor::rotor::modal::modes_at;
use hydrorotor::rotor::RotorBuilder;
use hydrorotor::units::Hz;

fn main() -> hydrorotor::Result<()> {
    let rotor = RotorBuilder::new()
        .shaft(6, 1.5, 0.05, 0.0)
        .disk(2, 0.07, 0.28, 0.0)
        .disk(4, 0.07, 0.35, 0.0)
        .bearing(0, 1e6, 0.0)
        .bearing(6, 1e6, 0.0)
        .build()?;
    println!("{} coordinates", rotor.n_dof());
    for rpm in [0.0, 4000.0] {
        let modes = modes_at(&rotor, Hz(rpm / 60.0))?;
        let f: Vec<String> = modes
            .iter()
            .take(6)
            .map(|m| format!("{:.2}", m.freq_hz))
            .collect();
        println!("{rpm:>6} rev/min: {} Hz", f.join(", "));
    }
    let speeds_hz: Vec<f64> = (0..=50).map(|k| 2.0 * k as f64).collect();
    let c = campbell(&rotor, &speeds_hz, 4, &NoProgress)?;
    for cs in c.critical_speeds() {
        println!(
            "critical speed {:.2} Hz (mode {}, {:?})",
            cs.speed_hz, cs.mode, cs.whirl
        );
    }
    Ok(())
}
