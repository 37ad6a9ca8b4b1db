//! The continuous step on exact surfaces: shared mold parameters move toward the surface,
//! the curve network's displacement closes the gap between kinked panels within its bound,
//! fair and connected at the layout vertices; the polish keeps validity and cost; a solve
//! with it is deterministic.

use paneling::analytic;
use paneling::io::project::Project;
use paneling::molds::{register, MoldType, Shape};
use paneling::problem::Problem;
use paneling::quality::metrics::evaluate;
use paneling::solution::{Mold, Panel, Paneling};
use paneling::solve::candidates::samples;
use paneling::solve::continuous::{optimise, polish, worst_ratio, ContinuousSettings};
use paneling::solve::{solve, Method, NoProgress, Options};

/// Every segment registered to the one mold `shape`.
fn registered(problem: &Problem, shape: &Shape) -> Paneling {
    let panels = (0..problem.segments.len())
        .map(|f| Panel { segment: f, mold: 0, motion: register(shape, &samples(problem, f), None).expect("registration").motion })
        .collect();
    Paneling { molds: vec![Mold { shape: shape.clone() }], panels, offsets: problem.edges.iter().map(|e| vec![0.0; e.curve_points.len()]).collect(), curve_points: None }
}

#[test]
fn a_shared_cylinder_radius_moves_toward_the_surface() {
    // A tight deviation margin: panels that meet each other but drift off F as a whole (one
    // cylinder of radius 8.3) would pay for it.
    let mut project = analytic::cylinder(8.0, 1.5, 8.0, 4, 3);
    project.thresholds.deviation_mm = 5.0;
    let problem = Problem::from_project(&project).unwrap();
    let mut p = registered(&problem, &Shape::new(MoldType::Cylinder, &[8.3]));
    let before = evaluate(&problem, &p);
    let off = ContinuousSettings { offsets: false, iterations: 10, ..Default::default() };
    optimise(&problem, &mut p, &off, &mut NoProgress);
    let after = evaluate(&problem, &p);
    assert_eq!(p.molds.len(), 1);
    assert!(p.panels.iter().all(|q| q.mold == 0));
    let r = p.molds[0].shape.params[0];
    assert!((r - 8.0).abs() < 0.1 * 0.3, "radius {r}");
    assert!(after.max_divergence_mm < 0.5 * before.max_divergence_mm, "divergence {} → {}", before.max_divergence_mm, after.max_divergence_mm);
    assert!(after.max_kink_deg < 0.5 * before.max_kink_deg, "kink {} → {}", before.max_kink_deg, after.max_kink_deg);
    // Without shape unknowns the radius stays (and the seams stay worse).
    let mut q = registered(&problem, &Shape::new(MoldType::Cylinder, &[8.3]));
    optimise(&problem, &mut q, &ContinuousSettings { shapes: false, ..off }, &mut NoProgress);
    assert_eq!(q.molds[0].shape.params[0], 8.3);
    assert!(evaluate(&problem, &q).max_kink_deg > after.max_kink_deg);
}

/// Plane panels on a sphere of radius 8 m kink by 7° at every seam, and the seams (arcs)
/// bulge by about 16 mm from the planes' intersection lines: only the displacement of the
/// curve points toward those lines closes the gap there.
fn planes_on_a_sphere(deviation_mm: f64) -> (Problem, Paneling) {
    let mut project: Project = analytic::sphere_cap(8.0, 4.0, 4, 4);
    project.thresholds.deviation_mm = deviation_mm;
    project.thresholds.kink_deg = 10.0;
    let problem = Problem::from_project(&project).unwrap();
    let p = registered(&problem, &Shape::new(MoldType::Plane, &[]));
    (problem, p)
}

#[test]
fn the_displacement_lowers_divergence_and_is_fair_and_connected() {
    let (problem, p0) = planes_on_a_sphere(50.0);
    let mut fixed = p0.clone();
    let long = ContinuousSettings { iterations: 20, ..Default::default() };
    optimise(&problem, &mut fixed, &ContinuousSettings { offsets: false, ..long }, &mut NoProgress);
    let mut p = p0.clone();
    optimise(&problem, &mut p, &long, &mut NoProgress);
    let (a, b) = (evaluate(&problem, &fixed).max_divergence_mm, evaluate(&problem, &p).max_divergence_mm);
    assert!(b < 0.75 * a, "divergence with displacement {b} mm, without {a} mm");
    let mm = problem.mm();
    let mut largest: f64 = 0.0;
    for (e, o) in p.offsets.iter().enumerate() {
        for (k, v) in o.iter().enumerate() {
            assert!(v.abs() <= 0.9 * problem.deviation_limit(e, k) + 1e-12);
            largest = largest.max(v.abs());
        }
        // Fair: second differences well under the displacement itself.
        for k in 1..o.len() - 1 {
            assert!((o[k - 1] - 2.0 * o[k] + o[k + 1]).abs() < 0.2 * largest.max(mm), "edge {e}: {o:?}");
        }
    }
    assert!(largest > 9.0 * mm, "largest displacement {} mm", largest / mm);
    // One displacement per layout vertex, whichever edge ends there.
    for v in 0..problem.layout.vertices.len() {
        let at: Vec<f64> = problem.layout.edges.iter().enumerate().flat_map(|(e, edge)| {
            let last = p.offsets[e].len() - 1;
            edge.vertices.iter().zip([0, last]).filter(|(w, _)| **w as usize == v).map(|(_, k)| p.offsets[e][k]).collect::<Vec<_>>()
        }).collect();
        assert!(at.windows(2).all(|w| w[0] == w[1]), "vertex {v}: {at:?}");
    }
}

#[test]
fn the_displacement_stays_within_its_bound() {
    // A 10 mm margin allows 9 mm, short of what the seams take under a 50 mm margin (see
    // above: over 9 mm).
    let (problem, mut p) = planes_on_a_sphere(10.0);
    optimise(&problem, &mut p, &ContinuousSettings { iterations: 20, ..Default::default() }, &mut NoProgress);
    let bound = 0.9 * 10.0 * problem.mm();
    let largest = p.offsets.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(largest <= bound + 1e-12, "largest {largest}, bound {bound}");
    assert!(largest > 0.8 * bound, "largest {largest}, bound {bound}");
}

#[test]
fn polish_keeps_a_valid_paneling_valid_at_the_same_cost() {
    let problem = Problem::from_project(&analytic::cylinder(8.0, 1.5, 8.0, 6, 3)).unwrap();
    let p = registered(&problem, &Shape::new(MoldType::Cylinder, &[8.3]));
    let ev = evaluate(&problem, &p);
    assert!(ev.valid(), "{} violations", ev.violations);
    let (q, ev_q) = polish(&problem, &p, &ev, 0.3, &ContinuousSettings::default(), &mut NoProgress).expect("the polish gains");
    let ev2 = evaluate(&problem, &q);
    // The evaluation it returns is the polished paneling's (the solve re-uses it).
    assert_eq!(format!("{ev_q:?}"), format!("{ev2:?}"));
    assert!(ev2.valid());
    assert_eq!(q.cost(&problem), p.cost(&problem));
    assert!(worst_ratio(&ev2) < worst_ratio(&ev));
    // Nothing near the limits: nothing to polish.
    assert!(polish(&problem, &q, &ev2, 10.0, &ContinuousSettings::default(), &mut NoProgress).is_none());
}

#[test]
fn a_solve_with_the_continuous_step_is_deterministic() {
    // The Fig. 7 strip at a tight kink limit: its relaxed rounds run the continuous step.
    let mut p = analytic::arc_strip(25.0, 5.0, 12, 1.0, 2.0);
    p.types = vec!["cylinder".into()];
    p.thresholds.divergence_mm = 20.0;
    p.thresholds.kink_deg = 0.3;
    let run = || {
        let mut r = solve(&p, &Options { method: Method::Solve }, &mut NoProgress).expect("solve").report;
        r.seconds.clear();
        serde_json::to_string(&r).unwrap()
    };
    assert_eq!(run(), run());
}
