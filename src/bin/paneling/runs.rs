//! The `paneling` commands over many thresholds: `sweep` (one CSV row per setting, warm
//! where it can, never dearer by relaxing), `frontier` (SPEC section 8) and the frontier
//! benchmark of `bench --frontier`.

use std::path::Path;

use paneling::solve::{self, Options};

use super::{load_input, write_atomic, Bar, Fail, InputArgs};

pub(super) fn run_sweep(input: &InputArgs, cold: bool, out: &Path) -> Result<(), Fail> {
    let (kinks, divergences) = (&input.kink_deg, &input.divergence_mm);
    for v in kinks.iter().chain(divergences) {
        if !(v.is_finite() && *v > 0.0) {
            return Err(Fail(2, format!("sweep: thresholds must be positive numbers, got {v}")));
        }
    }
    let base = load_input(&InputArgs { kink_deg: Vec::new(), divergence_mm: Vec::new(), ..input.clone() })?;
    // Ascending, so that each point has the panelings of the tighter points as candidates.
    let sorted = |v: &[f64], d: f64| {
        let mut v = if v.is_empty() { vec![d] } else { v.to_vec() };
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (kinks, divs) = (sorted(kinks, base.thresholds.kink_deg), sorted(divergences, base.thresholds.divergence_mm));
    const TYPES: [&str; 7] = ["plane", "cylinder", "cone", "paraboloid", "torus", "cubic", "custom"];
    let mut csv = String::from("kink_deg,divergence_mm,total_cost,all_custom_cost,savings,molds,panels");
    for t in TYPES {
        csv.push_str(&format!(",molds_{t},panels_{t}"));
    }
    csv.push_str(",max_kink_deg,max_divergence_mm,max_deviation_mm,valid,seconds\n");
    let options = Options::from_project(&base)?;
    let total = kinks.len() * divs.len();
    let mut warm = None;
    // Divergence outer, kink inner: consecutive points share a divergence and warm-start; every
    // solve gets the valid panelings of the points before it (no looser) as candidates.
    for (n, (d, k)) in divs.iter().flat_map(|d| kinks.iter().map(move |k| (d, k))).enumerate() {
        let mut p = base.clone();
        p.thresholds.kink_deg = *k;
        p.thresholds.divergence_mm = *d;
        eprintln!("sweep {}/{total}: kink {k}°, divergence {d} mm", n + 1);
        let mut bar = Bar::new();
        if cold {
            warm = solve::Warm::forget_fits(warm);
        }
        let r = solve::solve_warm(&p, &options, &mut bar, &mut warm)?.report;
        bar.0.finish_and_clear();
        let get = |m: &std::collections::BTreeMap<String, usize>, t: &str| m.get(t).copied().unwrap_or(0);
        csv.push_str(&format!("{k},{d},{},{},{},{},{}", r.total_cost, r.all_custom_cost, r.savings, r.molds.len(), r.panels.len()));
        for t in TYPES {
            csv.push_str(&format!(",{},{}", get(&r.summary.molds_by_type, t), get(&r.summary.panels_by_type, t)));
        }
        csv.push_str(&format!(",{},{},{},{},{}\n", r.summary.max_kink_deg, r.summary.max_divergence_mm, r.summary.max_deviation_mm, r.valid, r.seconds["total"]));
    }
    write_atomic(out, csv.as_bytes())
}

pub(super) fn run_frontier(input: &InputArgs, out: &Path, csv: Option<&Path>, reports: Option<&Path>) -> Result<(), Fail> {
    use paneling::io::frontier::Grid;
    let base = load_input(&InputArgs { kink_deg: Vec::new(), divergence_mm: Vec::new(), ..input.clone() })?;
    let kinks = if input.kink_deg.is_empty() { vec![base.thresholds.kink_deg] } else { input.kink_deg.clone() };
    let divs = if input.divergence_mm.is_empty() { vec![base.thresholds.divergence_mm] } else { input.divergence_mm.clone() };
    let grid = Grid::new(kinks, divs).map_err(|e| Fail(2, e))?;
    if let Some(dir) = reports {
        std::fs::create_dir_all(dir).map_err(|e| Fail(1, format!("{}: cannot create: {e}", dir.display())))?;
    }
    eprintln!("frontier: {} kinks x {} divergences = {} points on {} thread(s)", grid.kink_deg.len(), grid.divergence_mm.len(), grid.len(), paneling::par::threads());
    let done = std::sync::atomic::AtomicUsize::new(0);
    let (f, reps) = paneling::solve::frontier::frontier(&base, &grid, reports.is_some(), &|_, c| {
        let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        eprintln!("  {n}/{}: kink {}°, divergence {} mm: cold cost {:.2} (valid {}) in {:.2} s", grid.len(), c.kink_deg, c.divergence_mm, c.total_cost, c.valid, c.seconds);
    })?;
    write_atomic(out, f.to_json().as_bytes())?;
    if let Some(p) = csv {
        write_atomic(p, f.csv().as_bytes())?;
    }
    if let Some(dir) = reports {
        for (i, r) in reps.iter().enumerate() {
            write_atomic(&dir.join(format!("point-{i}.json")), r.to_json().as_bytes())?;
        }
    }
    for p in &f.points {
        let from = if p.found_at == grid.index_of(p.kink_deg, p.divergence_mm).unwrap_or(usize::MAX) { String::new() } else {
            let (k, d) = grid.thresholds(p.found_at);
            format!(" (the paneling solved at kink {k}°, divergence {d} mm)")
        };
        eprintln!("kink {}°, divergence {} mm: cost {:.2}, cold {:.2}, valid {}{from}", p.kink_deg, p.divergence_mm, p.total_cost, p.cold_cost, p.valid);
    }
    eprintln!("{} distinct panelings; written to {}", f.panelings.len(), out.display());
    Ok(())
}

pub(super) fn bench_frontier(name: &str, threads: &[usize], runs: usize, load: &dyn Fn() -> String) -> Result<(), Fail> {
    use paneling::bench;
    if threads.is_empty() || threads.contains(&0) {
        return Err(Fail(2, "--frontier-threads: give thread counts of at least 1".into()));
    }
    println!("machine: {}; load average (1 min) at start: {}", bench::Machine::detect(), load());
    println!("frontier of {name}: kink {:?} x divergence {:?}, {runs} round(s) of thread counts {threads:?}; wall-clock seconds", bench::FRONTIER_KINKS, bench::FRONTIER_DIVERGENCES);
    let t = bench::time_frontier(name, threads, runs, &mut |r, n, s| eprintln!("  round {}/{runs}: {n} thread(s) {s:.2} s", r + 1)).map_err(|e| Fail(2, e))?;
    println!("\n| threads | runs | median s | min s | max s | speed-up vs {} |\n|---:|---:|---:|---:|---:|---:|", threads[0]);
    let base = bench::median(&t[0].1);
    for (n, secs) in &t {
        let m = bench::median(secs);
        let (lo, hi) = secs.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        println!("| {n} | {} | {m:.2} | {lo:.2} | {hi:.2} | {:.2}x |", secs.len(), base / m);
    }
    println!("the same FRONTIER.json for every thread count; load average (1 min) at the end: {}", load());
    Ok(())
}
