//! The worker's wasm API: one [`Session`] per worker holds the loaded project and the last
//! solution. `www/worker.js` drives it from the message protocol; every error comes back as a
//! JS `Error` whose message names the file and the reason.

use std::collections::BTreeMap;

use js_sys::{Function, Object, Reflect};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::{compare, geometry};
use crate::cost::CostSpec;
use crate::io::project::Project;

use crate::io::export::{panels_glb, panels_obj, schedule_csv};
use crate::io::mesh_file::parse_mesh;
use crate::clock::Stopwatch;
use crate::problem::Problem;
use crate::solve::{self as api, Solution};

/// The largest generated layout `load_example("gridN")` builds (the stress test's 10 000 with
/// room to spare; each panel is 32 triangles of F).
pub const MAX_GRID_PANELS: usize = 20_000;

/// What the page may override when it asks for a solve (all optional).
#[derive(Debug, Default, Deserialize)]
pub struct SolveOptions {
    pub kink_deg: Option<f64>,
    pub divergence_mm: Option<f64>,
    pub deviation_mm: Option<f64>,
    pub costs: Option<CostSpec>,
    pub types: Option<Vec<String>>,
    pub seam_samples: Option<usize>,
    /// Absent: the input's own setting; `null`: no crease detection; a number: detect creases
    /// above it (the page's "creases above" control).
    #[serde(default, deserialize_with = "present")]
    pub sharp_auto_deg: Option<Option<f64>>,
    pub seed: Option<u64>,
    /// Warm-start from the worker's previous solve when only the kink threshold changed
    /// (the page's slider; frontier points and exports solve cold).
    #[serde(default)]
    pub warm: bool,
    /// Valid panelings the page knows for this model (its last solves, the frontier's points
    /// no looser than these thresholds): candidates that the solve returns instead of its own
    /// paneling where one is valid here and cheaper ([`crate::solve::warm`]).
    #[serde(default)]
    pub candidates: Vec<super::frontier::KnownJson>,
}

/// A field that is present (`null` included) deserialises to `Some`; an absent one, with
/// `#[serde(default)]`, stays `None`.
fn present<'de, D: serde::Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

/// A summary of the loaded input, for the page.
#[derive(Serialize)]
struct InputSummary<'a> {
    name: &'a str,
    source: &'a str,
    message: String,
    surface_file: &'a str,
    layout_file: &'a str,
    surface_vertices: usize,
    surface_triangles: usize,
    layout_vertices: usize,
    layout_faces: usize,
    sharp_edges: usize,
    units: &'a str,
    thresholds: crate::io::project::Thresholds,
    /// The input's crease detection angle (null: off).
    sharp_auto_deg: Option<f64>,
    costs: &'a CostSpec,
    types: &'a [String],
    has_importance: bool,
    /// The built-in cost tables, for the page's editable table.
    presets: [crate::cost::CostTable; 2],
    /// The project's title, notes, currency and cost factor for presentation mode, or null.
    presentation: Option<&'a crate::io::project::Presentation>,
}

/// One loaded input and its last solution.
#[wasm_bindgen]
pub struct Session {
    pub(super) project: Option<Project>,
    name: String,
    source: String,
    message: String,
    files: (String, String),
    pending: Vec<(String, Vec<u8>)>,
    pub(super) solved: Option<(Project, Solution)>,
    /// The last solve's state for a warm re-solve.
    pub(super) warm: Option<api::Warm>,
    /// The last solve's problem (F sampled along the layout), keyed by its project at kink 1°:
    /// a kink slider move re-uses it ([`Problem::set_kink_deg`]) instead of sampling again.
    pub(super) problem: Option<(Project, Problem)>,
    /// As a helper of another worker's solve: its fits and the fits prepared from them.
    pub(super) shards: super::shards::ShardState,
    /// The deviations at the vertices of the panel meshes last drawn (render geometry).
    pub(super) deviations: geometry::DeviationCache,
}

pub(super) fn err(msg: impl std::fmt::Display) -> JsError {
    JsError::new(&msg.to_string())
}

pub(super) struct JsProgress<'a> {
    pub(super) f: &'a Function,
    pub(super) last: (String, f64),
}

impl api::Progress for JsProgress<'_> {
    fn report(&mut self, stage: &str, fraction: f64) {
        // Post at most every 1% per stage: the page only draws a bar.
        if stage != self.last.0 || fraction - self.last.1 >= 0.01 || fraction >= 1.0 {
            self.last = (stage.to_string(), fraction);
            let _ = self.f.call2(&JsValue::NULL, &JsValue::from_str(stage), &JsValue::from_f64(fraction));
        }
    }
}

#[wasm_bindgen]
impl Session {
    #[wasm_bindgen(constructor)]
    pub fn new() -> Session {
        Session { project: None, name: String::new(), source: String::new(), message: String::new(),
            files: (String::new(), String::new()), pending: Vec::new(), solved: None, warm: None, problem: None, shards: Default::default(), deviations: Default::default() }
    }

    /// Loads a built-in example: `facade`, `tower`, `library`, or `gridN`, the generated
    /// stress layout of about N panels ([`crate::datasets::grid`], as `examples/stress` and
    /// `paneling bench`'s `nN` cases; 1 ≤ N ≤ [`MAX_GRID_PANELS`]). Returns the input summary
    /// as JSON.
    pub fn load_example(&mut self, name: &str) -> Result<String, JsError> {
        let unknown = || err(format!("unknown example {name:?} (facade, tower, library, or gridN for a generated layout of N ≤ {MAX_GRID_PANELS} panels)"));
        let p = match name.strip_prefix("grid") {
            Some(n) => match n.parse::<usize>() {
                Ok(n) if (1..=MAX_GRID_PANELS).contains(&n) => crate::datasets::grid::project(n),
                _ => return Err(unknown()),
            },
            None => crate::datasets::project(name).ok_or_else(unknown)?,
        };
        self.set(p, name, "example", format!("example {name}"), ("", ""));
        Ok(self.summary())
    }

    /// Queues a file for [`Session::load_files`].
    pub fn add_file(&mut self, name: String, bytes: Vec<u8>) {
        self.pending.push((name, bytes));
    }

    /// Loads the queued files: one project JSON, or two meshes (surface + layout). `surface` and
    /// `layout` name the roles; without them the mesh with more faces is the surface.
    pub fn load_files(&mut self, surface: Option<String>, layout: Option<String>) -> Result<String, JsError> {
        let files = std::mem::take(&mut self.pending);
        let names: Vec<&str> = files.iter().map(|f| f.0.as_str()).collect();
        let is_json = |n: &str| n.to_ascii_lowercase().ends_with(".json");
        if files.len() == 1 && is_json(&files[0].0) {
            let (n, b) = &files[0];
            let p = Project::from_bytes(n, b).map_err(err)?;
            self.set(p, n, "project", format!("project {n}"), ("", ""));
            return Ok(self.summary());
        }
        if files.len() != 2 || names.iter().any(|n| is_json(n)) {
            return Err(err(format!(
                "drop one project JSON, or two meshes (surface + layout: OBJ, PLY or STL); got {} file(s): {}",
                files.len(), names.join(", "))));
        }
        self.meshes(&files, surface.as_deref(), layout.as_deref())
    }

    /// Solves the loaded input with `options` (JSON of [`SolveOptions`]); `progress(stage,
    /// fraction)` is called along the way. Returns `{report: Uint8Array (the report's JSON),
    /// slim: string (the report without seams and interior points), seams, geometry: {typed
    /// arrays}, after: {geometry, geometry_seams, geometry_panels, geometry_surface, serialise,
    /// typed_arrays} (seconds the worker spent after the solver: the render geometry and its
    /// parts, the report's JSON, the typed arrays)}`.
    pub fn solve(&mut self, options: &str, progress: &Function) -> Result<Object, JsError> {
        let mut p = self.project.clone().ok_or_else(|| err("nothing loaded: load an example or files first"))?;
        let mut o: SolveOptions = serde_json::from_str(options).map_err(|e| err(format!("solve options: {e}")))?;
        let warm = o.warm;
        let candidates = std::mem::take(&mut o.candidates);
        apply(&mut p, o)?;
        let mut pr = JsProgress { f: progress, last: (String::new(), -1.0) };
        let mut cold = None;
        let state = if warm { &mut self.warm } else { &mut cold };
        super::frontier::add_candidates(&mut self.problem, &p, state, candidates)?;
        let (problem, sol) = solve_project(&mut self.problem, &p, &mut pr, state)?;
        api::Progress::report(&mut pr, "render geometry", 0.0);
        let (out, sol) = reply(&p, problem, sol, &mut self.deviations)?;
        self.solved = Some((p, sol));
        Ok(out)
    }

    /// The side-by-side comparison on the loaded input (with `options`): the
    /// solver's paneling (the last solve when it was of the same input and options) and the
    /// planar-quad, conical planar-quad and strips rationalisations ([`compare`]). `methods`
    /// is a JSON list of names (`solver`, `pq`, `pq-conical`, `strips`; empty: all).
    /// `progress(stage, fraction)` is called per method. Returns the rows as JSON.
    pub fn compare(&mut self, options: &str, methods: &str, progress: &Function) -> Result<String, JsError> {
        let mut p = self.project.clone().ok_or_else(|| err("nothing loaded: load an example or files first"))?;
        let o: SolveOptions = serde_json::from_str(options).map_err(|e| err(format!("compare options: {e}")))?;
        apply(&mut p, o)?;
        let mut list: Vec<String> = serde_json::from_str(methods).map_err(|e| err(format!("compare methods: {e}")))?;
        if list.is_empty() {
            list = std::iter::once("solver").chain(compare::METHODS).map(String::from).collect();
        }
        let mut rows = Vec::with_capacity(list.len());
        let mut pr = JsProgress { f: progress, last: (String::new(), -1.0) };
        for (i, m) in list.iter().enumerate() {
            let at = i as f64 / list.len() as f64;
            api::Progress::report(&mut pr, &format!("compare: {}", compare::label(m)), at);
            if m == "solver" {
                if self.solved.as_ref().is_none_or(|(q, _)| *q != p) {
                    let (_, sol) = solve_project(&mut self.problem, &p, &mut Quiet, &mut None)?;
                    self.solved = Some((p.clone(), sol));
                }
                let (_, sol) = self.solved.as_ref().expect("solved above");
                rows.push(compare::row(m, &sol.report, None));
                continue;
            }
            rows.push(match compare::rationalise(&p, m) {
                Ok((sol, pq)) => compare::row(m, &sol.report, Some(&pq)),
                Err(e) => compare::failed(m, e),
            });
        }
        api::Progress::report(&mut pr, "compare", 1.0);
        serde_json::to_string(&rows).map_err(err)
    }

    /// Aborts the instance on purpose inside a `&mut self` method, as running out of memory in
    /// a solve does (`handle_alloc_error` → abort → a wasm `unreachable` trap, no panic hook):
    /// the trap leaves this object borrowed, so the page must replace the worker. For tests.
    pub fn debug_abort(&mut self) {
        self.pending.clear();
        std::process::abort();
    }

    /// Builds the problem of the input as loaded, ahead of its first solve: the worker does it
    /// while the page is still starting, and a solve (or a helper's `shard_problem`) whose
    /// options leave the input as it is takes it over. An input the problem cannot be built
    /// from says so at its solve.
    pub fn prepare(&mut self) -> Result<(), JsError> {
        let p = self.project.clone().ok_or_else(|| err("nothing loaded: load an example or files first"))?;
        problem_for(&mut self.problem, &p).map(|_| ())
    }

    /// The loaded surface alone (shown before the first solve): `{centre, radius,
    /// surfacePositions, surfaceNormals, surfaceIndices}`.
    pub fn input_geometry(&self) -> Result<Object, JsError> {
        let p = self.project.as_ref().ok_or_else(|| err("nothing loaded"))?;
        Ok(geometry::surface_only(p).to_js())
    }

    /// An export of the last solution: `panels-obj`, `schedule-csv`, `project-json` (the
    /// loaded input with `options` applied) or `glb` (bytes). Text formats return a string.
    pub fn export(&mut self, format: &str, options: &str) -> Result<JsValue, JsError> {
        let mut p = self.project.clone().ok_or_else(|| err("nothing loaded"))?;
        let o: SolveOptions = serde_json::from_str(options).map_err(|e| err(format!("options: {e}")))?;
        apply(&mut p, o)?;
        if format == "project-json" {
            return Ok(JsValue::from_str(&p.to_json()));
        }
        // Nothing solved here for these options (the page gives a respawned worker the shown
        // paneling back with show-paneling first): solve them (deterministic for a seed).
        if self.solved.as_ref().is_none_or(|(q, _)| *q != p) {
            let (_, sol) = solve_project(&mut self.problem, &p, &mut Quiet, &mut None)?;
            self.solved = Some((p, sol));
        }
        let (_, sol) = self.solved.as_ref().expect("solved above");
        let (r, m) = (&sol.report, &sol.panel_meshes[..]);
        match format {
            "panels-obj" => Ok(JsValue::from_str(&panels_obj(r, m))),
            "schedule-csv" => Ok(JsValue::from_str(&schedule_csv(r, m))),
            "glb" => Ok(js_sys::Uint8Array::from(&panels_glb(r, m)[..]).into()),
            _ => Err(err(format!("unknown export format {format:?} (panels-obj, schedule-csv, glb, project-json)"))),
        }
    }
}

/// The reply of a solve (and of showing a stored paneling): `{report, slim, seams, geometry,
/// after, paneling}` (see [`Session::solve`]; `paneling`: the stored paneling's JSON, for the
/// page's cache of known panelings).
pub(super) fn reply(p: &Project, problem: &Problem, mut sol: Solution, deviations: &mut geometry::DeviationCache) -> Result<(Object, Solution), JsError> {
    let after = Stopwatch::start();
    let g = geometry::build(p, problem, &sol, deviations);
    let geometry_s = after.seconds();
    let out = Object::new();
    // The full report as UTF-8 bytes (transferred, parsed by the page only when asked for),
    // and a slim JSON copy without the per-sample seam points for the UI.
    let full = serde_json::to_vec(&sol.report).map_err(err)?;
    // The slim copy: the report with its two per-sample lists moved out for the moment
    // (not cloned: they are most of the report).
    let seams = std::mem::take(&mut sol.report.seams);
    let interior = std::mem::take(&mut sol.report.interior_points);
    let slim = serde_json::to_string(&sol.report);
    sol.report.seams = seams;
    sol.report.interior_points = interior;
    Reflect::set(&out, &"report".into(), &js_sys::Uint8Array::from(&full[..])).ok();
    Reflect::set(&out, &"slim".into(), &JsValue::from_str(&slim.map_err(err)?)).ok();
    Reflect::set(&out, &"seams".into(), &JsValue::from_f64(sol.report.seams.len() as f64)).ok();
    let stored = crate::io::frontier::StoredPaneling::new(&sol.report, &sol.paneling);
    Reflect::set(&out, &"paneling".into(), &JsValue::from_str(&serde_json::to_string(&stored).map_err(err)?)).ok();
    let serialise_s = after.seconds() - geometry_s;
    Reflect::set(&out, &"geometry".into(), &g.to_js()).ok();
    // What the worker spent after the solver (not in the report's `seconds`).
    let timing = Object::new();
    Reflect::set(&timing, &"geometry".into(), &JsValue::from_f64(geometry_s)).ok();
    Reflect::set(&timing, &"serialise".into(), &JsValue::from_f64(serialise_s)).ok();
    Reflect::set(&timing, &"typed_arrays".into(), &JsValue::from_f64(after.seconds() - geometry_s - serialise_s)).ok();
    for (k, v) in &g.timing {
        Reflect::set(&timing, &format!("geometry_{k}").into(), &JsValue::from_f64(*v)).ok();
    }
    Reflect::set(&timing, &"geometry_reused_panels".into(), &JsValue::from_f64(g.reused as f64)).ok();
    Reflect::set(&out, &"after".into(), &timing).ok();
    Ok((out, sol))
}

pub(super) struct Quiet;
impl api::Progress for Quiet {
    fn report(&mut self, _: &str, _: f64) {}
}

impl Default for Session {
    fn default() -> Self {
        Self::new()
    }
}

pub(super) fn apply(p: &mut Project, o: SolveOptions) -> Result<(), JsError> {
    let check = |name: &str, v: Option<f64>| -> Result<Option<f64>, JsError> {
        match v {
            Some(x) if !(x.is_finite() && x > 0.0) => Err(err(format!("{name} must be a positive number, got {x}"))),
            v => Ok(v),
        }
    };
    if let Some(v) = check("kink_deg", o.kink_deg)? { p.thresholds.kink_deg = v; }
    if let Some(v) = check("divergence_mm", o.divergence_mm)? { p.thresholds.divergence_mm = v; }
    if let Some(v) = check("deviation_mm", o.deviation_mm)? { p.thresholds.deviation_mm = v; }
    if let Some(c) = o.costs { p.costs = c; }
    if let Some(t) = o.types { p.types = t; }
    if let Some(n) = o.seam_samples { p.seam_samples = n; }
    // Its range is the project's rule (`Problem::from_project` says what is wrong).
    if let Some(a) = o.sharp_auto_deg { p.sharp_auto_deg = a; }
    if let Some(s) = o.seed { p.seed = s; }
    Ok(())
}

/// Solves project `p` on the worker's problem (`problem_for`: built once per input, moved to
/// a new kink threshold) warm-started from `warm` where it fits; the problem comes back for the
/// render geometry. Every path that solves (solve, compare, export) goes through here.
pub(super) fn solve_project<'a>(
    cache: &'a mut Option<(Project, Problem)>,
    p: &Project,
    progress: &mut dyn api::Progress,
    warm: &mut Option<api::Warm>,
) -> Result<(&'a Problem, Solution), JsError> {
    let clock = Stopwatch::start();
    let opts = api::Options::from_project(p).map_err(err)?;
    progress.report("load", 0.0);
    let problem = problem_for(cache, p)?;
    let sol = solve_problem(problem, &opts, progress, warm, clock)?;
    Ok((problem, sol))
}

/// Solves a built problem; `clock` started before the problem was built (its `load` stage).
fn solve_problem(problem: &Problem, opts: &api::Options, progress: &mut dyn api::Progress, warm: &mut Option<api::Warm>, clock: Stopwatch) -> Result<Solution, JsError> {
    let seconds = BTreeMap::from([("load".to_string(), clock.seconds())]);
    api::solve_problem_warm(problem, opts, progress, clock, seconds, warm).map_err(err)
}

/// The problem of project `p`: the cached one moved to `p`'s kink threshold when only that
/// differs (a kink slider move), otherwise built anew and cached. The key is the project
/// itself (at kink 1°), a second copy of the input: comparing it costs far less than a solve,
/// and unlike a fingerprint it cannot match another input.
pub(super) fn problem_for<'a>(cache: &'a mut Option<(Project, Problem)>, p: &Project) -> Result<&'a Problem, JsError> {
    let key = Project { thresholds: crate::io::project::Thresholds { kink_deg: 1.0, ..p.thresholds }, ..p.clone() };
    match cache {
        Some((k, problem)) if *k == key => problem.set_kink_deg(p.thresholds.kink_deg).map_err(err)?,
        _ => {
            *cache = None;
            *cache = Some((key, Problem::from_project(p).map_err(err)?));
        }
    }
    Ok(&cache.as_ref().expect("set above").1)
}

impl Session {
    fn set(&mut self, p: Project, name: &str, source: &str, message: String, files: (&str, &str)) {
        self.project = Some(p);
        self.name = name.into();
        self.source = source.into();
        self.message = message;
        self.files = (files.0.into(), files.1.into());
        self.solved = None;
        self.warm = None;
        self.problem = None;
        self.shards = Default::default();
        self.deviations = Default::default();
    }

    fn summary(&self) -> String {
        let p = self.project.as_ref().expect("summary after a load");
        serde_json::to_string(&InputSummary {
            name: &self.name, source: &self.source, message: self.message.clone(),
            surface_file: &self.files.0, layout_file: &self.files.1,
            surface_vertices: p.surface.vertices.len(), surface_triangles: p.surface.triangles.len(),
            layout_vertices: p.layout.vertices.len(), layout_faces: p.layout.faces.len(),
            sharp_edges: p.layout.sharp_edges.len(), units: &p.units, thresholds: p.thresholds,
            sharp_auto_deg: p.sharp_auto_deg,
            costs: &p.costs, types: &p.types,
            has_importance: p.importance.is_some() || p.importance_values.is_some(),
            presets: [crate::cost::CostTable::glass(), crate::cost::CostTable::metal()],
            presentation: p.presentation.as_ref(),
        })
        .expect("summary serialises")
    }

    /// Two meshes: parse both, pick the roles (given, or the one with more faces is the
    /// surface), build the project.
    fn meshes(&mut self, files: &[(String, Vec<u8>)], surface: Option<&str>, layout: Option<&str>) -> Result<String, JsError> {
        let mut parsed = Vec::with_capacity(2);
        for (name, bytes) in files {
            parsed.push((name.as_str(), parse_mesh(name, bytes).map_err(err)?));
        }
        let find = |want: &str| parsed.iter().position(|(n, _)| *n == want);
        let role = |want: Option<&str>, what: &str| -> Result<Option<usize>, JsError> {
            match want {
                None => Ok(None),
                Some(w) => find(w).map(Some).ok_or_else(|| err(format!("the {what} {w:?} is not among the files ({})",
                    parsed.iter().map(|p| p.0).collect::<Vec<_>>().join(", ")))),
            }
        };
        let (si, how) = match (role(surface, "surface")?, role(layout, "layout")?) {
            (Some(s), _) => (s, "as asked"),
            (None, Some(l)) => (1 - l, "as asked"),
            (None, None) => (if parsed[1].1.faces.len() > parsed[0].1.faces.len() { 1 } else { 0 }, "it has more faces"),
        };
        let li = 1 - si;
        if si == li {
            return Err(err("the surface and the layout must be two different files"));
        }
        let (sn, sm) = (&parsed[si].0, &parsed[si].1);
        let (ln, lm) = (&parsed[li].0, &parsed[li].1);
        let message = format!("took {sn} as the surface ({} faces, {how}) and {ln} as the layout ({} faces)", sm.faces.len(), lm.faces.len());
        let p = Project::from_meshes(sm, lm);
        let (sn, ln) = (sn.to_string(), ln.to_string());
        self.set(p, &sn, "files", message, (&sn, &ln));
        Ok(self.summary())
    }
}
