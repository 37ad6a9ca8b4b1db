//! Candidate molds: local fits of every enabled type to every segment, their shape signatures,
//! and the pruned (candidate mold, segment) registrations that say which segments a mold covers.

use glam::DVec3;
use rstar::primitives::GeomWithData;
use rstar::RTree;

use crate::molds::frame::Sym;
use crate::molds::{aligned_start, analyze, fit_local_in_frame, register, register_within_from, signature_and_frame, signature_distance, Fit, LocalFrame, MoldType, Samples, Shape};
use crate::problem::Problem;

use super::accept::{badness_above, SegmentSites, Tolerance};

/// The local fits of one segment, one per enabled type (None where a fit failed).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SegmentFits {
    pub fits: Vec<Option<Fit>>,
    pub sigs: Vec<[f64; 6]>,
    /// The own-fit panel's local frame (world coordinates) each signature was read from
    /// ([`crate::molds::panel_frame`]).
    pub frames: Vec<Option<LocalFrame>>,
    /// badness of each local fit (≤ 1: the type alone can make this panel).
    pub bad: Vec<f64>,
}

pub fn samples(problem: &Problem, f: usize) -> Samples<'_> {
    let s = &problem.segments[f];
    Samples::new(&s.points, &s.normals)
}

/// A thinned copy of each segment's samples for fast trial registrations: every 5th interior
/// point and every 3rd boundary point (23 of a typical 89: 61 interior, 28 boundary), since
/// the boundary, where the divergence is judged, decides most trials. Before, every 3rd point
/// and every 2nd boundary point (35 of 89); against that, one solve each: `facade` 2.14 →
/// 1.79 s, `tower` 5.75 → 5.0 s, `library` 5.96 → 5.7 s, costs facade glass 834.2 → 805.4,
/// tower 2890.3 → 2889.2, library 2553.4 → 2560.5 (metal −2.4%, −0.3%, −0.3%). Every 4th
/// boundary point cost up to +2.6%, every 8th interior point +2.4% on `tower` metal.
#[derive(Debug, Clone)]
pub struct Coarse {
    pub points: Vec<DVec3>,
    pub normals: Vec<DVec3>,
}

impl Coarse {
    pub fn build(problem: &Problem) -> Vec<Coarse> {
        problem
            .segments
            .iter()
            .map(|s| {
                let keep: Vec<usize> = (0..s.points.len()).filter(|&i| if i < s.interior { i % 5 == 0 } else { (i - s.interior) % 3 == 0 }).collect();
                Coarse { points: keep.iter().map(|&i| s.points[i]).collect(), normals: keep.iter().map(|&i| s.normals[i]).collect() }
            })
            .collect()
    }
    pub fn samples(&self) -> Samples<'_> {
        Samples::new(&self.points, &self.normals)
    }
}

/// The solver's local fits stop once a pass gains under 0.1% of the RMS (as its registrations
/// do): run to convergence, cone and torus fits took 67 passes each on `library` (36–40 for
/// the other types) and the fit stage 2.34 s there (1.62 s on `tower`); with the stop 1.11 s
/// (0.68 s), and the datasets' costs moved by −1.0% to +0.8%.
const FIT_STALL: f64 = 1e-3;

/// Fits every type in `types` to segment `f` (an item of the `fits` map stage,
/// [`super::stages`]).
pub fn segment_fits(problem: &Problem, types: &[MoldType], f: usize) -> SegmentFits {
    let s = samples(problem, f);
    let mut fits = Vec::with_capacity(types.len());
    let mut sigs = Vec::with_capacity(types.len());
    let mut frames = Vec::with_capacity(types.len());
    let mut bad = Vec::with_capacity(types.len());
    // The samples' principal frame, which every type's fit starts from, once per segment.
    let principal = analyze(&s);
    for &t in types {
        let fit = principal.as_ref().and_then(|f| fit_local_in_frame(t, &s, f, FIT_STALL)).filter(|x| x.shape.is_valid() && x.rms.is_finite());
        let (sig, frame) = fit.as_ref().map_or(([f64::INFINITY; 6], None), |x| signature_and_frame(x, &s));
        sigs.push(sig);
        frames.push(frame);
        bad.push(f64::INFINITY);
        fits.push(fit);
    }
    SegmentFits { fits, sigs, frames, bad }
}

/// The best local fit of a segment (lowest RMS), if any.
pub fn best_fit(sf: &SegmentFits) -> Option<&Fit> {
    sf.fits.iter().flatten().min_by(|a, b| a.rms.total_cmp(&b.rms))
}

/// A candidate mold and the segments it covers (with their motions).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Candidate {
    pub shape: Shape,
    pub type_index: usize,
    pub sig: [f64; 6],
    /// (segment, motion, badness ≤ 1)
    pub covers: Vec<(usize, crate::molds::Motion, f64)>,
}

/// Candidate molds of one type from the local fits, deduplicated in signature space: a fit
/// within `merge_radius` of an already kept candidate adds nothing new.
pub fn dedup_candidates(fits: &[SegmentFits], ti: usize, merge_radius: f64) -> Vec<(usize, Shape, [f64; 6])> {
    // Prefer fits that are themselves acceptable, best first.
    let mut order: Vec<usize> = (0..fits.len()).filter(|&f| fits[f].fits[ti].is_some()).collect();
    order.sort_by(|&a, &b| fits[a].bad[ti].total_cmp(&fits[b].bad[ti]).then(a.cmp(&b)));
    let mut kept: Vec<(usize, Shape, [f64; 6])> = Vec::new();
    for f in order {
        let sig = fits[f].sigs[ti];
        if kept.iter().any(|(_, _, k)| signature_distance(k, &sig) < merge_radius) {
            continue;
        }
        kept.push((f, fits[f].fits[ti].as_ref().expect("filtered").shape.clone(), sig));
    }
    kept
}

/// Registers `shape` to the segments whose own fit of the same type is within `radius` in
/// signature space (at most `max_pairs` nearest), each from the better of two starts: the
/// segment's own-fit motion, and the shape's panel frame (`anchor`, in mold coordinates; see
/// [`aligned_start`]) laid onto the segment's own-fit panel frame. Returns every pair that passed the trial
/// registration, with its motion and badness at `tol` (≤ 1: covered): a later solve with
/// other kink limits re-judges the same motions ([`super::warm`]). `pairs`: `Some((k, n))`
/// registers only the pairs k, k + n, … of the neighbour list ([`super::pairs`]).
#[allow(clippy::too_many_arguments)]
pub fn coverage(
    problem: &Problem,
    fits: &[SegmentFits],
    sites: &[SegmentSites],
    tol: &Tolerance,
    ti: usize,
    shape: &Shape,
    sig: &[f64; 6],
    anchor: Option<&LocalFrame>,
    radius: f64,
    max_pairs: usize,
    coarse: &[Coarse],
    index: &SigIndex,
    trial_ok: f64,
    pairs: Option<(usize, usize)>,
) -> Vec<(usize, crate::molds::Motion, f64)> {
    let mut near = index.near(ti, sig, radius, max_pairs);
    if let Some((k, n)) = pairs {
        near = near.into_iter().skip(k).step_by(n.max(1)).collect();
    }
    // The pairs are independent: mapped in parallel (`par`, in pair order), so that a stage of
    // a few candidates (an own-fit fallback round) still uses every thread.
    crate::par::map(&near, |&(_, f)| {
        let mut starts = Vec::with_capacity(2);
        starts.extend(fits[f].fits[ti].as_ref().map(|x| x.motion));
        if let (Some(a), Some(t)) = (anchor, fits[f].frames[ti].as_ref()) {
            starts.push(aligned_start(a, sig, t, &fits[f].sigs[ti]));
        }
        // A trial on the thinned samples first: hopeless pairs stop here (and the trial itself
        // gives up early once its RMS stays above twice the divergence allowance). A trial
        // whose worst sample is off by more than the allowance itself (`share · δ`) is dropped
        // too. The test holds the interior samples to the allowance as well, though their own
        // limit is the (looser) deviation margin: the trial tracks one maximum, and a panel
        // that strays that far inside rarely meets its seams. On `facade` 10 930 of 25 232
        // trials that ended within twice the allowance ended beyond it, and 8 of them would
        // have been covered after all.
        let allowance = tol.share * tol.divergence;
        let trial = register_within_from(shape, &coarse[f].samples(), &starts, 2.0 * allowance)?;
        if trial.max > allowance {
            return None;
        }
        // The trial's own placement, judged on all samples, is kept when it is good enough for
        // the strictest share it will be judged at (badness ≤ `trial_ok` here), or too far off
        // for a refinement to matter (`REFINE_BELOW`); otherwise the registration on all
        // samples refines it (a trial placement kept at a loose share
        // would fail the strict one that the full registration passes).
        let b = badness_above(problem, f, &sites[f], shape, &trial.motion, REFINE_BELOW);
        if b <= trial_ok || b >= REFINE_BELOW {
            return Some((f, trial.motion, b));
        }
        // The refined placement fits the samples best in RMS, not always in the worst sample:
        // keep whichever of the two is better by badness.
        let s = samples(problem, f);
        Some(match register(shape, &s, Some(&trial.motion)) {
            Some(r) => {
                let br = badness_above(problem, f, &sites[f], shape, &r.motion, b);
                if br <= b { (f, r.motion, br) } else { (f, trial.motion, b) }
            }
            None => (f, trial.motion, b),
        })
    })
    .into_iter()
    .flatten()
    .collect()
}

/// A trial placement this far over its limits (badness) is kept as it is, without the
/// registration on all samples: on `facade` 3 371 of 15 373 refinements started at badness
/// 2–3 and 36 of them ended covered (none from above 3), while a quarter of the refinements
/// started at ≥ 2; the costs of the datasets did not move (library glass +0.06%).
const REFINE_BELOW: f64 = 2.0;

/// Per mold type, the segments' own-fit signatures in an R-tree (each under its 8 square
/// symmetries, so that a Euclidean ball query answers [`signature_distance`] balls): the pairs a
/// candidate is registered to come from a ball query instead of a scan over all segments.
#[derive(Clone)]
pub struct SigIndex {
    trees: Vec<RTree<GeomWithData<[f64; 6], usize>>>,
}

impl SigIndex {
    pub fn build(fits: &[SegmentFits], types: usize) -> SigIndex {
        let trees = (0..types)
            .map(|ti| {
                let pts = fits
                    .iter()
                    .enumerate()
                    .filter(|(_, sf)| sf.sigs[ti].iter().all(|v| v.is_finite()))
                    .flat_map(|(f, sf)| Sym::ALL.into_iter().map(move |s| GeomWithData::new(s.apply(&sf.sigs[ti]), f)))
                    .collect();
                RTree::bulk_load(pts)
            })
            .collect();
        SigIndex { trees }
    }

    /// Segments whose type-`ti` signature is within `radius` of `sig` (signature distance),
    /// nearest first (ties by segment), at most `max` of them.
    ///
    /// Walks the tree nearest first and stops once `max` segments are in hand and the walk has
    /// passed the distance of the last of them (ties included): a ball query over all of
    /// `radius` returned every segment of a large, self-similar layout (thousands on 10 000
    /// panels) only to keep `max`, and was half of that solve's time.
    pub fn near(&self, ti: usize, sig: &[f64; 6], radius: f64, max: usize) -> Vec<(f64, usize)> {
        if max == 0 {
            return Vec::new();
        }
        let r2 = radius * radius;
        let mut best: Vec<(f64, usize)> = Vec::new();
        let mut seen = std::collections::HashSet::new();
        // Squared distance of the `max`-th distinct segment met (the walk meets each segment
        // first at its nearest symmetric image).
        let mut last: Option<f64> = None;
        for (g, d2) in self.trees[ti].nearest_neighbor_iter_with_distance_2(*sig) {
            if d2 > r2 || last.is_some_and(|l| d2 > l * (1.0 + 1e-9)) {
                break;
            }
            let d = (0..6).map(|i| (g.geom()[i] - sig[i]).powi(2)).sum::<f64>().sqrt();
            best.push((d, g.data));
            if seen.insert(g.data) && seen.len() == max {
                last = Some(d2);
            }
        }
        // One entry per segment: its nearest symmetric image.
        best.sort_by(|a, b| a.1.cmp(&b.1).then(a.0.total_cmp(&b.0)));
        best.dedup_by_key(|x| x.1);
        best.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        best.truncate(max);
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `near` against a scan of every segment's 8 symmetric images, on a layout with many
    /// repeated signatures (ties at the cut) and a few far ones.
    #[test]
    fn sig_index_near_equals_a_scan() {
        let mut state = 12345u64;
        let mut rnd = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let distinct: Vec<[f64; 6]> = (0..40).map(|_| std::array::from_fn(|_| rnd() - 0.5)).collect();
        let fits: Vec<SegmentFits> = (0..400)
            .map(|k| {
                let sig = if k % 3 == 0 { std::array::from_fn(|_| 4.0 * rnd()) } else { distinct[k % 40] };
                SegmentFits { fits: vec![None], sigs: vec![sig], frames: vec![None], bad: vec![1.0] }
            })
            .collect();
        let index = SigIndex::build(&fits, 1);
        for q in 0..60 {
            let sig = if q % 2 == 0 { distinct[q % 40] } else { std::array::from_fn(|_| rnd() - 0.5) };
            for (radius, max) in [(0.3, 5), (1.0, 37), (2.0, 150), (10.0, 1000), (0.0, 3)] {
                let mut scan: Vec<(f64, usize)> = fits
                    .iter()
                    .enumerate()
                    .filter_map(|(f, sf)| {
                        let d = Sym::ALL
                            .into_iter()
                            .map(|s| {
                                let p = s.apply(&sf.sigs[0]);
                                (0..6).map(|i| (p[i] - sig[i]).powi(2)).sum::<f64>()
                            })
                            .fold(f64::INFINITY, f64::min);
                        (d <= radius * radius).then(|| (d.sqrt(), f))
                    })
                    .collect();
                scan.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                scan.truncate(max);
                assert_eq!(index.near(0, &sig, radius, max), scan, "query {q}, radius {radius}, max {max}");
            }
        }
    }
}
