//! Throughput of the mold fitting on 64-sample segments (8×8 grid over 2 m × 2 m), per type:
//! local fits, and registrations of the true shape warm-started (from the pose perturbed by
//! 1 cm and 1°), cold (`register`, frame analysis included) and cold with the segment frame
//! precomputed (`register_in_frame`). Samples carry 1 mm noise. Plain `std::time`; each figure
//! is the median of 5 runs of at least 0.2 s each, on one thread.
//!
//! Run: `cargo bench --bench molds --no-default-features`

use std::time::Instant;

use glam::{DMat3, DVec3};
use paneling::molds::synth::{patch, random_motion, Lcg, Patch};
use paneling::molds::{analyze, fit_local, register, register_in_frame, signature_distance, MoldType, Motion, Shape};

const TYPES: [MoldType; 6] =
    [MoldType::Plane, MoldType::Cylinder, MoldType::Cone, MoldType::Paraboloid, MoldType::Torus, MoldType::Cubic];

/// A shape of the type and the mold-space centre of a patch on it.
fn shape_of(kind: MoldType, rng: &mut Lcg) -> (Shape, DVec3) {
    match kind {
        MoldType::Plane => (Shape::new(kind, &[]), DVec3::ZERO),
        MoldType::Cylinder => {
            let r = rng.range(3.0, 15.0);
            (Shape::new(kind, &[r]), DVec3::new(0.0, 0.0, r))
        }
        MoldType::Cone => {
            let deg: f64 = rng.range(20.0, 60.0);
            let s = rng.range(4.0, 12.0) / deg.to_radians().sin();
            (Shape::new(kind, &[deg]), DVec3::new(s * deg.to_radians().sin(), 0.0, s * deg.to_radians().cos()))
        }
        MoldType::Paraboloid => {
            let (a, b) = (rng.range(0.05, 0.25), rng.range(-0.2, 0.2));
            (Shape::new(kind, &[a, b]), DVec3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), 0.0))
        }
        MoldType::Torus => {
            let r = rng.range(3.0, 6.0);
            let big = r + rng.range(4.0, 10.0);
            let v: f64 = rng.range(-3.0, 3.0);
            (Shape::new(kind, &[big, r]), DVec3::new(big + r * v.cos(), 0.0, r * v.sin()))
        }
        MoldType::Cubic => {
            let p = [0.2, -0.08, rng.range(-0.02, 0.02), rng.range(-0.02, 0.02), rng.range(-0.02, 0.02), rng.range(-0.02, 0.02)];
            (Shape::new(kind, &p), DVec3::ZERO)
        }
        MoldType::Custom => unreachable!(),
    }
}

struct Case {
    shape: Shape,
    patch: Patch,
    warm: Motion,
}

fn cases(kind: MoldType, n: usize) -> Vec<Case> {
    let mut rng = Lcg::new(17 + kind as u64);
    (0..n)
        .map(|_| {
            let (shape, c) = shape_of(kind, &mut rng);
            let m = random_motion(&mut rng, 20.0);
            let p = patch(&shape, c, rng.range(0.0, 6.0), 2.0, 8, &m, 1e-3, &mut rng);
            let centre = p.points.iter().copied().sum::<DVec3>() / p.points.len() as f64;
            let rot = DMat3::from_axis_angle(rng.unit_vector(), 1f64.to_radians());
            let warm = Motion::new(rot * m.rotation, rot * (m.translation - centre) + centre + rng.unit_vector() * 0.01);
            Case { shape, patch: p, warm }
        })
        .collect()
}

/// Operations per second: median of 5 runs, each repeating `op` over all `n` cases for ≥ 0.2 s.
fn rate(n: usize, mut op: impl FnMut(usize) -> f64) -> f64 {
    let mut runs = Vec::new();
    let mut sink = 0.0;
    for _ in 0..5 {
        let t = Instant::now();
        let mut count = 0usize;
        while t.elapsed().as_secs_f64() < 0.2 {
            for i in 0..n {
                sink += op(i);
            }
            count += n;
        }
        runs.push(count as f64 / t.elapsed().as_secs_f64());
    }
    std::hint::black_box(sink);
    runs.sort_by(f64::total_cmp);
    runs[2]
}

fn main() {
    println!("mold fitting throughput, 64 samples (8x8 over 2 m x 2 m, 1 mm noise), one thread, median of 5 runs");
    println!(
        "{:<11} {:>10} {:>14} {:>14} {:>16} {:>12} {:>12}",
        "type", "fits/s", "reg warm/s", "reg cold/s", "reg in-frame/s", "fit rms mm", "warm rms mm"
    );
    for kind in TYPES {
        let cs = cases(kind, 16);
        let fit_rms: f64 = cs.iter().map(|c| fit_local(kind, &c.patch.samples()).unwrap().rms).sum::<f64>() / cs.len() as f64;
        let warm_rms: f64 =
            cs.iter().map(|c| register(&c.shape, &c.patch.samples(), Some(&c.warm)).unwrap().rms).sum::<f64>() / cs.len() as f64;
        let frames: Vec<_> = cs.iter().map(|c| analyze(&c.patch.samples()).unwrap()).collect();
        let n = cs.len();
        let fits = rate(n, |i| fit_local(kind, &cs[i].patch.samples()).map_or(0.0, |f| f.rms));
        let warm = rate(n, |i| register(&cs[i].shape, &cs[i].patch.samples(), Some(&cs[i].warm)).map_or(0.0, |f| f.rms));
        let cold = rate(n, |i| register(&cs[i].shape, &cs[i].patch.samples(), None).map_or(0.0, |f| f.rms));
        let in_frame =
            rate(n, |i| register_in_frame(&cs[i].shape, &cs[i].patch.samples(), &frames[i], None).map_or(0.0, |f| f.rms));
        println!(
            "{:<11} {:>10.0} {:>14.0} {:>14.0} {:>16.0} {:>12.3} {:>12.3}",
            kind.name(),
            fits,
            warm,
            cold,
            in_frame,
            fit_rms * 1e3,
            warm_rms * 1e3
        );
    }
    // The signature distance (8 symmetries) that screens pairs before any registration.
    let mut rng = Lcg::new(3);
    let sigs: Vec<[f64; 6]> = (0..1024).map(|_| std::array::from_fn(|_| rng.range(-0.01, 0.01))).collect();
    let t = Instant::now();
    let mut acc = 0.0;
    let mut n = 0usize;
    while t.elapsed().as_secs_f64() < 0.3 {
        for w in sigs.windows(2) {
            acc += signature_distance(&w[0], &w[1]);
        }
        n += sigs.len() - 1;
    }
    std::hint::black_box(acc);
    println!("signature_distance: {:.1} M/s", n as f64 / t.elapsed().as_secs_f64() / 1e6);
}
