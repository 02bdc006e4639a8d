//! Build a finite-element rotor (eq. 22) in code, in a few lines, with the same validation and
//! the same errors as the FE rotor file ([`super::fe::assembly`]): the builder fills an
//! [`FeRotorSpec`] and [`RotorBuilder::build`] assembles it exactly as a file would be.
//!
//! Defaults: one material, steel (ρ = 7810 kg/m³, E = 211 GPa, ν = 0.3), used by every shaft
//! section and geometric disk unless [`RotorBuilder::material`] names another; the actuator
//! bearing at node 0 unless [`RotorBuilder::actuator_node`] says otherwise; no unbalance.
//!
//! ```
//! use hydrorotor::rotor::RotorBuilder;
//! use hydrorotor::units::Hz;
//! // Friswell et al. (2010) Example 5.9.1 style: 1.5 m shaft of six elements, two disks,
//! // two isotropic bearings at the ends.
//! let rotor = RotorBuilder::new()
//!     .shaft(6, 1.5, 0.05, 0.0)
//!     .disk(2, 0.07, 0.28, 0.05)
//!     .disk(4, 0.07, 0.35, 0.05)
//!     .bearing(0, 1e6, 0.0)
//!     .bearing(6, 1e6, 0.0)
//!     .actuator_node(6)
//!     .build()
//!     .unwrap();
//! assert_eq!(rotor.n_dof(), 7 * 4);
//! let modes = hydrorotor::rotor::modal::modes_at(&rotor, Hz(0.0)).unwrap();
//! assert!(modes[0].freq_hz > 10.0 && modes[0].freq_hz < 20.0, "{}", modes[0].freq_hz);
//! ```

use super::fe::assembly::{
    BearingSpec, DiskSpec, FeRotorSpec, MaterialSpec, PointMassSpec, ShaftSpec, UnbalanceSpec,
};
use super::file::RotorFile;
use super::RotorModel;
use crate::error::Result;

/// Builder of an FE rotor; see the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct RotorBuilder {
    spec: FeRotorSpec,
    material: String,
}

impl Default for RotorBuilder {
    fn default() -> Self {
        RotorBuilder::new()
    }
}

impl RotorBuilder {
    /// An empty rotor with the steel material defined and selected, actuator at node 0.
    pub fn new() -> Self {
        RotorBuilder {
            spec: FeRotorSpec {
                actuator_node: 0,
                material: vec![MaterialSpec {
                    name: "steel".into(),
                    density_kg_m3: 7810.0,
                    youngs_modulus_pa: 211e9,
                    shear_modulus_pa: None,
                    poisson_ratio: Some(0.3),
                }],
                shaft: Vec::new(),
                disk: Vec::new(),
                point_mass: Vec::new(),
                bearing: Vec::new(),
                unbalance: Vec::new(),
            },
            material: "steel".into(),
        }
    }

    /// Define a material and use it for the shaft sections and disks added after this call.
    pub fn material(
        mut self,
        name: &str,
        density_kg_m3: f64,
        youngs_modulus_pa: f64,
        poisson_ratio: f64,
    ) -> Self {
        self.spec.material.push(MaterialSpec {
            name: name.into(),
            density_kg_m3,
            youngs_modulus_pa,
            shear_modulus_pa: None,
            poisson_ratio: Some(poisson_ratio),
        });
        self.material = name.into();
        self
    }

    /// `count` equal Timoshenko elements of total length `length_m` (the next `count` elements
    /// along the shaft; element k joins nodes k and k+1).
    pub fn shaft(
        mut self,
        count: usize,
        length_m: f64,
        outer_diameter_m: f64,
        inner_diameter_m: f64,
    ) -> Self {
        self.spec.shaft.push(ShaftSpec {
            length_m: length_m / count.max(1) as f64,
            outer_diameter_m,
            inner_diameter_m,
            material: self.material.clone(),
            count: Some(count),
            shear_deformation: None,
            rotary_inertia: None,
            gyroscopic: None,
            outer_diameter_right_m: None,
            inner_diameter_right_m: None,
            shear_method: None,
            node: None,
        });
        self
    }

    /// A disk at `node` from its geometry (width, outer and bore diameter) and the current
    /// material.
    pub fn disk(mut self, node: usize, width_m: f64, outer_diameter_m: f64, inner_diameter_m: f64) -> Self {
        self.spec.disk.push(DiskSpec {
            node,
            mass_kg: None,
            ip_kg_m2: None,
            id_kg_m2: None,
            width_m: Some(width_m),
            outer_diameter_m: Some(outer_diameter_m),
            inner_diameter_m: Some(inner_diameter_m),
            material: Some(self.material.clone()),
        });
        self
    }

    /// A disk at `node` from its mass and polar and diametral moments of inertia.
    pub fn disk_inertia(mut self, node: usize, mass_kg: f64, ip_kg_m2: f64, id_kg_m2: f64) -> Self {
        self.spec.disk.push(DiskSpec {
            node,
            mass_kg: Some(mass_kg),
            ip_kg_m2: Some(ip_kg_m2),
            id_kg_m2: Some(id_kg_m2),
            width_m: None,
            outer_diameter_m: None,
            inner_diameter_m: None,
            material: None,
        });
        self
    }

    /// A point mass at `node`.
    pub fn point_mass(mut self, node: usize, mass_kg: f64) -> Self {
        self.spec.point_mass.push(PointMassSpec {
            node,
            mass_kg,
            mass_y_kg: None,
        });
        self
    }

    /// An isotropic bearing at `node`: k_xx = k_yy = `k_n_per_m`, c_xx = c_yy = `c_ns_per_m`,
    /// no cross terms.
    pub fn bearing(self, node: usize, k_n_per_m: f64, c_ns_per_m: f64) -> Self {
        self.bearing_xy(node, [k_n_per_m, k_n_per_m], [c_ns_per_m, c_ns_per_m])
    }

    /// An orthotropic bearing at `node`: stiffness `[k_xx, k_yy]` N/m, damping `[c_xx, c_yy]`
    /// N·s/m, no cross terms. Cross-coupled or speed-dependent bearings: [`Self::bearing_spec`].
    pub fn bearing_xy(self, node: usize, k_n_per_m: [f64; 2], c_ns_per_m: [f64; 2]) -> Self {
        self.bearing_spec(BearingSpec::orthotropic(node, k_n_per_m, c_ns_per_m))
    }

    /// Any bearing, as in the file's `[[bearing]]` table (cross terms, tables over speed).
    pub fn bearing_spec(mut self, bearing: BearingSpec) -> Self {
        self.spec.bearing.push(bearing);
        self
    }

    /// A rotating unbalance m·e at `node`, phase φ (F_x = m e Ω² cos(Ωt + φ)).
    pub fn unbalance(mut self, node: usize, magnitude_kg_m: f64, phase_deg: f64) -> Self {
        self.spec.unbalance.push(UnbalanceSpec {
            node,
            magnitude_kg_m,
            phase_deg,
        });
        self
    }

    /// The node whose bearing carries the active chamber system (J_L picks its x, y).
    pub fn actuator_node(mut self, node: usize) -> Self {
        self.spec.actuator_node = node;
        self
    }

    /// The specification built so far (the file form: `toml::to_string` of it is a rotor file).
    pub fn spec(&self) -> &FeRotorSpec {
        &self.spec
    }

    /// Validate and assemble, with the errors the rotor file reader gives (origin `builder`).
    pub fn build(&self) -> Result<RotorModel> {
        RotorFile::Fe(Box::new(self.spec.clone())).to_model("rotor builder")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The builder and the equivalent FE file give the same matrices (exactly: same spec).
    #[test]
    fn same_model_as_the_file() {
        let built = RotorBuilder::new()
            .shaft(4, 1.0, 0.05, 0.0)
            .disk(2, 0.07, 0.28, 0.05)
            .bearing(0, 1e6, 10.0)
            .bearing(4, 1e6, 10.0)
            .unbalance(2, 1e-4, 0.0)
            .actuator_node(4);
        let text = crate::io::to_toml_string(built.spec()).unwrap();
        let from_file = super::super::file::rotor_from_toml_str(&text, "t.toml").unwrap();
        let m = built.build().unwrap();
        assert_eq!(m.mass, from_file.mass);
        assert_eq!(m.stiffness, from_file.stiffness);
        assert_eq!(m.gyroscopic, from_file.gyroscopic);
        assert_eq!(m.unbalance, from_file.unbalance);
    }

    /// Bad input is refused at build() with the file reader's message.
    #[test]
    fn bad_input_refused_at_build() {
        let e = RotorBuilder::new()
            .shaft(2, 1.0, -0.05, 0.0)
            .bearing(0, 1e6, 0.0)
            .build()
            .unwrap_err();
        let s = e.to_string();
        assert!(
            s.contains("rotor builder") && s.contains("outer_diameter_m"),
            "{s}"
        );
        let e = RotorBuilder::new()
            .shaft(2, 1.0, 0.05, 0.0)
            .bearing(9, 1e6, 0.0)
            .build()
            .unwrap_err();
        assert!(e.to_string().contains('9'), "{e}");
    }
}
