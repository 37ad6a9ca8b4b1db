//! The built-in datasets with both cost presets: the solver is valid and beats the local-fit
//! baseline, which beats all-custom; every report passes `check`.

use paneling::cost::CostSpec;
use paneling::problem::Problem;
use paneling::quality::check::check;
use paneling::solve::{solve, Method, NoProgress, Options};

fn case(name: &str, preset: &str) {
    let mut p = paneling::datasets::project(name).expect("dataset");
    p.costs = CostSpec::Preset(preset.into());
    let run = |method| solve(&p, &Options { method }, &mut NoProgress).expect("solve").report;
    let custom = run(Method::Custom);
    let local = run(Method::Local);
    let solver = run(Method::Solve);
    eprintln!("{name}/{preset}: solver {:.1} (valid {}), local {:.1}, custom {:.1}", solver.total_cost, solver.valid, local.total_cost, custom.total_cost);
    assert!(solver.valid && local.valid && custom.valid);
    assert!(solver.total_cost < local.total_cost, "solver {} vs local {}", solver.total_cost, local.total_cost);
    assert!(local.total_cost < custom.total_cost);
    let problem = Problem::from_project(&p).unwrap();
    let c = check(&problem, &solver);
    assert!(c.ok(), "{name}: check found {:?}", &c.problems[..c.problems.len().min(5)]);
}

#[test]
fn facade_glass_and_metal() {
    case("facade", "glass");
    case("facade", "metal");
}

#[test]
fn tower_glass_and_metal() {
    case("tower", "glass");
    case("tower", "metal");
}

#[test]
fn library_glass_and_metal() {
    case("library", "metal");
    case("library", "glass");
}

/// The seed's Fig. 9: panels restricted to one type (custom still the last resort). Every
/// segment whose own cylinder (or cone) fits must keep that option in the discrete step at the
/// strict share; before `depot::own_fallbacks` the cylinders-only façade cost 3007.6 with 257
/// custom panels against the local fit's 2455.2 with 179.
#[test]
fn facade_with_one_curved_type_beats_the_local_fit() {
    for ty in ["cylinder", "cone"] {
        let mut p = paneling::datasets::project("facade").expect("dataset");
        p.types = vec![ty.to_string()];
        let run = |method| solve(&p, &Options { method }, &mut NoProgress).expect("solve").report;
        let (local, solver) = (run(Method::Local), run(Method::Solve));
        let custom = |r: &paneling::io::report::Report| r.summary.panels_by_type.get("custom").copied().unwrap_or(0);
        eprintln!("facade, {ty} only: solver {:.1} ({} custom), local {:.1} ({} custom)", solver.total_cost, custom(&solver), local.total_cost, custom(&local));
        assert!(solver.valid && local.valid);
        assert!(solver.total_cost < local.total_cost, "{ty}: solver {} vs local {}", solver.total_cost, local.total_cost);
        assert!(custom(&solver) <= custom(&local), "{ty}: every segment the local fit keeps off custom stays off it");
        let c = check(&Problem::from_project(&p).unwrap(), &solver);
        assert!(c.ok(), "{ty}: check found {:?}", &c.problems[..c.problems.len().min(5)]);
    }
}

/// The k-means baselines (the seed's Fig. 7 b, c) place each panel where its segment is, on
/// its cluster's radius: their divergence shows the shared radius's misfit, not a lost
/// placement. Registering from the segment's own-fit motion alone left the radius difference
/// as an offset, and on `facade` a near-flat cluster of huge radius put panels 111 m away.
#[test]
fn kmeans_baselines_keep_every_panel_at_its_segment() {
    use paneling::solve::baseline::KMeansOn;
    let p = paneling::datasets::project("facade").expect("dataset");
    for on in [KMeansOn::Radius, KMeansOn::Curvature] {
        let r = solve(&p, &Options { method: Method::KMeans { k: 3, on, repair: false } }, &mut NoProgress).expect("solve").report;
        assert!(r.summary.max_divergence_mm < 100.0, "{on:?}: max divergence {} mm", r.summary.max_divergence_mm);
        assert!(r.summary.max_deviation_mm < 100.0, "{on:?}: max deviation {} mm", r.summary.max_deviation_mm);
    }
}

/// k-means at the solver's thresholds (`--repair`: the guarantee makes it valid) costs more than
/// the solver, with every type and with cylinders only (the seed's Fig. 9 setting), for 3, 10
/// and 30 molds.
#[test]
fn repaired_kmeans_costs_more_than_the_solver() {
    use paneling::solve::baseline::KMeansOn;
    for types in [None, Some(vec!["cylinder".to_string()])] {
        let mut p = paneling::datasets::project("facade").expect("dataset");
        if let Some(t) = types.clone() {
            p.types = t;
        }
        let solver = solve(&p, &Options { method: Method::Solve }, &mut NoProgress).expect("solve").report;
        for k in [3, 10, 30] {
            for on in [KMeansOn::Radius, KMeansOn::Curvature] {
                let r = solve(&p, &Options { method: Method::KMeans { k, on, repair: true } }, &mut NoProgress).expect("solve").report;
                eprintln!("facade {types:?}: k-means {on:?} k={k} repaired {:.1} (valid {}), solver {:.1}", r.total_cost, r.valid, solver.total_cost);
                assert!(r.valid, "{types:?} {on:?} {k}: repaired k-means is valid");
                assert!(r.total_cost > solver.total_cost, "{types:?} {on:?} {k}: k-means {} vs solver {}", r.total_cost, solver.total_cost);
            }
        }
    }
}
