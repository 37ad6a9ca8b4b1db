//! End-to-end: the all-custom paneling is valid, its report passes `check`, and exports parse.

use paneling::analytic;
use paneling::io::export::{panels_obj, schedule_csv};
use paneling::io::report::Report;
use paneling::problem::Problem;
use paneling::quality::check::check;
use paneling::solve::{solve, Method, NoProgress, Options};

#[test]
fn custom_paneling_of_a_cylinder_is_valid_and_checks() {
    let p = analytic::cylinder(8.0, 1.2, 6.0, 5, 3);
    let out = solve(&p, &Options { method: Method::Custom }, &mut NoProgress).unwrap();
    let r = &out.report;
    assert!(r.valid, "violations {}", r.summary.violations);
    assert_eq!(r.panels.len(), 15);
    assert_eq!(r.molds.len(), 15);
    assert!((r.savings).abs() < 1e-12);
    assert!(r.summary.max_divergence_mm < 1e-6);
    // F's smooth normals on a 16-gon-ish cylinder are continuous across edges.
    assert!(r.summary.max_kink_deg < 0.05, "kink {}", r.summary.max_kink_deg);
    let json = r.to_json();
    let back = Report::from_json("r.json", json.as_bytes()).unwrap();
    assert_eq!(&back, r);
    let problem = Problem::from_project(&p).unwrap();
    let c = check(&problem, &back);
    assert!(c.ok(), "{:?}", c.problems);
    let obj = panels_obj(r, &out.panel_meshes);
    assert_eq!(obj.matches("\no panel_").count(), 15);
    let csv = schedule_csv(r, &out.panel_meshes);
    assert_eq!(csv.lines().count(), 16);
    let area: f64 = r.panels.iter().map(|p| p.area_m2).sum();
    let exact = 8.0 * 1.2 * 6.0;
    assert!((area - exact).abs() / exact < 0.01, "area {area} vs {exact}");
}

#[test]
fn check_catches_a_tampered_report() {
    let p = analytic::plane(4.0, 2.0, 4, 2);
    let out = solve(&p, &Options { method: Method::Custom }, &mut NoProgress).unwrap();
    let problem = Problem::from_project(&p).unwrap();
    let mut r = out.report.clone();
    r.seams[0].points_i[3][2] += 0.01;
    let c = check(&problem, &r);
    assert!(!c.ok());
    assert!(c.problems.iter().any(|m| m.contains("off panel")), "{:?}", c.problems);
    let mut r = out.report.clone();
    r.total_cost -= 1.0;
    assert!(check(&problem, &r).problems.iter().any(|m| m.contains("total_cost")));
}
