//! Lissajous Tower: a 150 m glass skyscraper (z up), an open tube without caps. Its horizontal
//! section at height z is a superellipse |x'/a|⁴ + |y'/b|⁴ = 1 (x', y' rotated by the twist
//! τ(z)) — large nearly flat sides (zero curvature at their middles), single-curved flanks and
//! four small, highly curved corners — with one corner drawn out into a pointed **prow**: the
//! radius is multiplied by 1 + c·exp(−2|sin((θ − θc)/2)|/w), smooth everywhere except at
//! θ = θc, where the section has a true corner (a turn of about 40°). That corner runs up the
//! whole tower as its one **sharp feature line**.
//!
//! With height the semi-axes (a, b) trace a Lissajous figure (a = 21 + 2.5 sin πζ,
//! b = 14.5 + 1.5 sin(2πζ + π/3), ζ = z/150) and the section twists by 23°, so the crease line
//! moves smoothly around the tower.
//!
//! Layout: 40 quads around × 25 up (1000 panels, 6 m high). Each section is parametrised by
//! arc length plus 4 m per radian of turning, so highly curved corners get narrower panels and
//! F stays smooth at every edge (< 10° between neighbouring triangles). F refines each panel
//! 8 × 8 (128 000 triangles); column 0 of both grids lies on the crease, so F's crease is exactly
//! along mesh edges, and the layout's `lines` hold the one polyline of crease vertices, bottom to
//! top. Glass costs, kink 1°, divergence 3 mm, deviation 50 mm.

use super::{grid_meshes, Dataset};
use glam::{DVec2, DVec3};
use crate::math as m;
use std::f64::consts::{PI, TAU};

/// Tower height, metres.
pub const HEIGHT: f64 = 150.0;
/// Panels around and up; F subdivisions per panel edge.
const NU: usize = 40;
const NV: usize = 25;
const SUB: usize = 8;
/// Prow: relative bulge c and angular width w (radians).
const PROW: f64 = 0.15;
const PROW_WIDTH: f64 = 0.35;
/// Fine samples per section used for the arc-length parametrisation.
const SAMPLES: usize = 4096;
/// Extra parameter length per radian of turning (metres).
const TURN_WEIGHT: f64 = 4.0;

/// The section at one height: semi-axes, twist and the crease angle.
struct Section {
    a: f64,
    b: f64,
    tau: f64,
    crease: f64,
}

fn section(z: f64) -> Section {
    let zeta = z / HEIGHT;
    let a = 21.0 + 2.5 * m::sin(PI * zeta);
    let b = 14.5 + 1.5 * m::sin(TAU * zeta + PI / 3.0);
    let tau = 0.4 * zeta;
    // The superellipse's corner in the first quadrant (where x'/a = y'/b).
    Section {
        a,
        b,
        tau,
        crease: tau + m::atan(b / a),
    }
}

/// Point of the section at polar angle theta.
fn point(s: &Section, theta: f64) -> DVec2 {
    let t = theta - s.tau;
    let r_se = m::powf((m::cos(t) / s.a).powi(4) + (m::sin(t) / s.b).powi(4), -0.25);
    let prow = PROW * m::exp(-2.0 * m::sin((theta - s.crease) * 0.5).abs() / PROW_WIDTH);
    r_se * (1.0 + prow) * DVec2::new(m::cos(theta), m::sin(theta))
}

/// `n` points of the section at height z, counter-clockwise from the crease, spaced evenly in
/// arc length + TURN_WEIGHT × turning angle (the corner's own turn not counted).
fn row(z: f64, n: usize) -> Vec<DVec3> {
    let s = section(z);
    let theta = |k: f64| s.crease + TAU * k / SAMPLES as f64;
    let pts: Vec<DVec2> = (0..=SAMPLES).map(|k| point(&s, theta(k as f64))).collect();
    let seg: Vec<DVec2> = pts.windows(2).map(|w| w[1] - w[0]).collect();
    // turn[k] = turning at sample k (between seg[k-1] and seg[k]); 0 at the crease (k = 0, M).
    let mut turn = vec![0.0; SAMPLES + 1];
    for k in 1..SAMPLES {
        turn[k] = seg[k - 1].angle_to(seg[k]).abs();
    }
    let mut cum = vec![0.0; SAMPLES + 1];
    for k in 0..SAMPLES {
        cum[k + 1] = cum[k] + seg[k].length() + TURN_WEIGHT * 0.5 * (turn[k] + turn[k + 1]);
    }
    let total = cum[SAMPLES];
    let mut k = 0;
    (0..n)
        .map(|i| {
            let target = total * i as f64 / n as f64;
            while cum[k + 1] <= target {
                k += 1;
            }
            let frac = (target - cum[k]) / (cum[k + 1] - cum[k]);
            let p = point(&s, theta(k as f64 + frac));
            DVec3::new(p.x, p.y, z)
        })
        .collect()
}

pub fn generate() -> Dataset {
    let (nu, nv) = (NU * SUB, NV * SUB);
    let rows: Vec<Vec<DVec3>> = (0..=nv)
        .map(|j| row(HEIGHT * j as f64 / nv as f64, nu))
        .collect();
    // Counter-clockwise sections × up = outward normals.
    let (surface, mut layout) = grid_meshes(&rows, SUB, true, false);
    layout.lines = vec![(0..=NV).map(|j| (j * NU) as u32).collect()];
    Dataset {
        name: "tower",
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
    fn datasets_tower_structure() {
        let d = generate();
        assert_eq!(d.layout.faces.len(), 1000);
        assert!(d.layout.faces.iter().all(|f| f.len() == 4));
        assert!(d.surface.faces.len() >= 16 * d.layout.faces.len());
        let worst = check_common(&d);
        assert!(worst < 1e-9, "layout vertices are F vertices: {worst}");
        let (lo, hi) = d
            .surface
            .vertices
            .iter()
            .fold((DVec3::MAX, DVec3::MIN), |(l, h), &p| (l.min(p), h.max(p)));
        assert!((hi.z - lo.z - HEIGHT).abs() < 1e-9);
        assert!(hi.x - lo.x > 30.0 && hi.y - lo.y > 20.0, "{lo} {hi}");
        // Outward normals: pointing away from the section's centre.
        for f in 0..d.surface.faces.len() {
            let [a, b, c] = tri(&d.surface, f);
            let m = (a + b + c) / 3.0;
            assert!((b - a).cross(c - a).truncate().dot(m.truncate()) > 0.0);
        }
    }

    #[test]
    fn datasets_tower_crease() {
        let d = generate();
        let (s, l) = (&d.surface, &d.layout);
        let cols = (NU * SUB) as u32;
        // The one marked polyline runs bottom to top through the crease vertices (F column 0).
        assert_eq!(l.lines.len(), 1);
        let line = &l.lines[0];
        assert_eq!(line.len(), NV + 1);
        for (j, &v) in line.iter().enumerate() {
            assert_eq!(l.vertices[v as usize], s.vertices[j * SUB * cols as usize]);
        }
        // Crease edges of F: between F vertices (0, j) and (0, j+1).
        let is_crease = |a: u32, b: u32| a % cols == 0 && b % cols == 0 && a.abs_diff(b) == cols;
        let smooth = max_dihedral(s, &is_crease);
        assert!(smooth < 10.0, "dihedral away from the crease {smooth}°");
        let dir = check_manifold(s, "surface");
        let normal = |f: usize| {
            let [a, b, c] = tri(s, f);
            (b - a).cross(c - a).normalize()
        };
        let mut min_crease = f64::INFINITY;
        for j in 0..(NV * SUB) as u32 {
            let (a, b) = (j * cols, (j + 1) * cols);
            let (f, g) = (dir[&(a, b)], dir[&(b, a)]);
            min_crease = min_crease.min(normal(f).dot(normal(g)).acos().to_degrees());
        }
        assert!(min_crease > 20.0, "crease dihedral {min_crease}°");
        println!("tower: crease ≥ {min_crease:.1}°, elsewhere ≤ {smooth:.2}°");
    }
}
