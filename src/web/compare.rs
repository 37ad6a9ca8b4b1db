//! The page's side-by-side comparison (the seed's Fig. 3 on the loaded model): the
//! solver's paneling next to the planar-quad mesh, the conical planar-quad mesh and developable
//! strips of [`crate::rational`] — the same computations as `paneling baseline --method pq
//! [--conical]` and `--method strips --refine 2` — one table row each.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::io::project::Project;
use crate::io::report::Report;
use crate::rational::{pq_solution, strips_solution, PqResult};
use crate::solve::Solution;

/// Refinements of the strips row (the CLI's default `--refine`).
pub const STRIPS_REFINE: usize = 2;

/// The rationalisations the page compares, in table order (after the solver's row).
pub const METHODS: [&str; 3] = ["pq", "pq-conical", "strips"];

/// One row of the comparison table. A method that cannot run on the input (e.g. the layout
/// is not all quads) has `error` set and zeros elsewhere.
#[derive(Debug, Serialize)]
pub struct Row {
    pub method: String,
    pub label: String,
    pub total_cost: f64,
    pub all_custom_cost: f64,
    pub molds: usize,
    pub panels: usize,
    pub panels_by_type: BTreeMap<String, usize>,
    pub max_divergence_mm: f64,
    pub max_kink_deg: f64,
    pub max_deviation_mm: f64,
    pub valid: bool,
    pub violations: usize,
    /// Largest distance between a quad's diagonals (mm), rationalisations only.
    pub planarity_mm: Option<f64>,
    /// Gauss–Newton steps of the planar-quad optimisation, rationalisations only.
    pub iterations: Option<usize>,
    pub seconds: f64,
    pub error: Option<String>,
    /// The report's messages (e.g. what a rationalisation reached where planarity and the
    /// deviation margin cannot both hold), shown under the row.
    pub messages: Vec<String>,
}

/// The label shown for a method.
pub fn label(method: &str) -> String {
    match method {
        "solver" => "solver".into(),
        "pq" => "PQ mesh".into(),
        "pq-conical" => "conical PQ mesh".into(),
        "strips" => format!("strips ({} per quad)", 1usize << STRIPS_REFINE),
        m => m.into(),
    }
}

fn mm_per_unit(units: &str) -> f64 {
    match units {
        "cm" => 10.0,
        "mm" => 1.0,
        _ => 1000.0,
    }
}

/// A row from a report (and, for rationalisations, the planar-quad outcome).
pub fn row(method: &str, r: &Report, pq: Option<&PqResult>) -> Row {
    Row {
        method: method.into(),
        label: label(method),
        total_cost: r.total_cost,
        all_custom_cost: r.all_custom_cost,
        molds: r.molds.len(),
        panels: r.panels.len(),
        panels_by_type: r.summary.panels_by_type.clone(),
        max_divergence_mm: r.summary.max_divergence_mm,
        max_kink_deg: r.summary.max_kink_deg,
        max_deviation_mm: r.summary.max_deviation_mm,
        valid: r.valid,
        violations: r.summary.violations,
        planarity_mm: pq.map(|p| p.planarity_max * mm_per_unit(&r.units)),
        iterations: pq.map(|p| p.iterations),
        seconds: r.seconds.get("total").copied().unwrap_or(0.0),
        error: None,
        messages: r.messages.clone(),
    }
}

/// A row for a method that failed.
pub fn failed(method: &str, message: String) -> Row {
    Row {
        method: method.into(), label: label(method), total_cost: 0.0, all_custom_cost: 0.0, molds: 0, panels: 0,
        panels_by_type: BTreeMap::new(), max_divergence_mm: 0.0, max_kink_deg: 0.0, max_deviation_mm: 0.0,
        valid: false, violations: 0, planarity_mm: None, iterations: None, seconds: 0.0, error: Some(message),
        messages: Vec::new(),
    }
}

/// Runs one rationalisation of `project` (one of [`METHODS`]).
pub fn rationalise(project: &Project, method: &str) -> Result<(Solution, PqResult), String> {
    let out = match method {
        "pq" => pq_solution(project, false),
        "pq-conical" => pq_solution(project, true),
        "strips" => strips_solution(project, STRIPS_REFINE),
        m => return Err(format!("unknown comparison method {m:?} (solver, {})", METHODS.join(", "))),
    };
    out.map_err(|e| e.to_string())
}
