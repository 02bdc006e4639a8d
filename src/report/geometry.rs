//! The rotor's geometry from its FE description: a side-view drawing (SVG) of the shaft
//! elements, disks, point masses, bearings and the actuator node, and the element table.

use super::html::escape;
use crate::error::Result;
use crate::rotor::fe::assembly::{Coefficient, FeRotorSpec};
use std::f64::consts::PI;

/// One shaft element placed on the axis.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedElement {
    /// Element number (1-based, in file order with `count` expanded).
    pub number: usize,
    /// Left node.
    pub node: usize,
    /// Axial position of the left node, m.
    pub z_m: f64,
    /// Length, m.
    pub length_m: f64,
    /// Outer diameter left, right, m.
    pub outer_m: [f64; 2],
    /// Inner diameter left, right, m.
    pub inner_m: [f64; 2],
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Young's modulus, Pa.
    pub youngs_pa: f64,
    /// Mass ρ ∫A dz (frustum of an annulus), kg.
    pub mass_kg: f64,
}

/// The geometry of an FE rotor.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Shaft elements.
    pub elements: Vec<PlacedElement>,
    /// Axial position of every node, m.
    pub node_z_m: Vec<f64>,
    /// Disks: node, mass (kg), outer diameter (m, when given by geometry), width (m).
    pub disks: Vec<(usize, f64, Option<f64>, Option<f64>)>,
    /// Point masses: node, mass kg.
    pub point_masses: Vec<(usize, f64)>,
    /// Bearings: node, name, k_xx N/m at its first table row (or the constant).
    pub bearings: Vec<(usize, String, f64)>,
    /// The actuator's node.
    pub actuator_node: usize,
}

fn first(c: &Coefficient) -> f64 {
    match c {
        Coefficient::Value(v) => *v,
        Coefficient::Table(t) => t.first().copied().unwrap_or(f64::NAN),
    }
}

/// Mass of a tapered annular element: ρ L π/12 (D_l² + D_l D_r + D_r² − same for the bore).
fn frustum_mass(rho: f64, l: f64, o: [f64; 2], i: [f64; 2]) -> f64 {
    let a = |d: [f64; 2]| d[0] * d[0] + d[0] * d[1] + d[1] * d[1];
    rho * l * PI / 12.0 * (a(o) - a(i))
}

impl Geometry {
    /// The geometry of `spec` (validated as the assembly does).
    pub fn of(spec: &FeRotorSpec) -> Result<Self> {
        let placed = spec.placed_elements()?;
        let n_nodes = placed.iter().map(|(n, _)| n + 2).max().unwrap_or(1);
        let mut z = vec![f64::NAN; n_nodes];
        z[0] = 0.0;
        let mut elements = Vec::new();
        for (k, (node, e)) in placed.iter().enumerate() {
            let z0 = z[*node];
            if z[node + 1].is_nan() {
                z[node + 1] = z0 + e.length_m;
            }
            let o = [e.outer_diameter_m, e.outer_diameter_right_m];
            let i = [e.inner_diameter_m, e.inner_diameter_right_m];
            elements.push(PlacedElement {
                number: k + 1,
                node: *node,
                z_m: z0,
                length_m: e.length_m,
                outer_m: o,
                inner_m: i,
                density_kg_m3: e.material.density_kg_m3,
                youngs_pa: e.material.youngs_modulus_pa,
                mass_kg: frustum_mass(e.material.density_kg_m3, e.length_m, o, i),
            });
        }
        let density = |name: &Option<String>| {
            name.as_ref()
                .and_then(|n| spec.material.iter().find(|m| &m.name == n))
                .map(|m| m.density_kg_m3)
        };
        let disks = spec
            .disk
            .iter()
            .map(|d| {
                let m = d.mass_kg.unwrap_or_else(|| {
                    match (density(&d.material), d.width_m, d.outer_diameter_m) {
                        (Some(r), Some(w), Some(o)) => {
                            crate::rotor::fe::element::Disk::from_geometry(
                                r,
                                w,
                                o,
                                d.inner_diameter_m.unwrap_or(0.0),
                            )
                            .mass_kg
                        }
                        _ => f64::NAN,
                    }
                });
                (d.node, m, d.outer_diameter_m, d.width_m)
            })
            .collect();
        let point_masses = spec.point_mass.iter().map(|p| (p.node, p.mass_kg)).collect();
        let bearings = spec
            .bearing
            .iter()
            .map(|b| {
                (
                    b.node,
                    b.name
                        .clone()
                        .unwrap_or_else(|| format!("bearing at node {}", b.node)),
                    first(&b.k_xx_n_m),
                )
            })
            .collect();
        Ok(Geometry {
            elements,
            node_z_m: z,
            disks,
            point_masses,
            bearings,
            actuator_node: spec.actuator_node,
        })
    }

    /// Overall length, m.
    pub fn length_m(&self) -> f64 {
        self.node_z_m
            .iter()
            .copied()
            .filter(|z| z.is_finite())
            .fold(0.0, f64::max)
    }

    /// Shaft mass, kg.
    pub fn shaft_mass_kg(&self) -> f64 {
        self.elements.iter().map(|e| e.mass_kg).fold(0.0, |a, b| a + b)
    }

    /// A side view as an SVG document (axial scale and diameter scale given in the caption).
    pub fn svg(&self) -> String {
        let (w, h) = (1100.0, 340.0);
        let (x0, x1) = (60.0, w - 60.0);
        let len = self.length_m().max(f64::MIN_POSITIVE);
        let sx = (x1 - x0) / len;
        let shaft_d = self
            .elements
            .iter()
            .flat_map(|e| e.outer_m)
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        // A disk given by its inertia only is drawn at twice the largest shaft diameter.
        let disk_d = |od: Option<f64>| od.unwrap_or(2.0 * shaft_d);
        let max_d = self.disks.iter().map(|d| disk_d(d.2)).fold(shaft_d, f64::max);
        // Diameters drawn on their own scale: the largest spans 180 px.
        let sy = 180.0 / max_d;
        let yc = 150.0;
        let zx = |z: f64| x0 + z * sx;
        let mut s = format!(
            "<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
             <rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n"
        );
        // Shaft elements: outer outline filled, bore white.
        for e in &self.elements {
            let (a, b) = (zx(e.z_m), zx(e.z_m + e.length_m));
            let poly = |d: [f64; 2], fill: &str, stroke: &str| {
                format!(
                    "<polygon points=\"{a:.2},{:.2} {b:.2},{:.2} {b:.2},{:.2} {a:.2},{:.2}\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"0.8\"/>\n",
                    yc - d[0] * sy / 2.0,
                    yc - d[1] * sy / 2.0,
                    yc + d[1] * sy / 2.0,
                    yc + d[0] * sy / 2.0
                )
            };
            s.push_str(&poly(e.outer_m, "#a9b8c9", "#334455"));
            if e.inner_m[0] > 0.0 || e.inner_m[1] > 0.0 {
                s.push_str(&poly(e.inner_m, "#ffffff", "#334455"));
            }
        }
        s.push_str(&format!(
            "<line x1=\"{x0}\" y1=\"{yc}\" x2=\"{x1}\" y2=\"{yc}\" stroke=\"#555555\" stroke-dasharray=\"8 3 2 3\" stroke-width=\"0.7\"/>\n"
        ));
        // Disks.
        for (node, m, od, width) in &self.disks {
            let z = self.node_z_m.get(*node).copied().unwrap_or(f64::NAN);
            if !z.is_finite() {
                continue;
            }
            let hgt = disk_d(*od) * sy;
            let wid = width.map(|b| (b * sx).max(4.0)).unwrap_or(10.0);
            s.push_str(&format!(
                "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{wid:.2}\" height=\"{hgt:.2}\" fill=\"#d98c3f\" stroke=\"#7a4a12\" stroke-width=\"0.8\" opacity=\"0.9\"/>\n",
                zx(z) - wid / 2.0,
                yc - hgt / 2.0
            ));
            s.push_str(&format!(
                "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\">disk {:.3} kg</text>\n",
                zx(z),
                yc - hgt / 2.0 - 6.0,
                m
            ));
        }
        for (node, m) in &self.point_masses {
            if let Some(z) = self.node_z_m.get(*node).filter(|z| z.is_finite()) {
                s.push_str(&format!(
                    "<circle cx=\"{:.2}\" cy=\"{yc}\" r=\"6\" fill=\"#6a3d9a\"/>\n<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{:.3} kg</text>\n",
                    zx(*z),
                    zx(*z),
                    yc - 12.0,
                    m
                ));
            }
        }
        // Bearings: a triangle to ground below the node, labelled with k_xx.
        let yb = yc + 100.0;
        for (i, (node, name, k)) in self.bearings.iter().enumerate() {
            if let Some(z) = self.node_z_m.get(*node).filter(|z| z.is_finite()) {
                let x = zx(*z);
                let act = *node == self.actuator_node;
                let colour = if act { "#b3261e" } else { "#2c6e2c" };
                s.push_str(&format!(
                    "<polygon points=\"{x:.2},{:.2} {:.2},{:.2} {:.2},{:.2}\" fill=\"{colour}\"/>\n<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{colour}\" stroke-width=\"2\"/>\n",
                    yb - 18.0,
                    x - 10.0,
                    yb,
                    x + 10.0,
                    yb,
                    x - 14.0,
                    yb + 2.0,
                    x + 14.0,
                    yb + 2.0
                ));
                // Labels alternate rows so that neighbouring bearings do not overlap.
                let row = (i % 2) as f64 * 15.0;
                // Labels near an end grow inwards so that they stay on the drawing.
                let anchor = if x < 0.25 * w {
                    "start"
                } else if x > 0.75 * w {
                    "end"
                } else {
                    "middle"
                };
                let tx = match anchor {
                    "start" => x - 12.0,
                    "end" => x + 12.0,
                    _ => x,
                };
                s.push_str(&format!(
                    "<text x=\"{tx:.2}\" y=\"{:.2}\" text-anchor=\"{anchor}\" fill=\"{colour}\">{} (k {:.2e} N/m){}</text>\n",
                    yb + 18.0 + row,
                    escape(name),
                    k,
                    if act { " — actuator" } else { "" }
                ));
            }
        }
        // Node numbers along the axis.
        let step = (self.node_z_m.len() / 25).max(1);
        for (n, z) in self.node_z_m.iter().enumerate() {
            if z.is_finite() && (n % step == 0 || n + 1 == self.node_z_m.len()) {
                s.push_str(&format!(
                    "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\" fill=\"#555555\" font-size=\"10\">{n}</text>\n",
                    zx(*z),
                    h - 12.0
                ));
            }
        }
        s.push_str(&format!(
            "<text x=\"{x0}\" y=\"{:.2}\" fill=\"#555555\" font-size=\"10\">node</text>\n",
            h - 26.0
        ));
        if !self.bearings.iter().any(|b| b.0 == self.actuator_node) {
            if let Some(z) = self.node_z_m.get(self.actuator_node).filter(|z| z.is_finite()) {
                s.push_str(&format!(
                    "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\" fill=\"#b3261e\">actuator</text>\n",
                    zx(*z),
                    yb + 18.0
                ));
            }
        }
        s.push_str("</svg>\n");
        s
    }
}
