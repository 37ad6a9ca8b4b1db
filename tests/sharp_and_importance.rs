//! Sharp feature lines and adaptive quality: detection finds the tower's marked crease,
//! sharp seams are exempt from the kink threshold, importance sets per-sample limits.

use paneling::problem::Problem;

#[test]
fn crease_detection_finds_exactly_the_marked_line_on_tower() {
    let marked = paneling::datasets::project("tower").unwrap();
    let pm = Problem::from_project(&marked).unwrap();
    let marked_edges: Vec<usize> = pm.layout.edges.iter().enumerate().filter(|(_, e)| e.sharp.is_some()).map(|(i, _)| i).collect();
    assert!(!marked_edges.is_empty());
    let mut auto = marked.clone();
    auto.layout.sharp_edges.clear();
    auto.sharp_auto_deg = Some(10.0);
    let pa = Problem::from_project(&auto).unwrap();
    let found: Vec<usize> = pa.layout.edges.iter().enumerate().filter(|(_, e)| e.sharp.is_some()).map(|(i, _)| i).collect();
    assert_eq!(found, marked_edges);
}

#[test]
fn importance_values_set_kink_limits_between_min_and_max() {
    let mut p = paneling::analytic::cylinder(8.0, 1.5, 8.0, 4, 2);
    let n = p.layout.vertices.len();
    p.importance_values = Some((0..n).map(|i| if i % 2 == 0 { 1.0 } else { 0.0 }).collect());
    let pr = Problem::from_project(&p).unwrap();
    let limits = pr.kink_limits.as_ref().expect("limits");
    let all: Vec<f64> = limits.iter().flatten().copied().collect();
    assert!(all.iter().all(|&k| (1.0 - 1e-12..=6.0 + 1e-12).contains(&k)));
    assert!(all.iter().any(|&k| (k - 1.0).abs() < 1e-12) && all.iter().any(|&k| (k - 6.0).abs() < 1e-12));
}
