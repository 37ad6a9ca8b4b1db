//! Molds: the simple surface types panels are cut from (SPEC section 2), and the fitting that
//! places them.
//!
//! A mold has a [`MoldType`] and shape parameters ([`Shape`]); its base surface is given in mold
//! coordinates by SPEC's canonical equation. A panel is a piece of that surface placed in the
//! world by a rigid [`Motion`]. This module provides, for every analytic type:
//! - closest-point projection and the derivative of the signed distance w.r.t. the shape
//!   parameters ([`Shape::project`], [`Shape::dist_param_grad`]);
//! - the segment's local frame ([`analyze`]: PCA, cubic height fit, principal curvatures);
//! - the local fit (shape + motion, [`fit_local`], [`fit_local_in_frame`]), the registration of
//!   a fixed shape ([`register`], [`register_in_frame`]) and the shared refit of one shape over
//!   several segments ([`refit_shared`]), all Levenberg–Marquardt with analytic Jacobians;
//! - the 6-D shape signature of ALGORITHM.md and its distance ([`signature`],
//!   [`signature_distance`], [`quick_reject`], [`reach_distance`]).
//!
//! Each type lives in its own file (`plane.rs`, `cylinder.rs`, ...) implementing the crate-private
//! `Kind` trait (name, parameters, projection, gradient, validity, initial guesses); the one
//! `match` over [`MoldType`] is the `with_kind!` macro below, so adding a type is one new file,
//! one enum variant (and its place in [`MoldType::ALL`]) and one arm of that macro. All solvers are generic
//! over `Kind` and monomorphised, so the per-sample loops have no dispatch and no allocation.

// Small dense linear algebra reads best with index loops, and `!(x > 0.0)` is how these
// solvers say "not positive, or NaN".
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The single dispatch point from a runtime [`MoldType`] to the compile-time [`Kind`]:
/// `with_kind!(kind, K => expr, custom => expr_for_custom)` binds the type alias `K`.
macro_rules! with_kind {
    ($kind:expr, $K:ident => $body:expr, custom => $custom:expr) => {
        match $kind {
            $crate::molds::MoldType::Plane => {
                type $K = $crate::molds::plane::Plane;
                $body
            }
            $crate::molds::MoldType::Cylinder => {
                type $K = $crate::molds::cylinder::Cylinder;
                $body
            }
            $crate::molds::MoldType::Cone => {
                type $K = $crate::molds::cone::Cone;
                $body
            }
            $crate::molds::MoldType::Paraboloid => {
                type $K = $crate::molds::paraboloid::Paraboloid;
                $body
            }
            $crate::molds::MoldType::Torus => {
                type $K = $crate::molds::torus::Torus;
                $body
            }
            $crate::molds::MoldType::Cubic => {
                type $K = $crate::molds::cubic::Cubic;
                $body
            }
            $crate::molds::MoldType::Custom => $custom,
        }
    };
}


mod foot;
pub mod frame;
mod lm;
pub mod motion;
pub mod synth;
#[cfg(test)]
mod testkit;

mod fit;
mod register;
mod shared;
mod signature;

mod cone;
mod cubic;
mod cylinder;
mod paraboloid;
mod plane;
mod torus;

pub use fit::{fit_local, fit_local_in_frame, fit_local_with_stall};
pub use frame::{analyze, analyze_points, LocalFrame, Sym};
pub use motion::Motion;
pub use register::{register, register_in_frame, register_within_from};
pub use shared::{refit_shared, refit_shared_fine};
pub use signature::{
    aligned_start, local_coeffs, nearest_sym, panel_frame, quick_reject, reach_distance, samples_signature,
    scale_coeffs, signature, signature_and_frame, signature_distance,
};

/// Most shape parameters any type has (cubic: 6). [`Shape::dist_param_grad`] returns this many.
pub const MAX_PARAMS: usize = 6;

/// The derivative of the signed distance w.r.t. each shape parameter, in `param_names` order;
/// entries past `params.len()` are 0.
pub type ParamGrad = [f64; MAX_PARAMS];

/// A mold type (SPEC section 2). Serialised lowercase (`"plane"`, `"cylinder"`, ...).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum MoldType {
    Plane,
    Cylinder,
    Cone,
    Paraboloid,
    Torus,
    Cubic,
    Custom,
}

impl MoldType {
    /// Every type, in ladder order (cheapest, least flexible first).
    pub const ALL: [MoldType; 7] = [
        MoldType::Plane,
        MoldType::Cylinder,
        MoldType::Cone,
        MoldType::Paraboloid,
        MoldType::Torus,
        MoldType::Cubic,
        MoldType::Custom,
    ];

    /// SPEC name: `"plane"`, `"cylinder"`, `"cone"`, `"paraboloid"`, `"torus"`, `"cubic"`, `"custom"`.
    pub fn name(self) -> &'static str {
        with_kind!(self, K => K::NAME, custom => "custom")
    }

    /// Inverse of [`MoldType::name`].
    pub fn from_name(s: &str) -> Option<MoldType> {
        MoldType::ALL.into_iter().find(|t| t.name() == s)
    }

    /// SPEC parameter names, in the order of [`Shape::params`].
    pub fn param_names(self) -> &'static [&'static str] {
        with_kind!(self, K => K::NAMES, custom => &[])
    }

    /// Shape degrees of freedom as the paper counts them (torus: major, minor and the latitude,
    /// which our rigid motion carries). Not always `param_names().len()`.
    pub fn shape_dof(self) -> usize {
        with_kind!(self, K => K::DOF, custom => 0)
    }
}

/// A mold's shape: its type and parameters in `param_names` order, SPEC units (cone in degrees).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shape {
    pub kind: MoldType,
    pub params: Vec<f64>,
}

impl Shape {
    /// A shape from its type and parameters (not checked; see [`Shape::is_valid`]).
    pub fn new(kind: MoldType, params: &[f64]) -> Shape {
        Shape { kind, params: params.to_vec() }
    }

    /// The right number of finite parameters within SPEC's ranges (r > 0, R > r > 0,
    /// 0 < α < 90°). Custom shapes have no parameters.
    pub fn is_valid(&self) -> bool {
        if self.params.len() != self.kind.param_names().len()
            || !self.params.iter().all(|v| v.is_finite())
        {
            return false;
        }
        with_kind!(self.kind, K => K::from_params(&self.params).valid(), custom => true)
    }

    /// Closest point on the base surface (mold coordinates) to `q`, with the unit normal there
    /// (either orientation; callers orient it with the reference normal). Exact for plane,
    /// cylinder, torus and cone; for the paraboloid a safeguarded 1-D Newton on the Lagrange
    /// multiplier (exact global minimiser); for the cubic a safeguarded 2-D Newton from the
    /// vertical foot (a local minimiser, the global one for points near the panel). The torus is
    /// the whole torus (inner and outer part); the cone is the nappe z > 0. Custom has no base
    /// surface here: it returns `(q, +z)`.
    pub fn project(&self, q: DVec3) -> (DVec3, DVec3) {
        with_kind!(self.kind, K => K::from_params(&self.params).project(q), custom => (q, DVec3::Z))
    }

    /// Derivative, w.r.t. each shape parameter, of the signed distance `n·(q − p)` of a fixed
    /// point q whose closest point is the surface point `p` (mold coordinates) with normal `n`
    /// (either orientation): `−(n·∇f/|∇f|)(∂f/∂θ)/|∇f|` for the implicit equation f = 0.
    /// Exact for every q on the normal line of p for plane, cylinder, cone and torus; first order
    /// in the distance for paraboloid and cubic. Cone: per degree. See [`ParamGrad`].
    pub fn dist_param_grad(&self, p: DVec3, n: DVec3) -> ParamGrad {
        with_kind!(self.kind, K => K::from_params(&self.params).grad(p, n), custom => [0.0; MAX_PARAMS])
    }

    /// Whether the panel placed by `motion` over `samples` is a smooth piece of the base surface
    /// (the solvers' admissibility: the cone's apex stays off the panel). True for custom.
    pub fn admissible(&self, motion: &Motion, samples: &Samples) -> bool {
        with_kind!(self.kind, K => K::from_params(&self.params).admissible(motion, samples), custom => true)
    }
}

/// Points of one segment on the reference surface, with the reference unit normals there and
/// optional non-negative weights (default 1).
#[derive(Clone, Copy, Debug)]
pub struct Samples<'a> {
    pub points: &'a [DVec3],
    pub normals: &'a [DVec3],
    pub weights: Option<&'a [f64]>,
}

impl<'a> Samples<'a> {
    /// Unweighted samples.
    pub fn new(points: &'a [DVec3], normals: &'a [DVec3]) -> Self {
        Samples { points, normals, weights: None }
    }
    #[inline]
    pub(crate) fn weight(&self, i: usize) -> f64 {
        match self.weights {
            Some(w) => w[i],
            None => 1.0,
        }
    }
}

/// A placed panel: its mold shape, its motion, and the weighted RMS and the maximum of the
/// distances of the samples to the placed panel surface (metres).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Fit {
    pub shape: Shape,
    pub motion: Motion,
    pub rms: f64,
    pub max: f64,
}

/// Closest point on the placed panel (world) to world point `q`, and the unit normal there (world).
pub fn project_world(shape: &Shape, motion: &Motion, q: DVec3) -> (DVec3, DVec3) {
    let (p, n) = shape.project(motion.to_mold(q));
    (motion.to_world(p), motion.normal_to_world(n))
}

/// One analytic mold type: its parameters, projection, parameter gradient and initial guesses.
/// Implemented by one small `Copy` struct per file; every solver is generic over it.
pub(crate) trait Kind: Copy + std::fmt::Debug {
    const TYPE: MoldType;
    /// SPEC name (also the serde name of `TYPE`).
    const NAME: &'static str;
    const NAMES: &'static [&'static str];
    /// Number of parameters (`NAMES.len()`).
    const NP: usize;
    /// Paper's shape degrees of freedom.
    const DOF: usize;
    /// From SPEC parameters (`NP` of them; not checked).
    fn from_params(p: &[f64]) -> Self;
    /// SPEC parameters, padded with zeros.
    fn params(&self) -> [f64; MAX_PARAMS];
    /// Within SPEC's ranges and finite.
    fn valid(&self) -> bool;
    /// Parameters plus solver increments `d[..NP]` (the coordinates of [`Kind::solver_grad`]),
    /// kept inside the valid range (clamped onto a bound where needed).
    fn stepped(&self, d: &[f64]) -> Self;
    /// [`Kind::grad`] in the solver's coordinates (default: the SPEC parameters themselves).
    #[inline]
    fn solver_grad(&self, p: DVec3, n: DVec3) -> ParamGrad {
        self.grad(p, n)
    }
    /// A solver coordinate that sits on its bound and that the step `d` pushes further out; the
    /// LM solves again with it frozen (an active set for the bound constraints).
    fn blocked(&self, _d: &[f64]) -> Option<usize> {
        None
    }
    /// Whether the panel placed by `m` over the samples is a smooth piece of the base surface
    /// (the solvers reject steps that leave this; the cone's apex must stay off the panel).
    fn admissible(&self, _m: &Motion, _s: &Samples) -> bool {
        true
    }
    /// See [`Shape::project`].
    fn project(&self, q: DVec3) -> (DVec3, DVec3);
    /// The foot point and normal the fitting LM's residuals use (`n·(q − p)` is the signed
    /// distance): [`Kind::project`] by default; height fields answer points near the surface
    /// from the vertical foot's tangent plane ([`foot::near_foot`]), exact to first order.
    #[inline(always)]
    fn project_near(&self, q: DVec3) -> (DVec3, DVec3) {
        self.project(q)
    }
    /// See [`Shape::dist_param_grad`].
    fn grad(&self, p: DVec3, n: DVec3) -> ParamGrad;
    /// Initial guesses (shape + motion) for a local fit, from the segment's local frame.
    fn fit_candidates(f: &LocalFrame, out: &mut Vec<(Self, Motion)>);
    /// Initial motions placing this fixed shape on the segment.
    fn placements(&self, f: &LocalFrame, out: &mut Vec<Motion>);
    /// The local height-field coefficients `(a, b, c, d, e, f)` (ALGORITHM.md's convention,
    /// z = a x² + b y² + c x³ + d x²y + e xy² + f y³, in the principal frame) of the point of
    /// this mold whose expansion is closest to `target` at half size `l`: anywhere for the
    /// homogeneous plane and cylinder, the best latitude (torus) or distance from the apex
    /// (cone), the apex/origin for paraboloid and cubic.
    fn reach(&self, target: &[f64; 6], l: f64) -> [f64; 6];

    fn to_shape(&self) -> Shape {
        Shape { kind: Self::TYPE, params: self.params()[..Self::NP].to_vec() }
    }
}

/// `sign(n·m)` as ±1 (+1 for 0).
#[inline]
pub(crate) fn side(n: DVec3, m: DVec3) -> f64 {
    if n.dot(m) < 0.0 {
        -1.0
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_counts() {
        for t in MoldType::ALL {
            assert_eq!(MoldType::from_name(t.name()), Some(t));
            let js = serde_json::to_string(&t).unwrap();
            assert_eq!(js, format!("\"{}\"", t.name()));
            assert_eq!(serde_json::from_str::<MoldType>(&js).unwrap(), t);
        }
        assert_eq!(MoldType::from_name("sphere"), None);
        assert_eq!(MoldType::Cylinder.param_names(), ["radius"]);
        assert_eq!(MoldType::Cone.param_names(), ["half_angle_deg"]);
        assert_eq!(MoldType::Paraboloid.param_names(), ["a", "b"]);
        assert_eq!(MoldType::Torus.param_names(), ["major", "minor"]);
        assert_eq!(MoldType::Cubic.param_names(), ["a", "b", "c30", "c21", "c12", "c03"]);
        assert!(MoldType::Plane.param_names().is_empty());
        assert!(MoldType::Custom.param_names().is_empty());
        let dof: Vec<usize> = MoldType::ALL.iter().map(|t| t.shape_dof()).collect();
        assert_eq!(dof, [0, 1, 1, 2, 3, 6, 0]);
    }

    #[test]
    fn validity() {
        let ok = |k, p: &[f64]| Shape::new(k, p).is_valid();
        assert!(ok(MoldType::Plane, &[]));
        assert!(!ok(MoldType::Plane, &[1.0]));
        assert!(ok(MoldType::Cylinder, &[2.0]));
        assert!(!ok(MoldType::Cylinder, &[0.0]));
        assert!(!ok(MoldType::Cylinder, &[f64::NAN]));
        assert!(ok(MoldType::Torus, &[3.0, 1.0]));
        assert!(!ok(MoldType::Torus, &[1.0, 1.0]));
        assert!(!ok(MoldType::Torus, &[3.0, -1.0]));
        assert!(ok(MoldType::Cone, &[30.0]));
        assert!(!ok(MoldType::Cone, &[90.0]));
        assert!(!ok(MoldType::Cone, &[0.0]));
        assert!(ok(MoldType::Paraboloid, &[-0.1, 0.2]));
        assert!(!ok(MoldType::Paraboloid, &[0.1]));
        assert!(ok(MoldType::Cubic, &[0.1, 0.2, 0.0, 0.0, 0.01, 0.0]));
        assert!(ok(MoldType::Custom, &[]));
    }

    #[test]
    fn project_world_maps_both_ways() {
        let m = Motion::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.7, DVec3::new(3.0, -1.0, 2.0));
        let s = Shape::new(MoldType::Cylinder, &[2.0]);
        let q = DVec3::new(0.3, 4.0, -1.0);
        let (pw, nw) = project_world(&s, &m, q);
        let (pm, nm) = s.project(m.to_mold(q));
        assert!((m.to_world(pm) - pw).length() < 1e-12);
        assert!((m.normal_to_world(nm) - nw).length() < 1e-12);
        let pm2 = m.to_mold(pw);
        assert!(((pm2.x * pm2.x + pm2.z * pm2.z).sqrt() - 2.0).abs() < 1e-12);
    }
}
