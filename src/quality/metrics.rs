//! Quality measures (SPEC section 4): divergence, kink angle and deviation per seam sample,
//! per panel and overall, and validity against the thresholds (each seam sample against its
//! own limits when they are adaptive; interior points against their segment's margin).

use glam::DVec3;
use crate::math as m;

use crate::geom::sampling::normal_on_side_within;
use crate::geom::SharpSource;
use crate::molds::MoldType;
use crate::problem::Problem;
use crate::solution::{mesh_area, Paneling};

/// Fan resolution of the panel meshes used for areas and exports.
pub const MESH_RESOLUTION: usize = 4;

#[derive(Debug, Clone)]
pub struct SeamEval {
    pub edge: usize,
    pub vertices: [u32; 2],
    pub panels: [usize; 2],
    pub sharp: Option<SharpSource>,
    pub curve_points: Vec<DVec3>,
    pub points_i: Vec<DVec3>,
    pub points_j: Vec<DVec3>,
    pub divergence_mm: Vec<f64>,
    pub kink_deg: Vec<f64>,
    pub kink_limit_deg: Vec<f64>,
    pub divergence_limit_mm: Vec<f64>,
    pub deviation_limit_mm: Vec<f64>,
}

#[derive(Debug, Clone, Default)]
pub struct PanelEval {
    pub max_divergence_mm: f64,
    pub max_kink_deg: f64,
    pub max_deviation_mm: f64,
    pub interior_points: Vec<DVec3>,
}

#[derive(Debug, Clone, Default)]
pub struct Evaluation {
    pub seams: Vec<SeamEval>,
    pub panels: Vec<PanelEval>,
    pub max_divergence_mm: f64,
    pub max_kink_deg: f64,
    pub max_kink_sharp_deg: f64,
    pub max_deviation_mm: f64,
    pub violations: usize,
    /// Per panel: takes part in at least one violation.
    pub bad_panels: Vec<bool>,
    /// Seams where every custom panel pair kinks: F itself is not smooth there.
    pub surface_kinks: Vec<(usize, f64)>,
}

impl Evaluation {
    pub fn valid(&self) -> bool {
        self.violations == 0
    }
}

/// Angle in degrees between unit vectors.
pub fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    // atan2 of |a×b| and a·b is accurate for tiny angles.
    m::atan2(a.cross(b).length(), a.dot(b)).to_degrees()
}

/// Closest point of seam `e`'s curve point `c` on panel `i` and the panel's normal there. For a
/// custom panel (SPEC section 2) that is the closest point of c on F *within the panel's
/// segment*, with F's normal on the segment's side: F's closest point may lie past the seam,
/// inside the neighbour's triangles (on a coarse F whose edges are the seams, by up to a tenth
/// of the curve network's displacement), where its normal would be the neighbour's.
pub fn seam_project(problem: &Problem, sol: &Paneling, i: usize, e: usize, c: DVec3) -> (DVec3, DVec3) {
    if sol.panel_kind(i) != MoldType::Custom {
        return sol.project(problem, i, c);
    }
    custom_seam_point(problem, sol.panels[i].segment, e, c)
}

/// The closest point of `c` on F on segment `f`'s side of seam `e` — the side of the plane
/// through the seam's chord along F's normal where the segment's centre lies — and F's normal
/// there seen from the segment. Where F's closest point is past that plane, the point is moved
/// back onto the plane and onto F (a few fixed-point steps; each lands closer, by the square
/// of the angle between F and the plane's normal).
pub fn custom_seam_point(problem: &Problem, f: usize, e: usize, c: DVec3) -> (DVec3, DVec3) {
    let surface = &problem.surface;
    let centre = problem.segments[f].fan.centre;
    let h = surface.closest(c);
    let [a, b] = problem.layout.edges[e].vertices.map(|v| problem.layout.vertices[v as usize]);
    let m = (b - a).cross(h.normal).normalize_or_zero();
    let m = if m.dot(centre - a) < 0.0 { -m } else { m };
    let mut p = h.point;
    for _ in 0..6 {
        let past = m.dot(p - a);
        if past >= 0.0 || m == DVec3::ZERO {
            break;
        }
        p = surface.closest(p - m * past).point;
    }
    (p, normal_on_side_within(surface, p, centre, 0.0))
}

/// Rounding allowance of every threshold comparison (mm or degrees).
const TINY: f64 = 1e-9;

/// The distance from F (model units) of `c`, curve point `k` of edge `e` as a paneling has it.
/// Where the curve network leaves it as sampled, the problem measured it already (the same
/// query, so the same value).
fn curve_point_distance(problem: &Problem, e: usize, k: usize, c: DVec3) -> f64 {
    let site = &problem.edges[e];
    let unmoved = c.to_array().map(f64::to_bits) == site.curve_points[k].to_array().map(f64::to_bits);
    if unmoved { site.sags[k] } else { problem.surface.distance(c) }
}

/// The deviation (mm) of panel `i`'s point at curve point `k` of boundary edge `e` (the layout's
/// rim), its search started from the curve point's distance plus the point's offset from it.
fn rim_deviation_mm(problem: &Problem, sol: &Paneling, i: usize, e: usize, k: usize) -> f64 {
    let c = sol.curve_point(problem, e, k);
    let (p, _) = sol.project(problem, i, c);
    problem.surface.distance_below(p, curve_point_distance(problem, e, k, c) + (p - c).length()) / problem.mm()
}

/// Each interior point `p` of a panel with its offset from the segment's sample it comes from
/// and that sample's distance from F (model units).
fn pe_points<'a>(points: &'a [DVec3], samples: &'a [DVec3], off_f: &'a [f64]) -> impl Iterator<Item = (DVec3, f64, f64)> + 'a {
    points.iter().zip(samples).zip(off_f).map(|((&p, &q), &off)| (p, (p - q).length(), off))
}

/// Seam sample `k` of seam `e` (between panels `fi` and `fj`), measured as the report takes it.
#[derive(Clone, Copy)]
struct SampleMeasure {
    c: DVec3,
    pi: DVec3,
    pj: DVec3,
    div: f64,
    kink: f64,
    /// Deviation (mm) of the curve point and of each panel's point; a panel point's is 0 where
    /// it was not measured ([`SampleMeasure::measure_panels`]: it is then below its limit and
    /// below the panel's largest).
    dev: [f64; 3],
    /// The curve point's distance to F (model units).
    dist_c: f64,
    kink_limit: f64,
    div_tol: f64,
    dev_tol: f64,
    /// A kink over its limit on an unmarked seam.
    bad_kink: bool,
}

impl SampleMeasure {
    /// The sample's points, normals and the curve point's deviation; the panel points'
    /// deviations follow in [`SampleMeasure::measure_panels`].
    fn placed(problem: &Problem, sol: &Paneling, e: usize, k: usize, fi: usize, fj: usize) -> Self {
        let mm = problem.mm();
        let c = sol.curve_point(problem, e, k);
        let (pi, ni) = seam_project(problem, sol, fi, e, c);
        let (pj, nj) = seam_project(problem, sol, fj, e, c);
        let kink = angle_deg(ni, nj);
        let kink_limit = problem.kink_limit(e, k);
        let dist_c = curve_point_distance(problem, e, k, c);
        SampleMeasure {
            c,
            pi,
            pj,
            div: (pi - pj).length() / mm,
            kink,
            dev: [dist_c / mm, 0.0, 0.0],
            dist_c,
            kink_limit,
            div_tol: problem.divergence_limit_mm(e, k),
            dev_tol: problem.deviation_limit_mm(e, k),
            bad_kink: problem.layout.edges[e].sharp.is_none() && kink > kink_limit + TINY,
        }
    }

    /// The least deviation (mm) the panel point on side `side` (0: `pi`, 1: `pj`) can have:
    /// F is within the curve point's distance of the curve point, so the panel point is at
    /// least its offset from the curve point less that distance from F.
    fn floor(&self, problem: &Problem, side: usize) -> f64 {
        let p = if side == 0 { self.pi } else { self.pj };
        ((p - self.c).length() - self.dist_c) / problem.mm()
    }

    /// Measures each panel point's deviation, except where no value it can have changes a
    /// verdict or a maximum: at most its offset from the curve point plus the curve point's
    /// distance from F, that bound under the limit and below `floor` of its panel — the
    /// largest [`SampleMeasure::floor`] of the panel's seam samples. The sample with that
    /// floor is measured (its bound is at least its floor), and its deviation is at least the
    /// floor, so the panel's largest deviation, and every verdict, are those of measuring all.
    fn measure_panels(mut self, problem: &Problem, floor: [f64; 2]) -> Self {
        let mm = problem.mm();
        for (side, p) in [self.pi, self.pj].into_iter().enumerate() {
            let bound = self.dist_c + (p - self.c).length();
            let bound_mm = bound / mm;
            self.dev[1 + side] = if bound_mm <= self.dev_tol && bound_mm + TINY <= floor[side] {
                0.0
            } else {
                problem.surface.distance_below(p, bound) / mm
            };
        }
        self
    }

    /// Whether it fails a criterion: divergence, kink (not on sharp seams), or the deviation
    /// of the curve point or either panel point — what [`evaluate`] counts as a violation.
    fn violates(&self) -> bool {
        self.div > self.div_tol + TINY || self.bad_kink || self.dev[0].max(self.dev[1]).max(self.dev[2]) > self.dev_tol + TINY
    }
}

/// Whether panel `i` takes part in a violation ([`Evaluation::bad_panels`]) with its
/// neighbours as they stand: its seam samples, interior points and boundary samples. The
/// guarantee's per-panel test, a fraction of a full [`evaluate`].
pub fn panel_violates(problem: &Problem, sol: &Paneling, i: usize) -> bool {
    let mm = problem.mm();
    let f = sol.panels[i].segment;
    for &e in &problem.layout.face_edges[f] {
        let e = e as usize;
        let edge = &problem.layout.edges[e];
        for k in 0..problem.edges[e].curve_points.len() {
            let bad = if edge.is_seam() {
                seam_sample_violates(problem, sol, e, k, edge.faces[0] as usize, edge.faces[1] as usize)
            } else {
                rim_deviation_mm(problem, sol, i, e, k) > problem.deviation_limit_mm(e, k) + TINY
            };
            if bad {
                return true;
            }
        }
    }
    let seg = &problem.segments[f];
    let dev_tol = problem.segment_deviation_limit_mm(f);
    // An interior sample q is `off_f` from F, so its panel point's distance to F is at most
    // |p − q| + off_f: F is searched only where that bound is over the margin.
    seg.points[..seg.interior].iter().zip(&seg.off_f).any(|(&q, off)| {
        let p = sol.project(problem, i, q).0;
        let bound = (p - q).length() + off;
        bound / mm > dev_tol + TINY && problem.surface.distance_below(p, bound) / mm > dev_tol + TINY
    })
}

/// [`SampleMeasure::violates`] without measuring what cannot decide it: divergence and kink
/// first, then the curve point's deviation, and each panel point's only where the bound
/// `dev(c) + |p − c|` is over the margin.
fn seam_sample_violates(problem: &Problem, sol: &Paneling, e: usize, k: usize, fi: usize, fj: usize) -> bool {
    let mm = problem.mm();
    let c = sol.curve_point(problem, e, k);
    let (pi, ni) = seam_project(problem, sol, fi, e, c);
    let (pj, nj) = seam_project(problem, sol, fj, e, c);
    if (pi - pj).length() / mm > problem.divergence_limit_mm(e, k) + TINY {
        return true;
    }
    if problem.layout.edges[e].sharp.is_none() && angle_deg(ni, nj) > problem.kink_limit(e, k) + TINY {
        return true;
    }
    let tol = problem.deviation_limit_mm(e, k) + TINY;
    let dist_c = curve_point_distance(problem, e, k, c);
    let dev_c = dist_c / mm;
    dev_c > tol || [pi, pj].iter().any(|&p| dev_c + (p - c).length() / mm > tol && problem.surface.distance_below(p, dist_c + (p - c).length()) / mm > tol)
}

/// The area (m²) of a panel whose mesh (at [`MESH_RESOLUTION`]) is `verts`, `tris`: the
/// report's panel area.
pub fn mesh_area_m2(problem: &Problem, verts: &[DVec3], tris: &[[u32; 3]]) -> f64 {
    mesh_area(verts, tris) * problem.metres_per_unit * problem.metres_per_unit
}

/// Every panel's area (m², in panel order, `par`): for a report of a paneling whose meshes are
/// not made otherwise. An evaluation leaves the areas out — the report of a solve takes them
/// from the meshes it makes anyway, and the solver's evaluations (two to four a solve, and the
/// frontier's take-over) have no use for them.
pub fn panel_areas_m2(problem: &Problem, sol: &Paneling) -> Vec<f64> {
    crate::par::map_range(0..sol.panels.len(), |i| {
        let (v, t) = sol.panel_mesh(problem, i, MESH_RESOLUTION);
        mesh_area_m2(problem, &v, &t)
    })
}

/// Evaluates a solution: every seam sample, every panel's interior points.
pub fn evaluate(problem: &Problem, sol: &Paneling) -> Evaluation {
    let mm = problem.mm();
    let np = sol.panels.len();
    let mut panels = vec![PanelEval::default(); np];
    let mut ev = Evaluation::default();
    let mut violations = 0usize;
    let mut bad_panels = vec![false; np];
    // Every seam sample measured in parallel (`par`, in seam order), then gathered in order.
    let seams: Vec<(usize, &crate::geom::layout::Edge)> = problem.layout.seams().collect();
    let placed = crate::par::map(&seams, |&(e, edge)| {
        let (fi, fj) = (edge.faces[0] as usize, edge.faces[1] as usize);
        (0..problem.edges[e].curve_points.len()).map(|k| SampleMeasure::placed(problem, sol, e, k, fi, fj)).collect::<Vec<_>>()
    });
    // Per panel, the least its largest seam-sample deviation can be (see `measure_panels`).
    let mut floor = vec![f64::NEG_INFINITY; np];
    for ((_, edge), measures) in seams.iter().zip(&placed) {
        for m in measures {
            for side in 0..2 {
                let f = &mut floor[edge.faces[side] as usize];
                *f = f.max(m.floor(problem, side));
            }
        }
    }
    let measured = crate::par::map_range(0..seams.len(), |s| {
        let faces = [0, 1].map(|side| floor[seams[s].1.faces[side] as usize]);
        placed[s].iter().map(|m| m.measure_panels(problem, faces)).collect::<Vec<_>>()
    });
    for (&(e, edge), measures) in seams.iter().zip(measured) {
        let (fi, fj) = (edge.faces[0] as usize, edge.faces[1] as usize);
        let n = measures.len();
        let mut s = SeamEval {
            edge: e,
            vertices: edge.vertices,
            panels: [fi, fj],
            sharp: edge.sharp,
            curve_points: Vec::with_capacity(n),
            points_i: Vec::with_capacity(n),
            points_j: Vec::with_capacity(n),
            divergence_mm: Vec::with_capacity(n),
            kink_deg: Vec::with_capacity(n),
            kink_limit_deg: Vec::with_capacity(n),
            divergence_limit_mm: Vec::with_capacity(n),
            deviation_limit_mm: Vec::with_capacity(n),
        };
        let custom_pair = sol.panel_kind(fi) == MoldType::Custom && sol.panel_kind(fj) == MoldType::Custom;
        let mut worst_custom_kink: f64 = 0.0;
        for sm in measures {
            let SampleMeasure { c, pi, pj, div, kink, dev: [dev_c, dev_i, dev_j], kink_limit: limit, div_tol, dev_tol, bad_kink, .. } = sm;
            if sm.violates() {
                violations += 1;
                bad_panels[fi] = true;
                bad_panels[fj] = true;
            }
            if custom_pair && bad_kink {
                worst_custom_kink = worst_custom_kink.max(kink);
            }
            for (p, dev) in [(fi, dev_i), (fj, dev_j)] {
                let pe = &mut panels[p];
                pe.max_divergence_mm = pe.max_divergence_mm.max(div);
                pe.max_deviation_mm = pe.max_deviation_mm.max(dev);
                if edge.sharp.is_none() {
                    pe.max_kink_deg = pe.max_kink_deg.max(kink);
                }
            }
            ev.max_divergence_mm = ev.max_divergence_mm.max(div);
            ev.max_deviation_mm = ev.max_deviation_mm.max(dev_c).max(dev_i).max(dev_j);
            if edge.sharp.is_none() {
                ev.max_kink_deg = ev.max_kink_deg.max(kink);
            } else {
                ev.max_kink_sharp_deg = ev.max_kink_sharp_deg.max(kink);
            }
            s.curve_points.push(c);
            s.points_i.push(pi);
            s.points_j.push(pj);
            s.divergence_mm.push(div);
            s.kink_deg.push(kink);
            s.kink_limit_deg.push(limit);
            s.divergence_limit_mm.push(div_tol);
            s.deviation_limit_mm.push(dev_tol);
        }
        if worst_custom_kink > 0.0 {
            ev.surface_kinks.push((e, worst_custom_kink));
        }
        ev.seams.push(s);
    }
    // Boundary edges and interiors: deviation only; panels in parallel (`par`), gathered in
    // panel order.
    let per_panel = crate::par::map_range(0..np, |i| {
        let mut pe = panels[i].clone();
        let mut violations = 0usize;
        let mut bad = false;
        let seg = &problem.segments[sol.panels[i].segment];
        let dev_tol = problem.segment_deviation_limit_mm(sol.panels[i].segment);
        pe.interior_points = seg.points[..seg.interior].iter().map(|&q| sol.project(problem, i, q).0).collect();
        // q is `off` from F, so p's deviation is at least |p − q| − off and at most |p − q| +
        // off. The largest of the lower bounds is one the panel's largest deviation reaches
        // (the point it comes from is measured: its upper bound is above it), so where a
        // point's upper bound is below that or the seams' largest, and under the limit, it can
        // change neither the panel's maximum nor the verdict, and F is not searched.
        let interior = || pe_points(&pe.interior_points, &seg.points[..seg.interior], &seg.off_f);
        let floor = interior().map(|(_, reach, off)| (reach - off) / mm).fold(pe.max_deviation_mm, f64::max);
        for (p, reach, off) in interior() {
            let bound = (reach + off) / mm;
            if bound + TINY <= floor.max(pe.max_deviation_mm) && bound <= dev_tol {
                continue;
            }
            let dev = problem.surface.distance_below(p, reach + off) / mm;
            if dev > dev_tol + TINY {
                violations += 1;
                bad = true;
            }
            pe.max_deviation_mm = pe.max_deviation_mm.max(dev);
        }
        for &e in &problem.layout.face_edges[sol.panels[i].segment] {
            if problem.layout.edges[e as usize].is_seam() {
                continue;
            }
            for k in 0..problem.edges[e as usize].curve_points.len() {
                let dev = rim_deviation_mm(problem, sol, i, e as usize, k);
                let dev_tol = problem.deviation_limit_mm(e as usize, k);
                if dev > dev_tol + TINY {
                    violations += 1;
                    bad = true;
                }
                pe.max_deviation_mm = pe.max_deviation_mm.max(dev);
            }
        }
        (pe, violations, bad)
    });
    for (i, (pe, v, bad)) in per_panel.into_iter().enumerate() {
        ev.max_deviation_mm = ev.max_deviation_mm.max(pe.max_deviation_mm);
        violations += v;
        bad_panels[i] |= bad;
        panels[i] = pe;
    }
    ev.panels = panels;
    ev.violations = violations;
    ev.bad_panels = bad_panels;
    ev
}
