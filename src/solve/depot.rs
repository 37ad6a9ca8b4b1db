//! The mold depot search: candidates from local fits, coverage by registration, the discrete
//! cover, and rounds of shared refits that add merged candidates (a mold refitted over the
//! group it serves fits more segments; a family's molds refitted as one over all their panels,
//! so an exact single-mold surface gets its one mold), then the final paneling.

use crate::io::error::Error;
use crate::molds::{refit_shared, refit_shared_fine, register, signature_and_frame, Fit, MoldType, Motion, Samples, Shape};
use crate::problem::Problem;
use crate::solution::{Mold, Panel, Paneling};

use std::collections::BTreeMap;

use crate::clock::Stopwatch;

use super::candidates::{coverage, dedup_candidates, samples, Candidate};
use super::discrete::{self, Assignment, Instance};
use super::rejudge::Rejudge;
use super::stages::{Cover, CoverItem, Done, Job, Mapper, RefitItem};
use super::Progress;

pub use super::prepared::{enabled_types, prepare, Prepared};

/// Tunables of the depot search.
#[derive(Debug, Clone, Copy)]
pub struct DepotSettings {
    /// Share of each threshold a panel may use against F (≤ 0.5 guarantees the seams).
    pub share: f64,
    /// Signature radius for registration pairs, in divergence thresholds.
    pub pair_radius: f64,
    /// Candidates closer than this (in divergence thresholds) are merged.
    pub merge_radius: f64,
    /// Most registrations per candidate.
    pub max_pairs: usize,
    /// Refit rounds after the first cover.
    pub refit_rounds: usize,
    /// Threshold shares of the discrete rounds (the first, `share`, is strict).
    pub schedule: &'static [f64],
    /// Threshold share at which candidates are generated and registered (then re-judged at
    /// each round's share): wider than the strict share, because a segment whose own fit only
    /// meets the looser share still makes a candidate that covers others at the strict one
    /// (`library`, glass: 3071 against 4096 with candidates at the strict share).
    pub candidate_share: f64,
    /// Keep a trial registration's placement only when it is good enough for the strict
    /// share (true), or already when it passes the candidate share (false; cheaper, and the
    /// refined placement is registered otherwise). Either can leave the strict round with
    /// repairs to make (see `solve::schedule`); the solver tries the other where it does.
    pub strict_trials: bool,
    /// Refit rounds of a warm re-solve (the cold solve's refits are kept as candidates).
    pub warm_refit_rounds: usize,
    /// The relaxed rounds of `schedule` run only on layouts of at most this many segments:
    /// each costs as much as the strict round, and they won only on small layouts (the Fig. 7
    /// strip: 3 molds at a 1.10° max kink at a 1.25° threshold, without them 1.54° at 2°), never on the built-in datasets.
    pub relaxed_max_segments: usize,
}

impl Default for DepotSettings {
    fn default() -> Self {
        DepotSettings { share: 0.49, pair_radius: 2.0, merge_radius: 0.3, max_pairs: 150, refit_rounds: 2, schedule: &[0.49, 0.8], candidate_share: 0.8, strict_trials: false, warm_refit_rounds: 1, relaxed_max_segments: 200 }
    }
}

/// Runs the depot search for each prepared threshold share (candidates are generated and
/// registered once, at `settings.candidate_share`, and re-judged for each round; `preps[0]`
/// is the strict one) and returns one paneling
/// per share (before the continuous and guarantee steps). Adds the seconds spent registering
/// candidates (`register`), in the discrete cover (`discrete`) and in shared refits with their
/// registrations (`refit`) to `seconds`.
///
/// `registered` carries the candidates with all their registrations between solves: empty,
/// it is filled (a cold solve); filled, registration is skipped and only
/// `settings.warm_refit_rounds` refit rounds run (a warm re-solve after a kink change). The
/// refits found here are added to it either way.
#[allow(clippy::too_many_arguments)]
pub async fn search(
    problem: &Problem,
    preps: &[&Prepared],
    settings: &DepotSettings,
    progress: &mut dyn Progress,
    seconds: &mut BTreeMap<String, f64>,
    registered: &mut Vec<Candidate>,
    rejudge: &mut Rejudge,
    mapper: &dyn Mapper,
) -> Result<Vec<Paneling>, Error> {
    let mut add = |k: &str, t: Stopwatch| *seconds.entry(k.to_string()).or_insert(0.0) += t.seconds();
    let warm = !registered.is_empty();
    if !warm {
        let t = Stopwatch::start();
        // The fits judged at the candidate share: one of the rounds', or made here (a warm
        // re-solve does not need them).
        let owned;
        let wide = match preps.iter().find(|p| p.tol.share == settings.candidate_share) {
            Some(w) => *w,
            None => {
                let Some(strict) = preps.first() else { return Ok(Vec::new()) };
                owned = strict.with_share(problem, settings.candidate_share.max(settings.share));
                &owned
            }
        };
        *registered = candidates(problem, wide, settings, progress, mapper).await?;
        add("register", t);
    }
    let rounds = if warm { settings.warm_refit_rounds } else { settings.refit_rounds };
    let mut out = Vec::with_capacity(preps.len());
    for prep in preps {
        let t = Stopwatch::start();
        let mut cands: Vec<Candidate> = rejudge.judge_on(problem, prep, registered, 0, mapper, progress, (0.55, 0.6)).await?.into_iter().flatten().collect();
        let own = own_fallbacks(prep, &cands);
        cands.extend(own);
        add("judge", t);
        progress.report("discrete", 0.6);
        let t = Stopwatch::start();
        let mut assignment = cover(problem, prep, &cands);
        add("discrete", t);
        for round in 0..rounds {
            if progress.cancelled() {
                return Err(Error::Cancelled);
            }
            let span = (0.6 + 0.1 * round as f64 / rounds as f64, 0.6 + 0.1 * (round + 1) as f64 / rounds as f64);
            progress.report("refit", span.0);
            let t = Stopwatch::start();
            let refits = refit_round(problem, prep, settings, &cands, &assignment, progress, span, mapper).await?;
            add("refit", t);
            if refits.is_empty() {
                break;
            }
            let from = registered.len();
            registered.extend(refits);
            let t = Stopwatch::start();
            cands.extend(rejudge.judge_on(problem, prep, registered, from, mapper, progress, (span.1, span.1)).await?.into_iter().flatten());
            add("judge", t);
            let t = Stopwatch::start();
            assignment = cover(problem, prep, &cands);
            add("discrete", t);
        }
        out.push(to_paneling(problem, prep, &cands, &assignment));
    }
    Ok(out)
}

/// For every segment whose own fit of a type is acceptable at `prep`'s share but that no
/// candidate of that type covers there, that own fit as a candidate covering the segment
/// alone. Candidates are registered at the wide candidate share; re-judged at a round's
/// stricter one, a candidate that took a segment's own fit's place (merged into it in signature
/// space, see [`candidates`]) can lose that segment, which then had only custom left: on
/// `facade` with cylinders only, 257 custom panels (3007.6) where the local-fit baseline had
/// 179 (2455.2). With these, every choice of the local-fit baseline stays open to the
/// discrete step.
fn own_fallbacks(prep: &Prepared, cands: &[Candidate]) -> Vec<Candidate> {
    let nt = prep.types.len();
    let mut covered = vec![vec![false; nt]; prep.fits.len()];
    for c in cands {
        for (f, _, b) in &c.covers {
            covered[*f][c.type_index] |= *b <= 1.0;
        }
    }
    let mut out = Vec::new();
    for (f, sf) in prep.fits.iter().enumerate() {
        for (ti, t) in prep.types.iter().enumerate() {
            if *t == MoldType::Plane || covered[f][ti] || sf.bad[ti] > 1.0 {
                continue;
            }
            if let Some(fit) = &sf.fits[ti] {
                out.push(Candidate { shape: fit.shape.clone(), type_index: ti, sig: sf.sigs[ti], covers: vec![(f, fit.motion, sf.bad[ti])] });
            }
        }
    }
    out
}

/// Candidate molds with the pairs registered at `prep`'s share (judged there; see
/// [`coverage`]).
async fn candidates(problem: &Problem, prep: &Prepared, settings: &DepotSettings, progress: &mut dyn Progress, mapper: &dyn Mapper) -> Result<Vec<Candidate>, Error> {
    let delta = problem.divergence_tol();
    let nt = prep.types.len();
    let curved = |ti: usize| prep.types[ti] != MoldType::Plane;
    let trial_ok = if settings.strict_trials { settings.share / prep.tol.share } else { 1.0 };
    let job = |items: Vec<CoverItem>| Job::Coverage { share: prep.tol.share, radius: settings.pair_radius * delta, max_pairs: settings.max_pairs, trial_ok, items };
    // The kept candidates of every curved type, registered in one map stage.
    let kept: Vec<Vec<(usize, Shape, [f64; 6])>> = (0..nt).map(|ti| if curved(ti) { dedup_candidates(&prep.fits, ti, settings.merge_radius * delta) } else { Vec::new() }).collect();
    let items = kept.iter().enumerate().flat_map(|(ti, k)| k.iter().map(move |(f, shape, sig)| CoverItem { type_index: ti, shape: shape.clone(), sig: *sig, anchor: prep.anchor(ti, *f), pairs: None })).collect();
    let Done::Coverage(covers) = mapper.map(problem, Some(prep), job(items), progress, (0.4, 0.65)).await? else { unreachable!("a coverage job returns coverages") };
    let mut covers = covers.into_iter();
    let kept_covers: Vec<Vec<Vec<Cover>>> = kept.iter().map(|k| covers.by_ref().take(k.len()).collect()).collect();
    // A segment whose own fit is acceptable but that no kept candidate covers (it was merged
    // into a neighbour in signature space that does not fit it) gets its own, in segment
    // order, where the own fits taken before did not cover it (see `fallbacks`).
    let covered: Vec<Vec<bool>> = (0..nt).map(|ti| {
        let mut c = vec![false; prep.fits.len()];
        for (f, _, b) in kept_covers[ti].iter().flatten() {
            c[*f] |= *b <= 1.0;
        }
        c
    }).collect();
    let mut own = super::fallbacks::register(problem, prep, &covered, &curved, trial_ok, settings, progress, mapper).await?;
    let mut cands: Vec<Candidate> = Vec::new();
    for (ti, (kept, kept_covers)) in kept.into_iter().zip(kept_covers).enumerate() {
        if !curved(ti) {
            // One flat bed: it covers every segment whose own plane fit is acceptable.
            let covers = (0..prep.fits.len())
                .filter_map(|f| prep.fits[f].fits[ti].as_ref().map(|fit| (f, fit.motion, prep.fits[f].bad[ti])))
                .collect();
            cands.push(Candidate { shape: Shape::new(MoldType::Plane, &[]), type_index: ti, sig: [0.0; 6], covers });
            continue;
        }
        for ((_, shape, sig), covers) in kept.into_iter().zip(kept_covers) {
            if covers.iter().any(|(_, _, b)| *b <= 1.0) {
                cands.push(Candidate { shape, type_index: ti, sig, covers });
            }
        }
        cands.append(&mut own[ti]);
    }
    Ok(cands)
}

fn cover(problem: &Problem, prep: &Prepared, cands: &[Candidate]) -> Assignment {
    let name = |c: &Candidate| prep.types[c.type_index].name();
    let mold_cost: Vec<f64> = cands.iter().map(|c| problem.costs.mold(name(c))).collect();
    let panel_cost: Vec<f64> = cands.iter().map(|c| problem.costs.panel(name(c))).collect();
    let covers: Vec<Vec<(usize, Motion)>> = cands.iter().map(|c| c.covers.iter().map(|(s, m, _)| (*s, *m)).collect()).collect();
    let custom = problem.costs.own_mold("custom");
    let fallback = vec![custom; problem.layout.faces.len()];
    discrete::solve(&Instance { mold_cost: &mold_cost, panel_cost: &panel_cost, covers: &covers, fallback: &fallback })
}

/// Refits each open non-plane mold over its panels; the refitted shape becomes a new candidate
/// (registered to its neighbourhood). Returns the new candidates with all their registrations
/// (judged at `prep`; each covers at least two segments there).
#[allow(clippy::too_many_arguments)]
async fn refit_round(problem: &Problem, prep: &Prepared, settings: &DepotSettings, cands: &[Candidate], a: &Assignment, progress: &mut dyn Progress, span: (f64, f64), mapper: &dyn Mapper) -> Result<Vec<Candidate>, Error> {
    let delta = problem.divergence_tol();
    let mut groups: Vec<Vec<(usize, Motion)>> = vec![Vec::new(); cands.len()];
    for (s, c) in a.choice.iter().enumerate() {
        if let Some(o) = c {
            groups[o.candidate].push((s, o.motion));
        }
    }
    // Refit each group over itself, and each pair of nearby groups of one type over their union
    // (a merge: two molds replaced by one if the union still fits).
    let open: Vec<usize> = (0..cands.len()).filter(|&c| groups[c].len() >= 1 && cands[c].shape.kind != MoldType::Plane).collect();
    let mut trials: Vec<Vec<usize>> = open.iter().filter(|&&c| groups[c].len() >= 2).map(|&c| vec![c]).collect();
    for (i, &a) in open.iter().enumerate() {
        let mut partners: Vec<(f64, usize)> = open[i + 1..]
            .iter()
            .filter(|&&b| cands[b].type_index == cands[a].type_index)
            .map(|&b| (crate::molds::signature_distance(&cands[a].sig, &cands[b].sig), b))
            .filter(|(d, _)| *d <= settings.pair_radius * delta)
            .collect();
        partners.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        for (_, b) in partners.into_iter().take(3) {
            trials.push(vec![a, b]);
        }
    }
    // (start candidate, its group, refit to convergence)
    let mut jobs: Vec<(usize, Vec<(usize, Motion)>, bool)> =
        trials.iter().map(|t| (t[0], t.iter().flat_map(|&c| groups[c].iter().copied()).collect(), false)).collect();
    if problem.layout.faces.len() <= FAMILY_MAX_SEGMENTS {
        jobs.extend(family_unions(problem, prep, cands, &groups, &open));
    }
    // The trials (a map stage), kept in trial order.
    let items: Vec<RefitItem> = jobs.into_iter().map(|(c, group, fine)| RefitItem { shape: cands[c].shape.clone(), type_index: cands[c].type_index, group, fine }).collect();
    let job = Job::Refit { share: prep.tol.share, radius: settings.pair_radius * delta, max_pairs: settings.max_pairs / 4, items };
    let Done::Refit(added) = mapper.map(problem, Some(prep), job, progress, span).await? else { unreachable!("a refit job returns refits") };
    Ok(added.into_iter().flatten().collect())
}

/// One shared-refit trial (an item of the `refit` map stage): the mold refitted over the
/// group; the refitted shape registered to its neighbourhood (`max_pairs` within signature
/// `radius`) and to the group itself. None where the refit fails, changes nothing, or covers
/// fewer than two segments.
pub(super) fn refit_trial(problem: &Problem, prep: &Prepared, radius: f64, max_pairs: usize, item: &RefitItem) -> Option<Candidate> {
    let group = &item.group;
    let segs: Vec<Samples> = group.iter().map(|(s, _)| samples(problem, *s)).collect();
    let motions: Vec<Motion> = group.iter().map(|(_, m)| *m).collect();
    let refit = if item.fine { refit_shared_fine(&item.shape, &segs, &motions) } else { refit_shared(&item.shape, &segs, &motions) };
    let (shape, new_motions, _, _) = refit?;
    if !shape.is_valid() || shape == item.shape {
        return None;
    }
    let ti = item.type_index;
    let (s0, m0) = (group[0].0, new_motions[0]);
    let (sig, frame) = signature_and_frame(&Fit { shape: shape.clone(), motion: m0, rms: 0.0, max: 0.0 }, &samples(problem, s0));
    let anchor = frame.map(|f| f.moved(&m0.inverse()));
    // A refit serves its group and its neighbourhood: a short registration list suffices.
    let mut covers = coverage(problem, &prep.fits, &prep.sites, &prep.tol, ti, &shape, &sig, anchor.as_ref(), radius, max_pairs, &prep.coarse, &prep.index, 1.0, None);
    // The group itself, with the refit's motions, where the wider search missed a member
    // (or found a worse placement).
    for (k, (s, _)) in group.iter().enumerate() {
        let b = super::accept::badness_above(problem, *s, &prep.sites[*s], &shape, &new_motions[k], 1.0);
        match covers.iter_mut().find(|(f, _, _)| f == s) {
            Some(c) if c.2 > 1.0 && b <= 1.0 => *c = (*s, new_motions[k], b),
            Some(_) => {}
            None => covers.push((*s, new_motions[k], b)),
        }
    }
    (covers.iter().filter(|(_, _, b)| *b <= 1.0).count() >= 2).then_some(Candidate { shape, type_index: ti, sig, covers })
}

/// Unions of at most this many panels are refitted as one family mold ([`family_unions`]).
const FAMILY_MAX_PANELS: usize = 120;

/// Family unions are tried on layouts of at most this many segments: an exact single-mold
/// surface of a few dozen panels needs them, while on the built-in datasets (400–1261
/// segments) the extra candidates moved the greedy cover to a different optimum, better or
/// worse (`library`: glass 2562.4 → 2554.2, metal 1930.1 → 1937.4, `cargo run --example
/// tables library`), for no gain overall.
const FAMILY_MAX_SEGMENTS: usize = 200;

/// Whether a mold of type `member` belongs to the family of type `head`: its own type, and for a
/// cone also the cylinder (a cone's limit as the apex recedes).
fn in_family(head: MoldType, member: MoldType) -> bool {
    head == member || (head == MoldType::Cone && member == MoldType::Cylinder)
}

/// For each non-plane type with open molds: the union of the panels of all open molds of its
/// family (2 to [`FAMILY_MAX_PANELS`] panels; one mold's alone too), to be refitted from the
/// type's largest mold to convergence. Exact single-mold surfaces otherwise keep molds that
/// differ by a fraction of a degree, or a cone's flattest rows as a cylinder: each
/// group's own refit and the pairwise merges stop in a neighbour of the truth that covers
/// them (a paraboloid patch far from its apex: curvatures 10% off), while the union's refit
/// finds the one shape that covers all. Panels of another type of
/// the family start from their segment's own fit of the head type (else a cold registration).
fn family_unions(problem: &Problem, prep: &Prepared, cands: &[Candidate], groups: &[Vec<(usize, Motion)>], open: &[usize]) -> Vec<(usize, Vec<(usize, Motion)>, bool)> {
    let mut out = Vec::new();
    for (ti, &head) in prep.types.iter().enumerate() {
        if head == MoldType::Plane {
            continue;
        }
        let members: Vec<usize> = open.iter().copied().filter(|&c| in_family(head, prep.types[cands[c].type_index])).collect();
        let panels: usize = members.iter().map(|&c| groups[c].len()).sum();
        let Some(&start) = members.iter().filter(|&&c| cands[c].type_index == ti).max_by_key(|&&c| (groups[c].len(), std::cmp::Reverse(c))) else { continue };
        if panels < 2 || panels > FAMILY_MAX_PANELS {
            continue;
        }
        let mut group = Vec::with_capacity(panels);
        for &c in &members {
            for &(s, m) in &groups[c] {
                if cands[c].type_index == ti {
                    group.push((s, m));
                } else if let Some(fit) = register(&cands[start].shape, &samples(problem, s), prep.fits[s].fits[ti].as_ref().map(|f| &f.motion)) {
                    group.push((s, fit.motion));
                }
            }
        }
        out.push((start, group, true));
    }
    out
}

/// Turns an assignment into a paneling: one mold per open candidate, custom for the rest.
pub fn to_paneling(problem: &Problem, prep: &Prepared, cands: &[Candidate], a: &Assignment) -> Paneling {
    let _ = prep;
    let n = problem.layout.faces.len();
    let mut mold_of = vec![usize::MAX; cands.len()];
    let mut molds = Vec::new();
    let mut panels = Vec::with_capacity(n);
    for (s, c) in a.choice.iter().enumerate() {
        match c {
            Some(o) => {
                if mold_of[o.candidate] == usize::MAX {
                    mold_of[o.candidate] = molds.len();
                    molds.push(Mold { shape: cands[o.candidate].shape.clone() });
                }
                panels.push(Panel { segment: s, mold: mold_of[o.candidate], motion: o.motion });
            }
            None => {
                molds.push(Mold::custom());
                panels.push(Panel { segment: s, mold: molds.len() - 1, motion: Motion::identity() });
            }
        }
    }
    let mut p = Paneling { molds, panels, offsets: problem.edges.iter().map(|e| vec![0.0; e.curve_points.len()]).collect(), curve_points: None };
    p.compact();
    p
}
