//! `paraboloid`: z = (a x² + b y²)/2, parameters `a`, `b` (curvatures at the apex, either sign)
//! (SPEC section 2).
//!
//! Closest point: with μ = z_p − q_z the Lagrange conditions give x = q_x/(1 + aμ),
//! y = q_y/(1 + bμ), and μ is the unique root of the decreasing function
//! g(μ) = (a x² + b y²)/2 − q_z − μ on the interval where 1 + aμ > 0 and 1 + bμ > 0 (there the
//! Lagrangian is convex, so that root is the global minimiser). Safeguarded Newton (bisection
//! when a step leaves the bracket), plus the focal case where the root sits on the boundary.
//! First, though, plain Newton from the vertical foot ([`super::foot`]): a foot it finds closer
//! than half the least radius of curvature 1/max(|a|, |b|) is the unique closest point.

use glam::{DMat3, DVec3};

use super::foot::{near_foot, newton_foot};
use super::frame::LocalFrame;
use super::{side, Kind, MoldType, Motion, ParamGrad, MAX_PARAMS};

#[derive(Clone, Copy, Debug)]
pub(crate) struct Paraboloid {
    pub a: f64,
    pub b: f64,
}

impl Kind for Paraboloid {
    const TYPE: MoldType = MoldType::Paraboloid;
    const NAME: &'static str = "paraboloid";
    const NAMES: &'static [&'static str] = &["a", "b"];
    const NP: usize = 2;
    const DOF: usize = 2;

    fn from_params(p: &[f64]) -> Self {
        Paraboloid { a: p[0], b: p[1] }
    }
    fn params(&self) -> [f64; MAX_PARAMS] {
        [self.a, self.b, 0.0, 0.0, 0.0, 0.0]
    }
    fn valid(&self) -> bool {
        self.a.is_finite() && self.b.is_finite()
    }
    fn stepped(&self, d: &[f64]) -> Self {
        Paraboloid { a: self.a + d[0], b: self.b + d[1] }
    }
    #[inline]
    fn project(&self, q: DVec3) -> (DVec3, DVec3) {
        // Fast path: a Newton foot closer than half the reach 1/max(|a|, |b|) (the least
        // radius of curvature) is the unique closest point.
        let (a, b) = (self.a, self.b);
        if let Some((x, y, e)) = newton_foot(q, |x, y| [0.5 * (a * x * x + b * y * y), a * x, b * y, a, 0.0, b]) {
            let p = DVec3::new(x, y, e[0]);
            if (q - p).length() * a.abs().max(b.abs()) < 0.5 {
                return (p, DVec3::new(-a * x, -b * y, 1.0).normalize());
            }
        }
        self.project_robust(q)
    }
    #[inline(always)]
    fn project_near(&self, q: DVec3) -> (DVec3, DVec3) {
        let (a, b) = (self.a, self.b);
        near_foot(q, |x, y| [0.5 * (a * x * x + b * y * y), a * x, b * y, a, 0.0, b]).unwrap_or_else(|| self.project(q))
    }
    #[inline]
    fn grad(&self, p: DVec3, n: DVec3) -> ParamGrad {
        let nh = DVec3::new(-self.a * p.x, -self.b * p.y, 1.0);
        let len = nh.length();
        let s = -side(n, nh) / len;
        [s * 0.5 * p.x * p.x, s * 0.5 * p.y * p.y, 0.0, 0.0, 0.0, 0.0]
    }
    fn fit_candidates(f: &LocalFrame, out: &mut Vec<(Self, Motion)>) {
        out.push((Paraboloid { a: f.k1, b: f.k2 }, f.place(DVec3::ZERO, DMat3::IDENTITY)));
    }
    fn placements(&self, f: &LocalFrame, out: &mut Vec<Motion>) {
        let sa = if self.a < 0.0 { -1.0 } else { 1.0 };
        for axis in 0..2 {
            for sign in [sa, -sa] {
                out.push(f.orient(axis, sign, false).place(DVec3::ZERO, DMat3::IDENTITY));
            }
        }
    }
    fn reach(&self, _: &[f64; 6], _: f64) -> [f64; 6] {
        [0.5 * self.a, 0.5 * self.b, 0.0, 0.0, 0.0, 0.0]
    }
}

impl Paraboloid {
    /// The closest point by the multiplier μ of the foot condition (global: Newton on μ inside
    /// its bracket, the focal cases from the equation), then Newton polish; for points where
    /// the fast path gives up.
    fn project_robust(&self, q: DVec3) -> (DVec3, DVec3) {
        let (a, b) = (self.a, self.b);
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for k in [a, b] {
            if k > 0.0 {
                lo = lo.max(-1.0 / k);
            } else if k < 0.0 {
                hi = hi.min(-1.0 / k);
            }
        }
        let gfun = |mu: f64| {
            let (da, db) = (1.0 + a * mu, 1.0 + b * mu);
            let (x, y) = (q.x / da, q.y / db);
            let g = 0.5 * (a * x * x + b * y * y) - q.z - mu;
            let dg = -a * a * x * x / da - b * b * y * y / db - 1.0;
            (g, dg)
        };
        let h0 = 0.5 * (a * q.x * q.x + b * q.y * q.y);
        let mut mu = (h0 - q.z) / (1.0 + a * a * q.x * q.x + b * b * q.y * q.y);
        if mu <= lo {
            mu = 0.5 * lo;
        } else if mu >= hi {
            mu = 0.5 * hi;
        }
        let (mut blo, mut bhi) = (lo, hi);
        for _ in 0..100 {
            let (g, dg) = gfun(mu);
            if g > 0.0 {
                blo = mu;
            } else if g < 0.0 {
                bhi = mu;
            } else {
                break;
            }
            let mut next = mu - g / dg;
            if !(next > blo && next < bhi) {
                next = if blo.is_finite() && bhi.is_finite() {
                    0.5 * (blo + bhi)
                } else if blo.is_finite() {
                    blo + (1.0f64).max(blo.abs())
                } else {
                    bhi - (1.0f64).max(bhi.abs())
                };
            }
            // Quadratic convergence: after a step below 1e-10 the root is exact to rounding.
            let done = (next - mu).abs() <= 1e-10 * (1.0 + mu.abs());
            mu = next;
            if done {
                break;
            }
        }
        let (da, db) = (1.0 + a * mu, 1.0 + b * mu);
        let mut x = q.x / da;
        let mut y = q.y / db;
        // Focal case: the root lies on the boundary of the interval, x (or y) from the equation.
        if da.abs() < 1e-9 && a != 0.0 {
            let x2 = (2.0 * (q.z + mu) - b * y * y) / a;
            x = if x2 > 0.0 { x2.sqrt().copysign(q.x) } else { 0.0 };
        } else if db.abs() < 1e-9 && b != 0.0 {
            let y2 = (2.0 * (q.z + mu) - a * x * x) / b;
            y = if y2 > 0.0 { y2.sqrt().copysign(q.y) } else { 0.0 };
        }
        // Polish with Newton on the foot condition (q − p) ∥ n, judged by its residual: the
        // multiplier's stopping rule leaves a residual that matters when q is very near.
        for _ in 0..4 {
            let dz = 0.5 * (a * x * x + b * y * y) - q.z;
            let (gx, gy) = ((x - q.x) + dz * a * x, (y - q.y) + dz * b * y);
            let (h11, h12, h22) = (1.0 + a * a * x * x + dz * a, a * x * b * y, 1.0 + b * b * y * y + dz * b);
            let det = h11 * h22 - h12 * h12;
            if !(det.abs() > 1e-300) {
                break;
            }
            let (xn, yn) = (x - (h22 * gx - h12 * gy) / det, y - (h11 * gy - h12 * gx) / det);
            let dzn = 0.5 * (a * xn * xn + b * yn * yn) - q.z;
            let (gxn, gyn) = ((xn - q.x) + dzn * a * xn, (yn - q.y) + dzn * b * yn);
            if gxn * gxn + gyn * gyn < gx * gx + gy * gy {
                x = xn;
                y = yn;
            } else {
                break;
            }
        }
        let p = DVec3::new(x, y, 0.5 * (a * x * x + b * y * y));
        (p, DVec3::new(-a * x, -b * y, 1.0).normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::super::testkit::check_kind;
    use super::*;

    /// The fast path and the global projection find the same foot for points near the mold.
    #[test]
    fn fast_and_robust_projections_agree() {
        let mut rng = super::super::synth::Lcg::new(6);
        for (a, b) in [(0.3, 0.1), (0.25, -0.2), (-0.15, -0.3), (0.2, 0.0)] {
            let k = Paraboloid { a, b };
            for _ in 0..500 {
                let (x, y) = (rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
                let n = DVec3::new(-a * x, -b * y, 1.0).normalize();
                let q = DVec3::new(x, y, 0.5 * (a * x * x + b * y * y)) + n * rng.range(-0.5, 0.5) + rng.unit_vector() * 0.01;
                let (f, r) = (k.project(q), k.project_robust(q));
                assert!((f.0 - r.0).length() < 1e-9 && (f.1 - r.1).length() < 1e-9, "{q}: {f:?} vs {r:?}");
            }
        }
    }

    #[test]
    fn projection_and_gradient() {
        for (a, b) in [(0.3, 0.1), (0.25, -0.2), (-0.15, -0.3), (0.2, 0.0)] {
            let k = Paraboloid { a, b };
            let h = move |x: f64, y: f64| 0.5 * (a * x * x + b * y * y);
            check_kind(&k, DVec3::new(0.3, -0.2, h(0.3, -0.2)), move |p| p.z - h(p.x, p.y), move |u, v| {
                DVec3::new(u, v, h(u, v))
            }, (-4.0, 4.0), (-4.0, 4.0));
        }
    }

    #[test]
    fn focal_points_on_the_axis() {
        // A point on the axis beyond the centre of curvature: nearest points off the axis.
        let k = Paraboloid { a: 0.5, b: 0.2 };
        let q = DVec3::new(0.0, 0.0, 5.0);
        let (p, n) = k.project(q);
        assert!((p.z - 0.5 * (0.5 * p.x * p.x + 0.2 * p.y * p.y)).abs() < 1e-12);
        assert!((q - p).cross(n).length() < 1e-9 * (q - p).length());
        assert!((q - p).length() < q.length() - 0.1);
    }
}
