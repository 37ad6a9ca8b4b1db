//! Rationalisations that the seed's Fig. 3 sets against the paneling algorithm: planar-quad
//! meshes (Liu et al. 2006), conical ones, and developable strips made by refining a PQ mesh in
//! one direction (Pottmann et al. 2008).
//!
//! - [`optimize_pq`]: moves the vertices of a quad layout (along F's normal and tangentially,
//!   within the deviation margin) until every quad is planar — optionally conical — while
//!   staying close to F and fair ([`pq`]: the model; [`lm`]: Levenberg–Marquardt with an
//!   augmented Lagrangian on a sparse envelope Cholesky, [`sparse`]).
//! - [`refine_strips`]: splits every quad into 2^k strips along one edge family ([`strips`]).
//! - [`pq_solution`], [`strips_solution`]: the result as an ordinary [`Solution`] — one plane
//!   mold, one planar panel per quad, curve points on the mesh edges, divergence 0 — so reports,
//!   `paneling check`, the stats and the viewer apply unchanged ([`report`]).
//!
//! Planarity is the distance between a quad's diagonals (model units), relative: over the
//! quad's mean diagonal length. The conical condition at an interior valence-4 vertex with face
//! angles α0..α3 in cyclic order: α0 + α2 = α1 + α3 ([`conical`]).

pub mod conical;
pub mod lm;
pub mod mesh;
pub mod pq;
pub mod report;
pub mod sparse;
pub mod strips;
pub mod walk;

use glam::DVec3;

use crate::io::project::Project;

pub use lm::optimize_pq;
pub use report::{planar_paneling, pq_solution, pq_solution_with, rationalised_project, strip_kinks, strips_solution, strips_solution_with};
pub use strips::{refine_strips, refine_strips_along};

/// Options of the planar-quad optimisation. Weights multiply dimensionless squared residuals
/// (lengths over the mean edge length, planarity over the quad size, angles in radians).
#[derive(Debug, Clone)]
pub struct PqOptions {
    /// Also impose the conical angle condition at interior valence-4 vertices.
    pub conical: bool,
    /// Most Gauss–Newton (linearisation) steps, all stages together.
    pub max_iterations: usize,
    /// Continuation stages: the planarity and conical weights start at 10^(1 − stages) of
    /// their value and grow ×10 per stage.
    pub stages: usize,
    pub w_planarity: f64,
    pub w_conical: f64,
    /// Each vertex's distance to F.
    pub w_close: f64,
    /// Inequality on the distance to F of vertices, points at k/m of the edges and an m × m
    /// bilinear grid in every quad (m = `deviation_grid`): at most `deviation_target` × the
    /// deviation margin.
    pub w_deviation: f64,
    pub deviation_target: f64,
    pub deviation_grid: usize,
    /// Tangential movement of each vertex.
    pub w_tangent: f64,
    /// Movement of boundary vertices across the boundary (and of corners in any tangent
    /// direction): the outline keeps its shape.
    pub w_boundary: f64,
    /// Hinge on quad corner angles below `min_angle_deg` or above 180° − `min_angle_deg`.
    pub w_angle: f64,
    pub min_angle_deg: f64,
    /// The same hinge (weight `w_angle`) on edges shorter than this × their reference length.
    pub min_edge_ratio: f64,
    /// Second differences of the movement along the mesh polylines (over the local edge
    /// length); of the positions themselves with `fair_absolute`.
    pub w_fair: f64,
    pub fair_absolute: bool,
    /// Trust region: most movement of a vertex in one step, × the mean edge length.
    pub max_step: f64,
    /// Augmented-Lagrangian rounds at full weight, at most.
    pub al_rounds: usize,
    /// Target of the relative planarity (diagonal distance over the quad's mean diagonal).
    pub planarity_tol: f64,
    /// Target of the conical residual (radians).
    pub conical_tol: f64,
    /// Print the progress of each stage and round to stderr.
    pub trace: bool,
    /// Stop when a step moves no vertex farther than this × the mean edge length.
    pub step_tolerance: f64,
}

impl Default for PqOptions {
    fn default() -> Self {
        PqOptions {
            conical: false,
            max_iterations: 2000,
            stages: 6,
            w_planarity: 1e7,
            w_conical: 1e7,
            w_close: 1.0,
            w_deviation: 1e6,
            deviation_target: 0.8,
            deviation_grid: 4,
            w_tangent: 0.1,
            w_boundary: 100.0,
            w_angle: 1e3,
            min_angle_deg: 40.0,
            min_edge_ratio: 0.5,
            w_fair: 0.1,
            fair_absolute: false,
            max_step: 0.05,
            al_rounds: 50,
            planarity_tol: 1e-8,
            conical_tol: 1e-8,
            step_tolerance: 1e-12,
            trace: false,
        }
    }
}

/// The outcome of [`optimize_pq`] (and of [`pq_solution`], [`strips_solution`]).
#[derive(Debug, Clone)]
pub struct PqResult {
    /// Optimised layout vertices (all of them, in layout order; unused ones unchanged).
    pub vertices: Vec<DVec3>,
    /// Largest distance between a quad's diagonals (model units).
    pub planarity_max: f64,
    /// Largest diagonal distance over the quad's mean diagonal length.
    pub planarity_rel_max: f64,
    /// Largest |α0 − α1 + α2 − α3| at interior valence-4 vertices (radians), conical or not.
    pub conical_max: f64,
    /// Gauss–Newton steps taken.
    pub iterations: usize,
    /// Largest vertex movement (model units).
    pub max_move: f64,
    /// Largest distance of a vertex to F (model units).
    pub vertex_deviation_max: f64,
    /// Final value of the objective.
    pub energy: f64,
    /// For strips: each strip's faces (panels) in chain order; empty for a PQ mesh.
    pub strips: Vec<Vec<usize>>,
    /// From [`pq_solution`] / [`strips_solution`]: the rationalised project (its layout is the
    /// optimised, for strips refined, mesh) — the inputs `paneling check` needs for the report.
    pub project: Option<Project>,
}

pub use crate::solve::Solution;
