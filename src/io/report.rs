//! The report (`REPORT.json`, SPEC section 6): the serde model of a paneling result.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::cost::CostTable;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportThresholds {
    pub kink_deg: f64,
    pub divergence_mm: f64,
    pub deviation_mm: f64,
    pub sharp_auto_deg: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MoldEntry {
    pub id: usize,
    #[serde(rename = "type")]
    pub kind: String,
    pub params: BTreeMap<String, f64>,
    pub panel_count: usize,
    pub extent_min: [f64; 3],
    pub extent_max: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PanelEntry {
    pub id: usize,
    pub segment: usize,
    pub mold: usize,
    #[serde(rename = "type")]
    pub kind: String,
    /// Row-major; maps mold coordinates to world.
    pub rotation: [[f64; 3]; 3],
    pub translation: [f64; 3],
    pub area_m2: f64,
    pub max_divergence_mm: f64,
    pub max_kink_deg: f64,
    pub max_deviation_mm: f64,
    /// The deviation margin of the panel's interior points, when deviation is adaptive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deviation_limit_mm: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeamEntry {
    pub vertices: [u32; 2],
    pub panels: [usize; 2],
    pub sharp: bool,
    pub sharp_source: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kink_limit_deg: Option<Vec<f64>>,
    /// Per-sample divergence limits, when divergence is adaptive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub divergence_limit_mm: Option<Vec<f64>>,
    /// Per-sample deviation margins, when deviation is adaptive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deviation_limit_mm: Option<Vec<f64>>,
    pub curve_points: Vec<[f64; 3]>,
    pub points_i: Vec<[f64; 3]>,
    pub points_j: Vec<[f64; 3]>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub molds_by_type: BTreeMap<String, usize>,
    pub panels_by_type: BTreeMap<String, usize>,
    pub max_divergence_mm: f64,
    pub max_kink_deg: f64,
    pub max_kink_sharp_deg: f64,
    pub max_deviation_mm: f64,
    pub violations: usize,
    /// Seams marked sharp in the input, and seams found sharp by `sharp_auto_deg` (not in
    /// SPEC's example; a report without them reads as 0).
    #[serde(default)]
    pub sharp_seams_marked: usize,
    #[serde(default)]
    pub sharp_seams_auto: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub format: String,
    pub version: u32,
    pub units: String,
    pub thresholds: ReportThresholds,
    pub cost_table: CostTable,
    pub total_cost: f64,
    pub all_custom_cost: f64,
    pub savings: f64,
    pub valid: bool,
    pub molds: Vec<MoldEntry>,
    pub panels: Vec<PanelEntry>,
    pub seam_samples: usize,
    pub seams: Vec<SeamEntry>,
    pub interior_points: Vec<Vec<[f64; 3]>>,
    pub summary: Summary,
    /// Stage timings; `total` always present.
    pub seconds: BTreeMap<String, f64>,
    /// Human-readable findings (e.g. seams where the surface itself kinks). Not in SPEC's
    /// example but allowed: outside checks ignore unknown fields.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub messages: Vec<String>,
}

/// How many of `seams` are sharp from `source` (marked, or found by `sharp_auto_deg`).
pub fn sharp_seam_count(seams: &[SeamEntry], source: crate::geom::layout::SharpSource) -> usize {
    seams.iter().filter(|s| s.sharp_source.as_deref() == Some(source.name())).count()
}

impl Report {
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("report serialises")
    }
    pub fn from_json(file: &str, text: &[u8]) -> Result<Report, crate::io::error::InputError> {
        use crate::io::error::{ErrorKind, InputError};
        let r: Report = serde_json::from_slice(text)
            .map_err(|e| InputError::line(file, e.line(), ErrorKind::Syntax, e.to_string()))?;
        if r.format != "paneling-report" {
            return Err(InputError::element(file, "format", ErrorKind::Syntax, format!("expected \"paneling-report\", found {:?}", r.format)));
        }
        Ok(r)
    }

    /// The straight line of every cylinder and cone panel (the seed's Fig. 9 draws the
    /// cylinders' axis directions), as a segment in world coordinates lying on the panel: the
    /// ruling through the interior point nearest the panel's centroid — parallel to the axis
    /// on a cylinder (the mold's y axis turned by the panel's rotation), through the apex on a
    /// cone — as long as the panel is along it. Panels of other types, or without interior
    /// points, have none. Returns (panel id, start, end).
    pub fn axis_lines(&self) -> Vec<(usize, [f64; 3], [f64; 3])> {
        use glam::DVec3;
        let mut out = Vec::new();
        for (p, pts) in self.panels.iter().zip(&self.interior_points) {
            let pts: Vec<DVec3> = pts.iter().map(|&q| DVec3::from_array(q)).collect();
            if pts.is_empty() {
                continue;
            }
            let centroid = pts.iter().sum::<DVec3>() / pts.len() as f64;
            let mid = pts.iter().copied().min_by(|a, b| a.distance_squared(centroid).total_cmp(&b.distance_squared(centroid))).expect("not empty");
            let r = &p.rotation;
            let dir = match p.kind.as_str() {
                "cylinder" => DVec3::new(r[0][1], r[1][1], r[2][1]),
                // The apex is the mold's origin, placed at the translation.
                "cone" => mid - DVec3::from_array(p.translation),
                _ => continue,
            }
            .normalize_or_zero();
            let (lo, hi) = pts.iter().map(|&q| (q - mid).dot(dir)).fold((0.0f64, 0.0f64), |(l, h), t| (l.min(t), h.max(t)));
            out.push((p.id, (mid + lo * dir).to_array(), (mid + hi * dir).to_array()));
        }
        out
    }

    /// What the panels on the given segments cost: each one's panel cost plus an equal share
    /// of its mold's cost (a custom panel pays its whole mold, a shared mold is split among
    /// its panels). Over all segments this is `total_cost`.
    pub fn cost_of_segments(&self, segments: &dyn Fn(usize) -> bool) -> f64 {
        self.panels
            .iter()
            .filter(|p| segments(p.segment))
            .map(|p| {
                let share = self.molds.get(p.mold).map_or(1, |m| m.panel_count.max(1));
                self.cost_table.panel(&p.kind) + self.cost_table.mold(&p.kind) / share as f64
            })
            .sum()
    }
}
