//! The fast closest point ("foot") on a height field z = h(x, y): plain Newton on the 2-D
//! stationarity condition of ½|q − (x, y, h)|², started at the vertical foot (q_x, q_y).
//!
//! This is the projection the solver's registrations spend most of their time in (points within
//! millimetres of the mold, where the vertical foot is already close and Newton converges
//! quadratically in two or three steps). It gives up — and the caller falls back to its robust
//! projection — when the Hessian is not positive definite at an iterate, when a step does not
//! shrink the gradient, or after a few steps: the answer it does give is a strict local minimum
//! of the distance, exact to rounding.

use glam::DVec3;

/// Most Newton steps before giving up.
const MAX_STEPS: usize = 8;

/// Newton foot of `q` on the height field `eval(x, y) = [h, hx, hy, hxx, hxy, hyy]`.
/// Returns `(x, y, eval(x, y))` at the foot, or None (see the module doc).
#[inline(always)]
pub(crate) fn newton_foot(q: DVec3, eval: impl Fn(f64, f64) -> [f64; 6]) -> Option<(f64, f64, [f64; 6])> {
    let (mut x, mut y) = (q.x, q.y);
    let mut e = eval(x, y);
    let grad = |x: f64, y: f64, e: &[f64; 6]| {
        let dz = e[0] - q.z;
        ((x - q.x) + dz * e[1], (y - q.y) + dz * e[2], dz)
    };
    let (mut gx, mut gy, mut dz) = grad(x, y, &e);
    for _ in 0..MAX_STEPS {
        let (h11, h12, h22) = (1.0 + e[1] * e[1] + dz * e[3], e[1] * e[2] + dz * e[4], 1.0 + e[2] * e[2] + dz * e[5]);
        let det = h11 * h22 - h12 * h12;
        if !(h11 > 0.0 && det > 1e-9 * h11 * h22) {
            return None;
        }
        let (sx, sy) = (-(h22 * gx - h12 * gy) / det, -(h11 * gy - h12 * gx) / det);
        let (xn, yn) = (x + sx, y + sy);
        let en = eval(xn, yn);
        let (gxn, gyn, dzn) = grad(xn, yn, &en);
        let small = sx.abs() + sy.abs() <= 1e-9 * (1.0 + xn.abs() + yn.abs());
        if !(gxn * gxn + gyn * gyn < gx * gx + gy * gy) {
            // No progress: at the foot already (to rounding) if the step was negligible.
            return (small || gx == 0.0 && gy == 0.0).then_some((x, y, e));
        }
        (x, y, e, gx, gy, dz) = (xn, yn, en, gxn, gyn, dzn);
        // Quadratic convergence: after a step below 1e-9 the foot is exact to rounding, and
        // one more step (taken above only while it shrinks the gradient) would not move it.
        if small {
            return Some((x, y, e));
        }
    }
    None
}

/// Largest `|r| · κ · (1 + |∇h|²)` (distance times curvature, steepness-weighted) at which the
/// vertical foot's tangent plane stands in for the closest point in [`near_foot`]: the signed
/// distance it gives is then within about 1% of the true one (exactly 0 on the surface).
const NEAR: f64 = 1e-2;

/// The LM residuals' stand-in for the closest point of a sample near the height field: the
/// vertical foot `(q_x, q_y, h)` with its normal `n`, whose tangent plane gives the signed
/// distance `n·(q − p) = (q_z − h)/|(−h_x, −h_y, 1)|`. That is the true distance to first order
/// (its error is O(κ r²)), zero exactly on the surface and with the same gradient there, so a
/// fit converges to the same placement on exact data, and on 1 mm noise moves it by far less
/// than the noise — at one evaluation instead of Newton's three or four. None (the caller
/// projects exactly) for points farther out than [`NEAR`] allows.
#[inline(always)]
pub(crate) fn near_foot(q: DVec3, eval: impl Fn(f64, f64) -> [f64; 6]) -> Option<(DVec3, DVec3)> {
    let e = eval(q.x, q.y);
    let slope2 = e[1] * e[1] + e[2] * e[2];
    let len = (1.0 + slope2).sqrt();
    let r = (q.z - e[0]) / len;
    let kappa = e[3].abs() + e[4].abs() + e[5].abs();
    (r.abs() * kappa * (1.0 + slope2) <= NEAR).then(|| (DVec3::new(q.x, q.y, e[0]), DVec3::new(-e[1], -e[2], 1.0) / len))
}
