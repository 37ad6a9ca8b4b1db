//! Skipper Library: an organic metal-clad blob about 60 × 40 × 15 m sitting on the ground (z up),
//! open at the bottom. The shell is the image of the unit disk q = (u, v), |q| = ρ ≤ 1, under
//!
//! * a half-ellipsoid with semi-axes 30, 20, 13 m, parametrised by the polar angle
//!   ψ = (π/2)(0.7ρ + 0.3ρ³) (so the steep walls get their share of the parameter):
//!   (30 u, 20 v)·sin ψ/ρ horizontally and 13 cos ψ up — a gently curved roof, highly curved
//!   eaves and vertical walls meeting the ground (z = 0) at ρ = 1;
//! * an organic warp: the plan widens towards +x and bends like a banana
//!   (y ← y(1 + 0.15 sin(πx/60)) + 3(x/30)² − 1.5), and the roof has a hump near x = 8 m and a
//!   dip near x = −16 m (z ← z·(1 + 0.18 g₁ − 0.12 g₂), Gaussians g).
//!
//! The layout is the dual of a regular triangulation: a hexagonal lattice of 20 rings
//! (1141 interior vertices, all of valence 6) bent onto the disk ring by ring. Each interior
//! vertex gives a hexagon through the centroids of its six triangles; each boundary vertex
//! gives a face closed along the ground through the vertex itself and the midpoints of its two
//! ground edges (pentagons and hexagons), 1261 panels in all. F subdivides every lattice triangle
//! 6 × 6 in the disk, which makes the centroids and the ground edges' midpoints F vertices;
//! all points are mapped by the same smooth function, so layout vertices are F
//! vertices and lie exactly on F (about 86 000 triangles, 72 per hexagon).
//!
//! Two access paths run on the ground 18–24 m off the footprint: path 1 along the middle of the
//! southern long side (polar angles 1.3π–1.7π, short enough that the facade facing it is seen
//! from every one of its eye points: importance 1 there), path 2 around the eastern end and along
//! the northern side (no point sees all of it: importance at most 0.78). Metal costs, kink 1°,
//! divergence 6 mm, deviation 50 mm.

use super::Dataset;
use crate::geom::PolyMesh;
use glam::{DVec2, DVec3};
use crate::math as m;
use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Rings of the hexagonal lattice.
const RINGS: usize = 20;
/// Points per access path.
const PATH_POINTS: usize = 150;

/// The shell point over disk point q (|q| ≤ 1).
pub fn shell(q: DVec2) -> DVec3 {
    let rho = q.length();
    let psi = FRAC_PI_2 * (0.7 * rho + 0.3 * rho.powi(3));
    // sin(ψ)/ρ, smooth and even in ρ; its limit at the top is (π/2)·0.7.
    let s = if rho < 1e-12 {
        FRAC_PI_2 * 0.7
    } else {
        m::sin(psi) / rho
    };
    let (x, y, z) = (30.0 * q.x * s, 20.0 * q.y * s, 13.0 * m::cos(psi).max(0.0));
    let y = y * (1.0 + 0.15 * m::sin(PI * x / 60.0)) + 3.0 * (x / 30.0).powi(2) - 1.5;
    let g1 = m::exp(-((x - 8.0).powi(2) + (y + 3.0).powi(2)) / 200.0);
    let g2 = m::exp(-((x + 16.0).powi(2) + y * y) / 128.0);
    DVec3::new(x, y, z * (1.0 + 0.18 * g1 - 0.12 * g2))
}

/// The lattice triangulation of the disk: domain points and CCW triangles; boundary vertices
/// are the last 6·RINGS points (ring RINGS, on the unit circle).
fn lattice() -> (Vec<DVec2>, Vec<[u32; 3]>) {
    let k_max = RINGS;
    let base = |k: usize| if k == 0 { 0 } else { 1 + 3 * k * (k - 1) };
    let idx = |k: usize, s: usize, m: usize| {
        if k == 0 {
            0
        } else {
            (base(k) + (s * k + m) % (6 * k)) as u32
        }
    };
    let mut pts = vec![DVec2::ZERO];
    for k in 1..=k_max {
        for i in 0..6 * k {
            // 0.1 rad offset so no lattice spoke lies on a symmetry axis of the plan.
            let a = TAU * i as f64 / (6 * k) as f64 + 0.1;
            pts.push(DVec2::new(m::cos(a), m::sin(a)) * (k as f64 / k_max as f64));
        }
    }
    let mut tris = Vec::with_capacity(6 * k_max * k_max);
    for k in 1..=k_max {
        for s in 0..6 {
            for m in 0..k {
                tris.push([idx(k - 1, s, m), idx(k, s, m), idx(k, s, m + 1)]);
                if m + 1 < k {
                    tris.push([idx(k - 1, s, m), idx(k, s, m + 1), idx(k - 1, s, m + 1)]);
                }
            }
        }
    }
    (pts, tris)
}

/// Subdivisions of each lattice triangle's sides in F: a multiple of 3 (centroids are lattice
/// points) and of 2 (ground-edge midpoints are). At 6 F's facets lie within about 2 mm of the
/// smooth surface their corner normals describe (at 3 up to 7 mm, more than the 6 mm divergence
/// threshold: custom panels, F's facets, then could not meet analytic neighbours).
const S: usize = 6;

/// Key of an F vertex: a lattice vertex, a point of a lattice edge (min, max, numerator of
/// the position from min in S-ths), a centroid, or another point inside a lattice triangle.
#[derive(Hash, PartialEq, Eq, Clone, Copy)]
enum Key {
    Vertex(u32),
    Edge(u32, u32, u8),
    Centroid(usize),
    Inner(usize, u8, u8),
}

struct Builder {
    domain: Vec<DVec2>,
    verts: Vec<DVec3>,
    keys: HashMap<Key, u32>,
}

impl Builder {
    fn get(&mut self, key: Key, q: DVec2) -> u32 {
        let next = self.verts.len() as u32;
        let id = *self.keys.entry(key).or_insert(next);
        if id == next {
            self.domain.push(q);
            self.verts.push(shell(q));
        }
        id
    }
}

pub fn generate() -> Dataset {
    let (pts, tris) = lattice();
    let n = pts.len();
    let n_boundary = 6 * RINGS;
    let on_ground = |v: u32| v as usize >= n - n_boundary;
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for (t, tri) in tris.iter().enumerate() {
        for e in 0..3 {
            directed.insert((tri[e], tri[(e + 1) % 3]), t);
        }
    }
    let is_boundary = |a: u32, b: u32| !directed.contains_key(&(b, a));

    // F: each lattice triangle S × S; centroids and ground-edge midpoints are lattice points.
    let mut b = Builder {
        domain: Vec::new(),
        verts: Vec::new(),
        keys: HashMap::new(),
    };
    let mut faces: Vec<Vec<u32>> = Vec::with_capacity(S * S * tris.len());
    let mut centroid = vec![0u32; tris.len()];
    let mut ground_mid: HashMap<(u32, u32), u32> = HashMap::new();
    for (t, &[ia, ib, ic]) in tris.iter().enumerate() {
        let (a, bb, c) = (pts[ia as usize], pts[ib as usize], pts[ic as usize]);
        // Lattice point (i, j) of the triangle = a + i/S (b − a) + j/S (c − a).
        let mut local = [[u32::MAX; S + 1]; S + 1];
        #[allow(clippy::needless_range_loop)] // (i, j) are lattice coordinates, not just indices
        for i in 0..=S {
            for j in 0..=S - i {
                let key = if (i, j) == (0, 0) {
                    Key::Vertex(ia)
                } else if (i, j) == (S, 0) {
                    Key::Vertex(ib)
                } else if (i, j) == (0, S) {
                    Key::Vertex(ic)
                } else if (i, j) == (S / 3, S / 3) {
                    Key::Centroid(t)
                } else if i > 0 && j > 0 && i + j < S {
                    Key::Inner(t, i as u8, j as u8)
                } else {
                    // On edge (p → q) at position `num`/S from p.
                    let (p, q, num) = if j == 0 {
                        (ia, ib, i)
                    } else if i == 0 {
                        (ia, ic, j)
                    } else {
                        (ib, ic, j)
                    };
                    if p < q {
                        Key::Edge(p, q, num as u8)
                    } else {
                        Key::Edge(q, p, (S - num) as u8)
                    }
                };
                let mut q = a + (bb - a) * (i as f64 / S as f64) + (c - a) * (j as f64 / S as f64);
                if let Key::Edge(p0, q0, _) = key {
                    if on_ground(p0) && on_ground(q0) {
                        q = q.normalize(); // ground edges follow the unit circle
                    }
                }
                local[i][j] = b.get(key, q);
            }
        }
        centroid[t] = local[S / 3][S / 3];
        for i in 0..S {
            for j in 0..S - i {
                faces.push(vec![local[i][j], local[i + 1][j], local[i][j + 1]]);
                if i + j + 1 < S {
                    faces.push(vec![local[i + 1][j], local[i + 1][j + 1], local[i][j + 1]]);
                }
            }
        }
        for (p, q, mid) in [(ia, ib, local[S / 2][0]), (ib, ic, local[S / 2][S / 2]), (ic, ia, local[0][S / 2])] {
            if is_boundary(p, q) {
                ground_mid.insert((p, q), mid);
            }
        }
    }
    let f_vertex: Vec<u32> = (0..n as u32).map(|v| b.keys[&Key::Vertex(v)]).collect();
    let surface = PolyMesh {
        vertices: b.verts,
        faces,
        lines: Vec::new(),
    };

    // Layout: the dual. For each lattice vertex, its triangles in CCW order.
    let mut fan_start: Vec<Option<usize>> = vec![None; n];
    for (t, tri) in tris.iter().enumerate() {
        for e in 0..3 {
            let (v, next) = (tri[e], tri[(e + 1) % 3]);
            // The first triangle of a boundary fan has its edge v → next on the boundary.
            if fan_start[v as usize].is_none() || is_boundary(v, next) {
                fan_start[v as usize] = Some(t);
            }
        }
    }
    let mut f_to_l: HashMap<u32, u32> = HashMap::new();
    let mut layout = PolyMesh::default();
    let mut lv = |f: u32, layout: &mut PolyMesh| {
        *f_to_l.entry(f).or_insert_with(|| {
            layout.vertices.push(surface.vertices[f as usize]);
            (layout.vertices.len() - 1) as u32
        })
    };
    for v in 0..n as u32 {
        let start = fan_start[v as usize].expect("every vertex has a triangle");
        let mut ring = Vec::new();
        let mut t = start;
        let last_third = loop {
            ring.push(t);
            let tri = tris[t];
            let e = tri.iter().position(|&x| x == v).unwrap();
            let third = tri[(e + 2) % 3];
            match directed.get(&(v, third)) {
                Some(&nt) if nt != start => t = nt,
                Some(_) => break None,
                None => break Some(third),
            }
        };
        let mut face = Vec::new();
        if let Some(third) = last_third {
            let tri = tris[start];
            let e = tri.iter().position(|&x| x == v).unwrap();
            let first = tri[(e + 1) % 3];
            face.push(lv(f_vertex[v as usize], &mut layout));
            face.push(lv(ground_mid[&(v, first)], &mut layout));
            face.extend(ring.iter().map(|&t| lv(centroid[t], &mut layout)));
            face.push(lv(ground_mid[&(third, v)], &mut layout));
        } else {
            face.extend(ring.iter().map(|&t| lv(centroid[t], &mut layout)));
        }
        layout.faces.push(face);
    }

    Dataset {
        name: "library",
        surface,
        layout,
        paths: vec![path(1.3 * PI, 1.7 * PI), path(-0.2 * PI, 0.6 * PI)],
        kink_deg: 1.0,
        divergence_mm: 6.0,
        deviation_mm: 50.0,
        costs: "metal",
    }
}

/// Footprint point at polar angle phi of the disk boundary.
fn ground(phi: f64) -> DVec2 {
    shell(DVec2::new(m::cos(phi), m::sin(phi))).truncate()
}

/// An access path from angle phi0 to phi1 (CCW), offset 18–24 m outwards from the footprint.
fn path(phi0: f64, phi1: f64) -> Vec<DVec3> {
    (0..PATH_POINTS)
        .map(|k| {
            let t = k as f64 / (PATH_POINTS - 1) as f64;
            let phi = phi0 + (phi1 - phi0) * t;
            let tangent = ground(phi + 1e-4) - ground(phi - 1e-4);
            let outward = DVec2::new(tangent.y, -tangent.x).normalize();
            let offset = 21.0 + 3.0 * m::cos(PI * t) * m::sin(3.0 * PI * t);
            (ground(phi) + outward * offset).extend(0.0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::*;

    #[test]
    fn datasets_library_structure() {
        let d = generate();
        let hist = valence_histogram(&d.layout);
        let n = d.layout.faces.len();
        assert!((1100..=1400).contains(&n), "{n} panels");
        assert!(
            hist[&6] as f64 >= 0.9 * n as f64,
            "hexagon-dominant: {hist:?}"
        );
        assert!(hist.keys().all(|&k| (5..=6).contains(&k)), "{hist:?}");
        assert!(d.surface.faces.len() >= 16 * n, "F fine enough");
        let worst = check_common(&d);
        assert!(worst < 1e-9, "layout vertices are F vertices: {worst}");
        let (lo, hi) = d
            .surface
            .vertices
            .iter()
            .fold((DVec3::MAX, DVec3::MIN), |(l, h), &p| (l.min(p), h.max(p)));
        let size = hi - lo;
        assert!(lo.z.abs() < 1e-9, "sits on the ground");
        assert!(
            (55.0..65.0).contains(&size.x) && (35.0..48.0).contains(&size.y),
            "{size}"
        );
        assert!((13.0..17.0).contains(&size.z), "{size}");
        // Open at the bottom: F's boundary edges all lie on the ground.
        let dir = check_manifold(&d.surface, "surface");
        let mut boundary = 0;
        for &(a, b) in dir.keys() {
            if !dir.contains_key(&(b, a)) {
                boundary += 1;
                let (pa, pb) = (
                    d.surface.vertices[a as usize],
                    d.surface.vertices[b as usize],
                );
                assert!(pa.z.abs() < 1e-9 && pb.z.abs() < 1e-9);
            }
        }
        assert!(boundary > 0);
        // Outward normals at the roof.
        for f in 0..d.surface.faces.len() {
            let [a, b, c] = tri(&d.surface, f);
            if a.z > 12.0 {
                assert!((b - a).cross(c - a).z > 0.0);
            }
        }
        let smooth = max_dihedral(&d.surface, &|_, _| false);
        assert!(smooth < 10.0, "F dihedral {smooth}");
    }

    #[test]
    fn datasets_library_paths() {
        let d = generate();
        assert_eq!(d.paths.len(), 2);
        let ground_pts: Vec<DVec2> = (0..2000).map(|k| ground(TAU * k as f64 / 2000.0)).collect();
        for (pi, path) in d.paths.iter().enumerate() {
            assert!((100..=200).contains(&path.len()));
            for p in path {
                assert_eq!(p.z, 0.0);
                let dist = ground_pts
                    .iter()
                    .map(|g| g.distance(p.truncate()))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    (15.0..=30.0).contains(&dist),
                    "path {pi} point {p} at {dist} m"
                );
            }
        }
        // Path 1 along the south side (y < 0), path 2 to the east and north.
        assert!(d.paths[0].iter().all(|p| p.y < -15.0));
        assert!(d.paths[1].iter().all(|p| p.x > 0.0 || p.y > 15.0));
    }
}
