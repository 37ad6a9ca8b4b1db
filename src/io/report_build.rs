//! Builds the SPEC section 6 report from a problem, a solution and its evaluation.

use std::collections::BTreeMap;

use glam::{DMat3, DVec3};

use super::report::{sharp_seam_count, MoldEntry, PanelEntry, Report, ReportThresholds, SeamEntry, Summary};
use crate::geom::layout::SharpSource;
use crate::molds::MoldType;
use crate::problem::Problem;
use crate::quality::metrics::Evaluation;
use crate::solution::Paneling;

fn arr(v: DVec3) -> [f64; 3] {
    v.to_array()
}

/// Row-major rows of a rotation.
pub fn rows(m: &DMat3) -> [[f64; 3]; 3] {
    let r = m.transpose();
    [r.x_axis.to_array(), r.y_axis.to_array(), r.z_axis.to_array()]
}

/// A reported closest point `p` of curve point `c` on analytic panel `i`, with the tangential
/// part of c − p removed when it is rounding noise (under 1 nm): for an exact closest point
/// c − p is along the normal, but a mold whose coordinates are far from the panel (a cone of
/// small half-angle has its apex hundreds of metres away) leaves noise in the offset that an
/// outside parallelism test (SPEC section 6, 1e-6 relative) would read as a wrong point.
fn reported_point(problem: &Problem, sol: &Paneling, i: usize, c: DVec3, p: DVec3) -> DVec3 {
    if sol.panel_kind(i) == MoldType::Custom || p == c {
        return p;
    }
    let (_, n) = sol.project(problem, i, c);
    let d = c - p;
    let along = d.dot(n);
    if (d - n * along).length() < 1e-9 / problem.metres_per_unit {
        c - n * along
    } else {
        p
    }
}

/// The report of a solution, its evaluation and its panels' areas (m², in panel order).
/// `seconds` must hold at least `total`.
pub fn build_report(problem: &Problem, sol: &Paneling, ev: &Evaluation, areas_m2: &[f64], seconds: BTreeMap<String, f64>) -> Report {
    let reuse = sol.reuse();
    // Extents in mold coordinates of all points of each mold's panels.
    let mut lo = vec![DVec3::splat(f64::INFINITY); sol.molds.len()];
    let mut hi = vec![DVec3::splat(f64::NEG_INFINITY); sol.molds.len()];
    let mut grow = |panel: usize, p: DVec3| {
        let pm = &sol.panels[panel];
        let q = pm.motion.to_mold(p);
        lo[pm.mold] = lo[pm.mold].min(q);
        hi[pm.mold] = hi[pm.mold].max(q);
    };
    for s in &ev.seams {
        for k in 0..s.points_i.len() {
            grow(s.panels[0], s.points_i[k]);
            grow(s.panels[1], s.points_j[k]);
        }
    }
    for (i, pe) in ev.panels.iter().enumerate() {
        for &p in &pe.interior_points {
            grow(i, p);
        }
    }
    let molds: Vec<MoldEntry> = sol
        .molds
        .iter()
        .enumerate()
        .map(|(id, m)| MoldEntry {
            id,
            kind: m.kind().name().into(),
            params: m.kind().param_names().iter().zip(&m.shape.params).map(|(k, v)| (k.to_string(), *v)).collect(),
            panel_count: reuse[id],
            extent_min: if lo[id].is_finite() { arr(lo[id]) } else { [0.0; 3] },
            extent_max: if hi[id].is_finite() { arr(hi[id]) } else { [0.0; 3] },
        })
        .collect();
    let panels: Vec<PanelEntry> = sol
        .panels
        .iter()
        .enumerate()
        .map(|(id, p)| {
            let e = &ev.panels[id];
            PanelEntry {
                id,
                segment: p.segment,
                mold: p.mold,
                kind: sol.panel_kind(id).name().into(),
                rotation: rows(&p.motion.rotation),
                translation: arr(p.motion.translation),
                area_m2: areas_m2[id],
                max_divergence_mm: e.max_divergence_mm,
                max_kink_deg: e.max_kink_deg,
                max_deviation_mm: e.max_deviation_mm,
                deviation_limit_mm: problem.segment_deviation_limits.as_ref().map(|l| l[p.segment]),
            }
        })
        .collect();
    let seams: Vec<SeamEntry> = ev
        .seams
        .iter()
        .map(|s| SeamEntry {
            vertices: s.vertices,
            panels: s.panels,
            sharp: s.sharp.is_some(),
            sharp_source: s.sharp.map(|x| x.name().to_string()),
            kink_limit_deg: problem.kink_limits.as_ref().map(|_| s.kink_limit_deg.clone()),
            divergence_limit_mm: problem.divergence_limits.as_ref().map(|_| s.divergence_limit_mm.clone()),
            deviation_limit_mm: problem.deviation_limits.as_ref().map(|_| s.deviation_limit_mm.clone()),
            curve_points: s.curve_points.iter().map(|&p| arr(p)).collect(),
            points_i: s.points_i.iter().zip(&s.curve_points).map(|(&p, &c)| arr(reported_point(problem, sol, s.panels[0], c, p))).collect(),
            points_j: s.points_j.iter().zip(&s.curve_points).map(|(&p, &c)| arr(reported_point(problem, sol, s.panels[1], c, p))).collect(),
        })
        .collect();
    let mut molds_by_type = BTreeMap::new();
    let mut panels_by_type = BTreeMap::new();
    for m in &molds {
        *molds_by_type.entry(m.kind.clone()).or_insert(0) += 1;
    }
    for p in &panels {
        *panels_by_type.entry(p.kind.clone()).or_insert(0) += 1;
    }
    let total_cost = sol.cost(problem);
    let all_custom_cost = problem.costs.all_custom(sol.panels.len());
    let savings = if all_custom_cost > 0.0 { 1.0 - total_cost / all_custom_cost } else { 0.0 };
    let (sharp_seams_marked, sharp_seams_auto) = (sharp_seam_count(&seams, SharpSource::Marked), sharp_seam_count(&seams, SharpSource::Auto));
    let mut messages = Vec::new();
    if !ev.surface_kinks.is_empty() {
        let worst = ev.surface_kinks.iter().map(|k| k.1).fold(0.0, f64::max);
        let list: Vec<String> = ev.surface_kinks.iter().take(10).map(|(e, a)| {
            let v = problem.layout.edges[*e].vertices;
            format!("({}, {}) {:.2}°", v[0], v[1], a)
        }).collect();
        messages.push(format!(
            "the reference surface itself kinks across {} unmarked seam(s), up to {:.2}°: {}{}; no paneling can meet the kink threshold there — mark them sharp or detect creases above {a:.0}° (--sharp-auto-deg {a:.0}; in the page, \"creases above\")",
            ev.surface_kinks.len(), worst, list.join(", "), if ev.surface_kinks.len() > 10 { ", …" } else { "" },
            a = (worst * 0.5).max(problem.thresholds.kink_deg * 2.0).ceil()
        ));
    }
    Report {
        format: "paneling-report".into(),
        version: 1,
        units: problem.units.clone(),
        thresholds: ReportThresholds {
            kink_deg: problem.thresholds.kink_deg,
            divergence_mm: problem.thresholds.divergence_mm,
            deviation_mm: problem.thresholds.deviation_mm,
            sharp_auto_deg: problem.sharp_auto_deg,
        },
        cost_table: problem.costs.clone(),
        total_cost,
        all_custom_cost,
        savings,
        valid: ev.valid(),
        molds,
        panels,
        seam_samples: problem.seam_samples,
        seams,
        interior_points: ev.panels.iter().map(|p| p.interior_points.iter().map(|&q| arr(q)).collect()).collect(),
        summary: Summary {
            molds_by_type,
            panels_by_type,
            max_divergence_mm: ev.max_divergence_mm,
            max_kink_deg: ev.max_kink_deg,
            max_kink_sharp_deg: ev.max_kink_sharp_deg,
            max_deviation_mm: ev.max_deviation_mm,
            violations: ev.violations,
            sharp_seams_marked,
            sharp_seams_auto,
        },
        seconds,
        messages,
    }
}
