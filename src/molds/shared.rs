//! Shared refit: one shape over several segments, each with its own motion, by LM on the
//! block-arrow normal equations (per-segment 6×6 motion blocks coupled only through the shape
//! block), solved with the Schur complement onto the shape parameters.

use glam::DVec3;

use super::fit::{bound_if, eval_fit_below, step_motion, NFIT};
use super::lm::{solve_sym, Normal, SymFactor};
use super::register::centre_and_size;
use super::{Kind, Motion, Samples, Shape, MAX_PARAMS};

/// Most cost passes (each over all segments).
const MAX_EVAL: usize = 40;

/// Over a large group the refit stops at the first accepted step that gains under this share of
/// the cost. There the first two or three steps take > 99.9% of the gain and the rest crawl at
/// 1–4% per pass (measured on the library's 200–400-panel groups): a 3% gain moves the RMS by
/// 1.5%, which moved no dataset's cost by more than 0.6% (every member is re-registered and
/// re-judged), while the crawl cost three quarters of the refit stage. Exact data still
/// converge (their steps gain far more than 3% until the cost is at rounding level; tested
/// below).
const MIN_GAIN: f64 = 0.03;

/// Groups of at most this many segments stop at a 1% gain (`SMALL_GAIN`) instead: they are cheap
/// to refit further, and on a short strip (the 20-segment Fig. 7 strip) the last percents decide
/// whether three molds meet a tight kink (1.16° at a 1.25° threshold with the 1% stop, only
/// 1.47° at 1.5° with the 3% stop). Running them to a 1e-4 gain gained nothing more (1.21°) and
/// took most small refits to `MAX_EVAL`: their steps gain 0.1–0.5% each along a valley that
/// the Gauss–Newton model sees as a long way down (a Nielsen-damped LM with the predicted-gain
/// test of `lm::minimize` crawled the same way: tried).
const SMALL_GROUP: usize = 20;
const SMALL_GAIN: f64 = 0.01;

/// Refits one shape over several segments, each with its own motion, warm-started from
/// `motions` (one per segment). Returns the shape, the motions, and per segment the weighted RMS
/// and the maximum distance of its samples to its placed panel. None for `Custom`, an invalid
/// shape, no segments, or `segs.len() != motions.len()`.
#[allow(clippy::type_complexity)]
pub fn refit_shared(
    shape: &Shape,
    segs: &[Samples],
    motions: &[Motion],
) -> Option<(Shape, Vec<Motion>, Vec<f64>, Vec<f64>)> {
    refit_until(shape, segs, motions, None)
}

/// Most cost passes of [`refit_shared_fine`].
const FINE_EVAL: usize = 120;

/// [`refit_shared`] run to convergence (a gain under 1e-9 of the cost, or [`FINE_EVAL`] passes)
/// instead of stopping at the first small gain: for a union of molds of one family, whose
/// shape must come out as the surface's own (exact data sit in a long valley — a paraboloid
/// patch far from its apex — where the stops at 1–3% leave the shape visibly off).
#[allow(clippy::type_complexity)]
pub fn refit_shared_fine(
    shape: &Shape,
    segs: &[Samples],
    motions: &[Motion],
) -> Option<(Shape, Vec<Motion>, Vec<f64>, Vec<f64>)> {
    refit_until(shape, segs, motions, Some((1e-9, FINE_EVAL)))
}

/// [`refit_shared`] with `refit_k`'s stopping rule: `None`, the first small gain; `Some((gain,
/// passes))`, a relative gain under `gain` or `passes` cost passes.
#[allow(clippy::type_complexity)]
fn refit_until(
    shape: &Shape,
    segs: &[Samples],
    motions: &[Motion],
    stop: Option<(f64, usize)>,
) -> Option<(Shape, Vec<Motion>, Vec<f64>, Vec<f64>)> {
    if segs.is_empty() || segs.len() != motions.len() || !shape.is_valid() {
        return None;
    }
    with_kind!(shape.kind, K => Some(refit_k(K::from_params(&shape.params), segs, motions, stop)), custom => None)
}

/// Every segment's normal equations at `(k, ms)` and their total cost.
fn evaluate<K: Kind>(k: &K, ms: &[Motion], segs: &[Samples], centres: &[DVec3]) -> (Vec<Normal<NFIT>>, f64) {
    evaluate_below(k, ms, segs, centres, f64::INFINITY, false).expect("no bound")
}

/// [`evaluate`] at a trial step, or None as soon as the running cost reaches `bound` (the step
/// is rejected whatever the other samples add: every term is ≥ 0 where `monotone`, the weights
/// being non-negative). A finished pass is the same additions in the same order as an unbounded
/// one, bit for bit.
fn evaluate_below<K: Kind>(k: &K, ms: &[Motion], segs: &[Samples], centres: &[DVec3], bound: f64, monotone: bool) -> Option<(Vec<Normal<NFIT>>, f64)> {
    let bound = bound_if(monotone, bound);
    let mut nes = Vec::with_capacity(segs.len());
    let mut before = 0.0;
    for ((s, m), c) in segs.iter().zip(ms).zip(centres) {
        let ne = eval_fit_below(k, m, s, m.to_mold(*c), before, bound)?;
        before += ne.cost;
        nes.push(ne);
    }
    let cost = nes.iter().map(|n| n.cost).sum();
    Some((nes, cost))
}

fn refit_k<K: Kind>(k0: K, segs: &[Samples], motions: &[Motion], fine: Option<(f64, usize)>) -> (Shape, Vec<Motion>, Vec<f64>, Vec<f64>) {
    let np = K::NP;
    let centres: Vec<DVec3> = segs.iter().map(|s| centre_and_size(s).0).collect();
    let (mut k, mut ms) = (k0, motions.to_vec());
    let (mut nes, mut cost) = evaluate(&k, &ms, segs, &centres);
    let monotone = segs.iter().all(super::fit::monotone);
    let mut lambda = 1e-4;
    let mut evals = 1;
    let (min_gain, max_eval) = fine.unwrap_or((if segs.len() > SMALL_GROUP { MIN_GAIN } else { SMALL_GAIN }, MAX_EVAL));
    while evals < max_eval && cost > 1e-300 {
        // Schur complement onto the shape block.
        let mut sm = [[0.0; MAX_PARAMS]; MAX_PARAMS];
        let mut rhs = [0.0; MAX_PARAMS];
        let mut c_diag = [0.0; MAX_PARAMS];
        // Per segment: A⁻¹ g and A⁻¹ B (columns).
        let mut ainv: Vec<([f64; 6], [[f64; 6]; MAX_PARAMS])> = Vec::with_capacity(segs.len());
        for ne in &nes {
            let mut a = [[0.0; 6]; 6];
            for i in 0..6 {
                a[i][i..6].copy_from_slice(&ne.a[i][i..6]);
            }
            let g: [f64; 6] = ne.g[..6].try_into().unwrap();
            let block = SymFactor::new(&a, 6, lambda);
            let ag = block.solve(&g);
            let mut ab = [[0.0; 6]; MAX_PARAMS];
            for j in 0..np {
                let col: [f64; 6] = std::array::from_fn(|i| ne.a[i][6 + j]);
                ab[j] = block.solve(&col);
            }
            for i in 0..np {
                rhs[i] += -ne.g[6 + i] + (0..6).map(|r| ne.a[r][6 + i] * ag[r]).sum::<f64>();
                c_diag[i] += ne.a[6 + i][6 + i];
                for j in i..np {
                    sm[i][j] += ne.a[6 + i][6 + j] - (0..6).map(|r| ne.a[r][6 + i] * ab[j][r]).sum::<f64>();
                }
            }
            ainv.push((ag, ab));
        }
        for i in 0..np {
            sm[i][i] += lambda * c_diag[i];
        }
        let mut ds = solve_sym(&sm, &rhs, np, 0.0);
        while let Some(j) = k.blocked(&ds[..np]) {
            if sm[j][j] == 0.0 {
                break;
            }
            sm[j][j] = 0.0;
            ds = solve_sym(&sm, &rhs, np, 0.0);
        }
        let k2 = k.stepped(&ds[..np]);
        let ms2: Vec<Motion> = ms
            .iter()
            .zip(&ainv)
            .zip(&centres)
            .map(|((m, (ag, ab)), c)| {
                let dm: [f64; 6] = std::array::from_fn(|r| -(ag[r] + (0..np).map(|j| ab[j][r] * ds[j]).sum::<f64>()));
                step_motion(m, &dm, *c)
            })
            .collect();
        evals += 1;
        if !k2.valid() || ms2.iter().zip(segs).any(|(m, s)| !k2.admissible(m, s)) {
            lambda *= 4.0;
            continue;
        }
        if let Some((nes2, cost2)) = evaluate_below(&k2, &ms2, segs, &centres, cost, monotone) {
            if cost2 < cost && cost2.is_finite() {
                let gain = cost - cost2;
                (k, ms, nes, cost) = (k2, ms2, nes2, cost2);
                lambda = (lambda / 3.0).max(1e-15);
                if gain <= min_gain * cost {
                    break;
                }
                continue;
            }
        }
        lambda *= 4.0;
        if lambda > 1e12 {
            break;
        }
    }
    let rms = nes.iter().map(|n| n.rms()).collect();
    let max = nes.iter().map(|n| n.max).collect();
    (k.to_shape(), ms, rms, max)
}

#[cfg(test)]
mod tests {
    use super::super::synth::{patch, random_motion, Lcg};
    use super::super::{register, MoldType};
    use super::*;

    /// Three patches of one torus at different latitudes, a perturbed starting shape with each
    /// patch registered to it: the shared refit recovers the torus and zero residuals.
    #[test]
    fn recovers_a_shared_torus_and_cylinder() {
        for (truth, start, centres) in [
            (
                Shape::new(MoldType::Torus, &[9.0, 3.0]),
                Shape::new(MoldType::Torus, &[8.7, 3.1]),
                vec![DVec3::new(12.0, 0.0, 0.0), DVec3::new(9.0 + 3.0 * 1.0f64.cos(), 0.0, 3.0 * 1.0f64.sin()), DVec3::new(9.0 + 3.0 * 2.5f64.cos(), 0.0, 3.0 * 2.5f64.sin())],
            ),
            (Shape::new(MoldType::Cylinder, &[5.0]), Shape::new(MoldType::Cylinder, &[5.3]), vec![DVec3::new(0.0, 0.0, 5.0), DVec3::new(5.0, 3.0, 0.0)]),
        ] {
            let mut rng = Lcg::new(8);
            let patches: Vec<_> = centres
                .iter()
                .map(|c| {
                    let m = random_motion(&mut rng, 10.0);
                    patch(&truth, *c, rng.range(0.0, 3.0), 2.0, 8, &m, 0.0, &mut rng)
                })
                .collect();
            let segs: Vec<Samples> = patches.iter().map(|p| p.samples()).collect();
            let ms: Vec<Motion> = segs.iter().map(|s| register(&start, s, None).unwrap().motion).collect();
            let (shape, _, rms, max) = refit_shared(&start, &segs, &ms).unwrap();
            for (a, b) in shape.params.iter().zip(&truth.params) {
                assert!((a - b).abs() < 1e-6 * b, "{:?} vs {:?}", shape.params, truth.params);
            }
            assert!(rms.iter().all(|r| *r < 1e-9) && max.iter().all(|r| *r < 1e-8), "{rms:?}");
        }
        assert!(refit_shared(&Shape::new(MoldType::Plane, &[]), &[], &[]).is_none());
    }

    /// A trial's bounded pass equals every segment's [`eval_fit`] and their sum bit for bit,
    /// and it stops early only where the full cost reaches the bound.
    #[test]
    fn bounded_evaluation_equals_evaluate() {
        let truth = Shape::new(MoldType::Cubic, &[0.08, -0.05, 0.01, 0.004, -0.006, 0.002]);
        let mut rng = Lcg::new(21);
        let patches: Vec<_> = (0..4)
            .map(|i| {
                let m = random_motion(&mut rng, 10.0);
                patch(&truth, DVec3::new(i as f64, 0.5 * i as f64, 0.0), rng.range(0.0, 3.0), 1.5, 6, &m, 1e-3, &mut rng)
            })
            .collect();
        let segs: Vec<Samples> = patches.iter().map(|p| p.samples()).collect();
        let centres: Vec<DVec3> = segs.iter().map(|s| centre_and_size(s).0).collect();
        let bits = |n: &Normal<NFIT>| {
            let mut v: Vec<u64> = n.a.iter().flatten().chain(&n.g).map(|x| x.to_bits()).collect();
            v.extend([n.cost, n.wsum, n.max].map(f64::to_bits));
            v
        };
        let start = super::super::cubic::Cubic::from_params(&[0.07, -0.04, 0.0, 0.0, 0.0, 0.0]);
        let ms: Vec<Motion> = segs.iter().map(|s| register(&start.to_shape(), s, None).unwrap().motion).collect();
        let nes: Vec<Normal<NFIT>> = segs.iter().zip(&ms).zip(&centres).map(|((s, m), c)| super::super::fit::eval_fit(&start, m, s, m.to_mold(*c))).collect();
        let cost: f64 = nes.iter().map(|n| n.cost).sum();
        assert_eq!(evaluate(&start, &ms, &segs, &centres).1.to_bits(), cost.to_bits());
        let (below, total) = evaluate_below(&start, &ms, &segs, &centres, f64::INFINITY, true).unwrap();
        assert_eq!(total.to_bits(), cost.to_bits());
        for (a, b) in below.iter().zip(&nes) {
            assert_eq!(bits(a), bits(b));
        }
        // A bound the cost reaches stops the pass, within the first segment too; one above it
        // does not, nor does any bound where the weights may be negative.
        assert!(evaluate_below(&start, &ms, &segs, &centres, cost, true).is_none());
        assert!(evaluate_below(&start, &ms, &segs, &centres, 0.5 * nes[0].cost, true).is_none());
        assert!(evaluate_below(&start, &ms, &segs, &centres, cost * (1.0 + 1e-12), true).is_some());
        assert!(evaluate_below(&start, &ms, &segs, &centres, 0.0, false).is_some());
    }
}
