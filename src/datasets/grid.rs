//! Generated layouts of any size, for benchmarks and stress runs: the nearest `nu × nv` grid
//! of square ~1.5 m panels over a gently double-curved height field, each panel 4 × 4 quads of F.
//!
//! Radii of curvature are about 40 m and 70 m at the centre, plus a soft wave, so flat panels
//! are not enough at the default thresholds (a 1.5 m panel's sagitta is about 7 mm) and the
//! depot has to choose curved molds. Pure and deterministic, like the other datasets.

use glam::DVec3;

use crate::analytic;
use crate::io::project::Project;

/// Panel side length (metres).
pub const SIDE: f64 = 1.5;
/// F-quads per panel side.
pub const SUB: usize = 4;

/// The grid `(nu, nv)` whose panel count `nu * nv` is nearest `panels` (at least 1 × 1).
pub fn dims(panels: usize) -> (usize, usize) {
    let nu = (panels as f64).sqrt().round().max(1.0) as usize;
    let nv = (panels as f64 / nu as f64).round().max(1.0) as usize;
    (nu, nv)
}

/// The height field over an `nu × nv` grid, as a map of the unit square.
pub fn surface(nu: usize, nv: usize) -> impl Fn(f64, f64) -> DVec3 {
    let (w, h) = (nu as f64 * SIDE, nv as f64 * SIDE);
    move |u: f64, v: f64| {
        let (x, y) = ((u - 0.5) * w, (v - 0.5) * h);
        DVec3::new(x, y, x * x / 80.0 + y * y / 140.0 + 0.5 * (x / 15.0).sin() * (y / 20.0).cos())
    }
}

/// A project of about `panels` panels (exactly `nu * nv` of [`dims`]) with default settings.
pub fn project(panels: usize) -> Project {
    let (nu, nv) = dims(panels);
    analytic::grid_project(&surface(nu, nv), nu, nv, SUB)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_dims_and_size() {
        assert_eq!(dims(100), (10, 10));
        assert_eq!(dims(0), (1, 1));
        let (nu, nv) = dims(1200);
        assert!((nu * nv).abs_diff(1200) <= nu, "{nu} x {nv}");
        let p = project(100);
        assert_eq!(p.layout.faces.len(), 100);
        assert_eq!(p.surface.triangles.len(), 2 * 100 * SUB * SUB);
        assert_eq!(project(100), p, "deterministic");
    }
}
