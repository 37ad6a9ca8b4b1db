//! Exact analytic surfaces with grid layouts, for known-answer tests and demos: a plane, a
//! cylinder patch, a torus band, a sphere cap, a cone patch, a paraboloid patch and the seed's
//! Fig. 7 arc strip.
//!
//! Each is a parametric map (u, v) ∈ [0,1]² → R³ sampled on a fine grid for F, with the layout
//! a sub-grid (so layout vertices are vertices of F), or any polygons over parameter points
//! ([`param_project`], e.g. the honeycomb of [`hex_layout`]); [`moved`] places a project by a
//! rigid motion (a tilted axis, an apex away from the origin).

use glam::{DMat3, DVec3};

use crate::io::project::{LayoutJson, Project, SurfaceJson};

/// Builds a project from a parametric surface: `nu × nv` panels, each `sub × sub` F-quads.
/// Faces are oriented so that (∂u × ∂v) is the front side.
pub fn grid_project(f: &dyn Fn(f64, f64) -> DVec3, nu: usize, nv: usize, sub: usize) -> Project {
    let (gu, gv) = (nu * sub, nv * sub);
    let mut verts = Vec::with_capacity((gu + 1) * (gv + 1));
    for j in 0..=gv {
        for i in 0..=gu {
            verts.push(f(i as f64 / gu as f64, j as f64 / gv as f64).to_array());
        }
    }
    let id = |i: usize, j: usize| (j * (gu + 1) + i) as u32;
    let mut tris = Vec::with_capacity(2 * gu * gv);
    for j in 0..gv {
        for i in 0..gu {
            tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let mut lverts = Vec::new();
    for j in 0..=nv {
        for i in 0..=nu {
            lverts.push(verts[id(i * sub, j * sub) as usize]);
        }
    }
    let lid = |i: usize, j: usize| (j * (nu + 1) + i) as u32;
    let mut faces = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            faces.push(vec![lid(i, j), lid(i + 1, j), lid(i + 1, j + 1), lid(i, j + 1)]);
        }
    }
    Project::new(SurfaceJson { vertices: verts, triangles: tris }, LayoutJson { vertices: lverts, faces, sharp_edges: vec![] })
}

/// F as the fine `gu × gv` grid of `f` over [0,1]² (as [`grid_project`]); the layout the
/// polygons `faces` over the parameter points `uv`, mapped by `f` (on the smooth surface, within
/// the grid's chord error of F).
pub fn param_project(f: &dyn Fn(f64, f64) -> DVec3, gu: usize, gv: usize, uv: &[(f64, f64)], faces: Vec<Vec<u32>>) -> Project {
    let mut p = grid_project(f, gu, gv, 1);
    p.layout = LayoutJson { vertices: uv.iter().map(|&(u, v)| f(u, v).to_array()).collect(), faces, sharp_edges: vec![] };
    p
}

/// A honeycomb over [0,1]²: `nu` columns (even) and `nv` rows of cells; each row holds hexagons
/// two cells wide, offset by one cell from the row below, and a quad at the end of every other
/// row. Interior vertex lines zigzag by a quarter cell, so every hexagon is convex.
pub fn hex_layout(nu: usize, nv: usize) -> (Vec<(f64, f64)>, Vec<Vec<u32>>) {
    let nu = nu.max(2) & !1;
    let mut uv = Vec::new();
    let mut id = vec![u32::MAX; (nu + 1) * (nv + 1)];
    let mut vertex = |i: usize, j: usize, uv: &mut Vec<(f64, f64)>| -> u32 {
        let k = j * (nu + 1) + i;
        if id[k] == u32::MAX {
            let zig = if j == 0 || j == nv { 0.0 } else if (i + j) % 2 == 0 { 0.25 } else { -0.25 };
            id[k] = uv.len() as u32;
            uv.push((i as f64 / nu as f64, (j as f64 + zig) / nv as f64));
        }
        id[k]
    };
    let mut faces = Vec::new();
    for j in 0..nv {
        let shift = j % 2;
        if shift == 1 {
            faces.push(vec![vertex(0, j, &mut uv), vertex(1, j, &mut uv), vertex(1, j + 1, &mut uv), vertex(0, j + 1, &mut uv)]);
        }
        let mut x0 = shift;
        while x0 + 2 <= nu {
            let mut f = Vec::with_capacity(6);
            // The middle vertex of a boundary line is left out: the edge there is straight.
            f.push(vertex(x0, j, &mut uv));
            if j > 0 {
                f.push(vertex(x0 + 1, j, &mut uv));
            }
            f.push(vertex(x0 + 2, j, &mut uv));
            f.push(vertex(x0 + 2, j + 1, &mut uv));
            if j + 1 < nv {
                f.push(vertex(x0 + 1, j + 1, &mut uv));
            }
            f.push(vertex(x0, j + 1, &mut uv));
            faces.push(f);
            x0 += 2;
        }
        if x0 < nu {
            faces.push(vec![vertex(x0, j, &mut uv), vertex(nu, j, &mut uv), vertex(nu, j + 1, &mut uv), vertex(x0, j + 1, &mut uv)]);
        }
    }
    (uv, faces)
}

/// The project placed by the rigid motion x ↦ `rotation` x + `translation` (F and layout).
pub fn moved(mut p: Project, rotation: DMat3, translation: DVec3) -> Project {
    let m = |v: &mut [f64; 3]| *v = (rotation * DVec3::from_array(*v) + translation).to_array();
    p.surface.vertices.iter_mut().for_each(m);
    p.layout.vertices.iter_mut().for_each(m);
    p
}

/// The map of [`cylinder`].
pub fn cylinder_map(r: f64, angle: f64, h: f64) -> impl Fn(f64, f64) -> DVec3 {
    move |u, v| {
        let a = (u - 0.5) * angle;
        DVec3::new(r * a.sin(), v * h, r * a.cos())
    }
}

/// The map of [`torus_band`].
pub fn torus_map(big: f64, small: f64, lat: f64, sweep: f64) -> impl Fn(f64, f64) -> DVec3 {
    move |u, v| {
        let phi = (u - 0.5) * sweep;
        let th = (v - 0.5) * 2.0 * lat;
        let rr = big + small * th.cos();
        DVec3::new(rr * phi.cos(), rr * phi.sin(), small * th.sin())
    }
}

/// The map of [`cone`].
pub fn cone_map(alpha: f64, s0: f64, s1: f64, sweep: f64) -> impl Fn(f64, f64) -> DVec3 {
    move |u, v| {
        let phi = (u - 0.5) * sweep;
        let s = s0 + v * (s1 - s0);
        DVec3::new(s * alpha.sin() * phi.cos(), s * alpha.sin() * phi.sin(), s * alpha.cos())
    }
}

/// The map of [`paraboloid`]: z = (a x² + b y²) / 2 over [x0, x0 + w] × [y0, y0 + h].
pub fn paraboloid_map(a: f64, b: f64, x0: f64, y0: f64, w: f64, h: f64) -> impl Fn(f64, f64) -> DVec3 {
    move |u, v| {
        let (x, y) = (x0 + u * w, y0 + v * h);
        DVec3::new(x, y, 0.5 * (a * x * x + b * y * y))
    }
}

/// A patch of the paraboloid z = (a x² + b y²) / 2 over [x0, x0 + w] × [y0, y0 + h] (the apex,
/// at the origin, need not lie on it).
#[allow(clippy::too_many_arguments)]
pub fn paraboloid(a: f64, b: f64, x0: f64, y0: f64, w: f64, h: f64, nu: usize, nv: usize) -> Project {
    grid_project(&paraboloid_map(a, b, x0, y0, w, h), nu, nv, 8)
}

/// A flat rectangle `w × h` in the xy plane.
pub fn plane(w: f64, h: f64, nu: usize, nv: usize) -> Project {
    grid_project(&|u, v| DVec3::new(u * w, v * h, 0.0), nu, nv, 4)
}

/// A cylinder patch of radius `r` (axis y), opening angle `angle` (radians), height `h`; the
/// front side faces outward.
pub fn cylinder(r: f64, angle: f64, h: f64, nu: usize, nv: usize) -> Project {
    grid_project(&cylinder_map(r, angle, h), nu, nv, 8)
}

/// A band of a torus (axis z): major radius `big`, minor `small`, around the outer equator
/// between latitudes ±`lat` (radians) and over `sweep` radians of longitude.
pub fn torus_band(big: f64, small: f64, lat: f64, sweep: f64, nu: usize, nv: usize) -> Project {
    grid_project(&torus_map(big, small, lat, sweep), nu, nv, 8)
}

/// A sphere cap of radius `r` around +z, side `s` (approximately, as an angle `s / r`).
pub fn sphere_cap(r: f64, s: f64, nu: usize, nv: usize) -> Project {
    grid_project(&|u, v| {
        let (a, b) = ((u - 0.5) * s / r, (v - 0.5) * s / r);
        DVec3::new(a.tan(), b.tan(), 1.0).normalize() * r
    }, nu, nv, 8)
}

/// A patch of a right circular cone with apex at the origin, axis z, half-angle `alpha`
/// (radians), between distances `s0` and `s1` from the apex along the rulings, over `sweep` radians.
pub fn cone(alpha: f64, s0: f64, s1: f64, sweep: f64, nu: usize, nv: usize) -> Project {
    grid_project(&cone_map(alpha, s0, s1, sweep), nu, nv, 8)
}

/// The seed's Fig. 7 toy: a strip of circle arcs of radii from `r0` down to `r1`, joined with
/// tangent continuity (a cylindrical strip along y), one arc per segment, each of arc length `len`.
pub fn arc_strip(r0: f64, r1: f64, n: usize, len: f64, h: f64) -> Project {
    // Build the cross-section curve: arcs with radii linearly decreasing, tangent-continuous.
    let radii: Vec<f64> = (0..n).map(|k| r0 + (r1 - r0) * k as f64 / (n - 1).max(1) as f64).collect();
    let sub = 8;
    let mut pts = vec![(0.0f64, 0.0f64)];
    let (mut x, mut z, mut th) = (0.0f64, 0.0f64, 0.0f64);
    for &r in &radii {
        let dth = len / r;
        for s in 1..=sub {
            let t = th + dth * s as f64 / sub as f64;
            // curve bending toward -z: centre below the curve
            let cx = x - r * th.sin();
            let cz = z - r * th.cos();
            pts.push((cx + r * t.sin(), cz + r * t.cos()));
        }
        let t = th + dth;
        let cx = x - r * th.sin();
        let cz = z - r * th.cos();
        x = cx + r * t.sin();
        z = cz + r * t.cos();
        th = t;
    }
    let curve = move |u: f64| {
        let f = u * (pts.len() - 1) as f64;
        let k = (f.floor() as usize).min(pts.len() - 2);
        let w = f - k as f64;
        (pts[k].0 * (1.0 - w) + pts[k + 1].0 * w, pts[k].1 * (1.0 - w) + pts[k + 1].1 * w)
    };
    // F vertices coincide with the arc samples (sub per segment); layout = one panel per arc.
    grid_project(&move |u, v| {
        let (x, z) = curve(u);
        DVec3::new(x, v * h, z)
    }, n, 1, sub)
}
