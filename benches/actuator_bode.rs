//! Frequency response of the actuator: 10⁶ log-spaced frequencies through the closed form
//! (eq. 16–17, `closed_form_response`, parallel chunks) and 10⁴ through the state-space path (eq. 13, Hessenberg solver, including the
//! one-off balancing and Hessenberg reduction and the phase tracking of `bode`).

use criterion::{criterion_group, criterion_main, Criterion};
use hydrorotor::actuator::response::{closed_form_response, closed_form_response_into, log_space_hz};
use hydrorotor::actuator::{actuator_state_space, bode, ActuatorParams, BodeRoute, ModelKind};
use std::hint::black_box;

fn closed_form(c: &mut Criterion) {
    let p = ActuatorParams::paper_fig6();
    let freqs = log_space_hz(0.1, 2000.0, 1_000_000).unwrap();
    let mut g = c.benchmark_group("actuator_bode");
    g.sample_size(10);
    // x_L/U_V and ΔP_V/U_V as complex arrays (rayon chunks), as the numpy peer returns them.
    g.bench_function("closed_form_1e6_freqs_x_and_p", |b| {
        b.iter(|| closed_form_response(&p, ModelKind::Full, black_box(&freqs)))
    });
    // The same into buffers reused across calls (no page faults of fresh memory).
    let zero = num_complex::Complex64::new(0.0, 0.0);
    let (mut xb, mut pb) = (vec![zero; freqs.len()], vec![zero; freqs.len()]);
    g.bench_function("closed_form_into_1e6_freqs_x_and_p", |b| {
        b.iter(|| {
            closed_form_response_into(&p, ModelKind::Full, black_box(&freqs), &mut xb, &mut pb).unwrap()
        })
    });
    let freqs4 = log_space_hz(0.1, 2000.0, 10_000).unwrap();
    let sys = actuator_state_space(&p, ModelKind::Full).unwrap();
    g.bench_function("state_space_freq_response_1e4_freqs", |b| {
        b.iter(|| sys.freq_response(black_box(&freqs4)).unwrap())
    });
    g.bench_function("bode_table_state_space_1e4_freqs_with_phase", |b| {
        b.iter(|| bode(&p, ModelKind::Full, BodeRoute::StateSpace, black_box(&freqs4)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, closed_form);
criterion_main!(benches);
