// The bodies of the fuzz targets, shared with the stable harness test
// (tests/fuzz_readers.rs includes this file), so they keep compiling in the normal suite.
// Each reader must return Ok or Err for any bytes — never panic — and an error message must be
// one line of bounded length.

/// Every TOML reader of the project on `data` (as UTF-8, lossy).
pub fn toml_readers(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let origin = "<fuzz>";
    let check = |r: Result<(), hydrorotor::Error>| {
        if let Err(e) = r {
            let m = e.to_string();
            assert!(!m.contains('\n'), "multi-line message: {m:?}");
        }
    };
    check(hydrorotor::actuator::ActuatorParams::from_toml_str(&text, origin).map(|_| ()));
    check(hydrorotor::actuator::nonlinear::SimFile::from_toml_str(&text, origin).map(|_| ()));
    check(hydrorotor::actuator::membrane::MembraneDesign::from_toml_str(&text, origin).map(|_| ()));
    // The rotor reader: the sparse assembly carries all of the file's validation (O(N)); the
    // dense model only for small rotors (examples/rotor-uniform-2000.toml would allocate
    // 2 GB per mutation: 400 rounds ran for more than 10 minutes).
    check(
        hydrorotor::rotor::file::RotorFile::from_toml_str(&text, origin).and_then(|f| {
            let sparse = f.to_sparse(origin)?;
            if sparse.n_dof() <= 2000 {
                f.to_model(origin)?;
            }
            Ok(())
        }),
    );
}

/// The CSV reader on `data`, asking for two columns.
pub fn csv_reader(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match hydrorotor::io::csv_table::parse_csv_columns(&text, "<fuzz>", &["t_s", "x_m"]) {
        Ok(cols) => {
            assert_eq!(cols.len(), 2);
            assert_eq!(cols[0].len(), cols[1].len());
            assert!(cols.iter().flatten().all(|v| v.is_finite()));
        }
        Err(e) => {
            let m = e.to_string();
            assert!(!m.contains('\n'), "multi-line message: {m:?}");
        }
    }
}
