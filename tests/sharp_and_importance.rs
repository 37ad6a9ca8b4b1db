//! Sharp feature lines and adaptive quality: detection finds the tower's marked crease, the
//! tower with its line is valid and cheaper than treated as smooth, sharp seams are exempt
//! from the kink threshold, importance sets per-sample limits, an
//! occluder lowers importance behind it, and solves with adaptive limits meet them (on a small
//! wavy freeform, 48 panels, so each solve takes seconds; and once on `library` with its path 1).

use glam::DVec3;
use paneling::analytic::grid_project;
use paneling::io::project::{ImportanceJson, Project, SurfaceJson};
use paneling::io::report::Report;
use paneling::problem::Problem;
use paneling::quality::check::check;
use paneling::solve::{solve, Method, NoProgress, Options};

/// An 8 × 6 m wavy freeform, 8 × 6 panels, glass costs, divergence 10 mm (so the kink limit
/// decides between cheap and costly panels).
fn wavy() -> Project {
    let mut p = grid_project(&|u, v| DVec3::new(8.0 * u, 6.0 * v, (2.5 * u + 0.3).sin() * (2.0 * v + 0.5).cos() + 0.5 * u * v), 8, 6, 6);
    p.costs = paneling::cost::CostSpec::Preset("glass".into());
    p.thresholds.divergence_mm = 10.0;
    p
}

/// Importance 1 at layout vertices with x below `cut`, 0 elsewhere.
fn importance_below(p: &Project, cut: f64) -> Vec<f64> {
    p.layout.vertices.iter().map(|v| if v[0] < cut { 1.0 } else { 0.0 }).collect()
}

/// Solves and re-verifies the report against the inputs (`paneling check`'s code).
fn solved(p: &Project) -> (Problem, Report) {
    let r = solve(p, &Options { method: Method::Solve }, &mut NoProgress).expect("solve").report;
    let pr = Problem::from_project(p).unwrap();
    let c = check(&pr, &r);
    assert!(c.problems.is_empty(), "check: {:?}", c.problems);
    assert_eq!(c.violations, r.summary.violations);
    (pr, r)
}

/// (divergence mm, kink °, deviation mm) at every non-sharp seam sample whose importance is 1.
fn where_important(pr: &Problem, r: &Report, imp: &[Vec<f64>]) -> Vec<(f64, f64, f64)> {
    let kinks = check(pr, r).kink_deg;
    let mut out = Vec::new();
    for (s, kk) in r.seams.iter().zip(&kinks) {
        let e = pr.layout.edge(s.vertices[0], s.vertices[1]).unwrap();
        for k in 0..s.points_i.len() {
            if imp[e][k] >= 1.0 && !s.sharp {
                let [c, pi, pj] = [s.curve_points[k], s.points_i[k], s.points_j[k]].map(DVec3::from_array);
                let dev = [c, pi, pj].iter().map(|&x| pr.surface.distance(x)).fold(0.0, f64::max) / pr.mm();
                out.push(((pi - pj).length() / pr.mm(), kk[k], dev));
            }
        }
    }
    out
}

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

/// Tower, glass, 1° and 3°: with its sharp line it is valid at both, and cheaper than the same
/// surface with the line treated as smooth, which has no valid paneling (F itself turns ~40°
/// across the crease, so only its seams kink over the limit); the panels along the crease cost at most
/// 0.6× as much (docs/results.md has the figures), the others the same within 1%.
#[test]
fn tower_with_its_sharp_line_is_valid_at_1_and_3_degrees_and_its_crease_panels_cost_far_less_than_smooth() {
    let sharp = paneling::datasets::project("tower").unwrap();
    let pm = Problem::from_project(&sharp).unwrap();
    let crease = pm.layout.faces_along_sharp_edges();
    let on_crease = |f: usize| crease.contains(&f);
    for kink in [1.0, 3.0] {
        let mut s = sharp.clone();
        s.thresholds.kink_deg = kink;
        let (_, rs) = solved(&s);
        assert!(rs.valid, "sharp at {kink}°: {} violations", rs.summary.violations);
        assert!(rs.summary.max_kink_sharp_deg > 30.0, "the crease kinks on its sharp seams");
        let mut m = s.clone();
        m.layout.sharp_edges.clear();
        m.sharp_auto_deg = None;
        let (pr, rm) = solved(&m);
        assert!(!rm.valid && rm.summary.max_kink_deg > 30.0, "smooth at {kink}°: the crease cannot meet the kink limit");
        let kinks = check(&pr, &rm).kink_deg;
        let kinked: Vec<_> = rm.seams.iter().zip(&kinks).filter(|(_, k)| k.iter().any(|&x| x > kink + 1e-6)).map(|(s, _)| s).collect();
        assert!(!kinked.is_empty());
        let marked = |s: &&paneling::io::report::SeamEntry| pm.layout.edge(s.vertices[0], s.vertices[1]).is_some_and(|e| pm.layout.edges[e].sharp.is_some());
        assert!(kinked.iter().all(marked), "only the seams of the line kink over the limit");
        let (cs, cm) = (rs.cost_of_segments(&on_crease), rm.cost_of_segments(&on_crease));
        let (os, om) = (rs.total_cost - cs, rm.total_cost - cm);
        eprintln!("tower {kink}°: sharp {:.1} / smooth {:.1}; crease panels {cs:.1} / {cm:.1}; others {os:.1} / {om:.1}", rs.total_cost, rm.total_cost);
        assert!(rs.total_cost < rm.total_cost);
        assert!(cs < 0.6 * cm, "crease panels: sharp {cs} vs smooth {cm}");
        assert!((os / om - 1.0).abs() < 0.01, "other panels: sharp {os} vs smooth {om}");
        let all = rs.cost_of_segments(&|_| true);
        assert!((all - rs.total_cost).abs() < 1e-6 * rs.total_cost, "{all} vs {}", rs.total_cost);
    }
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

#[test]
fn an_occluder_lowers_importance_behind_it_only() {
    let mut p = wavy();
    // Eyes 10 m above a line in front of the surface, looking down at it.
    let path: Vec<[f64; 3]> = (0..40).map(|i| [8.0 * i as f64 / 39.0, -4.0, 10.0]).collect();
    let imp = ImportanceJson { paths: vec![path], eye_height: 1.7, kink_min_deg: 1.0, kink_max_deg: 6.0, ..Default::default() };
    p.importance = Some(imp.clone());
    let open = Problem::from_project(&p).unwrap();
    // A roof at z = 5 over x < 3 (and beyond the sides in y).
    let roof = SurfaceJson { vertices: vec![[-2.0, -8.0, 5.0], [3.0, -8.0, 5.0], [3.0, 8.0, 5.0], [-2.0, 8.0, 5.0]], triangles: vec![[0, 1, 2], [0, 2, 3]] };
    p.importance = Some(ImportanceJson { occluders: vec![roof], ..imp });
    let roofed = Problem::from_project(&p).unwrap();
    let (a, b) = (open.importance.as_ref().unwrap(), roofed.importance.as_ref().unwrap());
    let (mut under, mut under_open, mut n_under, mut far_changed) = (0.0, 0.0, 0, 0);
    for (e, site) in open.edges.iter().enumerate() {
        for (k, c) in site.curve_points.iter().enumerate() {
            assert!(b[e][k] <= a[e][k] + 1e-12, "an occluder never raises importance");
            if c.x < 2.0 {
                under += b[e][k];
                under_open += a[e][k];
                n_under += 1;
            }
            if c.x > 6.0 && b[e][k] != a[e][k] {
                far_changed += 1;
            }
        }
    }
    assert!(n_under > 20 && under_open / n_under as f64 > 0.5, "open importance under the roof {}", under_open / n_under as f64);
    assert!(under < 0.5 * under_open, "roofed {under} vs open {under_open}");
    assert_eq!(far_changed, 0, "samples far from the roof keep their importance");
    // And the kink limits follow: looser under the roof.
    let (ka, kb) = (open.kink_limits.as_ref().unwrap(), roofed.kink_limits.as_ref().unwrap());
    assert!(kb.iter().flatten().sum::<f64>() > ka.iter().flatten().sum::<f64>());
}

#[test]
fn importance_zero_everywhere_with_kink_max_6_costs_no_more_than_a_global_6_degree_run() {
    let mut global = wavy();
    global.thresholds.kink_deg = 6.0;
    let (_, g6) = solved(&global);
    let mut zero = wavy();
    zero.thresholds.kink_deg = 1.0;
    zero.importance = Some(ImportanceJson { importance_values: Some(vec![0.0; zero.layout.vertices.len()]), kink_min_deg: 1.0, kink_max_deg: 6.0, ..Default::default() });
    let (pr, z) = solved(&zero);
    assert!(pr.kink_limits.as_ref().unwrap().iter().flatten().all(|&k| k == 6.0));
    assert!(z.valid && g6.valid);
    assert!(z.total_cost <= g6.total_cost + 1e-9, "importance 0: {} vs global 6°: {}", z.total_cost, g6.total_cost);
    // The limit matters on this surface: a global 1° run costs clearly more.
    let mut g1 = wavy();
    g1.thresholds.kink_deg = 1.0;
    let (_, g1) = solved(&g1);
    assert!(g1.total_cost > 1.2 * g6.total_cost, "global 1° {} vs 6° {}", g1.total_cost, g6.total_cost);
}

#[test]
fn path_like_importance_keeps_1_degree_where_it_is_1_and_costs_less_than_global_1_degree() {
    let mut g1 = wavy();
    g1.thresholds.kink_deg = 1.0;
    let (_, global) = solved(&g1);
    let mut p = wavy();
    p.importance = Some(ImportanceJson { importance_values: Some(importance_below(&p, 2.0)), kink_min_deg: 1.0, kink_max_deg: 6.0, ..Default::default() });
    let (pr, r) = solved(&p);
    assert!(r.valid);
    let imp = pr.importance.clone().unwrap();
    let important = where_important(&pr, &r, &imp);
    assert!(important.len() > 30, "{} samples of importance 1", important.len());
    let worst = important.iter().map(|x| x.1).fold(0.0, f64::max);
    assert!(worst <= 1.0 + 1e-6, "kink {worst}° where importance is 1");
    assert!(r.summary.max_kink_deg > 1.0, "the unimportant part uses its looser limit");
    assert!(r.total_cost < global.total_cost, "adaptive {} vs global 1° {}", r.total_cost, global.total_cost);
}

#[test]
fn a_tighter_divergence_and_deviation_where_importance_is_1_are_met_there() {
    let mut g = wavy();
    g.thresholds.kink_deg = 6.0;
    let vals = importance_below(&g, 4.0);
    let mut p = g.clone();
    p.importance = Some(ImportanceJson {
        importance_values: Some(vals.clone()),
        kink_min_deg: 6.0,
        kink_max_deg: 6.0,
        divergence_min_mm: Some(2.0),
        deviation_min_mm: Some(1.0),
        ..Default::default()
    });
    let (pr, r) = solved(&p);
    assert!(r.valid);
    let imp = pr.importance.clone().unwrap();
    // Limits interpolate between min (importance 1) and the global threshold (importance 0).
    let dl = pr.divergence_limits.as_ref().unwrap();
    assert!(dl.iter().flatten().all(|&d| (2.0..=10.0).contains(&d)) && dl.iter().flatten().any(|&d| d == 2.0));
    assert!(r.seams.iter().all(|s| s.divergence_limit_mm.is_some() && s.deviation_limit_mm.is_some()));
    let important = where_important(&pr, &r, &imp);
    let worst = important.iter().map(|x| x.0).fold(0.0, f64::max);
    assert!(worst <= 2.0 + 1e-6, "divergence {worst} mm where importance is 1");
    let worst_dev = important.iter().map(|x| x.2).fold(0.0, f64::max);
    assert!(worst_dev <= 1.0 + 1e-6, "seam deviation {worst_dev} mm where importance is 1");
    // Interior points: the segment's margin is the tightest of its seam samples.
    let interior_dev = |pr: &Problem, r: &Report, i: usize| r.interior_points[i].iter().map(|&q| pr.surface.distance(DVec3::from_array(q))).fold(0.0, f64::max) / pr.mm();
    for (i, panel) in r.panels.iter().enumerate() {
        let limit = pr.segment_deviation_limit_mm(panel.segment);
        assert_eq!(panel.deviation_limit_mm, Some(limit));
        if pr.layout.faces[panel.segment].iter().any(|&v| vals[v as usize] == 1.0) {
            assert_eq!(limit, 1.0, "panel {i} touches importance 1");
            assert!(interior_dev(&pr, &r, i) <= 1.0 + 1e-6, "panel {i} interior deviates {} mm", interior_dev(&pr, &r, i));
        }
    }
    // Without the adaptive limits the same region has larger divergence and deviation: the
    // tighter limits were what held them.
    let (gp, gr) = solved(&g);
    let gimp: Vec<Vec<f64>> = pr.importance.clone().unwrap();
    let gworst = where_important(&gp, &gr, &gimp).iter().map(|x| x.0).fold(0.0, f64::max);
    assert!(gworst > 2.0, "global run: {gworst} mm");
    assert!((0..gr.panels.len()).any(|i| gp.layout.faces[gr.panels[i].segment].iter().any(|&v| vals[v as usize] == 1.0) && interior_dev(&gp, &gr, i) > 1.0));
    // A report whose listed limits disagree with the inputs fails the check.
    let mut tampered = r.clone();
    tampered.seams[0].divergence_limit_mm.as_mut().unwrap()[0] += 1.0;
    assert!(!check(&pr, &tampered).problems.is_empty());
}

/// The issue's own case: `library` with the importance from its path 1 (kink 1°–6°) against a
/// global 1° run. Path 1 sees part of the southern facade from every eye point, so the claim
/// is tested where importance really is 1, not only on explicit values.
#[test]
fn library_path_1_keeps_1_degree_where_importance_is_1_and_costs_less_than_global_1_degree() {
    let d = paneling::datasets::generate("library").expect("library");
    let (_, global) = solved(&d.to_project());
    let (pr, r) = solved(&d.to_project_with_path(0).expect("path 1"));
    assert!(r.valid && global.valid);
    let imp = pr.importance.clone().unwrap();
    let important = where_important(&pr, &r, &imp);
    assert!(important.len() > 500, "{} samples of importance 1", important.len());
    let worst = important.iter().map(|x| x.1).fold(0.0, f64::max);
    assert!(worst <= 1.0 + 1e-6, "kink {worst}° where importance is 1");
    assert!(r.total_cost < global.total_cost, "path 1 {} vs global 1° {}", r.total_cost, global.total_cost);
}
