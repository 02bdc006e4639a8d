//! ROSS 2.x rotor files: the three rotors in tests/data/ross were built and saved by ROSS
//! 2.3.0 itself (tools/compare/ross_generate.py), with ROSS's lateral eigenvalues and element matrices
//! next to them. Read as they are, they must give ROSS's modes.
//!
//! Tolerance 1e-8 relative to |λ| per mode: both sides solve the same 4-coordinate-per-node
//! quadratic eigenproblem with dense QR (backward error ~1e-15·‖A‖, ‖A‖ ≈ |λ_max|² / |λ|
//! spread ~1e4 here), so agreement far below 1e-8 is expected; a wrong element formula, shear
//! coefficient, taper, layer or bearing interpolation moves the modes by 1e-4 or more.
use hydrorotor::rotor::fe::FeRotorSpec;
use hydrorotor::rotor::file::RotorFile;
use hydrorotor::rotor::modal::modes_at;
use hydrorotor::rotor::ross::{ross_bearing_toml, RossBearingTable};
use hydrorotor::rotor::{load_rotor, load_rotor_noted};
use hydrorotor::units::RadPerS;
use std::path::Path;

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ross")
        .join(name)
}

fn json(name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(data(name)).unwrap()).unwrap()
}

fn check_modes(rotor: &str) {
    let model = load_rotor(&data(&format!("{rotor}.toml"))).unwrap();
    let want = json(&format!("{rotor}.modes.json"));
    let speeds = want["speeds_rad_s"].as_array().unwrap();
    let mut worst = 0.0f64;
    for (k, w) in speeds.iter().enumerate() {
        let w = w.as_f64().unwrap();
        let ross = want["modes"][k].as_array().unwrap();
        let ours = modes_at(&model, RadPerS(w)).unwrap();
        assert_eq!(ours.len(), ross.len(), "{rotor} at {w} rad/s: number of modes");
        for (m, r) in ours.iter().zip(ross) {
            let (re, im) = (r[0].as_f64().unwrap(), r[1].as_f64().unwrap());
            let err = ((m.eigenvalue_re - re).powi(2) + (m.eigenvalue_im_rad_s - im).powi(2)).sqrt()
                / (re * re + im * im).sqrt();
            worst = worst.max(err);
            assert!(
                err < 1e-8,
                "{rotor} at {w} rad/s: λ = {} + {}i, ROSS {re} + {im}i (rel. error {err:.2e})",
                m.eigenvalue_re,
                m.eigenvalue_im_rad_s
            );
        }
    }
    eprintln!("{rotor}: worst relative eigenvalue error vs ROSS {worst:.2e}");
}

/// The sparse path (shift-invert Krylov–Schur on the sparse assembly of the same file) gives
/// the lowest modes of ROSS too.
fn check_sparse_modes(rotor: &str, n: usize) {
    use hydrorotor::rotor::sparse_modal::{modes_sparse, ModeTarget};
    let model = hydrorotor::rotor::load_rotor_sparse(&data(&format!("{rotor}.toml"))).unwrap();
    let want = json(&format!("{rotor}.modes.json"));
    let mut worst = 0.0f64;
    for (k, w) in want["speeds_rad_s"].as_array().unwrap().iter().enumerate() {
        let w = w.as_f64().unwrap();
        let ross = want["modes"][k].as_array().unwrap();
        let ours = modes_sparse(&model, RadPerS(w), n, ModeTarget::Lowest).unwrap();
        assert_eq!(ours.len(), n);
        for m in &ours {
            // the nearest ROSS eigenvalue (the sparse path orders by |λ|, ROSS by Im λ)
            let err = ross
                .iter()
                .map(|r| {
                    let (re, im) = (r[0].as_f64().unwrap(), r[1].as_f64().unwrap());
                    ((m.eigenvalue_re - re).powi(2) + (m.eigenvalue_im_rad_s - im).powi(2)).sqrt()
                        / (re * re + im * im).sqrt()
                })
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(err);
            assert!(
                err < 1e-8,
                "{rotor} sparse at {w} rad/s: λ = {} + {}i (rel. error {err:.2e})",
                m.eigenvalue_re,
                m.eigenvalue_im_rad_s
            );
        }
    }
    eprintln!("{rotor}: sparse path, {n} lowest modes: worst relative error vs ROSS {worst:.2e}");
}

#[test]
fn sparse_path_gives_ross_modes() {
    for r in ["rotor_example", "rotor_damped", "rotor_tapered"] {
        check_sparse_modes(r, 8);
    }
}

#[test]
fn rotor_example_gives_ross_modes() {
    check_modes("rotor_example");
}

/// Damped bearings with 2- and 3-row frequency tables (ROSS's linear and quadratic
/// interpolation, extrapolated above 1500 rad/s is not needed: speeds ≤ 1200 rad/s) and a seal
/// with negative direct stiffness and cross-coupling.
#[test]
fn damped_rotor_gives_ross_modes() {
    check_modes("rotor_damped");
}

/// Hollow tapered elements, a layered span, each element flag (no shear, no rotary inertia,
/// no gyroscopic, Hutchinson's κ), a disk from geometry, cross-coupled bearings.
#[test]
fn tapered_rotor_gives_ross_modes() {
    check_modes("rotor_tapered");
}

/// Each shaft element of the tapered rotor against ROSS's own lateral 8×8 matrices: the
/// quadrature is exact for these polynomials, so only rounding remains (1e-12 of the
/// matrix's largest entry).
#[test]
fn shaft_elements_match_ross_matrices() {
    let text = std::fs::read_to_string(data("rotor_tapered.toml")).unwrap();
    let RotorFile::Ross(import) = RotorFile::from_toml_str(&text, "rotor_tapered.toml").unwrap() else {
        panic!("not detected as a ROSS file");
    };
    let spec: &FeRotorSpec = &import.spec;
    let els = spec.placed_elements().unwrap();
    let want = json("elements.json");
    let want = want["elements"].as_array().unwrap();
    assert_eq!(els.len(), want.len());
    // ROSS lists them sorted by n, as the reader does (stable: the layer order is the file's,
    // sorted by tag, which is the same here).
    for ((_, el), w) in els.iter().zip(want) {
        let m = el.matrices();
        for (name, ours) in [
            ("mass", &m.mass),
            ("stiffness", &m.stiffness),
            ("gyroscopic", &m.gyroscopic),
        ] {
            let r = w[name].as_array().unwrap();
            let scale = ours.norm_max().max(1e-300);
            for i in 0..8 {
                for j in 0..8 {
                    let v = r[i][j].as_f64().unwrap();
                    assert!(
                        (ours[(i, j)] - v).abs() <= 1e-12 * scale,
                        "{} {name}[{i}][{j}] = {} vs ROSS {v}",
                        w["tag"],
                        ours[(i, j)]
                    );
                }
            }
        }
    }
}

#[test]
fn notes_say_what_the_reader_decided() {
    let (_, notes) = load_rotor_noted(&data("rotor_damped.toml")).unwrap();
    let all = notes.join("\n");
    assert!(all.contains("ROSS rotor (ross_version = 2.3.0)"), "{all}");
    assert!(all.contains("actuator on node 0"), "{all}");
    assert!(
        all.contains("2-row table is interpolated as ROSS does (linear"),
        "{all}"
    );
    assert!(
        all.contains("3-row table is interpolated as ROSS does (quadratic"),
        "{all}"
    );
    assert!(all.contains("negative direct stiffness"), "{all}");
}

fn edited(from: &str, f: impl Fn(&mut toml::Table)) -> hydrorotor::Result<hydrorotor::rotor::RotorModel> {
    let text = std::fs::read_to_string(data(from)).unwrap();
    let mut t: toml::Table = toml::from_str(&text).unwrap();
    f(&mut t);
    hydrorotor::rotor::rotor_from_toml_str(&toml::to_string(&t).unwrap(), "edited.toml")
}

fn element<'a>(t: &'a mut toml::Table, key: &str) -> &'a mut toml::Table {
    t.get_mut(key).unwrap().as_table_mut().unwrap()
}

#[test]
fn refuses_what_it_cannot_express_naming_the_element() {
    type Edit = Box<dyn Fn(&mut toml::Table)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "link",
            Box::new(|t| {
                element(t, "BearingElement_Bearing 0").insert("n_link".into(), 7.into());
            }),
            "`BearingElement_Bearing 0`: has `n_link`",
        ),
        (
            "magnetic",
            Box::new(|t| {
                let b = t.remove("BearingElement_Bearing 1").unwrap();
                t.insert("MagneticBearingElement_Mag 0".into(), b);
            }),
            "`MagneticBearingElement_Mag 0`: is a magnetic bearing",
        ),
        (
            "torque",
            Box::new(|t| {
                element(t, "ShaftElement_Shaft Element 3").insert("torque".into(), 10.0.into());
            }),
            "`ShaftElement_Shaft Element 3`: `torque` = 10",
        ),
        (
            "gear",
            Box::new(|t| {
                let b = t.remove("DiskElement_Disk 0").unwrap();
                t.insert("GearElement_G".into(), b);
            }),
            "`GearElement_G`: GearElement links",
        ),
        (
            "varying mass",
            Box::new(|t| {
                let b = element(t, "BearingElement_Bearing 1");
                b.insert("mxx".into(), toml::Value::try_from(vec![0.0, 1.0, 2.0]).unwrap());
            }),
            "`mxx` varies with frequency ([0] = 0, [1] = 1)",
        ),
        (
            "gap",
            Box::new(|t| {
                element(t, "ShaftElement_Shaft Element 5").insert("n".into(), 7.into());
            }),
            "without gaps",
        ),
        // Bad numbers are named by ROSS's element and field, not by the FE form's keys.
        (
            "negative length",
            Box::new(|t| {
                element(t, "ShaftElement_Shaft Element 2").insert("L".into(), (-0.25).into());
            }),
            "`ShaftElement_Shaft Element 2`: `L` = -0.25 must be > 0",
        ),
        (
            "bore too large",
            Box::new(|t| {
                element(t, "ShaftElement_Shaft Element 1").insert("idr".into(), 0.05.into());
            }),
            "`ShaftElement_Shaft Element 1`: `idr` = 0.05 must be less than `odr` = 0.05",
        ),
        (
            "material",
            Box::new(|t| {
                let s = element(t, "ShaftElement_Shaft Element 0");
                let toml::Value::Table(m) = s.get_mut("material").unwrap() else {
                    panic!()
                };
                m.insert("E".into(), f64::INFINITY.into());
            }),
            "`ShaftElement_Shaft Element 0` `material`: `E` = inf must be finite",
        ),
        (
            "huge table entry",
            Box::new(|t| {
                let b = element(t, "BearingElement_Bearing 1");
                b.insert(
                    "kyy".into(),
                    toml::Value::try_from(vec![1e6, 1e300, 1e6]).unwrap(),
                );
            }),
            "`BearingElement_Bearing 1`: `kyy`[1] = 1e300 must be finite",
        ),
        (
            "kxx missing",
            Box::new(|t| {
                element(t, "BearingElement_Bearing 0").remove("kxx");
            }),
            "`BearingElement_Bearing 0`: `kxx` is missing",
        ),
        (
            "negative damping",
            Box::new(|t| {
                let b = element(t, "BearingElement_Bearing 0");
                b.insert("cyy".into(), toml::Value::try_from(vec![600.0, -1.0]).unwrap());
            }),
            "`BearingElement_Bearing 0`: `cyy`[1] = -1: direct damping must be >= 0",
        ),
        (
            "disk off the shaft",
            Box::new(|t| {
                element(t, "DiskElement_Disk 1").insert("n".into(), 40.into());
            }),
            "`DiskElement_Disk 1`: `n` = 40 is beyond the shaft (nodes 0..=6)",
        ),
        (
            "frequency order",
            Box::new(|t| {
                let b = element(t, "BearingElement_Bearing 1");
                b.insert(
                    "frequency".into(),
                    toml::Value::try_from(vec![0.0, 1600.0, 800.0]).unwrap(),
                );
            }),
            "`frequency` must be strictly increasing: [1] = 1600, [2] = 800 (rad/s)",
        ),
    ];
    for (what, f, want) in cases {
        let e = edited("rotor_damped.toml", f).unwrap_err().to_string();
        assert!(e.contains(want), "{what}: {e}");
        assert!(e.starts_with("edited.toml"), "{what}: {e}");
    }
}

/// `[_hydrorotor]` (ignored by ROSS) picks the actuator node and the table rule; linear
/// interpolation moves the modes at a speed between the rows of the 3-row table (quadratic
/// ≠ linear there), ROSS's rule gives ROSS's numbers.
#[test]
fn options_table_chooses_actuator_and_interpolation() {
    let m = edited("rotor_damped.toml", |t| {
        let mut o = toml::Table::new();
        o.insert("actuator_node".into(), 6.into());
        o.insert("interpolation".into(), "linear".into());
        t.insert("_hydrorotor".into(), o.into());
    })
    .unwrap();
    assert_eq!(m.bearing_jacobian[(0, 24)], 1.0);
    let ross = load_rotor(&data("rotor_damped.toml")).unwrap();
    let (a, b) = (
        modes_at(&m, RadPerS(1200.0)).unwrap(),
        modes_at(&ross, RadPerS(1200.0)).unwrap(),
    );
    let rel = (a[0].eigenvalue_im_rad_s - b[0].eigenvalue_im_rad_s).abs() / b[0].eigenvalue_im_rad_s;
    assert!(rel > 1e-5, "linear and ROSS interpolation should differ: {rel:e}");
    let notes = m.table_notes(&[0.0, 2000.0]);
    assert_eq!(notes.len(), 2, "{notes:?}");
    assert!(notes[0].contains("held at the end rows"), "{notes:?}");
    let notes = ross.table_notes(&[0.0, 2000.0]);
    assert!(notes[0].contains("extrapolated"), "{notes:?}");
    assert!(ross.table_notes(&[0.0, 1000.0]).is_empty());
}

#[test]
fn bearing_block_is_a_ross_bearing_element() {
    let t = RossBearingTable {
        tag: "actuator".into(),
        node: 3,
        freqs_hz: vec![10.0, 20.0],
        stiffness_n_per_m: vec![[1e6, 2.0, 3.0, 4e6], [5e6, 0.1, 0.2, 6e6]],
        damping_n_s_per_m: vec![[10.0, 0.0, 0.0, 20.0], [30.0, 1e-3, 0.0, 40.0]],
    };
    let text = ross_bearing_toml(&t).unwrap();
    let v: toml::Table = toml::from_str(&text).unwrap();
    let b = v["BearingElement_actuator"].as_table().unwrap();
    assert_eq!(b["n"].as_integer(), Some(3));
    let f = b["frequency"].as_array().unwrap();
    assert!((f[1].as_float().unwrap() - 40.0 * std::f64::consts::PI).abs() < 1e-12);
    assert_eq!(b["kyx"].as_array().unwrap()[1].as_float(), Some(0.2));
    assert_eq!(b["cxy"].as_array().unwrap()[1].as_float(), Some(1e-3));
    let bad = RossBearingTable {
        freqs_hz: vec![1.0],
        ..t
    };
    assert!(ross_bearing_toml(&bad).is_err());
}
