//! The solver of the PQ model ([`super::pq`]): Levenberg–Marquardt steps on the sparse normal
//! equations ([`super::sparse`]), inside a continuation on the constraint weights and an
//! augmented-Lagrangian loop that drives the constraints to their tolerances with finite weights.
//!
//! - Every trial step is evaluated exactly (closest points on F recomputed) and accepted only
//!   when it lowers the energy and leaves every quad convex (no folds); a trust region caps each
//!   step at `max_step` × L, so the mesh never follows a linearisation far away.
//! - Continuation: the constraint weights start at 10^(1 − `stages`) of their value and grow ×10
//!   per stage, so the mesh deforms gradually.
//! - Augmented Lagrangian: at full weight, each round shifts the constraint targets by the
//!   remaining violation (method of multipliers) until planarity, the conical condition and the
//!   deviation margin are met to `planarity_tol`, `conical_tol` and the margin.

use glam::DVec3;

use super::pq::{Constraints, Model};
use super::sparse::Envelope;
use super::{PqOptions, PqResult};
use crate::io::error::Error;
use crate::problem::Problem;

/// One Levenberg–Marquardt solve at weight multiplier `stage` with shifts `shift`, from `x`,
/// until the relative energy decrease falls under `rel_tol` or `budget` steps are spent.
fn lm(model: &Model, env: &mut Envelope, x: &mut Vec<DVec3>, stage: f64, shift: &Constraints, rel_tol: f64, budget: &mut usize) {
    let opts = model.opts;
    let nv = x.len();
    let (mut rows, _) = model.residuals(x, stage, shift);
    let mut energy = rows.energy();
    let mut lambda = 1e-3;
    let step_tol = opts.step_tolerance * model.scale;
    while *budget > 0 {
        *budget -= 1;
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
        let neg: Vec<DVec3> = b.iter().map(|&g| -g).collect();
        let mut done = true;
        while lambda < 1e10 {
            let mut m = env.clone();
            // Marquardt damping (scaled by the diagonal) plus a tiny ridge.
            let damp: Vec<[f64; 3]> = diag.iter().map(|d| d.map(|x| lambda * x + 1e-12 * (1.0 + x))).collect();
            m.add_diagonal(&damp);
            if !m.factor() {
                lambda *= 10.0;
                continue;
            }
            let delta = m.solve(&neg);
            if delta.iter().any(|d| !d.is_finite()) {
                lambda *= 10.0;
                continue;
            }
            // Trust region: no vertex moves more than `max_step` × L in one step.
            let step = delta.iter().map(|d| d.length()).fold(0.0, f64::max);
            let cap = opts.max_step * model.scale;
            let shrink = if step > cap { cap / step } else { 1.0 };
            let xn: Vec<DVec3> = x.iter().zip(&delta).map(|(a, d)| *a + *d * shrink).collect();
            let (rn, _) = model.residuals(&xn, stage, shift);
            let en = if model.folded(&xn) { f64::INFINITY } else { rn.energy() };
            if en.is_finite() && en <= energy {
                let gain = energy - en;
                *x = xn;
                rows = rn;
                done = step * shrink < step_tol || gain <= rel_tol * energy;
                energy = en;
                lambda = (lambda / 3.0).max(1e-9);
                break;
            }
            if step * shrink < step_tol {
                break;
            }
            lambda *= 6.0;
        }
        if done {
            break;
        }
    }
}

/// Largest violation of each constraint kind: (planarity, conical, deviation excess over L).
fn violations(c: &Constraints, conical: bool) -> (f64, f64, f64) {
    let amax = |v: &[f64]| v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    (amax(&c.plan), if conical { amax(&c.con) } else { 0.0 }, c.dev.iter().copied().fold(0.0, f64::max))
}

/// Optimises a quad layout to planar quads (conical too with `opts.conical`), staying close to
/// F and fair. Fails with [`Error::Usage`] when a face is not a quad.
pub fn optimize_pq(problem: &Problem, opts: &PqOptions) -> Result<PqResult, Error> {
    let model = Model::new(problem, opts)?;
    let mut env = Envelope::new(&model.adjacency());
    let nv = model.x0.len();
    let mut x = model.x0.clone();
    let mut budget = opts.max_iterations;
    let mut shift = model.no_shifts();
    let trace = opts.trace;
    let report = |what: &str, x: &[DVec3], budget: usize| {
        if trace {
            let (a, b, c) = model.measures(x);
            let mv = (0..nv).map(|v| (x[v] - model.x0[v]).length()).fold(0.0, f64::max);
            let e = model.residuals(x, 1.0, &model.no_shifts()).0.energies();
            eprintln!("pq {what}: {} steps, planarity {a:.2e} (rel {b:.1e}), conical {c:.1e}, move {mv:.3}, energies {e:.2?}", opts.max_iterations - budget);
        }
    };
    if trace {
        let (n, stored) = env.size();
        eprintln!("pq: {n} unknowns, envelope {stored} entries (mean row {:.0})", stored as f64 / n.max(1) as f64);
    }
    let stages = opts.stages.max(1);
    for s in 0..stages {
        let stage = 10f64.powi(s as i32 + 1 - stages as i32);
        lm(&model, &mut env, &mut x, stage, &shift, 1e-4, &mut budget);
        report(&format!("stage {stage:.0e}"), &x, budget);
    }
    // The deviation constraint holds at the target with a tenth of the remaining margin to spare.
    let dev_tol = 0.1 * (1.0 - opts.deviation_target).max(0.0) * problem.deviation_tol() / model.scale;
    for round in 0..opts.al_rounds {
        let (_, c) = model.residuals(&x, 1.0, &shift);
        let (p, k, d) = violations(&c, opts.conical);
        if p <= opts.planarity_tol && k <= opts.conical_tol && d <= dev_tol {
            break;
        }
        shift.update(&c, model.dev_softness());
        lm(&model, &mut env, &mut x, 1.0, &shift, 1e-9, &mut budget);
        report(&format!("round {round}"), &x, budget);
        if budget == 0 {
            break;
        }
    }
    let (rows, _) = model.residuals(&x, 1.0, &shift);
    let (planarity_max, planarity_rel_max, conical_max) = model.measures(&x);
    let max_move = (0..nv).filter(|&v| model.used[v]).map(|v| (x[v] - model.x0[v]).length()).fold(0.0, f64::max);
    let vertex_deviation_max = (0..nv).filter(|&v| model.used[v]).map(|v| problem.surface.distance(x[v])).fold(0.0, f64::max);
    Ok(PqResult {
        vertices: x,
        planarity_max,
        planarity_rel_max,
        conical_max,
        iterations: opts.max_iterations - budget,
        max_move,
        vertex_deviation_max,
        energy: rows.energy(),
        strips: Vec::new(),
        project: None,
    })
}
