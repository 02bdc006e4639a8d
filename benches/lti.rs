//! Benches of the LTI core against the workloads of issue 12: frequency response of a dense
//! 2×2 system with n = 100 and n = 400 states at 1000 frequencies (`logspace(0, 4, 1000)`
//! rad/s), one eigenvalue computation of the same A (the yardstick of the issue), the complex
//! eigendecomposition the modal path needs, and the random CARE (n = 100, m = 4, Q = I, R = I).
//!
//! Systems: `A = randn(n,n) − 1.5·√n·I`, `B = randn(n,2)`, `C = randn(2,n)`. With
//! `HYDROROTOR_LTI_BENCH_DIR` set (tools/compare/lti_bench.py does), A, B, C are read from
//! `frf_n{n}.bin` there (little-endian f64, row-major, A then B then C: numpy `default_rng(0)`,
//! the matrices the peers are timed on); otherwise they come from a seeded generator here with
//! the same distribution. The CARE is tests/data/care_random_n100.json (numpy
//! `default_rng(1)`).

use criterion::{criterion_group, criterion_main, Criterion};
use faer::Mat;
use hydrorotor::lti::riccati::care;
use hydrorotor::lti::state_space::StateSpace;
use std::hint::black_box;

/// SplitMix64 uniforms and Box–Muller normals: the fallback generator.
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(f64::MIN_POSITIVE), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

fn random_system(n: usize) -> StateSpace {
    let shift = 1.5 * (n as f64).sqrt();
    let (a, b, c) = match std::env::var_os("HYDROROTOR_LTI_BENCH_DIR") {
        Some(dir) => {
            let path = std::path::Path::new(&dir).join(format!("frf_n{n}.bin"));
            let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(bytes.len(), 8 * (n * n + 4 * n), "{}: size", path.display());
            let v: Vec<f64> = bytes
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect();
            let (va, rest) = v.split_at(n * n);
            let (vb, vc) = rest.split_at(2 * n);
            (
                Mat::from_fn(n, n, |i, j| va[i * n + j]),
                Mat::from_fn(n, 2, |i, j| vb[i * 2 + j]),
                Mat::from_fn(2, n, |i, j| vc[i * n + j]),
            )
        }
        None => {
            let mut g = Normal(n as u64);
            let a = Mat::from_fn(n, n, |i, j| g.next() - if i == j { shift } else { 0.0 });
            let b = Mat::from_fn(n, 2, |_, _| g.next());
            let c = Mat::from_fn(2, n, |_, _| g.next());
            (a, b, c)
        }
    };
    StateSpace::new(a, b, c, Mat::zeros(2, 2)).unwrap()
}

fn json_mat(v: &serde_json::Value) -> Mat<f64> {
    let rows = v.as_array().unwrap();
    let ncols = rows[0].as_array().unwrap().len();
    Mat::from_fn(rows.len(), ncols, |i, j| rows[i][j].as_f64().unwrap())
}

fn benches(c: &mut Criterion) {
    // logspace(0, 4, 1000) rad/s, in Hz.
    let freqs_hz: Vec<f64> = (0..1000)
        .map(|k| 10f64.powf(4.0 * k as f64 / 999.0) / (2.0 * std::f64::consts::PI))
        .collect();
    let mut g = c.benchmark_group("lti");
    g.sample_size(10);
    for n in [100, 400] {
        let sys = random_system(n);
        let fr = sys.freq_response(&freqs_hz).unwrap();
        eprintln!(
            "n = {n}: {} of 1000 points modal, {} rescued in the state coordinates, {} dense fallbacks",
            fr.modal_points, fr.rescued_points, fr.fallbacks
        );
        g.bench_function(format!("frf_n{n}_2x2_1000_freqs"), |b| {
            b.iter(|| sys.freq_response(black_box(&freqs_hz)).unwrap())
        });
        g.bench_function(format!("eigenvalues_n{n}"), |b| {
            b.iter(|| black_box(&sys.a).eigenvalues().unwrap())
        });
        g.bench_function(format!("eigendecomposition_n{n}"), |b| {
            b.iter(|| black_box(&sys.a).eigen().unwrap())
        });
    }
    let path = format!("{}/tests/data/care_random_n100.json", env!("CARGO_MANIFEST_DIR"));
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let (a, b, q, r) = (
        json_mat(&d["a"]),
        json_mat(&d["b"]),
        json_mat(&d["q"]),
        json_mat(&d["r"]),
    );
    let s = care(&a, &b, &q, &r).unwrap();
    eprintln!("CARE n = 100: residual {:.2e}", s.residual);
    g.bench_function("care_n100_random", |bch| {
        bch.iter(|| care(black_box(&a), &b, &q, &r).unwrap())
    });
    g.finish();
}

criterion_group!(lti, benches);
criterion_main!(lti);
