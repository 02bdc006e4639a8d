//! Python bindings of hydrorotor (module `hydrorotor._hydrorotor`; the public Python API is the
//! package `hydrorotor`, which wraps these in plain Python where that reads better).
//!
//! Every function calls the same library function as the CLI command it mirrors, with the same
//! defaults, and returns the CLI's columns (tables as dicts of numpy arrays) or its JSON keys
//! (JSON text, decoded on the Python side). Library errors raise `ValueError` with the library's
//! one-line message. Long calls release the GIL.

use faer::Mat;
use hydrorotor::actuator::nonlinear::{NonlinearParams, SimFile};
use hydrorotor::actuator::{ActuatorParams, BodeRoute, ModelKind};
use hydrorotor::io::CsvTable;
use hydrorotor::progress::NoProgress;
use hydrorotor::rotor::RotorModel;
use hydrorotor::system::coupled::OutputRow;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::Path;

fn err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string().replace('\n', " "))
}

type PyRes<T> = PyResult<T>;

/// A CSV table as `(header, rows × columns array)`.
fn table_out<'py>(py: Python<'py>, t: &CsvTable) -> PyRes<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (j, name) in t.header.iter().enumerate() {
        let col: Vec<f64> = t.rows.iter().map(|r| r[j]).collect();
        d.set_item(name, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

fn mat_out<'py>(py: Python<'py>, m: &Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect();
    if m.nrows() == 0 || m.ncols() == 0 {
        return PyArray2::zeros(py, [m.nrows(), m.ncols()], false);
    }
    PyArray2::from_vec2(py, &rows).expect("rectangular")
}

fn mat_in(a: &PyReadonlyArray2<f64>) -> Mat<f64> {
    let v = a.as_array();
    Mat::from_fn(v.nrows(), v.ncols(), |i, j| v[(i, j)])
}

fn vec_in(a: &PyReadonlyArray1<f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

fn model_kind(s: &str) -> PyRes<ModelKind> {
    match s {
        "full" => Ok(ModelKind::Full),
        "simplified" => Ok(ModelKind::Simplified),
        other => Err(err(format!(
            "model: `{other}` is not an actuator model; use full or simplified"
        ))),
    }
}

// ---------------------------------------------------------------------------------------------
// Actuator
// ---------------------------------------------------------------------------------------------

/// The actuator (paper §3, eq. 1–21): parameters of one axis and, for nonlinear simulation,
/// the `[nonlinear]` table (or none: the documented assumed defaults).
#[pyclass(name = "Actuator", module = "hydrorotor._hydrorotor", from_py_object)]
#[derive(Clone)]
struct PyActuator {
    p: ActuatorParams,
    nl: Option<NonlinearParams>,
}

#[pymethods]
impl PyActuator {
    /// The paper's Fig. 6 data.
    #[staticmethod]
    fn fig6() -> Self {
        PyActuator {
            p: ActuatorParams::paper_fig6(),
            nl: None,
        }
    }

    /// Read an actuator TOML file (`[actuator]`, optional `[nonlinear]`), as every CLI command
    /// taking `--params`/`--actuator` does.
    #[staticmethod]
    fn from_toml(path: &str) -> PyRes<Self> {
        let f = SimFile::load(Path::new(path)).map_err(err)?;
        Ok(PyActuator {
            p: f.actuator,
            nl: f.nonlinear,
        })
    }

    /// From TOML text (as written by `to_toml`).
    #[staticmethod]
    fn from_toml_str(text: &str) -> PyRes<Self> {
        let f: SimFile = hydrorotor::io::from_toml_str(text, "<string>").map_err(err)?;
        f.actuator.validate().map_err(err)?;
        Ok(PyActuator {
            p: f.actuator,
            nl: f.nonlinear,
        })
    }

    /// From keyword values: the Fig. 6 data with the given fields replaced (TOML field names,
    /// SI units, e.g. `c_l_n_per_m=1.7e6`).
    #[staticmethod]
    #[pyo3(signature = (**fields))]
    fn with_fields(fields: Option<&Bound<'_, PyDict>>) -> PyRes<Self> {
        let mut p = ActuatorParams::paper_fig6();
        if let Some(f) = fields {
            for (k, v) in f.iter() {
                let k: String = k.extract()?;
                let v: f64 = v.extract()?;
                let slot = match k.as_str() {
                    "xi_v" => &mut p.xi_v,
                    "omega_v_rad_s" => &mut p.omega_v_rad_s,
                    "k_pq_m5_per_n_s" => &mut p.k_pq_m5_per_n_s,
                    "k_v_m3_per_v_s" => &mut p.k_v_m3_per_v_s,
                    "a_star_m2" => &mut p.a_star_m2,
                    "k_star_m5_per_n" => &mut p.k_star_m5_per_n,
                    "c_l_n_per_m" => &mut p.c_l_n_per_m,
                    "mass_kg" => &mut p.mass_kg,
                    "u_v0_v" => &mut p.u_v0_v,
                    other => {
                        return Err(err(format!(
                            "`{other}` is not an actuator field; use xi_v, omega_v_rad_s, \
                             k_pq_m5_per_n_s, k_v_m3_per_v_s, a_star_m2, k_star_m5_per_n, \
                             c_l_n_per_m, mass_kg, u_v0_v"
                        )))
                    }
                };
                *slot = v;
            }
        }
        p.validate().map_err(err)?;
        Ok(PyActuator { p, nl: None })
    }

    /// The parameters as TOML text (`[actuator]`, and `[nonlinear]` when set).
    fn to_toml(&self) -> PyRes<String> {
        let f = SimFile {
            actuator: self.p,
            nonlinear: self.nl,
        };
        hydrorotor::io::to_toml_string(&f).map_err(err)
    }

    /// The parameters as a dict (TOML field names, SI).
    fn params(&self) -> PyRes<String> {
        serde_json::to_string(&self.p).map_err(err)
    }

    /// Derived constants (the keys of `actuator info --json`), as JSON text.
    fn info_json(&self) -> PyRes<String> {
        serde_json::to_string(&self.p.derived()).map_err(err)
    }

    /// Frequency response (the columns of `actuator bode`).
    #[pyo3(signature = (freqs_hz, model = "full"))]
    fn bode<'py>(
        &self,
        py: Python<'py>,
        freqs_hz: PyReadonlyArray1<'py, f64>,
        model: &str,
    ) -> PyRes<Bound<'py, PyDict>> {
        let kind = model_kind(model)?;
        let f = vec_in(&freqs_hz);
        let p = self.p;
        let t = py
            .detach(|| hydrorotor::actuator::bode(&p, kind, BodeRoute::StateSpace, &f))
            .map_err(err)?;
        table_out(py, &t.to_csv())
    }

    /// The state space (A, B, C, D) of `actuator ss` (continuous, or ZOH at `sample_rate_hz`),
    /// and its input, output and state names.
    #[pyo3(signature = (model = "full", sample_rate_hz = None))]
    fn state_space<'py>(
        &self,
        py: Python<'py>,
        model: &str,
        sample_rate_hz: Option<f64>,
    ) -> PyRes<Bound<'py, PyDict>> {
        let sys = hydrorotor::actuator::actuator_state_space(&self.p, model_kind(model)?).map_err(err)?;
        ss_out(py, &sys, sample_rate_hz)
    }

    /// Time-domain run (the columns of `actuator simulate`) and the validity report (JSON).
    #[pyo3(signature = (input, amplitude_v = None, freq_hz = None, f0_hz = None, f1_hz = None,
        sweep = "linear", duration_s = None, sample_hz = 10000.0, seed = 1, rtol = 1e-8,
        model = "nonlinear", t_s = None, u_v = None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        input: &str,
        amplitude_v: Option<f64>,
        freq_hz: Option<f64>,
        f0_hz: Option<f64>,
        f1_hz: Option<f64>,
        sweep: &str,
        duration_s: Option<f64>,
        sample_hz: f64,
        seed: u64,
        rtol: f64,
        model: &str,
        t_s: Option<PyReadonlyArray1<'py, f64>>,
        u_v: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyRes<(Bound<'py, PyDict>, String)> {
        use hydrorotor::sim::{simulate_actuator, BandLimitedNoise, SampledSignal, Signal, Sweep};
        let sim_model: hydrorotor::sim::SimModel = model.parse().map_err(err)?;
        let nl = self.nl.unwrap_or_else(NonlinearParams::assumed_defaults);
        let amplitude = amplitude_v.unwrap_or(self.p.u_v0_v);
        hydrorotor::error::require_positive("sample_hz", sample_hz).map_err(err)?;
        let need =
            |v: Option<f64>, name: &str| v.ok_or_else(|| err(format!("{name}: required for input {input}")));
        let (signal, duration) = match input {
            "samples" => {
                let (t, u) = match (t_s, u_v) {
                    (Some(t), Some(u)) => (vec_in(&t), vec_in(&u)),
                    _ => return Err(err("input samples: give t_s and u_v arrays")),
                };
                let s = SampledSignal::new(t, u, "t_s/u_v").map_err(err)?;
                let (t0, t1) = s.time_range_s();
                if t0 > 0.0 {
                    return Err(err(format!("t_s starts at {t0} s; it must start at or before 0")));
                }
                let d = duration_s.unwrap_or(t1);
                hydrorotor::error::require_positive("duration_s", d).map_err(err)?;
                if d > t1 {
                    return Err(err(format!("duration_s {d} s is beyond the end of t_s ({t1} s)")));
                }
                (Signal::Samples(s), d)
            }
            _ => {
                let d = duration_s.unwrap_or(0.5);
                hydrorotor::error::require_positive("duration_s", d).map_err(err)?;
                let s = match input {
                    "step" => Signal::step(amplitude),
                    "sine" => Signal::sine(amplitude, need(freq_hz, "freq_hz")?),
                    "chirp" => Signal::chirp(
                        amplitude,
                        need(f0_hz, "f0_hz")?,
                        need(f1_hz, "f1_hz")?,
                        d,
                        match sweep {
                            "linear" => Sweep::Linear,
                            "log" => Sweep::Log,
                            o => return Err(err(format!("sweep: `{o}`; use linear or log"))),
                        },
                    ),
                    "noise" => {
                        BandLimitedNoise::new(amplitude, freq_hz.unwrap_or(500.0), d, seed).map(Signal::Noise)
                    }
                    o => {
                        return Err(err(format!(
                            "input: `{o}` is not a signal; use step, sine, chirp, noise or samples"
                        )))
                    }
                }
                .map_err(err)?;
                (s, d)
            }
        };
        let n = (duration * sample_hz).ceil();
        if n > 5e7 {
            return Err(err(format!(
                "sample_hz: {n:e} samples (duration × sample rate) is too many; at most 5e7"
            )));
        }
        let n = (n as usize).max(1);
        let t: Vec<f64> = (0..=n).map(|k| duration * k as f64 / n as f64).collect();
        let p = self.p;
        let r = py
            .detach(|| simulate_actuator(&p, &nl, sim_model, &signal, &t, rtol, &NoProgress))
            .map_err(err)?;
        let report = serde_json::to_string(&r.report).map_err(err)?;
        Ok((table_out(py, &r.table)?, report))
    }

    fn __repr__(&self) -> String {
        format!(
            "Actuator(c_l_n_per_m={:e}, k_pq_m5_per_n_s={:e}, k_v_m3_per_v_s={:e}, k_star_m5_per_n={:e}, a_star_m2={:e}, mass_kg={})",
            self.p.c_l_n_per_m,
            self.p.k_pq_m5_per_n_s,
            self.p.k_v_m3_per_v_s,
            self.p.k_star_m5_per_n,
            self.p.a_star_m2,
            self.p.mass_kg
        )
    }

    fn __getstate__(&self) -> PyRes<String> {
        self.to_toml()
    }

    fn __setstate__(&mut self, state: &str) -> PyRes<()> {
        *self = Self::from_toml_str(state)?;
        Ok(())
    }

    fn __getnewargs__(&self) -> () {}

    #[new]
    fn py_new() -> Self {
        Self::fig6()
    }
}

fn ss_out<'py>(
    py: Python<'py>,
    sys: &hydrorotor::lti::StateSpace,
    sample_rate_hz: Option<f64>,
) -> PyRes<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match sample_rate_hz {
        None => {
            d.set_item("a", mat_out(py, &sys.a))?;
            d.set_item("b", mat_out(py, &sys.b))?;
            d.set_item("c", mat_out(py, &sys.c))?;
            d.set_item("d", mat_out(py, &sys.d))?;
            d.set_item("dt", 0.0)?;
        }
        Some(fs) => {
            hydrorotor::error::require_positive("sample_rate_hz", fs).map_err(err)?;
            let z = hydrorotor::lti::discrete::zoh(sys, 1.0 / fs).map_err(err)?;
            d.set_item("a", mat_out(py, &z.phi))?;
            d.set_item("b", mat_out(py, &z.gamma))?;
            d.set_item("c", mat_out(py, &z.c))?;
            d.set_item("d", mat_out(py, &z.d))?;
            d.set_item("dt", 1.0 / fs)?;
        }
    }
    d.set_item("inputs", sys.input_names.clone())?;
    d.set_item("outputs", sys.output_names.clone())?;
    d.set_item("states", sys.state_names.clone())?;
    Ok(d)
}

// ---------------------------------------------------------------------------------------------
// Rotor
// ---------------------------------------------------------------------------------------------

/// A rotor model (eq. 22): M, D, G, K, J_L, unbalance, coordinate names, speed-dependent
/// bearing terms; with the known physical output rows of the built-in example.
#[pyclass(name = "Rotor", module = "hydrorotor._hydrorotor", from_py_object)]
#[derive(Clone)]
struct PyRotor {
    model: RotorModel,
    known: Vec<OutputRow>,
    source: String,
}

fn parse_speeds_rad(speed_hz: f64) -> PyRes<f64> {
    hydrorotor::error::require_non_negative("speed_hz", speed_hz).map_err(err)?;
    Ok(std::f64::consts::TAU * speed_hz)
}

#[pymethods]
impl PyRotor {
    /// Read any rotor file the CLI reads (FE form, matrix form, ROSS TOML where supported), or
    /// `example` / `example-full` (the built-in rotor of Fig. 9).
    #[staticmethod]
    fn from_file(path: &str) -> PyRes<Self> {
        let ex = match path {
            "example" => hydrorotor::system::example::default_rotor_two_mode().map_err(err)?,
            "example-full" => hydrorotor::system::example::default_rotor_full(),
            p => hydrorotor::system::example::ExampleRotor {
                rotor: hydrorotor::rotor::load_rotor(Path::new(p)).map_err(err)?,
                runner: Vec::new(),
            },
        };
        Ok(PyRotor {
            model: ex.rotor,
            known: ex.runner,
            source: path.to_string(),
        })
    }

    /// From arrays: M, D, G (per rad/s of spin), K (f×f), J_L (2×f); unbalance real and
    /// imaginary parts (kg·m, f entries; zero when absent); coordinate names (`q0…` when absent).
    #[staticmethod]
    #[pyo3(signature = (m, d, g, k, j_l, unbalance_re = None, unbalance_im = None, dof_names = None))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays(
        m: PyReadonlyArray2<'_, f64>,
        d: PyReadonlyArray2<'_, f64>,
        g: PyReadonlyArray2<'_, f64>,
        k: PyReadonlyArray2<'_, f64>,
        j_l: PyReadonlyArray2<'_, f64>,
        unbalance_re: Option<PyReadonlyArray1<'_, f64>>,
        unbalance_im: Option<PyReadonlyArray1<'_, f64>>,
        dof_names: Option<Vec<String>>,
    ) -> PyRes<Self> {
        let m = mat_in(&m);
        let f = m.nrows();
        let re = unbalance_re.map(|a| vec_in(&a)).unwrap_or_else(|| vec![0.0; f]);
        let im = unbalance_im.map(|a| vec_in(&a)).unwrap_or_else(|| vec![0.0; f]);
        if re.len() != f || im.len() != f {
            return Err(err(format!(
                "unbalance: {} / {} entries for {f} coordinates",
                re.len(),
                im.len()
            )));
        }
        let u = re
            .iter()
            .zip(&im)
            .map(|(&a, &b)| num_complex::Complex64::new(a, b))
            .collect();
        let names = dof_names.unwrap_or_else(|| (0..f).map(|i| format!("q{i}")).collect());
        let model =
            RotorModel::new(m, mat_in(&d), mat_in(&g), mat_in(&k), mat_in(&j_l), u, names).map_err(err)?;
        Ok(PyRotor {
            model,
            known: Vec::new(),
            source: "arrays".into(),
        })
    }

    /// Number of generalised coordinates.
    #[getter]
    fn n_dof(&self) -> usize {
        self.model.n_dof()
    }

    /// Coordinate names.
    #[getter]
    fn dof_names(&self) -> Vec<String> {
        self.model.dof_names.clone()
    }

    /// The matrices at `speed_hz` (M, D(Ω) including bearing tables, G, K(Ω), J_L).
    #[pyo3(signature = (speed_hz = 0.0))]
    fn matrices<'py>(&self, py: Python<'py>, speed_hz: f64) -> PyRes<Bound<'py, PyDict>> {
        let w = parse_speeds_rad(speed_hz)?;
        let d = PyDict::new(py);
        d.set_item("m", mat_out(py, self.model.mass()))?;
        d.set_item("d", mat_out(py, &self.model.damping_at(w)))?;
        d.set_item("g", mat_out(py, &self.model.gyroscopic))?;
        d.set_item("k", mat_out(py, &self.model.stiffness_at(w)))?;
        d.set_item("j_l", mat_out(py, self.model.bearing_jacobian()))?;
        Ok(d)
    }

    /// Damped modes at `speed_hz` (`rotor modal --json`), as JSON text.
    #[pyo3(signature = (speed_hz = 0.0, modes = 10))]
    fn modal_json(&self, py: Python<'_>, speed_hz: f64, modes: usize) -> PyRes<String> {
        parse_speeds_rad(speed_hz)?;
        let model = &self.model;
        let mut ms = py
            .detach(|| hydrorotor::rotor::modal::modes_at(model, hydrorotor::units::Hz(speed_hz)))
            .map_err(err)?;
        ms.truncate(modes);
        let list: Vec<serde_json::Value> = ms
            .iter()
            .map(|m| {
                let mut v = serde_json::to_value(m).unwrap_or_default();
                v["shape_re"] = m.shape.iter().map(|c| c.re).collect();
                v["shape_im"] = m.shape.iter().map(|c| c.im).collect();
                v
            })
            .collect();
        let v = serde_json::json!({
            "speed_hz": speed_hz,
            "n_dof": model.n_dof(),
            "dof_names": model.dof_names,
            "modes": list,
        });
        serde_json::to_string(&v).map_err(err)
    }

    /// Campbell diagram: the CSV text of `rotor campbell` (its `whirl` column is text) and the
    /// critical speeds refined on the exact eigenvalues (JSON).
    #[pyo3(signature = (speeds_hz, modes = 6))]
    fn campbell(
        &self,
        py: Python<'_>,
        speeds_hz: PyReadonlyArray1<'_, f64>,
        modes: usize,
    ) -> PyRes<(String, String)> {
        let s = vec_in(&speeds_hz);
        let model = &self.model;
        let c = py
            .detach(|| hydrorotor::rotor::campbell::campbell(model, &s, modes, &NoProgress))
            .map_err(err)?;
        // Refined on the exact eigenvalues (as `rotor campbell --critical-out`), not read off
        // the grid: mode, whirl, speed_hz, grid_speed_hz, bracket_hz, damping_ratio.
        let crit = py
            .detach(|| {
                hydrorotor::rotor::critical::refined_critical_speeds(&c, &|sp| {
                    hydrorotor::rotor::modal::modes_at(model, hydrorotor::units::Hz(sp))
                })
            })
            .map_err(err)?;
        let crit = serde_json::to_string(&crit).map_err(err)?;
        Ok((c.to_csv_string(), crit))
    }

    /// Unbalance response at a node (`x<N>`/`y<N>` coordinates, or `bearing`), the columns of
    /// `rotor unbalance`.
    fn unbalance<'py>(
        &self,
        py: Python<'py>,
        node: &str,
        speeds_hz: PyReadonlyArray1<'py, f64>,
    ) -> PyRes<Bound<'py, PyDict>> {
        let s = vec_in(&speeds_hz);
        let model = &self.model;
        let probe = if node == "bearing" {
            model.bearing_jacobian.clone()
        } else {
            hydrorotor::rotor::unbalance::node_probe(model, node).map_err(err)?
        };
        let r = py
            .detach(|| hydrorotor::rotor::unbalance::unbalance_response(model, &probe, &s, &NoProgress))
            .map_err(err)?;
        table_out(py, &hydrorotor::rotor::unbalance::to_csv_table(&r))
    }

    /// The model in matrix-form TOML (what `rotor reduce` and `system example` write).
    fn to_matrix_toml(&self) -> PyRes<String> {
        hydrorotor::rotor::to_matrix_toml(&self.model).map_err(err)
    }

    fn __repr__(&self) -> String {
        format!("Rotor({} coordinates, from {})", self.model.n_dof(), self.source)
    }
}

// ---------------------------------------------------------------------------------------------
// System (rotor + actuators, eq. 23–30)
// ---------------------------------------------------------------------------------------------

fn gain_in(g: Option<PyReadonlyArray2<'_, f64>>) -> PyRes<Option<Mat<f64>>> {
    match g {
        None => Ok(None),
        Some(a) => {
            let m = mat_in(&a);
            hydrorotor::system::coupled::check_gain_shape(&m).map_err(err)?;
            Ok(Some(m))
        }
    }
}

fn check_speeds(s: &[f64]) -> PyRes<()> {
    if s.is_empty() {
        return Err(err("speeds_hz: at least one speed is needed"));
    }
    for &v in s {
        hydrorotor::error::require_non_negative("speeds_hz", v).map_err(err)?;
    }
    Ok(())
}

/// Eigenvalues of the coupled system at one speed (the columns of `system modal`).
#[pyfunction]
#[pyo3(signature = (rotor, actuator, speed_hz, gain = None))]
fn system_modal<'py>(
    py: Python<'py>,
    rotor: &PyRotor,
    actuator: &PyActuator,
    speed_hz: f64,
    gain: Option<PyReadonlyArray2<'py, f64>>,
) -> PyRes<Bound<'py, PyDict>> {
    let k = gain_in(gain)?;
    let ev = hydrorotor::system::response::eigenvalues(&rotor.model, &actuator.p, k.as_ref(), speed_hz)
        .map_err(err)?;
    let mut t = CsvTable::new(&["re_per_s", "im_rad_s", "freq_hz", "damping_ratio"]);
    for l in ev {
        let z = if l.norm() > 0.0 { -l.re / l.norm() } else { 1.0 };
        t.push(vec![l.re, l.im, l.im.abs() / std::f64::consts::TAU, z]);
    }
    table_out(py, &t)
}

/// Unbalance response of the coupled system at a node (the columns of `system unbalance
/// --node`) or a coordinate index (`--coordinate`).
#[pyfunction]
#[pyo3(signature = (rotor, actuator, speeds_hz, node = None, coordinate = None, gain = None))]
fn system_unbalance<'py>(
    py: Python<'py>,
    rotor: &PyRotor,
    actuator: &PyActuator,
    speeds_hz: PyReadonlyArray1<'py, f64>,
    node: Option<usize>,
    coordinate: Option<usize>,
    gain: Option<PyReadonlyArray2<'py, f64>>,
) -> PyRes<Bound<'py, PyDict>> {
    use hydrorotor::system::response::unbalance_response;
    let k = gain_in(gain)?;
    let s = vec_in(&speeds_hz);
    check_speeds(&s)?;
    let f = rotor.model.n_dof();
    let extra = match (coordinate, node) {
        (Some(i), None) if i < f => Vec::new(),
        (Some(i), None) => return Err(err(format!("coordinate: {i} ≥ number of coordinates {f}"))),
        (None, Some(n)) => {
            hydrorotor::system::coupled::node_outputs(&rotor.model, &rotor.known, n).map_err(err)?
        }
        _ => return Err(err("unbalance: give node=N or coordinate=I")),
    };
    let (model, act) = (&rotor.model, actuator.p);
    let r = py
        .detach(|| unbalance_response(model, &act, k.as_ref(), &extra, &s, &NoProgress))
        .map_err(err)?;
    let t = if node.is_some() {
        r.node_table()
    } else {
        r.coordinate_table(coordinate.unwrap_or(0))
    }
    .ok_or_else(|| err("unbalance: the response lacks the requested outputs"))?;
    table_out(py, &t)
}

/// Static output-feedback design at one speed (`system design`): the gain file as TOML text.
#[pyfunction]
#[pyo3(signature = (rotor, actuator, speed_hz = 100.0, weights = None, structure = None, start = None))]
fn system_design(
    py: Python<'_>,
    rotor: &PyRotor,
    actuator: &PyActuator,
    speed_hz: f64,
    weights: Option<&str>,
    structure: Option<&str>,
    start: Option<PyReadonlyArray2<'_, f64>>,
) -> PyRes<String> {
    use hydrorotor::system::control::{design_output_feedback, DesignWeights};
    let mut w = match weights {
        Some(path) => DesignWeights::load(Path::new(path)).map_err(err)?,
        None => DesignWeights::default(),
    };
    if let Some(s) = structure {
        w.structure = serde_json::from_value(serde_json::Value::String(s.to_string())).map_err(|_| {
            err(format!(
                "structure: `{s}` is not a gain structure; use decentralised or full"
            ))
        })?;
    }
    let k0 = gain_in(start)?;
    let (model, act) = (&rotor.model, actuator.p);
    let g = py
        .detach(|| design_output_feedback(model, &act, speed_hz, &w, k0.as_ref()))
        .map_err(err)?;
    g.to_toml_string().map_err(err)
}

/// Loop margins at the valve inputs at one speed (`system margins --json`), as JSON text.
#[pyfunction]
fn system_margins_json(
    py: Python<'_>,
    rotor: &PyRotor,
    actuator: &PyActuator,
    gain: PyReadonlyArray2<'_, f64>,
    speed_hz: f64,
) -> PyRes<String> {
    use hydrorotor::system::margins::{loop_margins, MarginGrid};
    let k = mat_in(&gain);
    let (model, act) = (&rotor.model, actuator.p);
    let m = py
        .detach(|| loop_margins(model, &act, &k, speed_hz, &MarginGrid::default()))
        .map_err(err)?;
    serde_json::to_string(&m).map_err(err)
}

/// Run-up time simulation (the columns of `system runup`).
#[pyfunction]
#[pyo3(signature = (rotor, actuator, to_hz, duration_s, from_hz = 0.0, gain = None,
    voltage_limit_v = None, samples_per_rev = 16, node = None, actuator_model = "nonlinear"))]
#[allow(clippy::too_many_arguments)]
fn system_runup<'py>(
    py: Python<'py>,
    rotor: &PyRotor,
    actuator: &PyActuator,
    to_hz: f64,
    duration_s: f64,
    from_hz: f64,
    gain: Option<PyReadonlyArray2<'py, f64>>,
    voltage_limit_v: Option<f64>,
    samples_per_rev: usize,
    node: Option<usize>,
    actuator_model: &str,
) -> PyRes<Bound<'py, PyDict>> {
    use hydrorotor::system::runup::{run_up, RunUpSpec};
    let k = gain_in(gain)?;
    let extra = match node {
        Some(n) => hydrorotor::system::coupled::node_outputs(&rotor.model, &rotor.known, n).map_err(err)?,
        None => Vec::new(),
    };
    let spec = RunUpSpec {
        start_hz: from_hz,
        end_hz: to_hz,
        duration_s,
        samples_per_rev,
        voltage_limit_v,
        rtol: 1e-6,
        nonlinear: match actuator_model {
            "nonlinear" => Some(actuator.nl.unwrap_or_else(NonlinearParams::assumed_defaults)),
            "linear" => None,
            o => return Err(err(format!("actuator_model: `{o}`; use nonlinear or linear"))),
        },
    };
    spec.validate().map_err(err)?;
    let (model, act) = (&rotor.model, actuator.p);
    let run = py
        .detach(|| run_up(model, &act, k.as_ref(), &extra, &spec, &NoProgress))
        .map_err(err)?;
    let mut header = vec!["t_s".to_string(), "speed_hz".to_string()];
    header.extend(
        run.output_names
            .iter()
            .map(|s| hydrorotor::system::coupled::output_name_with_unit(s)),
    );
    header.extend(["u_vx_v".to_string(), "u_vy_v".to_string()]);
    let mut t = CsvTable::new(&header);
    for j in 0..run.t_s.len() {
        let mut row = vec![run.t_s[j], run.speed_hz[j]];
        row.extend(&run.outputs[j]);
        row.extend(run.voltage[j]);
        t.push(row);
    }
    table_out(py, &t)
}

/// The coupled plant at one speed (`system ss`): inputs U_Vx, U_Vy and the generalised forces,
/// the measured outputs (and node outputs); closed loop with `gain`.
#[pyfunction]
#[pyo3(signature = (rotor, actuator, speed_hz, gain = None, node = None, sample_rate_hz = None))]
fn system_state_space<'py>(
    py: Python<'py>,
    rotor: &PyRotor,
    actuator: &PyActuator,
    speed_hz: f64,
    gain: Option<PyReadonlyArray2<'py, f64>>,
    node: Option<usize>,
    sample_rate_hz: Option<f64>,
) -> PyRes<Bound<'py, PyDict>> {
    let k = gain_in(gain)?;
    hydrorotor::error::require_non_negative("speed_hz", speed_hz).map_err(err)?;
    let extra = match node {
        Some(n) => hydrorotor::system::coupled::node_outputs(&rotor.model, &rotor.known, n).map_err(err)?,
        None => Vec::new(),
    };
    let cs = hydrorotor::system::CoupledSystem::new(
        &rotor.model,
        &actuator.p,
        hydrorotor::units::Hz(speed_hz),
        &extra,
    )
    .map_err(err)?;
    let sys = cs.plant_with_forces(k.as_ref()).map_err(err)?;
    ss_out(py, &sys, sample_rate_hz)
}

/// A gain file (TOML) as `(K, design_speed_hz)`.
#[pyfunction]
fn load_gain<'py>(py: Python<'py>, path: &str) -> PyRes<(Bound<'py, PyArray2<f64>>, Option<f64>)> {
    let g = hydrorotor::system::control::StaticGain::load(Path::new(path)).map_err(err)?;
    Ok((mat_out(py, &g.gain), g.design_speed_hz))
}

/// A gain from TOML text as `(K, design_speed_hz)`.
#[pyfunction]
fn gain_from_toml<'py>(py: Python<'py>, text: &str) -> PyRes<(Bound<'py, PyArray2<f64>>, Option<f64>)> {
    let g = hydrorotor::system::control::StaticGain::from_toml_str(text, "<gain>").map_err(err)?;
    Ok((mat_out(py, &g.gain), g.design_speed_hz))
}

// ---------------------------------------------------------------------------------------------
// Identification, membrane
// ---------------------------------------------------------------------------------------------

/// Fit actuator parameters (`identify`): from a time record CSV (`data`, with `columns`) or an
/// FRF CSV (`frf`). Returns `(fitted actuator TOML, report JSON)`.
#[pyfunction]
#[pyo3(signature = (data = None, frf = None, params = None, free = "c_l,k_pq,k_v,k_star",
    columns = "t_s,u_v,x_m,p_pa", model = "full", residual = "complex", fmin_hz = None,
    fmax_hz = None, starts = 6, zoh_input = false, sample_rate_hz = None, segment = None,
    overlap = None, window = "hann", detrend = "constant", no_coherence_weighting = false))]
#[allow(clippy::too_many_arguments)]
fn identify(
    py: Python<'_>,
    data: Option<&str>,
    frf: Option<&str>,
    params: Option<&PyActuator>,
    free: &str,
    columns: &str,
    model: &str,
    residual: &str,
    fmin_hz: Option<f64>,
    fmax_hz: Option<f64>,
    starts: usize,
    zoh_input: bool,
    sample_rate_hz: Option<f64>,
    segment: Option<usize>,
    overlap: Option<usize>,
    window: &str,
    detrend: &str,
    no_coherence_weighting: bool,
) -> PyRes<(String, String)> {
    use hydrorotor::ident::data::{FrfData, TimeRecord};
    use hydrorotor::ident::fit::{fit, FitOptions};
    use hydrorotor::ident::model::{InputHold, Param};
    use hydrorotor::ident::spectral::WelchOptions;
    let start = params.map(|a| a.p).unwrap_or_else(ActuatorParams::paper_fig6);
    let free = Param::parse_list(free).map_err(err)?;
    let frf_data = match (data, frf) {
        (Some(path), None) => {
            let cols: Vec<&str> = columns.split(',').map(str::trim).collect();
            let cols: [&str; 4] = cols.try_into().map_err(|c: Vec<&str>| {
                err(format!(
                    "columns: expected 4 names (time, U_V, x_L, ΔP_V), got {}",
                    c.len()
                ))
            })?;
            let rec = TimeRecord::load_csv(Path::new(path), &cols).map_err(err)?;
            let nperseg = segment.unwrap_or_else(|| WelchOptions::default_nperseg(rec.t_s.len()));
            let opts = WelchOptions {
                nperseg,
                noverlap: overlap,
                window: window.parse().map_err(err)?,
                detrend: detrend.parse().map_err(err)?,
            };
            rec.estimate_frf(&opts).map_err(err)?.1
        }
        (None, Some(path)) => {
            let mut f = FrfData::load_csv(Path::new(path)).map_err(err)?;
            f.sample_rate_hz = sample_rate_hz;
            f
        }
        _ => return Err(err("identify: give data=CSV or frf=CSV (one of them)")),
    };
    let hold = if zoh_input {
        let fs = frf_data
            .sample_rate_hz
            .ok_or_else(|| err("zoh_input: the sample rate is unknown: give sample_rate_hz with frf"))?;
        InputHold::ZeroOrderHold { sample_rate_hz: fs }
    } else {
        InputHold::Continuous
    };
    let opts = FitOptions {
        free,
        kind: model_kind(model)?,
        residual: residual.parse().map_err(err)?,
        fmin_hz,
        fmax_hz,
        starts,
        hold,
        coherence_weighting: !no_coherence_weighting,
        seed: 1,
    };
    let res = py
        .detach(|| fit(&frf_data, &start, &opts, &NoProgress))
        .map_err(err)?;
    res.fitted.validate().map_err(err)?;
    let toml = res.fitted.to_toml_string().map_err(err)?;
    let report = serde_json::to_string(&res).map_err(err)?;
    Ok((toml, report))
}

/// Membrane design report (`membrane --design F --json`, the `design` key), as JSON text.
#[pyfunction]
fn membrane_json(design: &str) -> PyRes<String> {
    use hydrorotor::actuator::membrane::{design_report, MembraneDesign};
    let d = MembraneDesign::load(Path::new(design)).map_err(err)?;
    let r = design_report(&d).map_err(err)?;
    serde_json::to_string(&serde_json::json!({ "design": r })).map_err(err)
}

// ---------------------------------------------------------------------------------------------
// Uncertainty (system::uncertainty)
// ---------------------------------------------------------------------------------------------

/// The distribution: from a report JSON text or a ranges TOML text; returns it with the nominal
/// actuator (the report's fitted one, or the given one).
fn distribution(
    report_json: Option<&str>,
    ranges_toml: Option<&str>,
    actuator: &PyActuator,
) -> PyRes<(hydrorotor::system::uncertainty::Distribution, ActuatorParams)> {
    use hydrorotor::system::uncertainty::Distribution;
    match (report_json, ranges_toml) {
        (Some(r), None) => Distribution::from_report_json(r, "report").map_err(err),
        (None, Some(t)) => Ok((
            Distribution::from_ranges_toml(t, "ranges").map_err(err)?,
            actuator.p,
        )),
        _ => Err(err("uncertainty: give report or ranges (one of them)")),
    }
}

/// Run samples `start..stop` of an uncertainty sweep; returns the outcomes as JSON text (one
/// object per sample). Deterministic per sample: any split gives the same outcomes.
#[pyfunction]
#[pyo3(signature = (rotor, actuator, samples, seed, speeds_hz, start, stop, report_json = None,
    ranges_toml = None, gain = None, margin_speeds_hz = None, node = None))]
#[allow(clippy::too_many_arguments)]
fn uncertainty_chunk(
    py: Python<'_>,
    rotor: &PyRotor,
    actuator: &PyActuator,
    samples: usize,
    seed: u64,
    speeds_hz: PyReadonlyArray1<'_, f64>,
    start: usize,
    stop: usize,
    report_json: Option<&str>,
    ranges_toml: Option<&str>,
    gain: Option<PyReadonlyArray2<'_, f64>>,
    margin_speeds_hz: Option<PyReadonlyArray1<'_, f64>>,
    node: Option<usize>,
) -> PyRes<String> {
    use hydrorotor::system::uncertainty::{run_samples, UncertaintySpec};
    let (dist, nominal) = distribution(report_json, ranges_toml, actuator)?;
    let spec = UncertaintySpec {
        samples,
        seed,
        speeds_hz: vec_in(&speeds_hz),
        margin_speeds_hz: margin_speeds_hz.map(|a| vec_in(&a)).unwrap_or_default(),
        node,
    };
    let k = gain_in(gain)?;
    let model = &rotor.model;
    let known = &rotor.known;
    let out = py
        .detach(|| {
            run_samples(
                model,
                &nominal,
                known,
                k.as_ref(),
                &dist,
                &spec,
                start..stop,
                &NoProgress,
            )
        })
        .map_err(err)?;
    serde_json::to_string(&out).map_err(err)
}

/// Summary and table of gathered outcomes (JSON text of [`uncertainty_chunk`] results,
/// concatenated as one JSON array): `(summary JSON, table dict)`.
#[pyfunction]
#[pyo3(signature = (outcomes_json, actuator, report_json = None, ranges_toml = None))]
fn uncertainty_summary<'py>(
    py: Python<'py>,
    outcomes_json: &str,
    actuator: &PyActuator,
    report_json: Option<&str>,
    ranges_toml: Option<&str>,
) -> PyRes<(String, Bound<'py, PyDict>)> {
    use hydrorotor::system::uncertainty::{outcome_table, summarize, SampleOutcome};
    let (dist, _) = distribution(report_json, ranges_toml, actuator)?;
    let outcomes: Vec<SampleOutcome> = serde_json::from_str(outcomes_json).map_err(err)?;
    let s = summarize(&dist, &outcomes);
    let t = outcome_table(&dist, &outcomes);
    Ok((serde_json::to_string(&s).map_err(err)?, table_out(py, &t)?))
}

/// The native part of the `hydrorotor` package.
#[pymodule]
fn _hydrorotor(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyActuator>()?;
    m.add_class::<PyRotor>()?;
    m.add_function(wrap_pyfunction!(system_modal, m)?)?;
    m.add_function(wrap_pyfunction!(system_unbalance, m)?)?;
    m.add_function(wrap_pyfunction!(system_design, m)?)?;
    m.add_function(wrap_pyfunction!(system_margins_json, m)?)?;
    m.add_function(wrap_pyfunction!(system_runup, m)?)?;
    m.add_function(wrap_pyfunction!(system_state_space, m)?)?;
    m.add_function(wrap_pyfunction!(load_gain, m)?)?;
    m.add_function(wrap_pyfunction!(gain_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_function(wrap_pyfunction!(membrane_json, m)?)?;
    m.add_function(wrap_pyfunction!(uncertainty_chunk, m)?)?;
    m.add_function(wrap_pyfunction!(uncertainty_summary, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
