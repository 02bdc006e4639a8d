//! Benches of the coupled-system hot paths: unbalance sweep (500 speeds), stability sweep,
//! output-feedback design at 100 Hz, the actuator's support coefficients (10⁴ frequencies), the
//! loop margins at one speed, the uncertainty sweep (samples per second, one thread and all).

use criterion::{criterion_group, criterion_main, Criterion};
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::progress::NoProgress;
use hydrorotor::system::control::{design_output_feedback, DesignWeights};
use hydrorotor::system::example::{default_rotor_full, default_rotor_two_mode};
use hydrorotor::system::response::{stability_sweep, unbalance_response};

fn benches(c: &mut Criterion) {
    let act = ActuatorParams::paper_fig6();
    let two = default_rotor_two_mode().unwrap();
    let full = default_rotor_full();
    let g = design_output_feedback(&two.rotor, &act, 100.0, &DesignWeights::default(), None).unwrap();
    let speeds: Vec<f64> = (1..=500).map(|i| 0.5 * i as f64).collect();
    for (name, ex) in [("two-mode", &two), ("full", &full)] {
        c.bench_function(&format!("unbalance 500 speeds closed loop ({name})"), |b| {
            b.iter(|| {
                unbalance_response(&ex.rotor, &act, Some(&g.gain), &ex.runner, &speeds, &NoProgress).unwrap()
            })
        });
        c.bench_function(&format!("stability 500 speeds ({name})"), |b| {
            b.iter(|| stability_sweep(&ex.rotor, &act, Some(&g.gain), &speeds).unwrap())
        });
    }
    let freqs: Vec<f64> = (1..=10_000).map(|i| 0.05 * i as f64).collect();
    c.bench_function("support coefficients 1e4 freqs (designed gain)", |b| {
        b.iter(|| hydrorotor::system::support::support_coefficients(&act, Some(&g.gain), &freqs).unwrap())
    });
    for (name, ex) in [("two-mode", &two), ("full", &full)] {
        c.bench_function(&format!("loop margins at 100 Hz ({name})"), |b| {
            b.iter(|| {
                hydrorotor::system::margins::loop_margins(
                    &ex.rotor,
                    &act,
                    &g.gain,
                    100.0,
                    &hydrorotor::system::margins::MarginGrid::default(),
                )
                .unwrap()
            })
        });
    }
    {
        use hydrorotor::ident::model::Param;
        use hydrorotor::system::uncertainty::{
            run_samples, Distribution, ParamRange, Spread, UncertaintySpec,
        };
        // The sweep of docs/python.md: 50 speeds, disk margin at 100 Hz, runner peaks; 16 samples
        // per iteration, on one thread (samples/s per core) and on the default pool.
        let dist = Distribution::Ranges(vec![
            ParamRange {
                param: Param::CL,
                min: 1.4e6,
                max: 1.9e6,
                spread: Spread::Uniform,
            },
            ParamRange {
                param: Param::KPq,
                min: 2e-12,
                max: 8e-12,
                spread: Spread::LogUniform,
            },
        ]);
        let spec = UncertaintySpec {
            samples: 16,
            seed: 1,
            speeds_hz: (0..50).map(|i| 5.0 + 5.0 * i as f64).collect(),
            margin_speeds_hz: vec![100.0],
            node: Some(2),
        };
        let run = || {
            run_samples(
                &two.rotor,
                &act,
                &two.runner,
                Some(&g.gain),
                &dist,
                &spec,
                0..16,
                &NoProgress,
            )
            .unwrap()
        };
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        c.bench_function("uncertainty 16 samples, 1 thread (two-mode)", |b| {
            b.iter(|| one.install(run))
        });
        c.bench_function("uncertainty 16 samples, all threads (two-mode)", |b| b.iter(run));
    }
    c.bench_function("design at 100 Hz (two-mode)", |b| {
        b.iter(|| design_output_feedback(&two.rotor, &act, 100.0, &DesignWeights::default(), None).unwrap())
    });
}

criterion_group!(system, benches);
criterion_main!(system);
