use paneling::analytic::arc_strip;
use paneling::solve::{solve, Method, NoProgress, Options};
#[test]
fn dbg() {
    let mut p = arc_strip(25.0, 5.0, 20, 1.0, 2.0);
    p.types = vec!["cylinder".into()];
    p.thresholds.divergence_mm = 20.0;
    for k in [1.0, 1.5, 2.0] {
        p.thresholds.kink_deg = k;
        let r = solve(&p, &Options { method: Method::Local }, &mut NoProgress).unwrap().report;
        println!("local k={k} {:?} maxkink {}", r.summary.panels_by_type, r.summary.max_kink_deg);
        let r = solve(&p, &Options { method: Method::Solve }, &mut NoProgress).unwrap().report;
        println!("solve k={k} {:?} {:?} maxkink {}", r.summary.molds_by_type, r.summary.panels_by_type, r.summary.max_kink_deg);
        let radii: Vec<f64> = r.molds.iter().filter(|m| m.kind=="cylinder").map(|m| m.params["radius"]).collect();
        println!("  radii {:?}", radii);
        println!("  assignment {:?}", r.panels.iter().map(|p| p.mold).collect::<Vec<_>>());
    }
}
