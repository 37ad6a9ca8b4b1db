//! `paneling check`: re-verifies a report against its inputs from the mold equations alone —
//! the same checks an outside verifier makes (SPEC section 6).

use glam::{DMat3, DVec3};

use super::metrics::angle_deg;
use crate::geom::layout::SharpSource;
use crate::geom::sampling::normal_on_side;
use crate::io::report::{sharp_seam_count, Report};
use crate::molds::{MoldType, Shape};
use crate::problem::Problem;

/// What the check found.
#[derive(Debug, Clone, Default)]
pub struct CheckOutcome {
    /// Inconsistencies between the report and the geometry (each one a sentence).
    pub problems: Vec<String>,
    /// Recomputed figures.
    pub max_divergence_mm: f64,
    pub max_kink_deg: f64,
    pub max_deviation_mm: f64,
    pub violations: usize,
    pub total_cost: f64,
    /// Recomputed kink (degrees) per sample of each report seam, in report order (empty for a
    /// seam the check could not follow).
    pub kink_deg: Vec<Vec<f64>>,
}

impl CheckOutcome {
    /// The report is consistent and the solution valid.
    pub fn ok(&self) -> bool {
        self.problems.is_empty() && self.violations == 0
    }
}

fn v(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

/// A panel's maxima over the points the report lists for it.
#[derive(Debug, Clone, Copy, Default)]
struct PanelMaxima {
    kink: f64,
    divergence: f64,
    deviation: f64,
}

/// Where panel `i`'s reported figures differ from the maxima over its listed points `o`:
/// kink and divergence come from its seams alone, so they must be equal; the deviation must be
/// at least the listed points' and, for a panel without layout boundary edges (whose samples
/// the report does not list), equal to it.
fn panel_disagreements(problem: &Problem, report: &Report, i: usize, o: &PanelMaxima) -> Vec<String> {
    let p = &report.panels[i];
    let off = |a: f64, b: f64| (a - b).abs() > 1e-4 * (1.0 + b.abs());
    let mut out = Vec::new();
    if off(p.max_kink_deg, o.kink) {
        out.push(format!("panel {i}: max_kink_deg is {} but its seams' samples give {}", p.max_kink_deg, o.kink));
    }
    if off(p.max_divergence_mm, o.divergence) {
        out.push(format!("panel {i}: max_divergence_mm is {} but its seams' samples give {}", p.max_divergence_mm, o.divergence));
    }
    let on_boundary = problem.layout.face_edges[p.segment].iter().any(|&e| !problem.layout.edges[e as usize].is_seam());
    if p.max_deviation_mm < o.deviation - 1e-4 * (1.0 + o.deviation) || (!on_boundary && off(p.max_deviation_mm, o.deviation)) {
        out.push(format!("panel {i}: max_deviation_mm is {} but its seam samples and interior points give {}", p.max_deviation_mm, o.deviation));
    }
    out
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * (1.0 + a.abs().max(b.abs()))
}

/// Checks `report` against the problem (built from the same inputs).
pub fn check(problem: &Problem, report: &Report) -> CheckOutcome {
    let mut out = CheckOutcome::default();
    let mut bad = |s: String| {
        if out.problems.len() < 50 {
            out.problems.push(s)
        }
    };
    let unit_m = 1.0 / problem.metres_per_unit; // model units per metre
    let on_tol = 1e-6 * unit_m;
    let mm = problem.mm();
    let nseg = problem.layout.faces.len();
    if report.panels.len() != nseg {
        bad(format!("report has {} panels, the layout has {nseg} segments", report.panels.len()));
        return out;
    }
    // Molds and panels.
    let mut shapes: Vec<Option<Shape>> = Vec::new();
    for m in &report.molds {
        let Some(kind) = MoldType::from_name(&m.kind) else {
            bad(format!("mold {}: unknown type {:?}", m.id, m.kind));
            shapes.push(None);
            continue;
        };
        let params: Option<Vec<f64>> = kind.param_names().iter().map(|n| m.params.get(*n).copied()).collect();
        match params {
            Some(params) => {
                let s = Shape { kind, params };
                if !s.is_valid() {
                    bad(format!("mold {}: parameters {:?} are not valid for a {}", m.id, m.params, m.kind));
                }
                shapes.push(Some(s));
            }
            None => {
                bad(format!("mold {}: missing parameters (needs {:?})", m.id, kind.param_names()));
                shapes.push(None);
            }
        }
    }
    let mut counts = vec![0usize; report.molds.len()];
    let mut motions = Vec::with_capacity(nseg);
    for (i, p) in report.panels.iter().enumerate() {
        if p.id != i || p.segment >= nseg || p.mold >= report.molds.len() {
            bad(format!("panel {i}: bad id, segment or mold index"));
            return out;
        }
        counts[p.mold] += 1;
        if report.molds[p.mold].kind != p.kind {
            bad(format!("panel {i}: type {} but mold {} is a {}", p.kind, p.mold, report.molds[p.mold].kind));
        }
        let r = DMat3::from_cols_array_2d(&p.rotation).transpose();
        let orth = (r.transpose() * r - DMat3::IDENTITY).to_cols_array().iter().map(|x| x.abs()).fold(0.0, f64::max);
        if orth > 1e-9 || (r.determinant() - 1.0).abs() > 1e-9 {
            bad(format!("panel {i}: rotation is not a rotation (orthogonality error {orth:.2e}, det {:.9})", r.determinant()));
        }
        motions.push((r, v(p.translation)));
    }
    for (m, c) in report.molds.iter().zip(&counts) {
        if m.panel_count != *c {
            bad(format!("mold {}: panel_count {} but {} panels use it", m.id, m.panel_count, c));
        }
    }
    // Projection of a reported point: (distance to the panel's surface, unit normal there).
    // Distance of p to panel i, the panel's normal there (front side), and the rounding a foot
    // computed in mold coordinates carries sideways: 16 ε of the magnitudes involved (a nearly
    // flat cone with its apex 10⁴ panel sizes away puts the panel at mold coordinates ~1e7).
    let panel_at = |i: usize, p: DVec3| -> (f64, DVec3, f64) {
        let rp = &report.panels[i];
        let centre = problem.segments[rp.segment].fan.centre;
        match &shapes[rp.mold] {
            Some(s) if s.kind != MoldType::Custom => {
                let (r, t) = motions[i];
                let q = r.transpose() * (p - t);
                let (c, n) = s.project(q);
                let nw = r * n;
                let front = normal_on_side(&problem.surface, problem.surface.closest(p).point, centre);
                let slack = 16.0 * f64::EPSILON * (q.length() + t.length() + p.length());
                ((q - c).length(), if nw.dot(front) < 0.0 { -nw } else { nw }, slack)
            }
            _ => {
                let h = problem.surface.closest(p);
                (h.distance, normal_on_side(&problem.surface, h.point, centre), 0.0)
            }
        }
    };
    // Seams.
    let nseams = problem.layout.seams().count();
    if report.seams.len() != nseams {
        bad(format!("report has {} seams, the layout has {nseams}", report.seams.len()));
    }
    let tiny = 1e-6;
    // Per panel, the maxima over its listed points (SPEC section 6: a panel's figures are the
    // maxima over its seam samples, and its interior points for the deviation).
    let mut listed_max = vec![PanelMaxima::default(); nseg];
    for (si, s) in report.seams.iter().enumerate() {
        out.kink_deg.push(Vec::new());
        let Some(e) = problem.layout.edge(s.vertices[0], s.vertices[1]) else {
            bad(format!("seam {si}: ({}, {}) is not a layout edge", s.vertices[0], s.vertices[1]));
            continue;
        };
        let edge = &problem.layout.edges[e];
        let mut faces = [edge.faces[0] as usize, *edge.faces.get(1).unwrap_or(&u32::MAX) as usize];
        faces.sort_unstable();
        let mut sp = s.panels;
        sp.sort_unstable();
        if sp[1] >= nseg || [report.panels[sp[0]].segment, report.panels[sp[1]].segment] != faces {
            bad(format!("seam {si}: panels {:?} do not border edge ({}, {})", s.panels, s.vertices[0], s.vertices[1]));
            continue;
        }
        let n = problem.seam_samples;
        if s.curve_points.len() != n || s.points_i.len() != n || s.points_j.len() != n {
            bad(format!("seam {si}: expected {n} samples"));
            continue;
        }
        if s.sharp != edge.sharp.is_some() {
            bad(format!("seam {si}: sharp = {} but the inputs say {}", s.sharp, edge.sharp.is_some()));
        }
        // The limits come from the inputs; a report that lists them must list the same.
        let reversed = s.vertices[0] != edge.vertices[0];
        let at = |k: usize| if reversed { n - 1 - k } else { k };
        let own: [(&str, bool, &Option<Vec<f64>>, &dyn Fn(usize) -> f64); 3] = [
            ("kink_limit_deg", problem.kink_limits.is_some(), &s.kink_limit_deg, &|k| problem.kink_limit(e, at(k))),
            ("divergence_limit_mm", problem.divergence_limits.is_some(), &s.divergence_limit_mm, &|k| problem.divergence_limit_mm(e, at(k))),
            ("deviation_limit_mm", problem.deviation_limits.is_some(), &s.deviation_limit_mm, &|k| problem.deviation_limit_mm(e, at(k))),
        ];
        for (name, adaptive, listed, limit) in own {
            match listed {
                None if adaptive => bad(format!("seam {si}: {name} is missing (the inputs make it vary per sample)")),
                Some(l) if l.len() != n || (0..n).any(|k| !close(l[k], limit(k))) => {
                    bad(format!("seam {si}: {name} differs from the limits the inputs give"));
                }
                _ => {}
            }
        }
        for k in 0..n {
            let c = v(s.curve_points[k]);
            let (pi, pj) = (v(s.points_i[k]), v(s.points_j[k]));
            let (di, ni, si_) = panel_at(s.panels[0], pi);
            let (dj, nj, sj_) = panel_at(s.panels[1], pj);
            for (d, p, nn, slack, pid, name) in [(di, pi, ni, si_, s.panels[0], "points_i"), (dj, pj, nj, sj_, s.panels[1], "points_j")] {
                if d > on_tol {
                    bad(format!("seam {si} sample {k}: {name} is {:.3e} m off panel {pid}", d / unit_m));
                }
                let analytic = report.panels[pid].kind != "custom";
                let cp = c - p;
                if analytic && cp.length() > 1e-9 * unit_m && cp.cross(nn).length() > 1e-6 * cp.length() + slack {
                    bad(format!("seam {si} sample {k}: {name} is not the closest point of panel {pid} to the curve point"));
                }
            }
            let div = (pi - pj).length() / mm;
            let kink = angle_deg(ni, nj);
            out.kink_deg[si].push(kink);
            let [dev_c, dev_i, dev_j] = [c, pi, pj].map(|x| problem.surface.distance(x) / mm);
            let dev = dev_c.max(dev_i).max(dev_j);
            for (pid, d) in [(s.panels[0], dev_i), (s.panels[1], dev_j)] {
                let o = &mut listed_max[pid];
                o.divergence = o.divergence.max(div);
                o.deviation = o.deviation.max(d);
                if !s.sharp {
                    o.kink = o.kink.max(kink);
                }
            }
            let (limit, div_tol, dev_tol) = (problem.kink_limit(e, at(k)), problem.divergence_limit_mm(e, at(k)), problem.deviation_limit_mm(e, at(k)));
            out.max_divergence_mm = out.max_divergence_mm.max(div);
            out.max_deviation_mm = out.max_deviation_mm.max(dev);
            if !s.sharp {
                out.max_kink_deg = out.max_kink_deg.max(kink);
            }
            if div > div_tol + tiny || (!s.sharp && kink > limit + tiny) || dev > dev_tol + tiny {
                out.violations += 1;
            }
        }
    }
    // Interior points.
    if report.interior_points.len() != nseg {
        bad(format!("report has {} interior point lists, expected {nseg}", report.interior_points.len()));
    }
    for (i, pts) in report.interior_points.iter().enumerate().take(nseg) {
        let dev_tol = problem.segment_deviation_limit_mm(report.panels[i].segment);
        if report.panels[i].deviation_limit_mm.is_some_and(|l| !close(l, dev_tol)) {
            bad(format!("panel {i}: deviation_limit_mm differs from the margin the inputs give ({dev_tol} mm)"));
        }
        if pts.len() < 9 {
            bad(format!("panel {i}: only {} interior points (at least 9)", pts.len()));
        }
        for &p in pts {
            let p = v(p);
            let (d, _, _) = panel_at(i, p);
            if d > on_tol {
                bad(format!("panel {i}: interior point {p:?} is {:.3e} m off the panel", d / unit_m));
            }
            let dev = problem.surface.distance(p) / mm;
            out.max_deviation_mm = out.max_deviation_mm.max(dev);
            listed_max[i].deviation = listed_max[i].deviation.max(dev);
            if dev > dev_tol + tiny {
                out.violations += 1;
            }
        }
    }
    for (i, o) in listed_max.iter().enumerate() {
        for p in panel_disagreements(problem, report, i, o) {
            bad(p);
        }
    }
    // Cost.
    let t = &report.cost_table;
    out.total_cost = report.molds.iter().filter(|m| m.panel_count > 0).map(|m| t.mold_cost.get(&m.kind).copied().unwrap_or(f64::NAN)).sum::<f64>()
        + report.panels.iter().map(|p| t.panel_cost.get(&p.kind).copied().unwrap_or(f64::NAN)).sum::<f64>();
    if !close(out.total_cost, report.total_cost) {
        bad(format!("total_cost {} but the molds and panels cost {}", report.total_cost, out.total_cost));
    }
    for (name, a, b) in [
        ("max_divergence_mm", report.summary.max_divergence_mm, out.max_divergence_mm),
        ("max_kink_deg", report.summary.max_kink_deg, out.max_kink_deg),
    ] {
        if (a - b).abs() > 1e-4 * (1.0 + b.abs()) {
            bad(format!("summary.{name} is {a} but the geometry gives {b}"));
        }
    }
    for (name, source, n) in [("marked", SharpSource::Marked, report.summary.sharp_seams_marked), ("auto", SharpSource::Auto, report.summary.sharp_seams_auto)] {
        let seams = sharp_seam_count(&report.seams, source);
        if seams != n {
            bad(format!("summary.sharp_seams_{name} is {n} but {seams} seam(s) have sharp_source \"{name}\""));
        }
    }
    if report.valid != (out.violations == 0) {
        bad(format!("report says valid = {} but {} sample(s) violate the thresholds", report.valid, out.violations));
    }
    out
}
