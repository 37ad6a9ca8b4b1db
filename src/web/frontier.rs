//! The frontier in the worker (SPEC sections 7 and 8): one grid point solved cold
//! (`frontier-point`), the monotone take-over of the points the page's workers solved
//! (`frontier-merge`, evaluation only), a stored paneling put on screen at any thresholds
//! without the solver (`show-paneling`), the project hash that ties a frontier file to the
//! loaded model, and the known panelings a solve takes as candidates.

use std::collections::BTreeMap;

use js_sys::{Function, Object};
use serde::Deserialize;
use wasm_bindgen::prelude::*;

use super::worker::{apply, err, problem_for, reply, JsProgress, Session, SolveOptions};
use crate::clock::Stopwatch;
use crate::cost::CostSpec;
use crate::io::frontier::{project_hash, Frontier, Grid, StoredPaneling};
use crate::io::project::Project;
use crate::problem::Problem;
use crate::solve::frontier::{merge, solve_point, ColdPoint};
use crate::solve::warm::Known;
use crate::solve::Warm;

/// A valid paneling the page knows, and the thresholds it was valid at.
#[derive(Debug, Deserialize)]
pub struct KnownJson {
    pub kink_deg: f64,
    pub divergence_mm: f64,
    pub deviation_mm: f64,
    pub paneling: StoredPaneling,
}

/// Hands the page's known panelings to the next solve of `p` (through `state`).
pub(super) fn add_candidates(cache: &mut Option<(Project, Problem)>, p: &Project, state: &mut Option<Warm>, candidates: Vec<KnownJson>) -> Result<(), JsError> {
    if candidates.is_empty() {
        return Ok(());
    }
    let problem = problem_for(cache, p)?;
    let mut known = Vec::with_capacity(candidates.len());
    for (i, c) in candidates.into_iter().enumerate() {
        let paneling = c.paneling.rebuild(problem).map_err(|e| err(format!("candidate paneling {i}: {e}")))?;
        known.push(Known { kink_deg: c.kink_deg, divergence_mm: c.divergence_mm, deviation_mm: c.deviation_mm, paneling });
    }
    match state {
        Some(w) => known.into_iter().for_each(|k| w.remember(k)),
        None => *state = Some(Warm::with_known(problem, known)),
    }
    Ok(())
}

impl Session {
    fn project_with(&self, options: &str) -> Result<Project, JsError> {
        let mut p = self.project.clone().ok_or_else(|| err("nothing loaded: load an example or files first"))?;
        let o: SolveOptions = serde_json::from_str(options).map_err(|e| err(format!("options: {e}")))?;
        apply(&mut p, o)?;
        Ok(p)
    }
}

#[wasm_bindgen]
impl Session {
    /// Solves one frontier grid point cold: the loaded input with `options` (its `kink_deg`
    /// and `divergence_mm` are the point's). Returns the point as JSON ([`ColdPoint`]: the
    /// paneling, its cost, validity and summary, the local fit's cost).
    pub fn frontier_point(&mut self, options: &str, progress: &Function) -> Result<String, JsError> {
        let p = self.project_with(options)?;
        let mut pr = JsProgress { f: progress, last: (String::new(), -1.0) };
        let c = solve_point(&p, p.thresholds.kink_deg, p.thresholds.divergence_mm, &mut pr).map_err(err)?;
        serde_json::to_string(&c).map_err(err)
    }

    /// The monotone take-over of solved grid `points` (a JSON list of [`ColdPoint`]s in any
    /// order; missing points make the frontier partial) on `grid` (`{kink_deg: [...],
    /// divergence_mm: [...]}`) for the loaded input with `options`. Evaluation only: no solver
    /// run. Returns the frontier file's JSON.
    pub fn frontier_merge(&mut self, options: &str, grid: &str, points: &str) -> Result<String, JsError> {
        let p = self.project_with(options)?;
        let grid: Grid = serde_json::from_str(grid).map_err(|e| err(format!("frontier grid: {e}")))?;
        grid.check().map_err(err)?;
        let points: Vec<ColdPoint> = serde_json::from_str(points).map_err(|e| err(format!("frontier points: {e}")))?;
        let mut cold: Vec<Option<ColdPoint>> = vec![None; grid.len()];
        for c in points {
            let i = grid
                .index_of(c.kink_deg, c.divergence_mm)
                .ok_or_else(|| err(format!("frontier point at kink {}°, divergence {} mm is not on the grid", c.kink_deg, c.divergence_mm)))?;
            cold[i] = Some(c);
        }
        if cold.iter().all(|c| c.is_none()) {
            return Err(err("frontier: no point was solved"));
        }
        let (f, _) = merge(&p, &grid, &cold, false).map_err(err)?;
        Ok(f.to_json())
    }

    /// Puts a stored paneling (JSON of [`StoredPaneling`], e.g. a frontier point's) on screen
    /// evaluated at `options`' thresholds, without the solver: the reply is a solve's
    /// ([`Session::solve`]). A valid one becomes a known paneling for the next warm solve.
    pub fn show_paneling(&mut self, paneling: &str, options: &str) -> Result<Object, JsError> {
        let clock = Stopwatch::start();
        let p = self.project_with(options)?;
        let stored: StoredPaneling = serde_json::from_str(paneling).map_err(|e| err(format!("paneling: {e}")))?;
        let problem = problem_for(&mut self.problem, &p)?;
        let pn = stored.rebuild(problem).map_err(|e| err(format!("paneling: {e}")))?;
        let mut seconds = BTreeMap::from([("load".to_string(), clock.seconds())]);
        let sol = crate::solve::finish(problem, &pn, &mut seconds, clock);
        if sol.report.valid {
            let k = Known::at(problem, pn);
            match &mut self.warm {
                Some(w) => w.remember(k),
                None => self.warm = Some(Warm::with_known(problem, vec![k])),
            }
        }
        let (out, sol) = reply(&p, problem, sol, &mut self.deviations)?;
        self.solved = Some((p, sol));
        Ok(out)
    }

    /// Reads a frontier file (`text`, JSON) for the loaded model: its structure is checked
    /// ([`Frontier::from_json`]) and its `project_hash` must be the loaded input's with the
    /// frontier's own costs, types and sampling (`options` gives the rest); the message says
    /// which check failed. Returns the frontier's JSON.
    pub fn check_frontier(&self, text: &str, options: &str) -> Result<String, JsError> {
        let f = Frontier::from_json("the frontier file", text.as_bytes()).map_err(err)?;
        let mut p = self.project_with(options)?;
        p.costs = CostSpec::Table(f.cost_table.clone());
        p.types = f.types.clone();
        p.seam_samples = f.seam_samples;
        p.sharp_auto_deg = f.sharp_auto_deg;
        let h = project_hash(&p);
        if h != f.project_hash {
            return Err(err(format!(
                "this frontier is of another model: its project hash is {}, the loaded model's is {h} (surface, layout, costs, types and sampling must be the same)",
                f.project_hash
            )));
        }
        Ok(f.to_json())
    }

    /// The loaded input's project hash with `options` applied (thresholds and seed left out):
    /// what a frontier file of this model carries.
    pub fn project_hash(&self, options: &str) -> Result<String, JsError> {
        Ok(project_hash(&self.project_with(options)?))
    }
}
