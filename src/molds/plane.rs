//! `plane`: z = 0 in mold coordinates, no parameters (SPEC section 2). All planar panels share one
//! flat bed.

use glam::{DMat3, DVec3};

use super::frame::LocalFrame;
use super::{Kind, MoldType, Motion, ParamGrad, MAX_PARAMS};

#[derive(Clone, Copy, Debug)]
pub(crate) struct Plane;

impl Kind for Plane {
    const TYPE: MoldType = MoldType::Plane;
    const NAME: &'static str = "plane";
    const NAMES: &'static [&'static str] = &[];
    const NP: usize = 0;
    const DOF: usize = 0;

    fn from_params(_: &[f64]) -> Self {
        Plane
    }
    fn params(&self) -> [f64; MAX_PARAMS] {
        [0.0; MAX_PARAMS]
    }
    fn valid(&self) -> bool {
        true
    }
    fn stepped(&self, _: &[f64]) -> Self {
        Plane
    }
    #[inline]
    fn project(&self, q: DVec3) -> (DVec3, DVec3) {
        (DVec3::new(q.x, q.y, 0.0), DVec3::Z)
    }
    #[inline]
    fn grad(&self, _: DVec3, _: DVec3) -> ParamGrad {
        [0.0; MAX_PARAMS]
    }
    fn fit_candidates(f: &LocalFrame, out: &mut Vec<(Self, Motion)>) {
        out.push((Plane, f.place(DVec3::ZERO, DMat3::IDENTITY)));
    }
    fn placements(&self, f: &LocalFrame, out: &mut Vec<Motion>) {
        out.push(f.place(DVec3::ZERO, DMat3::IDENTITY));
    }
    fn reach(&self, _: &[f64; 6], _: f64) -> [f64; 6] {
        [0.0; 6]
    }
}
