//! Test helpers shared by the per-type tests: projection and gradient checks against an
//! implicit equation, a parametrisation and finite differences.

use glam::DVec3;

use super::synth::Lcg;
use super::{side, Kind};

/// Checks `K::project` (on the surface, normal parallel to q − p and to ∇f, no surface point of
/// a dense parametric grid closer) and `K::grad` (central differences of the signed distance).
pub(crate) fn check_kind<K: Kind>(
    k: &K,
    p0: DVec3,
    f: impl Fn(DVec3) -> f64,
    surf: impl Fn(f64, f64) -> DVec3,
    ur: (f64, f64),
    vr: (f64, f64),
) {
    let mut rng = Lcg::new(11);
    let m = 300;
    let mut grid = Vec::with_capacity(m * m);
    for i in 0..m {
        for j in 0..m {
            let u = ur.0 + (ur.1 - ur.0) * i as f64 / (m - 1) as f64;
            let v = vr.0 + (vr.1 - vr.0) * j as f64 / (m - 1) as f64;
            grid.push(surf(u, v));
        }
    }
    for g in grid.iter().step_by(997) {
        assert!(f(*g).abs() < 1e-9, "parametrisation off the surface: {g}");
    }
    for trial in 0..60 {
        let q = p0 + rng.unit_vector() * rng.range(0.0, 1.5);
        let (p, n) = k.project(q);
        assert!(f(p).abs() < 1e-10 * (1.0 + p.length()), "trial {trial}: f(p) = {}", f(p));
        assert!((n.length() - 1.0).abs() < 1e-12);
        let d = (q - p).length();
        assert!((q - p).cross(n).length() <= 1e-9 * (1.0 + d), "trial {trial}: q−p not along n");
        let h = 1e-6;
        let gf = DVec3::new(
            f(p + DVec3::X * h) - f(p - DVec3::X * h),
            f(p + DVec3::Y * h) - f(p - DVec3::Y * h),
            f(p + DVec3::Z * h) - f(p - DVec3::Z * h),
        )
        .normalize();
        assert!(gf.cross(n).length() < 1e-6, "trial {trial}: n not normal");
        let dmin = grid.iter().map(|g| (*g - q).length()).fold(f64::INFINITY, f64::min);
        assert!(d <= dmin + 1e-9, "trial {trial}: not the nearest point ({d} > {dmin})");

        // Parameter gradient vs central differences, at a point just off the surface.
        let q0 = p + n * 1e-3;
        let (p1, n1) = k.project(q0);
        let g = k.grad(p1, n1);
        let gneg = k.grad(p1, -n1);
        let par = k.params();
        for j in 0..K::NP {
            let hj = 1e-6 * par[j].abs().max(1.0);
            let dist = |delta: f64| {
                let mut pp = par;
                pp[j] += delta;
                let (pq, nq) = K::from_params(&pp[..K::NP]).project(q0);
                side(nq, n1) * nq.dot(q0 - pq)
            };
            let fd = (dist(hj) - dist(-hj)) / (2.0 * hj);
            assert!((fd - g[j]).abs() <= 2e-3 * fd.abs() + 1e-7, "trial {trial} param {j}: fd {fd} vs {}", g[j]);
            assert!((gneg[j] + g[j]).abs() < 1e-14);
        }
        for j in K::NP..super::MAX_PARAMS {
            assert_eq!(g[j], 0.0);
        }
    }
}
