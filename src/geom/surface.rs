//! The reference surface F: a triangle mesh with a BVH (parry) for closest-point and ray
//! queries, and the crease-aware smooth normals of SPEC section 2.

use glam::DVec3;
use parry3d_f64::partitioning::TraversalAction;
use parry3d_f64::query::{PointQueryWithLocation, Ray, RayCast};
use parry3d_f64::shape::TriMesh;

use crate::io::error::{ErrorKind, InputError};

/// Corner normals are averaged only over faces whose normals are within this angle.
const CREASE_COS: f64 = 0.866_025_403_784_438_6; // cos 30°

/// A closest-point query result on F.
#[derive(Debug, Clone, Copy)]
pub struct Hit {
    pub point: DVec3,
    pub triangle: usize,
    pub bary: [f64; 3],
    /// Crease-aware smooth normal at the point (unit).
    pub normal: DVec3,
    pub distance: f64,
}

/// The reference surface.
pub struct Surface {
    pub vertices: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Unit face normals (CCW = front side).
    pub face_normals: Vec<DVec3>,
    pub face_areas: Vec<f64>,
    /// Per triangle corner: crease-aware smooth normal.
    pub corner_normals: Vec<[DVec3; 3]>,
    /// For each triangle, its neighbour across edge k (corners k, k+1), if any.
    pub neighbours: Vec<[Option<u32>; 3]>,
    bvh: TriMesh,
    /// BVH triangle index → our triangle index (zero-area triangles are left out of the BVH).
    bvh_map: Vec<u32>,
}

fn v33(v: DVec3) -> parry3d_f64::math::Vector {
    parry3d_f64::math::Vector::new(v.x, v.y, v.z)
}
fn v34(v: parry3d_f64::math::Vector) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

impl Surface {
    /// Builds the surface; `file` names it in errors. Indices must be in range (importers check).
    pub fn new(file: &str, vertices: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<Surface, InputError> {
        if triangles.is_empty() {
            return Err(InputError::file(file, ErrorKind::Empty, "the surface has no triangles"));
        }
        for (i, v) in vertices.iter().enumerate() {
            if !v.is_finite() {
                return Err(InputError::element(file, format!("vertex {i}"), ErrorKind::NonFinite, "coordinate is NaN or infinite"));
            }
        }
        for (t, tri) in triangles.iter().enumerate() {
            for &i in tri {
                if i as usize >= vertices.len() {
                    return Err(InputError::element(file, format!("triangle {t}"), ErrorKind::BadIndex,
                        format!("refers to vertex {i}, surface has {}", vertices.len())));
                }
            }
        }
        let mut face_normals = Vec::with_capacity(triangles.len());
        let mut face_areas = Vec::with_capacity(triangles.len());
        let mut bvh_tris = Vec::with_capacity(triangles.len());
        let mut bvh_map = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            let [a, b, c] = tri.map(|i| vertices[i as usize]);
            let cr = (b - a).cross(c - a);
            let len = cr.length();
            face_areas.push(0.5 * len);
            face_normals.push(if len > 0.0 { cr / len } else { DVec3::ZERO });
            if len > 1e-300 && tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2] {
                bvh_tris.push(*tri);
                bvh_map.push(t as u32);
            }
        }
        if bvh_tris.is_empty() {
            return Err(InputError::file(file, ErrorKind::Degenerate, "every surface triangle has zero area"));
        }
        let bvh = TriMesh::new(vertices.iter().map(|&v| v33(v)).collect(), bvh_tris)
            .map_err(|e| InputError::file(file, ErrorKind::Degenerate, format!("cannot build the surface: {e:?}")))?;
        let (corner_normals, neighbours) = corner_normals_and_neighbours(&vertices, &triangles, &face_normals, &face_areas);
        Ok(Surface { vertices, triangles, face_normals, face_areas, corner_normals, neighbours, bvh, bvh_map })
    }

    /// Closest point on F to `q`.
    pub fn closest(&self, q: DVec3) -> Hit {
        let (proj, (bt, _)) = self.bvh.project_local_point_and_get_location(v33(q), false);
        self.hit(q, v34(proj.point), bt)
    }

    /// [`Surface::closest`], given `bound` ≥ the distance from `q` to F (a point's offset from
    /// a foot on F, say): the BVH search skips every box beyond it (see
    /// [`Surface::distance_below`]); the same hit. An infinite bound searches unbounded.
    pub fn closest_below(&self, q: DVec3, bound: f64) -> Hit {
        if !bound.is_finite() {
            return self.closest(q);
        }
        match self.bvh.project_local_point_and_get_location_with_max_dist(v33(q), false, Self::search_bound(bound)) {
            Some((proj, (bt, _))) => self.hit(q, v34(proj.point), bt),
            None => self.closest(q),
        }
    }

    /// The search radius for a distance bound: a little over it, so that rounding in the
    /// bound's own sum does not leave the closest point just outside.
    fn search_bound(bound: f64) -> f64 {
        bound * (1.0 + 1e-9) + 1e-12
    }

    /// The hit of `q` whose closest point is `p` on BVH triangle `bt`.
    fn hit(&self, q: DVec3, p: DVec3, bt: u32) -> Hit {
        let t = self.bvh_map[bt as usize] as usize;
        let bary = self.barycentric(t, p);
        Hit { point: p, triangle: t, bary, normal: self.smooth_normal(t, bary), distance: (q - p).length() }
    }

    /// Distance from `q` to F, given `bound` ≥ it (the distance of a point whose own distance
    /// and offset from `q` are known, say): the BVH search starts with that bound and skips
    /// every box beyond it, which makes it about a quarter faster than [`Surface::distance`]
    /// for the points near F that the evaluation measures. Where rounding left the bound short,
    /// the search runs unbounded.
    pub fn distance_below(&self, q: DVec3, bound: f64) -> f64 {
        match self.bvh.project_local_point_and_get_location_with_max_dist(v33(q), false, Self::search_bound(bound)) {
            Some((proj, _)) => (q - v34(proj.point)).length(),
            None => self.distance(q),
        }
    }

    /// Distance from `q` to F.
    pub fn distance(&self, q: DVec3) -> f64 {
        let (proj, _) = self.bvh.project_local_point_and_get_location(v33(q), false);
        (q - v34(proj.point)).length()
    }

    /// Barycentric coordinates of `p` (assumed on or near triangle `t`), clamped to the triangle.
    pub fn barycentric(&self, t: usize, p: DVec3) -> [f64; 3] {
        let [a, b, c] = self.triangles[t].map(|i| self.vertices[i as usize]);
        let (v0, v1, v2) = (b - a, c - a, p - a);
        let (d00, d01, d11) = (v0.dot(v0), v0.dot(v1), v1.dot(v1));
        let (d20, d21) = (v2.dot(v0), v2.dot(v1));
        let den = d00 * d11 - d01 * d01;
        if den.abs() < 1e-300 {
            return [1.0, 0.0, 0.0];
        }
        let v = ((d11 * d20 - d01 * d21) / den).clamp(0.0, 1.0);
        let w = ((d00 * d21 - d01 * d20) / den).clamp(0.0, 1.0);
        let s = v + w;
        let (v, w) = if s > 1.0 { (v / s, w / s) } else { (v, w) };
        [1.0 - v - w, v, w]
    }

    /// Crease-aware smooth normal at barycentric `bary` of triangle `t`.
    pub fn smooth_normal(&self, t: usize, bary: [f64; 3]) -> DVec3 {
        let cn = &self.corner_normals[t];
        let n = cn[0] * bary[0] + cn[1] * bary[1] + cn[2] * bary[2];
        let n = n.normalize_or_zero();
        if n == DVec3::ZERO { self.face_normals[t] } else { n }
    }

    /// Phong-tessellation lift of barycentric point `bary` of triangle `t` onto the smooth
    /// surface that F's corner normals describe (shape factor ½, which reproduces a circle's
    /// curvature to second order: a cylinder meshed with chord angle θ is recovered to O(θ⁴)).
    /// Used for sample points and curve points, so fits see the design surface, not its facets.
    pub fn lift(&self, t: usize, bary: [f64; 3]) -> DVec3 {
        let tri = self.triangles[t];
        let p = self.point_at(t, bary);
        let mut q = DVec3::ZERO;
        for k in 0..3 {
            let v = self.vertices[tri[k] as usize];
            let n = self.corner_normals[t][k];
            q += (p - n * (p - v).dot(n)) * bary[k];
        }
        p * 0.5 + q * 0.5
    }

    /// Closest point on F, lifted onto the smooth surface (see [`Surface::lift`]).
    pub fn closest_smooth(&self, q: DVec3) -> Hit {
        let h = self.closest(q);
        let p = self.lift(h.triangle, h.bary);
        Hit { point: p, ..h }
    }

    /// [`Surface::closest_smooth`]'s point, and its offset from the foot on F it was lifted
    /// from: a bound on its distance to F, for [`Surface::closest_below`].
    pub fn smooth_point(&self, q: DVec3) -> (DVec3, f64) {
        let h = self.closest(q);
        let p = self.lift(h.triangle, h.bary);
        (p, (p - h.point).length())
    }

    /// The point at barycentric coordinates of triangle `t`.
    pub fn point_at(&self, t: usize, bary: [f64; 3]) -> DVec3 {
        let [a, b, c] = self.triangles[t].map(|i| self.vertices[i as usize]);
        a * bary[0] + b * bary[1] + c * bary[2]
    }

    /// First hit of the ray `origin + s·dir` with F for s in (0, max_s); `dir` need not be unit.
    pub fn ray_hit(&self, origin: DVec3, dir: DVec3, max_s: f64) -> Option<f64> {
        let ray = Ray::new(v33(origin), v33(dir));
        self.bvh.cast_local_ray(&ray, max_s, true)
    }

    /// Whether the segment `origin + s·dir`, s in (0, max_s), meets F anywhere (any hit, not
    /// the first, so the traversal stops at the first triangle found). `cache` holds the BVH
    /// triangle that blocked the previous query (`u32::MAX`: none) and is tried first: sight
    /// lines from one point to neighbouring eyes are mostly blocked by the same triangle.
    pub fn segment_blocked(&self, origin: DVec3, dir: DVec3, max_s: f64, cache: &mut u32) -> bool {
        if (*cache as usize) < self.bvh_map.len() && self.bvh_triangle_hit(*cache, origin, dir, max_s) {
            return true;
        }
        let inv = dir.recip();
        let mut found = u32::MAX;
        self.bvh.bvh().traverse(|node| {
            let aabb = node.aabb();
            let t1 = (v34(aabb.mins) - origin) * inv;
            let t2 = (v34(aabb.maxs) - origin) * inv;
            let lo = t1.min(t2).max_element().max(0.0);
            let hi = t1.max(t2).min_element().min(max_s);
            // NaN (a zero direction component on a slab plane) keeps the node: conservative.
            if lo > hi {
                return TraversalAction::Prune;
            }
            match node.leaf_data() {
                Some(i) if self.bvh_triangle_hit(i, origin, dir, max_s) => {
                    found = i;
                    TraversalAction::EarlyExit
                }
                _ => TraversalAction::Continue,
            }
        });
        if found != u32::MAX {
            *cache = found;
            return true;
        }
        false
    }

    /// Does the segment `origin + s·dir`, s in (0, max_s), cross BVH triangle `i` (either side)?
    fn bvh_triangle_hit(&self, i: u32, origin: DVec3, dir: DVec3, max_s: f64) -> bool {
        let [a, b, c] = self.triangles[self.bvh_map[i as usize] as usize].map(|k| self.vertices[k as usize]);
        // Möller–Trumbore.
        let (e1, e2) = (b - a, c - a);
        let p = dir.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 || !det.is_finite() {
            return false;
        }
        let inv = 1.0 / det;
        let t = origin - a;
        let u = t.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            return false;
        }
        let q = t.cross(e1);
        let v = dir.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            return false;
        }
        let s = e2.dot(q) * inv;
        s > 0.0 && s < max_s
    }

    /// Axis-aligned bounding box.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for &v in &self.vertices {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        (lo, hi)
    }
}

fn corner_normals_and_neighbours(
    vertices: &[DVec3],
    triangles: &[[u32; 3]],
    face_normals: &[DVec3],
    face_areas: &[f64],
) -> (Vec<[DVec3; 3]>, Vec<[Option<u32>; 3]>) {
    let nv = vertices.len();
    // vertex → incident triangles (CSR).
    let mut count = vec![0u32; nv + 1];
    for tri in triangles {
        for &i in tri {
            count[i as usize + 1] += 1;
        }
    }
    for i in 0..nv {
        count[i + 1] += count[i];
    }
    let mut fill = count.clone();
    let mut inc = vec![0u32; count[nv] as usize];
    for (t, tri) in triangles.iter().enumerate() {
        for &i in tri {
            inc[fill[i as usize] as usize] = t as u32;
            fill[i as usize] += 1;
        }
    }
    let around = |v: u32| &inc[count[v as usize] as usize..count[v as usize + 1] as usize];
    // Boundary vertices: on an edge that only one triangle has.
    let mut boundary = vec![false; nv];
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if !around(a).iter().any(|&f| f as usize != t && triangles[f as usize].contains(&b)) {
                boundary[a as usize] = true;
                boundary[b as usize] = true;
            }
        }
    }
    let mut corners = Vec::with_capacity(triangles.len());
    let mut neighbours = Vec::with_capacity(triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        let nt = face_normals[t];
        let mut c = [nt; 3];
        for (k, &v) in tri.iter().enumerate() {
            let mut sum = DVec3::ZERO;
            for &f in around(v) {
                let nf = face_normals[f as usize];
                if nf.dot(nt) >= CREASE_COS {
                    sum += nf * face_areas[f as usize];
                }
            }
            c[k] = sum.normalize_or_zero();
            if c[k] == DVec3::ZERO {
                c[k] = nt;
            } else if boundary[v as usize] {
                c[k] = extrapolated_normal(vertices, triangles, face_normals, &around, v, c[k]).unwrap_or(c[k]);
            }
        }
        corners.push(c);
        let mut nb = [None; 3];
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            nb[k] = around(a)
                .iter()
                .copied()
                .find(|&f| f as usize != t && triangles[f as usize].contains(&b));
        }
        neighbours.push(nb);
    }
    (corners, neighbours)
}

/// The normal at boundary vertex `v` from a local quadric: the one-sided average `fan` of its
/// faces' normals is the normal about half a triangle inside (an error of first order in the
/// triangle size, which on a curved boundary row exceeds a degree). Instead the height field
/// z = a u + b w + c u² + d u w + e w² over `fan`'s tangent plane, least squares through `v` and
/// the vertices of its two-ring (faces on `fan`'s side of any crease), gives the normal
/// (−a, −b, 1) to second order. None when the ring does not determine the quadric.
fn extrapolated_normal<'a>(
    vertices: &[DVec3],
    triangles: &[[u32; 3]],
    face_normals: &[DVec3],
    around: &impl Fn(u32) -> &'a [u32],
    v: u32,
    fan: DVec3,
) -> Option<DVec3> {
    let p = vertices[v as usize];
    let (t1, t2) = super::tangents(fan);
    let mut ring: Vec<u32> = Vec::new();
    for &f in around(v) {
        for &w in &triangles[f as usize] {
            for &g in around(w) {
                if face_normals[g as usize].dot(fan) >= CREASE_COS {
                    ring.extend(triangles[g as usize]);
                }
            }
        }
    }
    ring.sort_unstable();
    ring.dedup();
    let mut m = [[0.0f64; 6]; 5]; // normal equations, right-hand side in column 5
    let mut scale: f64 = 0.0;
    for &w in ring.iter().filter(|&&w| w != v) {
        let d = vertices[w as usize] - p;
        scale = scale.max(d.length());
    }
    if !(scale > 0.0) {
        return None;
    }
    for &w in ring.iter().filter(|&&w| w != v) {
        let d = (vertices[w as usize] - p) / scale;
        let (u, w2, z) = (d.dot(t1), d.dot(t2), d.dot(fan));
        let x = [u, w2, u * u, u * w2, w2 * w2];
        for i in 0..5 {
            for j in 0..5 {
                m[i][j] += x[i] * x[j];
            }
            m[i][5] += x[i] * z;
        }
    }
    // Gaussian elimination with partial pivoting; a tiny pivot means the ring is degenerate.
    for col in 0..5 {
        let piv = (col..5).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if !(m[piv][col].abs() > 1e-9) {
            return None;
        }
        m.swap(col, piv);
        for r in 0..5 {
            if r != col {
                let f = m[r][col] / m[col][col];
                for c in col..6 {
                    m[r][c] -= f * m[col][c];
                }
            }
        }
    }
    let (a, b) = (m[0][5] / m[0][0], m[1][5] / m[1][1]);
    let n = (fan - t1 * a - t2 * b).normalize_or_zero();
    (n != DVec3::ZERO && n.dot(fan) > CREASE_COS).then_some(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, f: impl Fn(f64, f64) -> DVec3) -> Surface {
        let mut v = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                v.push(f(i as f64 / n as f64, j as f64 / n as f64));
            }
        }
        let mut t = Vec::new();
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        for j in 0..n {
            for i in 0..n {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Surface::new("test", v, t).unwrap()
    }

    #[test]
    fn a_bounded_search_finds_the_closest_point() {
        let s = grid(16, |u, v| DVec3::new(u, v, 0.3 * (4.0 * u).sin() * (3.0 * v).cos()));
        let same = |a: &Hit, b: &Hit| a.point == b.point && a.triangle == b.triangle && a.normal == b.normal && a.distance.to_bits() == b.distance.to_bits();
        for k in 0..200 {
            let t = k as f64 * 0.618;
            let q = DVec3::new(t.fract(), (t * 1.7).fract(), 0.4 * (t * 2.3).sin());
            let (d, h) = (s.distance(q), s.closest(q));
            // A bound from a nearby point on F, a loose one, one rounding left short, none.
            for bound in [(q - s.closest(q + DVec3::splat(0.01)).point).length(), 10.0 * d + 1.0, d * (1.0 - 1e-6), f64::INFINITY] {
                assert_eq!(s.distance_below(q, bound.max(0.0)).to_bits(), d.to_bits(), "q {q}, bound {bound}");
                assert!(same(&s.closest_below(q, bound.max(0.0)), &h), "q {q}, bound {bound}");
            }
            // A lifted point, bounded by its offset from its foot; a point on F, by nothing.
            let (p, off) = s.smooth_point(q);
            assert_eq!(p, s.closest_smooth(q).point);
            assert!(same(&s.closest_below(p, off), &s.closest(p)), "lifted {p}, offset {off}");
            assert!(same(&s.closest_below(h.point, 0.0), &s.closest(h.point)), "foot {}", h.point);
        }
    }

    #[test]
    fn closest_point_and_normals_on_a_plane() {
        let s = grid(4, |u, v| DVec3::new(u, v, 0.0));
        let h = s.closest(DVec3::new(0.3, 0.6, 2.0));
        assert!((h.point - DVec3::new(0.3, 0.6, 0.0)).length() < 1e-12);
        assert!((h.normal - DVec3::Z).length() < 1e-12);
        assert!((h.distance - 2.0).abs() < 1e-12);
        assert_eq!(s.ray_hit(DVec3::new(0.5, 0.5, 1.0), DVec3::NEG_Z, 10.0).map(|t| (t * 1e9).round()), Some(1e9));
    }

    #[test]
    fn boundary_corner_normals_are_extrapolated() {
        // A cylinder patch, radius 5, 1 rad around and 2 m along, 8 × 8 quads: the one-sided
        // average at a boundary vertex is off by about half a quad's turn (~3.6°).
        let r = 5.0;
        let s = grid(8, |u, v| {
            let th = u - 0.5;
            DVec3::new(r * th.sin(), 2.0 * v, r * th.cos())
        });
        let mut worst: f64 = 0.0;
        for (t, tri) in s.triangles.iter().enumerate() {
            for k in 0..3 {
                let p = s.vertices[tri[k] as usize];
                let exact = DVec3::new(p.x, 0.0, p.z).normalize();
                worst = worst.max(s.corner_normals[t][k].angle_between(exact).to_degrees());
            }
        }
        assert!(worst < 0.2, "worst corner normal off by {worst}°");
    }

    #[test]
    fn crease_normals_are_not_averaged() {
        // A roof with a 90° ridge along x = 0.5.
        let s = grid(4, |u, v| DVec3::new(u, v, 0.5 - (u - 0.5).abs()));
        let left = s.closest(DVec3::new(0.25, 0.5, 1.0));
        let right = s.closest(DVec3::new(0.75, 0.5, 1.0));
        assert!(left.normal.dot(right.normal).abs() < 1e-9, "normals {:?} {:?}", left.normal, right.normal);
    }

    #[test]
    fn lift_recovers_a_cylinder() {
        // 16 facets over 1 rad on radius 1: sagitta ~ 1e-3; the lift is far closer.
        let s = grid(16, |u, v| DVec3::new(u.sin(), v, u.cos()));
        let mut worst_flat: f64 = 0.0;
        let mut worst_lift: f64 = 0.0;
        for k in 1..40 {
            let a = 0.1 + 0.8 * k as f64 / 40.0;
            let q = DVec3::new(a.sin(), 0.3 + 0.01 * k as f64, a.cos());
            let flat = s.closest(q);
            let lifted = s.closest_smooth(q);
            let r = |p: DVec3| (p.x * p.x + p.z * p.z).sqrt();
            worst_flat = worst_flat.max((r(flat.point) - 1.0).abs());
            worst_lift = worst_lift.max((r(lifted.point) - 1.0).abs());
        }
        assert!(worst_flat > 2e-4, "{worst_flat}");
        assert!(worst_lift < worst_flat / 50.0, "lift {worst_lift} flat {worst_flat}");
    }

    #[test]
    fn smooth_normals_interpolate_on_a_cylinder() {
        let s = grid(16, |u, v| {
            let a = u * 1.0;
            DVec3::new(a.sin(), v, a.cos())
        });
        let h = s.closest(DVec3::new(0.5f64.sin(), 0.5, 0.5f64.cos()) * 1.001);
        let exact = DVec3::new(0.5f64.sin(), 0.0, 0.5f64.cos());
        assert!(h.normal.angle_between(exact) < 2e-3);
    }

    #[test]
    fn segment_blocked_agrees_with_the_first_hit_ray_cast() {
        // A wavy sheet; segments from a deterministic scatter of points above and below it.
        let s = grid(24, |u, v| DVec3::new(u, v, 0.1 * (7.0 * u).sin() * (5.0 * v).cos()));
        let mut x = 12345u64;
        let mut rnd = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut blocked, mut cache) = (0, u32::MAX);
        for _ in 0..4000 {
            let o = DVec3::new(rnd() * 1.4 - 0.2, rnd() * 1.4 - 0.2, rnd() * 0.6 - 0.3);
            let e = DVec3::new(rnd() * 1.4 - 0.2, rnd() * 1.4 - 0.2, rnd() * 0.6 - 0.3);
            let max_s = 0.2 + 0.8 * rnd();
            let first = s.ray_hit(o, e - o, max_s);
            // Skip near-grazing cases where the two triangle tests may round differently.
            if first.is_some_and(|t| (t - max_s).abs() < 1e-9) {
                continue;
            }
            assert_eq!(s.segment_blocked(o, e - o, max_s, &mut cache), first.is_some(), "from {o} to {e}, max_s {max_s}");
            blocked += first.is_some() as usize;
        }
        assert!(blocked > 500 && blocked < 3500, "{blocked} of 4000 blocked");
    }
}
