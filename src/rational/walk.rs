//! Warm-started closest points on F for the optimisation's thousands of sample points per
//! step: a walk over F's triangle adjacency from the triangle found last time, falling back to
//! the BVH query when the walk does not settle. Points move a little between steps, so the
//! walk usually takes one or two triangle tests instead of a tree descent.

use std::cell::RefCell;

use glam::DVec3;

use crate::geom::Surface;

/// Most triangles one walk visits before it gives up and asks the BVH.
const MAX_WALK: usize = 24;

/// Closest point on the triangle (a, b, c) to `q` as barycentric coordinates (Ericson,
/// Real-Time Collision Detection 5.1.5).
pub fn closest_on_triangle(q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> [f64; 3] {
    let (ab, ac, ap) = (b - a, c - a, q - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let bp = q - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return [0.0, 1.0, 0.0];
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return [1.0 - v, v, 0.0];
    }
    let cp = q - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return [0.0, 0.0, 1.0];
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return [1.0 - w, 0.0, w];
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return [0.0, 1.0 - w, w];
    }
    let den = va + vb + vc;
    if !(den.abs() > 1e-300) {
        return [1.0, 0.0, 0.0];
    }
    let (v, w) = (vb / den, vc / den);
    [1.0 - v - w, v, w]
}

/// Closest points with one remembered triangle per query slot.
pub struct Walker<'a> {
    surface: &'a Surface,
    hints: RefCell<Vec<u32>>,
}

impl<'a> Walker<'a> {
    pub fn new(surface: &'a Surface, slots: usize) -> Walker<'a> {
        Walker { surface, hints: RefCell::new(vec![u32::MAX; slots]) }
    }

    fn corners(&self, t: usize) -> [DVec3; 3] {
        self.surface.triangles[t].map(|i| self.surface.vertices[i as usize])
    }

    /// Closest point on F to `q` (triangle and barycentric coordinates), starting the walk at
    /// slot `slot`'s last triangle.
    pub fn closest(&self, slot: usize, q: DVec3) -> (usize, [f64; 3]) {
        let s = self.surface;
        let hint = self.hints.borrow()[slot];
        let found = if hint == u32::MAX { None } else { self.walk(hint as usize, q) };
        let (t, bary) = found.unwrap_or_else(|| {
            let h = s.closest(q);
            (h.triangle, h.bary)
        });
        self.hints.borrow_mut()[slot] = t as u32;
        (t, bary)
    }

    /// Walks toward `q`'s foot; at the end, the best of the last triangle and its neighbours.
    fn walk(&self, start: usize, q: DVec3) -> Option<(usize, [f64; 3])> {
        let s = self.surface;
        let mut t = start;
        let mut prev = usize::MAX;
        for _ in 0..MAX_WALK {
            let [a, b, c] = self.corners(t);
            // Barycentric coordinates of q's projection onto the triangle's plane.
            let n = (b - a).cross(c - a);
            let nn = n.length_squared();
            if !(nn > 0.0) {
                return None;
            }
            let l = [(c - b).cross(q - b).dot(n) / nn, (a - c).cross(q - c).dot(n) / nn, (b - a).cross(q - a).dot(n) / nn];
            let k = (0..3).min_by(|&i, &j| l[i].total_cmp(&l[j])).unwrap();
            // Cross the edge opposite corner k (edge (k+1, k+2) is neighbour slot (k+1) % 3).
            match s.neighbours[t][(k + 1) % 3] {
                Some(nb) if l[k] < 0.0 && nb as usize != prev => {
                    prev = t;
                    t = nb as usize;
                }
                _ => {
                    // Inside, on an edge, at a vertex or the boundary: the nearest of t and its
                    // neighbours (which also settles the convex side of a crease).
                    let mut best = (f64::INFINITY, t, [1.0, 0.0, 0.0]);
                    for cand in std::iter::once(t).chain(s.neighbours[t].iter().flatten().map(|&x| x as usize)) {
                        let [a, b, c] = self.corners(cand);
                        let w = closest_on_triangle(q, a, b, c);
                        let d = (a * w[0] + b * w[1] + c * w[2] - q).length_squared();
                        if d < best.0 {
                            best = (d, cand, w);
                        }
                    }
                    return Some((best.1, best.2));
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rational_walk_matches_the_bvh() {
        // A gently curved 20 × 20 grid (curvature radius ≥ ~10 grid steps).
        let n = 20;
        let f = |i: usize, j: usize| DVec3::new(i as f64, j as f64, 1.5 * (i as f64 * 0.2).sin() * (j as f64 * 0.15).cos());
        let verts: Vec<DVec3> = (0..=n).flat_map(|j| (0..=n).map(move |i| f(i, j))).collect();
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let mut tris = Vec::new();
        for j in 0..n {
            for i in 0..n {
                tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let s = Surface::new("s", verts, tris).unwrap();
        let w = Walker::new(&s, 1);
        let mut q = DVec3::new(3.2, 4.1, 0.0);
        for k in 0..200 {
            q += DVec3::new(0.07, 0.05 * ((k as f64) * 0.3).sin(), 0.0);
            let h = s.closest(q);
            let q = h.point + h.normal * 0.1 * ((k as f64) * 0.7).cos();
            let (t, b) = w.closest(0, q);
            let p = s.point_at(t, b);
            let d = (p - q).length();
            assert!((d - s.distance(q)).abs() < 1e-9, "step {k}: walk {d} bvh {}", s.distance(q));
        }
    }
}
