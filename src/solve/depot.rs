//! The mold depot search: candidates from local fits, coverage by registration, the discrete
//! cover, and rounds of shared refits that add merged candidates (a mold refitted over the
//! group it serves fits more segments), then the final paneling.

use crate::io::error::Error;
use crate::molds::{refit_shared, signature, Fit, MoldType, Motion, Samples, Shape};
use crate::problem::Problem;
use crate::solution::{Mold, Panel, Paneling};

use glam::DVec3;

use crate::geom::sampling::normal_on_side;
use crate::molds::project_world;

use super::accept::{build_sites, SegmentSites, Tolerance};
use super::candidates::{best_fit, Coarse, coverage, dedup_candidates, local_fits, rate_fits, samples, Candidate, SegmentFits};
use super::discrete::{self, Assignment, Instance};
use super::Progress;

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
}

impl Default for DepotSettings {
    fn default() -> Self {
        DepotSettings { share: 0.49, pair_radius: 3.0, merge_radius: 0.3, max_pairs: 400, refit_rounds: 2 }
    }
}

/// The enabled analytic types of a problem, in ladder order.
pub fn enabled_types(problem: &Problem) -> Vec<MoldType> {
    MoldType::ALL.into_iter().filter(|t| *t != MoldType::Custom && problem.types.iter().any(|n| n == t.name())).collect()
}

/// Everything the depot search computed, for reuse by baselines and warm starts.
pub struct Prepared {
    pub types: Vec<MoldType>,
    pub sites: Vec<SegmentSites>,
    pub tol: Tolerance,
    pub fits: Vec<SegmentFits>,
    pub coarse: Vec<Coarse>,
}

pub fn prepare(problem: &Problem, settings: &DepotSettings, progress: &mut dyn Progress, span: (f64, f64)) -> Result<Prepared, Error> {
    let types = enabled_types(problem);
    let tol = Tolerance::new(problem, settings.share);
    let mut fits = local_fits(problem, &types, progress, span)?;
    // The common reference normal at a seam sample: the mean of the two segments' best fits.
    let reference = |e: usize, k: usize| -> DVec3 {
        let edge = &problem.layout.edges[e];
        let c = problem.edges[e].curve_points[k];
        let mut sum = DVec3::ZERO;
        for &f in &edge.faces {
            let f = f as usize;
            let front = normal_on_side(&problem.surface, c, problem.segments[f].fan.centre);
            let n = match best_fit(&fits[f]) {
                Some(fit) => project_world(&fit.shape, &fit.motion, c).1,
                None => front,
            };
            sum += if n.dot(front) < 0.0 { -n } else { n };
        }
        sum.normalize_or_zero()
    };
    let sites = build_sites(problem, &tol, &reference);
    rate_fits(problem, &mut fits, &sites, &tol);
    Ok(Prepared { types, sites, tol, fits, coarse: Coarse::build(problem) })
}

/// Runs the depot search and returns the paneling (before the guarantee step).
pub fn search(problem: &Problem, prep: &Prepared, settings: &DepotSettings, progress: &mut dyn Progress) -> Result<Paneling, Error> {
    let delta = problem.divergence_tol();
    let mut cands: Vec<Candidate> = Vec::new();
    for (ti, &t) in prep.types.iter().enumerate() {
        if t == MoldType::Plane {
            // One flat bed: it covers every segment whose own plane fit is acceptable.
            let covers = (0..prep.fits.len())
                .filter(|&f| prep.fits[f].bad[ti] <= 1.0)
                .map(|f| (f, prep.fits[f].fits[ti].as_ref().expect("fit").motion, prep.fits[f].bad[ti]))
                .collect();
            cands.push(Candidate { shape: Shape::new(MoldType::Plane, &[]), type_index: ti, sig: [0.0; 6], covers });
            continue;
        }
        let kept = dedup_candidates(&prep.fits, ti, settings.merge_radius * delta);
        let n = kept.len();
        for (k, (_, shape, sig)) in kept.into_iter().enumerate() {
            if k % 8 == 0 {
                if progress.cancelled() {
                    return Err(Error::Cancelled);
                }
                progress.report("register", 0.4 + 0.3 * (ti as f64 + k as f64 / n.max(1) as f64) / prep.types.len() as f64);
            }
            let covers = coverage(problem, &prep.fits, &prep.sites, &prep.tol, ti, &shape, &sig, settings.pair_radius * delta, settings.max_pairs, &prep.coarse);
            if !covers.is_empty() {
                cands.push(Candidate { shape, type_index: ti, sig, covers });
            }
        }
    }
    let mut assignment = cover(problem, prep, &cands);
    for round in 0..settings.refit_rounds {
        if progress.cancelled() {
            return Err(Error::Cancelled);
        }
        progress.report("refit", 0.7 + 0.2 * round as f64 / settings.refit_rounds as f64);
        let added = refit_round(problem, prep, settings, &mut cands, &assignment);
        if added == 0 {
            break;
        }
        assignment = cover(problem, prep, &cands);
    }
    Ok(to_paneling(problem, prep, &cands, &assignment))
}

fn cover(problem: &Problem, prep: &Prepared, cands: &[Candidate]) -> Assignment {
    let name = |c: &Candidate| prep.types[c.type_index].name();
    let mold_cost: Vec<f64> = cands.iter().map(|c| problem.costs.mold(name(c))).collect();
    let panel_cost: Vec<f64> = cands.iter().map(|c| problem.costs.panel(name(c))).collect();
    let covers: Vec<Vec<(usize, Motion)>> = cands.iter().map(|c| c.covers.iter().map(|(s, m, _)| (*s, *m)).collect()).collect();
    let custom = problem.costs.mold("custom") + problem.costs.panel("custom");
    let fallback = vec![custom; problem.layout.faces.len()];
    discrete::solve(&Instance { mold_cost: &mold_cost, panel_cost: &panel_cost, covers: &covers, fallback: &fallback })
}

/// Refits each open non-plane mold over its panels; the refitted shape becomes a new candidate
/// (registered to its neighbourhood). Returns how many candidates were added.
fn refit_round(problem: &Problem, prep: &Prepared, settings: &DepotSettings, cands: &mut Vec<Candidate>, a: &Assignment) -> usize {
    let delta = problem.divergence_tol();
    let mut groups: Vec<Vec<(usize, Motion)>> = vec![Vec::new(); cands.len()];
    for (s, c) in a.choice.iter().enumerate() {
        if let Some(o) = c {
            groups[o.candidate].push((s, o.motion));
        }
    }
    let mut added = 0;
    for (c, group) in groups.iter().enumerate() {
        if group.len() < 2 || cands[c].shape.kind == MoldType::Plane {
            continue;
        }
        let segs: Vec<Samples> = group.iter().map(|(s, _)| samples(problem, *s)).collect();
        let motions: Vec<Motion> = group.iter().map(|(_, m)| *m).collect();
        let Some((shape, new_motions, _, _)) = refit_shared(&cands[c].shape, &segs, &motions) else { continue };
        if !shape.is_valid() || shape == cands[c].shape {
            continue;
        }
        let ti = cands[c].type_index;
        let (s0, m0) = (group[0].0, new_motions[0]);
        let sig = signature(&Fit { shape: shape.clone(), motion: m0, rms: 0.0, max: 0.0 }, &samples(problem, s0));
        let covers = coverage(problem, &prep.fits, &prep.sites, &prep.tol, ti, &shape, &sig, settings.pair_radius * delta, settings.max_pairs, &prep.coarse);
        if covers.len() >= 2 {
            cands.push(Candidate { shape, type_index: ti, sig, covers });
            added += 1;
        }
    }
    added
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
