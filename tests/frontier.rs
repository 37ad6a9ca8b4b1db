//! The cost–quality frontier (SPEC section 8) and warm solves that never get dearer by
//! relaxing: monotone, every point re-verified by `quality::check` at its own thresholds, never
//! above a cold solve at the same point, the same file for 1 and 2 threads.

use paneling::io::frontier::{Frontier, Grid};
use paneling::io::project::Project;
use paneling::io::report_build::build_report;
use paneling::par;
use paneling::problem::Problem;
use paneling::quality::{check::check, metrics::{evaluate, panel_areas_m2}};
use paneling::solve::frontier::{frontier, project_at};
use paneling::solve::{solve, solve_warm, Method, NoProgress, Options};

fn run(p: &Project, grid: &Grid, threads: usize) -> Frontier {
    par::with_threads(threads, || frontier(p, grid, false, &|_, _| {}).expect("frontier").0).expect("pool")
}

/// Monotone, each point valid at its own thresholds (re-verified from its report by `check`),
/// and never above the point's own cold solve.
fn verify(p: &Project, f: &Frontier) {
    assert!(!f.partial);
    assert_eq!(f.points.len(), f.thresholds.len());
    for a in &f.points {
        for b in &f.points {
            if b.kink_deg >= a.kink_deg && b.divergence_mm >= a.divergence_mm {
                assert!(b.total_cost <= a.total_cost + 1e-9, "not monotone: {a:?} vs {b:?}");
            }
        }
    }
    for (i, pt) in f.points.iter().enumerate() {
        let problem = Problem::from_project(&project_at(p, pt.kink_deg, pt.divergence_mm)).unwrap();
        let pn = f.panelings[pt.paneling].rebuild(&problem).expect("rebuild");
        let ev = evaluate(&problem, &pn);
        let report = build_report(&problem, &pn, &ev, &panel_areas_m2(&problem, &pn), [("total".to_string(), 0.0)].into());
        let c = check(&problem, &report);
        assert!(c.ok(), "point {i}: check: {:?}, {} violations", c.problems, c.violations);
        assert!(pt.valid && report.valid);
        assert!((report.total_cost - pt.total_cost).abs() < 1e-9, "point {i}: cost {} vs {}", report.total_cost, pt.total_cost);
        assert_eq!(report.summary, pt.summary, "point {i}: summary");
        assert!(pt.total_cost <= pt.cold_cost + 1e-9, "point {i}: above its cold solve");
    }
    for (i, a) in f.panelings.iter().enumerate() {
        assert!(!f.panelings[..i].contains(a), "paneling {i} stored twice");
    }
}

#[test]
fn grid_frontier_is_monotone_verified_and_the_same_for_1_and_2_threads() {
    let p = paneling::datasets::grid::project(100);
    let grid = Grid::new(vec![0.25, 1.0, 4.0], vec![1.0, 5.0]).unwrap();
    let one = run(&p, &grid, 1);
    let two = run(&p, &grid, 2);
    assert_eq!(one.to_json(), two.to_json(), "the file differs between 1 and 2 threads");
    verify(&p, &one);
    // The loosest point is no dearer than the tightest, and the grid is not flat.
    let (first, last) = (&one.points[0], one.points.last().unwrap());
    assert!(last.total_cost < first.total_cost, "tightest {} loosest {}", first.total_cost, last.total_cost);
    // The file reads back as it was written, and a foreign or broken one is refused.
    let back = Frontier::from_json("f.json", one.to_json().as_bytes()).expect("reads back");
    assert_eq!(back, one);
    let mut bad = one.clone();
    bad.points[0].paneling = 99;
    assert!(Frontier::from_json("f.json", bad.to_json().as_bytes()).unwrap_err().contains("paneling 99"));
    assert!(Frontier::from_json("f.json", b"{\"format\": 1}").unwrap_err().starts_with("f.json: not a frontier file"));
    let other = paneling::datasets::grid::project(64);
    assert_ne!(paneling::io::frontier::project_hash(&other), one.project_hash);
    let csv = one.csv();
    assert_eq!(csv.lines().count(), 1 + grid.len());
}

#[test]
fn facade_frontier_points_are_never_above_a_cold_solve() {
    let p = paneling::datasets::project("facade").unwrap();
    let grid = Grid::new(vec![0.5, 2.0], vec![3.0]).unwrap();
    let f = run(&p, &grid, 2);
    verify(&p, &f);
    for pt in &f.points {
        let cold = solve(&project_at(&p, pt.kink_deg, pt.divergence_mm), &Options { method: Method::Solve }, &mut NoProgress).unwrap();
        assert!(pt.total_cost <= cold.report.total_cost + 1e-9, "kink {}: frontier {} above cold {}", pt.kink_deg, pt.total_cost, cold.report.total_cost);
    }
}

#[test]
fn solve_reports_are_the_same_for_1_and_2_threads() {
    let p = paneling::datasets::grid::project(100);
    let report = |n| {
        let mut r = par::with_threads(n, || solve(&p, &Options { method: Method::Solve }, &mut NoProgress).unwrap().report).unwrap();
        r.seconds.clear();
        r.to_json()
    };
    assert_eq!(report(1), report(2));
}

#[test]
fn a_warm_sweep_is_monotone_and_comes_back_to_its_first_paneling() {
    let p = paneling::datasets::grid::project(100);
    let mut warm = None;
    let opts = Options { method: Method::Solve };
    let mut costs = Vec::new();
    for k in [0.25, 0.5, 1.0, 2.0, 4.0] {
        let r = solve_warm(&project_at(&p, k, 3.0), &opts, &mut NoProgress, &mut warm).unwrap().report;
        assert!(r.valid, "kink {k}");
        costs.push(r.total_cost);
    }
    assert!(costs.windows(2).all(|w| w[1] <= w[0] + 1e-9), "a warm sweep got dearer: {costs:?}");
    // Back to a tighter kink: never dearer than what was solved there before.
    let again = solve_warm(&project_at(&p, 0.5, 3.0), &opts, &mut NoProgress, &mut warm).unwrap().report;
    assert!(again.valid && again.total_cost <= costs[1] + 1e-9, "0.5° again: {} after {}", again.total_cost, costs[1]);
    // A looser divergence keeps the known panelings as candidates (the fits are redone).
    let looser = solve_warm(&project_at(&p, 4.0, 6.0), &opts, &mut NoProgress, &mut warm).unwrap().report;
    assert!(looser.valid && looser.total_cost <= costs[4] + 1e-9, "divergence 6 mm: {} above {}", looser.total_cost, costs[4]);
}
