//! Stress benchmark (not a test): a large layout over a gently double-curved height field,
//! solved natively; prints the wall time per stage and the peak memory.
//!
//! `cargo run --release --example stress -- 10000` (the argument is the number of panels,
//! default 10 000; the layout is `paneling::datasets::grid`: the nearest `nu × nv` grid of
//! square ~1.5 m panels, each 4 × 4 quads of F). `paneling bench` times the same layouts.

use std::time::Instant;

use paneling::datasets::grid;
use paneling::problem::Problem;
use paneling::solve::{solve, Method, Options, Progress};

/// Prints each stage once, with the time since the start.
struct Stages {
    start: Instant,
    last: String,
}

impl Progress for Stages {
    fn report(&mut self, stage: &str, fraction: f64) {
        if stage != self.last {
            eprintln!("  {:>8.2} s  {stage} ({:.0} %)", self.start.elapsed().as_secs_f64(), 100.0 * fraction);
            self.last = stage.to_string();
        }
    }
}

/// Peak resident memory (VmHWM) in MiB, from /proc/self/status (Linux).
fn peak_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn main() {
    let panels: usize = std::env::args().nth(1).map(|a| a.parse().expect("panel count")).unwrap_or(10_000);
    let (nu, nv) = grid::dims(panels);
    let t0 = Instant::now();
    let project = grid::project(panels);
    let side = grid::SIDE;
    println!(
        "stress: {nu} x {nv} = {} panels of {side} m, F {} triangles, layout {} vertices",
        nu * nv,
        project.surface.triangles.len(),
        project.layout.vertices.len()
    );
    let t_build = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let problem = Problem::from_project(&project).expect("problem");
    let t_problem = t1.elapsed().as_secs_f64();
    println!("problem: {} seams, {} samples", problem.layout.seams().count(), problem.segments.iter().map(|s| s.points.len()).sum::<usize>());
    drop(problem);
    let t2 = Instant::now();
    let mut progress = Stages { start: t2, last: String::new() };
    let out = solve(&project, &Options { method: Method::Solve }, &mut progress).expect("solve");
    let t_solve = t2.elapsed().as_secs_f64();
    let r = &out.report;
    println!("molds by type: {:?}", r.summary.molds_by_type);
    println!("panels by type: {:?}", r.summary.panels_by_type);
    println!(
        "valid {}  violations {}  cost {:.1} (all custom {:.1}, savings {:.1} %)  max divergence {:.3} mm  max kink {:.3} deg",
        r.valid,
        r.summary.violations,
        r.total_cost,
        r.all_custom_cost,
        100.0 * r.savings,
        r.summary.max_divergence_mm,
        r.summary.max_kink_deg
    );
    let stages: Vec<String> = r.seconds.iter().map(|(k, v)| format!("{k} {v:.2}")).collect();
    println!("solver seconds: {}", stages.join(", "));
    println!("wall: build {t_build:.2} s, problem {t_problem:.2} s, solve {t_solve:.2} s, total {:.2} s", t0.elapsed().as_secs_f64());
    match peak_mib() {
        Some(m) => println!("peak memory (VmHWM): {m:.0} MiB"),
        None => println!("peak memory: unavailable (no /proc/self/status)"),
    }
}
