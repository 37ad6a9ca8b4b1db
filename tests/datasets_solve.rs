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
