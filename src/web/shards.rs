//! One solve over the page's workers. The solving worker runs the pipeline as a future
//! ([`run_solve`]) whose map stages go through the page's mapper (`schedule`): a stage's
//! items are cut into chunks that this worker and its helpers take as they come free, each
//! helper reached through a `MessagePort` of its own, and merged back in item order. Static
//! hosts cannot send the headers that shared memory needs, so this is message passing: the
//! jobs, the fits they are judged with ([`Context`]) and the results are postcard bytes. A
//! helper holds the same project and builds the same problem from the same options
//! ([`Session::shard_problem`]), keeps the fits of the solve and the prepared fits it
//! assembles from them ([`Session::shard_context`]), and runs jobs ([`Session::shard_run`]).
//! Every result is a pure function of the problem, the fits and the items, so the report is
//! bit-identical to a one-worker solve and to the native CLI.

use std::collections::BTreeMap;

use js_sys::{Function, Object, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;

use super::schedule::WebMapper;
use super::worker::{apply, err, problem_for, reply, JsProgress, Session, SolveOptions};
use crate::clock::Stopwatch;
use crate::io::project::Project;
use crate::problem::Problem;
use crate::solve::prepared::Prepared;
use crate::solve::stages::{Context, Shard};
use crate::solve::{self as api, Solution, Warm};

/// The helper side's state: the fits of the solve it serves and the fits prepared from them.
#[derive(Default)]
pub struct ShardState {
    /// The input with the options of the last [`Session::shard_problem`] (kink 1°): another
    /// one drops the prepared fits.
    options: Option<Project>,
    context: Option<(u64, Context)>,
    /// (context id, kink threshold bits, share bits) → prepared fits.
    prepared: BTreeMap<(u64, u64, u64), Prepared>,
}

/// Prepared fits kept per helper (a solve needs at most three shares).
const PREPARED_MAX: usize = 4;

/// A solve taken out of its [`Session`] for [`run_solve`] (which owns it while the solve
/// awaits its helpers) and given back by [`Session::finish_solve`].
#[wasm_bindgen]
pub struct SolveTask {
    project: Project,
    cache: Option<(Project, Problem)>,
    warm: Option<Warm>,
    /// Whether the session's warm state goes into this solve and its state back.
    warm_kept: bool,
    load_s: f64,
    /// Seconds the solve spent in map stages, per stage ([`WebMapper::mapped`]).
    mapped: BTreeMap<&'static str, f64>,
    solution: Option<Solution>,
}

#[wasm_bindgen]
impl Session {
    /// Takes a solve of the loaded input with `options` (JSON of [`SolveOptions`]) out of the
    /// session: its problem (built or moved to the new kink threshold here), warm state and
    /// candidates. Run it with [`run_solve`], then give it back with [`Session::finish_solve`].
    pub fn solve_task(&mut self, options: &str) -> Result<SolveTask, JsError> {
        let mut p = self.project.clone().ok_or_else(|| err("nothing loaded: load an example or files first"))?;
        let mut o: SolveOptions = serde_json::from_str(options).map_err(|e| err(format!("solve options: {e}")))?;
        let warm_kept = o.warm;
        let candidates = std::mem::take(&mut o.candidates);
        apply(&mut p, o)?;
        let clock = Stopwatch::start();
        let mut warm = if warm_kept { self.warm.take() } else { None };
        super::frontier::add_candidates(&mut self.problem, &p, &mut warm, candidates)?;
        problem_for(&mut self.problem, &p)?;
        let load_s = clock.seconds();
        Ok(SolveTask { project: p, cache: self.problem.take(), warm, warm_kept, load_s, mapped: BTreeMap::new(), solution: None })
    }

    /// Gives a solved task back: the problem and warm state return to the session; returns the
    /// reply of [`Session::solve`], with `split: {map_s, stages}` (the seconds the solve spent
    /// in its map stages, over this worker and its helpers: in all, and per stage by the names
    /// of the report's `seconds`).
    pub fn finish_solve(&mut self, task: SolveTask) -> Result<Object, JsError> {
        let SolveTask { project, cache, warm, warm_kept, solution, mapped, .. } = task;
        self.problem = cache;
        if warm_kept {
            self.warm = warm;
        }
        let sol = solution.ok_or_else(|| err("finish_solve: the task was not solved"))?;
        let problem = &self.problem.as_ref().ok_or_else(|| err("finish_solve: the task lost its problem"))?.1;
        let (out, sol) = reply(&project, problem, sol, &mut self.deviations)?;
        let split = Object::new();
        Reflect::set(&split, &"map_s".into(), &JsValue::from_f64(mapped.values().sum())).ok();
        let stages = Object::new();
        for (stage, s) in &mapped {
            Reflect::set(&stages, &(*stage).into(), &JsValue::from_f64(*s)).ok();
        }
        Reflect::set(&split, &"stages".into(), &stages).ok();
        Reflect::set(&out, &"split".into(), &split).ok();
        self.solved = Some((project, sol));
        Ok(out)
    }

    /// A helper: builds (or keeps) the problem of the loaded input with `options`, as the
    /// solving worker does for the same options.
    pub fn shard_problem(&mut self, options: &str) -> Result<(), JsError> {
        let mut p = self.project.clone().ok_or_else(|| err("nothing loaded: load an example or files first"))?;
        let mut o: SolveOptions = serde_json::from_str(options).map_err(|e| err(format!("solve options: {e}")))?;
        o.candidates.clear();
        apply(&mut p, o)?;
        problem_for(&mut self.problem, &p)?;
        let key = Project { thresholds: crate::io::project::Thresholds { kink_deg: 1.0, ..p.thresholds }, ..p };
        if self.shards.options.as_ref() != Some(&key) {
            self.shards.prepared.clear();
            self.shards.options = Some(key);
        }
        Ok(())
    }

    /// A helper: keeps the fits of a solve (`bytes`, a [`Context`]) and prepares them at each
    /// of `shares` on the current problem, ahead of the jobs that need them: assembled at the
    /// first, from which the others take the cost of the sites alone. The solving worker does
    /// the same meanwhile (its own assembly, then the share its first registrations need).
    pub fn shard_context(&mut self, bytes: &[u8], shares: &[f64]) -> Result<(), JsError> {
        let id = crate::io::frontier::fnv1a64(bytes);
        if self.shards.context.as_ref().is_none_or(|(have, _)| *have != id) {
            self.shards.context = Some((id, Context::decode(bytes).map_err(err)?));
        }
        for &s in shares {
            self.prepared_at(id, s)?;
        }
        Ok(())
    }

    /// A helper: runs a [`Shard`] (postcard bytes) on the current problem; returns the
    /// results' bytes ([`Done`]).
    pub fn shard_run(&mut self, bytes: &[u8]) -> Result<Uint8Array, JsError> {
        let shard = Shard::decode(bytes).map_err(err)?;
        let done = match shard.job.share() {
            None => shard.job.run_range(self.shard_problem_ref()?, None, 0..shard.job.len()),
            Some(share) => {
                self.prepared_at(shard.context, share)?;
                let key = self.prepared_key(shard.context, share)?;
                let prep = self.shards.prepared.get(&key).expect("assembled above");
                let problem = &self.problem.as_ref().expect("checked by prepared_key").1;
                shard.job.run_range(problem, Some(prep), 0..shard.job.len())
            }
        };
        Ok(Uint8Array::from(&done.map_err(err)?.encode()[..]))
    }
}

impl Session {
    fn shard_problem_ref(&self) -> Result<&Problem, JsError> {
        self.problem.as_ref().map(|(_, p)| p).ok_or_else(|| err("this solver worker has no problem for the job (shard_problem first)"))
    }

    fn prepared_key(&self, id: u64, share: f64) -> Result<(u64, u64, u64), JsError> {
        let problem = self.shard_problem_ref()?;
        Ok((id, problem.thresholds.kink_deg.to_bits(), share.to_bits()))
    }

    /// The fits of context `id` prepared at `share` on the current problem (assembled once).
    fn prepared_at(&mut self, id: u64, share: f64) -> Result<(), JsError> {
        let key = self.prepared_key(id, share)?;
        if self.shards.prepared.contains_key(&key) {
            return Ok(());
        }
        let Some((_, ctx)) = self.shards.context.as_ref().filter(|(have, _)| *have == id) else {
            // www/shards.js sends the fits again on this message.
            return Err(err(format!("no-context: this solver worker does not hold the fits {id:016x} the job needs")));
        };
        let problem = &self.problem.as_ref().expect("checked by prepared_key").1;
        if ctx.fits.len() != problem.segments.len() {
            return Err(err(format!("no-context: the fits {id:016x} are of another model ({} segments, the problem has {})", ctx.fits.len(), problem.segments.len())));
        }
        // The same fits prepared at another share or kink threshold give these at the cost of
        // the sites, the fits rated from their kept errors (`rejudge::FitErrors`;
        // [`Prepared::with_share`] equals a new assembly).
        let prep = match self.shards.prepared.iter().find(|(k, _)| k.0 == id) {
            Some((_, other)) => other.with_share(problem, share),
            None => Prepared::assemble(problem, ctx.types.clone(), ctx.fits.clone(), share),
        };
        if self.shards.prepared.len() >= PREPARED_MAX {
            self.shards.prepared.clear();
        }
        self.shards.prepared.insert(key, prep);
        Ok(())
    }
}

/// Runs a solve taken out with [`Session::solve_task`]: `progress(stage, fraction)` as for a
/// solve; `dispatch` reaches the helpers (see [`super::schedule`]; no helpers: the whole solve
/// here); `key` names the problem the helpers were asked to build for it
/// ([`Session::shard_problem`]). Resolves to the solved task.
#[wasm_bindgen]
pub async fn run_solve(mut task: SolveTask, progress: Function, dispatch: Object, key: String) -> Result<SolveTask, JsError> {
    let clock = Stopwatch::start();
    let opts = api::Options::from_project(&task.project).map_err(err)?;
    let mapper = WebMapper::new(dispatch, key).map_err(err)?;
    let mut pr = JsProgress { f: &progress, last: (String::new(), -1.0) };
    let problem = &task.cache.as_ref().ok_or_else(|| err("run_solve: the task has no problem"))?.1;
    let seconds = BTreeMap::from([("load".to_string(), task.load_s)]);
    let mut sol = api::solve_problem_on(problem, &opts, &mut pr, clock, seconds, &mut task.warm, &mapper).await.map_err(err)?;
    task.mapped = mapper.mapped();
    // The total from the start of the task, the problem's build included (as in a solve).
    if let Some(t) = sol.report.seconds.get_mut("total") {
        *t += task.load_s;
    }
    task.solution = Some(sol);
    Ok(task)
}
