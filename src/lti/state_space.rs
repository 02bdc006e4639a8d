//! Continuous-time state-space systems `ẋ = A x + B u`, `y = C x + D u`.

use crate::error::{Error, Result};
use faer::Mat;
use num_complex::Complex64;

/// A continuous-time LTI system in state-space form. Dimensions: A n×n, B n×m, C p×n, D p×m.
#[derive(Debug, Clone)]
pub struct StateSpace {
    /// System matrix A (n×n).
    pub a: Mat<f64>,
    /// Input matrix B (n×m).
    pub b: Mat<f64>,
    /// Output matrix C (p×n).
    pub c: Mat<f64>,
    /// Feed-through D (p×m).
    pub d: Mat<f64>,
    /// Names of the states (length n), with units, e.g. `x_m`.
    pub state_names: Vec<String>,
    /// Names of the inputs (length m).
    pub input_names: Vec<String>,
    /// Names of the outputs (length p).
    pub output_names: Vec<String>,
}

fn check_finite(name: &str, m: &Mat<f64>) -> Result<()> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(Error::invalid(
                    "state-space matrix",
                    format!("{name}[{i},{j}] = {} is not finite", m[(i, j)]),
                ));
            }
        }
    }
    Ok(())
}

impl StateSpace {
    /// Build a system, checking that the dimensions agree and every entry is finite.
    /// Default names (`x0…`, `u0…`, `y0…`) are given; see [`StateSpace::with_names`].
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Result<Self> {
        let n = a.nrows();
        let dims = |what: &str, got: (usize, usize), want: (usize, usize)| {
            if got == want {
                Ok(())
            } else {
                Err(Error::invalid(
                    "state-space dimensions",
                    format!("{what} is {}×{}, expected {}×{}", got.0, got.1, want.0, want.1),
                ))
            }
        };
        dims("A", (a.nrows(), a.ncols()), (n, n))?;
        let m = b.ncols();
        let p = c.nrows();
        dims("B", (b.nrows(), b.ncols()), (n, m))?;
        dims("C", (c.nrows(), c.ncols()), (p, n))?;
        dims("D", (d.nrows(), d.ncols()), (p, m))?;
        for (name, mat) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
            check_finite(name, mat)?;
        }
        Ok(StateSpace {
            a,
            b,
            c,
            d,
            state_names: (0..n).map(|i| format!("x{i}")).collect(),
            input_names: (0..m).map(|i| format!("u{i}")).collect(),
            output_names: (0..p).map(|i| format!("y{i}")).collect(),
        })
    }

    /// Set the state, input and output names (lengths must match the dimensions).
    pub fn with_names<S: AsRef<str>>(mut self, states: &[S], inputs: &[S], outputs: &[S]) -> Result<Self> {
        let to = |v: &[S]| v.iter().map(|s| s.as_ref().to_string()).collect::<Vec<_>>();
        if states.len() != self.n_states()
            || inputs.len() != self.n_inputs()
            || outputs.len() != self.n_outputs()
        {
            return Err(Error::invalid(
                "state-space names",
                format!(
                    "got {}/{}/{} names for {}/{}/{} states/inputs/outputs",
                    states.len(),
                    inputs.len(),
                    outputs.len(),
                    self.n_states(),
                    self.n_inputs(),
                    self.n_outputs()
                ),
            ));
        }
        self.state_names = to(states);
        self.input_names = to(inputs);
        self.output_names = to(outputs);
        Ok(self)
    }

    /// Number of states n.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs m.
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs p.
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }

    /// Index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.output_names.iter().position(|n| n == name)
    }

    /// Eigenvalues of A (the poles), sorted by increasing modulus, then by imaginary part.
    ///
    /// A is first balanced by an exact power-of-two similarity ([`super::balance`]), which
    /// matters for physical models whose states differ by many orders of magnitude.
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        self.poles_par(faer::get_global_parallelism())
    }

    /// [`StateSpace::poles`] with faer's parallelism given explicitly (sweeps pass `Par::Seq`).
    pub fn poles_par(&self, par: faer::Par) -> Result<Vec<Complex64>> {
        let mut a = self.a.clone();
        super::balance::balance_in_place(&mut a);
        let mut ev = super::dense::eigenvalues_real(a.as_ref(), par)
            .map_err(|e| Error::numerical("eigenvalues of A", format!("{e:?}")))?;
        ev.sort_by(|x, y| {
            x.norm()
                .partial_cmp(&y.norm())
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(x.im.partial_cmp(&y.im).unwrap_or(std::cmp::Ordering::Equal))
        });
        Ok(ev)
    }

    /// Largest real part of the poles (the stability margin; < 0 means asymptotically stable).
    pub fn spectral_abscissa(&self) -> Result<f64> {
        Ok(self
            .poles()?
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max))
    }

    /// DC gain G(0) = D − C A⁻¹ B (p×m). Fails when A is singular (a pole at the origin).
    pub fn dc_gain(&self) -> Result<Mat<f64>> {
        let r = super::freq_response::solve_dense_real(&self.a, &self.b)
            .ok_or_else(|| Error::numerical("DC gain", "A is singular (pole at s = 0)"))?;
        Ok(&self.d - &self.c * &r)
    }

    /// Transfer matrix G(s) = C (sI − A)⁻¹ B + D at one complex frequency by a dense solve.
    /// Use [`StateSpace::freq_response`] for many frequencies.
    pub fn eval_dense(&self, s: Complex64) -> Result<Mat<Complex64>> {
        super::freq_response::eval_dense(self, s)
    }

    /// The same system in power-of-two balanced state coordinates ([`super::balance`]):
    /// `x̃ = T⁻¹ x`, `Ã = T⁻¹ A T`, `B̃ = T⁻¹ B`, `C̃ = C T`, D, inputs, outputs and every
    /// transfer function unchanged (exactly: the scaling is by powers of two). Returns the model
    /// and the scale `t` (x = t ⊙ x̃). For tools that convert to transfer functions or reduce
    /// models, whose tolerances see a state in pascals beside one in metres as numerically
    /// uncontrollable.
    pub fn balanced(&self) -> Result<(StateSpace, Vec<f64>)> {
        let mut a = self.a.clone();
        let t = super::balance::balance_in_place(&mut a);
        let (n, m, p) = (self.n_states(), self.n_inputs(), self.n_outputs());
        let b = Mat::from_fn(n, m, |i, j| self.b[(i, j)] / t[i]);
        let c = Mat::from_fn(p, n, |i, j| self.c[(i, j)] * t[j]);
        let sys = StateSpace::new(a, b, c, self.d.clone())?.with_names(
            &self.state_names,
            &self.input_names,
            &self.output_names,
        )?;
        Ok((sys, t))
    }

    /// Static output feedback `u = v − K y` (K is m×p). Returns the closed loop from v to y.
    ///
    /// With feed-through D the loop is solved exactly: u = (I + K D)⁻¹ (v − K C x).
    pub fn feedback(&self, k: &Mat<f64>) -> Result<StateSpace> {
        let (m, p) = (self.n_inputs(), self.n_outputs());
        if k.nrows() != m || k.ncols() != p {
            return Err(Error::invalid(
                "feedback gain",
                format!(
                    "K is {}×{}, expected {m}×{p} (inputs × outputs)",
                    k.nrows(),
                    k.ncols()
                ),
            ));
        }
        let ikd = Mat::<f64>::identity(m, m) + k * &self.d;
        let f = super::freq_response::solve_dense_real(&ikd, &Mat::<f64>::identity(m, m))
            .ok_or_else(|| Error::numerical("feedback", "I + K·D is singular (algebraic loop)"))?;
        let fk_c = &f * k * &self.c;
        let a = &self.a - &self.b * &fk_c;
        let b = &self.b * &f;
        let c = &self.c - &self.d * &fk_c;
        let d = &self.d * &f;
        let mut cl = StateSpace::new(a, b, c, d)?;
        cl.state_names = self.state_names.clone();
        cl.input_names = self.input_names.clone();
        cl.output_names = self.output_names.clone();
        Ok(cl)
    }

    /// The subsystem with only the outputs at `indices` (in that order).
    pub fn select_outputs(&self, indices: &[usize]) -> Result<StateSpace> {
        let p = self.n_outputs();
        if let Some(&bad) = indices.iter().find(|&&i| i >= p) {
            return Err(Error::invalid(
                "output index",
                format!("{bad} ≥ number of outputs {p}"),
            ));
        }
        let c = Mat::from_fn(indices.len(), self.n_states(), |i, j| self.c[(indices[i], j)]);
        let d = Mat::from_fn(indices.len(), self.n_inputs(), |i, j| self.d[(indices[i], j)]);
        let mut sub = StateSpace::new(self.a.clone(), self.b.clone(), c, d)?;
        sub.state_names = self.state_names.clone();
        sub.input_names = self.input_names.clone();
        sub.output_names = indices.iter().map(|&i| self.output_names[i].clone()).collect();
        Ok(sub)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mass_spring(k: f64, c: f64, m: f64) -> StateSpace {
        let a = faer::mat![[0.0, 1.0], [-k / m, -c / m]];
        let b = faer::mat![[0.0], [1.0 / m]];
        let cm = faer::mat![[1.0, 0.0]];
        let d = faer::mat![[0.0]];
        StateSpace::new(a, b, cm, d).unwrap()
    }

    #[test]
    fn dc_gain_of_spring_is_compliance() {
        let sys = mass_spring(400.0, 3.0, 2.0);
        let g = sys.dc_gain().unwrap();
        assert!((g[(0, 0)] - 1.0 / 400.0).abs() < 1e-15);
    }

    #[test]
    fn poles_of_oscillator() {
        let sys = mass_spring(400.0, 4.0, 1.0);
        // s² + 4 s + 400 = 0 → s = −2 ± i·sqrt(396)
        let p = sys.poles().unwrap();
        assert_eq!(p.len(), 2);
        for l in &p {
            assert!((l.re + 2.0).abs() < 1e-12);
            assert!((l.im.abs() - 396f64.sqrt()).abs() < 1e-12);
        }
    }

    #[test]
    fn feedback_equals_hand_closed_loop() {
        // Position feedback u = v − k y on a mass: stiffness adds k.
        let sys = mass_spring(400.0, 4.0, 1.0);
        let cl = sys.feedback(&faer::mat![[100.0]]).unwrap();
        let g = cl.dc_gain().unwrap();
        assert!((g[(0, 0)] - 1.0 / 500.0).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_dimensions_and_nan() {
        let a = Mat::<f64>::zeros(2, 2);
        assert!(StateSpace::new(a.clone(), Mat::zeros(3, 1), Mat::zeros(1, 2), Mat::zeros(1, 1)).is_err());
        let mut b = Mat::<f64>::zeros(2, 1);
        b[(0, 0)] = f64::NAN;
        assert!(StateSpace::new(a, b, Mat::zeros(1, 2), Mat::zeros(1, 1)).is_err());
    }
}
