//! Local fitting: shape parameters and motion together, by Levenberg–Marquardt with analytic
//! Jacobians, from several initial guesses built on the segment's principal frame.
//!
//! Residual per sample: `r = n·(q_m − p)` with `q_m = motion.to_mold(q)` and
//! `(p, n) = shape.project(q_m)`. Jacobian: for the motion increment (rotation ω about the pivot
//! `pc` = the mold image of the samples' centroid, then translation δ, both in mold axes) the
//! point-to-plane row `[−((q_m − pc) × n)ᵀ, −nᵀ]`; for the shape parameters `dist_param_grad`.
//! Rotating about the centroid rather than the mold origin keeps the normal equations well
//! conditioned when the panel sits far from the origin (a cone far from its apex, a torus), and
//! applying steps through the SE(3) exponential keeps slides along a curved mold on the mold
//! (without it, an off-apex paraboloid crawls at a few per cent per iteration).

use glam::{DMat3, DVec3};

use super::frame::{analyze, LocalFrame};
use super::lm::{minimize, Config, Normal};
use super::{Fit, Kind, MoldType, Motion, Samples};

/// Shape + motion unknowns at most: 6 + 6 (cubic).
pub(crate) const NFIT: usize = 12;

/// One sample's residual, its normal and (for the Jacobian) `(q_m − pc) × n` and the foot `p`.
#[inline(always)]
pub(crate) fn residual<K: Kind>(k: &K, rt: &DMat3, t: DVec3, q: DVec3, pc: DVec3) -> (f64, DVec3, DVec3, DVec3) {
    let qm = *rt * (q - t);
    let (p, n) = k.project_near(qm);
    let r = n.dot(qm - p);
    (r, n, (qm - pc).cross(n), p)
}

/// Normal equations over shape + motion (6 motion columns, then `K::NP` shape columns): the
/// unbounded [`eval_fit_below`], the tests' reference.
#[cfg(test)]
pub(crate) fn eval_fit<K: Kind>(k: &K, m: &Motion, s: &Samples, pc: DVec3) -> Normal<NFIT> {
    eval_fit_below(k, m, s, pc, 0.0, f64::INFINITY).expect("no bound")
}

/// Normal equations over shape + motion (6 motion columns, then `K::NP` shape columns), or None
/// once `before` plus the cost summed so far reaches a finite `bound` ([`reached`]: a rejected
/// LM step). A finished sum does not depend on the bound: the same additions in the same order.
pub(crate) fn eval_fit_below<K: Kind>(k: &K, m: &Motion, s: &Samples, pc: DVec3, before: f64, bound: f64) -> Option<Normal<NFIT>> {
    let rt = m.rotation.transpose();
    let mut ne = Normal::<NFIT>::new();
    let n = 6 + K::NP;
    let mut row = [0.0; NFIT];
    for (i, &q) in s.points.iter().enumerate() {
        let (r, nn, c, p) = residual(k, &rt, m.translation, q, pc);
        row[0] = -c.x;
        row[1] = -c.y;
        row[2] = -c.z;
        row[3] = -nn.x;
        row[4] = -nn.y;
        row[5] = -nn.z;
        if K::NP > 0 {
            let g = k.solver_grad(p, nn);
            row[6..6 + K::NP].copy_from_slice(&g[..K::NP]);
        }
        ne.add(&row, n, r, s.weight(i));
        if reached(before + ne.cost, bound) {
            return None;
        }
    }
    Some(ne)
}

/// Whether a cost summed part way (`partial`) has reached a finite `bound`: then the whole sum
/// does too (every term still to come is ≥ 0, see [`monotone`]; rounding is monotone), and the
/// LM step it rates is rejected. An infinite bound is never reached, an infinite cost included.
#[inline(always)]
pub(crate) fn reached(partial: f64, bound: f64) -> bool {
    partial >= bound && bound < f64::INFINITY
}

/// `bound` where the samples' weights let an evaluation stop at it ([`monotone`]), else none.
#[inline]
pub(crate) fn bound_if(monotone: bool, bound: f64) -> f64 {
    if monotone { bound } else { f64::INFINITY }
}

/// Whether every weight of `s` is ≥ 0, so that a cost summed part way never exceeds the whole
/// sum and an evaluation may stop at a bound ([`super::lm::minimize`]).
pub(crate) fn monotone(s: &Samples) -> bool {
    s.weights.is_none_or(|w| w.iter().all(|w| *w >= 0.0))
}

/// Cost only (no Jacobian): `(Σ w r², Σ w, max |r|)` as a `Normal` with empty matrices.
pub(crate) fn eval_cost<K: Kind, const M: usize>(k: &K, m: &Motion, s: &Samples) -> Normal<M> {
    let rt = m.rotation.transpose();
    let mut ne = Normal::<M>::new();
    for (i, &q) in s.points.iter().enumerate() {
        let (r, ..) = residual(k, &rt, m.translation, q, DVec3::ZERO);
        ne.add_cost(r, s.weight(i));
    }
    ne
}

/// Applies a motion increment `dx[0..6]` (ω, δ about the mold image of the world point
/// `centre`) through the SE(3) exponential, so that a step which is, to first order, a rotation
/// about some axis (a slide of the panel along a curved mold) is applied as exactly that
/// rotation instead of leaving the mold along the tangent.
#[inline]
pub(crate) fn step_motion(m: &Motion, dx: &[f64], centre: DVec3) -> Motion {
    let pc = m.to_mold(centre);
    m.incremented(DVec3::new(dx[0], dx[1], dx[2]), DVec3::new(dx[3], dx[4], dx[5]), pc)
}

/// LM over shape and motion from `(k, m)`; `stall` as in [`Config::stall`].
pub(crate) fn lm_fit<K: Kind>(
    k: K,
    m: Motion,
    s: &Samples,
    centre: DVec3,
    l: f64,
    max_eval: usize,
    stall: f64,
) -> (K, Motion, Normal<NFIT>) {
    let cfg = Config { max_eval, tol_abs: 1e-13 * l, tol_rel: 1e-6, lambda0: 1e-4, give_up: None, stall };
    let stop = monotone(s);
    let ((k, m), ne) = minimize(
        (k, m),
        6 + K::NP,
        &cfg,
        |(k, m), bound| eval_fit_below(k, m, s, m.to_mold(centre), 0.0, bound_if(stop, bound)),
        |(k, m), dx| {
            let k2 = k.stepped(&dx[6..6 + K::NP]);
            let m2 = step_motion(m, dx, centre);
            (k2.valid() && k2.admissible(&m2, s)).then_some((k2, m2))
        },
        |(k, _), dx| k.blocked(&dx[6..6 + K::NP]).map(|j| 6 + j),
    );
    (k, m, ne)
}

/// Local fit of one type: shape parameters and motion by LM with analytic Jacobians, started
/// from the type's initial guesses on the segment's principal frame (the alternatives each type
/// needs: axis direction and side, torus part and latitude, cone half-angle and apex side, ...);
/// the three cheapest guesses get a short run, the best of them a full one. None for `Custom`,
/// for fewer than 3 or collinear samples, or when no guess gives a finite fit.
pub fn fit_local(kind: MoldType, s: &Samples) -> Option<Fit> {
    fit_local_with_stall(kind, s, 0.0)
}

/// [`fit_local`] that stops each LM run after an accepted step lowering the RMS by at most
/// `stall` of it (0: run to convergence), for callers that need the fit to a share of its RMS
/// rather than to rounding: some fits crawl along near-degenerate valleys (a cone whose apex
/// runs off towards a cylinder) to the evaluation cap, gaining a fraction of a per cent a pass.
pub fn fit_local_with_stall(kind: MoldType, s: &Samples, stall: f64) -> Option<Fit> {
    if kind == MoldType::Custom {
        return None;
    }
    fit_local_in_frame(kind, s, &analyze(s)?, stall)
}

/// [`fit_local_with_stall`] with the segment's frame computed once by the caller
/// ([`super::analyze`]), for fitting every type to one segment.
pub fn fit_local_in_frame(kind: MoldType, s: &Samples, frame: &LocalFrame, stall: f64) -> Option<Fit> {
    with_kind!(kind, K => fit_in_frame::<K>(s, frame, stall), custom => None)
}

pub(crate) fn fit_in_frame<K: Kind>(s: &Samples, f: &LocalFrame, stall: f64) -> Option<Fit> {
    let mut cands = Vec::with_capacity(12);
    K::fit_candidates(f, &mut cands);
    let mut scored: Vec<(f64, K, Motion)> = cands
        .into_iter()
        .filter(|(k, m)| k.valid() && k.admissible(m, s))
        .map(|(k, m)| (eval_cost::<K, 1>(&k, &m, s).cost, k, m))
        .filter(|(c, ..)| c.is_finite())
        .collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (l, c) = (f.half_size.max(1e-12), f.centroid);
    let mut best: Option<(K, Motion, Normal<NFIT>)> = None;
    if scored.len() > 1 {
        for &(_, k, m) in scored.iter().take(3) {
            let r = lm_fit(k, m, s, c, l, 10, stall);
            if best.as_ref().is_none_or(|b| r.2.cost < b.2.cost) {
                best = Some(r);
            }
        }
    } else if let Some(&(_, k, m)) = scored.first() {
        best = Some((k, m, Normal::new()));
    }
    let (k, m, _) = best?;
    let (k, m, ne) = lm_fit(k, m, s, c, l, 40, stall);
    let fit = Fit { shape: k.to_shape(), motion: m, rms: ne.rms(), max: ne.max };
    (fit.rms.is_finite() && k.valid()).then_some(fit)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::synth::{patch, patch_with, random_motion, random_shape, sphere_projection, Lcg, Patch};
    use super::super::{Shape, Sym};
    use super::*;

    /// All parameter vectors equivalent to `p` under the frame symmetries that keep the type.
    pub(crate) fn equivalents(kind: MoldType, p: &[f64]) -> Vec<Vec<f64>> {
        match kind {
            MoldType::Paraboloid | MoldType::Cubic => Sym::ALL
                .iter()
                .map(|s| {
                    let u = s.apply(&[p[0], p[1], *p.get(2).unwrap_or(&0.0), *p.get(3).unwrap_or(&0.0), *p.get(4).unwrap_or(&0.0), *p.get(5).unwrap_or(&0.0)]);
                    u[..p.len()].to_vec()
                })
                .collect(),
            _ => vec![p.to_vec()],
        }
    }

    pub(crate) fn rel_err(kind: MoldType, got: &[f64], truth: &[f64]) -> f64 {
        let norm = truth.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
        equivalents(kind, truth)
            .iter()
            .map(|t| t.iter().zip(got).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt() / norm)
            .fold(f64::INFINITY, f64::min)
    }

    pub(crate) fn case(kind: MoldType, seed: u64, noise: f64) -> (Shape, Motion, Patch) {
        let mut rng = Lcg::new(seed);
        let (shape, c) = random_shape(kind, &mut rng);
        let m = random_motion(&mut rng, 20.0);
        let spin = rng.range(0.0, std::f64::consts::TAU);
        let p = patch(&shape, c, spin, 2.0, 8, &m, noise, &mut rng);
        (shape, m, p)
    }

    const ANALYTIC: [MoldType; 6] =
        [MoldType::Plane, MoldType::Cylinder, MoldType::Cone, MoldType::Paraboloid, MoldType::Torus, MoldType::Cubic];

    #[test]
    fn recovers_exact_shapes() {
        for kind in ANALYTIC {
            for seed in 0..12 {
                let (shape, _, p) = case(kind, 1000 * kind as u64 + seed, 0.0);
                let fit = fit_local(kind, &p.samples()).unwrap_or_else(|| panic!("{kind:?} {seed}: no fit"));
                let e = if shape.params.is_empty() { 0.0 } else { rel_err(kind, &fit.shape.params, &shape.params) };
                assert!(fit.rms < 1e-9 && fit.max < 1e-8, "{kind:?} seed {seed}: rms {} max {} ({:?} vs {:?})", fit.rms, fit.max, fit.shape.params, shape.params);
                assert!(e <= 1e-6, "{kind:?} seed {seed}: params {:?} vs {:?} (rel {e})", fit.shape.params, shape.params);
                assert!(fit.shape.is_valid());
                assert!((fit.motion.rotation.determinant() - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn noise_gives_rms_near_noise() {
        for kind in ANALYTIC {
            for seed in 0..4 {
                let (shape, truth, p) = case(kind, 77 + 1000 * kind as u64 + seed, 1e-3);
                let fit = fit_local(kind, &p.samples()).unwrap();
                // 1 mm noise over 64 samples, 6 + NP unknowns: rms ≈ 1 mm · sqrt(1 − (6 + NP)/64).
                assert!(fit.rms > 0.6e-3 && fit.rms < 1.2e-3, "{kind:?} seed {seed}: rms {}", fit.rms);
                // At least as good as the true shape in its true pose, refined.
                let at_truth = super::super::register(&shape, &p.samples(), Some(&truth)).unwrap();
                assert!(fit.rms <= at_truth.rms * (1.0 + 1e-9), "{kind:?} seed {seed}: {} > truth {}", fit.rms, at_truth.rms);
                // Parameters that the noise leaves determined (a cone's half-angle is not, over 2 m).
                if matches!(kind, MoldType::Cylinder | MoldType::Paraboloid) {
                    let e = rel_err(kind, &fit.shape.params, &shape.params);
                    assert!(e < 0.2, "{kind:?} seed {seed}: params {:?} vs {:?}", fit.shape.params, shape.params);
                }
            }
        }
    }

    #[test]
    fn cone_half_angle_is_recovered() {
        for (deg, rho) in [(20.0f64, 4.0), (45.0, 6.0), (70.0, 10.0)] {
            let shape = Shape::new(MoldType::Cone, &[deg]);
            let s0 = rho / deg.to_radians().sin();
            let c = DVec3::new(s0 * deg.to_radians().sin(), 0.0, s0 * deg.to_radians().cos());
            let mut rng = Lcg::new(deg as u64);
            let m = random_motion(&mut rng, 10.0);
            let p = patch(&shape, c, 0.3, 2.0, 8, &m, 0.0, &mut rng);
            let fit = fit_local(MoldType::Cone, &p.samples()).unwrap();
            assert!((fit.shape.params[0] - deg).abs() < 1e-6 * deg, "{deg}: {:?}", fit.shape.params);
        }
    }

    #[test]
    fn sphere_patch_orders_the_types() {
        let mut rng = Lcg::new(5);
        let m = random_motion(&mut rng, 10.0);
        let p = patch_with(sphere_projection(10.0), DVec3::new(0.0, 0.0, 10.0), 0.2, 2.0, 8, &m, 0.0, &mut rng);
        let rms = |k| fit_local(k, &p.samples()).unwrap().rms;
        let [pl, cy, co, pa, to, cu] = ANALYTIC.map(rms);
        eprintln!("sphere R=10, 2x2 m: plane {pl:.3e} cylinder {cy:.3e} cone {co:.3e} paraboloid {pa:.3e} torus {to:.3e} cubic {cu:.3e}");
        assert!(cu <= pa * (1.0 + 1e-9));
        assert!(pa < 1e-4, "paraboloid {pa}");
        // SPEC's torus needs R > r, so its curvature ratio stays below 1/2 on the outer part:
        // it cannot match a sphere as the paraboloid does, but beats the cylinder.
        assert!(pa < to && to < cy, "torus {to}");
        assert!(co <= cy * (1.0 + 1e-6) && cy < pl, "cone {co} cylinder {cy} plane {pl}");
        // A flat cone would fit a dome better as a "hat" around its apex; the apex stays off.
        let cone = fit_local(MoldType::Cone, &p.samples()).unwrap();
        let k = super::super::cone::Cone::from_params(&cone.shape.params);
        assert!(k.admissible(&cone.motion, &p.samples()));
        let apex = cone.motion.to_world(DVec3::ZERO);
        let nearest = p.points.iter().map(|q| (*q - apex).length()).fold(f64::INFINITY, f64::min);
        assert!(nearest > 0.1, "apex {nearest} m from the panel");
    }

    #[test]
    fn rigid_motion_invariance() {
        for kind in ANALYTIC {
            let (_, _, p) = case(kind, 4242 + kind as u64, 1e-3);
            let mut rng = Lcg::new(99);
            let g = random_motion(&mut rng, 50.0);
            let q = p.moved(&g);
            let a = fit_local(kind, &p.samples()).unwrap();
            let b = fit_local(kind, &q.samples()).unwrap();
            assert!((a.rms - b.rms).abs() <= 1e-7 * a.rms, "{kind:?}: {} vs {}", a.rms, b.rms);
            // Also on a shape of another type (fits that do not reach zero).
            let mut rng = Lcg::new(3);
            let ps = patch_with(sphere_projection(12.0), DVec3::new(1.0, 2.0, 12.0), 0.0, 2.0, 8, &Motion::identity(), 0.0, &mut rng);
            let a = fit_local(kind, &ps.samples()).unwrap();
            let b = fit_local(kind, &ps.moved(&g).samples()).unwrap();
            // Same to a nanometre (these fits end in flat valleys where the Gauss–Newton model
            // promises no more gain; where they stop differs by far less than that). The cone is
            // the exception: on a dome its best fit puts the apex on the panel, which
            // `Cone::admissible` forbids, so the fit ends on that constraint's boundary, which
            // the LM (rejecting and halving steps) approaches only to about 0.5 %.
            let tol = if kind == MoldType::Cone { 5e-3 * a.rms } else { 1e-6 * a.rms + 1e-9 };
            assert!((a.rms - b.rms).abs() <= tol, "{kind:?} sphere: {} vs {}", a.rms, b.rms);
        }
    }

    #[test]
    fn custom_and_degenerate_inputs_give_none() {
        let (_, _, p) = case(MoldType::Cylinder, 1, 0.0);
        assert!(fit_local(MoldType::Custom, &p.samples()).is_none());
        let line: Vec<DVec3> = (0..10).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let nrm = vec![DVec3::Z; 10];
        assert!(fit_local(MoldType::Plane, &Samples::new(&line, &nrm)).is_none());
    }
}

#[cfg(test)]
mod stress {
    use super::super::{register, synth::Lcg};
    use super::tests::{case, rel_err};
    use super::*;
    use glam::DMat3;

    /// Many seeds per type (run with `--ignored`): exact recovery by fit_local, cold and
    /// perturbed-warm registration. Prints the failures, asserts none.
    #[test]
    #[ignore]
    fn stress_many_seeds() {
        let n: u64 = std::env::var("STRESS_N").ok().and_then(|v| v.parse().ok()).unwrap_or(200);
        let mut bad = 0;
        for kind in [MoldType::Plane, MoldType::Cylinder, MoldType::Cone, MoldType::Paraboloid, MoldType::Torus, MoldType::Cubic] {
            let (mut f_bad, mut c_bad, mut w_bad) = (0, 0, 0);
            for seed in 0..n {
                let (shape, truth, p) = case(kind, 900_000 + 1000 * kind as u64 + seed, 0.0);
                let s = p.samples();
                let fit = fit_local(kind, &s);
                let ok = fit.as_ref().is_some_and(|f| f.rms < 1e-9 && (shape.params.is_empty() || rel_err(kind, &f.shape.params, &shape.params) <= 1e-6));
                if !ok {
                    f_bad += 1;
                    eprintln!("{kind:?} seed {seed}: fit {:?} vs {:?}", fit.map(|f| (f.shape.params, f.rms)), shape.params);
                }
                let cold = register(&shape, &s, None).map_or(f64::INFINITY, |f| f.rms);
                if !(cold < 1e-9) {
                    c_bad += 1;
                    eprintln!("{kind:?} seed {seed}: cold register rms {cold}");
                }
                let mut rng = Lcg::new(seed);
                let (ax, dir) = (rng.unit_vector(), rng.unit_vector());
                let c = s.points.iter().copied().sum::<DVec3>() / s.points.len() as f64;
                let rot = DMat3::from_axis_angle(ax, 10f64.to_radians());
                let pert = Motion::new(rot * truth.rotation, rot * (truth.translation - c) + c + dir * 0.1);
                let warm = register(&shape, &s, Some(&pert)).map_or(f64::INFINITY, |f| f.rms);
                if !(warm < 1e-9) {
                    w_bad += 1;
                    eprintln!("{kind:?} seed {seed}: warm register rms {warm}");
                }
            }
            eprintln!("{kind:?}: {n} seeds, fit failures {f_bad}, cold register failures {c_bad}, warm register failures {w_bad}");
            bad += f_bad + c_bad + w_bad;
        }
        assert_eq!(bad, 0);
    }
}
