//! The case studies of the extensions, printed as markdown tables for docs/results.md:
//!
//! * `tower`: the Lissajous tower with its sharp line at kink 1° and 3°, and the same surface
//!   with the line treated as smooth (no sharp edges, no detection) at the same thresholds,
//!   at its own 3 mm divergence and at 10 mm; the cost of the panels along the line apart;
//! * `library`: the Skipper library, global kink thresholds versus the path 1 and path 2
//!   importance (kink 1°–6°), laid out like the seed's Fig. 12, with the two claims checked;
//! * `rays`: the time of the visibility rays for 1 200 panels × 8 seam samples × 200 eye
//!   points (median of 5).
//!
//! `cargo run --release --example extensions -- tower|library|rays`

use std::collections::{BTreeMap, BTreeSet};

use glam::DVec3;
use paneling::clock::Stopwatch;
use paneling::io::project::Project;
use paneling::io::report::Report;
use paneling::problem::Problem;
use paneling::quality::check::check;
use paneling::quality::importance::{eye_points, visibility_all};
use paneling::solve::{solve_problem, Method, NoProgress, Options};

const TYPES: [&str; 7] = ["plane", "cylinder", "cone", "paraboloid", "torus", "cubic", "custom"];
const HEADER: &str = "| molds (plane/cyl/cone/parab/torus/cubic/custom) | panels (same order) | cost | savings vs custom | max div. mm | max kink ° | seconds | valid |";

fn by_type(m: &BTreeMap<String, usize>) -> String {
    TYPES.iter().map(|t| m.get(*t).map(|n| n.to_string()).unwrap_or_else(|| "-".into())).collect::<Vec<_>>().join("/")
}

fn cells(r: &Report) -> String {
    format!(
        "| {} | {} | {:.1} | {:.1}% | {:.2} | {:.3} | {:.1} | {} |",
        by_type(&r.summary.molds_by_type), by_type(&r.summary.panels_by_type), r.total_cost, 100.0 * r.savings,
        r.summary.max_divergence_mm, r.summary.max_kink_deg, r.seconds["total"], r.valid
    )
}

/// Builds the problem and solves it; the report's `seconds.total` includes building it
/// (importance rays included).
fn run(p: &Project) -> (Problem, Report) {
    let clock = Stopwatch::start();
    let problem = Problem::from_project(p).expect("valid project");
    let mut seconds = BTreeMap::new();
    seconds.insert("load".to_string(), clock.seconds());
    let out = solve_problem(&problem, &Options { method: Method::Solve }, &mut NoProgress, clock, seconds).expect("solve");
    (problem, out.report)
}

/// Re-verifies a report from the mold equations (what `paneling check` does).
fn verified(problem: &Problem, r: &Report) -> bool {
    let c = check(problem, r);
    if !c.problems.is_empty() {
        eprintln!("check found: {:?}", &c.problems[..c.problems.len().min(5)]);
    }
    c.problems.is_empty() && c.violations == r.summary.violations
}

/// The tower at its own divergence threshold and at a looser 10 mm, where the kink binds.
fn tower() {
    let d = paneling::datasets::generate("tower").expect("tower");
    let crease = Problem::from_project(&d.to_project()).expect("valid project").layout.faces_along_sharp_edges();
    for divergence in [d.divergence_mm, 10.0] {
        tower_at(&d, &crease, divergence);
    }
}

/// The tower's table at one divergence threshold; `crease` holds the segments next to its line.
fn tower_at(d: &paneling::datasets::Dataset, crease: &BTreeSet<usize>, divergence: f64) {
    let on_crease = |f: usize| crease.contains(&f);
    println!("**tower**, glass costs, divergence {divergence} mm, deviation {} mm ({} panels)\n", d.deviation_mm, d.layout.faces.len());
    println!(
        "| crease | kink ° {HEADER} max kink on sharp seams ° | violations | check agrees | the {} crease panels (same order) | their cost |",
        crease.len()
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut cost = BTreeMap::new();
    for (label, sharp) in [("sharp", true), ("smooth", false)] {
        for kink in [1.0, 3.0] {
            let mut p = d.to_project();
            p.thresholds.kink_deg = kink;
            p.thresholds.divergence_mm = divergence;
            if !sharp {
                p.layout.sharp_edges.clear();
                p.sharp_auto_deg = None;
            }
            let (problem, r) = run(&p);
            let mut kinds = BTreeMap::new();
            for q in r.panels.iter().filter(|q| on_crease(q.segment)) {
                *kinds.entry(q.kind.clone()).or_insert(0) += 1;
            }
            let local = r.cost_of_segments(&on_crease);
            println!(
                "| {label} | {kink} {} {:.2} | {} | {} | {} | {local:.1} |",
                cells(&r), r.summary.max_kink_sharp_deg, r.summary.violations, verified(&problem, &r), by_type(&kinds)
            );
            cost.insert((label, kink as u32), (r.total_cost, local));
        }
    }
    let c = |l: &'static str, k: u32| cost[&(l, k)].0;
    let local = |l: &'static str, k: u32| cost[&(l, k)].1;
    println!();
    println!("| ratio (divergence {divergence} mm) | value |");
    println!("|---|---|");
    println!("| sharp: saving from 1° to 3° (seed: 40%) | {:.1}% |", 100.0 * (1.0 - c("sharp", 3) / c("sharp", 1)));
    println!("| smooth: saving from 1° to 3° | {:.1}% |", 100.0 * (1.0 - c("smooth", 3) / c("smooth", 1)));
    for k in [1, 3] {
        println!("| sharp / smooth cost at {k}°, whole tower | {:.3} |", c("sharp", k) / c("smooth", k));
        println!("| sharp / smooth cost at {k}°, the crease panels | {:.3} |", local("sharp", k) / local("smooth", k));
        println!("| sharp / smooth cost at {k}°, all other panels | {:.3} |", (c("sharp", k) - local("sharp", k)) / (c("smooth", k) - local("smooth", k)));
    }
    println!();
}

/// Over non-sharp seam samples with importance ≥ `at_least`: how many, the largest kink, and
/// the largest kink relative to the sample's own limit.
fn kink_where_important(problem: &Problem, r: &Report, at_least: f64) -> (usize, f64, f64) {
    let imp = problem.importance.as_ref().expect("importance");
    let kinks = check(problem, r).kink_deg;
    let (mut n, mut worst, mut ratio) = (0usize, 0.0f64, 0.0f64);
    for (s, k) in r.seams.iter().zip(&kinks) {
        let e = problem.layout.edge(s.vertices[0], s.vertices[1]).expect("seam is an edge");
        if s.sharp {
            continue;
        }
        for (i, &kk) in k.iter().enumerate() {
            if imp[e][i] >= at_least {
                n += 1;
                worst = worst.max(kk);
                ratio = ratio.max(kk / problem.kink_limit(e, i));
            }
        }
    }
    (n, worst, ratio)
}

fn library() {
    let d = paneling::datasets::generate("library").expect("library");
    println!("**library**, metal costs, divergence {} mm, deviation {} mm ({} panels)\n", d.divergence_mm, d.deviation_mm, d.layout.faces.len());
    println!("| kink threshold {HEADER} max importance | samples ≥ 0.9 | max kink there ° | max kink / own limit |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut runs: Vec<(String, Project)> = Vec::new();
    for kink in [1.0, 3.0] {
        let mut p = d.to_project();
        p.thresholds.kink_deg = kink;
        runs.push((format!("global {kink}°"), p));
    }
    for path in [0, 1] {
        runs.push((format!("path {} (1°–6°)", path + 1), d.to_project_with_path(path).expect("path")));
    }
    let mut global1 = f64::NAN;
    let mut claims = Vec::new();
    for (label, p) in &runs {
        let (problem, r) = run(p);
        let Some(imp) = problem.importance.as_ref() else {
            println!("| {label} {} – | – | – | – |", cells(&r));
            if label == "global 1°" {
                global1 = r.total_cost;
            }
            continue;
        };
        let max_imp = imp.iter().flatten().copied().fold(0.0, f64::max);
        let (n9, k9, _) = kink_where_important(&problem, &r, 0.9);
        let (_, _, ratio) = kink_where_important(&problem, &r, 0.0);
        let (n1, k1, _) = kink_where_important(&problem, &r, 1.0);
        println!("| {label} {} {max_imp:.3} | {n9} | {} | {ratio:.3} |", cells(&r), if n9 > 0 { format!("{k9:.3}") } else { "–".into() });
        let verified = r.valid && verified(&problem, &r);
        let at_one = if n1 == 0 {
            format!("importance never reaches 1 (max {max_imp:.3}, so every limit is ≥ {:.2}°): the claim holds vacuously; every sample meets its own limit", 6.0 - 5.0 * max_imp)
        } else {
            format!("{n1} samples of importance 1, max kink {k1:.3}°: **{}**", k1 <= 1.0 + 1e-6)
        };
        claims.push(format!(
            "- {label}: kink ≤ 1° wherever importance is 1 — {at_one} (max kink / limit {ratio:.3}); cost {:.1} lower than global 1° ({global1:.1}): **{}**; valid and re-verified by `check`: **{verified}**",
            r.total_cost, r.total_cost < global1
        ));
    }
    println!();
    for c in claims {
        println!("{c}");
    }
}

/// `n` points evenly spaced along a polyline (by arc length).
fn resample(path: &[DVec3], n: usize) -> Vec<[f64; 3]> {
    let mut acc = vec![0.0];
    for w in path.windows(2) {
        acc.push(acc.last().unwrap() + (w[1] - w[0]).length());
    }
    let total = *acc.last().unwrap();
    (0..n)
        .map(|k| {
            let s = total * k as f64 / (n - 1) as f64;
            let i = acc.partition_point(|&a| a <= s).clamp(1, path.len() - 1);
            let t = ((s - acc[i - 1]) / (acc[i] - acc[i - 1]).max(1e-12)).clamp(0.0, 1.0);
            (path[i - 1] + (path[i] - path[i - 1]) * t).to_array()
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn rays() {
    let d = paneling::datasets::generate("library").expect("library");
    let problem = Problem::from_project(&d.to_project()).expect("library");
    let eyes = eye_points(&[resample(&d.paths[0], 200)], paneling::datasets::to_project::EYE_HEIGHT);
    // Every seam sample with its front normal; 1 200 × 8 of them spread evenly over the surface.
    let mut all = Vec::new();
    for (e, edge) in problem.layout.seams() {
        let centre = problem.segments[edge.faces[0] as usize].fan.centre;
        for &c in &problem.edges[e].curve_points {
            all.push((c, paneling::geom::sampling::normal_on_side(&problem.surface, c, centre)));
        }
    }
    let want = 1200 * 8;
    let pts: Vec<(DVec3, DVec3)> = (0..want).map(|i| all[i * all.len() / want]).collect();
    let (lo, hi) = problem.surface.bounds();
    let scale = (hi - lo).length();
    let front = pts.iter().map(|(p, n)| eyes.iter().filter(|&&e| (e - *p).dot(*n) > 0.0).count()).sum::<usize>();
    let mut times = Vec::new();
    let mut seen = 0.0;
    for _ in 0..5 {
        let t = Stopwatch::start();
        let v = visibility_all(&problem.surface, &[], &eyes, &pts, scale);
        times.push(t.seconds());
        seen = v.iter().sum::<f64>() / v.len() as f64;
    }
    // For comparison: the same rays as first-hit casts through parry (the nearest hit, where
    // importance needs any hit); the visibilities must agree.
    let mut first_hit = Vec::new();
    let mut same = true;
    let v_any = visibility_all(&problem.surface, &[], &eyes, &pts, scale);
    for _ in 0..5 {
        let t = Stopwatch::start();
        let v: Vec<f64> = pts.iter().map(|&(p, n)| {
            let o = p + n * (1e-6 * scale);
            eyes.iter().filter(|&&e| (e - o).dot(n) > 0.0 && problem.surface.ray_hit(o, e - o, 1.0 - 1e-9).is_none()).count() as f64 / eyes.len() as f64
        }).collect();
        first_hit.push(t.seconds());
        same &= v == v_any;
    }
    let full = Stopwatch::start();
    let v = visibility_all(&problem.surface, &[], &eyes, &all, scale);
    let full_s = full.seconds();
    println!("| rays | points × eyes | front-facing pairs (rays cast) | F triangles | median of 5, s | min, s | mean visibility |");
    println!("|---|---|---|---|---|---|---|");
    println!(
        "| 1 200 panels × 8 seam samples × 200 eyes | {} × {} = {} | {front} | {} | {:.3} | {:.3} | {seen:.3} |",
        pts.len(), eyes.len(), pts.len() * eyes.len(), problem.surface.triangles.len(), median(times.clone()),
        times.iter().cloned().fold(f64::INFINITY, f64::min)
    );
    println!(
        "| same, first-hit parry casts (for comparison; same visibilities: {same}) | {} × {} | {front} | {} | {:.3} | {:.3} | – |",
        pts.len(), eyes.len(), problem.surface.triangles.len(), median(first_hit.clone()), first_hit.iter().cloned().fold(f64::INFINITY, f64::min)
    );
    println!(
        "| every seam sample of `library` × 200 eyes (once) | {} × {} = {} | – | {} | {full_s:.3} | – | {:.3} |",
        all.len(), eyes.len(), all.len() * eyes.len(), problem.surface.triangles.len(), v.iter().sum::<f64>() / v.len() as f64
    );
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_default();
    match mode.as_str() {
        "tower" => tower(),
        "library" => library(),
        "rays" => rays(),
        _ => {
            eprintln!("usage: cargo run --release --example extensions -- tower|library|rays");
            std::process::exit(2);
        }
    }
}
