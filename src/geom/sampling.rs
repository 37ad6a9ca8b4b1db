//! Sampling: seam curve points (the layout chord projected onto F) and interior samples of
//! each segment (a fan triangulation around the projected centroid), with reference normals.
//!
//! The same fan parameterisation gives each panel's triangle mesh for export and rendering:
//! a point of the fan is mapped onto a panel by projecting it onto the panel's surface.

use glam::DVec3;

use super::{Layout, Surface};

/// Nudges a query toward the segment so a point on a crease takes the normal of the segment's side.
const SIDE_NUDGE: f64 = 1e-4;

/// The smooth normal of F at `p` (a point on F), seen from the side of `toward`.
pub fn normal_on_side(surface: &Surface, p: DVec3, toward: DVec3) -> DVec3 {
    normal_on_side_within(surface, p, toward, f64::INFINITY)
}

/// [`normal_on_side`] for a point `p` known to lie within `dist` of F (0 for a point on F):
/// the search for the nudged point starts from that bound plus the nudge.
pub fn normal_on_side_within(surface: &Surface, p: DVec3, toward: DVec3, dist: f64) -> DVec3 {
    let d = toward - p;
    let len = d.length();
    if len < 1e-12 {
        return surface.closest_below(p, dist).normal;
    }
    let nudge = d * (SIDE_NUDGE * (len.min(1.0) / len));
    let h = surface.closest_below(p + nudge, dist + nudge.length());
    let t = side_of_edge(surface, &h, d);
    let bary = surface.barycentric(t, p);
    surface.smooth_normal(t, bary)
}

/// The triangle of `h` or, when `h` lies on an edge of it (the nudged point fell in a crease
/// edge's own normal wedge, where the two triangles tie and the BVH's pick is rounding), the one
/// of the two triangles that `d` points into.
fn side_of_edge(surface: &Surface, h: &super::surface::Hit, d: DVec3) -> usize {
    let t = h.triangle;
    let Some(k) = (0..3).find(|&k| h.bary[k] < 1e-9) else { return t };
    let Some(nb) = surface.neighbours[t][(k + 1) % 3] else { return t };
    let (tv, nv) = (surface.triangles[t], surface.triangles[nb as usize]);
    let Some(&apex_nb) = nv.iter().find(|i| !tv.contains(i)) else { return t };
    let at = |i: u32| surface.vertices[i as usize];
    let (a, b) = (at(tv[(k + 1) % 3]), at(tv[(k + 2) % 3]));
    let e = (b - a).normalize_or_zero();
    // The direction from the edge into each triangle, across the edge.
    let into = |x: DVec3| {
        let r = x - a;
        (r - e * r.dot(e)).normalize_or_zero()
    };
    if d.dot(into(at(apex_nb))) > d.dot(into(at(tv[k]))) {
        nb as usize
    } else {
        t
    }
}

/// Curve points of one layout edge: `n` chord samples (endpoints included) projected onto F
/// and lifted onto its smooth interpolation ([`Surface::lift`]): the curve network starts on
/// the design surface rather than on its facets (a displacement of at most the facets' sagitta).
/// Each with its offset from the foot it was lifted from ([`Surface::smooth_point`]).
pub fn edge_curve_points(surface: &Surface, a: DVec3, b: DVec3, n: usize) -> Vec<(DVec3, f64)> {
    (0..n)
        .map(|k| {
            let t = if n == 1 { 0.5 } else { k as f64 / (n - 1) as f64 };
            surface.smooth_point(a.lerp(b, t))
        })
        .collect()
}

/// The fan parameterisation of a segment: its projected centre and corners.
#[derive(Debug, Clone)]
pub struct Fan {
    pub centre: DVec3,
    pub corners: Vec<DVec3>,
}

impl Fan {
    pub fn new(surface: &Surface, layout: &Layout, face: usize) -> Fan {
        let corners = layout.face_points(face);
        let c = corners.iter().copied().sum::<DVec3>() / corners.len() as f64;
        Fan { centre: surface.closest(c).point, corners }
    }

    /// Fan resolution giving at least `target` interior samples.
    pub fn resolution_for(&self, target: usize) -> usize {
        let n = self.corners.len();
        (2..64).find(|&m| n * m * (m - 1) / 2 + 1 >= target).unwrap_or(64)
    }

    /// Interior points (chord space, not yet on F): the centre plus a barycentric grid of
    /// resolution `m` in each fan triangle, excluding the outer edges.
    pub fn interior_chord_points(&self, m: usize) -> Vec<DVec3> {
        let n = self.corners.len();
        let mut out = vec![self.centre];
        for k in 0..n {
            let (a, b) = (self.corners[k], self.corners[(k + 1) % n]);
            for i in 1..m {
                let wc = i as f64 / m as f64;
                for j in 0..(m - i) {
                    let wb = j as f64 / m as f64;
                    out.push(self.centre * wc + a * (1.0 - wc - wb) + b * wb);
                }
            }
        }
        out
    }

    /// For each vertex of [`Fan::mesh`]`(m_mesh)` of a fan of `n` corners, the index of a
    /// point of [`Fan::interior_chord_points`]`(m_interior)` next to it in the fan's
    /// barycentric grid (the same fan triangle, the nearest row and column; the centre for the
    /// mesh's centre): the render geometry bounds a panel vertex's deviation by the interior
    /// sample beside it. Depends only on the three counts.
    pub fn nearest_interior(n: usize, m_mesh: usize, m_interior: usize) -> Vec<usize> {
        let mi = m_interior.max(2);
        let per_triangle = mi * (mi - 1) / 2;
        // Interior rows i = 1..mi (from the outer edge to the centre), each of mi − i points.
        let row_start = |i: usize| (1..i).map(|r| mi - r).sum::<usize>();
        let mut out = Vec::with_capacity(n * (m_mesh + 1) * (m_mesh + 2) / 2);
        for k in 0..n {
            for i in 0..=m_mesh {
                for j in 0..=(m_mesh - i) {
                    let row = (i * mi + m_mesh / 2) / m_mesh.max(1);
                    if row >= mi {
                        out.push(0);
                        continue;
                    }
                    let row = row.max(1);
                    let col = (j * mi + m_mesh / 2) / m_mesh.max(1);
                    // Past the row's last point the vertex is by the edge towards the next
                    // corner, which the next fan triangle's row starts on.
                    let (t, col) = if col > mi - row - 1 { ((k + 1) % n, 0) } else { (k, col) };
                    out.push(1 + t * per_triangle + row_start(row) + col);
                }
            }
        }
        out
    }

    /// A triangle mesh of the fan at resolution `m` (chord space): vertices and triangles.
    /// Boundary vertices lie on the chords between corners.
    pub fn mesh(&self, m: usize) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let n = self.corners.len();
        let mut verts = Vec::new();
        let mut tris = Vec::new();
        for k in 0..n {
            let (a, b) = (self.corners[k], self.corners[(k + 1) % n]);
            let base = verts.len() as u32;
            // rows i = 0..=m from the outer edge (i = 0) to the centre (i = m)
            let row_start = |i: usize| -> u32 { base + (0..i).map(|r| (m - r + 1) as u32).sum::<u32>() };
            for i in 0..=m {
                let wc = i as f64 / m as f64;
                for j in 0..=(m - i) {
                    let wb = j as f64 / m as f64;
                    verts.push(self.centre * wc + a * (1.0 - wc - wb) + b * wb);
                }
            }
            for i in 0..m {
                let (r0, r1) = (row_start(i), row_start(i + 1));
                for j in 0..(m - i) {
                    let j = j as u32;
                    tris.push([r0 + j, r0 + j + 1, r1 + j]);
                    if (j as usize) + 1 < m - i {
                        tris.push([r0 + j + 1, r1 + j + 1, r1 + j]);
                    }
                }
            }
        }
        (verts, tris)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fan_counts() {
        let fan = Fan { centre: DVec3::new(0.5, 0.5, 0.0), corners: vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y] };
        let m = fan.resolution_for(64);
        assert_eq!(m, 7);
        let pts = fan.interior_chord_points(m);
        assert_eq!(pts.len(), 4 * 21 + 1);
        assert!(pts.iter().all(|p| p.x > 0.0 && p.x < 1.0 && p.y > 0.0 && p.y < 1.0));
        let (v, t) = fan.mesh(3);
        assert_eq!(t.len(), 4 * 9);
        let area: f64 = t.iter().map(|t| 0.5 * (v[t[1] as usize] - v[t[0] as usize]).cross(v[t[2] as usize] - v[t[0] as usize]).z).sum();
        assert!((area - 1.0).abs() < 1e-12, "area {area}");
    }

    #[test]
    fn each_mesh_vertex_has_an_interior_point_beside_it() {
        let fan = Fan { centre: DVec3::new(0.5, 0.5, 0.0), corners: vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y] };
        for (m_mesh, m_interior) in [(4, 6), (4, 7), (3, 2), (4, 4), (6, 3)] {
            let (verts, _) = fan.mesh(m_mesh);
            let pts = fan.interior_chord_points(m_interior);
            let near = Fan::nearest_interior(4, m_mesh, m_interior);
            assert_eq!(near.len(), verts.len());
            // Within one step of the interior grid (the triangle's legs are 0.5 and √0.5 long).
            let step = 0.71 / m_interior as f64;
            for (v, &i) in verts.iter().zip(&near) {
                assert!(i < pts.len());
                let best = pts.iter().map(|p| p.distance(*v)).fold(f64::INFINITY, f64::min);
                assert!(pts[i].distance(*v) <= best + step + 1e-12, "{m_mesh}/{m_interior}: vertex {v}: {} vs nearest {best}", pts[i].distance(*v));
            }
        }
    }
}
