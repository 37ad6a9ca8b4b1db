//! `cone`: x² + y² = (z tan α)², z > 0 (apex at the origin, axis = the z axis), parameter
//! `half_angle_deg` α in (0°, 90°) (SPEC section 2).
//!
//! At distance s from the apex along a ruling the curvatures are 0 (ruling) and
//! κ = 1/(s tan α) (around the axis), and the height field in the frame (around, towards the
//! apex, inward normal) is z = κ x²/2 + (κ/2s) x²y + …, so a segment's c21 gives
//! tan α = 2 c21/κ² and the apex distance s = κ/(2 c21).

use glam::{DMat3, DVec3};
use crate::math as m;

use super::frame::LocalFrame;
use super::signature::best_on_curve;
use super::{side, Kind, MoldType, Motion, ParamGrad, Samples, MAX_PARAMS};

/// The solvers keep α in [MIN_DEG, 90° − MIN_DEG].
const MIN_DEG: f64 = 1e-6;

#[derive(Clone, Copy, Debug)]
pub(crate) struct Cone {
    deg: f64,
    sin: f64,
    cos: f64,
}

impl Cone {
    pub fn new(deg: f64) -> Self {
        let (sin, cos) = m::sin_cos(deg.to_radians());
        Cone { deg, sin, cos }
    }
    /// Anchor at distance `s` from the apex on the ruling in the xz-plane: e1 around the axis
    /// (+y), e2 along the ruling towards the apex, inward normal.
    fn anchor(&self, s: f64) -> (DVec3, DMat3) {
        let (sa, ca) = (self.sin, self.cos);
        (
            DVec3::new(s * sa, 0.0, s * ca),
            DMat3::from_cols(DVec3::Y, DVec3::new(-sa, 0.0, -ca), DVec3::new(-ca, 0.0, sa)),
        )
    }
    /// Height-field coefficients (ALGORITHM convention) at the point with curvature κ.
    fn coeffs_at(&self, kappa: f64) -> [f64; 6] {
        [0.5 * kappa, 0.0, 0.0, 0.5 * kappa * kappa * self.sin / self.cos, 0.0, 0.0]
    }
}

/// The frame variant with the curved direction first, curving towards the normal, and c21 ≥ 0
/// (apex towards +y).
fn curved_first(f: &LocalFrame, axis: usize) -> LocalFrame {
    let g = f.orient(axis, 1.0, false);
    if g.c[1] < 0.0 {
        f.orient(axis, 1.0, true)
    } else {
        g
    }
}

impl Kind for Cone {
    const TYPE: MoldType = MoldType::Cone;
    const NAME: &'static str = "cone";
    const NAMES: &'static [&'static str] = &["half_angle_deg"];
    const NP: usize = 1;
    const DOF: usize = 1;

    fn from_params(p: &[f64]) -> Self {
        Cone::new(p[0])
    }
    fn params(&self) -> [f64; MAX_PARAMS] {
        [self.deg, 0.0, 0.0, 0.0, 0.0, 0.0]
    }
    fn valid(&self) -> bool {
        self.deg > 0.0 && self.deg < 90.0
    }
    fn stepped(&self, d: &[f64]) -> Self {
        Cone::new((self.deg + d[0]).clamp(MIN_DEG, 90.0 - MIN_DEG))
    }
    fn blocked(&self, d: &[f64]) -> Option<usize> {
        ((self.deg <= MIN_DEG && d[0] < 0.0) || (self.deg >= 90.0 - MIN_DEG && d[0] > 0.0)).then_some(0)
    }
    #[inline]
    fn project(&self, q: DVec3) -> (DVec3, DVec3) {
        let rho = (q.x * q.x + q.y * q.y).sqrt();
        let (ex, ey) = if rho > 1e-300 { (q.x / rho, q.y / rho) } else { (1.0, 0.0) };
        let t = rho * self.sin + q.z * self.cos;
        if t <= 0.0 {
            // Nearest is the apex.
            let l = q.length();
            return (DVec3::ZERO, if l > 0.0 { q / l } else { -DVec3::Z });
        }
        let rs = t * self.sin;
        (
            DVec3::new(rs * ex, rs * ey, t * self.cos),
            DVec3::new(self.cos * ex, self.cos * ey, -self.sin),
        )
    }
    #[inline]
    fn grad(&self, p: DVec3, n: DVec3) -> ParamGrad {
        // Outward distance ρ cos α − z sin α: ∂/∂α = −(ρ sin α + z cos α) = −|p| on the cone.
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        if rho <= 0.0 {
            return [0.0; MAX_PARAMS];
        }
        let out = DVec3::new(self.cos * p.x / rho, self.cos * p.y / rho, -self.sin);
        let t = rho * self.sin + p.z * self.cos;
        [-side(n, out) * t * std::f64::consts::PI / 180.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    }
    fn fit_candidates(f: &LocalFrame, out: &mut Vec<(Self, Motion)>) {
        let smax = 1e4 * f.half_size.max(1e-9);
        for axis in 0..2 {
            let g = curved_first(f, axis);
            let kappa = g.k1.max(1.0 / smax);
            let est = m::atan(2.0 * g.c[1] / (kappa * kappa)).to_degrees().clamp(0.5, 89.5);
            let fixed: &[f64] = if axis == 0 { &[est, 15.0, 35.0, 55.0, 75.0] } else { &[est] };
            for &deg in fixed {
                let c = Cone::new(deg);
                let s = (1.0 / (kappa * c.sin / c.cos)).min(smax);
                let (p0, m) = c.anchor(s);
                out.push((c, g.place(p0, m)));
            }
        }
    }
    fn placements(&self, f: &LocalFrame, out: &mut Vec<Motion>) {
        let smax = 1e4 * f.half_size.max(1e-9);
        for axis in 0..2 {
            let g = curved_first(f, axis);
            let s = (self.cos / (g.k1.max(1e-300) * self.sin)).min(smax);
            let (p0, m) = self.anchor(s);
            out.push(g.place(p0, m));
            if axis == 0 {
                out.push(g.apply(super::frame::Sym { swap: false, sx: -1.0, sy: -1.0 }).place(p0, m));
            }
        }
    }
    /// The apex stays off the panel: every sample's foot is on the nappe away from the apex, and
    /// seen from the axis the samples span less than ±80° around their mean direction (a panel
    /// around the apex would be a kinked "hat", which a flat cone otherwise offers for domes).
    fn admissible(&self, m: &Motion, s: &Samples) -> bool {
        let rt = m.rotation.transpose();
        let (mut sx, mut sy) = (0.0, 0.0);
        for &q in s.points {
            let v = rt * (q - m.translation);
            let rho = (v.x * v.x + v.y * v.y).sqrt();
            if !(rho * self.sin + v.z * self.cos > 0.0) || rho == 0.0 {
                return false;
            }
            sx += v.x / rho;
            sy += v.y / rho;
        }
        let len = (sx * sx + sy * sy).sqrt();
        if !(len > 0.0) {
            return false;
        }
        let (ux, uy) = (sx / len, sy / len);
        let cmin = m::cos(80f64.to_radians());
        s.points.iter().all(|&q| {
            let v = rt * (q - m.translation);
            (v.x * ux + v.y * uy) > cmin * (v.x * v.x + v.y * v.y).sqrt()
        })
    }
    fn reach(&self, target: &[f64; 6], l: f64) -> [f64; 6] {
        // One-parameter family over log κ.
        let (lo, hi) = (m::ln(1e-4 / l), m::ln(10.0 / l));
        best_on_curve(target, l, lo, hi, |t| self.coeffs_at(m::exp(t)))
    }
}

#[cfg(test)]
mod tests {
    use super::super::testkit::check_kind;
    use super::*;

    #[test]
    fn projection_and_gradient() {
        let c = Cone::new(35.0);
        let ta = c.sin / c.cos;
        let s0 = 6.0;
        let p0 = DVec3::new(s0 * c.sin, 0.0, s0 * c.cos);
        check_kind(&c, p0, |p| (p.x * p.x + p.y * p.y).sqrt() - p.z * ta, |u, v| {
            let (s, phi) = (s0 + u, v / (s0 * c.sin));
            DVec3::new(s * c.sin * phi.cos(), s * c.sin * phi.sin(), s * c.cos)
        }, (-3.0, 3.0), (-3.5, 3.5));
    }

    /// The coefficients the cone's anchor frame promises match its surface.
    #[test]
    fn anchor_expansion_matches() {
        let c = Cone::new(28.0);
        let s = 5.0;
        let (p0, m) = c.anchor(s);
        let kappa = c.cos / (s * c.sin);
        let u = c.coeffs_at(kappa);
        for (x, y) in [(0.2, 0.0), (0.0, 0.2), (0.15, 0.1), (-0.1, 0.2)] {
            let h = u[0] * x * x + u[3] * x * x * y;
            let q = p0 + m * DVec3::new(x, y, h);
            let (p, _) = c.project(q);
            assert!((q - p).length() < 2e-4, "{x} {y} {}", (q - p).length());
        }
    }
}
