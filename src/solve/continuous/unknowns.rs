//! The unknowns of the continuous step and their columns: a rigid twist (6) per free panel,
//! the shape parameters of every shared mold whose panels are all free (its `param_names`),
//! and one displacement per curve-network node (a layout vertex is one node that every edge
//! ending there uses, so the curve network stays connected; the inner samples of an edge are
//! one node each). Applying a step keeps shapes valid and admissible and each displacement
//! within its bound (a share of the deviation margin there).

use glam::DVec3;

use crate::math as m;
use crate::molds::{motion::orthonormalized, MoldType, Motion, Samples};
use crate::problem::Problem;
use crate::solution::Paneling;

use super::ContinuousSettings;

/// No column: the quantity is fixed.
pub(super) const NONE: u32 = u32::MAX;

/// Columns of the unknowns, ordered panels (6 each), molds (their parameters), nodes (1 each).
pub(super) struct Unknowns {
    /// Per panel: its first of 6 columns (rotation, then translation, about its centroid).
    pub panel: Vec<u32>,
    /// Per mold: its first parameter column.
    pub mold: Vec<u32>,
    /// Per edge, per sample: the node column of its displacement.
    pub node: Vec<Vec<u32>>,
    /// Per node: the bound on |displacement| (model units) and one (edge, sample) it is read at.
    pub node_bound: Vec<f64>,
    pub node_at: Vec<(usize, usize)>,
    /// First node column (all columns from here on are nodes).
    pub first_node: usize,
    /// Diagonal blocks (first column, size) of the preconditioner, in column order.
    pub blocks: Vec<(usize, usize)>,
    pub n: usize,
    pub centroids: Vec<DVec3>,
}

impl Unknowns {
    /// The unknowns for the panels marked `free` (analytic panels only; custom ones stay).
    pub fn new(problem: &Problem, p: &Paneling, free: &[bool], s: &ContinuousSettings) -> Unknowns {
        let np = p.panels.len();
        let free: Vec<bool> = (0..np).map(|i| free[i] && p.panel_kind(i) != MoldType::Custom).collect();
        let mut blocks = Vec::new();
        let mut n = 0usize;
        let mut panel = vec![NONE; np];
        for i in 0..np {
            if free[i] {
                panel[i] = n as u32;
                blocks.push((n, 6));
                n += 6;
            }
        }
        let mut mold = vec![NONE; p.molds.len()];
        if s.shapes {
            let mut all_free = vec![true; p.molds.len()];
            let mut used = vec![false; p.molds.len()];
            for (i, pa) in p.panels.iter().enumerate() {
                all_free[pa.mold] &= free[i];
                used[pa.mold] = true;
            }
            for (mi, md) in p.molds.iter().enumerate() {
                let k = md.shape.params.len();
                if used[mi] && all_free[mi] && k > 0 && md.kind() != MoldType::Plane && md.shape.is_valid() {
                    mold[mi] = n as u32;
                    blocks.push((n, k));
                    n += k;
                }
            }
        }
        let first_node = n;
        let mut node: Vec<Vec<u32>> = problem.edges.iter().map(|e| vec![NONE; e.curve_points.len()]).collect();
        let mut node_bound = Vec::new();
        let mut node_at = Vec::new();
        if s.offsets && p.curve_points.is_none() && p.offsets.len() == problem.edges.len() {
            let layout = &problem.layout;
            let moving = |e: usize| layout.edges[e].faces.iter().any(|&f| free[f as usize]);
            let mut vnode = vec![NONE; layout.vertices.len()];
            let mut add = |n: &mut usize, at: (usize, usize)| {
                node_bound.push(f64::INFINITY);
                node_at.push(at);
                *n += 1;
                (*n - 1) as u32
            };
            for e in 0..layout.edges.len() {
                if !moving(e) {
                    continue;
                }
                let last = problem.edges[e].curve_points.len() - 1;
                for (end, k) in [(0, 0), (1, last)] {
                    let v = layout.edges[e].vertices[end] as usize;
                    if vnode[v] == NONE {
                        vnode[v] = add(&mut n, (e, k));
                        blocks.push((n - 1, 1));
                    }
                }
                // An edge's inner nodes, coupled by fairness, in blocks of up to 6.
                let first = n;
                for k in 1..last {
                    node[e][k] = add(&mut n, (e, k));
                }
                for b in (first..n).step_by(6) {
                    blocks.push((b, (n - b).min(6)));
                }
            }
            // Every edge ending at a moving vertex uses its node there, moving or not.
            for (e, edge) in layout.edges.iter().enumerate() {
                let last = problem.edges[e].curve_points.len() - 1;
                node[e][0] = vnode[edge.vertices[0] as usize];
                node[e][last] = vnode[edge.vertices[1] as usize];
            }
            for (e, row) in node.iter().enumerate() {
                for (k, &c) in row.iter().enumerate() {
                    if c != NONE {
                        let b = &mut node_bound[c as usize - first_node];
                        *b = b.min(s.offset_share * problem.deviation_limit(e, k));
                    }
                }
            }
        }
        let centroids = p.panels.iter().map(|pa| problem.segments[pa.segment].fan.centre).collect();
        Unknowns { panel, mold, node, node_bound, node_at, first_node, blocks, n, centroids }
    }

    /// The current displacement of node column `c`.
    pub fn node_value(&self, p: &Paneling, c: usize) -> f64 {
        let (e, k) = self.node_at[c - self.first_node];
        p.offsets[e][k]
    }

    /// `p` moved by `scale · x`, or None when a shape leaves its valid range or a panel its
    /// admissible placement. Displacements are clamped into their bounds.
    pub fn apply(&self, problem: &Problem, p: &Paneling, x: &[f64], scale: f64) -> Option<Paneling> {
        let mut q = p.clone();
        for (mi, &c) in self.mold.iter().enumerate() {
            if c == NONE {
                continue;
            }
            let c = c as usize;
            let shape = &mut q.molds[mi].shape;
            for (t, v) in shape.params.iter_mut().enumerate() {
                *v += scale * x[c + t];
            }
            if !shape.is_valid() {
                return None;
            }
        }
        for (i, panel) in q.panels.iter_mut().enumerate() {
            if self.panel[i] == NONE {
                continue;
            }
            let c = self.panel[i] as usize;
            let w = DVec3::new(x[c], x[c + 1], x[c + 2]) * scale;
            let t = DVec3::new(x[c + 3], x[c + 4], x[c + 5]) * scale;
            let r = exp_so3(w);
            let o = self.centroids[i];
            let mo = panel.motion;
            panel.motion = Motion { rotation: orthonormalized(r * mo.rotation), translation: r * (mo.translation - o) + o + t };
            if !(panel.motion.translation.is_finite() && panel.motion.rotation.is_finite()) {
                return None;
            }
        }
        for (mi, &c) in self.mold.iter().enumerate() {
            if c == NONE {
                continue;
            }
            let shape = &q.molds[mi].shape;
            for panel in q.panels.iter().filter(|pa| pa.mold == mi) {
                let seg = &problem.segments[panel.segment];
                if !shape.admissible(&panel.motion, &Samples::new(&seg.points, &seg.normals)) {
                    return None;
                }
            }
        }
        if self.n > self.first_node {
            let vals: Vec<f64> = (self.first_node..self.n)
                .map(|c| {
                    let b = self.node_bound[c - self.first_node];
                    (self.node_value(p, c) + scale * x[c]).clamp(-b, b)
                })
                .collect();
            if vals.iter().any(|v| !v.is_finite()) {
                return None;
            }
            for (e, row) in self.node.iter().enumerate() {
                for (k, &c) in row.iter().enumerate() {
                    if c != NONE {
                        q.offsets[e][k] = vals[c as usize - self.first_node];
                    }
                }
            }
        }
        Some(q)
    }
}

fn exp_so3(w: DVec3) -> glam::DMat3 {
    let th = w.length();
    if th < 1e-12 {
        return glam::DMat3::IDENTITY;
    }
    m::mat3_from_axis_angle(w / th, th)
}
