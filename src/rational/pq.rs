//! The planar-quad (PQ) optimisation model (Liu et al. 2006), optionally conical: unknowns,
//! residuals and constraints; [`super::lm`] minimises it.
//!
//! The unknowns are the layout vertices. All residuals are dimensionless (lengths over the mean
//! edge length L, planarity over the quad's reference size, angles in radians):
//! - constraints, handled by an augmented Lagrangian (penalty weight × (value + shift)²):
//!   **planarity** (`w_planarity`): each quad's signed diagonal distance over its mean diagonal;
//!   **conical** (`w_conical`, with `conical` set): α0 − α1 + α2 − α3 at interior valence-4
//!   vertices; **deviation margin** (`w_deviation`, an inequality): the distance to F of
//!   vertices, points along the edges and a grid inside every quad stays under `deviation_target` × the margin, so
//!   the planar quads balance their sag about F instead of leaving it on one side;
//! - soft terms: **closeness** (`w_close`) of each vertex to F; **tangential anchor**
//!   (`w_tangent`; `w_boundary` across the boundary and at corners, so the outline keeps its
//!   shape); **shape** (`w_angle`): a hinge on quad corner angles outside
//!   [`min_angle_deg`, 180° − `min_angle_deg`] and on edges shorter than `min_edge_ratio` × their
//!   reference length, so no quad collapses into a (trivially planar) triangle; **fairness** (`w_fair`): second differences of the movement along the polylines.
//!
//! A mesh that is already planar (a cylinder grid, a translational surface with a conjugate
//! layout) has zero gradient and does not move.

use glam::DVec3;
use crate::math as m;

use super::conical::{conical_residual, corner_angle, diagonal_distance};
use super::mesh::{quads, vertex_fans, VertexFan};
use super::walk::Walker;
use super::PqOptions;
use crate::io::error::Error;
use crate::problem::Problem;

/// Residual rows: values and sparse gradients (vertex, ∂r/∂x).
#[derive(Default)]
pub(crate) struct Rows {
    pub r: Vec<f64>,
    /// Per row its term (0 planarity, 1 conical, 2 deviation, 3 closeness, 4 tangential,
    /// 5 shape, 6 fairness), for diagnostics.
    pub kind: Vec<u8>,
    cur: u8,
    start: Vec<usize>,
    ent: Vec<(usize, DVec3)>,
}

impl Rows {
    fn push(&mut self, r: f64, ent: &[(usize, DVec3)]) {
        if !r.is_finite() || ent.iter().any(|(_, g)| !g.is_finite()) {
            return;
        }
        self.r.push(r);
        self.kind.push(self.cur);
        self.start.push(self.ent.len());
        self.ent.extend_from_slice(ent);
    }
    pub fn row(&self, i: usize) -> &[(usize, DVec3)] {
        let end = self.start.get(i + 1).copied().unwrap_or(self.ent.len());
        &self.ent[self.start[i]..end]
    }
    /// Energy per term (see `kind`).
    pub fn energies(&self) -> [f64; 7] {
        let mut e = [0.0; 7];
        self.r.iter().zip(&self.kind).for_each(|(r, &k)| e[k as usize] += r * r);
        e
    }
    pub fn energy(&self) -> f64 {
        self.r.iter().map(|r| r * r).sum()
    }
}

/// Augmented-Lagrangian shifts (multiplier / penalty weight), like the constraint values:
/// per face, per vertex (conical), per deviation point (vertices, edges, faces).
#[derive(Clone, Debug, Default)]
pub(crate) struct Constraints {
    pub plan: Vec<f64>,
    pub con: Vec<f64>,
    pub dev: Vec<f64>,
}

impl Constraints {
    /// Multiplier update: equalities add their value; the inequality takes the (soft) positive
    /// part of shift + value, the same soft hinge of softness `tau` its residual uses.
    pub fn update(&mut self, c: &Constraints, tau: f64) {
        self.plan.iter_mut().zip(&c.plan).for_each(|(s, v)| *s += v);
        self.con.iter_mut().zip(&c.con).for_each(|(s, v)| *s += v);
        self.dev.iter_mut().zip(&c.dev).for_each(|(s, v)| *s = soft_hinge(*s + v, tau).map_or(0.0, |h| h.0));
    }
}

/// The optimisation model: topology, reference geometry and weights.
pub(crate) struct Model<'a> {
    pub problem: &'a Problem,
    pub opts: &'a PqOptions,
    pub faces: Vec<[usize; 4]>,
    pub fans: Vec<VertexFan>,
    pub edges: Vec<[usize; 2]>,
    pub used: Vec<bool>,
    pub x0: Vec<DVec3>,
    tangents: Vec<[(DVec3, f64); 2]>,
    size0: Vec<f64>,
    /// Points whose distance to F is bounded: vertices, points at k/m of every edge and a
    /// bilinear m × m grid inside every quad (m = `deviation_grid`), as weighted corners.
    dev_points: Vec<[(usize, f64); 4]>,
    /// Warm-started closest points: one slot per deviation point, then one per vertex.
    walker: Walker<'a>,
    /// Reference edge lengths.
    len0: Vec<f64>,
    /// Reference face normals (front side) for the fold check.
    normals0: Vec<DVec3>,
    fair: Vec<[usize; 3]>,
    /// Per fairness triple, the mean reference length of its two edges.
    fair_len: Vec<f64>,
    pub scale: f64,
    dev_target: f64,
}

/// Softness of the shape hinges: corner angles (radians) and edge-length ratios.
const ANGLE_SOFTNESS: f64 = 0.05;
const EDGE_SOFTNESS: f64 = 0.05;

/// A smooth hinge τ·ln(1 + e^(v/τ)) of a violation `v` (≈ v above τ, ≈ 0 well below 0) and its
/// derivative; `None` where it is negligible.
pub(crate) fn soft_hinge(v: f64, tau: f64) -> Option<(f64, f64)> {
    let t = v / tau;
    if !(t > -12.0) {
        return None;
    }
    let (r, d) = if t > 30.0 { (v, 1.0) } else { (tau * m::ln_1p(m::exp(t)), 1.0 / (1.0 + m::exp(-t))) };
    Some((r, d))
}

impl<'a> Model<'a> {
    pub fn new(problem: &'a Problem, opts: &'a PqOptions) -> Result<Model<'a>, Error> {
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
        // Tangent directions with their weights: free-ish sliding inside, along the boundary
        // only on the boundary, none at corners (the outline keeps its shape).
        let tangents = x0
            .iter()
            .zip(&fans)
            .map(|(&p, fan)| {
                let n = problem.surface.closest(p).normal;
                let (wt, wb) = (opts.w_tangent, opts.w_boundary);
                if fan.regular && fan.closed {
                    let t1 = n.any_orthonormal_vector();
                    return [(t1, wt), (n.cross(t1), wt)];
                }
                let along = match (fan.corners.first(), fan.corners.last()) {
                    (Some(a), Some(b)) if fan.regular && fan.corners.len() >= 2 => x0[b.next] - x0[a.prev],
                    _ => DVec3::ZERO,
                };
                let t1 = (along - n * along.dot(n)).normalize_or_zero();
                if t1 == DVec3::ZERO {
                    let t1 = n.any_orthonormal_vector();
                    return [(t1, wb), (n.cross(t1), wb)];
                }
                [(t1, wt), (n.cross(t1), wb)]
            })
            .collect();
        let size0 = faces.iter().map(|q| 0.5 * ((x0[q[2]] - x0[q[0]]).length() + (x0[q[3]] - x0[q[1]]).length())).collect();
        let m = opts.deviation_grid.max(1);
        let mut dev_points: Vec<[(usize, f64); 4]> = (0..nv).filter(|&v| used[v]).map(|v| [(v, 1.0), (v, 0.0), (v, 0.0), (v, 0.0)]).collect();
        for &[a, b] in &edges {
            for k in 1..m {
                let t = k as f64 / m as f64;
                dev_points.push([(a, 1.0 - t), (b, t), (a, 0.0), (a, 0.0)]);
            }
        }
        for q in &faces {
            for i in 1..m {
                for j in 1..m {
                    let (s, t) = (i as f64 / m as f64, j as f64 / m as f64);
                    dev_points.push([(q[0], (1.0 - s) * (1.0 - t)), (q[1], s * (1.0 - t)), (q[2], s * t), (q[3], (1.0 - s) * t)]);
                }
            }
        }
        let walker = Walker::new(&problem.surface, dev_points.len() + nv);
        let len0 = edges.iter().map(|&[a, b]| (x0[a] - x0[b]).length().max(1e-12 * scale)).collect();
        let normals0 = faces.iter().map(|q| (x0[q[2]] - x0[q[0]]).cross(x0[q[3]] - x0[q[1]]).normalize_or_zero()).collect();
        let mut fair = Vec::new();
        for (v, fan) in fans.iter().enumerate() {
            for (a, b) in fan.opposite_pairs() {
                fair.push([a, v, b]);
            }
        }
        let fair_len = fair.iter().map(|&[a, v, b]| (0.5 * ((x0[a] - x0[v]).length() + (x0[b] - x0[v]).length())).max(1e-9 * scale)).collect();
        let dev_target = opts.deviation_target * problem.deviation_tol();
        Ok(Model { problem, opts, faces, fans, edges, used, x0, tangents, size0, walker, dev_points, len0, normals0, fair, fair_len, scale, dev_target })
    }

    /// Vertex coupling for the sparse factorisation.
    pub fn adjacency(&self) -> Vec<Vec<usize>> {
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

    /// Signed distance of `q` to F's smooth interpolation, measured along the smooth normal at
    /// the closest point (lifted, see `Surface::lift`), and its gradient (that normal); `slot`
    /// keys the warm start. Smooth in q, unlike the distance to the facets.
    fn signed_distance(&self, slot: usize, q: DVec3) -> (f64, DVec3) {
        let s = &self.problem.surface;
        let (t, bary) = self.walker.closest(slot, q);
        let p = s.lift(t, bary);
        let n = s.smooth_normal(t, bary);
        ((q - p).dot(n), n)
    }

    /// Softness of the deviation hinge: 1 mm, over L.
    pub fn dev_softness(&self) -> f64 {
        self.problem.mm() / self.scale
    }

    /// Zero shifts of the right sizes.
    pub fn no_shifts(&self) -> Constraints {
        let nd = self.dev_points.len();
        Constraints { plan: vec![0.0; self.faces.len()], con: vec![0.0; self.x0.len()], dev: vec![0.0; nd] }
    }

    /// All residual rows at `x` (constraint weights × `stage`, shifted by `shift`) and the
    /// constraint values (deviation: excess over the target, over L; inactive points ≤ 0).
    pub fn residuals(&self, x: &[DVec3], stage: f64, shift: &Constraints) -> (Rows, Constraints) {
        let mut values = self.no_shifts();
        let o = self.opts;
        let inv_l = 1.0 / self.scale;
        let mut rows = Rows::default();
        let wp = (o.w_planarity * stage).sqrt();
        for (f, q) in self.faces.iter().enumerate() {
            if let Some((r, g)) = diagonal_distance(x[q[0]], x[q[1]], x[q[2]], x[q[3]]) {
                let c = r / self.size0[f];
                values.plan[f] = c;
                let s = wp / self.size0[f];
                rows.cur = 0;
                rows.push((c + shift.plan[f]) * wp, &[(q[0], g[0] * s), (q[1], g[1] * s), (q[2], g[2] * s), (q[3], g[3] * s)]);
            }
        }
        if o.conical {
            let wk = (o.w_conical * stage).sqrt();
            for (v, fan) in self.fans.iter().enumerate() {
                if let Some((r, g)) = conical_residual(x, v, fan) {
                    values.con[v] = r;
                    let g: Vec<(usize, DVec3)> = g.into_iter().map(|(i, d)| (i, d * wk)).collect();
                    rows.cur = 1;
                    rows.push((r + shift.con[v]) * wk, &g);
                }
            }
        }
        let (wc, wd) = (o.w_close.sqrt() * inv_l, (o.w_deviation * stage).sqrt());
        // The deviation inequality as a soft hinge (softness 1 mm), shifted by its multiplier.
        let tau = self.dev_softness();
        let mut hinge = |rows: &mut Rows, i: usize, pts: &[(usize, f64)], r: f64, g: DVec3| {
            let c = (r.abs() - self.dev_target) * inv_l;
            values.dev[i] = c;
            if wd > 0.0 {
                if let Some((h, dh)) = soft_hinge(c + shift.dev[i], tau) {
                    let s = r.signum() * wd * inv_l * dh;
                    let ent: Vec<(usize, DVec3)> = pts.iter().filter(|p| p.1 != 0.0).map(|&(v, w)| (v, g * (w * s))).collect();
                    let prev = rows.cur;
                    rows.cur = 2;
                    rows.push(h * wd, &ent);
                    rows.cur = prev;
                }
            }
        };
        for v in 0..x.len() {
            if !self.used[v] {
                continue;
            }
            let (r, g) = self.signed_distance(self.dev_points.len() + v, x[v]);
            rows.cur = 3;
            rows.push(r * wc, &[(v, g * wc)]);
            let d = x[v] - self.x0[v];
            for (t, w) in self.tangents[v] {
                let w = w.sqrt() * inv_l;
                rows.cur = 4;
                rows.push(d.dot(t) * w, &[(v, t * w)]);
            }
        }
        for (i, pts) in self.dev_points.iter().enumerate() {
            let p: DVec3 = pts.iter().map(|&(v, w)| x[v] * w).sum();
            let (r, g) = self.signed_distance(i, p);
            hinge(&mut rows, i, pts, r, g);
        }
        // Shape: soft hinges (smooth, so the Gauss–Newton model sees them coming) on corner
        // angles outside [θmin, 180° − θmin] and on edges shorter than `min_edge_ratio` × their
        // reference length: a quad must not collapse into a (trivially planar) triangle.
        let wa = o.w_angle.sqrt();
        if wa > 0.0 {
            rows.cur = 5;
            let lo = o.min_angle_deg.to_radians();
            let hi = std::f64::consts::PI - lo;
            for q in &self.faces {
                for k in 0..4 {
                    let (p, v, n) = (q[(k + 3) % 4], q[k], q[(k + 1) % 4]);
                    if let Some((a, g)) = corner_angle(x[v], x[p], x[n]) {
                        // Violation (positive when outside) and its sign w.r.t. the angle.
                        let (viol, sign) = if a - lo < hi - a { (lo - a, -1.0) } else { (a - hi, 1.0) };
                        if let Some((r, dr)) = soft_hinge(viol, ANGLE_SOFTNESS) {
                            let s = wa * dr * sign;
                            rows.push(r * wa, &[(v, g[0] * s), (p, g[1] * s), (n, g[2] * s)]);
                        }
                    }
                }
            }
            if o.min_edge_ratio > 0.0 {
                for (e, &[a, b]) in self.edges.iter().enumerate() {
                    let d = x[b] - x[a];
                    let (l, l0) = (d.length(), self.len0[e]);
                    if l > 0.0 {
                        if let Some((r, dr)) = soft_hinge(o.min_edge_ratio - l / l0, EDGE_SOFTNESS) {
                            let g = d * (-wa * dr / (l * l0));
                            rows.push(r * wa, &[(b, g), (a, -g)]);
                        }
                    }
                }
            }
        }
        let wf = o.w_fair.sqrt();
        if wf > 0.0 {
            rows.cur = 6;
            for (&[a, v, b], &l) in self.fair.iter().zip(&self.fair_len) {
                // Second difference along the polyline over the local edge length: an angle.
                let mut d = x[a] - 2.0 * x[v] + x[b];
                if !o.fair_absolute {
                    d -= self.x0[a] - 2.0 * self.x0[v] + self.x0[b];
                }
                let w = wf / l;
                for ax in [DVec3::X, DVec3::Y, DVec3::Z] {
                    rows.push(d.dot(ax) * w, &[(a, ax * w), (v, ax * (-2.0 * w)), (b, ax * w)]);
                }
            }
        }
        (rows, values)
    }

    /// Some quad is no longer convex as seen from F's front side (a fold or a flip).
    pub fn folded(&self, x: &[DVec3]) -> bool {
        self.faces.iter().zip(&self.normals0).any(|(q, &n0)| {
            (0..4).any(|k| {
                let (a, b, c) = (x[q[(k + 3) % 4]], x[q[k]], x[q[(k + 1) % 4]]);
                !((c - b).cross(a - b).dot(n0) > 0.0)
            })
        })
    }

    /// Planarity (max diagonal distance, max relative to the quad's mean diagonal) and the
    /// largest conical residual at interior valence-4 vertices.
    pub fn measures(&self, x: &[DVec3]) -> (f64, f64, f64) {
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
