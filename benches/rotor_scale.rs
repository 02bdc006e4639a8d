//! Rotor analyses at industrial size (issue 11): uniform rotors of 100, 500, 2000 and 5000
//! elements (`uniform_rotor`, 404 … 20 004 coordinates) on the sparse path — the 12 lowest
//! modes at 50 Hz (shift-invert Krylov–Schur), the unbalance response at 1000 speeds (one
//! banded complex LU per speed) and, up to 500 elements, a 50-speed Campbell diagram of 12
//! modes.
use criterion::{criterion_group, criterion_main, Criterion};
use hydrorotor::progress::NoProgress;
use hydrorotor::rotor::campbell::campbell_sparse;
use hydrorotor::rotor::fe::uniform_rotor;
use hydrorotor::rotor::sparse_modal::{modes_sparse, ModeTarget};
use hydrorotor::rotor::unbalance::{node_probe_sparse, unbalance_response_sparse};
use hydrorotor::units::Hz;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("rotor_scale");
    g.sample_size(10);
    for n in [100usize, 500, 2000, 5000] {
        let model = uniform_rotor(n).assemble_sparse().unwrap();
        g.bench_function(format!("modes12_uniform_{n}"), |b| {
            b.iter(|| modes_sparse(black_box(&model), Hz(50.0), 12, ModeTarget::Lowest).unwrap())
        });
        let probe = node_probe_sparse(&model, &(n / 3).to_string()).unwrap();
        let speeds: Vec<f64> = (0..1000).map(|k| 1.0 + k as f64 * 0.2).collect();
        g.bench_function(format!("unbalance1000_uniform_{n}"), |b| {
            b.iter(|| unbalance_response_sparse(black_box(&model), &probe, &speeds, &NoProgress).unwrap())
        });
        if n > 500 {
            // 50 modal analyses of 16 modes each: tens of seconds per sample at 2000 and 5000
            // elements; the whole-command figures come from tools/compare/rotor_scale.py
            continue;
        }
        let speeds50: Vec<f64> = (0..50).map(|k| k as f64 * 4.0).collect();
        g.bench_function(format!("campbell50_uniform_{n}"), |b| {
            b.iter(|| campbell_sparse(black_box(&model), &speeds50, 12, &NoProgress).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
