//! Planar-quad (PQ) optimisation of a quad layout (Liu et al. 2006), optionally conical.
//!
//! The unknowns are the layout vertices. A damped Gauss–Newton (Levenberg–Marquardt) method
//! minimises the sum of squared residuals, all made dimensionless by the mean edge length L:
//! - **planarity** (weight `w_planarity`): each quad's signed diagonal distance over its
//!   reference size (mean diagonal) — a penalty strong enough to act as a constraint;
//! - **conical** (`w_conical`, with `conical` set): α0 − α1 + α2 − α3 at interior valence-4 vertices;
//! - **closeness** (`w_close`): each vertex's distance to F (it moves along the normal);
//! - **deviation margin** (`w_deviation`): a hinge on the distance to F of vertices, edge
//!   midpoints and quad centroids beyond `deviation_target` × the deviation margin, so the
//!   planar quads balance their sag about F instead of leaving it on one side;
//! - **tangential anchor** (`w_tangent`): the tangential part of each vertex's movement;
//! - **fairness** (`w_fair`): second differences of the movement along the mesh polylines.
//!
//! Each step solves the normal equations with the envelope Cholesky of [`super::sparse`];
//! every energy is evaluated exactly (closest points on F recomputed), so a step is accepted
//! only when it lowers the true energy. A mesh that is already planar (a cylinder grid, a
//! translational surface with a conjugate layout) has zero gradient and does not move.

use glam::DVec3;

use super::conical::{conical_residual, diagonal_distance};
use super::mesh::{quads, vertex_fans, VertexFan};
use super::sparse::Envelope;
use super::{PqOptions, PqResult};
use crate::io::error::Error;
use crate::problem::Problem;

/// Residual rows: values and sparse gradients (vertex, ∂r/∂x).
#[derive(Default)]
struct Rows {
    r: Vec<f64>,
    start: Vec<usize>,
    ent: Vec<(usize, DVec3)>,
}

impl Rows {
    fn push(&mut self, r: f64, ent: &[(usize, DVec3)]) {
        if !r.is_finite() || ent.iter().any(|(_, g)| !g.is_finite()) {
            return;
        }
        self.r.push(r);
        self.start.push(self.ent.len());
        self.ent.extend_from_slice(ent);
    }
    fn row(&self, i: usize) -> &[(usize, DVec3)] {
        let end = self.start.get(i + 1).copied().unwrap_or(self.ent.len());
        &self.ent[self.start[i]..end]
    }
    fn energy(&self) -> f64 {
        self.r.iter().map(|r| r * r).sum()
    }
}

/// The optimisation model: topology, reference geometry and weights.
struct Model<'a> {
    problem: &'a Problem,
    opts: &'a PqOptions,
    faces: Vec<[usize; 4]>,
    fans: Vec<VertexFan>,
    edges: Vec<[usize; 2]>,
    used: Vec<bool>,
    x0: Vec<DVec3>,
    tangents: Vec<[DVec3; 2]>,
    size0: Vec<f64>,
    fair: Vec<[usize; 3]>,
    scale: f64,
    dev_target: f64,
}

/// Signed distance to F of `q` and its gradient direction.
fn signed_distance(problem: &Problem, q: DVec3, tiny: f64) -> (f64, DVec3) {
    let h = problem.surface.closest(q);
    let nf = problem.surface.face_normals[h.triangle];
    let d = q - h.point;
    let dist = d.length();
    if !(dist > tiny) {
        return (0.0, if nf == DVec3::ZERO { h.normal } else { nf });
    }
    let s = if d.dot(nf) < 0.0 { -1.0 } else { 1.0 };
    (s * dist, d * (s / dist))
}

impl<'a> Model<'a> {
    fn new(problem: &'a Problem, opts: &'a PqOptions) -> Result<Model<'a>, Error> {
        let layout = &problem.layout;
        let faces = quads(layout)?;
        let nv = layout.vertices.len();
        let fans = vertex_fans(nv, &faces);
        let mut used = vec![false; nv];
        faces.iter().flatten().for_each(|&v| used[v] = true);
        let x0 = layout.vertices.clone();
        let edges: Vec<[usize; 2]> = layout.edges.iter().map(|e| [e.vertices[0] as usize, e.vertices[1] as usize]).collect();
        let scale = edges.iter().map(|&[a, b]| (x0[a] - x0[b]).length()).sum::<f64>() / edges.len().max(1) as f64;
        if !(scale > 0.0) || !scale.is_finite() {
            return Err(Error::Usage("the layout's edges have zero length".into()));
        }
        let tangents = x0
            .iter()
            .map(|&p| {
                let n = problem.surface.closest(p).normal;
                let t1 = n.any_orthonormal_vector();
                [t1, n.cross(t1)]
            })
            .collect();
        let size0 = faces.iter().map(|q| 0.5 * ((x0[q[2]] - x0[q[0]]).length() + (x0[q[3]] - x0[q[1]]).length())).collect();
        let mut fair = Vec::new();
        for (v, fan) in fans.iter().enumerate() {
            for (a, b) in fan.opposite_pairs() {
                fair.push([a, v, b]);
            }
        }
        let dev_target = opts.deviation_target * problem.deviation_tol();
        Ok(Model { problem, opts, faces, fans, edges, used, x0, tangents, size0, fair, scale, dev_target })
    }

    /// Vertex coupling for the sparse factorisation.
    fn adjacency(&self) -> Vec<Vec<usize>> {
        let mut adj = vec![Vec::new(); self.x0.len()];
        let mut clique = |vs: &[usize]| {
            for &a in vs {
                for &b in vs {
                    if a != b {
                        adj[a].push(b);
                    }
                }
            }
        };
        self.faces.iter().for_each(|q| clique(q));
        self.fair.iter().for_each(|t| clique(t));
        if self.opts.conical {
            for (v, fan) in self.fans.iter().enumerate() {
                if fan.interior4() {
                    let mut vs = vec![v];
                    vs.extend(fan.corners.iter().map(|c| c.next));
                    clique(&vs);
                }
            }
        }
        for a in &mut adj {
            a.sort_unstable();
            a.dedup();
        }
        adj
    }

    /// All residual rows at `x`.
    fn residuals(&self, x: &[DVec3]) -> Rows {
        let o = self.opts;
        let inv_l = 1.0 / self.scale;
        let tiny = 1e-12 * self.scale;
        let mut rows = Rows::default();
        let wp = o.w_planarity.sqrt();
        for (f, q) in self.faces.iter().enumerate() {
            if let Some((r, g)) = diagonal_distance(x[q[0]], x[q[1]], x[q[2]], x[q[3]]) {
                let s = wp / self.size0[f];
                rows.push(r * s, &[(q[0], g[0] * s), (q[1], g[1] * s), (q[2], g[2] * s), (q[3], g[3] * s)]);
            }
        }
        if o.conical {
            let wk = o.w_conical.sqrt();
            for (v, fan) in self.fans.iter().enumerate() {
                if let Some((r, g)) = conical_residual(x, v, fan) {
                    let g: Vec<(usize, DVec3)> = g.into_iter().map(|(i, d)| (i, d * wk)).collect();
                    rows.push(r * wk, &g);
                }
            }
        }
        let (wc, wt, wd) = (o.w_close.sqrt() * inv_l, o.w_tangent.sqrt() * inv_l, o.w_deviation.sqrt() * inv_l);
        let hinge = |rows: &mut Rows, pts: &[(usize, f64)], r: f64, g: DVec3| {
            let excess = r.abs() - self.dev_target;
            if excess > 0.0 && wd > 0.0 {
                let ent: Vec<(usize, DVec3)> = pts.iter().map(|&(v, w)| (v, g * (w * wd))).collect();
                rows.push(r.signum() * excess * wd, &ent);
            }
        };
        for v in 0..x.len() {
            if !self.used[v] {
                continue;
            }
            let (r, g) = signed_distance(self.problem, x[v], tiny);
            rows.push(r * wc, &[(v, g * wc)]);
            hinge(&mut rows, &[(v, 1.0)], r, g);
            let d = x[v] - self.x0[v];
            for t in self.tangents[v] {
                rows.push(d.dot(t) * wt, &[(v, t * wt)]);
            }
        }
        for &[a, b] in &self.edges {
            let (r, g) = signed_distance(self.problem, 0.5 * (x[a] + x[b]), tiny);
            hinge(&mut rows, &[(a, 0.5), (b, 0.5)], r, g);
        }
        for q in &self.faces {
            let c = 0.25 * (x[q[0]] + x[q[1]] + x[q[2]] + x[q[3]]);
            let (r, g) = signed_distance(self.problem, c, tiny);
            hinge(&mut rows, &[(q[0], 0.25), (q[1], 0.25), (q[2], 0.25), (q[3], 0.25)], r, g);
        }
        let wf = o.w_fair.sqrt() * inv_l;
        if wf > 0.0 {
            for &[a, v, b] in &self.fair {
                let d = (x[a] - self.x0[a]) - 2.0 * (x[v] - self.x0[v]) + (x[b] - self.x0[b]);
                for ax in [DVec3::X, DVec3::Y, DVec3::Z] {
                    rows.push(d.dot(ax) * wf, &[(a, ax * wf), (v, ax * (-2.0 * wf)), (b, ax * wf)]);
                }
            }
        }
        rows
    }

    /// Planarity (max diagonal distance, max relative to the quad's mean diagonal) and the
    /// largest conical residual at interior valence-4 vertices.
    fn measures(&self, x: &[DVec3]) -> (f64, f64, f64) {
        let (mut pmax, mut prel) = (0.0f64, 0.0f64);
        for q in &self.faces {
            let size = 0.5 * ((x[q[2]] - x[q[0]]).length() + (x[q[3]] - x[q[1]]).length());
            let r = match diagonal_distance(x[q[0]], x[q[1]], x[q[2]], x[q[3]]) {
                Some((r, _)) => r.abs(),
                None => f64::INFINITY,
            };
            pmax = pmax.max(r);
            prel = prel.max(r / size.max(1e-300));
        }
        let mut cmax = 0.0f64;
        for (v, fan) in self.fans.iter().enumerate() {
            if fan.interior4() {
                let r = conical_residual(x, v, fan).map(|(r, _)| r.abs()).unwrap_or(f64::INFINITY);
                cmax = cmax.max(r);
            }
        }
        (pmax, prel, cmax)
    }
}

/// Optimises a quad layout to planar quads (conical too with `opts.conical`), staying close to
/// F and fair. Fails with [`Error::Usage`] when a face is not a quad.
pub fn optimize_pq(problem: &Problem, opts: &PqOptions) -> Result<PqResult, Error> {
    let model = Model::new(problem, opts)?;
    let adj = model.adjacency();
    let mut env = Envelope::new(&adj);
    let nv = model.x0.len();
    let mut x = model.x0.clone();
    let mut rows = model.residuals(&x);
    let mut energy = rows.energy();
    let mut lambda = 1e-4;
    let mut iterations = 0;
    let step_tol = opts.step_tolerance * model.scale;
    while iterations < opts.max_iterations {
        iterations += 1;
        // Normal equations H = JᵀJ, b = Jᵀr.
        env.clear();
        let mut b = vec![DVec3::ZERO; nv];
        for i in 0..rows.r.len() {
            let row = rows.row(i);
            env.add_outer(row);
            for &(v, g) in row {
                b[v] += g * rows.r[i];
            }
        }
        let diag = env.diagonal();
        let grad_max = b.iter().map(|g| g.abs().max_element()).fold(0.0, f64::max);
        if !(grad_max > 1e-30) {
            break; // already optimal (e.g. a planar mesh on its own surface)
        }
        let mut accepted = false;
        let mut small_step = false;
        while lambda < 1e12 {
            let mut m = env.clone();
            let damp: Vec<[f64; 3]> = diag.iter().map(|d| d.map(|x| lambda * x + 1e-12 * (1.0 + x))).collect();
            m.add_diagonal(&damp);
            if !m.factor() {
                lambda *= 10.0;
                continue;
            }
            let neg: Vec<DVec3> = b.iter().map(|&g| -g).collect();
            let delta = m.solve(&neg);
            if delta.iter().any(|d| !d.is_finite()) {
                lambda *= 10.0;
                continue;
            }
            let xn: Vec<DVec3> = x.iter().zip(&delta).map(|(a, d)| *a + *d).collect();
            let rn = model.residuals(&xn);
            let en = rn.energy();
            let step = delta.iter().map(|d| d.length()).fold(0.0, f64::max);
            if en.is_finite() && en <= energy {
                let gain = energy - en;
                x = xn;
                rows = rn;
                small_step = step < step_tol || gain <= 1e-14 * energy;
                energy = en;
                lambda = (lambda / 3.0).max(1e-9);
                accepted = true;
                break;
            }
            if step < step_tol {
                small_step = true;
                break;
            }
            lambda *= 6.0;
        }
        if !accepted || small_step {
            break;
        }
    }
    let (planarity_max, planarity_rel_max, conical_max) = model.measures(&x);
    let max_move = (0..nv).filter(|&v| model.used[v]).map(|v| (x[v] - model.x0[v]).length()).fold(0.0, f64::max);
    let vertex_deviation_max = (0..nv).filter(|&v| model.used[v]).map(|v| problem.surface.distance(x[v])).fold(0.0, f64::max);
    Ok(PqResult {
        vertices: x,
        planarity_max,
        planarity_rel_max,
        conical_max,
        iterations,
        max_move,
        vertex_deviation_max,
        energy,
        strips: Vec::new(),
        project: None,
    })
}
