//! The ODE interface, below both the models that implement it (the nonlinear actuator,
//! [`crate::sim::LinearOde`]) and the integrator that solves it ([`crate::sim::integrate`]).
//! It imports nothing from the crate: a model can implement it without depending on `sim`.

/// A first-order system `ẋ = f(t, x)`.
pub trait OdeSystem {
    /// Number of states n.
    fn dim(&self) -> usize;
    /// Right-hand side: write f(t, x) into `dxdt` (length n).
    fn rhs(&self, t: f64, x: &[f64], dxdt: &mut [f64]);
    /// Jacobian–vector product `out = (∂f/∂x)(t, x) · v`. Return `false` (the default) when not
    /// provided; [`crate::sim::integrate`] then uses scaled forward differences.
    fn jac_vec(&self, _t: f64, _x: &[f64], _v: &[f64], _out: &mut [f64]) -> bool {
        false
    }
    /// Names of the states with units (length n); default `x0, x1, …`.
    fn state_names(&self) -> Vec<String> {
        (0..self.dim()).map(|i| format!("x{i}")).collect()
    }
}
