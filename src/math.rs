//! Transcendental functions for everything that ends up in a report, through the pure-Rust
//! `libm` crate, so that the native build and the wasm build compute bit-identical numbers.
//!
//! `f64::sin`, `exp`, `atan2` … call the platform's C library natively (glibc here) and a Rust
//! port of musl's in wasm; the two differ in the last bit now and then, and the solver's
//! iterations (LM fits, registrations, the discrete step's ties) amplify that to 1e-5 in a
//! report. Calling one implementation on both targets makes the reports equal
//! (`tests/node/determinism.test.mjs`). Arithmetic, `sqrt`, `mul_add` and `powi` are exact or
//! the same code on both targets and stay as they are. Of glam's functions that use std's
//! trigonometry only `DMat3::from_axis_angle` matters to the solver: [`mat3_from_axis_angle`].
//! (glam's `libm` feature would do it too, but it also sends `sqrt`, `floor` … through libm,
//! which in wasm on stable Rust is a software `sqrt`: slower, for nothing.)
//!
//! Use as `m::atan2(y, x)` in place of `y.atan2(x)` (`use crate::math as m;`).

use glam::{DMat3, DVec3};

pub use libm::{acos, asin, atan, atan2, cbrt, cos, exp, hypot, pow as powf, sin, tan};

/// Natural logarithm (`f64::ln`).
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// ln(1 + x), accurate near 0 (`f64::ln_1p`).
#[inline]
pub fn ln_1p(x: f64) -> f64 {
    libm::log1p(x)
}

/// (sin x, cos x) (`f64::sin_cos`).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// The rotation by `angle` about the unit `axis` (glam's `DMat3::from_axis_angle`, whose sine
/// and cosine would come from std: same formula, [`sin_cos`] here).
#[inline]
pub fn mat3_from_axis_angle(axis: DVec3, angle: f64) -> DMat3 {
    let (sin, cos) = sin_cos(angle);
    let (xsin, ysin, zsin) = (axis * sin).into();
    let (x, y, z) = axis.into();
    let (x2, y2, z2) = (axis * axis).into();
    let omc = 1.0 - cos;
    let (xyomc, xzomc, yzomc) = (x * y * omc, x * z * omc, y * z * omc);
    DMat3::from_cols(
        DVec3::new(x2 * omc + cos, xyomc + zsin, xzomc - ysin),
        DVec3::new(xyomc - zsin, y2 * omc + cos, yzomc + xsin),
        DVec3::new(xzomc + ysin, yzomc - xsin, z2 * omc + cos),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agree_with_std_to_an_ulp_or_two() {
        // Not bit-equal to std (that is the point), but the same functions.
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs()).max(1e-300);
        for i in -40..=40 {
            let x = i as f64 * 0.173;
            assert!(close(sin(x), x.sin()) && close(cos(x), x.cos()) && close(atan2(x, 0.7), x.atan2(0.7)));
            assert!(close(exp(x), x.exp()) && close(atan(x), x.atan()) && close(hypot(x, 2.0), x.hypot(2.0)));
            assert_eq!(sin_cos(x), (sin(x), cos(x)));
            if x > -1.0 {
                assert!(close(ln_1p(x), x.ln_1p()));
            }
            if x > 0.0 {
                assert!(close(ln(x), x.ln()) && close(powf(x, -0.25), x.powf(-0.25)));
            }
            let axis = DVec3::new(0.3, -0.5, 0.8).normalize();
            let (r, g) = (mat3_from_axis_angle(axis, x), DMat3::from_axis_angle(axis, x));
            assert!(r.abs_diff_eq(g, 1e-15), "{r} vs {g}");
            let c = (x / 7.0).clamp(-1.0, 1.0);
            assert!(close(acos(c), c.acos()) && close(asin(c), c.asin()));
        }
    }
}
