//! One-dimensional root finding and maximisation on an exact function (no physics): Brent's
//! method for roots (Brent 1973, ch. 4: inverse quadratic interpolation, secant and bisection,
//! always bracketing) and Brent's parabolic/golden-section search for a maximum (Brent 1973,
//! ch. 5). Used to refine critical speeds, resonance peaks and half-power points from a sweep
//! grid onto the exact response ([`crate::rotor::critical`], [`crate::standards::peaks`]).

use crate::error::{Error, Result};

/// Root of `f` in `[a, b]` (f(a)·f(b) ≤ 0) to an absolute tolerance `xtol` (plus 4 ε|x|).
/// Returns the root and the width of the final bracket.
pub fn brent_root(f: &dyn Fn(f64) -> Result<f64>, a: f64, b: f64, xtol: f64) -> Result<(f64, f64)> {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a)?, f(b)?);
    if fa == 0.0 {
        return Ok((a, 0.0));
    }
    if fb == 0.0 {
        return Ok((b, 0.0));
    }
    if !(fa.is_finite() && fb.is_finite()) || fa.signum() == fb.signum() {
        return Err(Error::numerical(
            "root bracket",
            format!("f({a}) = {fa} and f({b}) = {fb} do not bracket a root"),
        ));
    }
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..200 {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok((b, (c - b).abs()));
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b)?;
        if !fb.is_finite() {
            return Err(Error::numerical("root", format!("f({b}) = {fb}")));
        }
    }
    Ok((b, (c - b).abs()))
}

/// Maximum of `f` on `[a, b]` (unimodal there) to an absolute tolerance `xtol` in x (plus
/// √ε|x|, the limit of any derivative-free search). Returns (x, f(x), final bracket width).
pub fn brent_max(f: &dyn Fn(f64) -> Result<f64>, a: f64, b: f64, xtol: f64) -> Result<(f64, f64, f64)> {
    const CGOLD: f64 = 0.381_966_011_250_105_1;
    let sqrt_eps = f64::EPSILON.sqrt();
    let (mut a, mut b) = (a.min(b), a.max(b));
    let g = |x: f64| -> Result<f64> {
        let v = f(x)?;
        if v.is_finite() {
            Ok(-v)
        } else {
            Err(Error::numerical("maximisation", format!("f({x}) = {v}")))
        }
    };
    let mut x = a + CGOLD * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = g(x)?;
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..500 {
        let xm = 0.5 * (a + b);
        let tol1 = sqrt_eps * x.abs() + xtol / 3.0;
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            return Ok((x, -fx, b - a));
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let etemp = e;
            e = d;
            if !(p.abs() >= (0.5 * q * etemp).abs() || p <= q * (a - x) || p >= q * (b - x)) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = g(u)?;
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = u;
            fx = fu;
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                v = w;
                fv = fw;
                w = u;
                fw = fu;
            } else if fu <= fv || v == x || v == w {
                v = u;
                fv = fu;
            }
        }
    }
    Ok((x, -fx, b - a))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Roots of closed forms to the tolerance asked (x³ − 2: ∛2; cos x − x: Dottie number).
    #[test]
    fn brent_root_closed_forms() {
        let (r, _) = brent_root(&|x| Ok(x * x * x - 2.0), 0.0, 2.0, 1e-15).unwrap();
        assert!((r - 2f64.cbrt()).abs() < 1e-14, "{r}");
        let (r, _) = brent_root(&|x: f64| Ok(x.cos() - x), 0.0, 1.0, 1e-15).unwrap();
        assert!((r - 0.739_085_133_215_160_6).abs() < 1e-14, "{r}");
        assert!(brent_root(&|x| Ok(x * x + 1.0), -1.0, 1.0, 1e-12).is_err());
    }

    /// Maximum of a resonance |H| = 1/√((1 − r²)² + (2ζr)²): r* = √(1 − 2ζ²), to √ε-level.
    #[test]
    fn brent_max_of_a_resonance() {
        let z = 0.01;
        let h = |r: f64| Ok(1.0 / ((1.0 - r * r).powi(2) + (2.0 * z * r).powi(2)).sqrt());
        let (x, fx, _) = brent_max(&h, 0.9, 1.1, 1e-12).unwrap();
        let exact = (1.0 - 2.0 * z * z).sqrt();
        assert!((x - exact).abs() < 1e-9, "{x} vs {exact}");
        let peak = 1.0 / (2.0 * z * (1.0 - z * z).sqrt());
        assert!((fx / peak - 1.0).abs() < 1e-14, "{fx} vs {peak}");
    }
}
