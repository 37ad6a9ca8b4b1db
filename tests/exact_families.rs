//! Known answers on exact single-mold surfaces, beyond `solver_exact.rs`'s axis-aligned grids:
//! cones, cylinders, tori, paraboloids and planes with tilted axes, the apex off the layout,
//! trapezoid and hexagonal layouts, solved with every type enabled. Each is one mold — the
//! surface's own, its parameters within 1e-3 relative — and the report checks.

use glam::{DMat3, DVec3};
use paneling::analytic::{self, cone_map, cylinder_map, hex_layout, moved, param_project, paraboloid_map, torus_map};
use paneling::cost::{CostSpec, CostTable};
use paneling::io::project::Project;
use paneling::io::report::Report;
use paneling::problem::Problem;
use paneling::quality::check::check;
use paneling::solve::{solve, Method, NoProgress, Options};

/// A tilt of `deg` degrees about an oblique axis, and a translation away from the origin.
fn tilt(p: Project, deg: f64) -> Project {
    let r = DMat3::from_axis_angle(DVec3::new(1.0, -0.6, 0.3).normalize(), deg.to_radians());
    moved(p, r, DVec3::new(3.5, -7.25, 12.0))
}

/// The glass table with a cylinder panel at a cone panel's price and, for a doubly curved
/// `kind`, the other doubly curved molds one unit dearer: under glass itself a cone's flattest
/// rows are rightly cheaper as cylinder panels (one cone and a cylinder undercut one cone), and
/// a torus band that a paraboloid also covers (or a paraboloid patch that a torus covers) ties
/// with it; here the surface's own mold is the cheapest answer, so one mold of it is what the
/// solver must find.
fn own_mold_cheapest(kind: &str) -> CostSpec {
    let mut t = CostTable::glass();
    t.name = format!("{kind} cheapest");
    t.panel_cost.insert("cylinder".into(), t.panel_cost["cone"]);
    if ["paraboloid", "torus"].contains(&kind) {
        for other in ["paraboloid", "torus", "cubic"] {
            if other != kind {
                *t.mold_cost.get_mut(other).unwrap() += 1.0;
            }
        }
    }
    CostSpec::Table(t)
}

/// Solves `p` with every type enabled and asserts one valid mold of `kind` whose parameters
/// `truth` (name, value) hold within 1e-3 relative.
fn one_mold(label: &str, p: &Project, kind: &str, truth: &[(&str, f64)]) -> Report {
    let mut p = p.clone();
    p.types = ["plane", "cylinder", "cone", "paraboloid", "torus", "cubic"].iter().map(|s| s.to_string()).collect();
    p.costs = own_mold_cheapest(kind);
    let r = solve(&p, &Options { method: Method::Solve }, &mut NoProgress).expect("solve").report;
    let c = check(&Problem::from_project(&p).unwrap(), &r);
    assert!(c.problems.is_empty(), "{label}: check: {:?}", c.problems);
    let molds: Vec<String> = r.molds.iter().map(|m| format!("{} {:?} ×{}", m.kind, m.params, m.panel_count)).collect();
    assert!(r.valid, "{label}: not valid");
    assert_eq!(r.molds.len(), 1, "{label}: molds {molds:?}, cost {}", r.total_cost);
    assert_eq!(r.molds[0].kind, kind, "{label}: {molds:?}");
    for (name, want) in truth {
        let got = r.molds[0].params[*name];
        assert!((got - want).abs() <= 1e-3 * want.abs(), "{label}: {name} {got} (truth {want}); {molds:?}");
    }
    r
}

#[test]
fn exact_cone_trapezoids_over_80_degrees_give_one_25_degree_cone() {
    // Half-angle 25°, 30 trapezoids over 80° of arc, 6–16 m from the apex (which is off the
    // layout), axis tilted.
    let f = cone_map(25f64.to_radians(), 6.0, 16.0, 80f64.to_radians());
    let p = tilt(analytic::grid_project(&f, 10, 3, 8), 35.0);
    one_mold("cone", &p, "cone", &[("half_angle_deg", 25.0)]);
    // Under glass itself: at most what the one 25° cone costs (2 + 30 × 1.5), every mold of
    // the cone family the true 25° cone or a cylinder.
    let mut g = p.clone();
    g.types = ["plane", "cylinder", "cone", "paraboloid", "torus", "cubic"].iter().map(|s| s.to_string()).collect();
    let r = solve(&g, &Options { method: Method::Solve }, &mut NoProgress).expect("solve").report;
    assert!(r.valid && r.total_cost <= 47.0 + 1e-9, "glass: cost {} {:?}", r.total_cost, r.summary.molds_by_type);
    for m in r.molds.iter().filter(|m| m.kind == "cone") {
        assert!((m.params["half_angle_deg"] - 25.0).abs() <= 25e-3, "glass: {:?}", m.params);
    }
}

#[test]
fn exact_cone_on_a_hexagonal_layout_gives_one_cone() {
    let f = cone_map(40f64.to_radians(), 5.0, 11.0, 1.2);
    let (uv, faces) = hex_layout(8, 4);
    let p = tilt(param_project(&f, 64, 32, &uv, faces), -20.0);
    one_mold("cone hex", &p, "cone", &[("half_angle_deg", 40.0)]);
}

#[test]
fn exact_cylinders_of_several_sizes_and_layouts_give_one_cylinder() {
    let p = tilt(analytic::grid_project(&cylinder_map(3.0, 1.8, 4.0), 6, 3, 8), 50.0);
    one_mold("cylinder r 3", &p, "cylinder", &[("radius", 3.0)]);
    let (uv, faces) = hex_layout(8, 5);
    let p = tilt(param_project(&cylinder_map(12.0, 0.9, 9.0), 64, 40, &uv, faces), 15.0);
    one_mold("cylinder r 12 hex", &p, "cylinder", &[("radius", 12.0)]);
}

#[test]
fn exact_tori_give_one_torus() {
    let p = tilt(analytic::grid_project(&torus_map(18.0, 6.0, 0.35, 0.7), 8, 3, 8), 25.0);
    one_mold("torus", &p, "torus", &[("major", 18.0), ("minor", 6.0)]);
    let (uv, faces) = hex_layout(6, 4);
    let p = tilt(param_project(&torus_map(30.0, 8.0, 0.3, 0.4), 48, 32, &uv, faces), -40.0);
    one_mold("torus hex", &p, "torus", &[("major", 30.0), ("minor", 8.0)]);
}

#[test]
fn exact_paraboloids_with_the_apex_off_the_layout_give_one_paraboloid() {
    // The apex half a metre off the layout (one side of the patch, and beside a corner).
    for (label, a, b, x0, y0, hex) in [("elliptic", 0.08, 0.05, 0.5, 0.5, false), ("hyperbolic hex", 0.06, -0.04, -3.0, 0.5, true)] {
        let f = paraboloid_map(a, b, x0, y0, 6.0, 4.0);
        let p = if hex {
            let (uv, faces) = hex_layout(6, 4);
            param_project(&f, 48, 32, &uv, faces)
        } else {
            analytic::grid_project(&f, 6, 4, 8)
        };
        let r = one_mold(label, &tilt(p, 30.0), "paraboloid", &[]);
        // Curvatures at the apex, in either order (the frame's symmetries swap them).
        let (ga, gb) = (r.molds[0].params["a"], r.molds[0].params["b"]);
        let ok = |x: f64, y: f64| (x - a).abs() <= 1e-3 * a.abs() && (y - b).abs() <= 1e-3 * b.abs();
        assert!(ok(ga, gb) || ok(gb, ga), "{label}: a {ga}, b {gb} (truth {a}, {b})");
    }
}

#[test]
fn exact_planes_give_one_plane() {
    let p = tilt(analytic::plane(7.0, 3.0, 7, 3), 70.0);
    one_mold("plane", &p, "plane", &[]);
    let (uv, faces) = hex_layout(10, 6);
    let p = tilt(param_project(&|u, v| DVec3::new(12.0 * u, 8.0 * v, 0.0), 20, 12, &uv, faces), 110.0);
    one_mold("plane hex", &p, "plane", &[]);
}
