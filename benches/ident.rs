//! Identification hot paths: a 2¹⁹-sample record (64 s at 8192 Hz) — ZOH simulation of the
//! 5-state actuator, Welch H1 of two outputs (16384-sample segments, 63 averages), and one
//! Levenberg–Marquardt fit of c_L, K_pq, K_v, K* over 1598 frequencies with the ZOH alias sum
//! and window smoothing; and the Fig. 8 fit as `hydrorotor paper` and a user with the default
//! `--starts 6` run it (2¹⁸ samples at 8192 Hz, seed 8, 8192-sample segments, start 20–30 %
//! off, screened multi-start: issue 13 asks ≤ 2 s).

use criterion::{criterion_group, criterion_main, Criterion};
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::ident::fit::{fit, FitOptions};
use hydrorotor::ident::model::{InputHold, Param};
use hydrorotor::ident::spectral::WelchOptions;
use hydrorotor::ident::synthetic::{noise_excited_record, NoiseTest};
use hydrorotor::progress::NoProgress;
use std::hint::black_box;

fn ident(c: &mut Criterion) {
    let p = ActuatorParams::paper_fig6();
    let spec = NoiseTest::paper_default(1);
    let mut g = c.benchmark_group("ident");
    g.sample_size(10);
    g.bench_function("simulate_2e19_samples", |b| {
        b.iter(|| noise_excited_record(black_box(&p), &spec).unwrap())
    });
    let rec = noise_excited_record(&p, &spec).unwrap();
    let w = WelchOptions::new(16384);
    g.bench_function("welch_h1_2_outputs_2e19_samples", |b| {
        b.iter(|| rec.estimate_frf(black_box(&w)).unwrap())
    });
    let (_, frf) = rec.estimate_frf(&w).unwrap();
    let mut start = p;
    start.c_l_n_per_m *= 1.2;
    start.k_star_m5_per_n *= 0.8;
    let opts = FitOptions {
        fmax_hz: Some(800.0),
        starts: 1,
        hold: InputHold::ZeroOrderHold {
            sample_rate_hz: spec.sample_rate_hz,
        },
        ..FitOptions::default()
    };
    g.bench_function("fit_4_params_1598_freqs", |b| {
        b.iter(|| fit(black_box(&frf), &start, &opts, &NoProgress).unwrap())
    });
    let fig8 = NoiseTest {
        n_samples: 1 << 18,
        ..NoiseTest::paper_default(hydrorotor::paper::fig8::SEED)
    };
    let (_, frf8) = noise_excited_record(&p, &fig8)
        .unwrap()
        .estimate_frf(&WelchOptions::new(8192))
        .unwrap();
    let mut start8 = p;
    for (q, f) in Param::PAPER_FREE.iter().zip([1.3, 0.7, 1.2, 0.8]) {
        q.set(&mut start8, q.get(&p) * f);
    }
    for starts in [3, 6] {
        let o = FitOptions {
            starts,
            ..opts.clone()
        };
        g.bench_function(format!("fit_fig8_record_{starts}_starts"), |b| {
            b.iter(|| fit(black_box(&frf8), &start8, &o, &NoProgress).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, ident);
criterion_main!(benches);
