//! `torus`: (√(x² + y²) − R)² + z² = r² (axis = the z axis), parameters `major` R and `minor` r,
//! R > r > 0 (SPEC section 2). Synclastic panels sit on the outer part, anticlastic ones on the
//! inner part; the latitude v (the paper's third shape parameter) is carried by the motion.
//!
//! At latitude v (point (R + r cos v, 0, r sin v)), with ρ = R + r cos v, frame (meridian,
//! parallel, inward normal): curvatures 1/r and κp = cos v/ρ, and c12 = −R sin v/(2rρ²).
//! Inverting: tan v = −2r c12/(κp(1 − rκp)) and R = (1 − rκp)²/√((2r c12)² + (κp(1 − rκp))²).
//! Since κp/κm = r cos v/ρ < 1/2 on the outer part, no torus with R > r matches a synclastic
//! point whose curvature ratio is ≥ 1/2 (a near-spherical patch): those get R → r.

use glam::{DMat3, DVec3};
use crate::math as m;

use super::frame::LocalFrame;
use super::signature::best_on_curve;
use super::{side, Kind, MoldType, Motion, ParamGrad, MAX_PARAMS};

#[derive(Clone, Copy, Debug)]
pub(crate) struct Torus {
    pub big: f64,
    pub r: f64,
}

/// Smallest R/r the fit starts from when curvatures ask for R ≤ r.
const MIN_RATIO: f64 = 1.001;
/// The solvers keep R − r ≥ GAP · r (SPEC: R > r).
const GAP: f64 = 1e-9;

impl Torus {
    /// Anchor at latitude v: e1 along the meridian (increasing v), e2 along the parallel (+y),
    /// inward normal.
    fn anchor(&self, v: f64) -> (DVec3, DMat3) {
        let (sv, cv) = m::sin_cos(v);
        (
            DVec3::new(self.big + self.r * cv, 0.0, self.r * sv),
            DMat3::from_cols(DVec3::new(-sv, 0.0, cv), DVec3::Y, DVec3::new(-cv, 0.0, -sv)),
        )
    }
    /// Latitude whose parallel curvature is κp (clamped), with sin v of the sign `sgn`.
    fn latitude_for(&self, kp: f64, sgn: f64) -> f64 {
        let den = 1.0 - kp * self.r;
        let cv = if den > 0.0 { (kp * self.big / den).clamp(-1.0, 1.0) } else { 1.0 };
        sgn * m::acos(cv)
    }
    /// Height-field coefficients (ALGORITHM convention) at latitude v.
    fn coeffs_at(&self, v: f64) -> [f64; 6] {
        let (sv, cv) = m::sin_cos(v);
        let rho = self.big + self.r * cv;
        [0.5 / self.r, 0.5 * cv / rho, 0.0, 0.0, -self.big * sv / (2.0 * self.r * rho * rho), 0.0]
    }
}

impl Kind for Torus {
    const TYPE: MoldType = MoldType::Torus;
    const NAME: &'static str = "torus";
    const NAMES: &'static [&'static str] = &["major", "minor"];
    const NP: usize = 2;
    const DOF: usize = 3;

    fn from_params(p: &[f64]) -> Self {
        Torus { big: p[0], r: p[1] }
    }
    fn params(&self) -> [f64; MAX_PARAMS] {
        [self.big, self.r, 0.0, 0.0, 0.0, 0.0]
    }
    fn valid(&self) -> bool {
        self.r > 0.0 && self.big > self.r && self.big.is_finite()
    }
    /// Solver coordinates: the gap g = R − r and r, so that the bound R > r is g ≥ GAP · r.
    fn stepped(&self, d: &[f64]) -> Self {
        let r = (self.r + d[1]).max(0.1 * self.r);
        let g = (self.big - self.r + d[0]).max(GAP * r);
        Torus { big: r + g, r }
    }
    #[inline]
    fn solver_grad(&self, p: DVec3, n: DVec3) -> ParamGrad {
        // ∂/∂g = ∂/∂R, ∂/∂r at fixed g = ∂/∂R + ∂/∂r.
        let g = self.grad(p, n);
        [g[0], g[0] + g[1], 0.0, 0.0, 0.0, 0.0]
    }
    fn blocked(&self, d: &[f64]) -> Option<usize> {
        (self.big - self.r <= 2.0 * GAP * self.r && d[0] < 0.0).then_some(0)
    }
    #[inline]
    fn project(&self, q: DVec3) -> (DVec3, DVec3) {
        let rho = (q.x * q.x + q.y * q.y).sqrt();
        let (ex, ey) = if rho > 1e-300 { (q.x / rho, q.y / rho) } else { (1.0, 0.0) };
        let (wr, wz) = (rho - self.big, q.z);
        let d = (wr * wr + wz * wz).sqrt();
        let (ur, uz) = if d > 1e-300 { (wr / d, wz / d) } else { (1.0, 0.0) };
        let pr = self.big + self.r * ur;
        (DVec3::new(pr * ex, pr * ey, self.r * uz), DVec3::new(ur * ex, ur * ey, uz))
    }
    #[inline]
    fn grad(&self, p: DVec3, n: DVec3) -> ParamGrad {
        // Outward distance √((ρ − R)² + z²) − r: ∂/∂R = −n_ρ, ∂/∂r = −1.
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        let (ex, ey) = if rho > 1e-300 { (p.x / rho, p.y / rho) } else { (1.0, 0.0) };
        let (nr, nz) = ((rho - self.big) / self.r, p.z / self.r);
        let s = side(n, DVec3::new(nr * ex, nr * ey, nz));
        [-s * nr, -s, 0.0, 0.0, 0.0, 0.0]
    }
    fn fit_candidates(f: &LocalFrame, out: &mut Vec<(Self, Motion)>) {
        let lmax = 1e4 * f.half_size.max(1e-9);
        for axis in 0..2 {
            let g = f.orient(axis, 1.0, false);
            let r = if g.k1 * lmax > 1.0 { 1.0 / g.k1 } else { lmax };
            let (kp, c12) = (g.k2, g.c[2]);
            let s1 = 1.0 - r * kp;
            let mut guesses: [(f64, f64); 2] = [(f64::NAN, 0.0); 2];
            if s1 > 1e-9 {
                let h = m::hypot(2.0 * r * c12, kp * s1);
                if h > 0.0 {
                    guesses[0] = ((s1 * s1 / h).min(1e2 * lmax), m::atan2(-2.0 * r * c12, kp * s1));
                }
            }
            // Ignoring the third-order term: the equator (outer or inner).
            let v0 = if kp >= 0.0 { 0.0 } else { std::f64::consts::PI };
            guesses[1] = (if kp != 0.0 { (1.0 / kp - r).abs().min(1e2 * lmax) } else { 1e2 * lmax }, v0);
            for (big, v) in guesses {
                if !big.is_finite() {
                    continue;
                }
                let t = if big > r * MIN_RATIO {
                    (Torus { big, r }, v)
                } else {
                    let t = Torus { big: r * MIN_RATIO, r };
                    (t, t.latitude_for(kp, if c12 > 0.0 { -1.0 } else { 1.0 }))
                };
                let (p0, m) = t.0.anchor(t.1);
                out.push((t.0, g.place(p0, m)));
            }
        }
    }
    fn placements(&self, f: &LocalFrame, out: &mut Vec<Motion>) {
        for axis in 0..2 {
            let g = f.orient(axis, 1.0, false);
            for sgn in [1.0, -1.0] {
                let (p0, m) = self.anchor(self.latitude_for(g.k2, sgn));
                out.push(g.place(p0, m));
            }
        }
    }
    fn reach(&self, target: &[f64; 6], l: f64) -> [f64; 6] {
        let pi = std::f64::consts::PI;
        best_on_curve(target, l, -pi, pi, |v| self.coeffs_at(v))
    }
}

#[cfg(test)]
mod tests {
    use super::super::testkit::check_kind;
    use super::*;

    #[test]
    fn projection_and_gradient() {
        let t = Torus { big: 7.0, r: 2.5 };
        for v0 in [0.4f64, 2.8] {
            let p0 = DVec3::new(7.0 + 2.5 * v0.cos(), 0.0, 2.5 * v0.sin());
            check_kind(&t, p0, |p| ((p.x * p.x + p.y * p.y).sqrt() - 7.0).hypot(p.z) - 2.5, |u, w| {
                let v = v0 + u / 2.5;
                let phi = w / (7.0 + 2.5 * v0.cos());
                let rr = 7.0 + 2.5 * v.cos();
                DVec3::new(rr * phi.cos(), rr * phi.sin(), 2.5 * v.sin())
            }, (-3.0, 3.0), (-3.5, 3.5));
        }
    }

    #[test]
    fn anchor_expansion_matches_and_inverts() {
        let t = Torus { big: 6.0, r: 2.0 };
        for v in [0.5, -1.2, 2.9] {
            let (p0, m) = t.anchor(v);
            let u = t.coeffs_at(v);
            for (x, y) in [(0.2, 0.0), (0.0, 0.2), (0.15, 0.1), (-0.1, 0.2)] {
                let h = u[0] * x * x + u[1] * y * y + u[4] * x * y * y;
                let q = p0 + m * DVec3::new(x, y, h);
                assert!((t.project(q).0 - q).length() < 2e-4);
            }
            // Inversion formula used by fit_candidates.
            let (r, kp, c12) = (2.0, 2.0 * u[1], u[4]);
            let s1 = 1.0 - r * kp;
            let h = (2.0 * r * c12).hypot(kp * s1);
            assert!(((s1 * s1 / h) - 6.0).abs() < 1e-12);
            assert!(((-2.0 * r * c12).atan2(kp * s1) - v).abs() < 1e-12);
        }
    }
}
