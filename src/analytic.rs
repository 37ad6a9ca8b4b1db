//! Exact analytic surfaces with grid layouts, for known-answer tests and demos: a plane, a
//! cylinder patch, a torus band, a sphere cap, a cone patch and the seed's Fig. 7 arc strip.
//!
//! Each is a parametric map (u, v) ∈ [0,1]² → R³ sampled on a fine grid for F, with the layout
//! a sub-grid (so layout vertices are vertices of F).

use glam::DVec3;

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

/// A flat rectangle `w × h` in the xy plane.
pub fn plane(w: f64, h: f64, nu: usize, nv: usize) -> Project {
    grid_project(&|u, v| DVec3::new(u * w, v * h, 0.0), nu, nv, 4)
}

/// A cylinder patch of radius `r` (axis y), opening angle `angle` (radians), height `h`; the
/// front side faces outward.
pub fn cylinder(r: f64, angle: f64, h: f64, nu: usize, nv: usize) -> Project {
    grid_project(&|u, v| {
        let a = (u - 0.5) * angle;
        DVec3::new(r * a.sin(), v * h, r * a.cos())
    }, nu, nv, 8)
}

/// A band of a torus (axis z): major radius `big`, minor `small`, around the outer equator
/// between latitudes ±`lat` (radians) and over `sweep` radians of longitude.
pub fn torus_band(big: f64, small: f64, lat: f64, sweep: f64, nu: usize, nv: usize) -> Project {
    grid_project(&|u, v| {
        let phi = (u - 0.5) * sweep;
        let th = (v - 0.5) * 2.0 * lat;
        let rr = big + small * th.cos();
        DVec3::new(rr * phi.cos(), rr * phi.sin(), small * th.sin())
    }, nu, nv, 8)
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
    grid_project(&|u, v| {
        let phi = (u - 0.5) * sweep;
        let s = s0 + v * (s1 - s0);
        DVec3::new(s * alpha.sin() * phi.cos(), s * alpha.sin() * phi.sin(), s * alpha.cos())
    }, nu, nv, 8)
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
