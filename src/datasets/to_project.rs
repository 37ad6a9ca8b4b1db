//! Ready-to-solve projects from the built-in datasets (with or without path importance).

use super::{generate, Dataset};
use crate::cost::CostSpec;
use crate::io::project::{ImportanceJson, Project};

/// Eye height above the ground for the access paths (metres).
pub const EYE_HEIGHT: f64 = 1.7;

impl Dataset {
    /// The dataset as a project with its suggested thresholds and costs.
    pub fn to_project(&self) -> Project {
        let mut p = Project::from_meshes(&self.surface, &self.layout);
        p.thresholds.kink_deg = self.kink_deg;
        p.thresholds.divergence_mm = self.divergence_mm;
        p.thresholds.deviation_mm = self.deviation_mm;
        p.costs = CostSpec::Preset(self.costs.into());
        p
    }

    /// The project with importance from access path `path` (0-based), kink 1°–6°.
    pub fn to_project_with_path(&self, path: usize) -> Option<Project> {
        let pts = self.paths.get(path)?;
        let mut p = self.to_project();
        p.importance = Some(ImportanceJson {
            paths: vec![pts.iter().map(|v| v.to_array()).collect()],
            occluders: vec![],
            kink_min_deg: 1.0,
            kink_max_deg: 6.0,
            eye_height: EYE_HEIGHT,
            ..Default::default()
        });
        Some(p)
    }
}

/// The named dataset as a project.
pub fn project(name: &str) -> Option<Project> {
    generate(name).map(|d| d.to_project())
}
