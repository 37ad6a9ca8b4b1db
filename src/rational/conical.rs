//! The two geometric residuals of the rationalisations and their gradients:
//! - **planarity** of a quad: the signed distance between its diagonals (lines a–c and b–d);
//! - the **conical condition** (Liu et al. 2006) at an interior valence-4 vertex: with the four
//!   face angles α0..α3 in cyclic order, α0 + α2 = α1 + α3.
//!
//! Both are exact (not linearised) values with exact first derivatives, NaN-safe: a degenerate
//! configuration (parallel diagonals, a zero-length edge) gives `None`.

use glam::DVec3;
use crate::math as m;

use super::mesh::VertexFan;

/// Signed distance between the diagonals a–c and b–d of the quad (a, b, c, d), and its
/// gradient with respect to a, b, c, d.
pub fn diagonal_distance(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> Option<(f64, [DVec3; 4])> {
    let (u, v) = (c - a, d - b);
    let m = u.cross(v);
    let ml = m.length();
    let scale = u.length() * v.length();
    if !(ml > 1e-12 * scale) || !ml.is_finite() {
        return None;
    }
    let nh = m / ml;
    let e = b - a;
    let r = e.dot(nh);
    // dr = (db − da)·n̂ + w·dm with w = (I − n̂n̂ᵀ) e / |m| and dm = du × v + u × dv.
    let w = (e - nh * r) / ml;
    let (vw, wu) = (v.cross(w), w.cross(u));
    Some((r, [-nh - vw, nh - wu, vw, wu]))
}

/// The angle at `v` between the edges to `p` and `n`, with its gradient w.r.t. v, p, n.
pub fn corner_angle(v: DVec3, p: DVec3, n: DVec3) -> Option<(f64, [DVec3; 3])> {
    let (a, b) = (p - v, n - v);
    let (la, lb) = (a.length(), b.length());
    if !(la > 0.0 && lb > 0.0) || !la.is_finite() || !lb.is_finite() {
        return None;
    }
    let (ah, bh) = (a / la, b / lb);
    let s = ah.cross(bh).length();
    let c = ah.dot(bh);
    if !(s > 1e-12) {
        return None;
    }
    let alpha = m::atan2(s, c);
    // ∂α/∂a = −(unit part of b̂ perpendicular to a)/|a|, and symmetrically for b.
    let ga = -(bh - ah * c) / (s * la);
    let gb = -(ah - bh * c) / (s * lb);
    Some((alpha, [-(ga + gb), ga, gb]))
}

/// The conical residual α0 − α1 + α2 − α3 at vertex `v` (an interior valence-4 fan), with its
/// gradient as (vertex, ∂/∂x) entries (the vertex and its four neighbours).
pub fn conical_residual(x: &[DVec3], v: usize, fan: &VertexFan) -> Option<(f64, Vec<(usize, DVec3)>)> {
    if !fan.interior4() {
        return None;
    }
    let mut r = 0.0;
    let mut g: Vec<(usize, DVec3)> = Vec::with_capacity(9);
    for (k, c) in fan.corners.iter().enumerate() {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let (alpha, ga) = corner_angle(x[v], x[c.prev], x[c.next])?;
        r += sign * alpha;
        g.push((v, ga[0] * sign));
        g.push((c.prev, ga[1] * sign));
        g.push((c.next, ga[2] * sign));
    }
    // Merge repeated vertices (each neighbour appears in two corners).
    let mut merged: Vec<(usize, DVec3)> = Vec::with_capacity(5);
    for (i, d) in g {
        match merged.iter_mut().find(|(j, _)| *j == i) {
            Some(e) => e.1 += d,
            None => merged.push((i, d)),
        }
    }
    Some((r, merged))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numeric<F: Fn(&[DVec3]) -> f64>(f: F, x: &[DVec3]) -> Vec<DVec3> {
        let h = 1e-6;
        (0..x.len())
            .map(|i| {
                let mut g = [0.0; 3];
                for (k, ax) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
                    let mut xp = x.to_vec();
                    let mut xm = x.to_vec();
                    xp[i] += ax * h;
                    xm[i] -= ax * h;
                    g[k] = (f(&xp) - f(&xm)) / (2.0 * h);
                }
                DVec3::from_array(g)
            })
            .collect()
    }

    #[test]
    fn rational_diagonal_distance_gradient() {
        let q = [DVec3::new(0.0, 0.0, 0.1), DVec3::new(1.2, 0.1, -0.05), DVec3::new(1.0, 1.1, 0.2), DVec3::new(-0.1, 0.9, 0.0)];
        let (r, g) = diagonal_distance(q[0], q[1], q[2], q[3]).unwrap();
        // Against the textbook distance between two lines.
        let (u, v) = (q[2] - q[0], q[3] - q[1]);
        assert!((r.abs() - ((q[1] - q[0]).dot(u.cross(v)) / u.cross(v).length()).abs()).abs() < 1e-14);
        let gn = numeric(|x| diagonal_distance(x[0], x[1], x[2], x[3]).unwrap().0, &q);
        for k in 0..4 {
            assert!((g[k] - gn[k]).length() < 1e-7, "{k}: {:?} vs {:?}", g[k], gn[k]);
        }
        // A planar quad has distance 0.
        let p = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        assert!(diagonal_distance(p[0], p[1], p[2], p[3]).unwrap().0.abs() < 1e-15);
        assert!(diagonal_distance(p[0], p[0], p[0], p[0]).is_none());
    }

    #[test]
    fn rational_corner_angle_gradient() {
        let x = [DVec3::new(0.1, 0.0, 0.0), DVec3::new(1.0, 0.2, 0.3), DVec3::new(-0.2, 1.0, 0.1)];
        let (a, g) = corner_angle(x[0], x[1], x[2]).unwrap();
        assert!(a > 0.0 && a < std::f64::consts::PI);
        let gn = numeric(|y| corner_angle(y[0], y[1], y[2]).unwrap().0, &x);
        for k in 0..3 {
            assert!((g[k] - gn[k]).length() < 1e-7, "{k}: {:?} vs {:?}", g[k], gn[k]);
        }
    }
}
