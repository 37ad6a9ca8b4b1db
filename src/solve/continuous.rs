//! The continuous step: with the mold depot and assignment fixed, move every analytic panel
//! (a rigid twist about its centroid) to minimise a sparse nonlinear least-squares energy:
//! divergence at seam samples (panels meet each other), kink (their normals agree), and
//! closeness to the reference surface (light). Every residual is divided by its own limit, so
//! with importance the tangent-continuity weight of a sample scales as 1/kink_limit(p)², i.e.
//! with its importance; no further importance factor (one made "importance 0 everywhere with
//! kink_max 6°" cost more than a global 6° run, as the same limits must give the same result). Gauss–Newton
//! with Levenberg damping; the normal equations are block-sparse (6×6 blocks, one per panel,
//! coupled across seams) and solved matrix-free by block-Jacobi preconditioned conjugate
//! gradients. Reweighting the samples that exceed their thresholds drives the energy toward
//! the max-norm the thresholds are stated in.

use glam::{DMat3, DVec3};
use crate::math as m;

use crate::molds::{project_world, MoldType, Motion};
use crate::problem::Problem;
use crate::solution::Paneling;

use super::Progress;

/// Settings of the continuous step.
#[derive(Debug, Clone, Copy)]
pub struct ContinuousSettings {
    /// Gauss–Newton iterations per reweighting round.
    pub iterations: usize,
    /// Reweighting rounds toward the max-norm.
    pub rounds: usize,
    /// Weight of closeness to F relative to the seam terms.
    pub closeness: f64,
}

impl Default for ContinuousSettings {
    fn default() -> Self {
        ContinuousSettings { iterations: 5, rounds: 2, closeness: 0.05 }
    }
}

/// One residual row touching at most two panels (6 columns each).
#[derive(Clone, Copy)]
struct Row {
    a: u32,
    ja: [f64; 6],
    b: u32, // u32::MAX: none
    jb: [f64; 6],
    r: f64,
    w: f64,
}

const NONE: u32 = u32::MAX;

/// Per seam sample: which edge, which sample, its reweighting factor.
struct Sample {
    e: usize,
    k: usize,
    i: usize,
    j: usize,
    sharp: bool,
    w_div: f64,
    w_kink: f64,
}

fn tangents(n: DVec3) -> (DVec3, DVec3) {
    let t1 = if n.x.abs() < 0.9 { DVec3::X.cross(n) } else { DVec3::Y.cross(n) }.normalize();
    (t1, n.cross(t1))
}

fn row6(a: DVec3, b: DVec3) -> [f64; 6] {
    [a.x, a.y, a.z, b.x, b.y, b.z]
}

fn exp_so3(w: DVec3) -> DMat3 {
    let th = w.length();
    if th < 1e-12 {
        return DMat3::IDENTITY;
    }
    m::mat3_from_axis_angle(w / th, th)
}

/// Optimises the motions of `p`'s analytic panels in place. Returns the final energy.
pub fn optimise(problem: &Problem, p: &mut Paneling, settings: &ContinuousSettings, progress: &mut dyn Progress) -> f64 {
    let np = p.panels.len();
    let active: Vec<bool> = (0..np).map(|i| p.panel_kind(i) != MoldType::Custom).collect();
    if !active.iter().any(|&a| a) {
        return 0.0;
    }
    let centroids: Vec<DVec3> = (0..np).map(|i| problem.segments[p.panels[i].segment].fan.centre).collect();
    let mut samples = Vec::new();
    for (e, edge) in problem.layout.seams() {
        let (i, j) = (edge.faces[0] as usize, edge.faces[1] as usize);
        if !active[i] && !active[j] {
            continue;
        }
        for k in 0..problem.edges[e].curve_points.len() {
            samples.push(Sample { e, k, i, j, sharp: edge.sharp.is_some(), w_div: 1.0, w_kink: 1.0 });
        }
    }
    let mut energy = f64::INFINITY;
    for round in 0..settings.rounds {
        for it in 0..settings.iterations {
            if progress.cancelled() {
                return energy;
            }
            progress.report("continuous", 0.75 + 0.15 * (round * settings.iterations + it) as f64 / (settings.rounds * settings.iterations) as f64);
            let rows = build_rows(problem, p, &samples, &active, &centroids, settings.closeness);
            let e0 = rows.iter().map(|r| r.w * r.r * r.r).sum::<f64>();
            energy = e0;
            let mut lambda = 1e-3;
            let mut accepted = false;
            for _ in 0..6 {
                let x = solve_normal(&rows, np, &active, lambda);
                let trial = apply(p, &x, &active, &centroids);
                let e1: f64 = build_rows(problem, &trial, &samples, &active, &centroids, settings.closeness)
                    .iter()
                    .map(|r| r.w * r.r * r.r)
                    .sum();
                if e1 < e0 {
                    *p = trial;
                    energy = e1;
                    accepted = true;
                    break;
                }
                lambda *= 10.0;
            }
            if !accepted || (e0 - energy) < 1e-6 * e0 {
                break;
            }
        }
        // Reweight samples over their thresholds (toward the max-norm).
        let mut any = false;
        for s in samples.iter_mut() {
            let c = p.curve_point(problem, s.e, s.k);
            let (pi, ni) = p.project(problem, s.i, c);
            let (pj, nj) = p.project(problem, s.j, c);
            let div = (pi - pj).length() / (problem.divergence_limit(s.e, s.k) * 0.9);
            let kink = m::atan2(ni.cross(nj).length(), ni.dot(nj)).to_degrees() / (0.9 * problem.kink_limit(s.e, s.k));
            if div > 1.0 {
                s.w_div *= 1.0 + 4.0 * (div - 1.0).min(4.0);
                any = true;
            }
            if !s.sharp && kink > 1.0 {
                s.w_kink *= 1.0 + 4.0 * (kink - 1.0).min(4.0);
                any = true;
            }
        }
        if !any {
            break;
        }
    }
    energy
}

/// Residual rows, each scaled by its own limit (divergence and kink per seam sample, the
/// deviation margin per segment).
fn build_rows(problem: &Problem, p: &Paneling, samples: &[Sample], active: &[bool], centroids: &[DVec3], closeness: f64) -> Vec<Row> {
    let mut rows = Vec::with_capacity(samples.len() * 3 + p.panels.len() * 64);
    let jac = |i: usize, x: DVec3, n: DVec3, s: f64| -> [f64; 6] {
        if !active[i] {
            return [0.0; 6];
        }
        row6((x - centroids[i]).cross(n) * s, n * s)
    };
    let id = |i: usize| if active[i] { i as u32 } else { NONE };
    for s in samples {
        let c = p.curve_point(problem, s.e, s.k);
        let (pi, ni) = p.project(problem, s.i, c);
        let (pj, nj) = p.project(problem, s.j, c);
        let nbar = (ni + nj).normalize_or_zero();
        if nbar == DVec3::ZERO {
            continue;
        }
        // Divergence: the gap between the panels along the common normal.
        let delta = problem.divergence_limit(s.e, s.k);
        rows.push(Row {
            a: id(s.i),
            ja: jac(s.i, pi, nbar, -1.0 / delta),
            b: id(s.j),
            jb: jac(s.j, pj, nbar, 1.0 / delta),
            r: (pj - pi).dot(nbar) / delta,
            w: s.w_div,
        });
        if s.sharp {
            continue;
        }
        let kappa = problem.kink_limit(s.e, s.k).to_radians();
        let (t1, t2) = tangents(nbar);
        for t in [t1, t2] {
            let ja = if active[s.i] { row6(ni.cross(t) / kappa, DVec3::ZERO) } else { [0.0; 6] };
            let jb = if active[s.j] { row6(-nj.cross(t) / kappa, DVec3::ZERO) } else { [0.0; 6] };
            rows.push(Row { a: id(s.i), ja, b: id(s.j), jb, r: t.dot(ni - nj) / kappa, w: s.w_kink });
        }
    }
    // Closeness: the panel stays near F (light), on interior samples.
    for (i, panel) in p.panels.iter().enumerate() {
        if !active[i] {
            continue;
        }
        let seg = &problem.segments[panel.segment];
        let shape = &p.molds[panel.mold].shape;
        let dev = problem.segment_deviation_limit(panel.segment);
        for &q in seg.points[..seg.interior].iter().step_by(3) {
            let (pp, n) = project_world(shape, &panel.motion, q);
            rows.push(Row { a: i as u32, ja: jac(i, pp, n, -1.0 / dev), b: NONE, jb: [0.0; 6], r: (q - pp).dot(n) / dev, w: closeness });
        }
    }
    rows
}

/// Solves (JᵀWJ + λ diag) x = −JᵀW r by block-Jacobi preconditioned CG, matrix-free.
fn solve_normal(rows: &[Row], np: usize, active: &[bool], lambda: f64) -> Vec<[f64; 6]> {
    let mut g = vec![[0.0; 6]; np];
    let mut diag = vec![[0.0; 36]; np];
    for r in rows {
        for (idx, j) in [(r.a, &r.ja), (r.b, &r.jb)] {
            if idx == NONE {
                continue;
            }
            let d = &mut diag[idx as usize];
            for u in 0..6 {
                g[idx as usize][u] -= r.w * j[u] * r.r;
                for v in 0..6 {
                    d[u * 6 + v] += r.w * j[u] * j[v];
                }
            }
        }
    }
    for (i, d) in diag.iter_mut().enumerate() {
        let scale = (0..6).map(|u| d[u * 6 + u]).fold(0.0, f64::max).max(1e-12);
        for u in 0..6 {
            d[u * 6 + u] += lambda * d[u * 6 + u] + 1e-9 * scale + if active[i] { 0.0 } else { 1.0 };
        }
    }
    let precond: Vec<[f64; 36]> = diag.iter().map(cholesky).collect();
    let matvec = |x: &[[f64; 6]], out: &mut [[f64; 6]]| {
        for o in out.iter_mut() {
            *o = [0.0; 6];
        }
        for r in rows {
            let mut s = 0.0;
            if r.a != NONE {
                s += (0..6).map(|u| r.ja[u] * x[r.a as usize][u]).sum::<f64>();
            }
            if r.b != NONE {
                s += (0..6).map(|u| r.jb[u] * x[r.b as usize][u]).sum::<f64>();
            }
            s *= r.w;
            if r.a != NONE {
                for u in 0..6 {
                    out[r.a as usize][u] += r.ja[u] * s;
                }
            }
            if r.b != NONE {
                for u in 0..6 {
                    out[r.b as usize][u] += r.jb[u] * s;
                }
            }
        }
    };
    // `diag` holds the blocks of JᵀWJ plus damping; the damping alone, added to the row products:
    let damp: Vec<[f64; 6]> = {
        let mut plain = vec![[0.0; 6]; np];
        for r in rows {
            for (idx, j) in [(r.a, &r.ja), (r.b, &r.jb)] {
                if idx != NONE {
                    for u in 0..6 {
                        plain[idx as usize][u] += r.w * j[u] * j[u];
                    }
                }
            }
        }
        (0..np).map(|i| std::array::from_fn(|u| diag[i][u * 6 + u] - plain[i][u])).collect()
    };
    let apply_a = |x: &[[f64; 6]], out: &mut [[f64; 6]]| {
        matvec(x, out);
        for i in 0..np {
            for u in 0..6 {
                out[i][u] += damp[i][u] * x[i][u];
            }
        }
    };
    let dot = |a: &[[f64; 6]], b: &[[f64; 6]]| a.iter().zip(b).map(|(x, y)| (0..6).map(|u| x[u] * y[u]).sum::<f64>()).sum::<f64>();
    let mut x = vec![[0.0; 6]; np];
    let mut r = g.clone();
    let mut z: Vec<[f64; 6]> = r.iter().zip(&precond).map(|(ri, l)| chol_solve(l, ri)).collect();
    let mut dir = z.clone();
    let mut rz = dot(&r, &z);
    let r0 = rz.abs().sqrt();
    let mut ad = vec![[0.0; 6]; np];
    for _ in 0..200 {
        if rz.abs().sqrt() <= 1e-6 * r0 || r0 == 0.0 {
            break;
        }
        apply_a(&dir, &mut ad);
        let den = dot(&dir, &ad);
        if den <= 0.0 || !den.is_finite() {
            break;
        }
        let alpha = rz / den;
        for i in 0..np {
            for u in 0..6 {
                x[i][u] += alpha * dir[i][u];
                r[i][u] -= alpha * ad[i][u];
            }
        }
        for i in 0..np {
            z[i] = chol_solve(&precond[i], &r[i]);
        }
        let rz1 = dot(&r, &z);
        let beta = rz1 / rz;
        rz = rz1;
        for i in 0..np {
            for u in 0..6 {
                dir[i][u] = z[i][u] + beta * dir[i][u];
            }
        }
    }
    x
}

/// Cholesky factor (lower, row-major) of a symmetric positive definite 6×6 matrix.
fn cholesky(a: &[f64; 36]) -> [f64; 36] {
    let mut l = [0.0; 36];
    for i in 0..6 {
        for j in 0..=i {
            let mut s = a[i * 6 + j];
            for k in 0..j {
                s -= l[i * 6 + k] * l[j * 6 + k];
            }
            if i == j {
                l[i * 6 + i] = s.max(1e-300).sqrt();
            } else {
                l[i * 6 + j] = s / l[j * 6 + j];
            }
        }
    }
    l
}

fn chol_solve(l: &[f64; 36], b: &[f64; 6]) -> [f64; 6] {
    let mut y = [0.0; 6];
    for i in 0..6 {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * 6 + k] * y[k];
        }
        y[i] = s / l[i * 6 + i];
    }
    let mut x = [0.0; 6];
    for i in (0..6).rev() {
        let mut s = y[i];
        for k in i + 1..6 {
            s -= l[k * 6 + i] * x[k];
        }
        x[i] = s / l[i * 6 + i];
    }
    x
}

/// Applies twists (about each panel's centroid) to a copy of the paneling.
fn apply(p: &Paneling, x: &[[f64; 6]], active: &[bool], centroids: &[DVec3]) -> Paneling {
    let mut q = p.clone();
    for (i, panel) in q.panels.iter_mut().enumerate() {
        if !active[i] {
            continue;
        }
        let w = DVec3::new(x[i][0], x[i][1], x[i][2]);
        let t = DVec3::new(x[i][3], x[i][4], x[i][5]);
        let r = exp_so3(w);
        let c = centroids[i];
        let m = panel.motion;
        let rot = crate::molds::motion::orthonormalized(r * m.rotation);
        panel.motion = Motion { rotation: rot, translation: r * (m.translation - c) + c + t };
    }
    q
}
