//! `cylinder`: x² + z² = r² (axis = the y axis), parameter `radius` r > 0 (SPEC section 2).
//! Homogeneous: every point has curvatures (1/r, 0), so a panel may sit anywhere on it.

use glam::{DMat3, DVec3};

use super::frame::LocalFrame;
use super::{side, Kind, MoldType, Motion, ParamGrad, MAX_PARAMS};

#[derive(Clone, Copy, Debug)]
pub(crate) struct Cylinder {
    pub r: f64,
}

/// Mold frame at the anchor (0, 0, r): e1 = x (around the axis), e2 = −y, normal = −z (inward,
/// so the curvature along e1 is +1/r).
fn anchor(r: f64) -> (DVec3, DMat3) {
    (DVec3::new(0.0, 0.0, r), DMat3::from_cols(DVec3::X, -DVec3::Y, -DVec3::Z))
}

impl Kind for Cylinder {
    const TYPE: MoldType = MoldType::Cylinder;
    const NAME: &'static str = "cylinder";
    const NAMES: &'static [&'static str] = &["radius"];
    const NP: usize = 1;
    const DOF: usize = 1;

    fn from_params(p: &[f64]) -> Self {
        Cylinder { r: p[0] }
    }
    fn params(&self) -> [f64; MAX_PARAMS] {
        [self.r, 0.0, 0.0, 0.0, 0.0, 0.0]
    }
    fn valid(&self) -> bool {
        self.r > 0.0 && self.r.is_finite()
    }
    fn stepped(&self, d: &[f64]) -> Self {
        Cylinder { r: (self.r + d[0]).max(0.1 * self.r) }
    }
    #[inline]
    fn project(&self, q: DVec3) -> (DVec3, DVec3) {
        let rho = (q.x * q.x + q.z * q.z).sqrt();
        let (ex, ez) = if rho > 1e-300 { (q.x / rho, q.z / rho) } else { (0.0, 1.0) };
        (DVec3::new(self.r * ex, q.y, self.r * ez), DVec3::new(ex, 0.0, ez))
    }
    #[inline]
    fn grad(&self, p: DVec3, n: DVec3) -> ParamGrad {
        // Outward distance ρ − r: ∂/∂r = −1.
        let out = DVec3::new(p.x, 0.0, p.z);
        [-side(n, out), 0.0, 0.0, 0.0, 0.0, 0.0]
    }
    fn fit_candidates(f: &LocalFrame, out: &mut Vec<(Self, Motion)>) {
        let rmax = 1e4 * f.half_size.max(1e-9);
        for axis in 0..2 {
            let g = f.orient(axis, 1.0, false);
            let r = if g.k1 * rmax > 1.0 { 1.0 / g.k1 } else { rmax };
            let (p0, m) = anchor(r);
            out.push((Cylinder { r }, g.place(p0, m)));
        }
    }
    fn placements(&self, f: &LocalFrame, out: &mut Vec<Motion>) {
        let (p0, m) = anchor(self.r);
        for axis in 0..2 {
            let k = if axis == 0 { f.k1 } else { f.k2 };
            out.push(f.orient(axis, 1.0, false).place(p0, m));
            if k.abs() * self.r < 0.5 {
                out.push(f.orient(axis, -1.0, false).place(p0, m));
            }
        }
    }
    fn reach(&self, _: &[f64; 6], _: f64) -> [f64; 6] {
        [0.5 / self.r, 0.0, 0.0, 0.0, 0.0, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::super::testkit::check_kind;
    use super::*;

    #[test]
    fn projection_and_gradient() {
        let k = Cylinder { r: 3.0 };
        check_kind(&k, DVec3::new(0.0, 0.0, 3.0), |p| (p.x * p.x + p.z * p.z).sqrt() - 3.0, |u, v| {
            DVec3::new(3.0 * u.sin(), v, 3.0 * u.cos())
        }, (-3.2, 3.2), (-3.0, 3.0));
    }
}
