//! Rationalisations that the seed's Fig. 3 sets against the paneling algorithm: planar-quad
//! meshes (Liu et al. 2006), conical ones, and developable strips made by refining a PQ mesh in
//! one direction (Pottmann et al. 2008).
//!
//! - [`optimize_pq`]: moves the vertices of a quad layout (along F's normal and tangentially,
//!   within the deviation margin) until every quad is planar — optionally conical — while
//!   staying close to F and fair ([`pq`], a Levenberg–Marquardt method on a sparse envelope
//!   Cholesky, [`sparse`]).
//! - [`refine_strips`]: splits every quad into 2^k strips along one edge family ([`strips`]).
//! - [`pq_solution`], [`strips_solution`]: the result as an ordinary [`Solution`] — one plane
//!   mold, one planar panel per quad, curve points on the mesh edges, divergence 0 — so reports,
//!   `paneling check`, the stats and the viewer apply unchanged ([`report`]).
//!
//! Planarity is the distance between a quad's diagonals (model units), relative: over the
//! quad's mean diagonal length. The conical condition at an interior valence-4 vertex with face
//! angles α0..α3 in cyclic order: α0 + α2 = α1 + α3 ([`conical`]).

pub mod conical;
pub mod mesh;
pub mod pq;
pub mod report;
pub mod sparse;
pub mod strips;

use glam::DVec3;

use crate::io::project::Project;

pub use pq::optimize_pq;
pub use report::{planar_paneling, pq_solution, pq_solution_with, rationalised_project, strip_kinks, strips_solution, strips_solution_with};
pub use strips::{refine_strips, refine_strips_along};

/// Options of the planar-quad optimisation. Weights multiply dimensionless squared residuals
/// (lengths over the mean edge length, planarity over the quad size, angles in radians).
#[derive(Debug, Clone)]
pub struct PqOptions {
    /// Also impose the conical angle condition at interior valence-4 vertices.
    pub conical: bool,
    /// Most Gauss–Newton (linearisation) steps.
    pub max_iterations: usize,
    pub w_planarity: f64,
    pub w_conical: f64,
    /// Each vertex's distance to F.
    pub w_close: f64,
    /// Hinge on the distance to F of vertices, edge midpoints and quad centroids beyond
    /// `deviation_target` × the deviation margin.
    pub w_deviation: f64,
    pub deviation_target: f64,
    /// Tangential movement of each vertex.
    pub w_tangent: f64,
    /// Second differences of the movement along the mesh polylines.
    pub w_fair: f64,
    /// Stop when a step moves no vertex farther than this × the mean edge length.
    pub step_tolerance: f64,
}

impl Default for PqOptions {
    fn default() -> Self {
        PqOptions {
            conical: false,
            max_iterations: 200,
            w_planarity: 1e6,
            w_conical: 1e6,
            w_close: 1.0,
            w_deviation: 100.0,
            deviation_target: 0.5,
            w_tangent: 0.1,
            w_fair: 0.1,
            step_tolerance: 1e-10,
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
