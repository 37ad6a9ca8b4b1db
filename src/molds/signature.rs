//! The fast shape distance of ALGORITHM.md: a 6-D point per panel/mold whose Euclidean distance
//! is the RMS gap (metres) between two shapes over a square of half size L, after the rigid
//! motion absorbs offset and tilt.
//!
//! For the height field `z = a x² + b y² + c x³ + d x²y + e xy² + f y³` in the principal frame,
//! `u = (2L²/√45 a, 2L²/√45 b, 2L³/√175 c, 2L³/√135 d, 2L³/√135 e, 2L³/√175 f)`, and the
//! distance is the minimum over the 8 proper frame symmetries ([`Sym`]: 90° turns, and in-plane
//! reflections paired with a normal flip; a mirrored panel cannot be cut from a mold, a flipped
//! one can). First order in slope: confirm candidates with a registration.

use glam::DVec3;

use super::frame::{analyze, analyze_points, LocalFrame, Sym};
use super::register::centre_and_size;
use super::{project_world, Fit, Kind, MoldType, Motion, Samples, Shape};

/// ALGORITHM.md's scaling of raw coefficients `(a..f)` at half size `l`.
pub fn scale_coeffs(c: &[f64; 6], l: f64) -> [f64; 6] {
    let q = 2.0 * l * l / 45f64.sqrt();
    let (o, m) = (2.0 * l * l * l / 175f64.sqrt(), 2.0 * l * l * l / 135f64.sqrt());
    [q * c[0], q * c[1], o * c[2], m * c[3], m * c[4], o * c[5]]
}

/// Minimum over the 8 square symmetries of `|u − S v|`.
pub fn signature_distance(u: &[f64; 6], v: &[f64; 6]) -> f64 {
    nearest(u, v).0.sqrt()
}

/// The squared distance `|u − S v|²` and the symmetry `S` of the nearest image (the first one
/// on a tie).
fn nearest(u: &[f64; 6], v: &[f64; 6]) -> (f64, Sym) {
    let mut best = (f64::INFINITY, Sym::IDENTITY);
    for s in Sym::ALL {
        let w = s.apply(v);
        let d: f64 = (0..6).map(|i| (u[i] - w[i]) * (u[i] - w[i])).sum();
        if d < best.0 {
            best = (d, s);
        }
    }
    best
}

/// The placed panel's local frame over the segment, in world coordinates: the samples are
/// projected onto the panel and the panel points get the same principal-frame cubic height fit
/// as a segment ([`super::analyze`]). None for `Custom` or degenerate samples.
pub fn panel_frame(fit: &Fit, s: &Samples) -> Option<LocalFrame> {
    if fit.shape.kind == MoldType::Custom {
        return None;
    }
    let proj: Vec<DVec3> = s.points.iter().map(|&q| project_world(&fit.shape, &fit.motion, q).0).collect();
    analyze_points(&proj, Some(s.normals), s.weights)
}

/// Raw coefficients `(a..f)` (ALGORITHM convention) of the placed panel over the segment, and the
/// segment's half size L: those of [`panel_frame`], so the expansion is the panel's own, at the
/// segment's centre, in (up to the fit error) the segment's principal frame. A plane gives zeros.
pub fn local_coeffs(fit: &Fit, s: &Samples) -> ([f64; 6], f64) {
    coeffs_of(fit, s, panel_frame(fit, s).as_ref())
}

fn coeffs_of(fit: &Fit, s: &Samples, frame: Option<&LocalFrame>) -> ([f64; 6], f64) {
    if fit.shape.kind == MoldType::Custom {
        return analyze(s).map_or(([0.0; 6], centre_and_size(s).1), |f| (f.coeffs(), f.half_size));
    }
    match frame {
        Some(f) if fit.shape.kind != MoldType::Plane => (f.coeffs(), f.half_size),
        Some(f) => ([0.0; 6], f.half_size),
        None => ([0.0; 6], centre_and_size(s).1),
    }
}

/// The 6-D signature of a placed panel over its segment: [`scale_coeffs`] of [`local_coeffs`].
/// |u − u'| ≈ RMS gap in metres between two shapes over this segment's size.
pub fn signature(fit: &Fit, s: &Samples) -> [f64; 6] {
    signature_and_frame(fit, s).0
}

/// [`signature`] and the [`panel_frame`] it was read from.
pub fn signature_and_frame(fit: &Fit, s: &Samples) -> ([f64; 6], Option<LocalFrame>) {
    let frame = panel_frame(fit, s);
    let (c, l) = coeffs_of(fit, s, frame.as_ref());
    (scale_coeffs(&c, l), frame)
}

/// The symmetry `S` that attains [`signature_distance`]`(u, v)`: `S v` is closest to `u`, so the
/// frame of `v` seen through `S` ([`LocalFrame::apply`]) matches the frame of `u`.
pub fn nearest_sym(u: &[f64; 6], v: &[f64; 6]) -> Sym {
    nearest(u, v).1
}

/// A start for registering a mold onto another segment from the signatures: the mold's panel
/// frame in mold coordinates (`anchor`, [`LocalFrame::moved`] of the panel frame by the inverse
/// of the panel's motion) is laid onto the target segment's own-fit panel frame, turned by the
/// symmetry that matched the signatures. To first order in slope this start is the placement
/// whose RMS gap the signature distance estimates.
pub fn aligned_start(anchor: &LocalFrame, sig_mold: &[f64; 6], target: &LocalFrame, sig_target: &[f64; 6]) -> Motion {
    target.apply(nearest_sym(sig_mold, sig_target)).place(anchor.origin, anchor.rotation())
}

/// The signature of the segment itself (its samples' cubic height field), without a fit.
pub fn samples_signature(s: &Samples) -> Option<[f64; 6]> {
    analyze(s).map(|f| scale_coeffs(&f.coeffs(), f.half_size))
}

/// Cheap test before a registration: true when `signature_distance(sig_seg, sig_mold) > tol`,
/// i.e. the mold (signature taken where it was fitted) is unlikely to fit the segment within an
/// RMS of `tol`. The formula is first order in slope, so pass a tolerance with margin (e.g. 2–3×
/// the RMS you will accept). Plane molds are compared with zero whatever `sig_mold` says; custom
/// molds are never shared (always true). Torus and cone molds are not homogeneous (a panel may sit
/// at another latitude, or distance from the apex, than the fitted one): for them prefer
/// [`reach_distance`], which searches those placements.
pub fn quick_reject(shape: &Shape, sig_seg: &[f64; 6], sig_mold: &[f64; 6], tol: f64) -> bool {
    match shape.kind {
        MoldType::Custom => true,
        MoldType::Plane => signature_distance(sig_seg, &[0.0; 6]) > tol,
        _ => signature_distance(sig_seg, sig_mold) > tol,
    }
}

/// The smallest signature distance between a segment (raw coefficients `seg` from
/// [`local_coeffs`] or [`super::analyze`]`.coeffs()`, half size `l`) and any placement of the
/// mold `shape`: anywhere for plane and cylinder, the best latitude for a torus, the best
/// distance from the apex for a cone, the apex/origin for paraboloid and cubic. Infinite for
/// custom and invalid shapes.
pub fn reach_distance(shape: &Shape, seg: &[f64; 6], l: f64) -> f64 {
    if !shape.is_valid() {
        return f64::INFINITY;
    }
    let best = with_kind!(shape.kind, K => K::from_params(&shape.params).reach(seg, l), custom => return f64::INFINITY);
    signature_distance(&scale_coeffs(seg, l), &scale_coeffs(&best, l))
}

/// The point of a one-parameter family of coefficient vectors `f(t)`, t in [lo, hi], closest to
/// `target` in signature distance at half size `l` (grid scan, then golden section).
pub(crate) fn best_on_curve(target: &[f64; 6], l: f64, lo: f64, hi: f64, f: impl Fn(f64) -> [f64; 6]) -> [f64; 6] {
    let u = scale_coeffs(target, l);
    let d = |t: f64| signature_distance(&u, &scale_coeffs(&f(t), l));
    const N: usize = 64;
    let h = (hi - lo) / N as f64;
    let (mut tb, mut db) = (lo, f64::INFINITY);
    for i in 0..=N {
        let t = lo + h * i as f64;
        let dt = d(t);
        if dt < db {
            (tb, db) = (t, dt);
        }
    }
    let (mut a, mut b) = ((tb - h).max(lo), (tb + h).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (d(x1), d(x2));
    for _ in 0..40 {
        if f1 < f2 {
            (b, x2, f2) = (x2, x1, f1);
            x1 = b - g * (b - a);
            f1 = d(x1);
        } else {
            (a, x1, f1) = (x1, x2, f2);
            x2 = a + g * (b - a);
            f2 = d(x2);
        }
    }
    let t = if f1 < f2 { x1 } else { x2 };
    if d(t) < db {
        f(t)
    } else {
        f(tb)
    }
}

#[cfg(test)]
mod tests {
    use super::super::synth::{patch, random_motion, Lcg};
    use super::super::{fit_local, register};
    use super::*;

    fn grid_patch(shape: &Shape, c: DVec3, n_side: usize, seed: u64) -> super::super::synth::Patch {
        let mut rng = Lcg::new(seed);
        let m = random_motion(&mut rng, 10.0);
        patch(shape, c, 0.4, 2.0, n_side, &m, 0.0, &mut rng)
    }

    /// |u − u'| predicts the registration RMS between two nearby shapes: exactly so (up to the
    /// sampling's moments) for homogeneous cylinders on a square aligned with the principal
    /// frame; for a paraboloid it is an upper bound, since a registration may also slide the
    /// mold to where its curvatures match better.
    #[test]
    fn distance_is_the_rms_gap() {
        for (ra, rb) in [(8.0, 10.0), (10.0, 9.0), (5.0, 5.5)] {
            let (sa, sb) = (Shape::new(MoldType::Cylinder, &[ra]), Shape::new(MoldType::Cylinder, &[rb]));
            let mut rng = Lcg::new(1);
            let m = random_motion(&mut rng, 10.0);
            let p = patch(&sa, DVec3::new(0.0, 0.0, ra), 0.0, 2.0, 41, &m, 0.0, &mut rng);
            let s = p.samples();
            let fa = fit_local(MoldType::Cylinder, &s).unwrap();
            let (ca, l) = local_coeffs(&fa, &s);
            let ua = signature(&fa, &s);
            assert_eq!(ua, scale_coeffs(&ca, l));
            let pred = signature_distance(&ua, &scale_coeffs(&[0.5 / rb, 0.0, 0.0, 0.0, 0.0, 0.0], l));
            let reg = register(&sb, &s, None).unwrap().rms;
            assert!((pred - reg).abs() < 0.1 * reg, "{ra} {rb}: predicted {pred}, registered {reg}");
            assert!((reach_distance(&sb, &ca, l) - pred).abs() < 1e-9 * pred);
        }
        let (sa, sb) = (Shape::new(MoldType::Paraboloid, &[0.1, 0.05]), Shape::new(MoldType::Paraboloid, &[0.12, 0.04]));
        let p = grid_patch(&sa, DVec3::ZERO, 41, 1);
        let s = p.samples();
        let (ca, l) = local_coeffs(&fit_local(MoldType::Paraboloid, &s).unwrap(), &s);
        let pred = reach_distance(&sb, &ca, l);
        let reg = register(&sb, &s, None).unwrap().rms;
        assert!(reg < pred && pred < 2.0 * reg, "predicted {pred}, registered {reg}");
    }

    #[test]
    fn symmetric_and_invariant() {
        let sh = Shape::new(MoldType::Cubic, &[0.2, -0.1, 0.02, 0.01, -0.015, 0.005]);
        let mut rng = Lcg::new(2);
        let sigs: Vec<[f64; 6]> = (0..4)
            .map(|i| {
                let m = random_motion(&mut rng, 10.0);
                let p = patch(&sh, DVec3::ZERO, 0.3 + i as f64 * std::f64::consts::FRAC_PI_2, 2.0, 8, &m, 0.0, &mut rng);
                let f = fit_local(MoldType::Cubic, &p.samples()).unwrap();
                signature(&f, &p.samples())
            })
            .collect();
        for s in &sigs[1..] {
            assert!(signature_distance(&sigs[0], s) < 1e-4, "{}", signature_distance(&sigs[0], s));
        }
        let u = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        for s in Sym::ALL {
            assert!(signature_distance(&u, &s.apply(&u)) < 1e-15);
        }
        assert!(signature_distance(&u, &[0.0; 6]) > 0.5);
        assert!(quick_reject(&Shape::new(MoldType::Cylinder, &[3.0]), &u, &[0.0; 6], 0.01));
        assert!(!quick_reject(&Shape::new(MoldType::Cubic, &[0.0; 6]), &u, &Sym::ALL[5].apply(&u), 1e-9));
    }

    /// A torus mold fitted at one latitude still reaches a segment at another latitude.
    #[test]
    fn reach_searches_torus_latitude_and_cone_apex_distance() {
        // The signature is a least-squares expansion over the segment, `reach` a pointwise one:
        // they differ by O(κ³L⁴), small at architectural radii (here r = 8 m).
        let t = Shape::new(MoldType::Torus, &[20.0, 8.0]);
        let at = |v: f64| DVec3::new(20.0 + 8.0 * v.cos(), 0.0, 8.0 * v.sin());
        let p1 = grid_patch(&t, at(0.3), 8, 3);
        let p2 = grid_patch(&t, at(1.4), 8, 4);
        let f1 = fit_local(MoldType::Torus, &p1.samples()).unwrap();
        let f2 = fit_local(MoldType::Torus, &p2.samples()).unwrap();
        let (s1, s2) = (signature(&f1, &p1.samples()), signature(&f2, &p2.samples()));
        let (c2, l2) = local_coeffs(&f2, &p2.samples());
        assert!(signature_distance(&s1, &s2) > 3e-3);
        assert!(reach_distance(&f1.shape, &c2, l2) < 2e-4, "{}", reach_distance(&f1.shape, &c2, l2));
        assert!(reach_distance(&Shape::new(MoldType::Torus, &[20.0, 4.0]), &c2, l2) > 3e-3);

        let cone = Shape::new(MoldType::Cone, &[30.0]);
        let on = |s: f64| DVec3::new(s * 0.5, 0.0, s * 0.75f64.sqrt());
        let q = grid_patch(&cone, on(9.0), 8, 5);
        let (cq, lq) = (analyze(&q.samples()).unwrap().coeffs(), 1.0);
        assert!(reach_distance(&cone, &cq, lq) < 2e-4);
        assert!(reach_distance(&Shape::new(MoldType::Cone, &[70.0]), &cq, lq) > reach_distance(&cone, &cq, lq));
        assert_eq!(reach_distance(&Shape::new(MoldType::Custom, &[]), &cq, lq), f64::INFINITY);
    }

    /// The aligned start lays a mold's panel onto a segment of a slightly different shape
    /// (another radius, place, spin and motion) within about the signature distance, where the
    /// segment's own-fit motion, which places the segment's own cylinder axis, leaves the radius
    /// difference as an offset.
    #[test]
    fn aligned_start_lays_a_mold_onto_a_similar_segment() {
        let mut rng = Lcg::new(5);
        let ma = random_motion(&mut rng, 10.0);
        let a = patch(&Shape::new(MoldType::Cylinder, &[10.0]), DVec3::new(0.0, 0.0, 10.0), 0.3, 2.0, 12, &ma, 0.0, &mut rng);
        let mb = random_motion(&mut rng, 10.0);
        let b = patch(&Shape::new(MoldType::Cylinder, &[10.5]), DVec3::new(0.0, 2.0, 10.5), 2.3, 2.0, 12, &mb, 0.0, &mut rng);
        let (sa, sb) = (a.samples(), b.samples());
        let fa = fit_local(MoldType::Cylinder, &sa).unwrap();
        let fb = fit_local(MoldType::Cylinder, &sb).unwrap();
        let (ua, frame_a) = signature_and_frame(&fa, &sa);
        let (ub, frame_b) = signature_and_frame(&fb, &sb);
        let anchor = frame_a.unwrap().moved(&fa.motion.inverse());
        let start = aligned_start(&anchor, &ua, &frame_b.unwrap(), &ub);
        let rms = |m: &Motion| {
            let d: f64 = sb.points.iter().map(|&q| (project_world(&fa.shape, m, q).0 - q).length_squared()).sum();
            (d / sb.points.len() as f64).sqrt()
        };
        let (own, d) = (rms(&fb.motion), signature_distance(&ua, &ub));
        assert!(rms(&start) < 2.0 * d && rms(&start) < 0.01 * own, "aligned {} vs own-fit motion {own}, distance {d}", rms(&start));
        assert_eq!(signature_distance(&ua, &nearest_sym(&ua, &ub).apply(&ub)), d);
    }
}
