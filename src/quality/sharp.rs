//! Sharp feature detection (SPEC section 4): a seam is sharp when the angle between F's normals
//! at 1% of the seam's length (at most 5 cm) on either side, the largest over its samples,
//! exceeds `sharp_auto_deg`. The two end samples (layout vertices) are left out of the
//! maximum: there the sideways probes of a seam that merely ends on a crease straddle it.

use glam::DVec3;

use super::metrics::angle_deg;
use crate::geom::{Layout, SharpSource, Surface};

/// The largest normal angle (degrees) across layout edge `e` over its curve points.
pub fn crease_angle(surface: &Surface, layout: &Layout, e: usize, curve_points: &[DVec3], metres_per_unit: f64) -> f64 {
    let edge = &layout.edges[e];
    let [a, b] = edge.vertices.map(|i| layout.vertices[i as usize]);
    let len = (b - a).length();
    let h = (0.01 * len).min(0.05 / metres_per_unit);
    let t = (b - a) / len.max(1e-300);
    let mut worst: f64 = 0.0;
    // The end samples are layout vertices, where other seams meet: a crease running through the
    // vertex (along another seam) is not a crease across this one. Judge the inner samples.
    let inner = if curve_points.len() >= 3 { &curve_points[1..curve_points.len() - 1] } else { curve_points };
    for &c in inner {
        let n = surface.closest(c).normal;
        let side = n.cross(t).normalize_or_zero();
        if side == DVec3::ZERO {
            continue;
        }
        let n1 = surface.closest(c + side * h).normal;
        let n2 = surface.closest(c - side * h).normal;
        worst = worst.max(angle_deg(n1, n2));
    }
    worst
}

/// Marks seams whose crease angle exceeds `threshold_deg` as auto-sharp (marked ones stay marked).
/// Returns the number of seams newly marked.
pub fn detect(surface: &Surface, layout: &mut Layout, curve_points: &[Vec<DVec3>], threshold_deg: f64, metres_per_unit: f64) -> usize {
    let mut n = 0;
    for e in 0..layout.edges.len() {
        if !layout.edges[e].is_seam() || layout.edges[e].sharp.is_some() {
            continue;
        }
        if crease_angle(surface, layout, e, &curve_points[e], metres_per_unit) > threshold_deg {
            layout.edges[e].sharp = Some(SharpSource::Auto);
            n += 1;
        }
    }
    n
}
