//! The seed's Fig. 9 on the built-in façade: panels restricted to cylinders (custom still the
//! last resort), the local fit (each segment its own cylinder) against the paneling solver,
//! glass costs, at the façade's thresholds. Prints a markdown table and the two cumulative
//! histograms of divergence and kink (share of seam samples at or under each value), as the
//! seed's Fig. 9c plots them: `cargo run --release --example fig9`. The page shows the same with
//! the mold types limited to cylinders, the "axes" toggle (magenta) and its histograms.

use paneling::io::report::Report;
use paneling::problem::Problem;
use paneling::quality::check::check;
use paneling::solve::{solve, Method, NoProgress, Options};

/// Divergence (mm, every seam sample) and kink (°, non-sharp seams) of a report, re-derived
/// by `check` from the mold equations; also whether `check` agrees with the report.
fn samples(problem: &Problem, r: &Report) -> (Vec<f64>, Vec<f64>, bool) {
    let c = check(problem, r);
    let mut div = Vec::new();
    let mut kink = Vec::new();
    for (s, k) in r.seams.iter().zip(&c.kink_deg) {
        for (i, (a, b)) in s.points_i.iter().zip(&s.points_j).enumerate() {
            div.push(glam::DVec3::from_array(*a).distance(glam::DVec3::from_array(*b)) / problem.mm());
            if !s.sharp {
                kink.push(k[i]);
            }
        }
    }
    (div, kink, c.problems.is_empty() && c.violations == r.summary.violations)
}

/// Share of `v` at or under `x`, in per cent.
fn share(v: &[f64], x: f64) -> f64 {
    100.0 * v.iter().filter(|&&y| y <= x).count() as f64 / v.len().max(1) as f64
}

fn main() {
    let mut p = paneling::datasets::project("facade").expect("facade");
    p.types = vec!["cylinder".into()];
    let problem = Problem::from_project(&p).expect("valid project");
    let t = p.thresholds;
    println!(
        "**facade**, cylinders only, glass costs, kink {}°, divergence {} mm, deviation {} mm ({} panels)\n",
        t.kink_deg, t.divergence_mm, t.deviation_mm, p.layout.faces.len()
    );
    println!("| method | cylinder molds | cylinder panels | custom panels | cost | max div. mm | max kink ° | valid | check agrees |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut hist = Vec::new();
    for (label, method) in [("local fit (Fig. 9a)", Method::Local), ("solver (Fig. 9b)", Method::Solve)] {
        let r = solve(&p, &Options { method }, &mut NoProgress).expect("solve").report;
        let (div, kink, agrees) = samples(&problem, &r);
        let n = |m: &std::collections::BTreeMap<String, usize>, k: &str| m.get(k).copied().unwrap_or(0);
        println!(
            "| {label} | {} | {} | {} | {:.1} | {:.2} | {:.3} | {} | {agrees} |",
            n(&r.summary.molds_by_type, "cylinder"), n(&r.summary.panels_by_type, "cylinder"), n(&r.summary.panels_by_type, "custom"),
            r.total_cost, r.summary.max_divergence_mm, r.summary.max_kink_deg, r.valid
        );
        hist.push((label, div, kink));
    }
    let fractions = [0.1, 0.25, 0.5, 0.75, 1.0];
    println!("\nCumulative histograms (Fig. 9c): share of the seam samples at or under a fraction of the threshold.\n");
    let head: Vec<String> = fractions.iter().map(|f| format!("≤ {:.0}%", 100.0 * f)).collect();
    println!("| method | measure | {} |", head.join(" | "));
    println!("|---|---|{}", "---|".repeat(fractions.len()));
    for (label, div, kink) in &hist {
        for (name, v, limit) in [("divergence", div, t.divergence_mm), ("kink", kink, t.kink_deg)] {
            let cells: Vec<String> = fractions.iter().map(|f| format!("{:.1}%", share(v, f * limit))).collect();
            println!("| {label} | {name} | {} |", cells.join(" | "));
        }
    }
}
