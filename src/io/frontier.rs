//! The frontier file (`FRONTIER.json`, SPEC section 8): its serde model, reading it with
//! checks that name what is wrong, the project hash that ties it to one model, the exact
//! rebuild of a stored paneling, and its CSV.

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

use crate::cost::CostTable;
use crate::io::project::Project;
use crate::io::report::{MoldEntry, PanelEntry, Report, Summary};
use crate::molds::{MoldType, Motion, Shape};
use crate::problem::Problem;
use crate::solution::{Mold, Panel, Paneling};

pub const FORMAT: &str = "paneling-frontier";

/// The grid's axes, ascending.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    pub kink_deg: Vec<f64>,
    pub divergence_mm: Vec<f64>,
}

impl Grid {
    /// Checks the axes (positive, finite, strictly ascending, not empty) and names the problem.
    pub fn check(&self) -> Result<(), String> {
        for (name, axis) in [("kink_deg", &self.kink_deg), ("divergence_mm", &self.divergence_mm)] {
            if axis.is_empty() {
                return Err(format!("frontier: thresholds.{name} is empty"));
            }
            if let Some(v) = axis.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(format!("frontier: thresholds.{name} holds {v}, not a positive number"));
            }
            if axis.windows(2).any(|w| w[0] >= w[1]) {
                return Err(format!("frontier: thresholds.{name} must be strictly ascending, got {axis:?}"));
            }
        }
        Ok(())
    }

    /// The grid from two lists in any order (sorted, duplicates dropped).
    pub fn new(mut kink_deg: Vec<f64>, mut divergence_mm: Vec<f64>) -> Result<Grid, String> {
        for v in kink_deg.iter_mut().chain(divergence_mm.iter_mut()) {
            if !(v.is_finite() && *v > 0.0) {
                return Err(format!("frontier: thresholds must be positive numbers, got {v}"));
            }
        }
        kink_deg.sort_by(f64::total_cmp);
        kink_deg.dedup();
        divergence_mm.sort_by(f64::total_cmp);
        divergence_mm.dedup();
        let g = Grid { kink_deg, divergence_mm };
        g.check()?;
        Ok(g)
    }

    pub fn len(&self) -> usize {
        self.kink_deg.len() * self.divergence_mm.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Point `i`'s (kink index, divergence index): kink fastest.
    pub fn at(&self, i: usize) -> (usize, usize) {
        (i % self.kink_deg.len(), i / self.kink_deg.len())
    }

    /// Point `i`'s thresholds (kink °, divergence mm).
    pub fn thresholds(&self, i: usize) -> (f64, f64) {
        let (k, d) = self.at(i);
        (self.kink_deg[k], self.divergence_mm[d])
    }

    /// The point index of grid thresholds (kink, divergence), if both are on the axes.
    pub fn index_of(&self, kink_deg: f64, divergence_mm: f64) -> Option<usize> {
        let k = self.kink_deg.iter().position(|&v| v == kink_deg)?;
        let d = self.divergence_mm.iter().position(|&v| v == divergence_mm)?;
        Some(d * self.kink_deg.len() + k)
    }
}

/// A paneling as stored once in the file: the report's molds and panels plus the curve
/// network's offsets (per layout edge, per seam sample, along F's normal, model units), which
/// rebuild it exactly ([`StoredPaneling::rebuild`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredPaneling {
    pub molds: Vec<MoldEntry>,
    pub panels: Vec<PanelEntry>,
    pub curve_offsets: Vec<Vec<f64>>,
}

/// One grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrontierPoint {
    pub kink_deg: f64,
    pub divergence_mm: f64,
    /// Index into `panelings`.
    pub paneling: usize,
    pub total_cost: f64,
    pub valid: bool,
    /// The report summary of the paneling evaluated at this point's thresholds.
    pub summary: Summary,
    /// What the cold solve at this point cost (`total_cost` is at most this where it was valid).
    pub cold_cost: f64,
    /// The index (in grid order) of the point whose cold solve found the paneling.
    pub found_at: usize,
    /// The local-fit baseline's cost at this point (each segment the cheapest type whose own
    /// fit is acceptable, made valid): the chart's reference line.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub local_cost: Option<f64>,
}

/// The frontier file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frontier {
    pub format: String,
    pub version: u32,
    /// [`project_hash`] of the model it was computed for.
    pub project_hash: String,
    /// True when some grid points were not solved (a cancelled run): `points` holds the solved ones.
    pub partial: bool,
    pub units: String,
    pub thresholds: Grid,
    pub deviation_mm: f64,
    pub cost_table: CostTable,
    /// The settings besides the thresholds that every point was solved with.
    pub types: Vec<String>,
    pub seam_samples: usize,
    pub sharp_auto_deg: Option<f64>,
    pub seed: u64,
    /// The cost of every panel custom (the same at every point).
    pub all_custom_cost: f64,
    pub points: Vec<FrontierPoint>,
    pub panelings: Vec<StoredPaneling>,
}

/// The hash that identifies a model: FNV-1a (64 bit) of the project's canonical JSON (serde's
/// compact form, keys in struct order, the costs as the resolved table) with `thresholds`,
/// `seed` and `presentation` (title, notes, currency: not the model) left out, as 16 hex digits.
/// A frontier of another surface, layout, cost table, type set or sampling has another hash.
pub fn project_hash(project: &Project) -> String {
    // A preset name and the same table written out are the same costs.
    let mut project = project.clone();
    if let Ok(t) = CostTable::resolve(&project.costs) {
        project.costs = crate::cost::CostSpec::Table(t);
    }
    let mut v = serde_json::to_value(&project).expect("a project serialises");
    if let Some(o) = v.as_object_mut() {
        o.remove("thresholds");
        o.remove("seed");
        o.remove("presentation");
    }
    let text = serde_json::to_string(&v).expect("a value serialises");
    format!("{:016x}", fnv1a64(text.as_bytes()))
}

/// FNV-1a, 64 bit: a fast, stable fingerprint of bytes (not a cryptographic hash).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl StoredPaneling {
    /// The stored form of `paneling`, whose report (at any thresholds) is `report`.
    pub fn new(report: &Report, paneling: &Paneling) -> StoredPaneling {
        StoredPaneling { molds: report.molds.clone(), panels: report.panels.clone(), curve_offsets: paneling.offsets.clone() }
    }

    /// The paneling itself on `problem` (the model it was solved for), checked against it: mold
    /// types and parameters, panel-to-segment and panel-to-mold indices, the offsets' shape.
    pub fn rebuild(&self, problem: &Problem) -> Result<Paneling, String> {
        let mut molds = Vec::with_capacity(self.molds.len());
        for (i, m) in self.molds.iter().enumerate() {
            let kind = MoldType::from_name(&m.kind).ok_or_else(|| format!("mold {i}: unknown type {:?}", m.kind))?;
            let params = kind
                .param_names()
                .iter()
                .map(|n| m.params.get(*n).copied().ok_or_else(|| format!("mold {i} ({}): no parameter {n:?}", m.kind)))
                .collect::<Result<Vec<f64>, String>>()?;
            let shape = Shape::new(kind, &params);
            if !shape.is_valid() {
                return Err(format!("mold {i} ({}): parameters {params:?} out of range", m.kind));
            }
            molds.push(Mold { shape });
        }
        if self.panels.len() != problem.segments.len() {
            return Err(format!("{} panels for a layout of {} segments", self.panels.len(), problem.segments.len()));
        }
        let mut panels = Vec::with_capacity(self.panels.len());
        for (i, p) in self.panels.iter().enumerate() {
            if p.segment != i {
                return Err(format!("panel {i}: segment {} (panels are in segment order)", p.segment));
            }
            let mold = molds.get(p.mold).ok_or_else(|| format!("panel {i}: mold {} of {}", p.mold, molds.len()))?;
            if mold.kind().name() != p.kind {
                return Err(format!("panel {i}: type {:?} but mold {} is {}", p.kind, p.mold, mold.kind().name()));
            }
            let finite = p.rotation.iter().flatten().chain(&p.translation).all(|v| v.is_finite());
            if !finite {
                return Err(format!("panel {i}: rotation or translation not finite"));
            }
            // Rows of the rotation, as the report writes them.
            let rotation = DMat3::from_cols_array_2d(&p.rotation).transpose();
            panels.push(Panel { segment: i, mold: p.mold, motion: Motion::new(rotation, DVec3::from_array(p.translation)) });
        }
        if self.curve_offsets.len() != problem.edges.len()
            || self.curve_offsets.iter().zip(&problem.edges).any(|(o, e)| o.len() != e.curve_points.len())
        {
            return Err(format!("curve_offsets: not one list of {} samples per layout edge ({} edges)", problem.seam_samples, problem.edges.len()));
        }
        if self.curve_offsets.iter().flatten().any(|v| !v.is_finite()) {
            return Err("curve_offsets: not finite".into());
        }
        Ok(Paneling { molds, panels, offsets: self.curve_offsets.clone(), curve_points: None })
    }
}

impl Frontier {
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("frontier serialises")
    }

    /// Reads a frontier file and checks its structure: format, grid, points on the grid in
    /// grid order, paneling indices. `file` names it in messages.
    pub fn from_json(file: &str, text: &[u8]) -> Result<Frontier, String> {
        let f: Frontier = serde_json::from_slice(text).map_err(|e| format!("{file}: not a frontier file: {e}"))?;
        f.check().map_err(|e| format!("{file}: {e}"))?;
        Ok(f)
    }

    /// The structural checks of [`Frontier::from_json`].
    pub fn check(&self) -> Result<(), String> {
        if self.format != FORMAT {
            return Err(format!("format is {:?}, expected {FORMAT:?}", self.format));
        }
        if self.version != 1 {
            return Err(format!("version {} (this program reads version 1)", self.version));
        }
        self.thresholds.check()?;
        let mut last = None;
        for (n, p) in self.points.iter().enumerate() {
            let i = self
                .thresholds
                .index_of(p.kink_deg, p.divergence_mm)
                .ok_or_else(|| format!("point {n} (kink {}°, divergence {} mm) is not on the grid", p.kink_deg, p.divergence_mm))?;
            if last.is_some_and(|l| i <= l) {
                return Err(format!("point {n}: points must be in grid order (kink fastest, then divergence), each once"));
            }
            last = Some(i);
            if p.paneling >= self.panelings.len() {
                return Err(format!("point {n}: paneling {} of {}", p.paneling, self.panelings.len()));
            }
        }
        if !self.partial && self.points.len() != self.thresholds.len() {
            return Err(format!("{} points for a grid of {} (and not marked partial)", self.points.len(), self.thresholds.len()));
        }
        Ok(())
    }

    /// One row per point: the sweep's columns.
    pub fn csv(&self) -> String {
        const TYPES: [&str; 7] = ["plane", "cylinder", "cone", "paraboloid", "torus", "cubic", "custom"];
        let mut s = String::from("kink_deg,divergence_mm,total_cost,all_custom_cost,savings,molds,panels");
        for t in TYPES {
            s.push_str(&format!(",molds_{t},panels_{t}"));
        }
        s.push_str(",max_kink_deg,max_divergence_mm,max_deviation_mm,valid,cold_cost,paneling\n");
        for p in &self.points {
            let sum = &p.summary;
            let molds: usize = sum.molds_by_type.values().sum();
            let panels: usize = sum.panels_by_type.values().sum();
            let savings = if self.all_custom_cost > 0.0 { 1.0 - p.total_cost / self.all_custom_cost } else { 0.0 };
            s.push_str(&format!("{},{},{},{},{},{},{}", p.kink_deg, p.divergence_mm, p.total_cost, self.all_custom_cost, savings, molds, panels));
            for t in TYPES {
                let g = |m: &std::collections::BTreeMap<String, usize>| m.get(t).copied().unwrap_or(0);
                s.push_str(&format!(",{},{}", g(&sum.molds_by_type), g(&sum.panels_by_type)));
            }
            s.push_str(&format!(",{},{},{},{},{},{}\n", sum.max_kink_deg, sum.max_divergence_mm, sum.max_deviation_mm, p.valid, p.cold_cost, p.paneling));
        }
        s
    }
}
