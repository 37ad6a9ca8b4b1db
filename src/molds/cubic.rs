//! `cubic`: z = (a x² + b y²)/2 + c30 x³ + c21 x²y + c12 xy² + c03 y³, six parameters
//! (SPEC section 2). The most flexible analytic type: its initial guess is the segment's own
//! cubic height field in its principal frame.
//!
//! Closest point: plain Newton from the vertical foot (q_x, q_y) ([`super::foot`], two or three
//! steps for the near points registrations ask about); where it gives up, Newton on the 2-D
//! distance function with a Gauss–Newton Hessian where Newton's is not positive definite and a
//! backtracking line search.

use glam::{DMat3, DVec3};

use super::foot::{near_foot, newton_foot};
use super::frame::{LocalFrame, Sym};
use super::{side, Kind, MoldType, Motion, ParamGrad, MAX_PARAMS};

#[derive(Clone, Copy, Debug)]
pub(crate) struct Cubic {
    /// `[a, b, c30, c21, c12, c03]`.
    pub p: [f64; 6],
}

impl Cubic {
    /// Height and its first and second derivatives: (h, hx, hy, hxx, hxy, hyy).
    #[inline(always)]
    fn eval(&self, x: f64, y: f64) -> [f64; 6] {
        let [a, b, c30, c21, c12, c03] = self.p;
        let (xx, xy, yy) = (x * x, x * y, y * y);
        [
            0.5 * (a * xx + b * yy) + c30 * xx * x + c21 * xx * y + c12 * x * yy + c03 * yy * y,
            a * x + 3.0 * c30 * xx + 2.0 * c21 * xy + c12 * yy,
            b * y + c21 * xx + 2.0 * c12 * xy + 3.0 * c03 * yy,
            a + 6.0 * c30 * x + 2.0 * c21 * y,
            2.0 * c21 * x + 2.0 * c12 * y,
            b + 2.0 * c12 * x + 6.0 * c03 * y,
        ]
    }
    /// The robust closest point: Newton on the 2-D distance function from the vertical foot,
    /// with a Gauss–Newton Hessian where Newton's is not positive definite and a backtracking
    /// line search, then Newton polish. For points where [`newton_foot`] gives up.
    fn project_robust(&self, q: DVec3) -> (DVec3, DVec3) {
        let (mut x, mut y) = (q.x, q.y);
        let mut e = self.eval(x, y);
        let phi = |x: f64, y: f64, h: f64| {
            0.5 * ((x - q.x) * (x - q.x) + (y - q.y) * (y - q.y) + (h - q.z) * (h - q.z))
        };
        let mut f = phi(x, y, e[0]);
        for _ in 0..40 {
            let dz = e[0] - q.z;
            let gx = (x - q.x) + dz * e[1];
            let gy = (y - q.y) + dz * e[2];
            let (mut h11, mut h12, mut h22) =
                (1.0 + e[1] * e[1] + dz * e[3], e[1] * e[2] + dz * e[4], 1.0 + e[2] * e[2] + dz * e[5]);
            let mut det = h11 * h22 - h12 * h12;
            if !(h11 > 0.0 && det > 1e-12 * h11 * h22.abs()) {
                h11 = 1.0 + e[1] * e[1];
                h12 = e[1] * e[2];
                h22 = 1.0 + e[2] * e[2];
                det = h11 * h22 - h12 * h12;
            }
            let sx = -(h22 * gx - h12 * gy) / det;
            let sy = -(h11 * gy - h12 * gx) / det;
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let (xn, yn) = (x + t * sx, y + t * sy);
                let en = self.eval(xn, yn);
                let fn_ = phi(xn, yn, en[0]);
                if fn_ <= f {
                    x = xn;
                    y = yn;
                    e = en;
                    f = fn_;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            // Quadratic convergence: after a step below 1e-9 the foot is exact to rounding.
            if !accepted || t * (sx.abs() + sy.abs()) <= 1e-9 * (1.0 + x.abs() + y.abs()) {
                break;
            }
        }
        // Polish: near the foot the decrease of ½|q − p|² drowns in rounding and the line search
        // stops a step short; plain Newton steps judged by the gradient (q − p ∥ n) finish it.
        let grad = |x: f64, y: f64, e: &[f64; 6]| {
            let dz = e[0] - q.z;
            ((x - q.x) + dz * e[1], (y - q.y) + dz * e[2], dz)
        };
        for _ in 0..4 {
            let (gx, gy, dz) = grad(x, y, &e);
            let (h11, h12, h22) = (1.0 + e[1] * e[1] + dz * e[3], e[1] * e[2] + dz * e[4], 1.0 + e[2] * e[2] + dz * e[5]);
            let det = h11 * h22 - h12 * h12;
            if !(det.abs() > 1e-300) {
                break;
            }
            let (xn, yn) = (x - (h22 * gx - h12 * gy) / det, y - (h11 * gy - h12 * gx) / det);
            let en = self.eval(xn, yn);
            let (gxn, gyn, _) = grad(xn, yn, &en);
            if gxn * gxn + gyn * gyn < gx * gx + gy * gy {
                x = xn;
                y = yn;
                e = en;
            } else {
                break;
            }
        }
        (DVec3::new(x, y, e[0]), DVec3::new(-e[1], -e[2], 1.0).normalize())
    }
}

impl Kind for Cubic {
    const TYPE: MoldType = MoldType::Cubic;
    const NAME: &'static str = "cubic";
    const NAMES: &'static [&'static str] = &["a", "b", "c30", "c21", "c12", "c03"];
    const NP: usize = 6;
    const DOF: usize = 6;

    fn from_params(p: &[f64]) -> Self {
        Cubic { p: [p[0], p[1], p[2], p[3], p[4], p[5]] }
    }
    fn params(&self) -> [f64; MAX_PARAMS] {
        self.p
    }
    fn valid(&self) -> bool {
        self.p.iter().all(|v| v.is_finite())
    }
    fn stepped(&self, d: &[f64]) -> Self {
        let mut p = self.p;
        for (v, dv) in p.iter_mut().zip(d) {
            *v += dv;
        }
        Cubic { p }
    }
    #[inline]
    fn project(&self, q: DVec3) -> (DVec3, DVec3) {
        match newton_foot(q, |x, y| self.eval(x, y)) {
            Some((x, y, e)) => (DVec3::new(x, y, e[0]), DVec3::new(-e[1], -e[2], 1.0).normalize()),
            None => self.project_robust(q),
        }
    }
    #[inline(always)]
    fn project_near(&self, q: DVec3) -> (DVec3, DVec3) {
        near_foot(q, |x, y| self.eval(x, y)).unwrap_or_else(|| self.project(q))
    }
    #[inline]
    fn grad(&self, p: DVec3, n: DVec3) -> ParamGrad {
        let e = self.eval(p.x, p.y);
        let nh = DVec3::new(-e[1], -e[2], 1.0);
        let s = -side(n, nh) / nh.length();
        let (x, y) = (p.x, p.y);
        [s * 0.5 * x * x, s * 0.5 * y * y, s * x * x * x, s * x * x * y, s * x * y * y, s * y * y * y]
    }
    fn fit_candidates(f: &LocalFrame, out: &mut Vec<(Self, Motion)>) {
        let c = Cubic { p: [f.k1, f.k2, f.c[0], f.c[1], f.c[2], f.c[3]] };
        out.push((c, f.place(DVec3::ZERO, DMat3::IDENTITY)));
    }
    fn placements(&self, f: &LocalFrame, out: &mut Vec<Motion>) {
        for s in Sym::ALL {
            out.push(f.apply(s).place(DVec3::ZERO, DMat3::IDENTITY));
        }
    }
    fn reach(&self, _: &[f64; 6], _: f64) -> [f64; 6] {
        let [a, b, c30, c21, c12, c03] = self.p;
        [0.5 * a, 0.5 * b, c30, c21, c12, c03]
    }
}

#[cfg(test)]
mod tests {
    use super::super::testkit::check_kind;
    use super::*;

    /// The fast path and the robust projection find the same foot for points near the mold.
    #[test]
    fn fast_and_robust_projections_agree() {
        let k = Cubic { p: [0.3, -0.1, 0.02, -0.015, 0.01, 0.025] };
        let mut rng = super::super::synth::Lcg::new(5);
        let mut fast = 0;
        for _ in 0..2000 {
            let (x, y) = (rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
            let e = k.eval(x, y);
            let n = DVec3::new(-e[1], -e[2], 1.0).normalize();
            let q = DVec3::new(x, y, e[0]) + n * rng.range(-0.2, 0.2) + rng.unit_vector() * 0.01;
            let (a, b) = (k.project(q), k.project_robust(q));
            assert!((a.0 - b.0).length() < 1e-9 && (a.1 - b.1).length() < 1e-9, "{q}: {a:?} vs {b:?}");
            fast += newton_foot(q, |x, y| k.eval(x, y)).is_some() as usize;
        }
        assert!(fast > 1900, "the fast path served {fast} of 2000");
    }

    #[test]
    fn projection_and_gradient() {
        let k = Cubic { p: [0.3, -0.1, 0.02, -0.015, 0.01, 0.025] };
        let h = move |x: f64, y: f64| k.eval(x, y)[0];
        check_kind(&k, DVec3::new(0.1, 0.2, h(0.1, 0.2)), move |p| p.z - h(p.x, p.y), move |u, v| {
            DVec3::new(u, v, h(u, v))
        }, (-3.0, 3.0), (-3.0, 3.0));
    }
}
