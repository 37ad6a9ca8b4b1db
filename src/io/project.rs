//! The project file (`*.paneling.json`): load and save, with errors that name the field or line.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::error::{ErrorKind, InputError};
use crate::cost::CostSpec;
use crate::geom::PolyMesh;

/// A mesh in the project's inline form.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SurfaceJson {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// The layout (curve network) in the project's inline form.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LayoutJson {
    pub vertices: Vec<[f64; 3]>,
    pub faces: Vec<Vec<u32>>,
    #[serde(default)]
    pub sharp_edges: Vec<[u32; 2]>,
}

/// Quality thresholds, in millimetres and degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Thresholds {
    pub kink_deg: f64,
    pub divergence_mm: f64,
    pub deviation_mm: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds { kink_deg: 1.0, divergence_mm: 3.0, deviation_mm: 50.0 }
    }
}

/// Importance (adaptive quality) settings.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ImportanceJson {
    #[serde(default)]
    pub paths: Vec<Vec<[f64; 3]>>,
    #[serde(default)]
    pub occluders: Vec<SurfaceJson>,
    #[serde(default = "default_kink_min")]
    pub kink_min_deg: f64,
    #[serde(default = "default_kink_max")]
    pub kink_max_deg: f64,
    /// Eye height above the path points, in `units` (the path points are on the ground).
    #[serde(default)]
    pub eye_height: f64,
    /// Explicit per-layout-vertex importance in [0, 1]; replaces the paths when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub importance_values: Option<Vec<f64>>,
    /// Adaptive divergence (mm): `min` where importance is 1, `max` where it is 0; a missing
    /// end is the global `thresholds.divergence_mm`; both missing: the global threshold everywhere.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub divergence_min_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub divergence_max_mm: Option<f64>,
    /// Adaptive deviation margin (mm), the same way (global `thresholds.deviation_mm` by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deviation_min_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deviation_max_mm: Option<f64>,
}

fn default_kink_min() -> f64 {
    1.0
}
fn default_kink_max() -> f64 {
    6.0
}

/// The whole project document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Project {
    pub format: String,
    pub version: u32,
    #[serde(default = "default_units")]
    pub units: String,
    pub surface: SurfaceJson,
    pub layout: LayoutJson,
    #[serde(default)]
    pub thresholds: Thresholds,
    #[serde(default)]
    pub costs: CostSpec,
    #[serde(default = "default_types")]
    pub types: Vec<String>,
    #[serde(default = "default_seam_samples")]
    pub seam_samples: usize,
    #[serde(default)]
    pub sharp_auto_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub importance: Option<ImportanceJson>,
    /// Explicit per-layout-vertex importance at the top level (SPEC section 1 allows it here too).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub importance_values: Option<Vec<f64>>,
    #[serde(default)]
    pub seed: u64,
    /// What the page's presentation mode and a published demo show: title, notes, and the
    /// currency label and factor the cost panel applies to the cost table's units. The solver
    /// never reads it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub presentation: Option<Presentation>,
}

/// The optional `presentation` object of a project (docs/formats.md).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Presentation {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
    /// A label written next to costs, e.g. "€".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub currency: Option<String>,
    /// Money per cost-table unit: the cost panel shows `total_cost × cost_factor`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_factor: Option<f64>,
    /// Saved camera views, "1" to "9", each the page's six camera numbers (`View.camera()`):
    /// a published demo opens with them as its views 1–9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub views: Option<std::collections::BTreeMap<String, Vec<f64>>>,
}

/// Longest title, notes and currency label accepted (characters), so a hostile file cannot
/// fill the page.
const MAX_TITLE: usize = 200;
const MAX_NOTES: usize = 4000;
const MAX_CURRENCY: usize = 12;

impl Presentation {
    fn check(&self, file: &str) -> Result<(), InputError> {
        let long = |name: &str, v: &Option<String>, max: usize| match v {
            Some(s) if s.chars().count() > max => Err(InputError::element(file, &format!("presentation.{name}"),
                ErrorKind::OutOfRange, format!("{} characters, at most {max} are allowed", s.chars().count()))),
            _ => Ok(()),
        };
        long("title", &self.title, MAX_TITLE)?;
        long("notes", &self.notes, MAX_NOTES)?;
        long("currency", &self.currency, MAX_CURRENCY)?;
        if let Some(f) = self.cost_factor {
            if !(f.is_finite() && f > 0.0) {
                return Err(InputError::element(file, "presentation.cost_factor", ErrorKind::OutOfRange,
                    format!("{f} is not a positive number")));
            }
        }
        for (k, cam) in self.views.iter().flatten() {
            if !matches!(k.as_str(), "1" | "2" | "3" | "4" | "5" | "6" | "7" | "8" | "9") {
                return Err(InputError::element(file, &format!("presentation.views.{k}"), ErrorKind::OutOfRange,
                    "a view is named by a digit 1 to 9".to_string()));
            }
            if cam.len() != 6 || !cam.iter().all(|x| x.is_finite()) {
                return Err(InputError::element(file, &format!("presentation.views.{k}"), ErrorKind::OutOfRange,
                    format!("{} numbers, expected 6 finite ones (the page's camera)", cam.len())));
            }
        }
        Ok(())
    }
}

fn default_units() -> String {
    "m".into()
}
fn default_seam_samples() -> usize {
    8
}
/// The analytic types enabled by default.
pub fn default_types() -> Vec<String> {
    ["plane", "cylinder", "paraboloid", "torus", "cubic", "cone"].iter().map(|s| s.to_string()).collect()
}

impl Project {
    /// A project around the given meshes with default settings.
    pub fn new(surface: SurfaceJson, layout: LayoutJson) -> Self {
        Project {
            format: "paneling-project".into(),
            version: 1,
            units: default_units(),
            surface,
            layout,
            thresholds: Thresholds::default(),
            costs: CostSpec::default(),
            types: default_types(),
            seam_samples: 8,
            sharp_auto_deg: None,
            importance: None,
            importance_values: None,
            seed: 0,
            presentation: None,
        }
    }

    /// A project from a surface mesh and a layout mesh (its `l` polylines mark sharp edges).
    pub fn from_meshes(surface: &PolyMesh, layout: &PolyMesh) -> Project {
        let arr = |v: &[DVec3]| v.iter().map(|p| p.to_array()).collect::<Vec<_>>();
        let mut sharp_edges = Vec::new();
        for l in &layout.lines {
            for w in l.windows(2) {
                if w[0] != w[1] {
                    sharp_edges.push([w[0], w[1]]);
                }
            }
        }
        Project::new(
            SurfaceJson { vertices: arr(&surface.vertices), triangles: surface.triangles() },
            LayoutJson { vertices: arr(&layout.vertices), faces: layout.faces.clone(), sharp_edges },
        )
    }

    /// Parses a project from bytes; `file` names it in error messages.
    pub fn from_bytes(file: &str, bytes: &[u8]) -> Result<Project, InputError> {
        if bytes.iter().all(|b| b.is_ascii_whitespace()) {
            return Err(InputError::file(file, ErrorKind::Empty, "the file is empty"));
        }
        let p: Project = serde_json::from_slice(bytes).map_err(|e| {
            let kind = if e.is_eof() { ErrorKind::Truncated } else { ErrorKind::Syntax };
            let msg = if e.is_eof() { format!("the file ends too early ({e})") } else { e.to_string() };
            InputError::line(file, e.line(), kind, msg)
        })?;
        if p.format != "paneling-project" {
            return Err(InputError::element(file, "format", ErrorKind::Syntax,
                format!("expected \"paneling-project\", found {:?}", p.format)));
        }
        if p.version != 1 {
            return Err(InputError::element(file, "version", ErrorKind::OutOfRange,
                format!("version {} is not supported (this program reads version 1)", p.version)));
        }
        if let Some(pr) = &p.presentation {
            pr.check(file)?;
        }
        Ok(p)
    }

    /// Serialises the project (pretty JSON).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("project serialises")
    }

    pub fn surface_vertices(&self) -> Vec<DVec3> {
        self.surface.vertices.iter().map(|v| DVec3::from_array(*v)).collect()
    }
    pub fn layout_vertices(&self) -> Vec<DVec3> {
        self.layout.vertices.iter().map(|v| DVec3::from_array(*v)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> serde_json::Value {
        serde_json::json!({"format": "paneling-project", "version": 1,
            "surface": {"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "triangles": [[0, 1, 2]]},
            "layout": {"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0, 1, 2]]}})
    }

    #[test]
    fn presentation_is_read_and_kept() {
        let mut v = tiny();
        v["presentation"] = serde_json::json!({"title": "Hall <b>", "notes": "n", "currency": "€", "cost_factor": 850});
        let p = Project::from_bytes("p.json", v.to_string().as_bytes()).unwrap();
        let pr = p.presentation.as_ref().unwrap();
        assert_eq!(pr.title.as_deref(), Some("Hall <b>"));
        assert_eq!(pr.currency.as_deref(), Some("€"));
        assert_eq!(pr.cost_factor, Some(850.0));
        let again = Project::from_bytes("p.json", p.to_json().as_bytes()).unwrap();
        assert_eq!(again, p);
    }

    #[test]
    fn no_presentation_writes_none() {
        let p = Project::from_bytes("p.json", tiny().to_string().as_bytes()).unwrap();
        assert!(p.presentation.is_none());
        assert!(!p.to_json().contains("presentation"));
    }

    #[test]
    fn presentation_does_not_change_the_model_hash() {
        let p = Project::from_bytes("p.json", tiny().to_string().as_bytes()).unwrap();
        let mut q = p.clone();
        q.presentation = Some(Presentation { title: Some("Hall".into()), cost_factor: Some(2.0), ..Default::default() });
        assert_eq!(crate::io::frontier::project_hash(&p), crate::io::frontier::project_hash(&q));
    }

    #[test]
    fn bad_presentation_names_the_field() {
        for (field, value) in [("cost_factor", serde_json::json!(-2)), ("title", serde_json::json!("x".repeat(201)))] {
            let mut v = tiny();
            v["presentation"] = serde_json::json!({ field: value });
            let e = Project::from_bytes("p.json", v.to_string().as_bytes()).unwrap_err().to_string();
            assert!(e.contains(&format!("presentation.{field}")), "{e}");
        }
        for (views, field) in [(serde_json::json!({"0": [0, 0, 0, 1, 2, 3]}), "views.0"), (serde_json::json!({"3": [1, 2]}), "views.3")] {
            let mut v = tiny();
            v["presentation"] = serde_json::json!({ "views": views });
            let e = Project::from_bytes("p.json", v.to_string().as_bytes()).unwrap_err().to_string();
            assert!(e.contains(&format!("presentation.{field}")), "{e}");
        }
        let mut v = tiny();
        v["presentation"] = serde_json::json!({"views": {"2": [0.5, 0, 1, 0.3, 0.2, 40]}});
        let p = Project::from_bytes("p.json", v.to_string().as_bytes()).unwrap();
        assert_eq!(p.presentation.as_ref().unwrap().views.as_ref().unwrap()["2"], vec![0.5, 0.0, 1.0, 0.3, 0.2, 40.0]);
        let mut v = tiny();
        v["presentation"] = serde_json::json!({"cost_factor": "much"});
        assert!(Project::from_bytes("p.json", v.to_string().as_bytes()).is_err());
    }
}
