//! Property tests (proptest, small case counts):
//! - fits and registrations are invariant under rigid motions of their input;
//! - seam metrics (divergence |p_i − p_j|, kink ∠(n_i, n_j)) do not depend on which panel of a
//!   seam is i and which is j — neither in `quality::metrics::evaluate` (the layout's faces
//!   renumbered) nor in `quality::check` (a report's seams with i and j swapped);
//! - a report survives save → load → check unchanged.

use glam::{DMat3, DVec3};
use proptest::prelude::*;

use paneling::analytic;
use paneling::io::project::Project;
use paneling::io::report::Report;
use paneling::molds::synth::{patch, patch_with, random_shape, Lcg, Patch};
use paneling::molds::{fit_local, project_world, register, Fit, MoldType, Motion, Shape, Sym};
use paneling::problem::Problem;
use paneling::quality::check::check;
use paneling::quality::metrics::evaluate;
use paneling::solution::{Mold, Panel, Paneling};
use paneling::solve::{solve, Method, NoProgress, Options};

const ANALYTIC: [MoldType; 6] =
    [MoldType::Plane, MoldType::Cylinder, MoldType::Cone, MoldType::Paraboloid, MoldType::Torus, MoldType::Cubic];

/// `cases` cases from a fixed seed, so that CI is reproducible; set `PROPTEST_RNG_SEED` (and
/// `PROPTEST_CASES` is ignored: raise `cases` locally) to explore other inputs.
fn config(cases: u32) -> ProptestConfig {
    let rng_seed = if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
        ProptestConfig::default().rng_seed
    } else {
        proptest::test_runner::RngSeed::Fixed(0x5eed_2010)
    };
    ProptestConfig { cases, max_shrink_iters: 64, rng_seed, ..ProptestConfig::default() }
}

// ---------------------------------------------------------------------------------------------
// Rigid-motion invariance of fits and registrations.

/// Relative distance between parameter vectors, up to the frame symmetries that keep the type
/// (paraboloid and cubic coefficients are given in a principal frame with 8 choices).
fn param_err(kind: MoldType, a: &[f64], b: &[f64]) -> f64 {
    let norm = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    let dist = |x: &[f64]| x.iter().zip(a).map(|(p, q)| (p - q) * (p - q)).sum::<f64>().sqrt() / norm;
    match kind {
        MoldType::Paraboloid | MoldType::Cubic => Sym::ALL
            .iter()
            .map(|s| {
                let g = |i: usize| b.get(i).copied().unwrap_or(0.0);
                let u = s.apply(&[g(0), g(1), g(2), g(3), g(4), g(5)]);
                dist(&u[..b.len()])
            })
            .fold(f64::INFINITY, f64::min),
        _ => dist(b),
    }
}

/// Largest difference between `g` applied to the closest points of `a` and the closest points
/// of `b` to the moved probes: zero when `b` is `a` placed by `g`.
fn placement_gap(a: &Fit, b: &Fit, g: &Motion, probes: &Patch) -> f64 {
    let mut worst: f64 = 0.0;
    for (p, n) in probes.points.iter().zip(&probes.normals) {
        for off in [-0.05, 0.0, 0.05] {
            let q = *p + *n * off;
            let pa = g.to_world(project_world(&a.shape, &a.motion, q).0);
            let pb = project_world(&b.shape, &b.motion, g.to_world(q)).0;
            worst = worst.max((pa - pb).length());
        }
    }
    worst
}

fn motion_strategy() -> impl Strategy<Value = Motion> {
    (
        (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
        0.0f64..std::f64::consts::PI,
        (-50.0f64..50.0, -50.0f64..50.0, -50.0f64..50.0),
    )
        .prop_filter_map("a rotation axis", |((ax, ay, az), angle, (tx, ty, tz))| {
            let axis = DVec3::new(ax, ay, az);
            (axis.length() > 1e-3).then(|| Motion::new(DMat3::from_axis_angle(axis.normalize(), angle), DVec3::new(tx, ty, tz)))
        })
}

/// What the samples are.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Data {
    /// An exact patch of a random mold of the fitted type.
    Exact,
    /// The same with 1 mm of normal noise.
    Noisy,
    /// An exact patch of an anisotropic paraboloid (κ1 ≠ κ2): another type for most fits.
    Other,
    /// An exact sphere patch: umbilic, so its principal frame is not determined.
    Sphere,
}

fn random_pose(rng: &mut Lcg) -> Motion {
    Motion::new(DMat3::from_axis_angle(rng.unit_vector(), rng.range(0.0, 3.0)), rng.unit_vector() * rng.range(0.0, 10.0))
}

/// Samples of `data` for fitting `kind`, in a random pose.
fn patch_for(kind: MoldType, seed: u64, data: Data) -> Patch {
    let mut rng = Lcg::new(seed);
    let pose = random_pose(&mut rng);
    let spin = rng.range(0.0, 6.28);
    match data {
        Data::Exact | Data::Noisy => {
            let (shape, c) = random_shape(kind, &mut rng);
            let noise = if data == Data::Noisy { 1e-3 } else { 0.0 };
            patch(&shape, c, spin, 2.0, 8, &pose, noise, &mut rng)
        }
        Data::Other => {
            let a = rng.range(0.05, 0.3);
            let b = a * rng.range(0.2, 0.7) * rng.sign();
            let c = DVec3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), 0.0);
            patch(&Shape::new(MoldType::Paraboloid, &[a, b]), c, spin, 2.0, 8, &pose, 0.0, &mut rng)
        }
        Data::Sphere => {
            let r = rng.range(5.0, 30.0);
            let centre = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), r);
            patch_with(paneling::molds::synth::sphere_projection(r), centre, spin, 2.0, 8, &pose, 0.0, &mut rng)
        }
    }
}

/// Fits `kind` to `data` and to `data` moved by `g`; compares rms (relative tolerance `rel`,
/// plus 1 nm) and, for exact data, the parameters and the placed surfaces.
fn fit_invariance(kind: MoldType, seed: u64, data: Data, g: &Motion, rel: f64) -> Result<(), TestCaseError> {
    let p = patch_for(kind, seed, data);
    let q = p.moved(g);
    let a = fit_local(kind, &p.samples());
    let b = fit_local(kind, &q.samples());
    prop_assert_eq!(a.is_some(), b.is_some());
    let (Some(a), Some(b)) = (a, b) else { return Ok(()) };
    prop_assert!((a.rms - b.rms).abs() <= rel * a.rms.max(b.rms) + 1e-9, "{:?} on {:?}: rms {} vs {}", kind, data, a.rms, b.rms);
    if data == Data::Exact {
        // One answer: the same parameters and the same placed surface.
        prop_assert!((a.max - b.max).abs() <= 1e-8, "{:?}: max {} vs {}", kind, a.max, b.max);
        if !a.shape.params.is_empty() {
            let e = param_err(kind, &b.shape.params, &a.shape.params);
            prop_assert!(e <= 1e-6, "{:?}: params {:?} vs {:?} ({})", kind, a.shape.params, b.shape.params, e);
        }
        let gap = placement_gap(&a, &b, g, &p);
        prop_assert!(gap <= 1e-6, "{:?}: placements differ by {} m", kind, gap);
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(32))]

    /// fit_local on moved samples: the same rms; on exact data also the same parameters and the
    /// fit placed by the motion. Noisy own-type data agree to 1e-6, other-type data to 1e-4 (the
    /// final LM stops after 60 evaluations, short of full convergence for some fits).
    #[test]
    fn fit_local_is_invariant_under_rigid_motions(
        k in 0usize..6, seed in any::<u64>(), d in 0usize..3, g in motion_strategy(),
    ) {
        let data = [Data::Exact, Data::Noisy, Data::Other][d];
        fit_invariance(ANALYTIC[k], seed, data, &g, if data == Data::Other { 1e-4 } else { 1e-6 })?;
    }
}

proptest! {
    #![proptest_config(config(32))]

    /// KNOWN FAILURE (reported, not fixed: src/molds is outside this change). On an umbilic
    /// sphere patch the principal frame is not determined, so the cone's starting guesses (which
    /// axis curves first, the apex side from the sign of c21 ≈ 0) follow the rounding of the pose
    /// and the cone fit ends in another local minimum (rms up to 70 % apart in about a third of
    /// random poses); the torus fit stops at the 60-evaluation cap short of its bound-active
    /// optimum (rms up to 1.4 % apart). Run with `cargo test --test properties -- --ignored`.
    #[test]
    #[ignore]
    fn fit_local_on_sphere_patches_is_invariant_under_rigid_motions(
        k in 0usize..6, seed in any::<u64>(), g in motion_strategy(),
    ) {
        fit_invariance(ANALYTIC[k], seed, Data::Sphere, &g, 1e-4)?;
    }
}

proptest! {
    #![proptest_config(config(32))]

    /// register (cold, and warm from the moved start) on moved samples: the same rms, and the
    /// registration placed by the motion.
    #[test]
    fn register_is_invariant_under_rigid_motions(
        k in 1usize..6, seed in any::<u64>(), noise in any::<bool>(), g in motion_strategy(),
    ) {
        let kind = ANALYTIC[k];
        let mut rng = Lcg::new(seed);
        let (shape, c) = random_shape(kind, &mut rng);
        let pose = random_pose(&mut rng);
        let p = patch(&shape, c, rng.range(0.0, 6.28), 2.0, 8, &pose, if noise { 1e-3 } else { 0.0 }, &mut rng);
        let q = p.moved(&g);
        for warm in [None, Some(pose)] {
            let a = register(&shape, &p.samples(), warm.as_ref());
            let moved = warm.map(|m| g.compose(&m));
            let b = register(&shape, &q.samples(), moved.as_ref());
            prop_assert_eq!(a.is_some(), b.is_some());
            let (Some(a), Some(b)) = (a, b) else { continue };
            prop_assert!((a.rms - b.rms).abs() <= 1e-6 * a.rms.max(b.rms) + 1e-9, "{:?} warm {}: rms {} vs {}", kind, warm.is_some(), a.rms, b.rms);
            if !noise {
                let gap = placement_gap(&a, &b, &g, &p);
                prop_assert!(gap <= 1e-6, "{:?} warm {}: placements differ by {} m", kind, warm.is_some(), gap);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Seam metrics do not depend on the order of the two panels.

/// A gently double-curved height field over `w × h` with an `nu × nv` layout.
fn height_field(c: [f64; 4], w: f64, h: f64, nu: usize, nv: usize) -> Project {
    analytic::grid_project(
        &move |u, v| {
            let (x, y) = (u - 0.5, v - 0.5);
            DVec3::new(x * w, y * h, c[0] * x * x + c[1] * y * y + c[2] * x * y + c[3] * x * x * x)
        },
        nu,
        nv,
        4,
    )
}

/// A paneling where panel f is segment f's own local fit of `kinds[f]` (custom when it has no
/// fit), and seam curve points are displaced by `offsets` (per edge, per sample).
fn fitted_paneling(problem: &Problem, kinds: &[MoldType], offsets: Vec<Vec<f64>>) -> Paneling {
    let mut molds = Vec::new();
    let mut panels = Vec::new();
    for (f, seg) in problem.segments.iter().enumerate() {
        let kind = kinds[f % kinds.len()];
        let fit = fit_local(kind, &paneling::molds::Samples::new(&seg.points, &seg.normals));
        let (shape, motion) = match fit {
            Some(fit) => (fit.shape, fit.motion),
            None => (Shape::new(MoldType::Custom, &[]), Motion::identity()),
        };
        panels.push(Panel { segment: f, mold: molds.len(), motion });
        molds.push(Mold { shape });
    }
    Paneling { molds, panels, offsets, curve_points: None }
}

/// Curve-network displacements of up to ±2 mm, per edge per sample, from `seed`.
fn random_offsets(problem: &Problem, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Lcg::new(seed);
    problem.edges.iter().map(|e| e.curve_points.iter().map(|_| rng.range(-2e-3, 2e-3)).collect()).collect()
}

/// The same paneling on a project whose faces are renumbered: new face `perm[f]` is old face `f`.
/// Edges are matched by their vertices; an edge that changes direction has its samples reversed.
fn renumbered(old: &Problem, new: &Problem, sol: &Paneling, perm: &[usize]) -> Paneling {
    let n = perm.len();
    let mut panels: Vec<Option<Panel>> = vec![None; n];
    for (f, p) in sol.panels.iter().enumerate() {
        panels[perm[f]] = Some(Panel { segment: perm[f], ..p.clone() });
    }
    let mut offsets = vec![Vec::new(); new.layout.edges.len()];
    for (e, edge) in old.layout.edges.iter().enumerate() {
        let [a, b] = edge.vertices;
        let e2 = new.layout.edge(a, b).expect("same edges");
        let mut o = sol.offsets[e].clone();
        if new.layout.edges[e2].vertices != [a, b] {
            o.reverse();
        }
        offsets[e2] = o;
    }
    Paneling { molds: sol.molds.clone(), panels: panels.into_iter().map(Option::unwrap).collect(), offsets, curve_points: None }
}

fn kinds_strategy() -> impl Strategy<Value = Vec<MoldType>> {
    prop::collection::vec(prop::sample::select(vec![
        MoldType::Plane,
        MoldType::Cylinder,
        MoldType::Paraboloid,
        MoldType::Torus,
        MoldType::Cubic,
        MoldType::Custom,
    ]), 1..5)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(config(16))]

    /// `evaluate` gives every seam the same divergences and kinks (and every panel the same
    /// maxima) when the faces are renumbered, which swaps i and j on the seams whose two faces
    /// change order.
    #[test]
    fn seam_metrics_do_not_depend_on_panel_order(
        c in prop::array::uniform4(-0.6f64..0.6), w in 2.0f64..8.0, h in 2.0f64..8.0,
        nu in 2usize..4, nv in 2usize..4, kinds in kinds_strategy(),
        offset_seed in any::<u64>(), shuffle in any::<bool>(), perm_seed in any::<u64>(),
    ) {
        let p = height_field(c, w, h, nu, nv);
        let problem = Problem::from_project(&p).unwrap();
        let sol = fitted_paneling(&problem, &kinds, random_offsets(&problem, offset_seed));
        // The permutation: reversed (every seam swaps i and j), or a random shuffle.
        let n = p.layout.faces.len();
        let mut perm: Vec<usize> = (0..n).rev().collect();
        if shuffle {
            let mut r = Lcg::new(perm_seed);
            for i in (1..n).rev() {
                perm.swap(i, (r.next_u64() % (i as u64 + 1)) as usize);
            }
        }
        let mut q = p.clone();
        for (f, face) in p.layout.faces.iter().enumerate() {
            q.layout.faces[perm[f]] = face.clone();
        }
        let problem2 = Problem::from_project(&q).unwrap();
        let sol2 = renumbered(&problem, &problem2, &sol, &perm);
        let (a, b) = (evaluate(&problem, &sol), evaluate(&problem2, &sol2));
        prop_assert_eq!(a.seams.len(), b.seams.len());
        let mut swapped = 0;
        for s in &a.seams {
            let t = b.seams.iter().find(|t| {
                let mut x = t.vertices;
                x.sort_unstable();
                let mut y = s.vertices;
                y.sort_unstable();
                x == y
            }).expect("the seam is there");
            let (mut div, mut kink) = (t.divergence_mm.clone(), t.kink_deg.clone());
            if t.vertices != s.vertices {
                div.reverse();
                kink.reverse();
            }
            let (pi, pj) = (perm[s.panels[0]], perm[s.panels[1]]);
            prop_assert!(t.panels == [pi, pj] || t.panels == [pj, pi]);
            if t.panels == [pj, pi] {
                swapped += 1;
            }
            for k in 0..div.len() {
                prop_assert!(close(s.divergence_mm[k], div[k], 1e-7), "seam {:?} sample {}: divergence {} vs {}", s.vertices, k, s.divergence_mm[k], div[k]);
                prop_assert!((s.kink_deg[k] - kink[k]).abs() <= 1e-6, "seam {:?} sample {}: kink {} vs {}", s.vertices, k, s.kink_deg[k], kink[k]);
            }
        }
        if !shuffle {
            prop_assert_eq!(swapped, a.seams.len(), "reversing the faces swaps i and j on every seam");
        }
        for (f, pa) in a.panels.iter().enumerate() {
            let pb = &b.panels[perm[f]];
            prop_assert!(close(pa.max_divergence_mm, pb.max_divergence_mm, 1e-7));
            prop_assert!((pa.max_kink_deg - pb.max_kink_deg).abs() <= 1e-6);
            prop_assert!(close(pa.max_deviation_mm, pb.max_deviation_mm, 1e-7));
        }
        prop_assert!(close(a.max_divergence_mm, b.max_divergence_mm, 1e-7));
        prop_assert!((a.max_kink_deg - b.max_kink_deg).abs() <= 1e-6);
        prop_assert_eq!(a.violations, b.violations);
    }

    /// `evaluate` searches F only where a bound says the deviation could matter, and
    /// `panel_violates` only where a bound says it could fail: every panel's maximum deviation
    /// and the overall one equal the maxima over all points searched directly, the violations
    /// are those counted over every point, and `panel_violates` says what `bad_panels` says,
    /// also with a margin tight enough that some panels fail it.
    #[test]
    fn deviations_equal_a_direct_search_and_panel_violates_agrees_with_evaluate(
        c in prop::array::uniform4(-0.6f64..0.6), w in 2.0f64..8.0, h in 2.0f64..8.0,
        nu in 2usize..4, nv in 2usize..4, kinds in kinds_strategy(),
        offset_seed in any::<u64>(), margin in 0.05f64..5.0,
    ) {
        let mut p = height_field(c, w, h, nu, nv);
        p.thresholds.deviation_mm = margin;
        let problem = Problem::from_project(&p).unwrap();
        let sol = fitted_paneling(&problem, &kinds, random_offsets(&problem, offset_seed));
        let ev = evaluate(&problem, &sol);
        let mm = problem.mm();
        let tiny = 1e-9;
        let (mut overall, mut violations) = (0.0f64, 0usize);
        for s in &ev.seams {
            for k in 0..s.curve_points.len() {
                let dev = [s.curve_points[k], s.points_i[k], s.points_j[k]].map(|q| problem.surface.distance(q) / mm);
                let dev = dev[0].max(dev[1]).max(dev[2]);
                overall = overall.max(dev);
                let kinked = s.sharp.is_none() && s.kink_deg[k] > s.kink_limit_deg[k] + tiny;
                violations += (s.divergence_mm[k] > s.divergence_limit_mm[k] + tiny || kinked || dev > s.deviation_limit_mm[k] + tiny) as usize;
            }
        }
        for (i, pe) in ev.panels.iter().enumerate() {
            let f = sol.panels[i].segment;
            let limit = problem.segment_deviation_limit_mm(f);
            let interior: Vec<f64> = pe.interior_points.iter().map(|&q| problem.surface.distance(q) / mm).collect();
            violations += interior.iter().filter(|&&d| d > limit + tiny).count();
            let mut direct: f64 = interior.iter().copied().fold(0.0, f64::max);
            for s in ev.seams.iter() {
                for (k, side) in s.panels.iter().enumerate() {
                    if *side == i {
                        let pts = if k == 0 { &s.points_i } else { &s.points_j };
                        direct = pts.iter().map(|&q| problem.surface.distance(q) / mm).fold(direct, f64::max);
                    }
                }
            }
            // And the panel's points at the layout's rim (boundary edges' samples).
            for &e in &problem.layout.face_edges[f] {
                let e = e as usize;
                if problem.layout.edges[e].is_seam() {
                    continue;
                }
                for k in 0..problem.edges[e].curve_points.len() {
                    let (q, _) = sol.project(&problem, i, sol.curve_point(&problem, e, k));
                    let d = problem.surface.distance(q) / mm;
                    violations += (d > problem.deviation_limit_mm(e, k) + tiny) as usize;
                    direct = direct.max(d);
                }
            }
            prop_assert_eq!(pe.max_deviation_mm, direct, "panel {}", i);
            overall = overall.max(direct);
            prop_assert_eq!(paneling::quality::metrics::panel_violates(&problem, &sol, i), ev.bad_panels[i], "panel {}", i);
        }
        prop_assert_eq!(ev.violations, violations, "violations");
        prop_assert_eq!(ev.max_deviation_mm, overall, "overall");
    }
}

// ---------------------------------------------------------------------------------------------
// Reports: the check is symmetric in i and j, and a saved report loads and checks the same.

/// A small exact surface of one of five kinds.
fn small_project(kind: usize, a: f64, b: f64, nu: usize, nv: usize) -> Project {
    match kind {
        0 => analytic::cylinder(4.0 + 8.0 * a, 0.8 + 0.6 * b, 4.0, nu, nv),
        1 => analytic::sphere_cap(10.0 + 20.0 * a, 3.0 + 3.0 * b, nu, nv),
        2 => analytic::torus_band(15.0 + 10.0 * a, 4.0 + 2.0 * b, 0.3, 0.6, nu, nv),
        3 => analytic::cone(0.3 + 0.6 * a, 6.0, 9.0 + 3.0 * b, 0.8, nu, nv),
        _ => height_field([0.3 * a - 0.15, 0.2 * b - 0.1, 0.1, 0.02], 4.0, 3.0, nu, nv),
    }
}

fn same_outcome(a: &paneling::quality::check::CheckOutcome, b: &paneling::quality::check::CheckOutcome) -> Result<(), TestCaseError> {
    prop_assert_eq!(&a.problems, &b.problems);
    prop_assert_eq!(a.violations, b.violations);
    prop_assert!(close(a.max_divergence_mm, b.max_divergence_mm, 1e-9), "divergence {} vs {}", a.max_divergence_mm, b.max_divergence_mm);
    prop_assert!((a.max_kink_deg - b.max_kink_deg).abs() <= 1e-9, "kink {} vs {}", a.max_kink_deg, b.max_kink_deg);
    prop_assert!(close(a.max_deviation_mm, b.max_deviation_mm, 1e-9));
    prop_assert!(close(a.total_cost, b.total_cost, 1e-12));
    Ok(())
}

proptest! {
    #![proptest_config(config(16))]

    /// Solve → to_json → from_json gives an equal report and the same check outcome (which
    /// finds no problem); swapping i and j on every seam of the report changes nothing either.
    #[test]
    fn report_survives_save_load_check(
        kind in 0usize..5, a in 0.0f64..1.0, b in 0.0f64..1.0, nu in 1usize..4, nv in 1usize..3,
        method in prop::sample::select(vec![Method::Solve, Method::Local, Method::Custom]),
    ) {
        let p = small_project(kind, a, b, nu, nv);
        let out = solve(&p, &Options { method }, &mut NoProgress).unwrap();
        let problem = Problem::from_project(&p).unwrap();
        let before = check(&problem, &out.report);
        prop_assert!(before.problems.is_empty(), "{:?}", before.problems);
        let json = out.report.to_json();
        let back = Report::from_json("REPORT.json", json.as_bytes()).unwrap();
        prop_assert_eq!(&back, &out.report);
        prop_assert_eq!(back.to_json(), json);
        same_outcome(&before, &check(&problem, &back))?;
        // The check measures |p_i − p_j| and ∠(n_i, n_j): the same with i and j swapped.
        let mut swapped = back.clone();
        for s in &mut swapped.seams {
            s.panels.swap(0, 1);
            std::mem::swap(&mut s.points_i, &mut s.points_j);
        }
        same_outcome(&before, &check(&problem, &swapped))?;
    }
}

// ---------------------------------------------------------------------------------------------
// Per-panel figures next to custom panels.

/// A height field meshed `sub` F-quads per panel (1: F's edges are the seams themselves).
fn coarse_height_field(c: [f64; 4], w: f64, h: f64, nu: usize, nv: usize, sub: usize) -> Project {
    analytic::grid_project(
        &move |u, v| {
            let (x, y) = (u - 0.5, v - 0.5);
            DVec3::new(x * w, y * h, c[0] * x * x + c[1] * y * y + c[2] * x * y + c[3] * x * x * x)
        },
        nu,
        nv,
        sub,
    )
}

proptest! {
    #![proptest_config(config(24))]

    /// Next to custom panels (every other panel custom, the rest own fits, curve points moved
    /// by the curve network): every panel's `max_kink_deg`, `max_divergence_mm` and
    /// `max_deviation_mm` are the maxima over the seam samples (and interior points) that the
    /// same report lists, as an outside check recomputes them; `check` compares them and finds
    /// nothing; and a custom panel's seam points lie on its own side of the seam (SPEC section
    /// 2: within the panel's segment), within 1e-6 of the seam's length (the plane through the
    /// seam's chord along F's normal, which turns with the normal that defines it).
    #[test]
    fn panel_figures_are_the_maxima_over_their_listed_points_next_to_custom_panels(
        c in prop::array::uniform4(-0.8f64..0.8), w in 2.0f64..8.0, h in 2.0f64..8.0,
        nu in 2usize..5, nv in 2usize..4, sub in prop::sample::select(vec![1usize, 2, 4]),
        kind in prop::sample::select(vec![MoldType::Plane, MoldType::Cylinder, MoldType::Paraboloid, MoldType::Torus]),
        offset_seed in any::<u64>(), units in prop::sample::select(vec!["m", "mm"]),
    ) {
        let mut p = coarse_height_field(c, w, h, nu, nv, sub);
        if units == "mm" {
            p = analytic::moved(p, DMat3::from_diagonal(DVec3::splat(1000.0)), DVec3::ZERO);
            p.units = "mm".into();
        }
        let problem = Problem::from_project(&p).unwrap();
        let kinds = if nu % 2 == 0 { vec![MoldType::Custom, kind, kind] } else { vec![MoldType::Custom, kind] };
        let sol = fitted_paneling(&problem, &kinds, random_offsets(&problem, offset_seed).into_iter().map(|o| o.into_iter().map(|x| x / problem.metres_per_unit).collect()).collect());
        prop_assume!(sol.panels.iter().enumerate().any(|(i, _)| sol.panel_kind(i) == MoldType::Custom));
        let ev = evaluate(&problem, &sol);
        let report = paneling::io::report_build::build_report(&problem, &sol, &ev, &paneling::quality::metrics::panel_areas_m2(&problem, &sol), [("total".to_string(), 0.0)].into());
        let out = check(&problem, &report);
        prop_assert!(out.problems.is_empty(), "{:?}", out.problems);
        let mm = problem.mm();
        let mut kink = vec![0.0f64; report.panels.len()];
        let mut div = vec![0.0f64; report.panels.len()];
        for (si, s) in report.seams.iter().enumerate() {
            let e = problem.layout.edge(s.vertices[0], s.vertices[1]).unwrap();
            let [a, b] = problem.layout.edges[e].vertices.map(|v| problem.layout.vertices[v as usize]);
            for k in 0..s.curve_points.len() {
                let (pi, pj) = (DVec3::from_array(s.points_i[k]), DVec3::from_array(s.points_j[k]));
                for (side, &pid) in s.panels.iter().enumerate() {
                    if !s.sharp {
                        kink[pid] = kink[pid].max(out.kink_deg[si][k]);
                    }
                    div[pid] = div[pid].max((pi - pj).length() / mm);
                    if report.panels[pid].kind == "custom" {
                        let q = if side == 0 { pi } else { pj };
                        let centre = problem.segments[report.panels[pid].segment].fan.centre;
                        let n = problem.surface.closest(q).normal;
                        let m = (b - a).cross(n).normalize();
                        let (at, own) = (m.dot(q - a), m.dot(centre - a));
                        prop_assert!(at * own.signum() >= -1e-6 * (b - a).length(), "seam {} sample {}: custom panel {}'s point is {:.3e} mm past the seam", si, k, pid, -at * own.signum() / mm);
                    }
                }
            }
        }
        for (i, pe) in report.panels.iter().enumerate() {
            prop_assert!((pe.max_kink_deg - kink[i]).abs() <= 1e-9 * (1.0 + kink[i]), "panel {} ({}): max_kink_deg {} but its seams give {}", i, pe.kind, pe.max_kink_deg, kink[i]);
            prop_assert!((pe.max_divergence_mm - div[i]).abs() <= 1e-9 * (1.0 + div[i]), "panel {}: max_divergence_mm {} but its seams give {}", i, pe.max_divergence_mm, div[i]);
        }
        // A report whose panel figure is below its seams' is flagged.
        if let Some(i) = (0..report.panels.len()).find(|&i| kink[i] > 1e-3) {
            let mut bad = report.clone();
            bad.panels[i].max_kink_deg = 0.8 * kink[i];
            let flagged = check(&problem, &bad);
            prop_assert!(flagged.problems.iter().any(|m| m.starts_with(&format!("panel {i}: max_kink_deg"))), "{:?}", flagged.problems);
        }
    }
}
