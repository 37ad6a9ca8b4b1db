//! The cost–quality frontier (SPEC section 8): a grid of kink × divergence thresholds, every
//! point solved cold with the project's seed ([`solve_point`]), then the monotone take-over
//! ([`merge`]): every point takes the cheapest paneling found at any point whose thresholds are
//! all at most its own that is valid when evaluated at its own thresholds
//! ([`crate::quality::metrics::evaluate`] on that point's problem, never assumed). A point's
//! own cold paneling is among its candidates, so no point costs more than its cold solve; a
//! looser point has every candidate of a tighter one, so the costs are monotone.
//!
//! The points run through [`crate::par`] (rayon natively, in grid order), so the file is the
//! same for any thread count; the page runs [`solve_point`] in one worker per core and
//! [`merge`] in one of them.

use std::collections::BTreeMap;

use crate::clock::Stopwatch;
use crate::io::error::Error;
use crate::io::frontier::{project_hash, Frontier, FrontierPoint, Grid, StoredPaneling, FORMAT};
use crate::io::project::Project;
use crate::io::report::{Report, Summary};
use crate::io::report_build::build_report;
use crate::problem::Problem;
use crate::quality::metrics::{evaluate, panel_areas_m2};
use crate::solution::Paneling;

use super::{solve_problem_warm, Method, NoProgress, Options, Progress};

/// One grid point solved cold.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ColdPoint {
    pub kink_deg: f64,
    pub divergence_mm: f64,
    pub paneling: StoredPaneling,
    pub total_cost: f64,
    pub valid: bool,
    pub summary: Summary,
    /// The local-fit baseline's cost here (from the same fits), for the chart's reference line.
    pub local_cost: Option<f64>,
    /// Seconds the point took (not part of the frontier file: it would differ between runs).
    pub seconds: f64,
}

/// `base` with the kink and divergence thresholds of a grid point.
pub fn project_at(base: &Project, kink_deg: f64, divergence_mm: f64) -> Project {
    let mut p = base.clone();
    p.thresholds.kink_deg = kink_deg;
    p.thresholds.divergence_mm = divergence_mm;
    p
}

/// Solves the grid point (kink, divergence) of `base` cold, with the project's seed.
pub fn solve_point(base: &Project, kink_deg: f64, divergence_mm: f64, progress: &mut dyn Progress) -> Result<ColdPoint, Error> {
    let clock = Stopwatch::start();
    let problem = Problem::from_project(&project_at(base, kink_deg, divergence_mm))?;
    let mut warm = None;
    let sol = solve_problem_warm(&problem, &Options { method: Method::Solve }, progress, clock, BTreeMap::new(), &mut warm)?;
    // The local fit on the solve's own fits (its state in `warm`): a reference, not a candidate.
    let local = solve_problem_warm(&problem, &Options { method: Method::Local }, &mut NoProgress, Stopwatch::start(), BTreeMap::new(), &mut warm)
        .ok()
        .map(|s| s.report.total_cost);
    Ok(ColdPoint {
        kink_deg,
        divergence_mm,
        paneling: StoredPaneling::new(&sol.report, &sol.paneling),
        total_cost: sol.report.total_cost,
        valid: sol.report.valid,
        summary: sol.report.summary.clone(),
        local_cost: local,
        seconds: clock.seconds(),
    })
}

/// The monotone take-over of the solved grid points `cold` (indexed in grid order, `None`
/// where a point was not solved: the frontier is then partial and lists the solved points).
/// With `reports`, also every listed point's full report evaluated at its thresholds.
pub fn merge(base: &Project, grid: &Grid, cold: &[Option<ColdPoint>], reports: bool) -> Result<(Frontier, Vec<Report>), Error> {
    grid.check().map_err(Error::Usage)?;
    if cold.len() != grid.len() {
        return Err(Error::Usage(format!("frontier: {} points for a grid of {}", cold.len(), grid.len())));
    }
    for (i, c) in cold.iter().enumerate() {
        if let Some(c) = c {
            if grid.thresholds(i) != (c.kink_deg, c.divergence_mm) {
                return Err(Error::Usage(format!("frontier: point {i} was solved at kink {}°, divergence {} mm, not at the grid's {:?}", c.kink_deg, c.divergence_mm, grid.thresholds(i))));
            }
        }
    }
    // One problem per divergence row (moved along the kink axis): the rows run in parallel.
    let rows = crate::par::map_range(0..grid.divergence_mm.len(), |d| merge_row(base, grid, cold, d, reports));
    let mut chosen: Vec<(usize, FrontierPoint, Option<Report>)> = Vec::new();
    let mut all_custom = 0.0;
    let mut units = base.units.clone();
    for row in rows {
        let row = row?;
        all_custom = row.all_custom;
        units.clone_from(&row.units);
        for (found_at, point, report) in row.points {
            if let Some(point) = point {
                chosen.push((found_at, point, report));
            }
        }
    }
    // Each distinct paneling once, in order of first use.
    let mut panelings: Vec<StoredPaneling> = Vec::new();
    let mut points = Vec::with_capacity(chosen.len());
    let mut out_reports = Vec::new();
    for (found_at, mut point, report) in chosen {
        let stored = &cold[found_at].as_ref().expect("chosen from a solved point").paneling;
        point.paneling = match panelings.iter().position(|p| p == stored) {
            Some(i) => i,
            None => {
                panelings.push(stored.clone());
                panelings.len() - 1
            }
        };
        points.push(point);
        out_reports.extend(report);
    }
    let costs = crate::cost::CostTable::resolve(&base.costs).map_err(Error::Usage)?;
    let frontier = Frontier {
        format: FORMAT.into(),
        version: 1,
        project_hash: project_hash(base),
        partial: cold.iter().any(|c| c.is_none()),
        units,
        thresholds: grid.clone(),
        deviation_mm: base.thresholds.deviation_mm,
        cost_table: costs,
        types: base.types.clone(),
        seam_samples: base.seam_samples,
        sharp_auto_deg: base.sharp_auto_deg,
        seed: base.seed,
        all_custom_cost: all_custom,
        points,
        panelings,
    };
    Ok((frontier, out_reports))
}

struct Row {
    /// Per kink: the point index whose paneling was taken, the point (its `paneling` index not
    /// yet set), its report.
    points: Vec<(usize, Option<FrontierPoint>, Option<Report>)>,
    all_custom: f64,
    units: String,
}

/// The take-over along one divergence row.
fn merge_row(base: &Project, grid: &Grid, cold: &[Option<ColdPoint>], d: usize, reports: bool) -> Result<Row, Error> {
    let nk = grid.kink_deg.len();
    let mut problem = Problem::from_project(&project_at(base, grid.kink_deg[0], grid.divergence_mm[d]))?;
    // The candidates of the row's points: the panelings solved at divergences up to this one,
    // rebuilt on this problem (same layout and samples), cheapest first (ties: the tightest).
    let mut rebuilt: Vec<(usize, f64, Paneling)> = Vec::new();
    for (i, c) in cold.iter().enumerate() {
        let Some(c) = c else { continue };
        if grid.at(i).1 > d {
            continue;
        }
        let p = c.paneling.rebuild(&problem).map_err(|e| Error::Usage(format!("frontier point {i}: {e}")))?;
        rebuilt.push((i, p.cost(&problem), p));
    }
    rebuilt.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let mut out = Vec::with_capacity(nk);
    for k in 0..nk {
        let q = d * nk + k;
        let Some(own) = &cold[q] else {
            out.push((q, None, None));
            continue;
        };
        problem.set_kink_deg(grid.kink_deg[k])?;
        let mut pick = None;
        for (i, cost, p) in &rebuilt {
            if grid.at(*i).0 > k {
                continue;
            }
            let ev = evaluate(&problem, p);
            if ev.valid() {
                pick = Some((*i, *cost, p, ev));
                break;
            }
        }
        let (found_at, cost, p, ev) = match pick {
            Some(x) => x,
            // Nothing valid here (F itself kinks across a seam, say): the point's own paneling,
            // marked invalid.
            None => {
                let (i, cost, p) = rebuilt.iter().find(|r| r.0 == q).expect("the point's own paneling is a candidate");
                (*i, *cost, p, evaluate(&problem, p))
            }
        };
        let report = build_report(&problem, p, &ev, &panel_areas_m2(&problem, p), BTreeMap::from([("total".to_string(), 0.0)]));
        let point = FrontierPoint {
            kink_deg: grid.kink_deg[k],
            divergence_mm: grid.divergence_mm[d],
            paneling: 0,
            total_cost: cost,
            valid: report.valid,
            summary: report.summary.clone(),
            cold_cost: own.total_cost,
            found_at,
            local_cost: own.local_cost,
        };
        out.push((found_at, Some(point), reports.then_some(report)));
    }
    Ok(Row { points: out, all_custom: problem.costs.all_custom(problem.segments.len()), units: problem.units.clone() })
}

/// The whole frontier natively: every point solved cold in parallel (grid order), then
/// [`merge`]. `on_point(i, point)` is called as each point finishes (from any thread).
pub fn frontier(base: &Project, grid: &Grid, reports: bool, on_point: &(dyn Fn(usize, &ColdPoint) + Sync)) -> Result<(Frontier, Vec<Report>), Error> {
    grid.check().map_err(Error::Usage)?;
    let cold = crate::par::map_range(0..grid.len(), |i| {
        let (k, d) = grid.thresholds(i);
        let c = solve_point(base, k, d, &mut NoProgress)?;
        on_point(i, &c);
        Ok::<_, Error>(Some(c))
    });
    let cold = cold.into_iter().collect::<Result<Vec<_>, Error>>()?;
    merge(base, grid, &cold, reports)
}
