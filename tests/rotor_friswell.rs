//! Friswell et al. (2010) Example 5.9.1: the two-disk rotor (1.5 m steel shaft, 6 Timoshenko
//! elements, disks at nodes 2 and 4, 1 MN/m isotropic bearings at the ends), natural
//! frequencies at 0 and 4000 rev/min.
//!
//! Reference numbers: the book's example as reproduced, with the same 6-element model, by the
//! ROSS documentation (petrobras/ross, docs/examples/example_05_09_01.rst), in rad/s:
//! 0 rev/min 86.65811435, 274.31285391, 716.78631221 (each twice); 4000 rev/min
//! 85.389467 (B), 87.7958637 (F), 251.78460413 (B), 294.71333087 (F), 600.17936195 (B),
//! 827.07536193 (F). (No copy of the book was at hand; these printed values are the check.)
use hydrorotor::rotor::modal::{modes_at, Whirl};
use hydrorotor::rotor::{load_rotor, RotorModel};
use std::f64::consts::PI;
use std::path::Path;

fn example() -> RotorModel {
    load_rotor(&Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rotor-friswell-5-9-1.toml")).unwrap()
}

/// Tolerance 1e-6 relative: the model is the same discretisation as the reference, so only the
/// printed digits (≥ 8 significant) and the eigen-solver's accuracy remain; at 0 rev/min each
/// frequency is a double root, which a dense eigen-solver may resolve only to ≈ √ε·|λ| ≈ 1e-8
/// relative. Measured: ≤ 2e-11 at 0 and ≤ 5e-11 at 4000 rev/min.
#[test]
fn example_5_9_1_natural_frequencies() {
    let m = example();
    assert_eq!(m.n_dof(), 28);
    let at0 = modes_at(&m, hydrorotor::units::RadPerS(0.0)).unwrap();
    let want0 = [
        86.65811435,
        86.65811435,
        274.31285391,
        274.31285391,
        716.78631221,
        716.78631221,
    ];
    for (md, w) in at0.iter().zip(want0) {
        let rel = (md.eigenvalue_im_rad_s - w).abs() / w;
        assert!(
            rel < 1e-6,
            "0 rpm: {} vs {w} (rel {rel:e})",
            md.eigenvalue_im_rad_s
        );
        // double roots: the solver perturbs λ by ≈ √ε·|λ|, so ζ is 0 only to ~1e-8
        assert!(
            md.damping_ratio.abs() < 1e-7,
            "undamped rotor: ζ = {}",
            md.damping_ratio
        );
    }
    let at4000 = modes_at(&m, hydrorotor::units::RadPerS(4000.0 * PI / 30.0)).unwrap();
    let want = [
        (85.389467, Whirl::Backward),
        (87.7958637, Whirl::Forward),
        (251.78460413, Whirl::Backward),
        (294.71333087, Whirl::Forward),
        (600.17936195, Whirl::Backward),
        (827.07536193, Whirl::Forward),
    ];
    for (md, (w, whirl)) in at4000.iter().zip(want) {
        let rel = (md.eigenvalue_im_rad_s - w).abs() / w;
        assert!(
            rel < 1e-6,
            "4000 rpm: {} vs {w} (rel {rel:e})",
            md.eigenvalue_im_rad_s
        );
        assert_eq!(md.whirl, whirl, "whirl of the {w} rad/s mode");
        assert!((md.freq_hz - md.eigenvalue_im_rad_s / (2.0 * PI)).abs() < 1e-12 * md.freq_hz);
    }
}

/// Example 5.9.2: the same rotor on anisotropic bearings (k_xx = 1 MN/m, k_yy = 0.8 MN/m).
/// Reference (ROSS documentation, docs/examples/example_05_09_02.rst, same 6-element model),
/// rad/s. Same tolerance and reason as above (measured ≤ 5e-11).
#[test]
fn example_5_9_2_anisotropic_bearings() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/rotor-friswell-5-9-1.toml"
    ))
    .unwrap()
    .replace("kyy_n_per_m = 1e6", "kyy_n_per_m = 0.8e6");
    let m = hydrorotor::rotor::rotor_from_toml_str(&text, "friswell-5-9-2.toml").unwrap();
    let cases = [
        (
            0.0,
            [
                82.65303734,
                86.65811435,
                254.52047828,
                274.31285391,
                679.48903239,
                716.78631221,
            ],
        ),
        (
            4000.0,
            [
                82.32547398,
                86.86369902,
                239.64228361,
                287.24958074,
                583.48782916,
                806.8872843,
            ],
        ),
    ];
    for (rpm, want) in cases {
        let modes = modes_at(&m, hydrorotor::units::RadPerS(rpm * PI / 30.0)).unwrap();
        for (md, w) in modes.iter().zip(want) {
            let rel = (md.eigenvalue_im_rad_s - w).abs() / w;
            assert!(
                rel < 1e-6,
                "{rpm} rpm: {} vs {w} (rel {rel:e})",
                md.eigenvalue_im_rad_s
            );
            // at rest on anisotropic supports every mode is planar (x or y): no whirl direction
            if rpm == 0.0 {
                assert_eq!(md.whirl, Whirl::Linear);
            }
        }
    }
}
