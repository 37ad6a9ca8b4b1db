//! The seed's Fig. 3 comparison on the built-in façade: a planar-quad mesh, a conical one,
//! developable strips and the paneling solver at kink thresholds 1° and 0.25°, all with glass
//! costs: `cargo run --release --example fig3 [K]` (K: strip refinement, default 2, so each
//! quad becomes 2^K strips). Prints a markdown table.

use paneling::io::report::Report;
use paneling::rational::{pq_solution, strip_kinks, strips_solution, PqResult};
use paneling::solve::{solve, Method, NoProgress, Options};

fn row(label: &str, r: &Report, pq: Option<&PqResult>, seconds: f64) -> String {
    let planarity = pq.map(|p| format!("{:.1e}", p.planarity_max * 1e3)).unwrap_or_else(|| "–".into());
    format!(
        "| {label} | {} | {:.0} | {:.2} | {:.2e} | {:.1} | {planarity} | {} | {:.1} |",
        r.panels.len(), r.total_cost, r.summary.max_kink_deg, r.summary.max_divergence_mm, r.summary.max_deviation_mm, r.valid, seconds
    )
}

fn main() {
    let k: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(2);
    let project = paneling::datasets::project("facade").expect("facade");
    let t = &project.thresholds;
    println!(
        "**facade**, glass costs, divergence {} mm, deviation {} mm ({} quads; kink threshold 1° except where noted)\n",
        t.divergence_mm, t.deviation_mm, project.layout.faces.len()
    );
    println!("| method | panels | cost | max kink ° | max divergence mm | max deviation mm | planarity mm | valid | seconds |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut notes = Vec::new();
    let timed = |f: &dyn Fn() -> Result<(paneling::solve::Solution, PqResult), paneling::Error>| {
        let clock = std::time::Instant::now();
        let out = f();
        (out, clock.elapsed().as_secs_f64())
    };
    let runs: [(&str, Box<dyn Fn() -> _>); 3] = [
        ("PQ mesh", Box::new(|| pq_solution(&project, false))),
        ("conical PQ mesh", Box::new(|| pq_solution(&project, true))),
        ("strips", Box::new(|| strips_solution(&project, k))),
    ];
    for (label, run) in runs.iter() {
        let label = if *label == "strips" { format!("strips (2^{k} per quad)") } else { label.to_string() };
        match timed(run.as_ref()) {
            (Ok((sol, res)), s) => {
                println!("{}", row(&label, &sol.report, Some(&res), s));
                notes.push(format!(
                    "{label}: {} iterations, largest vertex move {:.0} mm, vertices ≤ {:.1} mm from F, conical residual {:.1e} rad",
                    res.iterations, res.max_move * 1e3, res.vertex_deviation_max * 1e3, res.conical_max
                ));
                if !res.strips.is_empty() {
                    let (within, across) = strip_kinks(&sol, &res.strips);
                    notes.push(format!(
                        "{label}: {} strips of {} quads; max kink {within:.2}° within a strip, {across:.2}° between strips",
                        res.strips.len(), res.strips.iter().map(|s| s.len()).max().unwrap_or(0)
                    ));
                }
            }
            (Err(e), s) => println!("| {label} | – | – | – | – | – | – | failed: {e} | {s:.1} |"),
        }
    }
    for kink in [1.0, 0.25] {
        let mut p = project.clone();
        p.thresholds.kink_deg = kink;
        let clock = std::time::Instant::now();
        let out = solve(&p, &Options { method: Method::Solve }, &mut NoProgress).expect("solve");
        println!("{}", row(&format!("solver, kink {kink}°"), &out.report, None, clock.elapsed().as_secs_f64()));
    }
    println!();
    for n in notes {
        println!("- {n}");
    }
}
