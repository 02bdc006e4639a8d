//! The paper's Fig. 10 study through the library (§6.2): the two-mode default rotor with the
//! Fig. 6 actuator on both axes, a static output-feedback controller designed at 100 Hz, and the
//! runner's unbalance response A (displacement) and φ (nutation) from 1 to 250 Hz without and
//! with control; the loop margins at the design speed.
//!
//! `cargo run --release --example fig10_study`

use hydrorotor::actuator::ActuatorParams;
use hydrorotor::progress::NoProgress;
use hydrorotor::system::control::{design_output_feedback, DesignWeights};
use hydrorotor::system::example::default_rotor_two_mode;
use hydrorotor::system::margins::MarginGrid;
use hydrorotor::system::response::{ellipse_major, peak, unbalance_response, UnbalanceResponse};

fn main() -> hydrorotor::Result<()> {
    let actuator = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode()?;
    // Design speed in Hz (every f64 speed argument of the library is Hz, named `_hz`).
    let design = design_output_feedback(&ex.rotor, &actuator, 100.0, &DesignWeights::default(), None)?;
    println!("gain K (2×6, u_V = −K y):");
    for r in 0..2 {
        let row: Vec<String> = (0..6).map(|c| format!("{:+.3e}", design.gain[(r, c)])).collect();
        println!("  [{}]", row.join(", "));
    }
    let speeds_hz: Vec<f64> = (1..=250).map(f64::from).collect();
    let open = unbalance_response(&ex.rotor, &actuator, None, &ex.runner, &speeds_hz, &NoProgress)?;
    let closed = unbalance_response(
        &ex.rotor,
        &actuator,
        Some(&design.gain),
        &ex.runner,
        &speeds_hz,
        &NoProgress,
    )?;
    // Outputs: the six measured ones, then the runner's x2, y2, alpha2, beta2.
    let a = |r: &UnbalanceResponse| {
        r.outputs
            .iter()
            .map(|o| ellipse_major(o[6], o[7]))
            .collect::<Vec<f64>>()
    };
    let phi = |r: &UnbalanceResponse| {
        r.outputs
            .iter()
            .map(|o| ellipse_major(o[8], o[9]))
            .collect::<Vec<f64>>()
    };
    for (what, open_v, closed_v, unit) in [
        ("A (runner displacement)", a(&open), a(&closed), "m"),
        ("φ (nutation angle)", phi(&open), phi(&closed), "rad"),
    ] {
        let (io, po) = peak(&open_v).expect("speeds");
        let (ic, pc) = peak(&closed_v).expect("speeds");
        println!(
            "{what}: peak {po:.3e} {unit} at {} Hz without control, {pc:.3e} {unit} at {} Hz with control ({:.1} % of it)",
            speeds_hz[io],
            speeds_hz[ic],
            100.0 * pc / po
        );
    }
    let u_max = closed
        .voltage
        .iter()
        .map(|v| v[0].norm().max(v[1].norm()))
        .fold(0.0, f64::max);
    println!("largest valve voltage with control: {u_max:.3} V (nominal 10 V)");
    let m = hydrorotor::system::margins::loop_margins(
        &ex.rotor,
        &actuator,
        &design.gain,
        100.0,
        &MarginGrid::default(),
    )?;
    for (axis, c) in ["U_Vx", "U_Vy"].iter().zip(&m.channels) {
        println!(
            "loop {axis} at 100 Hz: disk margin {:.3} at {:.1} Hz, phase margin {}",
            c.disk_margin.value,
            c.disk_margin.freq_hz,
            c.phase_margin_deg
                .map_or("none (no crossover)".to_string(), |p| format!(
                    "{:.1}° at {:.1} Hz",
                    p.value, p.freq_hz
                ))
        );
    }
    println!(
        "MIMO disk margin {:.3}; closed-loop stability margin max Re λ = {:.2} 1/s",
        m.mimo_disk_margin.value, m.closed_loop_max_re_per_s
    );
    Ok(())
}
