//! TEMPORARY stand-in for `paneling::solve` and `paneling::datasets` until they land on main:
//! a cylindrical strip paneled into quads that all share one cylinder mold. Same shapes as the
//! real API (`project`, `Options::from_project`, `solve`, `Progress`, `Solution`, `PanelMesh`),
//! so switching is a change of imports. Delete this file after merging main.

use std::collections::BTreeMap;

use glam::DVec3;

use crate::cost::{CostSpec, CostTable};
use crate::io::project::{LayoutJson, Project, SurfaceJson};
use crate::io::report::{MoldEntry, PanelEntry, Report, ReportThresholds, SeamEntry, Summary};
use crate::{Error, Result};

pub trait Progress {
    fn report(&mut self, stage: &str, fraction: f64);
    fn cancelled(&self) -> bool {
        false
    }
}

pub struct PanelMesh {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
}

pub struct Solution {
    pub report: Report,
    pub panel_meshes: Vec<PanelMesh>,
}

pub struct Options {
    costs: CostTable,
}

impl Options {
    pub fn from_project(p: &Project) -> Result<Options> {
        let costs = CostTable::resolve(&p.costs).map_err(Error::Usage)?;
        Ok(Options { costs })
    }
}

fn cyl(r: f64, a: f64, z: f64) -> DVec3 {
    DVec3::new(r * a.cos(), r * a.sin(), z)
}

/// A cylindrical strip: `nu` × `nv` quads, radius 8 m.
pub fn project(name: &str) -> Option<Project> {
    let (nu, nv) = match name {
        "facade" => (8, 4),
        "tower" => (6, 10),
        "library" => (12, 3),
        _ => return None,
    };
    let grid = |n: usize, m: usize| -> Vec<[f64; 3]> {
        let mut v = Vec::new();
        for j in 0..=m {
            for i in 0..=n {
                v.push(cyl(8.0, i as f64 / n as f64 * 1.5, j as f64 * 1.5 / (m as f64 / 4.0)).to_array());
            }
        }
        v
    };
    let idx = |n: usize, i: usize, j: usize| (j * (n + 1) + i) as u32;
    let (su, sv) = (nu * 4, nv * 4);
    let mut triangles = Vec::new();
    for j in 0..sv {
        for i in 0..su {
            let (a, b, c, d) = (idx(su, i, j), idx(su, i + 1, j), idx(su, i + 1, j + 1), idx(su, i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let mut faces = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            faces.push(vec![idx(nu, i, j), idx(nu, i + 1, j), idx(nu, i + 1, j + 1), idx(nu, i, j + 1)]);
        }
    }
    let surface = SurfaceJson { vertices: grid(su, sv), triangles };
    let layout = LayoutJson { vertices: grid(nu, nv), faces, sharp_edges: vec![] };
    Some(Project::new(surface, layout))
}

/// Every layout face becomes one panel of the shared cylinder mold.
pub fn solve(p: &Project, o: &Options, progress: &mut dyn Progress) -> Result<Solution> {
    let lv: Vec<DVec3> = p.layout.vertices.iter().map(|v| DVec3::from_array(*v)).collect();
    let mut panels = Vec::new();
    let mut meshes = Vec::new();
    let n = p.layout.faces.len();
    for (k, f) in p.layout.faces.iter().enumerate() {
        if progress.cancelled() {
            return Err(Error::Cancelled);
        }
        progress.report("fit", k as f64 / n as f64);
        let corners: Vec<DVec3> = f.iter().map(|&i| lv[i as usize]).collect();
        let (mut positions, mut tris) = (Vec::new(), Vec::new());
        let m = 6;
        for j in 0..=m {
            for i in 0..=m {
                let (s, t) = (i as f64 / m as f64, j as f64 / m as f64);
                let q = corners[0] * (1.0 - s) * (1.0 - t) + corners[1] * s * (1.0 - t) + corners[2] * s * t + corners[3] * (1.0 - s) * t;
                let r = DVec3::new(q.x, q.y, 0.0).length();
                positions.push(DVec3::new(q.x * 8.0 / r, q.y * 8.0 / r, q.z));
            }
        }
        for j in 0..m {
            for i in 0..m {
                let a = (j * (m + 1) + i) as u32;
                tris.push([a, a + 1, a + m as u32 + 2]);
                tris.push([a, a + m as u32 + 2, a + m as u32 + 1]);
            }
        }
        panels.push(PanelEntry {
            id: k, segment: k, mold: 0, kind: "cylinder".into(),
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], translation: [0.0; 3],
            area_m2: 2.25, max_divergence_mm: 0.0, max_kink_deg: 0.0, max_deviation_mm: 0.0,
        });
        meshes.push(PanelMesh { positions, triangles: tris });
    }
    let mut edges: BTreeMap<(u32, u32), Vec<usize>> = BTreeMap::new();
    for (k, f) in p.layout.faces.iter().enumerate() {
        for i in 0..f.len() {
            let (a, b) = (f[i], f[(i + 1) % f.len()]);
            edges.entry((a.min(b), a.max(b))).or_default().push(k);
        }
    }
    let seams: Vec<SeamEntry> = edges.iter().filter(|(_, f)| f.len() == 2).map(|(&(a, b), f)| {
        let pts: Vec<[f64; 3]> = (0..p.seam_samples).map(|k| {
            let q = lv[a as usize].lerp(lv[b as usize], k as f64 / (p.seam_samples - 1) as f64);
            let r = DVec3::new(q.x, q.y, 0.0).length();
            [q.x * 8.0 / r, q.y * 8.0 / r, q.z]
        }).collect();
        SeamEntry { vertices: [a, b], panels: [f[0], f[1]], sharp: false, sharp_source: None, kink_limit_deg: None,
            curve_points: pts.clone(), points_i: pts.clone(), points_j: pts }
    }).collect();
    let costs = o.costs.clone();
    let total = costs.mold("cylinder") + n as f64 * costs.panel("cylinder");
    let all_custom = costs.all_custom(n);
    let mut summary = Summary::default();
    summary.molds_by_type.insert("cylinder".into(), 1);
    summary.panels_by_type.insert("cylinder".into(), n);
    progress.report("done", 1.0);
    let report = Report {
        format: "paneling-report".into(), version: 1, units: p.units.clone(),
        thresholds: ReportThresholds { kink_deg: p.thresholds.kink_deg, divergence_mm: p.thresholds.divergence_mm,
            deviation_mm: p.thresholds.deviation_mm, sharp_auto_deg: p.sharp_auto_deg },
        cost_table: costs, total_cost: total, all_custom_cost: all_custom,
        savings: if all_custom > 0.0 { 1.0 - total / all_custom } else { 0.0 }, valid: true,
        molds: vec![MoldEntry { id: 0, kind: "cylinder".into(), params: [("radius".to_string(), 8.0)].into(),
            panel_count: n, extent_min: [-1.0; 3], extent_max: [1.0; 3] }],
        panels, seam_samples: p.seam_samples, seams,
        interior_points: meshes.iter().map(|m| m.positions.iter().step_by(5).map(|v| v.to_array()).collect()).collect(),
        summary, seconds: [("total".to_string(), 0.0)].into(), messages: vec![],
    };
    let _ = CostSpec::default();
    Ok(Solution { report, panel_meshes: meshes })
}
