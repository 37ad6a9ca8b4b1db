//! The benchmark harness behind `paneling bench`: times every solver stage (the report's
//! `seconds`: load, fit, register, judge, discrete, refit, continuous, guarantee, verify,
//! total; any other stage the solver reports is shown after them) on
//! the built-in datasets and on generated grid layouts ([`crate::datasets::grid`]), several runs
//! each; medians, a markdown table, CSV rows, and the growth exponent of the total time in the
//! panel count. No clock of its own: the times are the solver's own stage times, except for
//! the frontier benchmark ([`time_frontier`]: a whole `paneling frontier` run, wall clock, at
//! several thread counts side by side).

use std::collections::BTreeMap;

use crate::datasets;
use crate::io::error::Error;
use crate::io::project::Project;
use crate::io::report::Report;
use crate::solve::{self, NoProgress, Options};

/// The report's stages, in pipeline order (`total` last).
pub const STAGES: [&str; 10] = ["load", "fit", "register", "judge", "discrete", "refit", "continuous", "guarantee", "verify", "total"];
/// Panel counts of the generated layouts (cases `n100`, `n400`, ...).
pub const GRID_SIZES: [usize; 5] = [100, 400, 1200, 5000, 10000];
/// Generated layouts of at least this many panels are "big": they run `runs_big` times.
pub const BIG: usize = 5000;
/// Generated layouts of at least this many panels enter the growth fit.
pub const GROWTH_FROM: usize = 1200;

/// Kink threshold factor of a warm case's re-solve (`facade-warm`: facade solved cold at its
/// kink threshold, then re-solved warm at 1.5 × it, as after a slider move; only the re-solve
/// is timed).
pub const WARM_KINK_FACTOR: f64 = 1.5;

/// Every case name, in the default order: the datasets, their warm re-solves, the grids.
pub fn case_names() -> Vec<String> {
    let sets = datasets::NAMES.iter().map(|s| s.to_string());
    let warm = datasets::NAMES.iter().map(|s| format!("{s}-warm"));
    sets.chain(warm).chain(GRID_SIZES.iter().map(|n| format!("n{n}"))).collect()
}

/// One benchmark input.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    pub project: Project,
    /// Layout faces (for a grid, the nearest `nu × nv` to the asked-for count).
    pub panels: usize,
    /// The asked-for panel count of a generated layout; None for a dataset.
    pub grid: Option<usize>,
    /// A warm case: each run re-solves warm after a cold solve, at [`WARM_KINK_FACTOR`] × the
    /// kink threshold.
    pub warm: bool,
}

impl Case {
    /// Builds a case by name: a dataset (`facade`, `tower`, `library`) or a generated layout
    /// `nN` with N one of [`GRID_SIZES`].
    pub fn build(name: &str) -> Result<Case, String> {
        let unknown = || format!("unknown bench case {name:?} (one of {})", case_names().join(", "));
        let (base, warm) = match name.strip_suffix("-warm") {
            Some(b) => (b, true),
            None => (name, false),
        };
        let (project, grid) = if let Some(d) = datasets::generate(base) {
            (d.to_project(), None)
        } else if warm {
            return Err(unknown());
        } else {
            let n: usize = name.strip_prefix('n').and_then(|s| s.parse().ok()).ok_or_else(unknown)?;
            if !GRID_SIZES.contains(&n) {
                return Err(unknown());
            }
            (datasets::grid::project(n), Some(n))
        };
        Ok(Case { name: name.to_string(), panels: project.layout.faces.len(), project, grid, warm })
    }

    /// Whether this case runs `runs_big` times instead of `runs`.
    pub fn big(&self) -> bool {
        self.grid.is_some_and(|n| n >= BIG)
    }
}

/// Parses a comma-separated list of case names (`--only`), checking each; keeps the order,
/// drops repeats.
pub fn parse_only(list: &[String]) -> Result<Vec<String>, String> {
    let mut out: Vec<String> = Vec::new();
    for name in list.iter().flat_map(|s| s.split(',')).map(str::trim).filter(|s| !s.is_empty()) {
        if !case_names().iter().any(|c| c == name) {
            return Err(format!("unknown bench case {name:?} (one of {})", case_names().join(", ")));
        }
        if !out.iter().any(|c| c == name) {
            out.push(name.to_string());
        }
    }
    if out.is_empty() {
        return Err(format!("--only names no case (one of {})", case_names().join(", ")));
    }
    Ok(out)
}

/// The stage times of every run of one case.
#[derive(Debug, Clone)]
pub struct Timing {
    pub case: String,
    pub panels: usize,
    pub grid: Option<usize>,
    /// One `seconds` map per run.
    pub runs: Vec<BTreeMap<String, f64>>,
}

/// Median, min and max of one stage over the runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stat {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

/// The median of `v` (the mean of the two middle values for an even count); NaN when empty.
pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    match s.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => s[n / 2],
        n => 0.5 * (s[n / 2 - 1] + s[n / 2]),
    }
}

impl Timing {
    /// The stages seen in the runs: [`STAGES`] order first, then any others by name.
    pub fn stages(&self) -> Vec<String> {
        let mut seen: Vec<String> = STAGES.iter().filter(|s| self.runs.iter().any(|r| r.contains_key(**s))).map(|s| s.to_string()).collect();
        for r in &self.runs {
            for k in r.keys() {
                if !seen.contains(k) {
                    seen.push(k.clone());
                }
            }
        }
        seen
    }

    /// Statistics of `stage` over the runs (a run without the stage counts as 0 s).
    pub fn stat(&self, stage: &str) -> Option<Stat> {
        if self.runs.is_empty() {
            return None;
        }
        let v: Vec<f64> = self.runs.iter().map(|r| r.get(stage).copied().unwrap_or(0.0)).collect();
        Some(Stat { median: median(&v), min: v.iter().copied().fold(f64::INFINITY, f64::min), max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max) })
    }
}

/// Solves `case` `runs` times (the cost-minimising method, no progress) and collects the
/// report's stage times; `on_run(k, report)` is called after run k (0-based). A warm case's
/// run is a cold solve (not timed) and the warm re-solve after the kink change (timed).
pub fn time_case(case: &Case, runs: usize, on_run: &mut dyn FnMut(usize, &Report)) -> Result<Timing, Error> {
    let options = Options::from_project(&case.project)?;
    let mut out = Timing { case: case.name.clone(), panels: case.panels, grid: case.grid, runs: Vec::with_capacity(runs) };
    // A warm case's re-solve input: the kink threshold moved.
    let moved = case.warm.then(|| {
        let mut m = case.project.clone();
        m.thresholds.kink_deg *= WARM_KINK_FACTOR;
        m
    });
    for k in 0..runs {
        let sol = if let Some(moved) = &moved {
            let mut warm = None;
            solve::solve_warm(&case.project, &options, &mut NoProgress, &mut warm)?;
            solve::solve_warm(moved, &options, &mut NoProgress, &mut warm)?
        } else {
            solve::solve(&case.project, &options, &mut NoProgress)?
        };
        on_run(k, &sol.report);
        out.runs.push(sol.report.seconds);
    }
    Ok(out)
}

/// The union of the cases' stages, in [`Timing::stages`] order.
fn all_stages(timings: &[Timing]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for t in timings {
        for s in t.stages() {
            if !out.contains(&s) {
                out.push(s);
            }
        }
    }
    // Keep `total` last even when a later case brought an extra stage.
    if let Some(i) = out.iter().position(|s| s == "total") {
        let t = out.remove(i);
        out.push(t);
    }
    out
}

/// A markdown table: one row per case, one column per stage, medians in seconds.
pub fn table(timings: &[Timing]) -> String {
    let stages = all_stages(timings);
    let mut s = format!("| case | panels | runs | {} |\n", stages.join(" | "));
    s.push_str(&format!("|---|---:|---:|{}\n", "---:|".repeat(stages.len())));
    for t in timings {
        let cells: Vec<String> = stages.iter().map(|st| t.stat(st).map_or("–".into(), |x| format_seconds(x.median))).collect();
        s.push_str(&format!("| {} | {} | {} | {} |\n", t.case, t.panels, t.runs.len(), cells.join(" | ")));
    }
    s
}

/// Seconds with three significant digits (at least two decimals below 10 s).
pub fn format_seconds(x: f64) -> String {
    if x >= 100.0 {
        format!("{x:.0}")
    } else if x >= 10.0 {
        format!("{x:.1}")
    } else if x >= 0.01 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    }
}

/// CSV: header `case,panels,stage,median_s,min_s,max_s,runs`, one row per case and stage.
pub fn csv(timings: &[Timing]) -> String {
    let mut s = String::from("case,panels,stage,median_s,min_s,max_s,runs\n");
    for t in timings {
        for st in t.stages() {
            let x = t.stat(&st).expect("a case with stages has runs");
            s.push_str(&format!("{},{},{},{:.6},{:.6},{:.6},{}\n", t.case, t.panels, st, x.median, x.min, x.max, t.runs.len()));
        }
    }
    s
}

/// The fitted growth of the total time in the panel count.
#[derive(Debug, Clone, PartialEq)]
pub struct Growth {
    /// Least-squares slope of ln(total median) against ln(panels).
    pub exponent: f64,
    /// (case, panels, total median) of the fitted points.
    pub points: Vec<(String, usize, f64)>,
}

/// The growth exponent over the generated layouts of at least [`GROWTH_FROM`] panels; None
/// with fewer than two such cases.
pub fn growth(timings: &[Timing]) -> Option<Growth> {
    let points: Vec<(String, usize, f64)> = timings
        .iter()
        .filter(|t| t.grid.is_some_and(|n| n >= GROWTH_FROM))
        .filter_map(|t| t.stat("total").map(|x| (t.case.clone(), t.panels, x.median)))
        .filter(|p| p.2 > 0.0)
        .collect();
    let exponent = slope(&points.iter().map(|p| ((p.1 as f64).ln(), p.2.ln())).collect::<Vec<_>>())?;
    Some(Growth { exponent, points })
}

/// Least-squares slope of y on x; None with fewer than two distinct x.
pub fn slope(xy: &[(f64, f64)]) -> Option<f64> {
    let n = xy.len() as f64;
    let (mx, my) = (xy.iter().map(|p| p.0).sum::<f64>() / n, xy.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (xy.len() >= 2 && sxx > 1e-12).then(|| sxy / sxx)
}

/// The machine the bench runs on.
#[derive(Debug, Clone, PartialEq)]
pub struct Machine {
    /// CPU model from /proc/cpuinfo (`model name`), or "unknown CPU".
    pub cpu: String,
    /// Logical cores available to this process.
    pub cores: usize,
}

impl Machine {
    pub fn detect() -> Machine {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|s| s.lines().find(|l| l.starts_with("model name")).and_then(|l| l.split_once(':')).map(|(_, v)| v.trim().to_string()))
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| "unknown CPU".into());
        let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
        Machine { cpu, cores }
    }
}

impl std::fmt::Display for Machine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}, {} core{}", self.cpu, self.cores, if self.cores == 1 { "" } else { "s" })
    }
}

/// The 1-minute load average from /proc/loadavg (Linux), to judge how noisy a run was.
pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg").ok()?.split_whitespace().next()?.parse().ok()
}


/// The frontier benchmark's grid: SPEC section 8's example axes (4 kinks × 2 divergences).
pub const FRONTIER_KINKS: [f64; 4] = [0.5, 1.0, 2.0, 4.0];
pub const FRONTIER_DIVERGENCES: [f64; 2] = [3.0, 10.0];

/// Wall-clock seconds of whole frontier runs of dataset `name` on [`FRONTIER_KINKS`] ×
/// [`FRONTIER_DIVERGENCES`], `runs` rounds, each round once per thread count in `threads` (one
/// after the other, so that the counts see the same machine load). Also checks that every
/// thread count gives the same file. Returns, per thread count, the seconds of its runs.
pub fn time_frontier(name: &str, threads: &[usize], runs: usize, on_run: &mut dyn FnMut(usize, usize, f64)) -> Result<Vec<(usize, Vec<f64>)>, String> {
    let project = datasets::project(name).ok_or_else(|| format!("unknown dataset {name:?} (facade, tower, library)"))?;
    let grid = crate::io::frontier::Grid::new(FRONTIER_KINKS.to_vec(), FRONTIER_DIVERGENCES.to_vec())?;
    let mut out: Vec<(usize, Vec<f64>)> = threads.iter().map(|&t| (t, Vec::new())).collect();
    let mut file: Option<String> = None;
    for run in 0..runs {
        for (t, secs) in out.iter_mut() {
            let clock = crate::clock::Stopwatch::start();
            let f = crate::par::with_threads(*t, || crate::solve::frontier::frontier(&project, &grid, false, &|_, _| {}))?.map_err(|e| e.to_string())?;
            let s = clock.seconds();
            let json = f.0.to_json();
            if file.as_ref().is_some_and(|j| *j != json) {
                return Err(format!("frontier of {name}: {t} threads gave another file"));
            }
            file = Some(json);
            secs.push(s);
            on_run(run, *t, s);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bench_median_slope_names() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&[]).is_nan());
        let e = slope(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]).unwrap();
        assert!((e - 2.0).abs() < 1e-12);
        assert!(slope(&[(1.0, 1.0)]).is_none());
        assert_eq!(parse_only(&["facade,n100".into(), "facade".into()]).unwrap(), vec!["facade", "n100"]);
        assert!(parse_only(&["n123".into()]).is_err());
        assert!(parse_only(&[",".into()]).is_err());
        assert!(Case::build("n7").is_err());
        assert_eq!(Case::build("n100").unwrap().panels, 100);
    }

    #[test]
    fn bench_growth_of_synthetic_times() {
        let run = |n: usize, t: f64| Timing { case: format!("n{n}"), panels: n, grid: Some(n), runs: vec![BTreeMap::from([("total".to_string(), t)])] };
        // total = n^1.5 / 1000: the exponent comes back; n100 (below GROWTH_FROM) is left out.
        let ts: Vec<Timing> = [100, 1200, 5000, 10000].iter().map(|&n| run(n, (n as f64).powf(1.5) / 1000.0)).collect();
        let g = growth(&ts).unwrap();
        assert!((g.exponent - 1.5).abs() < 1e-9);
        assert_eq!(g.points.len(), 3);
        assert!(growth(&ts[..2]).is_none());
    }
}
