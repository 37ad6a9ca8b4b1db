//! The fuzz entry points, shared by the cargo-fuzz targets (`fuzz/fuzz_targets/*.rs`) and the
//! corpus regression test (`tests/fuzz_corpus.rs`), which include this file with `#[path]`.
//! Every function takes raw bytes; an `Err` from the library is fine, a panic is a finding.
//! Depends on nothing but `paneling` so both crates can include it.

#![allow(dead_code)]

use paneling::geom::PolyMesh;
use paneling::io::mesh_file::parse_mesh;
use paneling::io::project::{LayoutJson, Project, SurfaceJson, Thresholds};
use paneling::io::{obj, ply, stl};
use paneling::problem::Problem;
use paneling::quality::check::check;
use paneling::solve::{solve, Method, Options, Progress};

/// The targets, by corpus directory name.
pub const TARGETS: [&str; 5] = ["obj", "ply", "stl", "project_json", "solve_small"];

/// Runs the entry point of `target` on `data` (panics on an unknown target).
pub fn run(target: &str, data: &[u8]) {
    match target {
        "obj" => obj_target(data),
        "ply" => ply_target(data),
        "stl" => stl_target(data),
        "project_json" => project_json(data),
        "solve_small" => solve_small(data),
        t => panic!("unknown fuzz target {t:?}"),
    }
}

/// What every reader promises of a mesh it returns (see `geom::PolyMesh`).
fn assert_valid(m: &PolyMesh) {
    let n = m.vertices.len() as u64;
    assert!(m.vertices.iter().all(|v| v.is_finite()), "non-finite vertex");
    assert!(!m.faces.is_empty(), "a mesh with no faces");
    assert!(m.faces.iter().all(|f| f.len() >= 3 && f.iter().all(|&i| (i as u64) < n)), "bad face");
    assert!(m.lines.iter().all(|l| l.len() >= 2 && l.iter().all(|&i| (i as u64) < n)), "bad polyline");
}

/// A mesh a reader returned goes on as a layout and a surface, like the CLI does.
fn mesh_onward(m: &PolyMesh) {
    assert_valid(m);
    if m.faces.len() <= 64 && m.vertices.len() <= 256 {
        let p = Project::from_meshes(m, m);
        let _ = Problem::from_project(&p);
    }
}

pub fn obj_target(data: &[u8]) {
    if let Ok(m) = obj::parse("fuzz.obj", data) {
        mesh_onward(&m);
    }
    if let Ok(m) = parse_mesh("fuzz", data) {
        assert_valid(&m);
    }
}

pub fn ply_target(data: &[u8]) {
    if let Ok(m) = ply::parse("fuzz.ply", data) {
        mesh_onward(&m);
    }
}

pub fn stl_target(data: &[u8]) {
    if let Ok(m) = stl::parse("fuzz.stl", data) {
        mesh_onward(&m);
    }
}

/// `Project::from_bytes`, then `Problem::from_project` when it parses.
pub fn project_json(data: &[u8]) {
    if let Ok(p) = Project::from_bytes("fuzz.paneling.json", data) {
        // Keep each run small: the size caps themselves are tested in tests/limits.rs.
        let faces: usize = p.layout.faces.iter().map(|f| f.len()).sum();
        if p.surface.triangles.len() <= 4096 && faces <= 4096 {
            let _ = Problem::from_project(&p);
        }
        let _ = p.to_json();
    }
}

/// Reads numbers from the fuzz input; zeros once it runs out.
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bytes<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data, pos: 0 }
    }
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    /// A number in `[lo, hi]`.
    pub fn f(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.u16() as f64 / 65535.0
    }
    /// A number in `[-1, 1]`.
    pub fn signed(&mut self) -> f64 {
        self.f(-1.0, 1.0)
    }
    pub fn below(&mut self, n: u8) -> u8 {
        self.u8() % n
    }
}

/// A small random project from the bytes: a height field z = f(x, y) over a `w × h` rectangle
/// (quadratic, cubic, twist, wave and crease terms with coefficients from the input), meshed on
/// a grid of about 6 × 6 quads, with a 2×2 .. 4×4 quad layout whose inner vertices may be
/// jittered along the surface, random thresholds, seam samples, types, units, sharp detection,
/// importance and seed.
pub fn small_project(data: &[u8]) -> Project {
    let mut b = Bytes::new(data);
    let nu = 2 + b.below(3) as usize;
    let nv = 2 + b.below(3) as usize;
    let w = b.f(0.5, 8.0);
    let h = b.f(0.5, 8.0);
    let amp = [0.0, 0.01, 0.1, 0.5][b.below(4) as usize];
    let c: Vec<f64> = (0..8).map(|_| b.signed() * amp).collect();
    let (k, x0) = (b.f(0.0, 6.0), b.signed() * 0.5);
    let f = move |x: f64, y: f64| {
        // x, y in [-0.5, 0.5]
        let z = c[0] * x * x + c[1] * y * y + c[2] * x * y + c[3] * x * x * x + c[4] * y * y * y
            + c[5] * x * x * y + c[6] * (k * x).sin() * (k * y).cos() + c[7] * (x - x0).abs();
        glam::DVec3::new(x * w, y * h, z * w.max(h))
    };
    let su = 6usize.div_ceil(nu);
    let sv = 6usize.div_ceil(nv);
    let (gu, gv) = (nu * su, nv * sv);
    let mut verts = Vec::with_capacity((gu + 1) * (gv + 1));
    for j in 0..=gv {
        for i in 0..=gu {
            verts.push(f(i as f64 / gu as f64 - 0.5, j as f64 / gv as f64 - 0.5).to_array());
        }
    }
    let id = |i: usize, j: usize| (j * (gu + 1) + i) as u32;
    let flip = b.below(2) == 1;
    let mut tris = Vec::with_capacity(2 * gu * gv);
    for j in 0..gv {
        for i in 0..gu {
            let (a, bb, cc, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if flip {
                tris.push([a, bb, d]);
                tris.push([bb, cc, d]);
            } else {
                tris.push([a, bb, cc]);
                tris.push([a, cc, d]);
            }
        }
    }
    let jitter = [0.0, 0.0, 0.1, 0.3][b.below(4) as usize];
    let mut lverts = Vec::new();
    for j in 0..=nv {
        for i in 0..=nu {
            let (mut u, mut v) = (i as f64 / nu as f64, j as f64 / nv as f64);
            if i > 0 && i < nu && j > 0 && j < nv {
                u += b.signed() * jitter / nu as f64;
                v += b.signed() * jitter / nv as f64;
            }
            lverts.push(f(u - 0.5, v - 0.5).to_array());
        }
    }
    let lid = |i: usize, j: usize| (j * (nu + 1) + i) as u32;
    let mut faces = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            faces.push(vec![lid(i, j), lid(i + 1, j), lid(i + 1, j + 1), lid(i, j + 1)]);
        }
    }
    let mut sharp_edges = Vec::new();
    if b.below(4) == 0 {
        let i = b.below(nu as u8 + 1) as usize;
        for j in 0..nv {
            sharp_edges.push([lid(i, j), lid(i, j + 1)]);
        }
    }
    let nl = lverts.len();
    let mut p = Project::new(
        SurfaceJson { vertices: verts, triangles: tris },
        LayoutJson { vertices: lverts, faces, sharp_edges },
    );
    p.thresholds = Thresholds { kink_deg: b.f(0.05, 10.0), divergence_mm: b.f(0.1, 20.0), deviation_mm: b.f(1.0, 100.0) };
    p.seam_samples = 2 + b.below(9) as usize;
    let all = paneling::io::project::default_types();
    let mask = b.u8();
    if mask != 0 {
        p.types = all.iter().enumerate().filter(|(i, _)| mask & (1 << i) != 0).map(|(_, t)| t.clone()).collect();
        if p.types.is_empty() {
            p.types = all;
        }
    }
    p.units = ["m", "m", "cm", "mm"][b.below(4) as usize].to_string();
    if p.units != "m" {
        let s = if p.units == "cm" { 100.0 } else { 1000.0 };
        for v in p.surface.vertices.iter_mut().chain(p.layout.vertices.iter_mut()) {
            *v = v.map(|x| x * s);
        }
    }
    if b.below(4) == 0 {
        p.sharp_auto_deg = Some(b.f(2.0, 60.0));
    }
    if b.below(4) == 0 {
        p.importance_values = Some((0..nl).map(|_| b.f(0.0, 1.0)).collect());
    }
    if b.below(2) == 0 {
        p.costs = paneling::cost::CostSpec::Preset("metal".into());
    }
    p.seed = b.u16() as u64;
    p
}

/// Cancels the solve after a deadline, so each fuzz run stays short.
struct Deadline(std::time::Instant);

impl Progress for Deadline {
    fn report(&mut self, _: &str, _: f64) {}
    fn cancelled(&self) -> bool {
        std::time::Instant::now() >= self.0
    }
}

/// Solve time cap per run.
pub const SOLVE_CAP: std::time::Duration = std::time::Duration::from_millis(700);

/// A small random project (see [`small_project`]) through `solve`, then `check` of its report.
pub fn solve_small(data: &[u8]) {
    let p = small_project(data);
    let mut progress = Deadline(std::time::Instant::now() + SOLVE_CAP);
    let Ok(out) = solve(&p, &Options { method: Method::Solve }, &mut progress) else { return };
    let problem = Problem::from_project(&p).expect("the project solved, so it builds");
    assert_eq!(out.report.panels.len(), problem.layout.faces.len());
    let back = paneling::io::report::Report::from_json("r.json", out.report.to_json().as_bytes()).expect("report reads back");
    let c = check(&problem, &back);
    assert!(c.problems.is_empty(), "check of the solver's own report: {:?}", c.problems);
}

