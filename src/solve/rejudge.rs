//! Judging registrations again at new kink limits: what a solve keeps of each registration's
//! errors so that a warm re-solve after a kink change judges its kept registrations by
//! arithmetic instead of projecting every sample onto the mold again.
//!
//! A registration's badness ([`super::accept::badness_above`]) is the largest ratio of error
//! to allowance over its seam samples and interior points. Only the kink allowances depend on
//! the kink limits: the divergence and deviation allowances depend on the threshold share and
//! the divergence and deviation thresholds. So the first judging of a registration at a share
//! keeps the largest of its divergence and deviation ratios (`rest`) and the angle of its
//! normal at each seam sample that has a kink allowance; judging it at other kink limits then
//! takes the same ratios and the same largest, so it equals the full judging exactly. A
//! registration whose `rest` is over 1 fails at any kink limit and keeps nothing else. Where a
//! segment's sites differ from those its entries were made with in anything but the kink
//! allowances, the entries are made again.

use serde::{Deserialize, Serialize};

use crate::io::error::Error;
use crate::molds::{Motion, Shape};
use crate::problem::Problem;

use super::accept::{interior_ratio, ratio, sample_distance, sample_errors, SegmentSites};
use super::candidates::{Candidate, SegmentFits};
use super::prepared::Prepared;
use super::stages::{Cover, Done, Job, Mapper};
use super::Progress;

/// A registration's errors as kept.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Errors {
    /// Its divergence or deviation ratio is over 1: it fails at any kink limit.
    Dead,
    /// Judged with an early stop at a kink ratio over 1: measured in full when judged again.
    Unknown,
    /// `rest`: its largest divergence and deviation ratio (≤ 1); `angles`: the angle (radians,
    /// as `f32`) at each seam sample with a finite kink allowance, in sample order.
    Alive { rest: f64, angles: Box<[f32]> },
}

/// Ratios this close to 1 from the kept `f32` angles are taken again in full (`f64`), so
/// that every decision is the one the full judging makes (an `f32` angle is within 1e-7 of
/// the exact one, relative).
const NEAR: f64 = 1e-5;

/// What a segment's sites were when its entries were made, apart from the kink allowances:
/// each sample's divergence allowance and whether its kink allowance is finite, and the
/// deviation allowance.
#[derive(Debug, Clone, PartialEq)]
struct SiteKey {
    div: Vec<u64>,
    kinked: Vec<bool>,
    deviation: u64,
}

impl SiteKey {
    fn of(sites: &SegmentSites) -> SiteKey {
        SiteKey {
            div: sites.samples.iter().map(|s| s.div_allow.to_bits()).collect(),
            kinked: sites.samples.iter().map(|s| s.kink_allow.is_finite()).collect(),
            deviation: sites.deviation_allow.to_bits(),
        }
    }
}

/// The kept errors of the registrations of a list of candidates at one threshold share.
#[derive(Debug, Clone)]
struct AtShare {
    share: u64,
    sites: Vec<SiteKey>,
    /// Per candidate (by its index in the list), per cover; None: not judged yet.
    errors: Vec<Option<Vec<Errors>>>,
}

/// The kept errors of a list of registered candidates (see the module doc), per threshold share.
#[derive(Debug, Clone, Default)]
pub struct Rejudge {
    shares: Vec<AtShare>,
}

/// Judges a registration at `sites` as `badness_above(.., 1.0)` does, with the same ratios:
/// its badness where it is ≤ 1 (None over 1), and its [`Errors`]. `full`: every kink ratio is
/// taken (no stop at one over 1), so the errors are never [`Errors::Unknown`].
fn measure(problem: &Problem, f: usize, sites: &SegmentSites, shape: &Shape, motion: &Motion, full: bool) -> (Option<f64>, Errors) {
    let mut rest: f64 = 0.0;
    let mut kink: f64 = 0.0;
    let mut angles = Vec::new();
    for s in &sites.samples {
        let (div, angle) = sample_errors(shape, motion, s);
        rest = rest.max(div);
        if rest > 1.0 {
            return (None, Errors::Dead);
        }
        if let Some(ang) = angle {
            angles.push(ang as f32);
            kink = kink.max(ratio(ang, s.kink_allow));
            if kink > 1.0 && !full {
                return (None, Errors::Unknown);
            }
        }
    }
    let seg = &problem.segments[f];
    for &q in &seg.points[..seg.interior] {
        rest = rest.max(interior_ratio(shape, motion, q, sites));
        if rest > 1.0 {
            return (None, Errors::Dead);
        }
    }
    let b = rest.max(kink);
    ((b <= 1.0).then_some(b), Errors::Alive { rest, angles: angles.into_boxed_slice() })
}

/// A registration judged again at `sites` (whose kink allowances may differ from those it was
/// measured at) from its kept errors: its badness where it is ≤ 1, None over 1, or Err where
/// the kept errors do not decide it (measured again).
fn from_kept(sites: &SegmentSites, e: &Errors) -> Result<Option<f64>, ()> {
    let (rest, angles) = match e {
        Errors::Dead => return Ok(None),
        Errors::Unknown => return Err(()),
        Errors::Alive { rest, angles } => (*rest, angles),
    };
    let mut worst = rest;
    let mut a = angles.iter();
    for s in sites.samples.iter().filter(|s| s.kink_allow.is_finite()) {
        let ang = f64::from(*a.next().expect("one angle per kinked sample"));
        worst = worst.max(ratio(ang, s.kink_allow));
    }
    if (worst - 1.0).abs() <= NEAR {
        Err(())
    } else {
        Ok((worst <= 1.0).then_some(worst))
    }
}

/// Some of a candidate's registrations, to judge at a threshold share for the first time (an
/// item of the `judge` map stage, [`Job::Judge`]): a candidate with many covers is judged in
/// several pieces, so that the map stage's chunks even out.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct JudgeItem {
    pub shape: Shape,
    pub covers: Vec<Cover>,
}

/// A piece judged: the covers it keeps (with their badness there) and every cover's errors.
pub type Judged = (Vec<Cover>, Vec<Errors>);

/// Covers per [`JudgeItem`].
const PIECE: usize = 32;

/// Judges `item` at `prep`'s thresholds with nothing kept, as [`judge_one`] does.
pub fn judge_piece(problem: &Problem, prep: &Prepared, item: &JudgeItem) -> Judged {
    judge_covers(problem, prep, &item.shape, &item.covers)
}

/// `covers` of a mold of `shape` judged at `prep`'s thresholds with nothing kept.
fn judge_covers(problem: &Problem, prep: &Prepared, shape: &Shape, covers: &[Cover]) -> Judged {
    let mut kept = Vec::new();
    let mut errors = Vec::with_capacity(covers.len());
    for (f, m, _) in covers {
        let (b, e) = measure(problem, *f, &prep.sites[*f], shape, m, false);
        errors.push(e);
        if let Some(b) = b {
            kept.push((*f, *m, b));
        }
    }
    (kept, errors)
}

/// Candidate `c` with only the pairs it covers at `prep`'s thresholds (None if none), and
/// what to keep of it: its errors (`kept`: those of an earlier judging at these sites, of which
/// only the covers measured again change, as (cover, errors)).
fn judge_one(problem: &Problem, prep: &Prepared, c: &Candidate, kept: Option<&[Errors]>) -> (Option<Candidate>, Keep) {
    let judged = |covers: Vec<Cover>| with_covers(c, covers);
    let Some(kept) = kept else {
        let (covers, errors) = judge_covers(problem, prep, &c.shape, &c.covers);
        return (judged(covers), Keep::All(errors));
    };
    let mut patch = Vec::new();
    let mut covers = Vec::new();
    for (j, (f, m, _)) in c.covers.iter().enumerate() {
        let sites = &prep.sites[*f];
        let b = match from_kept(sites, &kept[j]) {
            Ok(b) => b,
            Err(()) => {
                let (b, e) = measure(problem, *f, sites, &c.shape, m, true);
                patch.push((j, e));
                b
            }
        };
        if let Some(b) = b {
            covers.push((*f, *m, b));
        }
    }
    (judged(covers), Keep::Patch(patch))
}

/// Candidate `c` with only `covers` (those it keeps at a share), None without any.
fn with_covers(c: &Candidate, covers: Vec<Cover>) -> Option<Candidate> {
    (!covers.is_empty()).then(|| Candidate { covers, shape: c.shape.clone(), ..*c })
}

/// What a judging leaves of a candidate's errors: all of them, or the covers measured again.
enum Keep {
    All(Vec<Errors>),
    Patch(Vec<(usize, Errors)>),
}

impl Rejudge {
    /// The kept errors at `prep`'s share, for a list of `len` candidates (made afresh where the
    /// sites changed apart from the kink allowances).
    fn entry(&mut self, prep: &Prepared, len: usize) -> &mut AtShare {
        let share = prep.tol.share.to_bits();
        let at = match self.shares.iter().position(|s| s.share == share) {
            Some(i) => i,
            None => {
                self.shares.push(AtShare { share, sites: prep.sites.iter().map(SiteKey::of).collect(), errors: Vec::new() });
                self.shares.len() - 1
            }
        };
        // Sites that changed apart from the kink allowances (another problem): nothing kept holds.
        if self.shares[at].sites.len() != prep.sites.len() || self.shares[at].sites.iter().zip(&prep.sites).any(|(k, s)| *k != SiteKey::of(s)) {
            self.shares[at] = AtShare { share, sites: prep.sites.iter().map(SiteKey::of).collect(), errors: Vec::new() };
        }
        let entry = &mut self.shares[at];
        if entry.errors.len() < len {
            entry.errors.resize(len, None);
        }
        entry
    }

    /// Judges `cands[from..]` at `prep`'s thresholds: each candidate with only the pairs it
    /// covers there (None where none), in order. Keeps what it measured for the next time.
    pub fn judge(&mut self, problem: &Problem, prep: &Prepared, cands: &[Candidate], from: usize) -> Vec<Option<Candidate>> {
        judge_at(self.entry(prep, cands.len()), problem, prep, cands, from)
    }

    /// [`Rejudge::judge`] with the candidates judged for the first time at this share on
    /// `mapper`, in pieces of at most [`PIECE`] covers ([`Job::Judge`]); the same judging, and
    /// the same errors kept. Candidates with kept errors (a warm re-solve) are judged here from
    /// them, by arithmetic.
    #[allow(clippy::too_many_arguments)]
    pub async fn judge_on(&mut self, problem: &Problem, prep: &Prepared, cands: &[Candidate], from: usize, mapper: &dyn Mapper, progress: &mut dyn Progress, span: (f64, f64)) -> Result<Vec<Option<Candidate>>, Error> {
        let entry = self.entry(prep, cands.len());
        if entry.errors[from..].iter().any(Option::is_some) {
            return Ok(judge_at(entry, problem, prep, cands, from));
        }
        let mut items = Vec::new();
        let mut pieces = Vec::with_capacity(cands.len() - from);
        for c in &cands[from..] {
            let before = items.len();
            items.extend(c.covers.chunks(PIECE).map(|part| JudgeItem { shape: c.shape.clone(), covers: part.to_vec() }));
            pieces.push(items.len() - before);
        }
        let job = Job::Judge { share: prep.tol.share, items };
        let Done::Judge(judged) = mapper.map(problem, Some(prep), job, progress, span).await? else { unreachable!("a judge job returns judged pieces") };
        let mut judged = judged.into_iter();
        let mut out = Vec::with_capacity(pieces.len());
        for ((i, c), n) in (from..).zip(&cands[from..]).zip(pieces) {
            let (mut covers, mut errors) = (Vec::new(), Vec::with_capacity(c.covers.len()));
            for (kept, e) in judged.by_ref().take(n) {
                covers.extend(kept);
                errors.extend(e);
            }
            entry.errors[i] = Some(errors);
            out.push(with_covers(c, covers));
        }
        Ok(out)
    }
}

/// [`Rejudge::judge`] with the kept errors `entry` of `prep`'s share.
fn judge_at(entry: &mut AtShare, problem: &Problem, prep: &Prepared, cands: &[Candidate], from: usize) -> Vec<Option<Candidate>> {
    let errors = &entry.errors;
    let judged = crate::par::map_range(from..cands.len(), |i| judge_one(problem, prep, &cands[i], errors[i].as_deref()));
    let mut out = Vec::with_capacity(judged.len());
    for (i, (c, keep)) in (from..).zip(judged) {
        match (keep, &mut entry.errors[i]) {
            (Keep::Patch(p), Some(kept)) => p.into_iter().for_each(|(j, e)| kept[j] = e),
            (Keep::All(all), slot) => *slot = Some(all),
            (Keep::Patch(_), None) => unreachable!("a patch only of kept errors"),
        }
        out.push(c);
    }
    out
}

/// Every own fit's errors, for rating the fits again at other kink limits or another threshold
/// share ([`Prepared::with_share`]): per sample its divergence (model units) and, where it has
/// a kink allowance, its angle, and the largest interior ratio. Rating from them replays
/// `accept::badness` (every ratio taken as it takes it, in the same order, the same stop past
/// 10⁶), so it equals rating the fits in full, to the bit.
#[derive(Debug, Clone)]
pub struct FitErrors {
    /// What the errors were measured against, apart from the allowances that the replay
    /// divides by (see [`SiteShape`]).
    sites: Vec<SiteShape>,
    /// Per segment, per type (None without a fit).
    per: Vec<Vec<Option<Replay>>>,
}

/// What a segment's sites were when its fits' errors were measured, apart from the divergence
/// and kink allowances (a replay divides by those): the samples' points and reference normals,
/// which samples have a kink allowance, and the deviation allowance the interior ratio divides
/// by.
#[derive(Debug, Clone, PartialEq)]
struct SiteShape {
    points: Vec<[u64; 6]>,
    kinked: Vec<bool>,
    deviation: u64,
}

impl SiteShape {
    fn of(sites: &SegmentSites) -> SiteShape {
        SiteShape {
            points: sites.samples.iter().map(|s| [s.point.x, s.point.y, s.point.z, s.normal.x, s.normal.y, s.normal.z].map(f64::to_bits)).collect(),
            kinked: sites.samples.iter().map(|s| s.kink_allow.is_finite()).collect(),
            deviation: sites.deviation_allow.to_bits(),
        }
    }
}

#[derive(Debug, Clone)]
struct Replay {
    /// Per sample, the distance from its point to the placed panel (`sample_errors` divides it
    /// by the sample's divergence allowance).
    dist: Box<[f64]>,
    angles: Box<[f64]>,
    interior: f64,
}

/// Where `accept::badness` stops (it compares the ratios with `cap.min(1e6)`, cap infinite).
const BADNESS_STOP: f64 = 1e6;

fn replay_measure(problem: &Problem, f: usize, sites: &SegmentSites, shape: &Shape, motion: &Motion) -> Replay {
    let mut dist = Vec::with_capacity(sites.samples.len());
    let mut angles = Vec::new();
    for s in &sites.samples {
        let (d, angle) = sample_distance(shape, motion, s);
        dist.push(d);
        angles.extend(angle);
    }
    let seg = &problem.segments[f];
    let interior = seg.points[..seg.interior].iter().fold(0.0f64, |w, &q| w.max(interior_ratio(shape, motion, q, sites)));
    Replay { dist: dist.into_boxed_slice(), angles: angles.into_boxed_slice(), interior }
}

fn replay(sites: &SegmentSites, r: &Replay) -> f64 {
    let mut worst: f64 = 0.0;
    let mut a = r.angles.iter();
    for (s, d) in sites.samples.iter().zip(r.dist.iter()) {
        worst = worst.max(ratio(*d, s.div_allow));
        if s.kink_allow.is_finite() {
            let ang = *a.next().expect("one angle per kinked sample");
            worst = worst.max(ratio(ang, s.kink_allow));
        }
        if worst > BADNESS_STOP {
            return worst;
        }
    }
    worst.max(r.interior)
}

impl FitErrors {
    /// Rates every fit at `sites` (`fits[f].bad`: `accept::badness`) and keeps
    /// the errors (segments in parallel, `par`).
    pub fn rate(problem: &Problem, fits: &mut [SegmentFits], sites: &[SegmentSites]) -> FitErrors {
        let view: &[SegmentFits] = fits;
        let per: Vec<Vec<Option<Replay>>> = crate::par::map_range(0..view.len(), |f| {
            view[f].fits.iter().map(|x| x.as_ref().map(|x| replay_measure(problem, f, &sites[f], &x.shape, &x.motion))).collect()
        });
        let kept = FitErrors { sites: sites.iter().map(SiteShape::of).collect(), per };
        kept.write(fits, sites);
        kept
    }

    /// The same fits rated at `sites` of another threshold share or kink limit: None where the
    /// sites differ in more than their divergence and kink allowances (rate them in full then).
    pub fn rerate(&self, fits: &mut [SegmentFits], sites: &[SegmentSites]) -> Option<()> {
        let same = self.sites.len() == sites.len() && self.sites.iter().zip(sites).all(|(k, s)| *k == SiteShape::of(s));
        same.then(|| self.write(fits, sites))
    }

    fn write(&self, fits: &mut [SegmentFits], sites: &[SegmentSites]) {
        for (f, (sf, per)) in fits.iter_mut().zip(&self.per).enumerate() {
            for (ti, r) in per.iter().enumerate() {
                if let Some(r) = r {
                    sf.bad[ti] = replay(&sites[f], r);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::project::Project;
    use crate::solve::accept::{badness, badness_above};
    use crate::solve::candidates::segment_fits;
    use crate::solve::prepared::enabled_types;
    use glam::DVec3;

    /// Kept errors judge every registration as the full judging does, over a run of kink
    /// limits tighter and looser than the first (with adaptive limits): the same pairs kept, the
    /// same badness up to the `f32` angles; the kept fit errors rate the fits as `badness` does,
    /// at other kink limits and other threshold shares.
    #[test]
    fn rejudging_equals_judging_in_full() {
        // A doubly curved grid: its panels' kink errors decide at some limits and not at others.
        let plain = crate::datasets::grid::project(100);
        let n = plain.layout.vertices.len();
        let ramp = Project { importance_values: Some((0..n).map(|i| 0.2 + 0.8 * (i as f64 / n as f64)).collect()), ..plain.clone() };
        for (project, varies) in [(plain, true), (ramp, false)] {
            let mut problem = Problem::from_project(&project).unwrap();
            let types = enabled_types(&problem);
            let fits: Vec<_> = (0..problem.segments.len()).map(|f| segment_fits(&problem, &types, f)).collect();
            let first = Prepared::assemble(&problem, types.clone(), fits.clone(), 0.49);
            // Each segment's own fits as molds, placed by their own motions tilted by small angles
            // about the segment's centre (a stand-in for the depot's registrations: the tilt's
            // kink error decides at some limits and not at others; the larger tilts also break
            // the divergence allowance).
            let cands: Vec<Candidate> = (0..problem.segments.len()).flat_map(|f| {
                let (fits, problem) = (&fits, &problem);
                (0..types.len()).filter_map(move |ti| {
                    let own = fits[f].fits[ti].as_ref()?;
                    let c = problem.segments[f].fan.centre;
                    let covers = [0.0f64, 0.02, 0.05, 0.1, 0.2, 0.4].iter().enumerate().map(|(k, deg)| {
                        let axis = if k % 2 == 0 { DVec3::X } else { DVec3::new(0.6, 0.8, 0.0) };
                        let tilt = Motion::from_axis_angle(axis, deg.to_radians(), c - crate::math::mat3_from_axis_angle(axis, deg.to_radians()) * c);
                        (f, tilt.compose(&own.motion), 0.0)
                    }).collect();
                    Some(Candidate { shape: own.shape.clone(), type_index: ti, sig: fits[f].sigs[ti], covers })
                })
            }).collect();
            let mut rejudge = Rejudge::default();
            let mut per_kink = Vec::new();
            for kink in [1.0, 0.2, 2.5, 0.05, 0.6, 4.0, 1.0] {
                problem.set_kink_deg(kink).unwrap();
                let prep = first.with_share(&problem, 0.49);
                // The fits rated from their kept errors, as `badness` rates them, to the bit.
                for (f, sf) in prep.fits.iter().enumerate() {
                    for (ti, fit) in sf.fits.iter().enumerate() {
                        if let Some(fit) = fit {
                            let want = badness(&problem, f, &prep.sites[f], &fit.shape, &fit.motion, &prep.tol);
                            assert_eq!(sf.bad[ti].to_bits(), want.to_bits(), "kink {kink}, segment {f}, type {ti}: rated {} against {want}", sf.bad[ti]);
                        }
                    }
                }
                let got = rejudge.judge(&problem, &prep, &cands, 0);
                let mut kept = 0;
                for (c, g) in cands.iter().zip(&got) {
                    let want: Vec<(usize, f64)> = c.covers.iter().filter_map(|(f, m, _)| {
                        let b = badness_above(&problem, *f, &prep.sites[*f], &c.shape, m, 1.0);
                        (b <= 1.0).then_some((*f, b))
                    }).collect();
                    let have: Vec<(usize, f64)> = g.iter().flat_map(|g| g.covers.iter().map(|(f, _, b)| (*f, *b))).collect();
                    assert_eq!(want.iter().map(|w| w.0).collect::<Vec<_>>(), have.iter().map(|h| h.0).collect::<Vec<_>>(), "kink {kink}: the pairs kept");
                    for (w, h) in want.iter().zip(&have) {
                        assert!((w.1 - h.1).abs() <= 1e-6, "kink {kink}, segment {}: badness {} against {}", w.0, h.1, w.1);
                    }
                    kept += have.len();
                }
                per_kink.push(kept);
            }
            // The fits rated at other threshold shares from the same kept errors, to the bit.
            for (kink, share) in [(1.0, 0.8), (0.3, 0.3), (2.0, 0.65)] {
                problem.set_kink_deg(kink).unwrap();
                let prep = first.with_share(&problem, share);
                for (f, sf) in prep.fits.iter().enumerate() {
                    for (ti, fit) in sf.fits.iter().enumerate() {
                        if let Some(fit) = fit {
                            let want = badness(&problem, f, &prep.sites[f], &fit.shape, &fit.motion, &prep.tol);
                            assert_eq!(sf.bad[ti].to_bits(), want.to_bits(), "kink {kink}, share {share}, segment {f}, type {ti}: rated {} against {want}", sf.bad[ti]);
                        }
                    }
                }
            }
            // With importance the limits come from its range, not from the threshold.
            assert!(per_kink[0] > 0 && (per_kink.iter().min() < per_kink.iter().max()) == varies, "pairs kept per kink limit: {per_kink:?}");
        }
    }

    /// The first judging as a map stage, in pieces of candidates (`judge_on`), gives what
    /// judging here gives, and keeps the same errors: judged again at other kink limits from
    /// them, both give the same again.
    #[test]
    fn judging_on_a_mapper_equals_judging_here() {
        let mut problem = Problem::from_project(&crate::datasets::grid::project(100)).unwrap();
        let types = enabled_types(&problem);
        let fits: Vec<_> = (0..problem.segments.len()).map(|f| segment_fits(&problem, &types, f)).collect();
        let prep = Prepared::assemble(&problem, types.clone(), fits.clone(), 0.49);
        // Per type, one candidate of the first segment's own fit over every segment's own
        // placement (more covers than a piece holds; most fail), and each segment's own fit.
        let mut cands = Vec::new();
        for ti in 0..types.len() {
            let Some(first) = fits.iter().find_map(|f| f.fits[ti].as_ref()) else { continue };
            let covers: Vec<Cover> = fits.iter().enumerate().filter_map(|(f, sf)| Some((f, sf.fits[ti].as_ref()?.motion, 0.0))).collect();
            assert!(covers.len() > PIECE);
            cands.push(Candidate { shape: first.shape.clone(), type_index: ti, sig: [0.0; 6], covers });
            cands.extend(fits.iter().enumerate().filter_map(|(f, sf)| {
                let own = sf.fits[ti].as_ref()?;
                Some(Candidate { shape: own.shape.clone(), type_index: ti, sig: sf.sigs[ti], covers: vec![(f, own.motion, 0.0)] })
            }));
        }
        let key = |v: &[Option<Candidate>]| -> Vec<Option<Vec<(usize, u64)>>> {
            v.iter().map(|c| c.as_ref().map(|c| c.covers.iter().map(|(f, _, b)| (*f, b.to_bits())).collect())).collect()
        };
        let (mut here, mut mapped) = (Rejudge::default(), Rejudge::default());
        // Judged in two calls (the second from where the first ended, as after a refit round).
        let split = cands.len() / 2;
        let mut covering = 0;
        for (from, to) in [(0, split), (split, cands.len())] {
            let want = here.judge(&problem, &prep, &cands[..to], from);
            let got = crate::par::block_on(mapped.judge_on(&problem, &prep, &cands[..to], from, &crate::solve::stages::Local, &mut crate::solve::NoProgress, (0.0, 1.0))).unwrap();
            assert_eq!(key(&got), key(&want), "judged from candidate {from}");
            covering += want.iter().flatten().count();
        }
        assert!(covering > 0, "some candidates cover segments");
        for kink in [0.3, 2.0] {
            problem.set_kink_deg(kink).unwrap();
            let at = prep.with_share(&problem, 0.49);
            assert_eq!(key(&mapped.judge(&problem, &at, &cands, 0)), key(&here.judge(&problem, &at, &cands, 0)), "kink {kink}");
        }
    }
}
