//! The seed's Fig. 7 toy: a strip of circle arcs with radii 25 down to 5. Three cylinder
//! molds from k-means on the radius, on the curvature, and from the solver's discrete
//! optimisation; the seed's ordering of their max kink must hold: solver < curvature < radius.

use paneling::analytic::arc_strip;
use paneling::io::report::Report;
use paneling::solve::{baseline::KMeansOn, solve, Method, NoProgress, Options};

fn toy() -> paneling::io::project::Project {
    let mut p = arc_strip(25.0, 5.0, 20, 1.0, 2.0);
    p.types = vec!["cylinder".into()];
    p.thresholds.divergence_mm = 20.0;
    p
}

fn run(p: &paneling::io::project::Project, method: Method) -> Report {
    solve(p, &Options { method }, &mut NoProgress).expect("solve").report
}

#[test]
fn kmeans_curvature_beats_radius_and_solver_beats_both_with_three_molds() {
    let p = toy();
    let by_radius = run(&p, Method::KMeans { k: 3, on: KMeansOn::Radius, repair: false });
    let by_curv = run(&p, Method::KMeans { k: 3, on: KMeansOn::Curvature, repair: false });
    assert_eq!(by_radius.molds.len(), 3);
    assert_eq!(by_curv.molds.len(), 3);
    let (kr, kc) = (by_radius.summary.max_kink_deg, by_curv.summary.max_kink_deg);
    eprintln!("Fig. 7: kmeans-radius max kink {kr:.3}°, kmeans-curvature {kc:.3}°");
    assert!(kc < kr, "curvature clustering ({kc}) must beat radius clustering ({kr})");
    // The solver: the tightest kink threshold at which its depot has at most 3 cylinder molds.
    let mut found = None;
    for k in [0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.25, 1.5, 2.0, 3.0] {
        let mut q = p.clone();
        q.thresholds.kink_deg = k;
        let r = run(&q, Method::Solve);
        let custom = r.summary.panels_by_type.get("custom").copied().unwrap_or(0);
        if r.valid && custom == 0 && r.molds.len() <= 3 {
            found = Some((k, r.summary.max_kink_deg, r.molds.len()));
            break;
        }
    }
    let (k, ks, n) = found.expect("the solver finds a 3-mold depot");
    eprintln!("Fig. 7: solver with {n} molds at threshold {k}°: max kink {ks:.3}°");
    assert!(ks < kc, "solver ({ks}) must beat kmeans-curvature ({kc})");
}
