//! Per-panel acceptance: does a placed analytic panel meet its share of the thresholds at its
//! own seam samples and stay within the deviation margin inside?
//!
//! Divergence and kink are seam quantities between two panels. With c on F, the triangle
//! inequality gives |p_i − p_j| ≤ |p_i − c| + |c − p_j| and ∠(n_i, n_j) ≤ ∠(n_i, n_F) + ∠(n_F, n_j),
//! so if every panel keeps a `share` of each threshold against F, every seam between two such
//! panels is valid (a custom panel is F itself and uses none). This decouples the segments and
//! turns mold selection into a set cover; the final verification uses the true seam measures.

use glam::DVec3;

use crate::geom::sampling::normal_on_side;
use crate::molds::{project_world, Motion, Shape};
use crate::problem::Problem;

/// One seam or boundary sample seen from one segment.
#[derive(Debug, Clone, Copy)]
pub struct SiteSample {
    pub point: DVec3,
    /// F's normal on this segment's side.
    pub normal: DVec3,
    /// Kink limit in radians (infinite on sharp seams and boundary edges).
    pub kink_limit: f64,
    /// False on boundary edges (no neighbour: only deviation counts).
    pub seam: bool,
}

/// Per-segment acceptance data.
#[derive(Debug, Clone)]
pub struct SegmentSites {
    pub samples: Vec<SiteSample>,
}

impl SegmentSites {
    pub fn build(problem: &Problem, f: usize) -> SegmentSites {
        let centre = problem.segments[f].fan.centre;
        let mut samples = Vec::new();
        for &e in &problem.layout.face_edges[f] {
            let e = e as usize;
            let edge = &problem.layout.edges[e];
            for (k, &c) in problem.edges[e].curve_points.iter().enumerate() {
                let kink_limit = if edge.is_seam() && edge.sharp.is_none() { problem.kink_limit(e, k).to_radians() } else { f64::INFINITY };
                samples.push(SiteSample { point: c, normal: normal_on_side(&problem.surface, c, centre), kink_limit, seam: edge.is_seam() });
            }
        }
        SegmentSites { samples }
    }
}

/// Tolerances for acceptance, in model units and as shares of the thresholds.
#[derive(Debug, Clone, Copy)]
pub struct Tolerance {
    pub divergence: f64,
    pub kink_share: f64,
    pub deviation: f64,
}

impl Tolerance {
    pub fn new(problem: &Problem, share: f64) -> Tolerance {
        Tolerance { divergence: share * problem.divergence_tol(), kink_share: share, deviation: problem.deviation_tol() }
    }
}

/// How far a placed panel is from acceptance: the largest ratio of error to allowance over all
/// its samples (≤ 1 means accepted).
pub fn badness(problem: &Problem, f: usize, sites: &SegmentSites, shape: &Shape, motion: &Motion, tol: &Tolerance) -> f64 {
    let mut worst: f64 = 0.0;
    for s in &sites.samples {
        let (p, n) = project_world(shape, motion, s.point);
        let d = (p - s.point).length();
        let allow = if s.seam { tol.divergence } else { tol.deviation };
        worst = worst.max(d / allow);
        if s.kink_limit.is_finite() {
            let n = if n.dot(s.normal) < 0.0 { -n } else { n };
            let ang = n.cross(s.normal).length().atan2(n.dot(s.normal));
            worst = worst.max(ang / (tol.kink_share * s.kink_limit));
        }
        if worst > 1e6 {
            return worst;
        }
    }
    let seg = &problem.segments[f];
    for &q in &seg.points[..seg.interior] {
        let (p, _) = project_world(shape, motion, q);
        worst = worst.max((p - q).length() / tol.deviation);
    }
    worst
}
