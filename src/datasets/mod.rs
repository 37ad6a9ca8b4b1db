//! Built-in example datasets after the case studies of the paneling paper: the Facade Design
//! Study ([`facade`]), the Lissajous Tower ([`tower`]) and the Skipper Library ([`library`]).
//!
//! Each generator is pure, deterministic Rust (no randomness, no file I/O, no threads, no clock),
//! so the same datasets are available natively and in wasm. A [`Dataset`] holds the reference
//! triangle surface F, the panel layout whose faces are the segments, optional access paths on
//! the ground and suggested thresholds. Layout vertices are copies of F vertices (the layout is
//! a sub-grid, or for the library a dual, of F's own vertices), so they lie exactly on F.
//! Both meshes wind counter-clockwise as seen from the front side (outwards / towards viewers).
//! [`grid`] generates layouts of any size (benchmarks, stress runs).

pub mod facade;
pub mod grid;
pub mod library;
pub mod to_project;
pub mod tower;

pub use to_project::project;

use crate::geom::PolyMesh;
use glam::DVec3;
use crate::math as m;

/// One built-in example: reference surface, layout, optional access paths and thresholds.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    pub name: &'static str,
    /// Triangles only, counter-clockwise as seen from the front side.
    pub surface: PolyMesh,
    /// Polygon faces (segments), same orientation as `surface`; `lines` mark sharp edges.
    pub layout: PolyMesh,
    /// Access paths on the ground (z = 0), used for importance; empty when there are none.
    pub paths: Vec<Vec<DVec3>>,
    pub kink_deg: f64,
    pub divergence_mm: f64,
    pub deviation_mm: f64,
    /// Cost preset name: `"glass"` or `"metal"`.
    pub costs: &'static str,
}

/// The names accepted by [`generate`].
pub const NAMES: [&str; 3] = ["facade", "tower", "library"];

/// Builds the named dataset, or `None` for an unknown name.
pub fn generate(name: &str) -> Option<Dataset> {
    match name {
        "facade" => Some(facade::generate()),
        "tower" => Some(tower::generate()),
        "library" => Some(library::generate()),
        _ => None,
    }
}

/// C-infinity step: 0 for t <= 0, 1 for t >= 1, smooth and monotone in between.
pub(crate) fn smooth_step(t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    if t >= 1.0 {
        return 1.0;
    }
    let f = |s: f64| m::exp(-1.0 / s);
    let (a, b) = (f(t), f(1.0 - t));
    a / (a + b)
}

/// Builds F and a quad layout from a structured grid of F vertices. `rows[j][i]` is F vertex
/// (i, j); all rows have the same length. Every `sub`-th row and column of F is a layout grid
/// line, so layout vertices are copies of F vertices. With `periodic_u` column `len` wraps to
/// column 0 (a closed tube). Faces wind (i, j) → (i+1, j) → (i+1, j+1), i.e. their normal is
/// ∂P/∂i × ∂P/∂j, reversed when `flip` is set.
pub(crate) fn grid_meshes(
    rows: &[Vec<DVec3>],
    sub: usize,
    periodic_u: bool,
    flip: bool,
) -> (PolyMesh, PolyMesh) {
    let cols = rows[0].len();
    let nj = rows.len();
    let quads_u = if periodic_u { cols } else { cols - 1 };
    assert!(
        quads_u % sub == 0 && (nj - 1) % sub == 0,
        "grid not a multiple of sub"
    );
    let fid = |i: usize, j: usize| (j * cols + i % cols) as u32;
    let mut surface = PolyMesh {
        vertices: rows.iter().flatten().copied().collect(),
        ..Default::default()
    };
    for j in 0..nj - 1 {
        for i in 0..quads_u {
            let (a, b, c, d) = (fid(i, j), fid(i + 1, j), fid(i + 1, j + 1), fid(i, j + 1));
            // Alternate the diagonal like a chequerboard so no direction is favoured.
            let tris = if (i + j) % 2 == 0 {
                [[a, b, c], [a, c, d]]
            } else {
                [[a, b, d], [b, c, d]]
            };
            for t in tris {
                surface.faces.push(if flip {
                    vec![t[0], t[2], t[1]]
                } else {
                    t.to_vec()
                });
            }
        }
    }
    let (lu, lv) = (quads_u / sub, (nj - 1) / sub);
    let lcols = if periodic_u { lu } else { lu + 1 };
    let lid = |i: usize, j: usize| (j * lcols + i % lcols) as u32;
    let mut layout = PolyMesh::default();
    for j in 0..=lv {
        for i in 0..lcols {
            layout.vertices.push(rows[j * sub][i * sub]);
        }
    }
    for j in 0..lv {
        for i in 0..lu {
            let q = [lid(i, j), lid(i + 1, j), lid(i + 1, j + 1), lid(i, j + 1)];
            layout.faces.push(if flip {
                vec![q[0], q[3], q[2], q[1]]
            } else {
                q.to_vec()
            });
        }
    }
    (surface, layout)
}

#[cfg(test)]
pub(crate) mod testutil {
    //! Brute-force checks shared by the dataset tests.
    use super::*;
    use std::collections::HashMap;

    /// Distance from p to triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
    pub fn point_triangle_dist(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
        let (ab, ac, ap) = (b - a, c - a, p - a);
        let (d1, d2) = (ab.dot(ap), ac.dot(ap));
        if d1 <= 0.0 && d2 <= 0.0 {
            return ap.length();
        }
        let bp = p - b;
        let (d3, d4) = (ab.dot(bp), ac.dot(bp));
        if d3 >= 0.0 && d4 <= d3 {
            return bp.length();
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            return (p - (a + ab * (d1 / (d1 - d3)))).length();
        }
        let cp = p - c;
        let (d5, d6) = (ab.dot(cp), ac.dot(cp));
        if d6 >= 0.0 && d5 <= d6 {
            return cp.length();
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            return (p - (a + ac * (d2 / (d2 - d6)))).length();
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
            let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
            return (p - (b + (c - b) * w)).length();
        }
        let denom = 1.0 / (va + vb + vc);
        (p - (a + ab * (vb * denom) + ac * (vc * denom))).length()
    }

    pub fn tri(m: &PolyMesh, f: usize) -> [DVec3; 3] {
        let t = &m.faces[f];
        [
            m.vertices[t[0] as usize],
            m.vertices[t[1] as usize],
            m.vertices[t[2] as usize],
        ]
    }

    /// Nearest triangle of `m` to p by brute force (with a bounding-box cull): (index, distance).
    pub fn nearest_triangle(m: &PolyMesh, boxes: &[(DVec3, DVec3)], p: DVec3) -> (usize, f64) {
        let mut best = (usize::MAX, f64::INFINITY);
        for (f, (lo, hi)) in boxes.iter().enumerate() {
            if (p.clamp(*lo, *hi) - p).length() >= best.1 {
                continue;
            }
            let [a, b, c] = tri(m, f);
            let d = point_triangle_dist(p, a, b, c);
            if d < best.1 {
                best = (f, d);
            }
        }
        best
    }

    pub fn boxes(m: &PolyMesh) -> Vec<(DVec3, DVec3)> {
        (0..m.faces.len())
            .map(|f| {
                let [a, b, c] = tri(m, f);
                (a.min(b).min(c), a.max(b).max(c))
            })
            .collect()
    }

    /// Newell normal (length = twice the area for planar polygons).
    pub fn newell(m: &PolyMesh, f: &[u32]) -> DVec3 {
        let mut n = DVec3::ZERO;
        for k in 0..f.len() {
            let (p, q) = (
                m.vertices[f[k] as usize],
                m.vertices[f[(k + 1) % f.len()] as usize],
            );
            n += p.cross(q);
        }
        n
    }

    /// Directed edge → face; panics on a repeated directed edge (inconsistent orientation or a
    /// non-manifold edge) or an undirected edge used by more than two faces.
    pub fn check_manifold(m: &PolyMesh, what: &str) -> HashMap<(u32, u32), usize> {
        let mut directed = HashMap::new();
        for (fi, f) in m.faces.iter().enumerate() {
            for k in 0..f.len() {
                let e = (f[k], f[(k + 1) % f.len()]);
                assert!(
                    directed.insert(e, fi).is_none(),
                    "{what}: directed edge {e:?} repeated"
                );
            }
        }
        directed
    }

    /// Checks every requirement shared by the datasets; returns the worst layout-vertex distance.
    pub fn check_common(d: &Dataset) -> f64 {
        let (s, l) = (&d.surface, &d.layout);
        assert!(
            s.faces.iter().all(|f| f.len() == 3),
            "surface must be triangles"
        );
        // Fine enough that F's facets lie well within the divergence threshold of the smooth
        // design surface (8 × 8 F-quads per panel), small enough for the page.
        assert!(
            s.faces.len() <= 150_000,
            "surface too large: {}",
            s.faces.len()
        );
        for m in [s, l] {
            for f in &m.faces {
                assert!(f.iter().all(|&i| (i as usize) < m.vertices.len()));
                let mut u = f.clone();
                u.sort_unstable();
                u.dedup();
                assert!(
                    u.len() == f.len() && f.len() >= 3,
                    "face {f:?} repeats a vertex"
                );
                assert!(newell(m, f).length() > 1e-6, "zero-area face {f:?}");
            }
            // No duplicate vertices: sweep along x with a 1e-6 m tolerance.
            let mut v: Vec<DVec3> = m.vertices.clone();
            v.sort_by(|a, b| a.x.total_cmp(&b.x));
            for i in 0..v.len() {
                for j in i + 1..v.len() {
                    if v[j].x - v[i].x > 1e-6 {
                        break;
                    }
                    assert!(v[i].distance(v[j]) > 1e-6, "duplicate vertex {:?}", v[i]);
                }
            }
        }
        check_manifold(s, "surface");
        check_manifold(l, "layout");
        for line in &l.lines {
            for w in line.windows(2) {
                let on_face = l.faces.iter().any(|f| {
                    (0..f.len()).any(|k| {
                        let e = (f[k], f[(k + 1) % f.len()]);
                        e == (w[0], w[1]) || e == (w[1], w[0])
                    })
                });
                assert!(on_face, "line edge {w:?} is not a layout edge");
            }
        }
        let bx = boxes(s);
        let mut worst = 0.0f64;
        for &p in &l.vertices {
            worst = worst.max(nearest_triangle(s, &bx, p).1);
        }
        assert!(worst < 1e-3, "layout vertex {worst} m from F");
        // Orientation: each layout face's normal agrees with F's near its centre.
        for f in &l.faces {
            let c = f.iter().map(|&i| l.vertices[i as usize]).sum::<DVec3>() / f.len() as f64;
            let (t, _) = nearest_triangle(s, &bx, c);
            let [a, b, cc] = tri(s, t);
            let nf = (b - a).cross(cc - a).normalize();
            let nl = newell(l, f).normalize();
            assert!(
                nf.dot(nl) > 0.7,
                "layout face {f:?} disagrees with F: {}",
                nf.dot(nl)
            );
        }
        for p in d.paths.iter().flatten() {
            assert!(p.z.abs() < 1e-12 && p.is_finite());
        }
        assert!(d.costs == "glass" || d.costs == "metal");
        worst
    }

    /// Largest angle (degrees) between the normals of two F triangles sharing an edge, with the
    /// edges in `skip` (unordered vertex pairs) left out.
    pub fn max_dihedral(s: &PolyMesh, skip: &dyn Fn(u32, u32) -> bool) -> f64 {
        let dir = check_manifold(s, "surface");
        let normal = |f: usize| {
            let [a, b, c] = tri(s, f);
            (b - a).cross(c - a).normalize()
        };
        let mut worst = 0.0f64;
        for (&(a, b), &f) in &dir {
            if a < b && !skip(a, b) {
                if let Some(&g) = dir.get(&(b, a)) {
                    worst = worst.max(
                        normal(f)
                            .dot(normal(g))
                            .clamp(-1.0, 1.0)
                            .acos()
                            .to_degrees(),
                    );
                }
            }
        }
        worst
    }

    pub fn valence_histogram(l: &PolyMesh) -> std::collections::BTreeMap<usize, usize> {
        let mut h = std::collections::BTreeMap::new();
        for f in &l.faces {
            *h.entry(f.len()).or_insert(0) += 1;
        }
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn datasets_names_and_timing() {
        for name in NAMES {
            let t = std::time::Instant::now();
            let d = generate(name).unwrap();
            let secs = t.elapsed().as_secs_f64();
            println!(
                "{name}: {} F vertices, {} F triangles, {} layout vertices, faces by valence {:?}, \
                 {} lines, {} paths, {:.3} s (this profile)",
                d.surface.vertices.len(),
                d.surface.faces.len(),
                d.layout.vertices.len(),
                testutil::valence_histogram(&d.layout),
                d.layout.lines.len(),
                d.paths.len(),
                secs
            );
            assert_eq!(d.name, name);
            assert_eq!(generate(name).unwrap(), d, "{name} not deterministic");
        }
        assert!(generate("nope").is_none());
    }

    #[test]
    fn datasets_smooth_step() {
        assert_eq!(smooth_step(-1.0), 0.0);
        assert_eq!(smooth_step(2.0), 1.0);
        assert!((smooth_step(0.5) - 0.5).abs() < 1e-15);
        let mut prev = 0.0;
        for k in 1..100 {
            let s = smooth_step(k as f64 / 100.0);
            assert!(s >= prev);
            prev = s;
        }
    }
}
