//! The `paneling` command line (SPEC section 5): solve, baseline, sweep, frontier, example,
//! check, bench.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use paneling::cost::{CostSpec, CostTable};
use paneling::io::error::Error;
use paneling::io::export::{panels_glb, panels_obj, schedule_csv};
use paneling::io::mesh_file::read_mesh;
use paneling::io::project::Project;
use paneling::io::report::Report;
use paneling::problem::Problem;
use paneling::solve::baseline::KMeansOn;
use paneling::solve::{self, Method, Options, Progress};

/// sweep, frontier and the frontier benchmark.
#[path = "paneling/runs.rs"]
mod runs;
use runs::{bench_frontier, run_frontier, run_sweep};

#[derive(Parser)]
#[command(name = "paneling", version, about = "Cost-optimised paneling of freeform surfaces")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
    /// Solver threads (default: every core; `bench`: 1 unless given or RAYON_NUM_THREADS is
    /// set). The result is the same for any count.
    #[arg(long, global = true)]
    threads: Option<usize>,
}

#[derive(Subcommand)]
enum Cmd {
    /// Solve for the cheapest paneling that meets the thresholds.
    Solve(SolveArgs),
    /// A comparison method: custom, local, kmeans-radius, kmeans-curvature.
    Baseline {
        #[arg(long)]
        method: String,
        /// Number of molds for the k-means baselines.
        #[arg(long, default_value_t = 3)]
        molds: usize,
        /// k-means: make the result valid with the solver's guarantee (violating panels move
        /// up the type ladder, finally to custom), so its cost compares with the solver's.
        #[arg(long)]
        repair: bool,
        /// pq: add the conical condition (angle sums at interior valence-4 vertices).
        #[arg(long)]
        conical: bool,
        /// strips: refinements in one parameter direction.
        #[arg(long, default_value_t = 2)]
        refine: usize,
        #[command(flatten)]
        args: SolveArgs,
    },
    /// Solve a list of thresholds and write one CSV row each.
    Sweep {
        #[command(flatten)]
        input: InputArgs,
        /// Fit every point from scratch (by default a point whose divergence equals the
        /// previous one's is warm-started from it: fits and registrations are reused). Either
        /// way each point also gets the valid panelings of the tighter points before it as
        /// candidates, so a looser point never costs more.
        #[arg(long)]
        cold: bool,
        #[arg(long)]
        out: PathBuf,
    },
    /// The cost-quality frontier (SPEC section 8): every point of a kink x divergence grid
    /// solved cold, then each takes the cheapest paneling, found at a point no looser, that is
    /// valid at its own thresholds.
    Frontier {
        #[command(flatten)]
        input: InputArgs,
        #[arg(long)]
        out: PathBuf,
        /// One row per point (the sweep's columns).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Writes DIR/point-<i>.json, each point's full report evaluated at its thresholds.
        #[arg(long)]
        reports: Option<PathBuf>,
    },
    /// Write a built-in dataset (facade, tower, library) as OBJ + project JSON.
    Example {
        name: String,
        #[arg(long)]
        out: PathBuf,
    },
    /// Re-verify a report against its inputs; exit 1 if it is invalid or inconsistent.
    Check {
        /// A project JSON, or (with --surface/--layout) just the report.
        paths: Vec<PathBuf>,
        #[arg(long)]
        surface: Option<PathBuf>,
        #[arg(long)]
        layout: Option<PathBuf>,
    },
    /// Time each solver stage on the built-in datasets and generated layouts (medians).
    Bench(BenchArgs),
}

#[derive(Args, Clone)]
struct BenchArgs {
    /// Runs per case (the table shows medians).
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Runs per generated layout of 5000 or more panels.
    #[arg(long = "runs-big", default_value_t = 1)]
    runs_big: usize,
    /// Comma-separated cases: facade, tower, library, n100, n400, n1200, n5000, n10000 (default all).
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
    /// Write one row per case and stage: case,panels,stage,median_s,min_s,max_s,runs.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Instead of the cases: time `paneling frontier` of this dataset (4 kinks x 2
    /// divergences) with each of --frontier-threads, side by side, --runs rounds.
    #[arg(long)]
    frontier: Option<String>,
    #[arg(long = "frontier-threads", value_delimiter = ',', default_value = "1,2")]
    frontier_threads: Vec<usize>,
}

#[derive(Args, Clone)]
struct InputArgs {
    /// A project file (*.paneling.json).
    project: Option<PathBuf>,
    #[arg(long)]
    surface: Option<PathBuf>,
    #[arg(long)]
    layout: Option<PathBuf>,
    /// Kink threshold (degrees); `sweep` takes a comma-separated list.
    #[arg(long = "kink-deg", value_delimiter = ',')]
    kink_deg: Vec<f64>,
    /// Divergence threshold (mm); `sweep` takes a comma-separated list.
    #[arg(long = "divergence-mm", value_delimiter = ',')]
    divergence_mm: Vec<f64>,
    #[arg(long = "deviation-mm")]
    deviation_mm: Option<f64>,
    /// glass, metal or a cost table JSON file.
    #[arg(long)]
    costs: Option<String>,
    /// Comma-separated mold types to allow.
    #[arg(long, value_delimiter = ',')]
    types: Option<Vec<String>>,
    #[arg(long = "sharp-auto-deg")]
    sharp_auto_deg: Option<f64>,
    #[arg(long = "seam-samples")]
    seam_samples: Option<usize>,
    #[arg(long)]
    units: Option<String>,
    #[arg(long)]
    seed: Option<u64>,
}

#[derive(Args, Clone)]
struct SolveArgs {
    #[command(flatten)]
    input: InputArgs,
    #[arg(long)]
    out: PathBuf,
    #[arg(long = "panels-obj")]
    panels_obj: Option<PathBuf>,
    #[arg(long)]
    schedule: Option<PathBuf>,
    #[arg(long)]
    gltf: Option<PathBuf>,
}

/// An error with its exit status.
struct Fail(u8, String);

impl From<Error> for Fail {
    fn from(e: Error) -> Self {
        match e {
            Error::Input(_) => Fail(1, e.to_string()),
            _ => Fail(2, e.to_string()),
        }
    }
}

fn read(path: &Path) -> Result<Vec<u8>, Fail> {
    std::fs::read(path).map_err(|e| Fail(1, format!("{}: cannot read: {e}", path.display())))
}

/// Writes through a temporary file and a rename, so a failed run never leaves a partial file.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Fail> {
    let tmp = path.with_extension(format!("{}.part", path.extension().and_then(|e| e.to_str()).unwrap_or("out")));
    std::fs::write(&tmp, bytes)
        .and_then(|_| std::fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            Fail(1, format!("{}: cannot write: {e}", path.display()))
        })
}

fn load_input(a: &InputArgs) -> Result<Project, Fail> {
    let mut p = match (&a.project, &a.surface, &a.layout) {
        (Some(path), None, None) => {
            let name = path.display().to_string();
            Project::from_bytes(&name, &read(path)?).map_err(|e| Fail(1, e.to_string()))?
        }
        (None, Some(s), Some(l)) => {
            let surface = read_mesh(s).map_err(|e| Fail(1, e.to_string()))?;
            let layout = read_mesh(l).map_err(|e| Fail(1, e.to_string()))?;
            Project::from_meshes(&surface, &layout)
        }
        _ => return Err(Fail(2, "give either a project file or both --surface and --layout".into())),
    };
    let one = |name: &str, v: &[f64]| match v {
        [] => Ok(None),
        [x] => Ok(Some(*x)),
        _ => Err(Fail(2, format!("--{name} takes one value here (only sweep takes a list), got {}", v.len()))),
    };
    if let Some(v) = one("kink-deg", &a.kink_deg)? {
        p.thresholds.kink_deg = v;
    }
    if let Some(v) = one("divergence-mm", &a.divergence_mm)? {
        p.thresholds.divergence_mm = v;
    }
    if let Some(v) = a.deviation_mm {
        p.thresholds.deviation_mm = v;
    }
    if let Some(c) = &a.costs {
        p.costs = if CostTable::preset(c).is_some() {
            CostSpec::Preset(c.clone())
        } else {
            let path = Path::new(c);
            let text = String::from_utf8(read(path)?).map_err(|_| Fail(1, format!("{c}: not UTF-8 text")))?;
            CostSpec::Table(CostTable::from_json(&text).map_err(|e| Fail(1, format!("{c}: {e}")))?)
        };
    }
    if let Some(t) = &a.types {
        p.types = t.clone();
    }
    if a.sharp_auto_deg.is_some() {
        p.sharp_auto_deg = a.sharp_auto_deg;
    }
    if let Some(n) = a.seam_samples {
        p.seam_samples = n;
    }
    if let Some(u) = &a.units {
        p.units = u.clone();
    }
    if let Some(s) = a.seed {
        p.seed = s;
    }
    Ok(p)
}

/// A progress bar on stderr.
struct Bar(indicatif::ProgressBar);

impl Bar {
    fn new() -> Bar {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(indicatif::ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {msg}").expect("template"));
        Bar(b)
    }
}

impl Progress for Bar {
    fn report(&mut self, stage: &str, fraction: f64) {
        self.0.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
        self.0.set_message(stage.to_string());
    }
}

/// How a run makes its paneling.
enum Run {
    Solver(Method),
    PlanarQuads { conical: bool },
    Strips { refine: usize },
}

fn run_solve(args: &SolveArgs, run: Run) -> Result<(), Fail> {
    let project = load_input(&args.input)?;
    let mut bar = Bar::new();
    let out = match run {
        Run::Solver(method) => {
            let options = Options { method, ..Options::from_project(&project)? };
            solve::solve(&project, &options, &mut bar)?
        }
        Run::PlanarQuads { .. } | Run::Strips { .. } => {
            let (sol, pq) = match run {
                Run::PlanarQuads { conical } => paneling::rational::pq_solution(&project, conical)?,
                Run::Strips { refine } => paneling::rational::strips_solution(&project, refine)?,
                Run::Solver(_) => unreachable!("matched above"),
            };
            eprintln!("planar faces: max planarity {:.3e} (relative {:.2e}) after {} iterations, max move {:.4}", pq.planarity_max, pq.planarity_rel_max, pq.iterations, pq.max_move);
            // The rationalised layout differs from the input: `check` needs it, so it goes beside the report.
            if let Some(p) = &pq.project {
                let path = args.out.with_extension("project.paneling.json");
                write_atomic(&path, p.to_json().as_bytes())?;
                eprintln!("rationalised project (for `paneling check`): {}", path.display());
            }
            sol
        }
    };
    bar.0.finish_and_clear();
    write_atomic(&args.out, out.report.to_json().as_bytes())?;
    if let Some(p) = &args.panels_obj {
        write_atomic(p, panels_obj(&out.report, &out.panel_meshes).as_bytes())?;
    }
    if let Some(p) = &args.schedule {
        write_atomic(p, schedule_csv(&out.report, &out.panel_meshes).as_bytes())?;
    }
    if let Some(p) = &args.gltf {
        write_atomic(p, &panels_glb(&out.report, &out.panel_meshes))?;
    }
    let r = &out.report;
    eprintln!(
        "{} panels, {} molds, cost {:.2} (all custom {:.2}, savings {:.1}%), max divergence {:.3} mm, max kink {:.3}°, valid: {}",
        r.panels.len(), r.molds.len(), r.total_cost, r.all_custom_cost, 100.0 * r.savings,
        r.summary.max_divergence_mm, r.summary.max_kink_deg, r.valid
    );
    for m in &r.messages {
        eprintln!("note: {m}");
    }
    Ok(())
}

fn run_check(paths: &[PathBuf], surface: &Option<PathBuf>, layout: &Option<PathBuf>) -> Result<(), Fail> {
    let (input, report_path) = match (paths, surface, layout) {
        ([project, report], None, None) => (InputArgs::only_project(project.clone()), report),
        ([report], Some(s), Some(l)) => (InputArgs::only_meshes(s.clone(), l.clone()), report),
        _ => return Err(Fail(2, "usage: paneling check PROJECT.json REPORT.json  (or --surface F --layout L REPORT.json)".into())),
    };
    let mut project = load_input(&input)?;
    let name = report_path.display().to_string();
    let report = Report::from_json(&name, &read(report_path)?).map_err(|e| Fail(1, e.to_string()))?;
    // Check against the thresholds and settings the report was made with.
    project.thresholds.kink_deg = report.thresholds.kink_deg;
    project.thresholds.divergence_mm = report.thresholds.divergence_mm;
    project.thresholds.deviation_mm = report.thresholds.deviation_mm;
    project.sharp_auto_deg = report.thresholds.sharp_auto_deg;
    project.seam_samples = report.seam_samples;
    project.units = report.units.clone();
    project.costs = CostSpec::Table(report.cost_table.clone());
    // A layout vertex off F (a rationalisation's moved mesh) is measured, not refused: the
    // check judges the report, whose deviations there count as violations.
    let problem = Problem::from_moved_layout(&project)?;
    let out = paneling::quality::check::check(&problem, &report);
    for p in &out.problems {
        eprintln!("{name}: {p}");
    }
    println!(
        "recomputed: max divergence {:.4} mm, max kink {:.4}°, max deviation {:.4} mm, violations {}, cost {:.4}",
        out.max_divergence_mm, out.max_kink_deg, out.max_deviation_mm, out.violations, out.total_cost
    );
    if out.ok() {
        println!("{name}: valid");
        Ok(())
    } else {
        Err(Fail(1, format!("{name}: invalid ({} inconsistencies, {} violating samples)", out.problems.len(), out.violations)))
    }
}

impl InputArgs {
    fn only_project(p: PathBuf) -> Self {
        InputArgs { project: Some(p), ..Self::empty() }
    }
    fn only_meshes(s: PathBuf, l: PathBuf) -> Self {
        InputArgs { surface: Some(s), layout: Some(l), ..Self::empty() }
    }
    fn empty() -> Self {
        InputArgs {
            project: None, surface: None, layout: None, kink_deg: Vec::new(), divergence_mm: Vec::new(), deviation_mm: None,
            costs: None, types: None, sharp_auto_deg: None, seam_samples: None, units: None, seed: None,
        }
    }
}

fn run(cli: Cli) -> Result<(), Fail> {
    // bench sets its own pool (single-threaded unless asked); elsewhere rayon's default is every core.
    if let (Some(n), false) = (cli.threads, matches!(cli.cmd, Cmd::Bench(_))) {
        paneling::par::set_threads(n).map_err(|e| Fail(2, e))?;
    }
    match cli.cmd {
        Cmd::Solve(a) => run_solve(&a, Run::Solver(Method::Solve)),
        Cmd::Baseline { method, molds, repair, conical, refine, args } => match method.as_str() {
            "custom" => run_solve(&args, Run::Solver(Method::Custom)),
            "local" => run_solve(&args, Run::Solver(Method::Local)),
            "kmeans-radius" => run_solve(&args, Run::Solver(Method::KMeans { k: molds, on: KMeansOn::Radius, repair })),
            "kmeans-curvature" => run_solve(&args, Run::Solver(Method::KMeans { k: molds, on: KMeansOn::Curvature, repair })),
            "pq" => run_solve(&args, Run::PlanarQuads { conical }),
            "strips" => run_solve(&args, Run::Strips { refine }),
            other => Err(Fail(2, format!("unknown baseline method {other:?} (custom, local, kmeans-radius, kmeans-curvature, pq, strips)"))),
        },
        Cmd::Sweep { input, cold, out } => run_sweep(&input, cold, &out),
        Cmd::Example { name, out } => run_example(&name, &out),
        Cmd::Check { paths, surface, layout } => run_check(&paths, &surface, &layout),
        Cmd::Frontier { input, out, csv, reports } => run_frontier(&input, &out, csv.as_deref(), reports.as_deref()),
        Cmd::Bench(a) => run_bench(&a, cli.threads),
    }
}

fn run_bench(a: &BenchArgs, threads: Option<usize>) -> Result<(), Fail> {
    use paneling::bench::{self, Case};
    if a.runs == 0 || a.runs_big == 0 {
        return Err(Fail(2, "--runs and --runs-big must be at least 1".into()));
    }
    let names = match &a.only {
        Some(list) => bench::parse_only(list).map_err(|e| Fail(2, e))?,
        None => bench::case_names(),
    };
    // Single-threaded unless asked: the targets are single-threaded.
    let env = std::env::var("RAYON_NUM_THREADS").ok().filter(|s| !s.is_empty());
    let threads = match (threads, &env) {
        (Some(n), _) => Some(n),
        (None, Some(v)) => Some(v.parse().map_err(|_| Fail(2, format!("RAYON_NUM_THREADS={v:?} is not a thread count")))?),
        (None, None) => Some(1),
    };
    if let Some(n) = threads {
        paneling::par::set_threads(n).map_err(|e| Fail(2, e))?;
    }
    let par = if paneling::par::ENABLED { "rayon" } else { "no `parallel` feature" };
    let load = || bench::load_average().map_or("unknown".into(), |l| format!("{l:.2}"));
    if let Some(name) = &a.frontier {
        return bench_frontier(name, &a.frontier_threads, a.runs, &load);
    }
    println!("machine: {}; load average (1 min) at start: {}", bench::Machine::detect(), load());
    println!(
        "threads: {} ({par}); runs: {} per case, {} for generated layouts of ≥ {} panels (--runs-big); medians in seconds",
        paneling::par::threads(), a.runs, a.runs_big, bench::BIG
    );
    let mut timings = Vec::new();
    for name in &names {
        let case = Case::build(name).map_err(|e| Fail(2, e))?;
        let runs = if case.big() { a.runs_big } else { a.runs };
        eprintln!("bench {name}: {} panels, {runs} run(s)", case.panels);
        let t = bench::time_case(&case, runs, &mut |k, r| {
            let total = r.seconds.get("total").copied().unwrap_or(f64::NAN);
            eprintln!("  run {}/{runs}: total {total:.3} s (cost {:.2}, {} molds, valid {})", k + 1, r.total_cost, r.molds.len(), r.valid);
        })?;
        timings.push(t);
        // Rewritten after every case, so an interrupted long run keeps what it measured.
        if let Some(p) = &a.csv {
            write_atomic(p, bench::csv(&timings).as_bytes())?;
        }
    }
    println!();
    print!("{}", bench::table(&timings));
    println!();
    match bench::growth(&timings) {
        Some(g) => {
            let pts: Vec<String> = g.points.iter().map(|(c, n, t)| format!("{c} ({n} panels, {} s)", bench::format_seconds(*t))).collect();
            println!("growth: total time ∝ n^{:.2} (least squares of ln total on ln n over {})", g.exponent, pts.join(", "));
        }
        None => println!(
            "growth: not fitted (needs two or more generated layouts of ≥ {} panels: n1200, n5000, n10000)",
            bench::GROWTH_FROM
        ),
    }
    println!("load average (1 min) at the end: {}", load());
    if let Some(p) = &a.csv {
        eprintln!("csv: {}", p.display());
    }
    Ok(())
}

fn run_example(name: &str, out: &Path) -> Result<(), Fail> {
    let d = paneling::datasets::generate(name)
        .ok_or_else(|| Fail(2, format!("unknown example {name:?} (facade, tower, library)")))?;
    std::fs::create_dir_all(out).map_err(|e| Fail(1, format!("{}: cannot create: {e}", out.display())))?;
    write_atomic(&out.join("surface.obj"), paneling::io::obj::write(&d.surface).as_bytes())?;
    write_atomic(&out.join("layout.obj"), paneling::io::obj::write(&d.layout).as_bytes())?;
    write_atomic(&out.join("project.paneling.json"), d.to_project().to_json().as_bytes())?;
    for k in 0..d.paths.len() {
        let p = d.to_project_with_path(k).expect("path exists");
        write_atomic(&out.join(format!("project-path{}.paneling.json", k + 1)), p.to_json().as_bytes())?;
    }
    eprintln!("{name}: {} surface triangles, {} segments, written to {}", d.surface.faces.len(), d.layout.faces.len(), out.display());
    Ok(())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Fail(code, msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(code)
        }
    }
}
