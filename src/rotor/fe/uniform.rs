//! A scalable test rotor: the shaft of Friswell et al. (2010) Example 5.9.1 (1.5 m steel,
//! 50 mm diameter) cut into N equal Timoshenko elements, its two disks at 1/3 and 2/3 of the
//! length, and two damped bearings at the ends (1 MN/m in x, 1.2 MN/m in y, 200 N·s/m) —
//! the model the size benchmarks and the sparse-versus-dense tests run at every N.

use super::assembly::{BearingSpec, DiskSpec, FeRotorSpec, MaterialSpec, ShaftSpec, UnbalanceSpec};

/// The uniform rotor of `n_elements` elements (≥ 3); the actuator sits on the bearing at the
/// last node.
pub fn uniform_rotor(n_elements: usize) -> FeRotorSpec {
    let n = n_elements.max(3);
    let disk = |node: usize, od: f64| DiskSpec {
        node,
        mass_kg: None,
        ip_kg_m2: None,
        id_kg_m2: None,
        width_m: Some(0.07),
        outer_diameter_m: Some(od),
        inner_diameter_m: Some(0.05),
        material: Some("steel".into()),
    };
    let bearing = |node: usize| BearingSpec::orthotropic(node, [1e6, 1.2e6], [200.0, 200.0]);
    FeRotorSpec {
        actuator_node: n,
        material: vec![MaterialSpec {
            name: "steel".into(),
            density_kg_m3: 7810.0,
            youngs_modulus_pa: 211e9,
            shear_modulus_pa: Some(81.2e9),
            poisson_ratio: None,
        }],
        shaft: vec![ShaftSpec {
            length_m: 1.5 / n as f64,
            outer_diameter_m: 0.05,
            inner_diameter_m: 0.0,
            material: "steel".into(),
            count: Some(n),
            shear_deformation: None,
            rotary_inertia: None,
            gyroscopic: None,
            outer_diameter_right_m: None,
            inner_diameter_right_m: None,
            shear_method: None,
            node: None,
        }],
        disk: vec![disk(n / 3, 0.28), disk(2 * n / 3, 0.35)],
        point_mass: Vec::new(),
        bearing: vec![bearing(0), bearing(n)],
        unbalance: vec![
            UnbalanceSpec {
                node: n / 3,
                magnitude_kg_m: 1e-4,
                phase_deg: 0.0,
            },
            UnbalanceSpec {
                node: 2 * n / 3,
                magnitude_kg_m: 1e-4,
                phase_deg: 90.0,
            },
        ],
    }
}
