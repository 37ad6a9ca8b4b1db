//! Registration: the shape is fixed, only the rigid motion moves (6 unknowns).
//!
//! This is the solver's hot path (every segment against every plausible mold), so it runs on
//! stack-only 6×6 normal equations, a handful of Gauss–Newton/LM passes from a warm start, and
//! no allocation inside the iteration. Without a warm start it places the shape on the segment's
//! principal frame in the few ways the type allows (axis direction, side, latitude, apex side,
//! the frame symmetries), scores each by one cost pass, and refines the cheapest.

use glam::DVec3;

use super::fit::{bound_if, eval_cost, monotone, reached, residual, step_motion};
use super::frame::{analyze, LocalFrame};
use super::lm::{minimize, Config, Normal};
use super::{Fit, Kind, Motion, Samples, Shape};

/// Most cost passes one registration spends from a start.
const MAX_EVAL: usize = 40;

/// Normal equations over the 6 motion unknowns, or None once the cost summed so far reaches
/// `bound` (as [`super::fit::eval_fit_below`]).
pub(crate) fn eval_motion<K: Kind>(k: &K, m: &Motion, s: &Samples, pc: DVec3, bound: f64) -> Option<Normal<6>> {
    let rt = m.rotation.transpose();
    let mut ne = Normal::<6>::new();
    for (i, &q) in s.points.iter().enumerate() {
        let (r, n, c, _) = residual(k, &rt, m.translation, q, pc);
        ne.add(&[-c.x, -c.y, -c.z, -n.x, -n.y, -n.z], 6, r, s.weight(i));
        if reached(ne.cost, bound) {
            return None;
        }
    }
    Some(ne)
}

/// Evaluations after which a bounded registration ([`register_within_from`]) whose RMS is still
/// above its bound gives up.
const GIVE_UP_AFTER: usize = 8;

/// A registration stops after an accepted step that lowers the RMS by at most this share of
/// it. The convergence test alone (the undamped step's promised gain) let a quarter of the
/// solver's trial registrations crawl to `MAX_EVAL` along near-gauge valleys (a panel sliding
/// on a nearly rotationally symmetric mold) gaining a fraction of a per cent per pass; the
/// stop cuts the library's trial passes by a fifth and the tower's solve by a fifth to a
/// quarter, with every dataset's cost within 1%.
const STALL: f64 = 1e-3;

/// LM over the motion only; `give_up` as in [`Config::give_up`].
pub(crate) fn lm_motion<K: Kind>(
    k: &K,
    m: Motion,
    s: &Samples,
    centre: DVec3,
    l: f64,
    max_eval: usize,
    give_up: Option<(usize, f64)>,
) -> (Motion, Normal<6>) {
    let cfg = Config { max_eval, tol_abs: 1e-12 * l, tol_rel: 1e-4, lambda0: 1e-5, give_up, stall: STALL };
    let stop = monotone(s);
    minimize(m, 6, &cfg, |m, bound| eval_motion(k, m, s, m.to_mold(centre), bound_if(stop, bound)), |m, dx| {
        let m2 = step_motion(m, dx, centre);
        k.admissible(&m2, s).then_some(m2)
    }, |_, _| None)
}

/// Weighted centroid and half size `sqrt(1.5 · mean |q − c|²)` of the samples.
pub(crate) fn centre_and_size(s: &Samples) -> (DVec3, f64) {
    let (mut ws, mut c, mut q2) = (0.0, DVec3::ZERO, 0.0);
    for (i, &q) in s.points.iter().enumerate() {
        let w = s.weight(i);
        ws += w;
        c += q * w;
        q2 += w * q.length_squared();
    }
    if !(ws > 0.0) {
        return (DVec3::ZERO, 1.0);
    }
    c /= ws;
    (c, (1.5 * (q2 / ws - c.length_squared()).max(0.0)).sqrt().max(1e-12))
}

/// Registration of a fixed shape onto a segment: the motion that minimises the RMS distance of
/// the samples to the placed shape. `init` is a warm start (e.g. the motion of the segment's own
/// fit of the same type, or of a similar mold); without it, the same principal-frame
/// initialisation as [`super::fit_local`]. None for `Custom`, invalid shapes or degenerate
/// samples.
pub fn register(shape: &Shape, s: &Samples, init: Option<&Motion>) -> Option<Fit> {
    if !shape.is_valid() {
        return None;
    }
    with_kind!(shape.kind, K => register_k(&K::from_params(&shape.params), s, None, init, None), custom => None)
}

/// [`register`] for a yes/no question ("can this shape come within `rms_bound` of the
/// samples?"), from the cheapest of several starts (each scored by one cost pass over the
/// samples; inadmissible ones skipped): the LM gives up once a few passes leave the RMS above
/// the bound, and the result is then the motion reached so far (whose RMS, like its max, is
/// above the bound). None also when no start is admissible.
pub fn register_within_from(shape: &Shape, s: &Samples, starts: &[Motion], rms_bound: f64) -> Option<Fit> {
    if !shape.is_valid() {
        return None;
    }
    let give_up = Some((GIVE_UP_AFTER, rms_bound));
    with_kind!(shape.kind, K => {
        let k = K::from_params(&shape.params);
        let best = starts
            .iter()
            .filter(|m| k.admissible(m, s))
            .map(|m| (eval_cost::<K, 1>(&k, m, s).cost, m))
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        register_k(&k, s, None, Some(best.1), give_up)
    }, custom => None)
}

/// [`register`] with the segment's frame computed once by the caller ([`super::analyze`]), for
/// registering many molds onto one segment without a warm start.
pub fn register_in_frame(shape: &Shape, s: &Samples, frame: &LocalFrame, init: Option<&Motion>) -> Option<Fit> {
    if !shape.is_valid() {
        return None;
    }
    with_kind!(shape.kind, K => register_k(&K::from_params(&shape.params), s, Some(frame), init, None), custom => None)
}

pub(crate) fn register_k<K: Kind>(
    k: &K,
    s: &Samples,
    frame: Option<&LocalFrame>,
    init: Option<&Motion>,
    give_up: Option<(usize, f64)>,
) -> Option<Fit> {
    let (m, ne) = match init {
        Some(m0) => {
            let (c, l) = match frame {
                Some(f) => (f.centroid, f.half_size),
                None => centre_and_size(s),
            };
            lm_motion(k, *m0, s, c, l, MAX_EVAL, give_up)
        }
        None => {
            let owned;
            let f = match frame {
                Some(f) => f,
                None => {
                    owned = analyze(s)?;
                    &owned
                }
            };
            cold(k, s, f, give_up)?
        }
    };
    let fit = Fit { shape: k.to_shape(), motion: m, rms: ne.rms(), max: ne.max };
    fit.rms.is_finite().then_some(fit)
}

/// Cold start: score every placement by one cost pass, refine the cheapest, and the runner-up
/// too when it started below the first one's result.
fn cold<K: Kind>(k: &K, s: &Samples, f: &LocalFrame, give_up: Option<(usize, f64)>) -> Option<(Motion, Normal<6>)> {
    let mut starts = Vec::with_capacity(8);
    k.placements(f, &mut starts);
    let (mut best, mut second) = ((f64::INFINITY, None), (f64::INFINITY, None));
    for m in starts.into_iter().filter(|m| k.admissible(m, s)) {
        let c = eval_cost::<K, 1>(k, &m, s).cost;
        if c < best.0 {
            second = best;
            best = (c, Some(m));
        } else if c < second.0 {
            second = (c, Some(m));
        }
    }
    let (c, l) = (f.centroid, f.half_size.max(1e-12));
    let mut out = lm_motion(k, best.1?, s, c, l, MAX_EVAL, give_up);
    if let Some(m2) = second.1 {
        if second.0 < out.1.cost {
            let alt = lm_motion(k, m2, s, c, l, MAX_EVAL, give_up);
            if alt.1.cost < out.1.cost {
                out = alt;
            }
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::super::fit::tests::case;
    use super::super::synth::Lcg;
    use super::super::{project_world, MoldType};
    use super::*;
    use glam::DMat3;

    const ANALYTIC: [MoldType; 6] =
        [MoldType::Plane, MoldType::Cylinder, MoldType::Cone, MoldType::Paraboloid, MoldType::Torus, MoldType::Cubic];

    /// The placed surfaces agree: points of the true panel (the samples, and points 0.3 m off
    /// them along the normal) have the same distance to both placements.
    fn same_placement(shape: &Shape, a: &Motion, b: &Motion, pts: &[DVec3], nrm: &[DVec3]) -> f64 {
        let mut worst: f64 = 0.0;
        for (p, n) in pts.iter().zip(nrm) {
            for off in [-0.3, 0.0, 0.3] {
                let q = *p + *n * off;
                let da = (project_world(shape, a, q).0 - q).length();
                let db = (project_world(shape, b, q).0 - q).length();
                worst = worst.max((da - db).abs());
            }
        }
        worst
    }

    #[test]
    fn recovers_pose_cold_and_from_perturbed_starts() {
        for kind in ANALYTIC {
            for seed in 0..8 {
                let (shape, truth, p) = case(kind, 5000 + 100 * kind as u64 + seed, 0.0);
                let s = p.samples();
                let cold = register(&shape, &s, None).unwrap();
                assert!(cold.rms < 1e-9, "{kind:?} {seed}: cold rms {}", cold.rms);
                assert!(same_placement(&shape, &truth, &cold.motion, &p.points, &p.normals) < 1e-7);
                // Perturbed by 10 cm and 10° about a random axis.
                let mut rng = Lcg::new(seed);
                let ax = rng.unit_vector();
                let dir = rng.unit_vector();
                let c = s.points.iter().copied().sum::<DVec3>() / s.points.len() as f64;
                let rot = DMat3::from_axis_angle(ax, 10f64.to_radians());
                let pert = Motion::new(rot * truth.rotation, rot * (truth.translation - c) + c + dir * 0.1);
                let warm = register(&shape, &s, Some(&pert)).unwrap();
                assert!(warm.rms < 1e-9, "{kind:?} {seed}: warm rms {}", warm.rms);
                assert!(same_placement(&shape, &truth, &warm.motion, &p.points, &p.normals) < 1e-7);
                if matches!(kind, MoldType::Paraboloid | MoldType::Cubic) {
                    let (ang, dist) = truth.distance(&warm.motion);
                    assert!(ang < 1e-7 && dist < 1e-7, "{kind:?} {seed}: pose off by {ang} rad, {dist} m");
                }
            }
        }
    }

    #[test]
    fn noisy_registration_rms_is_the_noise() {
        for kind in ANALYTIC {
            let (shape, truth, p) = case(kind, 6100 + kind as u64, 1e-3);
            let f = register(&shape, &p.samples(), Some(&truth)).unwrap();
            assert!(f.rms > 0.7e-3 && f.rms < 1.3e-3, "{kind:?}: {}", f.rms);
            let g = register(&shape, &p.samples(), None).unwrap();
            assert!((g.rms - f.rms).abs() < 1e-6, "{kind:?}: cold {} warm {}", g.rms, f.rms);
        }
    }

    /// A bounded evaluation that finishes equals the unbounded one bit for bit; it stops where
    /// the cost reaches a finite bound, and never without one.
    #[test]
    fn bounded_evaluations_stop_only_at_the_bound() {
        let bits = |n: &Normal<6>| n.a.iter().flatten().chain(&n.g).chain(&[n.cost, n.wsum, n.max]).map(|x| x.to_bits()).collect::<Vec<_>>();
        for kind in ANALYTIC {
            let (shape, truth, p) = case(kind, 6300 + kind as u64, 1e-3);
            let s = p.samples();
            let m = Motion::new(truth.rotation, truth.translation + DVec3::new(0.01, -0.02, 0.03));
            with_kind!(shape.kind, K => {
                let k = K::from_params(&shape.params);
                let pc = m.to_mold(centre_and_size(&s).0);
                let full = eval_motion(&k, &m, &s, pc, f64::INFINITY).unwrap();
                assert_eq!(bits(&eval_motion(&k, &m, &s, pc, full.cost * (1.0 + 1e-9)).unwrap()), bits(&full), "{kind:?}");
                assert!(eval_motion(&k, &m, &s, pc, full.cost).is_none(), "{kind:?}");
                assert!(eval_motion(&k, &m, &s, pc, 0.0).is_none(), "{kind:?}");
                let fit = super::super::fit::eval_fit(&k, &m, &s, pc);
                assert!(super::super::fit::eval_fit_below(&k, &m, &s, pc, 0.0, fit.cost).is_none(), "{kind:?}");
                assert_eq!(super::super::fit::eval_fit_below(&k, &m, &s, pc, 0.0, 2.0 * fit.cost).unwrap().cost.to_bits(), fit.cost.to_bits());
            }, custom => unreachable!());
        }
    }

    #[test]
    fn invalid_and_custom_shapes_are_refused() {
        let (_, _, p) = case(MoldType::Cylinder, 3, 0.0);
        assert!(register(&Shape::new(MoldType::Custom, &[]), &p.samples(), None).is_none());
        assert!(register(&Shape::new(MoldType::Torus, &[1.0, 2.0]), &p.samples(), None).is_none());
    }
}
