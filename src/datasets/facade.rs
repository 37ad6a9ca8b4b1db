//! Facade Design Study: a freeform glass façade 60 m long (x) and 20 m high (z) that bulges
//! towards the viewers in +y, its front side. It is a height field y = h(x, z) built from four
//! regions along x, blended by C-infinity steps 8 m wide centred at x = 15, 30 and 45 m:
//!
//! * x ∈ [0, 11]: **nearly flat** — a sphere cap of radius 1000 m (sag under 1 mm per panel);
//! * x ∈ [19, 26]: **single-curved, vertical generator** — a bulge depending on x only
//!   (radius of curvature about 17 m at its crest, x = 22.5 m);
//! * x ∈ [34, 41]: **single-curved, horizontal generator** — an arch depending on z only
//!   (radius about 68 m at mid-height);
//! * x ∈ [49, 60]: **double-curved** — a Gaussian dome (synclastic at its top, radii 14 and
//!   20 m, anticlastic on its flanks).
//!
//! The transition zones are double-curved as well; the whole surface is C-infinity (no creases)
//! with curvature radii of 8 m or more everywhere.
//! Layout: 40 × 10 quads of 1.5 m × 2 m (400 panels); F refines each panel 8 × 8 (128 triangles
//! per panel, 51 200 in all). Glass costs, kink 1°, divergence 3 mm, deviation 50 mm.

use super::{grid_meshes, smooth_step, Dataset};
use glam::DVec3;
use crate::math as m;

/// Façade length (x) and height (z), metres.
pub const LENGTH: f64 = 60.0;
pub const HEIGHT: f64 = 20.0;
/// Panels along x and z; F subdivisions per panel edge.
const NX: usize = 40;
const NZ: usize = 10;
const SUB: usize = 8;

/// Partition-of-unity weights of the four regions at x.
fn weights(x: f64) -> [f64; 4] {
    let s = |c: f64| smooth_step((x - c) / 8.0 + 0.5);
    let (s1, s2, s3) = (s(15.0), s(30.0), s(45.0));
    [1.0 - s1, s1 - s2, s2 - s3, s3]
}

/// The region shapes, each defined everywhere.
fn regions(x: f64, z: f64) -> [f64; 4] {
    use std::f64::consts::PI;
    let flat = -((x - 7.5).powi(2) + (z - 10.0).powi(2)) / 2000.0;
    let vertical = 0.2 + 0.6 * (1.0 + m::cos(2.0 * PI * (x - 22.5) / 20.0));
    let horizontal = 0.2 + 0.6 * m::sin(PI * z / HEIGHT);
    let dome = 0.3 + 1.8 * m::exp(-((x - 54.0).powi(2) / 72.0 + (z - 11.0).powi(2) / 50.0));
    [flat, vertical, horizontal, dome]
}

/// The façade's bulge towards the front (+y) at (x, z).
pub fn height(x: f64, z: f64) -> f64 {
    let (w, f) = (weights(x), regions(x, z));
    (0..4).map(|k| w[k] * f[k]).sum()
}

pub fn generate() -> Dataset {
    let (nu, nv) = (NX * SUB, NZ * SUB);
    let rows: Vec<Vec<DVec3>> = (0..=nv)
        .map(|j| {
            let z = HEIGHT * j as f64 / nv as f64;
            (0..=nu)
                .map(|i| {
                    let x = LENGTH * i as f64 / nu as f64;
                    DVec3::new(x, height(x, z), z)
                })
                .collect()
        })
        .collect();
    // ∂P/∂x × ∂P/∂z points to -y; flip so the front (+y) is counter-clockwise.
    let (surface, layout) = grid_meshes(&rows, SUB, false, true);
    Dataset {
        name: "facade",
        surface,
        layout,
        paths: Vec::new(),
        kink_deg: 1.0,
        divergence_mm: 3.0,
        deviation_mm: 50.0,
        costs: "glass",
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::*;

    #[test]
    fn datasets_facade_structure() {
        let d = generate();
        assert_eq!(d.layout.faces.len(), 400);
        assert!(d.layout.faces.iter().all(|f| f.len() == 4));
        assert!(d.surface.faces.len() >= 16 * d.layout.faces.len());
        assert!(d.layout.lines.is_empty() && d.paths.is_empty());
        let worst = check_common(&d);
        assert!(worst < 1e-9, "layout vertices are F vertices: {worst}");
        // Front side is +y.
        for f in 0..d.surface.faces.len() {
            let [a, b, c] = tri(&d.surface, f);
            assert!((b - a).cross(c - a).y > 0.0);
        }
        // Smooth: no crease anywhere.
        let dh = max_dihedral(&d.surface, &|_, _| false);
        assert!(dh < 3.0, "max dihedral {dh}");
        println!("facade: max dihedral {dh:.2}°");
    }

    /// Second derivatives by central differences: (h_xx, h_zz, h_xz).
    fn hessian(x: f64, z: f64) -> (f64, f64, f64) {
        let e = 1e-3;
        let h = height;
        let hxx = (h(x + e, z) - 2.0 * h(x, z) + h(x - e, z)) / (e * e);
        let hzz = (h(x, z + e) - 2.0 * h(x, z) + h(x, z - e)) / (e * e);
        let hxz =
            (h(x + e, z + e) - h(x + e, z - e) - h(x - e, z + e) + h(x - e, z - e)) / (4.0 * e * e);
        (hxx, hzz, hxz)
    }

    #[test]
    fn datasets_facade_regions() {
        for z in [2.0, 10.0, 18.0] {
            // Nearly flat: curvature radius ≥ 500 m.
            let (a, b, c) = hessian(6.0, z);
            assert!(a.abs().max(b.abs()).max(c.abs()) < 2e-3, "flat {a} {b} {c}");
            // Vertical generator: curved in x only.
            let (a, b, c) = hessian(22.5, z);
            assert!(
                a < -0.04 && b.abs() < 1e-4 && c.abs() < 1e-4,
                "vertical {a} {b} {c}"
            );
            // Horizontal generator: curved in z only.
            let (a, b, c) = hessian(37.5, z);
            assert!(
                a.abs() < 1e-4 && c.abs() < 1e-4 && b < -0.002,
                "horizontal {a} {b} {c}"
            );
        }
        // Double-curved dome top: both curvatures clearly nonzero, same sign.
        let (a, b, _) = hessian(54.0, 11.0);
        assert!(a < -0.01 && b < -0.01);
        // Anticlastic flank.
        let (a, b, c) = hessian(54.0, 17.0);
        assert!(a * b - c * c < -1e-4, "saddle {a} {b} {c}");
    }
}
