//! Rigid motions `p_world = R p_mold + t` (det R = +1) and the small-increment update the
//! least-squares solvers apply to them.

use glam::{DMat3, DVec3};
use crate::math as m;

/// A rigid motion: `p_world = rotation · p_mold + translation`, `rotation` a proper rotation.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Motion {
    pub rotation: DMat3,
    pub translation: DVec3,
}

impl Default for Motion {
    fn default() -> Self {
        Motion::identity()
    }
}

impl Motion {
    pub fn identity() -> Self {
        Motion { rotation: DMat3::IDENTITY, translation: DVec3::ZERO }
    }
    pub fn new(rotation: DMat3, translation: DVec3) -> Self {
        Motion { rotation, translation }
    }
    /// Rotation by `angle` (radians) about the unit `axis`, then translation.
    pub fn from_axis_angle(axis: DVec3, angle: f64, translation: DVec3) -> Self {
        Motion { rotation: m::mat3_from_axis_angle(axis, angle), translation }
    }
    /// Mold → world.
    #[inline]
    pub fn to_world(&self, p: DVec3) -> DVec3 {
        self.rotation * p + self.translation
    }
    /// World → mold.
    #[inline]
    pub fn to_mold(&self, q: DVec3) -> DVec3 {
        self.rotation.transpose() * (q - self.translation)
    }
    /// A mold-space direction (normal) in world space.
    #[inline]
    pub fn normal_to_world(&self, n: DVec3) -> DVec3 {
        self.rotation * n
    }
    /// The inverse motion (world → mold).
    pub fn inverse(&self) -> Motion {
        let rt = self.rotation.transpose();
        Motion { rotation: rt, translation: -(rt * self.translation) }
    }
    /// `self ∘ other`: first `other`, then `self`.
    pub fn compose(&self, other: &Motion) -> Motion {
        Motion {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// The motion `self ∘ G`, G the SE(3) exponential of the mold-space twist (ω, δ) about the
    /// pivot `pc`: `G(x) = exp(ω)(x − pc) + pc + V(ω) δ` ([`se3_v`]), re-orthonormalised. To
    /// first order a world point's mold coordinates move by `−ω × (q_m − pc) − δ`; a twist that
    /// is a rotation about an axis through another point is exactly that finite rotation.
    pub fn incremented(&self, omega: DVec3, delta: DVec3, pc: DVec3) -> Motion {
        let e = exp_so3(omega);
        let r = orthonormalized(self.rotation * e);
        let t = self.translation + self.rotation * (pc + se3_v(omega) * delta - e * pc);
        Motion { rotation: r, translation: t }
    }

    /// Rotation angle (radians) and translation distance between two motions.
    pub fn distance(&self, other: &Motion) -> (f64, f64) {
        let d = self.rotation.transpose() * other.rotation;
        let c = ((d.x_axis.x + d.y_axis.y + d.z_axis.z - 1.0) * 0.5).clamp(-1.0, 1.0);
        (m::acos(c), (self.translation - other.translation).length())
    }
}

/// The rotation `exp([ω]×)` (Rodrigues).
pub fn exp_so3(w: DVec3) -> DMat3 {
    let th2 = w.length_squared();
    let (a, b) = if th2 < 1e-16 {
        (1.0 - th2 / 6.0, 0.5 - th2 / 24.0)
    } else {
        let th = th2.sqrt();
        (m::sin(th) / th, (1.0 - m::cos(th)) / th2)
    };
    // R = I + a [w]x + b [w]x²
    let k = DMat3::from_cols(
        DVec3::new(0.0, w.z, -w.y),
        DVec3::new(-w.z, 0.0, w.x),
        DVec3::new(w.y, -w.x, 0.0),
    );
    DMat3::IDENTITY + k * a + (k * k) * b
}

/// The `V(ω)` of the SE(3) exponential: `exp((ω, δ)) = (exp(ω), V(ω) δ)`.
pub fn se3_v(w: DVec3) -> DMat3 {
    let th2 = w.length_squared();
    let (b, c) = if th2 < 1e-12 {
        (0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0)
    } else {
        let th = th2.sqrt();
        ((1.0 - m::cos(th)) / th2, (th - m::sin(th)) / (th2 * th))
    };
    let k = DMat3::from_cols(
        DVec3::new(0.0, w.z, -w.y),
        DVec3::new(-w.z, 0.0, w.x),
        DVec3::new(w.y, -w.x, 0.0),
    );
    DMat3::IDENTITY + k * b + (k * k) * c
}

/// Gram–Schmidt on the columns (x, y), z = x × y: the nearest proper rotation for a matrix that
/// is one already up to rounding.
pub fn orthonormalized(m: DMat3) -> DMat3 {
    let x = m.x_axis.normalize();
    let y = (m.y_axis - x * x.dot(m.y_axis)).normalize();
    DMat3::from_cols(x, y, x.cross(y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_matches_axis_angle_and_increment_is_first_order() {
        let w = DVec3::new(0.3, -0.2, 0.5);
        let r = exp_so3(w);
        let r2 = DMat3::from_axis_angle(w.normalize(), w.length());
        assert!((r - r2).abs_diff_eq(DMat3::ZERO, 1e-14));
        assert!((exp_so3(DVec3::new(1e-9, 0.0, 0.0)) - DMat3::IDENTITY).abs_diff_eq(DMat3::ZERO, 1e-8));

        let m = Motion::from_axis_angle(DVec3::new(1.0, 1.0, 0.0).normalize(), 1.1, DVec3::new(1.0, 2.0, 3.0));
        let q = DVec3::new(0.4, -2.0, 1.5);
        let pc = DVec3::new(0.1, 0.2, -0.3);
        let (om, de) = (DVec3::new(1e-6, -2e-6, 0.5e-6), DVec3::new(-1e-6, 3e-6, 2e-6));
        let m2 = m.incremented(om, de, pc);
        let qm = m.to_mold(q);
        let pred = qm - om.cross(qm - pc) - de;
        assert!((m2.to_mold(q) - pred).length() < 1e-10);
        assert!((m2.rotation.determinant() - 1.0).abs() < 1e-14);
        // A twist that rotates about an axis through `piv` is applied as exactly that rotation.
        let piv = pc + DVec3::new(0.0, 0.0, -3.0);
        let w = DVec3::new(0.3, -0.1, 0.0);
        let m4 = Motion::identity().incremented(w, -w.cross(piv - pc), pc);
        assert!((m4.to_world(piv) - piv).length() < 1e-12);
        assert!(((m4.to_world(pc) - piv).length() - 3.0).abs() < 1e-12);
        let id = m.compose(&m.inverse());
        assert!(id.rotation.abs_diff_eq(DMat3::IDENTITY, 1e-14) && id.translation.length() < 1e-14);
        assert!((m.to_world(m.to_mold(q)) - q).length() < 1e-14);
    }
}
