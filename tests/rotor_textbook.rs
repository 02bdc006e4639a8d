//! Textbook checks of the FE shaft: a simply supported uniform shaft against the analytic
//! Euler–Bernoulli and Timoshenko frequencies, with mesh convergence.
use hydrorotor::rotor::fe::ShaftElement;
use hydrorotor::rotor::modal::modes_at;
use hydrorotor::rotor::{rotor_from_toml_str, RotorModel};
use std::f64::consts::PI;

const L: f64 = 0.5;
const D: f64 = 0.1; // stubby (L/d = 5) so that shear and rotary inertia matter
const RHO: f64 = 7810.0;
const E: f64 = 211e9;
const G: f64 = 81.2e9;

fn shaft(n_el: usize, timoshenko: bool) -> RotorModel {
    let text = format!(
        r#"
actuator_node = 1
[[material]]
name = "steel"
density_kg_m3 = {RHO}
youngs_modulus_pa = {E}
shear_modulus_pa = {G}
[[shaft]]
length_m = {}
outer_diameter_m = {D}
inner_diameter_m = 0.0
material = "steel"
count = {n_el}
shear_deformation = {timoshenko}
rotary_inertia = {timoshenko}
"#,
        L / n_el as f64
    );
    let free = rotor_from_toml_str(&text, "shaft.toml").unwrap();
    // pinned at both ends: x and y of the first and last node held at zero
    let last = 4 * n_el;
    free.without_dofs(&[0, 1, last, last + 1]).unwrap()
}

fn section() -> (f64, f64, f64) {
    let el = ShaftElement::uniform(
        L,
        D,
        0.0,
        hydrorotor::rotor::fe::Material {
            density_kg_m3: RHO,
            youngs_modulus_pa: E,
            shear_modulus_pa: G,
        },
    );
    (el.area_m2(), el.second_moment_m4(), el.shear_coefficient())
}

/// ω_n (rad/s) of the pinned–pinned Euler–Bernoulli beam: (nπ/L)² √(EI/ρA).
fn euler_bernoulli(n: usize) -> f64 {
    let (a, i, _) = section();
    let k = n as f64 * PI / L;
    k * k * (E * i / (RHO * a)).sqrt()
}

/// ω_n (rad/s) of the pinned–pinned Timoshenko beam: the lower root of
/// (ρ²I/κG) ω⁴ − (ρA + ρI k²(1 + E/κG)) ω² + EI k⁴ = 0, k = nπ/L (sin(kz) satisfies the
/// pinned conditions exactly, so this is the exact frequency equation).
fn timoshenko(n: usize) -> f64 {
    let (a, i, kappa) = section();
    let k = n as f64 * PI / L;
    let qa = RHO * RHO * i / (kappa * G);
    let qb = RHO * a + RHO * i * k * k * (1.0 + E / (kappa * G));
    let qc = E * i * k.powi(4);
    let w2 = (qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    w2.sqrt()
}

/// First three bending frequencies (each appears twice: x and y planes), rad/s.
fn fe_freqs(n_el: usize, timoshenko: bool) -> Vec<f64> {
    let modes = modes_at(&shaft(n_el, timoshenko), hydrorotor::units::RadPerS(0.0)).unwrap();
    modes
        .iter()
        .step_by(2)
        .take(3)
        .map(|m| m.eigenvalue_im_rad_s)
        .collect()
}

/// Euler–Bernoulli (no shear, no rotary inertia): the cubic Hermite elements converge as
/// O(h⁴) (measured: errors fall ≈ 16× per halving, asserted > 10×); with 40 elements the
/// discretisation error predicted from the 20-element one is 2e-6 for mode 3, so the
/// tolerance is 1e-5 relative. The shaft is stubby (L/d = 5) so that the two theories differ
/// by 3–20 % and each FE variant is checked against its own theory.
#[test]
fn simply_supported_euler_bernoulli() {
    let f10 = fe_freqs(10, false);
    let f20 = fe_freqs(20, false);
    let f40 = fe_freqs(40, false);
    for n in 1..=3 {
        let exact = euler_bernoulli(n);
        let e = |f: &[f64]| (f[n - 1] - exact).abs() / exact;
        assert!(
            e(&f40) < 1e-5,
            "mode {n}: FE {} vs {exact} (rel {:e})",
            f40[n - 1],
            e(&f40)
        );
        assert!(
            e(&f10) / e(&f20) > 10.0,
            "mode {n}: not O(h⁴): {:e} → {:e}",
            e(&f10),
            e(&f20)
        );
    }
}

/// Timoshenko (shear + rotary inertia) against the exact pinned–pinned frequency equation.
/// With shear the element parameter Φ = 12EI/(κGAL_e²) grows as h⁻², the interpolation tends
/// to linear and the frequency error is O(h²) (measured ratio 4.0 per halving, asserted in
/// [3.5, 4.5]); so the check is the Richardson extrapolation (4 f₄₀ − f₂₀)/3, which removes
/// the h² term: it must agree with the analytic value to 1e-5 relative (measured ≈ 1e-7 for
/// mode 1), and the 40-element values themselves to 1e-3.
#[test]
fn simply_supported_timoshenko() {
    let f20 = fe_freqs(20, true);
    let f40 = fe_freqs(40, true);
    for n in 1..=3 {
        let exact = timoshenko(n);
        let e20 = (f20[n - 1] - exact).abs() / exact;
        let e40 = (f40[n - 1] - exact).abs() / exact;
        assert!(e40 < 1e-3, "mode {n}: FE {} vs {exact} (rel {e40:e})", f40[n - 1]);
        let ratio = e20 / e40;
        assert!((3.5..4.5).contains(&ratio), "mode {n}: convergence ratio {ratio}");
        let rich = (4.0 * f40[n - 1] - f20[n - 1]) / 3.0;
        let er = (rich - exact).abs() / exact;
        assert!(er < 1e-5, "mode {n}: Richardson {rich} vs {exact} (rel {er:e})");
    }
    // the theories differ here by more than 10 % for mode 3, so the checks are not vacuous
    let diff = (timoshenko(3) - euler_bernoulli(3)) / euler_bernoulli(3);
    assert!(diff < -0.1, "{diff}");
}
