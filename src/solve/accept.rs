//! Per-panel acceptance: does a placed analytic panel meet its share of the thresholds at its
//! own seam samples and stay within the deviation margin inside?
//!
//! Divergence and kink are seam quantities between two panels. With c on F, the triangle
//! inequality gives |p_i − p_j| ≤ |p_i − c| + |c − p_j| and ∠(n_i, n_j) ≤ ∠(n_i, n_F) + ∠(n_F, n_j),
//! so if every panel keeps a `share` of each threshold against F, every seam between two such
//! panels is valid (a custom panel is F itself and uses none). This decouples the segments and
//! turns mold selection into a set cover; the final verification uses the true seam measures.

use glam::DVec3;
use crate::math as m;

use crate::molds::{project_world, Motion, Shape};
use crate::problem::Problem;

/// One seam or boundary sample seen from one segment.
#[derive(Debug, Clone, Copy)]
pub struct SiteSample {
    pub point: DVec3,
    /// The common reference normal both panels of the seam are measured against.
    pub normal: DVec3,
    /// Allowed angle to the reference, radians (infinite on sharp seams and boundary edges).
    pub kink_allow: f64,
    /// Allowed distance from the curve point (model units).
    pub div_allow: f64,
}

/// Per-segment acceptance data.
#[derive(Debug, Clone)]
pub struct SegmentSites {
    pub samples: Vec<SiteSample>,
    /// Allowed distance of interior points from F (model units): the segment's deviation margin.
    pub deviation_allow: f64,
}

/// Tolerances for acceptance, in model units and as shares of the thresholds. With adaptive
/// limits, `divergence` and `deviation` are the loosest anywhere (bounds for pruning); the
/// sites carry each sample's own allowance.
#[derive(Debug, Clone, Copy)]
pub struct Tolerance {
    pub share: f64,
    pub divergence: f64,
    pub deviation: f64,
}

impl Tolerance {
    pub fn new(problem: &Problem, share: f64) -> Tolerance {
        Tolerance { share, divergence: problem.loosest_divergence(), deviation: problem.loosest_deviation() }
    }
}

/// What the acceptance allowances of a seam sample take from F and the common reference
/// normal, whatever the threshold share and kink limit: F's sag from the curve point, the
/// reference normal and the angle of a custom panel's normal to it (boundary samples: zeros).
/// Computed once per set of fits ([`site_geometry`]); [`build_sites`] is arithmetic on it.
#[derive(Debug, Clone, Copy)]
pub struct SiteGeometry {
    pub sag: f64,
    pub normal: DVec3,
    pub custom_angle: f64,
}

/// Every edge sample's [`SiteGeometry`]. `reference(e, k)` gives the common reference normal
/// at sample k of seam e (e.g. the mean of the two segments' best local fits). Edges mapped in
/// parallel (`par`, in edge order).
pub fn site_geometry(problem: &Problem, reference: &(dyn Fn(usize, usize) -> DVec3 + Sync)) -> Vec<Vec<SiteGeometry>> {
    crate::par::map_range(0..problem.layout.edges.len(), |e| {
        let edge = &problem.layout.edges[e];
        let site = &problem.edges[e];
        (0..site.curve_points.len()).map(|k| {
            if !edge.is_seam() {
                return SiteGeometry { sag: 0.0, normal: DVec3::Z, custom_angle: 0.0 };
            }
            let sag = site.sags[k];
            if edge.sharp.is_some() {
                return SiteGeometry { sag, normal: DVec3::Z, custom_angle: 0.0 };
            }
            let r = reference(e, k);
            // The custom panel's normal exactly as the evaluation takes it: at F's closest
            // point to the curve point (see `Paneling::project`).
            // (`SeamSite::foot_normals`: F's normal at the foot, seen from each segment.)
            let custom_angle = site.foot_normals.iter().map(|n| {
                let n = n[k];
                m::atan2(n.cross(r).length(), n.dot(r))
            }).fold(0.0, f64::max);
            SiteGeometry { sag, normal: r, custom_angle }
        }).collect()
    })
}

/// Builds every segment's acceptance samples at `tol`'s share from the edge samples'
/// `geometry`. The allowances leave room for a custom neighbour: a custom panel is F itself,
/// whose facets lie `sag` from the smooth curve point and whose normal differs from the
/// reference by some angle.
pub fn build_sites(problem: &Problem, tol: &Tolerance, geometry: &[Vec<SiteGeometry>]) -> Vec<SegmentSites> {
    // Room for a custom neighbour where one can fit at all (where F's facets alone break the
    // threshold, a custom neighbour is hopeless and not planned for).
    let room = |share_limit: f64, used: f64, limit: f64| if used < limit { share_limit.min(limit - used) } else { share_limit };
    // Per edge sample: (reference normal, kink allowance, divergence allowance).
    let per_edge: Vec<Vec<(DVec3, f64, f64)>> = (0..problem.layout.edges.len()).map(|e| {
        let edge = &problem.layout.edges[e];
        geometry[e].iter().enumerate().map(|(k, g)| {
            if !edge.is_seam() {
                return (DVec3::Z, f64::INFINITY, problem.deviation_limit(e, k));
            }
            let delta = problem.divergence_limit(e, k);
            let div = room(tol.share * delta, g.sag, delta);
            if edge.sharp.is_some() {
                return (DVec3::Z, f64::INFINITY, div);
            }
            let limit = problem.kink_limit(e, k).to_radians();
            (g.normal, room(tol.share * limit, g.custom_angle, limit), div)
        }).collect()
    }).collect();
    crate::par::map_range(0..problem.layout.faces.len(), |f| {
        let mut samples = Vec::new();
        for &e in &problem.layout.face_edges[f] {
            let e = e as usize;
            for (k, &c) in problem.edges[e].curve_points.iter().enumerate() {
                let (normal, kink_allow, div_allow) = per_edge[e][k];
                samples.push(SiteSample { point: c, normal, kink_allow, div_allow });
            }
        }
        SegmentSites { samples, deviation_allow: problem.segment_deviation_limit(f) }
    })
}

/// `error / allowance`, infinite where the allowance is 0.
#[inline]
pub(crate) fn ratio(error: f64, allowance: f64) -> f64 {
    if allowance > 0.0 { error / allowance } else { f64::INFINITY }
}

/// A placed panel's errors at seam sample `s`: its divergence ratio and, where `s` has a kink
/// allowance, the angle (radians) between the panel's normal (turned to the reference's side)
/// and the reference normal.
#[inline]
pub(crate) fn sample_errors(shape: &Shape, motion: &Motion, s: &SiteSample) -> (f64, Option<f64>) {
    let (dist, angle) = sample_distance(shape, motion, s);
    (ratio(dist, s.div_allow), angle)
}

/// [`sample_errors`] before the division by the divergence allowance: the distance from the
/// sample's point to the placed panel, and the angle.
#[inline]
pub(crate) fn sample_distance(shape: &Shape, motion: &Motion, s: &SiteSample) -> (f64, Option<f64>) {
    let (p, n) = project_world(shape, motion, s.point);
    let dist = (p - s.point).length();
    let angle = s.kink_allow.is_finite().then(|| {
        let n = if n.dot(s.normal) < 0.0 { -n } else { n };
        m::atan2(n.cross(s.normal).length(), n.dot(s.normal))
    });
    (dist, angle)
}

/// A placed panel's deviation ratio at interior point `q` of a segment with `sites`.
#[inline]
pub(crate) fn interior_ratio(shape: &Shape, motion: &Motion, q: DVec3, sites: &SegmentSites) -> f64 {
    (project_world(shape, motion, q).0 - q).length() / sites.deviation_allow
}

/// How far a placed panel is from acceptance: the largest ratio of error to allowance over all
/// its samples (≤ 1 means accepted). The allowances come from `sites` (built at `_tol`'s share).
pub fn badness(problem: &Problem, f: usize, sites: &SegmentSites, shape: &Shape, motion: &Motion, _tol: &Tolerance) -> f64 {
    badness_above(problem, f, sites, shape, motion, f64::INFINITY)
}

/// [`badness`] for callers that only compare it with `cap`: exact up to `cap`, and some value
/// above `cap` (the worst ratio seen so far) as soon as one sample exceeds it — most placements
/// judged by the solver fail at a seam sample, before the interior points are projected.
pub fn badness_above(problem: &Problem, f: usize, sites: &SegmentSites, shape: &Shape, motion: &Motion, cap: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for s in &sites.samples {
        let (div, angle) = sample_errors(shape, motion, s);
        worst = worst.max(div);
        if let Some(ang) = angle {
            worst = worst.max(ratio(ang, s.kink_allow));
        }
        if worst > cap.min(1e6) {
            return worst;
        }
    }
    let seg = &problem.segments[f];
    for &q in &seg.points[..seg.interior] {
        worst = worst.max(interior_ratio(shape, motion, q, sites));
        if worst > cap {
            return worst;
        }
    }
    worst
}
