//! Prints the result tables of docs/results.md (the seed's Fig. 12 layout) for the built-in datasets:
//! `cargo run --release --example tables [facade tower library]`.

use paneling::cost::CostSpec;
use paneling::io::report::Report;
use paneling::solve::{solve, Method, NoProgress, Options};

const TYPES: [&str; 7] = ["plane", "cylinder", "cone", "paraboloid", "torus", "cubic", "custom"];

fn row(label: &str, r: &Report) -> String {
    let cell = |m: &std::collections::BTreeMap<String, usize>, t: &str| m.get(t).map(|n| n.to_string()).unwrap_or_else(|| "-".into());
    let molds: Vec<String> = TYPES.iter().map(|t| cell(&r.summary.molds_by_type, t)).collect();
    let panels: Vec<String> = TYPES.iter().map(|t| cell(&r.summary.panels_by_type, t)).collect();
    format!(
        "| {label} | {} | {} | {:.1} | {:.1}% | {:.2} | {:.3} | {:.2} | {} |",
        molds.join("/"), panels.join("/"), r.total_cost, 100.0 * r.savings,
        r.summary.max_divergence_mm, r.summary.max_kink_deg, r.seconds["total"], r.valid
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let names: Vec<&str> = if args.is_empty() { paneling::datasets::NAMES.to_vec() } else { args.iter().map(|s| s.as_str()).collect() };
    for name in names {
        let d = paneling::datasets::generate(name).expect("dataset name");
        for preset in ["glass", "metal"] {
            let mut p = d.to_project();
            p.costs = CostSpec::Preset(preset.into());
            println!("\n**{name}**, {preset} costs, kink {}°, divergence {} mm, deviation {} mm ({} panels)\n", p.thresholds.kink_deg, p.thresholds.divergence_mm, p.thresholds.deviation_mm, p.layout.faces.len());
            println!("| method | molds (plane/cyl/cone/parab/torus/cubic/custom) | panels (same order) | cost | savings vs custom | max div. mm | max kink ° | seconds | valid |");
            println!("|---|---|---|---|---|---|---|---|---|");
            for (label, method) in [("custom", Method::Custom), ("local", Method::Local), ("solver", Method::Solve)] {
                let out = solve(&p, &Options { method }, &mut NoProgress).expect("solve");
                println!("{}", row(label, &out.report));
            }
        }
    }
}
