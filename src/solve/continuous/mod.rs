//! The continuous step: with the mold depot's assignment fixed, a sparse nonlinear least
//! squares over every analytic panel's rigid motion (a twist about its centroid), the shape
//! parameters of the shared molds (one radius for all panels of a cylinder mold, ...), and the
//! curve network's displacement along F's normal (one unknown per layout vertex, shared by
//! the edges ending there, and per inner seam sample; bounded by a share of the deviation
//! margin). Terms: divergence at seam samples (the whole gap p_j − p_i, whose tangential part
//! the displacement can close where the panels kink), kink (their normals agree), closeness of
//! the panels and of the curve network to F (light), and fairness of the displacement (second
//! differences along each edge). Every residual is divided by its own limit, so with importance
//! the tangent-continuity weight of a sample scales as 1/kink_limit(p)², i.e. with its
//! importance; no further importance factor (one made "importance 0 everywhere with kink_max
//! 6°" cost more than a global 6° run, as the same limits must give the same result).
//!
//! Gauss–Newton with Levenberg damping; the normal equations are block-sparse (6 columns per
//! panel, a mold's parameters, 1 per curve-network node; coupled across seams) and solved
//! matrix-free by block-Jacobi preconditioned conjugate gradients ([`pcg`]). Steps that leave
//! a shape's valid range or a panel's admissible placement are halved, then rejected.
//! Reweighting the samples that exceed their thresholds drives the energy toward the max-norm
//! the thresholds are stated in. [`polish`] runs the step on the panels near their limits of a
//! valid paneling and keeps the result only where it stays valid and lowers the worst ratio.

mod pcg;
mod rows;
mod unknowns;

use crate::molds::MoldType;
use crate::problem::Problem;
use crate::quality::metrics::{angle_deg, evaluate, Evaluation};
use crate::solution::Paneling;

use super::Progress;
use unknowns::Unknowns;

/// Settings of the continuous step.
#[derive(Debug, Clone, Copy)]
pub struct ContinuousSettings {
    /// Gauss–Newton iterations per reweighting round.
    pub iterations: usize,
    /// Reweighting rounds toward the max-norm.
    pub rounds: usize,
    /// Weight of closeness to F (panels and curve network) relative to the seam terms.
    pub closeness: f64,
    /// Weight of the curve network's fairness (second differences, per divergence limit).
    pub fairness: f64,
    /// Shared mold parameters are unknowns.
    pub shapes: bool,
    /// The curve network's displacement is an unknown.
    pub offsets: bool,
    /// Bound on |displacement| as a share of the deviation margin there.
    pub offset_share: f64,
    /// Divergence rows along the tangents too (the whole gap vector), not only the normal.
    pub tangential: bool,
    /// The kink rows' Jacobian includes the turn of the normal as the seam point's foot slides
    /// over a moving panel (the exact first-order term; needed for a shared radius to move, see
    /// tests/continuous.rs). Off, the panel's rotation alone turns its normal: a cruder
    /// Gauss–Newton model that converges better on some inputs (the seed's Fig. 7 toy at 0.8°,
    /// relaxed round: 40 violations → 78 with it, → 0 without), so the schedule runs both.
    pub sliding: bool,
}

impl ContinuousSettings {
    /// The defaults, usable in constants.
    pub const DEFAULT: ContinuousSettings =
        ContinuousSettings { iterations: 5, rounds: 2, closeness: 0.05, fairness: 1.0, shapes: true, offsets: true, offset_share: 0.9, tangential: true, sliding: true };
}

impl Default for ContinuousSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Optimises every analytic panel of `p` (and its molds and curve network) in place. Returns
/// the final energy.
pub fn optimise(problem: &Problem, p: &mut Paneling, settings: &ContinuousSettings, progress: &mut dyn Progress) -> f64 {
    let free = vec![true; p.panels.len()];
    optimise_free(problem, p, settings, &free, progress)
}

/// [`optimise`] over the panels marked `free` only (the others and every mold that serves one
/// stay as they are; the curve network moves along the edges of free panels).
pub fn optimise_free(problem: &Problem, p: &mut Paneling, settings: &ContinuousSettings, free: &[bool], progress: &mut dyn Progress) -> f64 {
    if free.len() != p.panels.len() || !(0..p.panels.len()).any(|i| free[i] && p.panel_kind(i) != MoldType::Custom) {
        return 0.0;
    }
    let u = Unknowns::new(problem, p, free, settings);
    let mut samples = rows::samples(problem, p, &u);
    let mut energy = f64::INFINITY;
    // Levenberg damping, relative to the diagonal, carried across iterations: it falls after an
    // accepted step (a fixed 1e-3 crawled along the valley of a shared radius and the panels
    // that follow it, 8.3 → 8.24 m in 10 iterations where 1e-6 reaches 8.00).
    let mut lambda: f64 = 1e-4;
    let total = (settings.rounds * settings.iterations).max(1) as f64;
    for round in 0..settings.rounds {
        for it in 0..settings.iterations {
            if progress.cancelled() {
                return energy;
            }
            progress.report("continuous", 0.75 + 0.15 * (round * settings.iterations + it) as f64 / total);
            let built = rows::build(problem, p, &u, &samples, settings, true);
            let e0 = built.energy();
            energy = e0;
            if !e0.is_finite() {
                return energy;
            }
            let mut accepted = false;
            for _ in 0..6 {
                if progress.cancelled() {
                    return energy;
                }
                let x = pcg::solve(&built, &u, lambda);
                // Halve a step that leaves a shape's range or a panel's admissible placement.
                let trial = [1.0, 0.5, 0.25].into_iter().find_map(|s| u.apply(problem, p, &x, s));
                if let Some(trial) = trial {
                    let e1 = rows::build(problem, &trial, &u, &samples, settings, false).energy();
                    if e1 < e0 {
                        *p = trial;
                        energy = e1;
                        accepted = true;
                        lambda = (lambda * 0.1).max(1e-6);
                        break;
                    }
                }
                lambda *= 10.0;
            }
            if !accepted || (e0 - energy) < 1e-6 * e0 {
                break;
            }
        }
        if !reweight(problem, p, &mut samples) {
            break;
        }
    }
    energy
}

/// Raises the weights of the samples over 0.9 of their thresholds (toward the max-norm).
/// Returns whether any was.
fn reweight(problem: &Problem, p: &Paneling, samples: &mut [rows::Sample]) -> bool {
    let mut any = false;
    for s in samples.iter_mut() {
        let c = p.curve_point(problem, s.e, s.k);
        let (pi, ni) = p.project(problem, s.i, c);
        let (pj, nj) = p.project(problem, s.j, c);
        let div = (pi - pj).length() / (problem.divergence_limit(s.e, s.k) * 0.9);
        let kink = angle_deg(ni, nj) / (0.9 * problem.kink_limit(s.e, s.k));
        if div > 1.0 {
            s.w_div *= 1.0 + 4.0 * (div - 1.0).min(4.0);
            any = true;
        }
        if !s.sharp && kink > 1.0 {
            s.w_kink *= 1.0 + 4.0 * (kink - 1.0).min(4.0);
            any = true;
        }
    }
    any
}

/// The worst ratio of divergence or kink (unmarked seams) to its limit over all seam samples.
pub fn worst_ratio(ev: &Evaluation) -> f64 {
    let mut worst: f64 = 0.0;
    for s in &ev.seams {
        for k in 0..s.divergence_mm.len() {
            worst = worst.max(s.divergence_mm[k] / s.divergence_limit_mm[k]);
            if s.sharp.is_none() {
                worst = worst.max(s.kink_deg[k] / s.kink_limit_deg[k]);
            }
        }
    }
    worst
}

/// The continuous step as a polish of a valid paneling: the analytic panels at a seam sample
/// over `near` of its divergence or kink limit are freed (with the molds all of whose panels
/// are, and the curve network around them). The result is returned only when it is valid, costs
/// no more, and lowers the worst ratio of divergence or kink to its limit, with its evaluation;
/// None otherwise (or when no panel is that near).
pub fn polish(problem: &Problem, p: &Paneling, ev: &Evaluation, near: f64, settings: &ContinuousSettings, progress: &mut dyn Progress) -> Option<(Paneling, Evaluation)> {
    if !ev.valid() {
        return None;
    }
    let mut free = vec![false; p.panels.len()];
    for s in &ev.seams {
        for k in 0..s.divergence_mm.len() {
            let kink = s.sharp.is_none() && s.kink_deg[k] > near * s.kink_limit_deg[k];
            if kink || s.divergence_mm[k] > near * s.divergence_limit_mm[k] {
                free[s.panels[0]] = true;
                free[s.panels[1]] = true;
            }
        }
    }
    if !(0..p.panels.len()).any(|i| free[i] && p.panel_kind(i) != MoldType::Custom) {
        return None;
    }
    let mut q = p.clone();
    optimise_free(problem, &mut q, settings, &free, progress);
    let ev2 = evaluate(problem, &q);
    (ev2.valid() && q.cost(problem) <= p.cost(problem) + 1e-9 && worst_ratio(&ev2) < worst_ratio(ev) - 1e-9).then_some((q, ev2))
}

#[cfg(test)]
mod tests;
