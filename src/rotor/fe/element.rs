//! Finite elements of the rotor (Friswell et al. 2010, §5.4): the Timoshenko shaft element
//! with shear deformation (Cowper's or Hutchinson's shear coefficient), rotary inertia,
//! consistent mass and the gyroscopic matrix, uniform or linearly tapered, and the rigid disk.
//!
//! Coordinates per node: x, y, α (about x), β (about y), with slopes dx/dz = β, dy/dz = −α
//! and spin positive from x towards y. An element couples nodes i and i+1 with the 8
//! coordinates `[x1, y1, α1, β1, x2, y2, α2, β2]`.
//!
//! The matrices are the integrals of the Timoshenko interpolation functions (Friswell eq.
//! 5.98–5.101 use the same functions): with ξ = z/L and Φ = 12EI/(κGAL²),
//! - M = ∫ ρA (NxᵀNx + NyᵀNy) + ρI (NαᵀNα + NβᵀNβ) dz (translational + rotary inertia),
//! - K = ∫ EI (Nα'ᵀNα' + Nβ'ᵀNβ') + κGA (γxᵀγx + γyᵀγy) dz, γx = Nx' − Nβ, γy = Ny' + Nα,
//! - G = ∫ ρ·2I (NαᵀNβ − NβᵀNα) dz (per rad/s of spin; P(Ω) = D + Ω G).
//!
//! A tapered element (diameters varying linearly from the left to the right node) keeps the
//! interpolation functions of the uniform element, with Φ, κ taken at the mid-section (κ from
//! the ratio of the mean diameters), and integrates the varying A(ξ) (degree 2) and I(ξ)
//! (degree 4): this is the tapered Timoshenko element of ROSS 2.x (its closed forms in
//! a₁, b₁, a₂, b₂, γ, δ are these integrals), and it reduces to Friswell's element when the
//! diameters are equal. The integrands are polynomials of degree ≤ 8 in ξ, so 5-point
//! Gauss–Legendre quadrature is exact; the unit tests compare K with the closed form of
//! Friswell eq. 5.101, and `tests/ross_import.rs` compares every matrix with ROSS's.

use faer::Mat;

/// Material of a shaft or disk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// ρ, density, kg/m³.
    pub density_kg_m3: f64,
    /// E, Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// G, shear modulus, Pa.
    pub shear_modulus_pa: f64,
}

impl Material {
    /// Poisson's ratio ν = E/(2G) − 1.
    pub fn poisson_ratio(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * self.shear_modulus_pa) - 1.0
    }
}

/// How the shear coefficient κ of an annular section is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShearMethod {
    /// Cowper (1966): κ = 6(1+ν)(1+m²)² / ((7+6ν)(1+m²)² + (20+12ν)m²), m = d_i/d_o.
    #[default]
    Cowper,
    /// Hutchinson (2001): κ = 6(1+ν)(1+m²)² / ((7+12ν+4ν²)(1+m²)² + 4m²(5+6ν+2ν²)).
    Hutchinson,
}

/// An annular shaft element, uniform or linearly tapered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShaftElement {
    /// Length L, m.
    pub length_m: f64,
    /// Outer diameter at the left node, m.
    pub outer_diameter_m: f64,
    /// Inner diameter at the left node, m (0 for a solid shaft).
    pub inner_diameter_m: f64,
    /// Outer diameter at the right node, m (equal to `outer_diameter_m` for a uniform element).
    pub outer_diameter_right_m: f64,
    /// Inner diameter at the right node, m.
    pub inner_diameter_right_m: f64,
    /// Material.
    pub material: Material,
    /// Include shear deformation (Timoshenko); `false` gives Φ = 0 (Euler–Bernoulli stiffness).
    pub shear_deformation: bool,
    /// Include the rotary inertia of the cross-sections in the mass matrix.
    pub rotary_inertia: bool,
    /// Include the gyroscopic matrix.
    pub gyroscopic: bool,
    /// Shear coefficient formula.
    pub shear_method: ShearMethod,
}

/// Element matrices, 8×8, coordinates `[x1, y1, α1, β1, x2, y2, α2, β2]`.
#[derive(Debug, Clone)]
pub struct ElementMatrices {
    /// Consistent mass matrix.
    pub mass: Mat<f64>,
    /// Stiffness matrix.
    pub stiffness: Mat<f64>,
    /// Gyroscopic matrix per rad/s of spin.
    pub gyroscopic: Mat<f64>,
}

/// Gauss–Legendre nodes and weights on [0, 1], 5 points (exact to degree 9).
const GAUSS5: [(f64, f64); 5] = [
    (0.046_910_077_030_668_004, 0.118_463_442_528_094_54),
    (0.230_765_344_947_158_45, 0.239_314_335_249_683_23),
    (0.5, 0.284_444_444_444_444_45),
    (0.769_234_655_052_841_6, 0.239_314_335_249_683_23),
    (0.953_089_922_969_332, 0.118_463_442_528_094_54),
];

impl ShaftElement {
    /// A uniform element with shear deformation, rotary inertia, gyroscopic terms and
    /// Cowper's κ.
    pub fn uniform(length_m: f64, outer_diameter_m: f64, inner_diameter_m: f64, material: Material) -> Self {
        ShaftElement {
            length_m,
            outer_diameter_m,
            inner_diameter_m,
            outer_diameter_right_m: outer_diameter_m,
            inner_diameter_right_m: inner_diameter_m,
            material,
            shear_deformation: true,
            rotary_inertia: true,
            gyroscopic: true,
            shear_method: ShearMethod::Cowper,
        }
    }

    /// (outer, inner) diameter at ξ = z/L ∈ [0, 1], m.
    fn diameters_at(&self, xi: f64) -> (f64, f64) {
        (
            self.outer_diameter_m + xi * (self.outer_diameter_right_m - self.outer_diameter_m),
            self.inner_diameter_m + xi * (self.inner_diameter_right_m - self.inner_diameter_m),
        )
    }

    fn area_at(&self, xi: f64) -> f64 {
        let (o, i) = self.diameters_at(xi);
        std::f64::consts::PI / 4.0 * (o * o - i * i)
    }

    fn second_moment_at(&self, xi: f64) -> f64 {
        let (o, i) = self.diameters_at(xi);
        std::f64::consts::PI / 64.0 * (o.powi(4) - i.powi(4))
    }

    /// Cross-section area A at the mid-section, m².
    pub fn area_m2(&self) -> f64 {
        self.area_at(0.5)
    }

    /// Second moment of area I about a diameter at the mid-section, m⁴.
    pub fn second_moment_m4(&self) -> f64 {
        self.second_moment_at(0.5)
    }

    /// Shear coefficient κ of the annular mid-section, m = d_i/d_o of the mean diameters,
    /// by [`ShearMethod`] (Cowper 1966 or Hutchinson 2001).
    pub fn shear_coefficient(&self) -> f64 {
        let nu = self.material.poisson_ratio();
        let (o, i) = self.diameters_at(0.5);
        let m2 = (i / o).powi(2);
        let a = (1.0 + m2).powi(2);
        match self.shear_method {
            ShearMethod::Cowper => 6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2),
            ShearMethod::Hutchinson => {
                6.0 * (1.0 + nu) * a
                    / ((7.0 + 12.0 * nu + 4.0 * nu * nu) * a + 4.0 * m2 * (5.0 + 6.0 * nu + 2.0 * nu * nu))
            }
        }
    }

    /// Φ = 12EI/(κGAL²), the shear-deformation parameter (0 without shear deformation).
    pub fn phi(&self) -> f64 {
        if !self.shear_deformation {
            return 0.0;
        }
        12.0 * self.material.youngs_modulus_pa * self.second_moment_m4()
            / (self.shear_coefficient()
                * self.material.shear_modulus_pa
                * self.area_m2()
                * self.length_m.powi(2))
    }

    /// Mass, stiffness and gyroscopic matrices of the element.
    pub fn matrices(&self) -> ElementMatrices {
        let l = self.length_m;
        let phi = self.phi();
        let rho = self.material.density_kg_m3;
        let e = self.material.youngs_modulus_pa;
        let kg = if self.shear_deformation {
            self.shear_coefficient() * self.material.shear_modulus_pa
        } else {
            0.0
        };
        let rot = if self.rotary_inertia { 1.0 } else { 0.0 };
        let gyr = if self.gyroscopic { 1.0 } else { 0.0 };
        let mut mass = Mat::<f64>::zeros(8, 8);
        let mut stiff = Mat::<f64>::zeros(8, 8);
        let mut gyro = Mat::<f64>::zeros(8, 8);
        let add_outer = |m: &mut Mat<f64>, a: &[f64; 8], b: &[f64; 8], w: f64| {
            for i in 0..8 {
                if a[i] == 0.0 {
                    continue;
                }
                for j in 0..8 {
                    m[(i, j)] += w * a[i] * b[j];
                }
            }
        };
        for &(xi, wq) in &GAUSS5 {
            let s = plane_shapes(xi, l, phi);
            let (area, i2) = (self.area_at(xi), self.second_moment_at(xi));
            let kga = kg * area;
            // xz plane: [x1, β1, x2, β2] at global 0, 3, 4, 7; θ = β.
            // yz plane: [y1, θ1, y2, θ2] with θ = dy/dz = −α at global 1, 2, 5, 6.
            let (mut nx, mut dnx, mut nb, mut dnb) = ([0.0; 8], [0.0; 8], [0.0; 8], [0.0; 8]);
            let (mut ny, mut dny, mut na, mut dna) = ([0.0; 8], [0.0; 8], [0.0; 8], [0.0; 8]);
            for (k, (&gx, (&gy, &sg))) in [0usize, 3, 4, 7]
                .iter()
                .zip([1usize, 2, 5, 6].iter().zip([1.0, -1.0, 1.0, -1.0].iter()))
                .enumerate()
            {
                nx[gx] = s.n[k];
                dnx[gx] = s.dn[k];
                nb[gx] = s.psi[k];
                dnb[gx] = s.dpsi[k];
                ny[gy] = sg * s.n[k];
                dny[gy] = sg * s.dn[k];
                // α = −θ_yz
                na[gy] = -sg * s.psi[k];
                dna[gy] = -sg * s.dpsi[k];
            }
            let w = wq * l;
            add_outer(&mut mass, &nx, &nx, w * rho * area);
            add_outer(&mut mass, &ny, &ny, w * rho * area);
            add_outer(&mut mass, &na, &na, w * rho * i2 * rot);
            add_outer(&mut mass, &nb, &nb, w * rho * i2 * rot);
            add_outer(&mut stiff, &dnb, &dnb, w * e * i2);
            add_outer(&mut stiff, &dna, &dna, w * e * i2);
            if kga > 0.0 {
                let gx: [f64; 8] = std::array::from_fn(|i| dnx[i] - nb[i]);
                let gy: [f64; 8] = std::array::from_fn(|i| dny[i] + na[i]);
                add_outer(&mut stiff, &gx, &gx, w * kga);
                add_outer(&mut stiff, &gy, &gy, w * kga);
            }
            add_outer(&mut gyro, &na, &nb, w * rho * 2.0 * i2 * gyr);
            add_outer(&mut gyro, &nb, &na, -w * rho * 2.0 * i2 * gyr);
        }
        ElementMatrices {
            mass,
            stiffness: stiff,
            gyroscopic: gyro,
        }
    }
}

/// Timoshenko interpolation functions of one bending plane, coordinates (w1, θ1, w2, θ2) with
/// θ the section rotation: displacement `n`, its z-derivative `dn`, rotation `psi` and its
/// z-derivative `dpsi`, at ξ = z/L.
struct PlaneShapes {
    n: [f64; 4],
    dn: [f64; 4],
    psi: [f64; 4],
    dpsi: [f64; 4],
}

fn plane_shapes(xi: f64, l: f64, phi: f64) -> PlaneShapes {
    let d = 1.0 + phi;
    let (x2, x3) = (xi * xi, xi * xi * xi);
    PlaneShapes {
        n: [
            (1.0 - 3.0 * x2 + 2.0 * x3 + phi * (1.0 - xi)) / d,
            l * (xi - 2.0 * x2 + x3 + phi * (xi - x2) / 2.0) / d,
            (3.0 * x2 - 2.0 * x3 + phi * xi) / d,
            l * (-x2 + x3 + phi * (x2 - xi) / 2.0) / d,
        ],
        dn: [
            (-6.0 * xi + 6.0 * x2 - phi) / (d * l),
            (1.0 - 4.0 * xi + 3.0 * x2 + phi * (1.0 - 2.0 * xi) / 2.0) / d,
            (6.0 * xi - 6.0 * x2 + phi) / (d * l),
            (-2.0 * xi + 3.0 * x2 + phi * (2.0 * xi - 1.0) / 2.0) / d,
        ],
        psi: [
            6.0 * (x2 - xi) / (l * d),
            (1.0 - 4.0 * xi + 3.0 * x2 + phi * (1.0 - xi)) / d,
            6.0 * (xi - x2) / (l * d),
            (-2.0 * xi + 3.0 * x2 + phi * xi) / d,
        ],
        dpsi: [
            6.0 * (2.0 * xi - 1.0) / (l * l * d),
            (-4.0 + 6.0 * xi - phi) / (l * d),
            6.0 * (1.0 - 2.0 * xi) / (l * l * d),
            (-2.0 + 6.0 * xi + phi) / (l * d),
        ],
    }
}

/// A rigid disk: mass, polar and diametral moments of inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disk {
    /// Mass m, kg.
    pub mass_kg: f64,
    /// Polar moment of inertia I_p, kg·m².
    pub ip_kg_m2: f64,
    /// Diametral moment of inertia I_d, kg·m².
    pub id_kg_m2: f64,
}

impl Disk {
    /// A disk of uniform density from its geometry: m = ρπw(d_o² − d_i²)/4,
    /// I_p = m(d_o² + d_i²)/8, I_d = I_p/2 + m w²/12 (Friswell eq. 5.19–5.20).
    pub fn from_geometry(
        density_kg_m3: f64,
        width_m: f64,
        outer_diameter_m: f64,
        inner_diameter_m: f64,
    ) -> Self {
        let m = density_kg_m3
            * std::f64::consts::PI
            * width_m
            * (outer_diameter_m.powi(2) - inner_diameter_m.powi(2))
            / 4.0;
        let ip = m * (outer_diameter_m.powi(2) + inner_diameter_m.powi(2)) / 8.0;
        Disk {
            mass_kg: m,
            ip_kg_m2: ip,
            id_kg_m2: ip / 2.0 + m * width_m * width_m / 12.0,
        }
    }

    /// Mass (diag m, m, I_d, I_d) and gyroscopic (α–β: +I_p, β–α: −I_p) matrices, 4×4.
    pub fn matrices(&self) -> (Mat<f64>, Mat<f64>) {
        let mut m = Mat::<f64>::zeros(4, 4);
        m[(0, 0)] = self.mass_kg;
        m[(1, 1)] = self.mass_kg;
        m[(2, 2)] = self.id_kg_m2;
        m[(3, 3)] = self.id_kg_m2;
        let mut g = Mat::<f64>::zeros(4, 4);
        g[(2, 3)] = self.ip_kg_m2;
        g[(3, 2)] = -self.ip_kg_m2;
        (m, g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steel() -> Material {
        Material {
            density_kg_m3: 7810.0,
            youngs_modulus_pa: 211e9,
            shear_modulus_pa: 81.2e9,
        }
    }

    fn element(shear: bool) -> ShaftElement {
        ShaftElement {
            shear_deformation: shear,
            ..ShaftElement::uniform(0.25, 0.05, 0.01, steel())
        }
    }

    /// K of one plane against the closed form (Friswell eq. 5.101 / Przemieniecki):
    /// EI/((1+Φ)L³)·[[12, 6L, −12, 6L], [6L, (4+Φ)L², −6L, (2−Φ)L²], …]. Gauss quadrature is
    /// exact for these polynomials, so only rounding remains: tolerance 1e-12 relative.
    #[test]
    fn stiffness_matches_closed_form() {
        for shear in [false, true] {
            let el = element(shear);
            let (l, phi) = (el.length_m, el.phi());
            let c = el.material.youngs_modulus_pa * el.second_moment_m4() / ((1.0 + phi) * l.powi(3));
            let k = [
                [12.0, 6.0 * l, -12.0, 6.0 * l],
                [6.0 * l, (4.0 + phi) * l * l, -6.0 * l, (2.0 - phi) * l * l],
                [-12.0, -6.0 * l, 12.0, -6.0 * l],
                [6.0 * l, (2.0 - phi) * l * l, -6.0 * l, (4.0 + phi) * l * l],
            ];
            let m = el.matrices();
            let xz = [0, 3, 4, 7];
            let yz = [1, 2, 5, 6];
            let sg = [1.0, -1.0, 1.0, -1.0];
            let scale = m.stiffness.norm_max();
            for a in 0..4 {
                for b in 0..4 {
                    let want = c * k[a][b];
                    assert!((m.stiffness[(xz[a], xz[b])] - want).abs() < 1e-12 * scale);
                    assert!((m.stiffness[(yz[a], yz[b])] - sg[a] * sg[b] * want).abs() < 1e-12 * scale);
                    // no coupling between the planes without spin
                    assert!(m.stiffness[(xz[a], yz[b])].abs() < 1e-12 * scale);
                }
            }
        }
    }

    /// Total translational mass ρAL: a rigid translation u = 1 in x gives uᵀMu = ρAL.
    /// Rigid rotation check of G: skew-symmetric. Rounding only: 1e-12 relative.
    #[test]
    fn mass_and_gyroscopic_identities() {
        let el = element(true);
        let m = el.matrices();
        let mut u = [0.0; 8];
        u[0] = 1.0;
        u[4] = 1.0;
        let mut utmu = 0.0;
        for i in 0..8 {
            for j in 0..8 {
                utmu += u[i] * m.mass[(i, j)] * u[j];
            }
        }
        let want = el.material.density_kg_m3 * el.area_m2() * el.length_m;
        assert!((utmu - want).abs() < 1e-12 * want, "{utmu} vs {want}");
        let gs = m.gyroscopic.norm_max();
        assert!(gs > 0.0);
        for i in 0..8 {
            for j in 0..8 {
                assert!((m.gyroscopic[(i, j)] + m.gyroscopic[(j, i)]).abs() < 1e-12 * gs);
                assert!((m.mass[(i, j)] - m.mass[(j, i)]).abs() < 1e-12 * m.mass.norm_max());
            }
        }
    }

    /// Solid section: Cowper's κ = 6(1+ν)/(7+6ν) exactly (m = 0).
    #[test]
    fn cowper_solid() {
        let mut el = element(true);
        el.inner_diameter_m = 0.0;
        el.inner_diameter_right_m = 0.0;
        let nu = el.material.poisson_ratio();
        assert!((el.shear_coefficient() - 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)).abs() < 1e-15);
    }
}
