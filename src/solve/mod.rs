//! The solver entry point: options, progress/cancel, and the pipeline
//! problem → candidates → discrete/continuous rounds → guarantee → verify → report.

pub mod accept;
pub mod baseline;
pub mod candidates;
pub mod continuous;
pub mod depot;
pub mod discrete;
pub mod fallbacks;
pub mod frontier;
pub mod pairs;
pub mod prepared;
pub mod rejudge;
pub mod stages;
pub mod takeback;
pub mod upgrade;
pub mod warm;

use std::collections::BTreeMap;

use crate::clock::Stopwatch;
use crate::io::error::Error;
use crate::io::export::PanelMesh;
use crate::io::project::Project;
use crate::io::report::Report;
use crate::io::report_build::build_report;
use crate::problem::Problem;
use crate::quality::metrics::{evaluate, mesh_area_m2, Evaluation, MESH_RESOLUTION};
use crate::solution::Paneling;

pub use warm::Warm;

/// Progress reporting and cooperative cancellation.
pub trait Progress {
    /// `stage` names the step; `fraction` in [0, 1] is the overall progress.
    fn report(&mut self, stage: &str, fraction: f64);
    /// Polled often; returning true stops the solve with [`Error::Cancelled`].
    fn cancelled(&self) -> bool {
        false
    }
}

/// Progress that goes nowhere.
pub struct NoProgress;
impl Progress for NoProgress {
    fn report(&mut self, _: &str, _: f64) {}
}

/// Which method produces the paneling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The cost-minimising solver.
    Solve,
    /// Every panel its own custom mold.
    Custom,
    /// Each segment the cheapest type whose own local fit is acceptable, own molds.
    Local,
    /// K cylinder molds from k-means on radius or curvature; with `repair`, made valid by the
    /// solver's guarantee (violating panels move up the type ladder, finally to custom), so
    /// that its cost compares with the solver's at the same thresholds.
    KMeans { k: usize, on: baseline::KMeansOn, repair: bool },
}

/// Solver options that are not part of the project.
#[derive(Debug, Clone)]
pub struct Options {
    pub method: Method,
}

impl Options {
    pub fn from_project(_p: &Project) -> Result<Options, Error> {
        Ok(Options { method: Method::Solve })
    }
}

/// What a solve returns: the report, each panel's mesh (world coordinates, panel order) and
/// the paneling itself (what a frontier stores and a warm solve keeps as a candidate).
#[derive(Debug, Clone)]
pub struct Solution {
    pub report: Report,
    pub panel_meshes: Vec<PanelMesh>,
    pub paneling: Paneling,
    /// Per report seam, the kink (degrees) at each sample as the evaluation measured it (the
    /// report keeps only the maxima): the page's kink heat map and histogram.
    pub seam_kink_deg: Vec<Vec<f64>>,
}

/// Solves a project.
pub fn solve(project: &Project, options: &Options, progress: &mut dyn Progress) -> Result<Solution, Error> {
    let clock = Stopwatch::start();
    progress.report("load", 0.0);
    let problem = Problem::from_project(project)?;
    let mut seconds = BTreeMap::new();
    seconds.insert("load".to_string(), clock.seconds());
    solve_problem(&problem, options, progress, clock, seconds)
}

/// [`solve`] warm-started from (and leaving its state in) `warm`: see [`solve_problem_warm`].
pub fn solve_warm(project: &Project, options: &Options, progress: &mut dyn Progress, warm: &mut Option<Warm>) -> Result<Solution, Error> {
    let clock = Stopwatch::start();
    progress.report("load", 0.0);
    let problem = Problem::from_project(project)?;
    let mut seconds = BTreeMap::new();
    seconds.insert("load".to_string(), clock.seconds());
    solve_problem_warm(&problem, options, progress, clock, seconds, warm)
}

/// Share of the cost that the strict round's repairs must exceed for the other trial policy to
/// be tried (a cascade: on the datasets a few isolated repairs add well under 1%).
const REPAIR_RERUN: f64 = 0.1;

/// Solves a built problem (callers that keep the problem between runs use this).
pub fn solve_problem(
    problem: &Problem,
    options: &Options,
    progress: &mut dyn Progress,
    clock: Stopwatch,
    seconds: BTreeMap<String, f64>,
) -> Result<Solution, Error> {
    solve_problem_warm(problem, options, progress, clock, seconds, &mut None)
}

/// [`solve_problem`] warm-started: when `warm` holds the state of a solve of the same input
/// that differed at most in its kink limits ([`Warm::fits`]), the local fits and registrations
/// are reused (see [`warm`]); otherwise a cold solve. Either way the solver's paneling is
/// compared with the valid panelings `warm` knows for this model at thresholds no looser than
/// these, evaluated here, and the cheapest valid one is returned. On success `warm` holds this
/// solve's state (method `Solve`; other methods leave only the known panelings).
pub fn solve_problem_warm(
    problem: &Problem,
    options: &Options,
    progress: &mut dyn Progress,
    clock: Stopwatch,
    seconds: BTreeMap<String, f64>,
    warm: &mut Option<Warm>,
) -> Result<Solution, Error> {
    crate::par::block_on(solve_problem_on(problem, options, progress, clock, seconds, warm, &stages::Local))
}

/// [`solve_problem_warm`] with its map stages (local fits, coverage registrations, refit
/// trials) run by `mapper`; the result is the same for any mapper.
pub async fn solve_problem_on(
    problem: &Problem,
    options: &Options,
    progress: &mut dyn Progress,
    clock: Stopwatch,
    mut seconds: BTreeMap<String, f64>,
    warm: &mut Option<Warm>,
    mapper: &dyn stages::Mapper,
) -> Result<Solution, Error> {
    // A warm solve's kept fits judged at the new limits: part of its `fit` stage.
    let t = Stopwatch::start();
    let (kept, mut known) = Warm::split(warm.take(), problem);
    seconds_add(&mut seconds, "fit", t.seconds());
    let warm_started = kept.is_some() && options.method == Method::Solve;
    let mut taken: Option<String> = None;
    if progress.cancelled() {
        return Err(Error::Cancelled);
    }
    let settings = depot::DepotSettings::default();
    let mut stage = Stopwatch::start();
    let mut lap = |name: &str, seconds: &mut BTreeMap<String, f64>| {
        seconds_add(seconds, name, stage.seconds());
        stage = Stopwatch::start();
    };
    // The paneling, and its evaluation where the solver made one (finish re-uses it).
    let mut evaluated: Option<Evaluation> = None;
    let mut verify_s = 0.0;
    let paneling = match options.method {
        Method::Custom => Paneling::all_custom(problem),
        method => {
            let (prep, mut registered, mut rejudge) = match kept {
                Some((prep, registered, rejudge)) => {
                    mapper.context(problem, &prep.fits, &[prep.tol.share]);
                    (prep, registered, rejudge)
                }
                None => (depot::prepare(problem, &settings, progress, (0.05, 0.4), mapper).await?, Vec::new(), rejudge::Rejudge::default()),
            };
            lap("fit", &mut seconds);
            match method {
                Method::Local => {
                    let mut p = baseline::local(problem, &prep);
                    upgrade::guarantee(problem, Some(&prep), &mut p);
                    p
                }
                Method::KMeans { k, on, repair } => {
                    let mut p = baseline::kmeans(problem, &prep, k, on);
                    if repair {
                        upgrade::guarantee(problem, Some(&prep), &mut p);
                    }
                    p
                }
                _ => {
                    lap("fit", &mut seconds);
                    let (mut best, repair, mut best_ev) = schedule(problem, &prep, &settings, progress, &mut seconds, &mut registered, &mut rejudge, mapper).await?;
                    // The strict round is valid by construction only where the custom fallback
                    // (F itself) meets its neighbours: where it did not, the guarantee's
                    // upgrades can cascade. When they added more than `REPAIR_RERUN` of the
                    // cost, the other trial-placement policy gives another depot; the cheaper
                    // valid result wins (a cold solve only).
                    if repair > REPAIR_RERUN * best.cost(problem) && !warm_started {
                        let other = depot::DepotSettings { strict_trials: !settings.strict_trials, ..settings };
                        let (mut reg2, mut rejudge2) = (Vec::new(), rejudge::Rejudge::default());
                        let (alt, _, alt_ev) = schedule(problem, &prep, &other, progress, &mut seconds, &mut reg2, &mut rejudge2, mapper).await?;
                        if alt.cost(problem) < best.cost(problem) - 1e-9 {
                            (best, best_ev, registered, rejudge) = (alt, alt_ev, reg2, rejudge2);
                        }
                    }
                    let t = Stopwatch::start();
                    let (best, from, ev) = Warm::cheapest(problem, best, best_ev, &known);
                    verify_s += t.seconds();
                    let valid = ev.valid();
                    evaluated = Some(ev);
                    if let Some(k) = from {
                        taken = Some(format!(
                            "the paneling solved at kink {}°, divergence {} mm, deviation {} mm is valid here and cheaper than this solve's: shown instead",
                            k.kink_deg, k.divergence_mm, k.deviation_mm
                        ));
                    }
                    if valid {
                        known.push(warm::Known::at(problem, best.clone()));
                        if known.len() > warm::KNOWN_MAX {
                            known.remove(0);
                        }
                    }
                    *warm = Some(Warm::new(problem, prep, registered, rejudge, std::mem::take(&mut known)));
                    best
                }
            }
        }
    };
    progress.report("verify", 0.95);
    let t = Stopwatch::start();
    let ev = evaluated.unwrap_or_else(|| evaluate(problem, &paneling));
    let mut out = finish_evaluated(problem, &paneling, ev, &mut seconds, clock);
    if warm_started {
        out.report.messages.push("warm-started from the previous solve of this input (its fits and registrations re-judged at the new kink limits): a cold solve can differ".into());
    }
    out.report.messages.extend(taken);
    if warm.is_none() && !known.is_empty() {
        // Another method: the known panelings stay for the next solve.
        *warm = Some(Warm::with_known(problem, known));
    }
    // finish built the report from `seconds`: the verify time goes into the report itself.
    out.report.seconds.insert("verify".to_string(), verify_s + t.seconds());
    progress.report("done", 1.0);
    Ok(out)
}

/// The schedule of discrete rounds on prepared fits: the strict depot, then (small layouts)
/// depots at relaxed shares. A round with violations goes through the continuous step (motions
/// and shared mold parameters) and the guarantee; the panels the guarantee upgraded are then
/// retried on their cheaper molds with a local continuous step (curve network included). A
/// valid round, or one with upgrades, is polished (the continuous step on the panels near their
/// limits, kept where it stays valid at the same cost). The cheapest wins. Also returns
/// what the strict round's repairs (the guarantee's upgrades, after their retry) added to its
/// cost, and the winner's evaluation where the last step that could move a panel made one
/// (None where the downgrade moved one since).
async fn schedule(
    problem: &Problem,
    prep: &depot::Prepared,
    settings: &depot::DepotSettings,
    progress: &mut dyn Progress,
    seconds: &mut BTreeMap<String, f64>,
    registered: &mut Vec<candidates::Candidate>,
    rejudge: &mut rejudge::Rejudge,
    mapper: &dyn stages::Mapper,
) -> Result<(Paneling, f64, Option<Evaluation>), Error> {
    // Over the whole layout the displacement gains little for its cost (library: 2 s more for
    // the same violations); the polish and the retries, local, move the curve network.
    let cont = continuous::ContinuousSettings { offsets: false, ..Default::default() };
    let relaxed: Vec<depot::Prepared> = settings
        .schedule
        .iter()
        .filter(|s| **s != settings.share && problem.segments.len() <= settings.relaxed_max_segments)
        .map(|s| prep.with_share(problem, *s))
        .collect();
    let preps: Vec<&depot::Prepared> = std::iter::once(prep).chain(relaxed.iter()).collect();
    let panelings = depot::search(problem, &preps, settings, progress, seconds, registered, rejudge, mapper).await?;
    let mut best: Option<(f64, Paneling, Option<Evaluation>)> = None;
    let mut strict_repair = 0.0;
    for (round, mut p) in panelings.into_iter().enumerate() {
        let ev = evaluate(problem, &p);
        let before = ev.violations;
        let planned = p.cost(problem);
        progress.report("continuous", 0.75 + 0.15 * round as f64 / settings.schedule.len() as f64);
        let repaired = if before > 0 {
            // Candidates, each made valid by the guarantee, the cheapest wins: the round as it
            // is, and the continuous step with both Gauss–Newton models (with and without the
            // sliding term, see `ContinuousSettings::sliding`; each won on some input). On a
            // large layout the continuous step moves only the panels near the violations (see
            // `repair_zone`), and the round as it is can be the cheapest (the tower, one
            // violating sample: 2919.7 as it is, 2963.2 and 2969.2 after the 2-ring zone's step,
            // 3148.2 and 3153.2 after a 4-ring one).
            let zone = if problem.segments.len() > settings.relaxed_max_segments { repair_zone(problem, &p, &ev) } else { vec![true; p.panels.len()] };
            let mut pulled: Option<(f64, Paneling, Paneling)> = None;
            for model in [None, Some(true), Some(false)] {
                // The candidate and its violating panels (from its evaluation).
                let (pre, bad) = match model {
                    None => (p.clone(), ev.bad_panels.clone()),
                    Some(sliding) => {
                        let t = Stopwatch::start();
                        let mut q = p.clone();
                        continuous::optimise_free(problem, &mut q, &continuous::ContinuousSettings { sliding, ..cont }, &zone, progress);
                        let eq = evaluate(problem, &q);
                        seconds_add(seconds, "continuous", t.seconds());
                        if eq.violations > before {
                            continue;
                        }
                        (q, eq.bad_panels)
                    }
                };
                let t = Stopwatch::start();
                let mut g = pre.clone();
                upgrade::guarantee_from(problem, Some(prep), &mut g, bad);
                seconds_add(seconds, "guarantee", t.seconds());
                let c = g.cost(problem);
                if pulled.as_ref().is_none_or(|b| c < b.0 - 1e-9) {
                    pulled = Some((c, pre, g));
                }
            }
            let (_, pre, g) = pulled.expect("the round as it is always runs");
            p = g;
            Some(pre)
        } else {
            // Valid as it came: no panel violates (`ev.bad_panels`), nothing to re-choose.
            let t = Stopwatch::start();
            upgrade::guarantee_from(problem, Some(prep), &mut p, ev.bad_panels.clone());
            seconds_add(seconds, "guarantee", t.seconds());
            None
        };
        progress.report("guarantee", 0.9 + 0.05 * round as f64 / settings.schedule.len() as f64);
        if progress.cancelled() {
            return Err(Error::Cancelled);
        }
        let t = Stopwatch::start();
        // The polish: on a round valid as it came from the depot (evaluated above), and where
        // the guarantee upgraded panels (after they were retried); a round the continuous step
        // made valid as a whole has nothing left for it.
        // `ev` is p's evaluation from here on, where one is made.
        let ev = match &repaired {
            None => Some(ev),
            Some(pre) => {
                let upgraded = upgraded(problem, pre, &p);
                (!upgraded.is_empty()).then(|| match retry_upgraded(problem, prep, pre, &p, &upgraded, progress) {
                    Some((q, eq)) => {
                        p = q;
                        eq
                    }
                    None => evaluate(problem, &p),
                })
            }
        };
        let mut ev = ev.map(|ev| match continuous::polish(problem, &p, &ev, POLISH_NEAR, &POLISH, progress) {
            Some((q, eq)) => {
                p = q;
                eq
            }
            None => ev,
        });
        seconds_add(seconds, "continuous", t.seconds());
        let t = Stopwatch::start();
        if upgrade::downgrade(problem, prep, &mut p) {
            ev = None;
        }
        seconds_add(seconds, "guarantee", t.seconds());
        let c = p.cost(problem);
        if round == 0 {
            strict_repair = c - planned;
        }
        if best.as_ref().is_none_or(|b| c < b.0 - 1e-9) {
            best = Some((c, p, ev));
        }
    }
    let (_, best, ev) = best.expect("the schedule has at least one round");
    Ok((best, strict_repair, ev))
}

/// The polish runs on the panels at a seam sample over this share of its divergence or kink
/// limit (below it, a round has nothing to gain).
const POLISH_NEAR: f64 = 0.85;

/// The polish's continuous step: a few iterations on the panels near their limits.
const POLISH: continuous::ContinuousSettings = continuous::ContinuousSettings { iterations: 3, ..continuous::ContinuousSettings::DEFAULT };

/// The panels that take part in a violation of `ev` and those within `REPAIR_RINGS` seams of
/// them: what the continuous repair of a large layout moves. Over the whole layout it cost the
/// tower 14 s per Gauss–Newton model (1000 panels, one violating sample) and fixed nothing that
/// the guarantee would not; shared molds with a panel outside the zone keep their shape.
fn repair_zone(problem: &Problem, p: &Paneling, ev: &Evaluation) -> Vec<bool> {
    let mut zone = ev.bad_panels.clone();
    zone.resize(p.panels.len(), false);
    let mut panel_of = vec![usize::MAX; problem.segments.len()];
    for (i, q) in p.panels.iter().enumerate() {
        panel_of[q.segment] = i;
    }
    for _ in 0..REPAIR_RINGS {
        let ring: Vec<usize> = (0..zone.len()).filter(|&i| zone[i]).flat_map(|i| problem.layout.neighbours(p.panels[i].segment)).collect();
        for j in ring {
            if let Some(z) = zone.get_mut(panel_of[j]) {
                *z = true;
            }
        }
    }
    zone
}

const REPAIR_RINGS: usize = 2;

/// The panels of `p` that cost more than in `pre` (the guarantee upgraded them).
fn upgraded(problem: &Problem, pre: &Paneling, p: &Paneling) -> Vec<usize> {
    let cost = |q: &Paneling, i: usize| problem.costs.own_mold(q.panel_kind(i).name());
    (0..p.panels.len()).filter(|&i| cost(p, i) > cost(pre, i) + 1e-12).collect()
}

/// After the guarantee repaired `pre` into the valid `p`: the `upgraded` panels back on their
/// cheaper molds, the continuous step over them and their neighbours (with the curve network
/// there), then the guarantee again: the result where it is valid and cheaper than `p`, with
/// its evaluation.
fn retry_upgraded(problem: &Problem, prep: &depot::Prepared, pre: &Paneling, p: &Paneling, upgraded: &[usize], progress: &mut dyn Progress) -> Option<(Paneling, Evaluation)> {
    if progress.cancelled() {
        return None;
    }
    let mut free = vec![false; p.panels.len()];
    for &i in upgraded {
        free[i] = true;
        for j in problem.layout.neighbours(pre.panels[i].segment) {
            free[j] = true;
        }
    }
    let mut q = pre.clone();
    continuous::optimise_free(problem, &mut q, &continuous::ContinuousSettings::default(), &free, progress);
    upgrade::guarantee(problem, Some(prep), &mut q);
    let eq = evaluate(problem, &q);
    (eq.valid() && q.cost(problem) < p.cost(problem) - 1e-9).then_some((q, eq))
}

fn seconds_add(s: &mut BTreeMap<String, f64>, k: &str, v: f64) {
    *s.entry(k.to_string()).or_insert(0.0) += v;
}

/// Evaluates a paneling and writes its report and meshes.
pub fn finish(problem: &Problem, paneling: &Paneling, seconds: &mut BTreeMap<String, f64>, clock: Stopwatch) -> Solution {
    finish_evaluated(problem, paneling, evaluate(problem, paneling), seconds, clock)
}

/// [`finish`] with the paneling's evaluation already made.
pub fn finish_evaluated(problem: &Problem, paneling: &Paneling, ev: Evaluation, seconds: &mut BTreeMap<String, f64>, clock: Stopwatch) -> Solution {
    let panel_meshes = crate::par::map_range(0..paneling.panels.len(), |i| {
        let (positions, triangles) = paneling.panel_mesh(problem, i, MESH_RESOLUTION);
        PanelMesh { positions, triangles }
    });
    let areas: Vec<f64> = panel_meshes.iter().map(|m| mesh_area_m2(problem, &m.positions, &m.triangles)).collect();
    seconds.insert("total".to_string(), clock.seconds());
    let report = build_report(problem, paneling, &ev, &areas, seconds.clone());
    let seam_kink_deg = ev.seams.into_iter().map(|s| s.kink_deg).collect();
    Solution { report, panel_meshes, paneling: paneling.clone(), seam_kink_deg }
}
