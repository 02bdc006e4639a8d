//! Rotor model files: the matrix form (schema of issue 6), the FE form, their equivalence, and
//! clear one-line errors for bad input.
use hydrorotor::rotor::modal::modes_at;
use hydrorotor::rotor::{load_rotor, rotor_from_toml_str, to_matrix_toml};
use std::path::Path;

fn example_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rotor-friswell-5-9-1.toml")
}

const TWO_DOF: &str = r#"
[rotor]
mass = [[2.0, 0.0], [0.0, 2.0]]
damping = [[10.0, 0.0], [0.0, 10.0]]
gyroscopic = [[0.0, 0.5], [-0.5, 0.0]]
stiffness = [[8e4, 0.0], [0.0, 8e4]]
bearing_jacobian = [[1.0, 0.0], [0.0, 1.0]]
unbalance_re = [1e-3, 0.0]
unbalance_im = [0.0, -1e-3]
"#;

#[test]
fn matrix_form_loads_exactly() {
    let m = rotor_from_toml_str(TWO_DOF, "two.toml").unwrap();
    assert_eq!(m.n_dof(), 2);
    assert_eq!(m.mass()[(1, 1)], 2.0);
    assert_eq!(m.unbalance()[1].im, -1e-3);
    // P(Ω) = D + Ω G, exactly (no speed tables in the matrix form)
    let p = m.damping_at(100.0);
    assert_eq!(p[(0, 1)], 50.0);
    assert_eq!(p[(1, 0)], -50.0);
    assert_eq!(p[(0, 0)], 10.0);
    assert_eq!(m.stiffness_at(100.0)[(0, 0)], 8e4);
    assert_eq!(m.dof_names, vec!["q0", "q1"]);
}

/// Writing the FE model in matrix form and reading it back reproduces every matrix bit for
/// bit (TOML floats round-trip), hence identical eigenvalues.
#[test]
fn fe_and_matrix_form_identical() {
    let fe = load_rotor(&example_path()).unwrap();
    let text = to_matrix_toml(&fe).unwrap();
    let mx = rotor_from_toml_str(&text, "export.toml").unwrap();
    assert_eq!(fe.n_dof(), 28);
    same_matrices(&fe, &mx);
    let w = 4000.0 * std::f64::consts::PI / 30.0;
    let a = modes_at(&fe, hydrorotor::units::RadPerS(w)).unwrap();
    let b = modes_at(&mx, hydrorotor::units::RadPerS(w)).unwrap();
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.eigenvalue_im_rad_s, y.eigenvalue_im_rad_s);
        assert_eq!(x.whirl, y.whirl);
    }
}

fn err_of(text: &str) -> String {
    let e = rotor_from_toml_str(text, "bad.toml").unwrap_err().to_string();
    assert!(!e.contains('\n'), "error must be one line: {e}");
    assert!(e.starts_with("bad.toml"), "error must name the file: {e}");
    e
}

#[test]
fn non_square_matrix_is_named() {
    let e = err_of(&TWO_DOF.replace(
        "stiffness = [[8e4, 0.0], [0.0, 8e4]]",
        "stiffness = [[8e4, 0.0, 1.0], [0.0, 8e4]]",
    ));
    assert!(
        e.contains("`stiffness`") && e.contains("row 0 has 3 entries"),
        "{e}"
    );
    let e = err_of(&TWO_DOF.replace(
        "bearing_jacobian = [[1.0, 0.0], [0.0, 1.0]]",
        "bearing_jacobian = [[1.0, 0.0]]",
    ));
    assert!(
        e.contains("`bearing_jacobian`") && e.contains("1 rows, expected 2"),
        "{e}"
    );
}

#[test]
fn non_symmetric_mass_is_named() {
    let e = err_of(&TWO_DOF.replace(
        "mass = [[2.0, 0.0], [0.0, 2.0]]",
        "mass = [[2.0, 0.1], [0.0, 2.0]]",
    ));
    assert!(
        e.contains("`mass`") && e.contains("not symmetric") && e.contains("0.1"),
        "{e}"
    );
    let e = err_of(&TWO_DOF.replace(
        "mass = [[2.0, 0.0], [0.0, 2.0]]",
        "mass = [[2.0, 0.0], [0.0, -2.0]]",
    ));
    assert!(e.contains("`mass`") && e.contains("positive definite"), "{e}");
}

#[test]
fn unknown_key_and_wrong_length() {
    let e = err_of(&TWO_DOF.replace("unbalance_re", "unbalanse_re"));
    assert!(e.contains("unbalanse_re"), "{e}");
    let e = err_of(&TWO_DOF.replace("unbalance_re = [1e-3, 0.0]", "unbalance_re = [1e-3]"));
    assert!(e.contains("unbalance_re") && e.contains("expected f = 2"), "{e}");
}

fn fe_text() -> String {
    std::fs::read_to_string(example_path()).unwrap()
}

#[test]
fn disk_on_missing_node_is_named() {
    let e = err_of(&fe_text().replace("node = 4\nwidth_m", "node = 9\nwidth_m"));
    assert!(
        e.contains("`[[disk]]` #2 (node 9)") && e.contains("nodes 0..=6"),
        "{e}"
    );
}

#[test]
fn zero_length_shaft_is_named() {
    let e = err_of(&fe_text().replace("length_m = 0.25", "length_m = 0.0"));
    assert!(
        e.contains("`[[shaft]]` #1") && e.contains("length_m") && e.contains("> 0"),
        "{e}"
    );
}

#[test]
fn other_fe_errors() {
    let e = err_of(&fe_text().replace("material = \"steel\"\ncount", "material = \"steal\"\ncount"));
    assert!(e.contains("material `steal` is not defined"), "{e}");
    let e = err_of(&fe_text().replace("actuator_node = 6", "actuator_node = 7"));
    assert!(e.contains("actuator_node") && e.contains("node 7"), "{e}");
    let e = err_of(&fe_text().replace("shear_modulus_pa = 81.2e9", ""));
    assert!(e.contains("exactly one of"), "{e}");
    let e = err_of(&fe_text().replace("magnitude_kg_m = 1e-4", "magnitude_kg_m = -1e-4"));
    assert!(
        e.contains("`[[unbalance]]` #1 (node 2)") && e.contains("magnitude_kg_m"),
        "{e}"
    );
    let e = err_of(&fe_text().replace(
        "node = 2\nwidth_m = 0.07",
        "node = 2\nmass_kg = 3.0\nwidth_m = 0.07",
    ));
    assert!(
        e.contains("`[[disk]]` #1 (node 2)") && e.contains("not both"),
        "{e}"
    );
    // negative direct stiffness is accepted (issue 16: magnetic bearings, seals); negative
    // direct damping is not
    assert!(rotor_from_toml_str(
        &fe_text().replacen("kxx_n_per_m = 1e6", "kxx_n_per_m = -1e6", 1),
        "neg.toml"
    )
    .is_ok());
    let e = err_of(&fe_text().replacen("kxx_n_per_m = 1e6", "kxx_n_per_m = 1e6\ncxx_n_s_per_m = -1.0", 1));
    assert!(
        e.contains("`[[bearing]]` #1 (node 0)") && e.contains(">= 0"),
        "{e}"
    );
    let e = err_of(&fe_text().replace("inner_diameter_m = 0.0", "inner_diameter_m = 0.06"));
    assert!(
        e.contains("`[[shaft]]` #1") && e.contains("inner_diameter_m"),
        "{e}"
    );
    let e = err_of("[something]\na = 1\n");
    assert!(e.contains("not a rotor model"), "{e}");
}

/// Speed-dependent bearing tables survive the matrix form (also after a reduction): Q(Ω)
/// and P(Ω) agree to 1e-12 relative at speeds inside and outside the table (the speeds pass
/// through Hz and back, which may change them by an ulp).
#[test]
fn speed_tables_round_trip_through_matrix_form() {
    use hydrorotor::rotor::reduction::ritz_reduce;
    let text = fe_text().replacen(
        "node = 0\nkxx_n_per_m = 1e6\nkyy_n_per_m = 1e6\n",
        "node = 0\nspeeds_hz = [0.0, 30.0, 90.0]\nkxx_n_per_m = [1e6, 1.3e6, 2e6]\nkyy_n_per_m = 1e6\ncxx_n_s_per_m = [0.0, 50.0, 80.0]\nkxy_n_per_m = [0.0, 1e5, 3e5]\n",
        1,
    );
    let fe = rotor_from_toml_str(&text, "table.toml").unwrap();
    let red = ritz_reduce(&fe, 10, hydrorotor::units::RadPerS(0.0))
        .unwrap()
        .model;
    for model in [fe, red] {
        assert_eq!(model.speed_terms.len(), 1);
        let back = rotor_from_toml_str(&to_matrix_toml(&model).unwrap(), "export.toml").unwrap();
        for speed_hz in [0.0, 12.5, 30.0, 77.0, 200.0] {
            let w = 2.0 * std::f64::consts::PI * speed_hz;
            for (a, b) in [
                (model.stiffness_at(w), back.stiffness_at(w)),
                (model.damping_at(w), back.damping_at(w)),
            ] {
                let scale = a.norm_max().max(1e-300);
                assert!((&a - &b).norm_max() <= 1e-12 * scale, "{speed_hz} Hz");
            }
        }
    }
}

/// A matrix file is parsed typed at once (read once, not twice); a field of the wrong type still
/// gets the error of the detection path, naming the file, the line and the field.
#[test]
fn wrong_type_in_a_matrix_file_names_the_line() {
    let e = err_of(&TWO_DOF.replace("mass = [[2.0, 0.0], [0.0, 2.0]]", "mass = \"heavy\""));
    assert!(
        e.starts_with("bad.toml:3:8:") && e.contains("mass = \"heavy\""),
        "{e}"
    );
}

/// The two-coordinate rotor with its matrices as entries (M's first diagonal entry split in
/// two to show that repeated positions are summed, D and G given as rows: forms mix).
const TWO_DOF_ENTRIES: &str = r#"
[rotor]
size = 2
damping = [[10.0, 0.0], [0.0, 10.0]]
gyroscopic = [[0.0, 0.5], [-0.5, 0.0]]
bearing_jacobian = [[1.0, 0.0], [0.0, 1.0]]
unbalance_re = [1e-3, 0.0]
unbalance_im = [0.0, -1e-3]
mass = { rows = [0, 1, 0], cols = [0, 1, 0], values = [1.5, 2.0, 0.5] }
stiffness = { rows = [0, 1], cols = [0, 1], values = [8e4, 8e4] }
"#;

fn same_matrices(a: &hydrorotor::rotor::RotorModel, b: &hydrorotor::rotor::RotorModel) {
    for (x, y) in [
        (&a.mass, &b.mass),
        (&a.damping, &b.damping),
        (&a.gyroscopic, &b.gyroscopic),
        (&a.stiffness, &b.stiffness),
        (&a.bearing_jacobian, &b.bearing_jacobian),
    ] {
        assert_eq!((x.nrows(), x.ncols()), (y.nrows(), y.ncols()));
        for i in 0..x.nrows() {
            for j in 0..x.ncols() {
                assert_eq!(x[(i, j)], y[(i, j)], "entry ({i}, {j})");
            }
        }
    }
    assert_eq!(a.unbalance, b.unbalance);
    assert_eq!(a.dof_names, b.dof_names);
}

/// Entries (summed where repeated) and rows give the same model, on the dense and on the
/// sparse path (which builds it without an f×f matrix).
#[test]
fn entries_form_equals_rows_form() {
    let rows = rotor_from_toml_str(TWO_DOF, "two.toml").unwrap();
    let entries = rotor_from_toml_str(TWO_DOF_ENTRIES, "two-entries.toml").unwrap();
    same_matrices(&rows, &entries);
    let f = hydrorotor::rotor::file::RotorFile::from_toml_str(TWO_DOF_ENTRIES, "two-entries.toml").unwrap();
    let sparse = f.to_sparse("two-entries.toml").unwrap().to_dense().unwrap();
    same_matrices(&rows, &sparse);
}

/// The FE example exported as entries (`rotor export`, committed as
/// examples/rotor-friswell-5-9-1-entries.toml) reads back bit for bit, through a fresh export
/// too, with speed tables (the ROSS-style rotor of tests/data).
#[test]
fn exported_entries_round_trip_bit_for_bit() {
    use hydrorotor::rotor::{load_rotor_sparse, to_matrix_entries_toml};
    let fe = load_rotor(&example_path()).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rotor-friswell-5-9-1-entries.toml");
    same_matrices(&fe, &load_rotor(&shipped).unwrap());
    let text = to_matrix_entries_toml(&load_rotor_sparse(&example_path()).unwrap()).unwrap();
    assert!(text.contains("size = 28"), "{}", &text[..200]);
    same_matrices(&fe, &rotor_from_toml_str(&text, "export.toml").unwrap());
    // with speed-dependent bearing tables
    let ross = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/ross-rotor-damped.toml");
    let a = load_rotor_sparse(&ross).unwrap();
    let back =
        hydrorotor::rotor::file::RotorFile::from_toml_str(&to_matrix_entries_toml(&a).unwrap(), "e.toml")
            .unwrap()
            .to_sparse("e.toml")
            .unwrap();
    assert!(!a.speed_terms.is_empty(), "the example needs speed tables");
    assert_eq!(a.speed_terms.len(), back.speed_terms.len());
    for (x, y) in a.speed_terms.iter().zip(&back.speed_terms) {
        assert_eq!((&x.name, &x.speeds_rad_s.len()), (&y.name, &y.speeds_rad_s.len()));
        assert_eq!((&x.stiffness, &x.damping), (&y.stiffness, &y.damping));
        for (u, v) in x.speeds_rad_s.iter().zip(&y.speeds_rad_s) {
            assert!(
                (u - v).abs() <= 4.0 * f64::EPSILON * u.abs(),
                "{u} vs {v} (Hz in the file)"
            );
        }
        assert_eq!(x.map.as_ref(), y.map.as_ref());
    }
    same_matrices(&a.to_dense().unwrap(), &back.to_dense().unwrap());
}

/// Every defect of the entries form is one line naming the file, the matrix, the entry and
/// the allowed range; a `size` too large for memory is refused before allocation.
#[test]
fn entries_form_errors_are_named() {
    let sparse_err = |text: &str| {
        let f = hydrorotor::rotor::file::RotorFile::from_toml_str(text, "bad.toml");
        let e = f
            .and_then(|f| f.to_sparse("bad.toml").map(|_| ()))
            .unwrap_err()
            .to_string();
        assert!(!e.contains('\n') && e.starts_with("bad.toml"), "{e}");
        e
    };
    let e = err_of(&TWO_DOF_ENTRIES.replace("size = 2\n", ""));
    assert!(e.contains("`size`") && e.contains("entries"), "{e}");
    let e = err_of(&TWO_DOF_ENTRIES.replace("size = 2", "size = 3"));
    assert!(
        e.contains("rotor matrix `damping`") && e.contains("expected 3"),
        "{e}"
    );
    let e = err_of(&TWO_DOF_ENTRIES.replace("rows = [0, 1], cols = [0, 1]", "rows = [0, 2], cols = [0, 1]"));
    assert!(
        e.contains("`stiffness`") && e.contains("entry 1 at (2, 1)") && e.contains("2×2"),
        "{e}"
    );
    let e = err_of(&TWO_DOF_ENTRIES.replace("values = [8e4, 8e4]", "values = [8e4]"));
    assert!(e.contains("`stiffness`") && e.contains("2, 2 and 1"), "{e}");
    let e = err_of(&TWO_DOF_ENTRIES.replace("values = [8e4, 8e4]", "values = [8e4, nan]"));
    assert!(e.contains("entry 1 at (1, 1) = NaN is not finite"), "{e}");
    let e = err_of(&TWO_DOF_ENTRIES.replace("values = [8e4, 8e4]", "vals = [8e4, 8e4]"));
    assert!(e.contains("vals"), "{e}");
    let e = err_of(&TWO_DOF_ENTRIES.replace("rows = [0, 1], cols = [0, 1]", "rows = [0, -1], cols = [0, 1]"));
    assert!(e.contains("-1"), "{e}");
    // an unsymmetric M on the sparse path (no f×f matrix)
    let e = sparse_err(&TWO_DOF_ENTRIES.replace(
        "rows = [0, 1, 0], cols = [0, 1, 0], values = [1.5, 2.0, 0.5]",
        "rows = [0, 1, 0], cols = [0, 1, 1], values = [2.0, 2.0, 0.5]",
    ));
    assert!(e.contains("`mass`") && e.contains("not symmetric"), "{e}");
    for huge in ["size = 1000000000000", "size = 4000000000"] {
        let text = TWO_DOF_ENTRIES
            .replace("size = 2", huge)
            .replace(
                "damping = [[10.0, 0.0], [0.0, 10.0]]",
                "damping = { rows = [], cols = [], values = [] }",
            )
            .replace(
                "gyroscopic = [[0.0, 0.5], [-0.5, 0.0]]",
                "gyroscopic = { rows = [], cols = [], values = [] }",
            );
        let e = sparse_err(&text);
        assert!(e.contains("memory") && e.contains("too large"), "{e}");
        let e = err_of(&text);
        assert!(e.contains("memory") && e.contains("too large"), "{e}");
    }
}
