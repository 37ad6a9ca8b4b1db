//! Planar-quad meshes, conical meshes and developable strips: known answers on exact
//! surfaces, planarity and the conical condition after optimisation, reports that check.

use glam::DVec3;
use paneling::analytic;
use paneling::io::project::Project;
use paneling::problem::Problem;
use paneling::quality::check::check;
use paneling::rational::conical::{conical_residual, diagonal_distance};
use paneling::rational::mesh::vertex_fans;
use paneling::rational::{optimize_pq, pq_solution, refine_strips, strips_solution, PqOptions, PqResult};
use paneling::Error;

fn faces(p: &Project) -> Vec<[usize; 4]> {
    p.layout.faces.iter().map(|f| [f[0] as usize, f[1] as usize, f[2] as usize, f[3] as usize]).collect()
}

/// Relative planarity of every face, recomputed from the vertices.
fn planarity(p: &Project, x: &[DVec3]) -> f64 {
    faces(p)
        .iter()
        .map(|q| {
            let (r, _) = diagonal_distance(x[q[0]], x[q[1]], x[q[2]], x[q[3]]).unwrap();
            r.abs() / (0.5 * ((x[q[2]] - x[q[0]]).length() + (x[q[3]] - x[q[1]]).length()))
        })
        .fold(0.0, f64::max)
}

/// The conical residual at every interior valence-4 vertex, recomputed.
fn conical(p: &Project, x: &[DVec3]) -> (f64, usize) {
    let fans = vertex_fans(x.len(), &faces(p));
    let mut worst = 0.0f64;
    let mut count = 0;
    for (v, fan) in fans.iter().enumerate() {
        if fan.interior4() {
            worst = worst.max(conical_residual(x, v, fan).unwrap().0.abs());
            count += 1;
        }
    }
    (worst, count)
}

/// Moves layout vertex v by `amp · sin(1.7 v)` along F's normal and by `tangential · cos(2.3 v)`
/// along a tangent, then back onto F when `tangential` is set (deterministic).
fn perturbed(p: &Project, amp: f64, tangential: f64) -> Project {
    let pr = Problem::from_project(p).unwrap();
    let mut q = p.clone();
    for (v, x) in q.layout.vertices.iter_mut().enumerate() {
        let pt = DVec3::from_array(*x);
        let n = pr.surface.closest(pt).normal;
        let t = n.cross(DVec3::new(0.3, 0.5, 0.8)).normalize();
        let mut y = pt + t * tangential * (2.3 * v as f64).cos();
        if tangential != 0.0 {
            y = pr.surface.closest(y).point;
        }
        *x = (y + n * amp * (1.7 * v as f64).sin()).to_array();
    }
    q
}

fn optimise(p: &Project, conical: bool) -> PqResult {
    let pr = Problem::from_project(p).unwrap();
    optimize_pq(&pr, &PqOptions { conical, ..PqOptions::default() }).unwrap()
}

#[test]
fn rational_cylinder_is_already_planar_and_does_not_move() {
    let p = analytic::cylinder(8.0, 1.5, 6.0, 12, 6);
    let r = optimise(&p, false);
    assert!(r.planarity_rel_max <= 1e-6, "planarity {}", r.planarity_rel_max);
    assert!(r.max_move < 1e-6, "moved {}", r.max_move);
    assert!(planarity(&p, &r.vertices) <= 1e-6);
}

#[test]
fn rational_translational_surface_with_conjugate_layout_does_not_move() {
    // x(u, v) = (u, v, a(u) + b(v)): the parameter lines are a conjugate net, quads are planar.
    let f = |u: f64, v: f64| {
        let (x, y) = (6.0 * u, 4.0 * v);
        DVec3::new(x, y, 0.04 * (x - 3.0).powi(2) + 0.3 * (0.8 * y).sin())
    };
    let p = analytic::grid_project(&f, 8, 6, 8);
    let r = optimise(&p, false);
    assert!(r.planarity_rel_max <= 1e-6, "planarity {}", r.planarity_rel_max);
    assert!(r.max_move < 1e-6, "moved {}", r.max_move);
}

#[test]
fn rational_perturbed_cylinder_becomes_planar_every_face() {
    let base = analytic::cylinder(8.0, 1.5, 6.0, 12, 6);
    let p = perturbed(&base, 0.01, 0.0);
    let before = planarity(&p, &p.layout_vertices());
    let r = optimise(&p, false);
    let after = planarity(&p, &r.vertices);
    assert!(before > 1e-3, "perturbation too small: {before}");
    assert!(after <= 1e-6, "planarity {after} (from {before}), {} iterations", r.iterations);
    assert!((r.planarity_rel_max - after).abs() < 1e-9);
    // It stays close to F: the movement is about the perturbation.
    assert!(r.max_move < 0.05, "moved {}", r.max_move);
}

#[test]
fn rational_conical_condition_holds_at_every_interior_vertex() {
    // A torus band (not developable, doubly curved), perturbed off its principal net.
    let base = analytic::torus_band(20.0, 5.0, 0.4, 0.8, 10, 5);
    let p = perturbed(&base, 0.01, 0.1);
    let (c0, n) = conical(&p, &p.layout_vertices());
    assert!(n == 9 * 4 && c0 > 1e-3, "{n} vertices, residual {c0}");
    let r = optimise(&p, true);
    let (c1, _) = conical(&p, &r.vertices);
    assert!(c1 <= 1e-6, "conical residual {c1} rad (from {c0}), {} iterations", r.iterations);
    assert!((r.conical_max - c1).abs() < 1e-12);
    assert!(planarity(&p, &r.vertices) <= 1e-6, "planarity {}", r.planarity_rel_max);
    // Without the option, only planarity is imposed.
    let r = optimise(&p, false);
    assert!(r.planarity_rel_max <= 1e-6);
}

#[test]
fn rational_non_quad_layout_is_a_usage_error() {
    let mut p = analytic::plane(4.0, 4.0, 2, 2);
    let f = p.layout.faces[0].clone();
    p.layout.faces[0] = vec![f[0], f[1], f[2]];
    p.layout.faces.push(vec![f[0], f[2], f[3]]);
    let pr = Problem::from_project(&p).unwrap();
    match optimize_pq(&pr, &PqOptions::default()) {
        Err(Error::Usage(m)) => assert!(m.contains("quad layout") && m.contains("face 0"), "{m}"),
        other => panic!("expected a usage error, got {:?}", other.map(|r| r.iterations)),
    }
    assert!(matches!(refine_strips(&p, 1), Err(Error::Usage(_))));
}

#[test]
fn rational_refine_strips_splits_each_quad_into_2_pow_k() {
    let p = analytic::cylinder(8.0, 1.5, 6.0, 6, 3);
    let r = refine_strips(&p, 2).unwrap();
    assert_eq!(r.layout.faces.len(), 4 * p.layout.faces.len());
    let pr = Problem::from_project(&r).unwrap();
    let worst = r.layout_vertices().iter().map(|&v| pr.surface.distance(v)).fold(0.0, f64::max);
    assert!(worst < 1e-9, "new vertices on F: {worst}");
    assert!(r.layout.faces.iter().all(|f| f.len() == 4));
    assert_eq!(refine_strips(&p, 0).unwrap().layout.faces.len(), p.layout.faces.len());
}

#[test]
fn rational_cylinder_pq_report_checks_with_zero_divergence() {
    let p = analytic::cylinder(8.0, 1.5, 6.0, 12, 6);
    let (sol, res) = pq_solution(&p, false).unwrap();
    let r = &sol.report;
    assert_eq!(r.molds.len(), 1);
    assert_eq!(r.molds[0].kind, "plane");
    assert_eq!(r.panels.len(), 72);
    assert!(r.summary.max_divergence_mm < 1e-6, "div {}", r.summary.max_divergence_mm);
    // 12 panels over 1.5 rad: adjacent planes meet at 0.125 rad = 7.16°.
    assert!((r.summary.max_kink_deg - 7.1620).abs() < 0.01, "kink {}", r.summary.max_kink_deg);
    assert!(!r.valid, "the 1° kink threshold is violated, as expected");
    let rp = res.project.as_ref().unwrap();
    let c = check(&Problem::from_project(rp).unwrap(), r);
    assert!(c.problems.is_empty(), "check: {:?}", c.problems);
}

#[test]
fn rational_cylinder_strips_are_planar_chains() {
    let p = analytic::cylinder(8.0, 1.5, 6.0, 12, 6);
    let (sol, res) = strips_solution(&p, 2).unwrap();
    let rp = res.project.as_ref().unwrap();
    assert_eq!(rp.layout.faces.len(), 4 * 72);
    assert!(planarity(rp, &res.vertices) <= 1e-6, "planarity {}", res.planarity_rel_max);
    // The strips partition the panels, each a chain of edge-adjacent quads.
    let mut seen = vec![0; rp.layout.faces.len()];
    res.strips.iter().flatten().for_each(|&f| seen[f] += 1);
    assert!(seen.iter().all(|&c| c == 1));
    for strip in &res.strips {
        for w in strip.windows(2) {
            let shared = rp.layout.faces[w[0]].iter().filter(|v| rp.layout.faces[w[1]].contains(v)).count();
            assert_eq!(shared, 2, "consecutive strip quads share an edge");
        }
    }
    let r = &sol.report;
    assert!(r.summary.max_divergence_mm < 1e-6 && r.summary.max_deviation_mm <= p.thresholds.deviation_mm);
    let c = check(&Problem::from_project(rp).unwrap(), r);
    assert!(c.problems.is_empty(), "check: {:?}", c.problems);
}

#[test]
fn rational_facade_pq_conical_and_strips() {
    let p = paneling::datasets::project("facade").unwrap();
    let margin = p.thresholds.deviation_mm;
    for (label, out) in [
        ("pq", pq_solution(&p, false)),
        ("conical", pq_solution(&p, true)),
        ("strips", strips_solution(&p, 2)),
    ] {
        let (sol, res) = out.unwrap_or_else(|e| panic!("{label}: {e}"));
        let r = &sol.report;
        println!(
            "{label}: planarity {:.2e} mm (rel {:.1e}), conical {:.1e} rad, {} it, move {:.1} mm, kink {:.2}°, div {:.2e} mm, dev {:.1} mm, {:.2} s",
            res.planarity_max * 1e3, res.planarity_rel_max, res.conical_max, res.iterations, res.max_move * 1e3,
            r.summary.max_kink_deg, r.summary.max_divergence_mm, r.summary.max_deviation_mm, r.seconds["total"]
        );
        assert!(res.planarity_max * 1e3 <= 0.1, "{label}: planarity {} mm", res.planarity_max * 1e3);
        let rp = res.project.as_ref().unwrap();
        assert!(planarity(rp, &res.vertices) <= res.planarity_rel_max + 1e-12);
        assert!(r.summary.max_deviation_mm <= margin, "{label}: deviation {}", r.summary.max_deviation_mm);
        assert!(r.summary.max_divergence_mm < 0.01, "{label}: divergence {}", r.summary.max_divergence_mm);
        assert!(r.panels.iter().all(|q| q.kind == "plane") && r.molds.len() == 1);
        if label == "conical" {
            let (c, _) = conical(rp, &res.vertices);
            assert!(c <= 1e-6, "conical residual {c}");
        }
        if label == "strips" {
            assert_eq!(r.panels.len(), 1600);
            assert_eq!(res.strips.iter().map(|s| s.len()).sum::<usize>(), 1600);
        }
        let c = check(&Problem::from_project(rp).unwrap(), r);
        assert!(c.problems.is_empty(), "{label} check: {:?}", c.problems);
    }
}

/// A quad layout over a wave (F: z = 0.6 sin(0.9 x) cos(0.7 y) over `n × m` m, meshed finely),
/// one-metre cells whose interior vertices are moved up to ±15% of a cell in x and y
/// (deterministic), every vertex on the wave.
fn jittered_wave(n: usize, m: usize) -> Project {
    let z = |x: f64, y: f64| 0.6 * (0.9 * x).sin() * (0.7 * y).cos();
    let (w, h) = (n as f64, m as f64);
    let mut p = analytic::grid_project(&|u, v| DVec3::new(u * w, v * h, z(u * w, v * h)), n, m, 8);
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut jitter = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        0.15 * (2.0 * (s >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
    };
    for j in 1..m {
        for i in 1..n {
            let (x, y) = (i as f64 + jitter(), j as f64 + jitter());
            p.layout.vertices[j * (n + 1) + i] = [x, y, z(x, y)];
        }
    }
    p
}

#[test]
fn rational_jittered_wave_reports_what_it_reached_instead_of_blaming_the_layout() {
    let p = jittered_wave(10, 6);
    // The input is fine: its layout lies on the wave.
    let pr = Problem::from_project(&p).expect("the jittered layout is on F");
    let margin = p.thresholds.deviation_mm;
    let mut over = 0;
    for (label, out) in [("pq", pq_solution(&p, false)), ("pq --conical", pq_solution(&p, true)), ("strips", strips_solution(&p, 2))] {
        let (sol, res) = out.unwrap_or_else(|e| panic!("{label}: a report, not an error: {e}"));
        let r = &sol.report;
        println!("{label}: valid {}, planarity rel {:.1e}, move {:.1} mm, dev {:.1} mm, messages {:?}", r.valid, res.planarity_rel_max, res.max_move * 1e3, r.summary.max_deviation_mm, r.messages);
        let rp = res.project.as_ref().unwrap();
        // The report checks against its own (moved) mesh, whether or not it left the margin.
        let c = check(&Problem::from_moved_layout(rp).unwrap(), r);
        assert!(c.problems.is_empty(), "{label} check: {:?}", c.problems);
        assert_eq!(c.violations == 0, r.valid, "{label}");
        let reached = r.messages.iter().find(|m| m.starts_with(&format!("{label}: ")));
        if r.summary.max_deviation_mm > margin {
            over += 1;
            assert!(!r.valid, "{label}: over the margin is not valid");
            let m = reached.unwrap_or_else(|| panic!("{label}: a message says what it reached: {:?}", r.messages));
            assert!(m.contains("cannot") && m.contains("hold on this layout") && m.contains("planarity of") && m.contains(&format!("{:.1} mm from the surface", r.summary.max_deviation_mm)), "{m}");
        }
        for m in &r.messages {
            assert!(!m.contains("layout: vertex"), "{label} blames the layout: {m}");
        }
    }
    assert!(pr.layout.faces.len() == 60 && over > 0, "the wave is meant to push at least one method over the margin");
}
