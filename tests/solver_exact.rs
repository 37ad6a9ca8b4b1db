//! Known answers: exact surfaces come back as the mold they are.

use paneling::analytic;
use paneling::io::project::Project;
use paneling::io::report::Report;
use paneling::problem::Problem;
use paneling::quality::check::check;
use paneling::solve::{solve, Method, NoProgress, Options};

fn run(p: &Project, method: Method) -> Report {
    let out = solve(p, &Options { method }, &mut NoProgress).expect("solve");
    let c = check(&Problem::from_project(p).unwrap(), &out.report);
    assert!(c.problems.is_empty(), "check: {:?}", c.problems);
    out.report
}

#[test]
fn cylinder_patch_gives_one_cylinder_mold() {
    let p = analytic::cylinder(8.0, 1.5, 8.0, 6, 4);
    let r = run(&p, Method::Solve);
    assert!(r.valid);
    assert_eq!(r.molds.len(), 1, "molds {:?}", r.summary.molds_by_type);
    assert_eq!(r.molds[0].kind, "cylinder");
    assert!((r.molds[0].params["radius"] - 8.0).abs() < 0.01 * 8.0, "radius {}", r.molds[0].params["radius"]);
    assert!(r.summary.max_divergence_mm < 0.5, "div {}", r.summary.max_divergence_mm);
    assert!(r.summary.max_kink_deg < 0.1, "kink {}", r.summary.max_kink_deg);
    // Every panel's line (what the page draws, as the seed's Fig. 9) runs along the
    // cylinder's axis (y), on the cylinder, over the panel's height (8 m / 4 rows, less the
    // interior samples' inset).
    let axes = r.axis_lines();
    assert_eq!(axes.len(), r.panels.len());
    for (_, a, b) in axes {
        let (a, b) = (glam::DVec3::from_array(a), glam::DVec3::from_array(b));
        assert!((b - a).normalize().y.abs() > 0.999, "axis {a} → {b}");
        assert!((b - a).length() > 1.0 && (b - a).length() <= 2.0 + 1e-9, "length {}", (b - a).length());
        for q in [a, b] {
            assert!((glam::DVec2::new(q.x, q.z).length() - 8.0).abs() < 0.01, "on the cylinder: {q}");
        }
    }
}

#[test]
fn plane_gives_one_plane_mold() {
    let r = run(&analytic::plane(6.0, 4.0, 6, 4), Method::Solve);
    assert!(r.valid);
    assert_eq!(r.molds.len(), 1);
    assert_eq!(r.molds[0].kind, "plane");
    assert!(r.summary.max_divergence_mm < 1e-6 && r.summary.max_kink_deg < 1e-6);
}

#[test]
fn torus_band_uses_at_most_one_mold_per_row() {
    let p = analytic::torus_band(20.0, 5.0, 0.4, 0.8, 8, 2);
    let r = run(&p, Method::Solve);
    assert!(r.valid);
    assert!(r.molds.len() <= 2, "molds {:?}", r.summary.molds_by_type);
    assert!(r.summary.max_kink_deg < 1.0);
}

#[test]
fn local_baseline_on_exact_surfaces() {
    let r = run(&analytic::cylinder(8.0, 1.5, 8.0, 6, 4), Method::Local);
    assert!(r.panels.iter().all(|p| p.kind == "cylinder"), "{:?}", r.summary.panels_by_type);
    for m in &r.molds {
        assert!((m.params["radius"] - 8.0).abs() < 0.01 * 8.0);
    }
    let r = run(&analytic::plane(6.0, 4.0, 6, 4), Method::Local);
    assert!(r.panels.iter().all(|p| p.kind == "plane"));
}

#[test]
fn local_baseline_on_a_torus_band_gives_tori_with_the_true_radii() {
    let r = run(&analytic::torus_band(20.0, 5.0, 0.4, 0.8, 8, 2), Method::Local);
    assert!(r.panels.iter().all(|p| p.kind == "torus"), "{:?}", r.summary.panels_by_type);
    for m in &r.molds {
        assert!((m.params["major"] - 20.0).abs() < 0.02 * 20.0, "major {}", m.params["major"]);
        assert!((m.params["minor"] - 5.0).abs() < 0.02 * 5.0, "minor {}", m.params["minor"]);
    }
}

#[test]
fn cone_patch_gives_one_cone_mold() {
    // Under the glass preset 4 cylinder molds (4 × 1 + 24 × 1.2) undercut one cone mold
    // (2 + 24 × 1.5), which the solver rightly prefers; without cylinders the cone is the answer.
    let mut p = analytic::cone(0.5, 6.0, 12.0, 0.8, 6, 4);
    p.types = ["plane", "cone", "paraboloid", "torus", "cubic"].iter().map(|s| s.to_string()).collect();
    let r = run(&p, Method::Solve);
    assert!(r.valid);
    assert_eq!(r.molds.len(), 1, "molds {:?}", r.summary.molds_by_type);
    assert_eq!(r.molds[0].kind, "cone");
    assert!((r.molds[0].params["half_angle_deg"] - 0.5f64.to_degrees()).abs() < 0.5, "{:?}", r.molds[0].params);
    // Every panel's line is a ruling of the cone: it points at the apex (the origin), and
    // lies on the panel (within the fit's error).
    let axes = r.axis_lines();
    assert_eq!(axes.len(), r.panels.len());
    for (_, a, b) in axes {
        let (a, b) = (glam::DVec3::from_array(a), glam::DVec3::from_array(b));
        assert!((b - a).normalize().dot(a.normalize()).abs() > 0.999, "ruling {a} → {b}");
        let on_cone = |q: glam::DVec3| (q.truncate().length() - q.z * 0.5f64.tan()).abs();
        assert!(on_cone(a) < 0.01 && on_cone(b) < 0.01, "{} {}", on_cone(a), on_cone(b));
    }
}
