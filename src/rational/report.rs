//! Rationalisations as ordinary solutions (SPEC section 6): the optimised mesh becomes the
//! layout of a new problem, every quad a planar panel on the one plane mold, and the curve
//! network the mesh's own edges, so `paneling check`, the stats table, the histograms and the
//! viewer work unchanged.
//!
//! Curve point k of an edge is its chord point at k/(n−1) from the edge's first vertex, moved
//! onto the common line of the two panels' planes (by at most the planarity residual, ~1e-8 of
//! the quad size). Both panels contain it, so the closest point of either panel to a curve point
//! is the point itself and the divergence is 0 by construction; the kink is the dihedral angle
//! between the two planes.

use std::collections::BTreeMap;

use glam::{DMat3, DVec3};

use super::lm::optimize_pq;
use super::{PqOptions, PqResult};
use crate::clock::Stopwatch;
use crate::geom::layout::polygon_area_vector;
use crate::io::error::{Error, ErrorKind, InputError};
use crate::io::project::Project;
use crate::molds::{MoldType, Motion, Shape};
use crate::problem::Problem;
use crate::solution::{Mold, Panel, Paneling};
use crate::quality::metrics::angle_deg;
use crate::solve::{finish, Solution};

/// The project with its layout vertices replaced by optimised ones (same faces).
pub fn rationalised_project(project: &Project, vertices: &[DVec3]) -> Project {
    let mut p = project.clone();
    p.layout.vertices = vertices.iter().map(|v| v.to_array()).collect();
    p
}

/// The plane through a (nearly) planar polygon: unit normal toward F's front side and a point.
fn face_plane(problem: &Problem, f: usize) -> (DVec3, DVec3) {
    let pts = problem.layout.face_points(f);
    let c = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
    let mut n = if pts.len() == 4 { (pts[2] - pts[0]).cross(pts[3] - pts[1]) } else { DVec3::ZERO };
    if !(n.length() > 0.0) || !n.is_finite() {
        n = polygon_area_vector(&pts);
    }
    let mut n = n.normalize_or_zero();
    if n == DVec3::ZERO {
        n = problem.surface.closest(c).normal;
    }
    // Orient to F's front side (F winds counter-clockwise seen from the front).
    let front = problem.surface.closest(c).normal;
    if n.dot(front) < 0.0 {
        n = -n;
    }
    (n, c)
}

/// The point nearest to `c` on all the (one or two) planes `n·x = d`.
fn onto_planes(c: DVec3, planes: &[(DVec3, f64)]) -> DVec3 {
    match planes {
        [(n, d)] => c - *n * (n.dot(c) - d),
        [(n1, d1), (n2, d2)] => {
            // x = c + α n1 + β n2 on both planes: [1 g; g 1] [α β]ᵀ = [r1 r2]ᵀ.
            let g = n1.dot(*n2);
            let det = 1.0 - g * g;
            let (r1, r2) = (d1 - n1.dot(c), d2 - n2.dot(c));
            if det > 1e-12 {
                c + *n1 * ((r1 - g * r2) / det) + *n2 * ((r2 - g * r1) / det)
            } else {
                // (Nearly) parallel planes: onto the first, then the second.
                let x = c + *n1 * r1;
                x - *n2 * (n2.dot(x) - d2)
            }
        }
        _ => c,
    }
}

/// The paneling of a planar-quad layout: one plane mold, one planar panel per face (motion:
/// z axis the face's plane normal, translation the corners' centroid), and explicit curve
/// points on the mesh edges.
pub fn planar_paneling(problem: &Problem) -> Paneling {
    let panels: Vec<Panel> = (0..problem.layout.faces.len())
        .map(|f| {
            let (n, c) = face_plane(problem, f);
            let pts = problem.layout.face_points(f);
            let e = pts[1] - pts[0];
            let mut x = (e - n * e.dot(n)).normalize_or_zero();
            if x == DVec3::ZERO {
                x = n.any_orthonormal_vector();
            }
            let y = n.cross(x);
            Panel { segment: f, mold: 0, motion: Motion::new(DMat3::from_cols(x, y, n), c) }
        })
        .collect();
    // Chord samples of every edge, moved onto the common line of its panels' planes (by at
    // most the planarity residual): the closest point of either panel is then the curve point
    // itself, to rounding, and the divergence is exactly 0.
    let planes: Vec<(DVec3, f64)> = panels.iter().map(|p: &Panel| (p.motion.rotation.z_axis, p.motion.rotation.z_axis.dot(p.motion.translation))).collect();
    let curve_points = problem
        .layout
        .edges
        .iter()
        .enumerate()
        .map(|(e, edge)| {
            let [a, b] = edge.vertices.map(|i| problem.layout.vertices[i as usize]);
            let n = problem.edges[e].curve_points.len();
            let on: Vec<(DVec3, f64)> = edge.faces.iter().map(|&f| planes[f as usize]).collect();
            (0..n).map(|k| onto_planes(a.lerp(b, if n > 1 { k as f64 / (n - 1) as f64 } else { 0.5 }), &on)).collect()
        })
        .collect();
    Paneling {
        molds: vec![Mold { shape: Shape::new(MoldType::Plane, &[]) }],
        panels,
        offsets: problem.edges.iter().map(|e| vec![0.0; e.curve_points.len()]).collect(),
        curve_points: Some(curve_points),
    }
}

/// Optimises the project's quad layout to a PQ mesh (conical with `conical`) and reports it.
pub fn pq_solution(project: &Project, conical: bool) -> Result<(Solution, PqResult), Error> {
    pq_solution_with(project, &PqOptions { conical, ..PqOptions::default() })
}

/// [`pq_solution`] with explicit options.
pub fn pq_solution_with(project: &Project, opts: &PqOptions) -> Result<(Solution, PqResult), Error> {
    let clock = Stopwatch::start();
    let mut seconds = BTreeMap::new();
    let t = Stopwatch::start();
    let problem = Problem::from_project(project)?;
    seconds.insert("load".into(), t.seconds());
    let t = Stopwatch::start();
    let res = optimize_pq(&problem, opts)?;
    seconds.insert("optimize".into(), t.seconds());
    report_rational(project, res, opts, if opts.conical { "pq --conical" } else { "pq" }, clock, seconds)
}

/// The report of an optimised mesh `res` of `project`'s layout. The optimisation may have
/// moved vertices farther from F than the deviation margin (planarity and the margin cannot
/// always both hold): the problem of the moved mesh is built without the input's vertex test
/// ([`Problem::from_moved_layout`]), the report measures the deviation (`valid: false` where it
/// is over the margin) and a message says what the method reached. Fails, naming `method`, only
/// where no report can be made.
fn report_rational(project: &Project, mut res: PqResult, opts: &PqOptions, method: &str, clock: Stopwatch, mut seconds: BTreeMap<String, f64>) -> Result<(Solution, PqResult), Error> {
    let t = Stopwatch::start();
    let rp = rationalised_project(project, &res.vertices);
    let problem = Problem::from_moved_layout(&rp).map_err(|e| method_error(method, &e))?;
    *seconds.entry("load".into()).or_insert(0.0) += t.seconds();
    let t = Stopwatch::start();
    let paneling = planar_paneling(&problem);
    let mut sol = finish(&problem, &paneling, &mut seconds, clock);
    sol.report.seconds.insert("verify".into(), t.seconds());
    if let Some(m) = reached_message(method, &res, opts, &sol, &problem) {
        sol.report.messages.push(m);
    }
    res.project = Some(rp);
    Ok((sol, res))
}

/// An error of a rationalisation's own mesh (not of the user's input), naming the method.
fn method_error(method: &str, e: &Error) -> Error {
    let reason = match e {
        Error::Input(i) => i.message.clone(),
        other => other.to_string(),
    };
    Error::Input(InputError::file(format!("baseline --method {method}"), ErrorKind::Degenerate,
        format!("no report of the optimised mesh can be made: {reason}")))
}

/// Where the optimised mesh is not planar to its target or leaves the deviation margin: what
/// it reached, as a report message.
fn reached_message(method: &str, res: &PqResult, opts: &PqOptions, sol: &Solution, problem: &Problem) -> Option<String> {
    let r = &sol.report;
    let margin = problem.thresholds.deviation_mm;
    // The planarity target with the rounding of a converged mesh (the optimisation stops at
    // its tolerance, a mesh that is planar to rounding stays far under 100 times it).
    let planar = res.planarity_rel_max <= opts.planarity_tol.max(1e-12) * 100.0;
    let near = r.summary.max_deviation_mm <= margin * (1.0 + 1e-9);
    let conical = !opts.conical || res.conical_max <= opts.conical_tol.max(1e-12) * 100.0;
    if planar && near && conical {
        return None;
    }
    let mm = problem.mm();
    let what = if opts.conical { "planarity, the conical condition and the deviation margin cannot all" } else { "planarity and the deviation margin cannot both" };
    Some(format!(
        "{method}: {what} hold on this layout; the rationalisation reached a planarity of {:.1e} of the quad size (target {:.0e}){}, moved vertices by up to {:.1} mm, and its panels lie up to {:.1} mm from the surface (margin {margin} mm){}",
        res.planarity_rel_max,
        opts.planarity_tol,
        if opts.conical { format!(", a conical residual of {:.1e} rad", res.conical_max) } else { String::new() },
        res.max_move / mm,
        r.summary.max_deviation_mm,
        if r.valid { String::new() } else { format!(": {} sample(s) over the margin, so the paneling is not valid", r.summary.violations) },
    ))
}

/// Developable strips (Pottmann et al. 2008): the layout is first optimised to a PQ mesh, that
/// mesh is refined `k` times in one direction (2^k strips per quad, see
/// [`super::refine_strips`]; the new vertices start on the coarse edges, so every quad starts
/// planar) and optimised again with fairness on the positions (`fair_absolute`), so the refined
/// polylines become smooth curves instead of keeping the coarse mesh's kinks. `PqResult::strips` lists each strip's panels in chain order;
/// `iterations` counts both optimisations and `max_move` is the larger of their movements.
pub fn strips_solution(project: &Project, k: usize) -> Result<(Solution, PqResult), Error> {
    strips_solution_with(project, k, None, &PqOptions::default())
}

/// [`strips_solution`] along a chosen edge family (see [`super::refine_strips_along`]).
pub fn strips_solution_with(project: &Project, k: usize, family: Option<u8>, opts: &PqOptions) -> Result<(Solution, PqResult), Error> {
    let clock = Stopwatch::start();
    let mut seconds = BTreeMap::new();
    let t = Stopwatch::start();
    let coarse = optimize_pq(&Problem::from_project(project)?, opts)?;
    seconds.insert("coarse".into(), t.seconds());
    let t = Stopwatch::start();
    // New vertices on the coarse PQ mesh's edges: every refined quad starts planar (it lies in
    // its coarse quad); the second optimisation pulls them to F and smooths the polylines.
    let (refined, strips) = super::strips::refine(&rationalised_project(project, &coarse.vertices), k, family, false)?;
    seconds.insert("refine".into(), t.seconds());
    let fine = PqOptions { fair_absolute: true, ..opts.clone() };
    let t = Stopwatch::start();
    // The refined mesh is the coarse optimisation's, which may have left the margin.
    let problem = Problem::from_moved_layout(&refined).map_err(|e| method_error("strips", &e))?;
    seconds.insert("load".into(), t.seconds());
    let t = Stopwatch::start();
    let mut res = optimize_pq(&problem, &fine).map_err(|e| method_error("strips", &e))?;
    seconds.insert("optimize".into(), t.seconds());
    res.strips = strips;
    res.iterations += coarse.iterations;
    res.max_move = res.max_move.max(coarse.max_move);
    report_rational(&refined, res, &fine, "strips", clock, seconds)
}

/// The largest kink (degrees) between panels of the same strip, and across strips.
pub fn strip_kinks(sol: &Solution, strips: &[Vec<usize>]) -> (f64, f64) {
    let mut of = vec![usize::MAX; sol.report.panels.len()];
    for (s, strip) in strips.iter().enumerate() {
        for &f in strip {
            if f < of.len() {
                of[f] = s;
            }
        }
    }
    let (mut within, mut across) = (0.0f64, 0.0f64);
    for seam in &sol.report.seams {
        if seam.sharp {
            continue;
        }
        let [i, j] = seam.panels;
        let (ni, nj) = (panel_normal(sol, i), panel_normal(sol, j));
        let kink = angle_deg(ni, nj);
        if of[i] == of[j] {
            within = within.max(kink);
        } else {
            across = across.max(kink);
        }
    }
    (within, across)
}

fn panel_normal(sol: &Solution, i: usize) -> DVec3 {
    let r = sol.report.panels[i].rotation;
    DVec3::new(r[0][2], r[1][2], r[2][2])
}
