//! The residual rows of the continuous step, each a sparse row over the unknowns' columns and
//! divided by its own limit: divergence (the full gap vector p_j − p_i at a seam sample, along
//! the mean normal and two tangents), kink (the normals' difference along two tangents),
//! closeness of each panel to F (interior samples), and for the curve network closeness to F
//! and fairness (second differences along every edge).
//!
//! Jacobians, first order: a panel's twist (ω, τ) about its centroid o moves its foot p of a
//! fixed point c by n(n·(ω×(p−o) + τ)) − s ω×n (s = n·(c − p)) and turns its normal by ω×n; a
//! shape parameter θ moves the foot by −(∂d/∂θ) n (`Shape::dist_param_grad`, d the signed
//! distance); a displacement δ of c along F's normal n_F moves the foot by (I − n nᵀ) n_F δ.

use glam::DVec3;

use crate::geom::tangents;
use crate::molds::{MoldType, ParamGrad, MAX_PARAMS};
use crate::problem::Problem;
use crate::solution::Paneling;

use super::unknowns::{Unknowns, NONE};

/// One seam sample: edge, sample, its panels, and its reweighting factors.
pub(super) struct Sample {
    pub e: usize,
    pub k: usize,
    pub i: usize,
    pub j: usize,
    pub sharp: bool,
    pub w_div: f64,
    pub w_kink: f64,
}

/// The seam samples that some unknown touches.
pub(super) fn samples(problem: &Problem, p: &Paneling, u: &Unknowns) -> Vec<Sample> {
    let mut out = Vec::new();
    for (e, edge) in problem.layout.seams() {
        let (i, j) = (edge.faces[0] as usize, edge.faces[1] as usize);
        let touched = |f: usize| u.panel[f] != NONE || u.mold[p.panels[f].mold] != NONE;
        for k in 0..problem.edges[e].curve_points.len() {
            if touched(i) || touched(j) || u.node[e][k] != NONE {
                out.push(Sample { e, k, i, j, sharp: edge.sharp.is_some(), w_div: 1.0, w_kink: 1.0 });
            }
        }
    }
    out
}

/// Rows in compressed form: row `r` has the entries `ptr[r]..ptr[r + 1]`.
#[derive(Default)]
pub(super) struct Rows {
    pub ptr: Vec<u32>,
    pub col: Vec<u32>,
    pub val: Vec<f64>,
    pub r: Vec<f64>,
    pub w: Vec<f64>,
    jac: bool,
}

impl Rows {
    fn new(jac: bool) -> Rows {
        Rows { ptr: vec![0], jac, ..Default::default() }
    }
    /// Adds `v` to column `c` of the row being built (merging a repeated column).
    fn add(&mut self, c: u32, v: f64) {
        if !self.jac || c == NONE || v == 0.0 {
            return;
        }
        let start = *self.ptr.last().unwrap() as usize;
        if let Some(t) = (start..self.col.len()).rev().find(|&t| self.col[t] == c) {
            self.val[t] += v;
        } else {
            self.col.push(c);
            self.val.push(v);
        }
    }
    fn add3(&mut self, c: u32, v: DVec3) {
        if c != NONE {
            for (t, x) in v.to_array().into_iter().enumerate() {
                self.add(c + t as u32, x);
            }
        }
    }
    fn finish(&mut self, r: f64, w: f64) {
        self.r.push(r);
        self.w.push(w);
        self.ptr.push(self.col.len() as u32);
    }
    /// Σ w r².
    pub fn energy(&self) -> f64 {
        self.r.iter().zip(&self.w).map(|(r, w)| w * r * r).sum()
    }
    pub fn len(&self) -> usize {
        self.r.len()
    }
}

/// A panel's foot of a point: position, unit normal (front side), signed distance of the point
/// along it, and the signed distance's parameter gradient (same orientation).
struct Foot {
    p: DVec3,
    n: DVec3,
    s: f64,
    g: ParamGrad,
    /// How the normal turns (world, same orientation), when asked for: `dn_dq[a]` per unit
    /// move of the point along the tangent `along[a]`, and `dn_dtheta[t]` per unit of parameter t.
    turn: Option<Turn>,
}

struct Turn {
    along: [DVec3; 2],
    dn_dq: [DVec3; 2],
    dn_dtheta: [DVec3; MAX_PARAMS],
}

/// `turn`: also the normal's derivatives, by differences of the foot along two tangents (the
/// normal is the gradient of the signed distance d, so ∂n/∂θ = ∇_q(∂d/∂θ)).
fn foot(problem: &Problem, p: &Paneling, i: usize, c: DVec3, grad: bool, turn: bool) -> Foot {
    let panel = &p.panels[i];
    let shape = &p.molds[panel.mold].shape;
    if shape.kind == MoldType::Custom {
        let (q, n) = p.project(problem, i, c);
        return Foot { p: q, n, s: n.dot(c - q), g: [0.0; MAX_PARAMS], turn: None };
    }
    let m = &panel.motion;
    let qm = m.to_mold(c);
    let (pm, nm) = shape.project(qm);
    let (q, mut n) = (m.to_world(pm), m.normal_to_world(nm));
    let mut g = if grad || turn { shape.dist_param_grad(pm, nm) } else { [0.0; MAX_PARAMS] };
    let sign = if n.dot(problem.segments[panel.segment].centre_normal) < 0.0 { -1.0 } else { 1.0 };
    let turn = turn.then(|| {
        let h = 1e-3 * (c - problem.segments[panel.segment].fan.centre).length().max(1e-6);
        let (a1, a2) = tangents(nm);
        let mut t = Turn { along: [m.normal_to_world(a1), m.normal_to_world(a2)], dn_dq: [DVec3::ZERO; 2], dn_dtheta: [DVec3::ZERO; MAX_PARAMS] };
        for (a, dir) in [a1, a2].into_iter().enumerate() {
            let (p1, n1) = shape.project(qm + dir * h);
            let n1 = if n1.dot(nm) < 0.0 { -n1 } else { n1 };
            t.dn_dq[a] = m.normal_to_world(n1 - nm) * (sign / h);
            let g1 = if grad { shape.dist_param_grad(p1, n1) } else { [0.0; MAX_PARAMS] };
            for k in 0..shape.params.len().min(MAX_PARAMS) {
                t.dn_dtheta[k] += t.along[a] * (sign * (g1[k] - g[k]) / h);
            }
        }
        t
    });
    if sign < 0.0 {
        n = -n;
        g = g.map(|x| -x);
    }
    Foot { p: q, n, s: n.dot(c - q), g, turn }
}

/// Builds every row (with Jacobians when `jac`, else residuals only, for trial energies).
pub(super) fn build(problem: &Problem, p: &Paneling, u: &Unknowns, samples: &[Sample], s: &super::ContinuousSettings, jac: bool) -> Rows {
    let mut rows = Rows::new(jac);
    let mold_col = |i: usize| u.mold[p.panels[i].mold];
    let np_of = |i: usize| p.molds[p.panels[i].mold].shape.params.len();
    for smp in samples {
        let c = p.curve_point(problem, smp.e, smp.k);
        let nf = problem.edges[smp.e].normals[smp.k];
        let turn = jac && !smp.sharp;
        let fi = foot(problem, p, smp.i, c, jac && mold_col(smp.i) != NONE, turn);
        let fj = foot(problem, p, smp.j, c, jac && mold_col(smp.j) != NONE, turn);
        let nbar = (fi.n + fj.n).normalize_or_zero();
        if nbar == DVec3::ZERO {
            continue;
        }
        let (t1, t2) = tangents(nbar);
        let delta = problem.divergence_limit(smp.e, smp.k);
        let node = u.node[smp.e][smp.k];
        let dirs = if s.tangential || node != NONE { &[nbar, t1, t2][..] } else { &[nbar][..] };
        for &dir in dirs {
            if jac {
                for (f, side, sign) in [(&fi, smp.i, -1.0), (&fj, smp.j, 1.0)] {
                    let a = sign / delta;
                    let un = dir.dot(f.n);
                    let pc = u.panel[side];
                    if pc != NONE {
                        rows.add3(pc, ((f.p - u.centroids[side]).cross(f.n) * un - f.n.cross(dir) * f.s) * a);
                        rows.add3(pc + 3, f.n * (un * a));
                    }
                    let mc = mold_col(side);
                    if mc != NONE {
                        for t in 0..np_of(side) {
                            rows.add(mc + t as u32, -un * f.g[t] * a);
                        }
                    }
                    rows.add(node, dir.dot(nf - f.n * f.n.dot(nf)) * a);
                }
            }
            rows.finish((fj.p - fi.p).dot(dir) / delta, smp.w_div);
        }
        if smp.sharp {
            continue;
        }
        let kappa = problem.kink_limit(smp.e, smp.k).to_radians();
        for t in [t1, t2] {
            if jac {
                // t·dn: the twist turns the normal (ω×n) and moves the point over the panel
                // (−(ω×(c−o) + τ) in the panel's frame), a parameter turns it, and so does the
                // point's displacement.
                for (f, side, sign) in [(&fi, smp.i, 1.0), (&fj, smp.j, -1.0)] {
                    let a = sign / kappa;
                    let Some(turn) = &f.turn else { continue };
                    let pc = u.panel[side];
                    if pc != NONE {
                        let mut dw = f.n.cross(t);
                        let mut dt = DVec3::ZERO;
                        for b in 0..if s.sliding { 2 } else { 0 } {
                            let tb = t.dot(turn.dn_dq[b]);
                            dw -= (c - u.centroids[side]).cross(turn.along[b]) * tb;
                            dt -= turn.along[b] * tb;
                        }
                        rows.add3(pc, dw * a);
                        rows.add3(pc + 3, dt * a);
                    }
                    let mc = mold_col(side);
                    if mc != NONE {
                        for k in 0..np_of(side) {
                            rows.add(mc + k as u32, t.dot(turn.dn_dtheta[k]) * a);
                        }
                    }
                    let dq: f64 = (0..2).map(|b| t.dot(turn.dn_dq[b]) * turn.along[b].dot(nf)).sum();
                    rows.add(node, dq * a);
                }
            }
            rows.finish(t.dot(fi.n - fj.n) / kappa, smp.w_kink);
        }
    }
    // Closeness of the panels to F, on every third interior sample.
    for (i, panel) in p.panels.iter().enumerate() {
        let (pc, mc) = (u.panel[i], mold_col(i));
        if pc == NONE && mc == NONE {
            continue;
        }
        let seg = &problem.segments[panel.segment];
        let dev = problem.segment_deviation_limit(panel.segment);
        for &q in seg.points[..seg.interior].iter().step_by(3) {
            let f = foot(problem, p, i, q, jac && mc != NONE, false);
            if jac {
                if pc != NONE {
                    rows.add3(pc, (f.p - u.centroids[i]).cross(f.n) * (-1.0 / dev));
                    rows.add3(pc + 3, f.n * (-1.0 / dev));
                }
                if mc != NONE {
                    for t in 0..np_of(i) {
                        rows.add(mc + t as u32, f.g[t] / dev);
                    }
                }
            }
            rows.finish(f.s / dev, s.closeness);
        }
    }
    // The curve network: closeness to F of every node, fairness along every edge it touches.
    for c in u.first_node..u.n {
        let (e, k) = u.node_at[c - u.first_node];
        rows.add(c as u32, 1.0 / problem.deviation_limit(e, k));
        rows.finish(u.node_value(p, c) / problem.deviation_limit(e, k), s.closeness);
    }
    if u.n > u.first_node {
        for (e, nodes) in u.node.iter().enumerate() {
            if nodes.iter().all(|&c| c == NONE) {
                continue;
            }
            let o = &p.offsets[e];
            for k in 1..nodes.len().saturating_sub(1) {
                let delta = problem.divergence_limit(e, k);
                for (t, a) in [(k - 1, 1.0), (k, -2.0), (k + 1, 1.0)] {
                    rows.add(nodes[t], a / delta);
                }
                rows.finish((o[k - 1] - 2.0 * o[k] + o[k + 1]) / delta, s.fairness);
            }
        }
    }
    rows
}
