//! Unit tests of the continuous step's rows and unknowns: Jacobians against finite differences,
//! bounds and shared vertices of the curve network.

use super::rows::{build, samples};
use super::unknowns::{Unknowns, NONE};
use super::ContinuousSettings;
use crate::analytic;
use crate::molds::{register, MoldType, Shape};
use crate::problem::Problem;
use crate::solution::{Mold, Panel, Paneling};
use crate::solve::candidates::samples as seg_samples;

/// `project`'s segments all registered to one mold `shape` (a slightly wrong one).
pub(crate) fn registered(problem: &Problem, shape: &Shape) -> Paneling {
    let n = problem.segments.len();
    let panels = (0..n)
        .map(|f| {
            let fit = register(shape, &seg_samples(problem, f), None).expect("registration");
            Panel { segment: f, mold: 0, motion: fit.motion }
        })
        .collect();
    Paneling { molds: vec![Mold { shape: shape.clone() }], panels, offsets: problem.edges.iter().map(|e| vec![0.0; e.curve_points.len()]).collect(), curve_points: None }
}

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// The rows' Jacobian predicts the change of every residual under a small step of every kind
/// of unknown (twists, shape parameters, displacements), to first order.
#[test]
fn jacobians_match_finite_differences() {
    let cases = [
        (analytic::cylinder(8.0, 1.5, 8.0, 4, 3), Shape::new(MoldType::Cylinder, &[8.3])),
        (analytic::torus_band(20.0, 5.0, 0.4, 0.8, 4, 2), Shape::new(MoldType::Torus, &[20.5, 4.8])),
        (analytic::sphere_cap(10.0, 6.0, 3, 3), Shape::new(MoldType::Paraboloid, &[0.11, 0.09])),
    ];
    for (project, shape) in cases {
        let problem = Problem::from_project(&project).unwrap();
        let mut p = registered(&problem, &shape);
        // Some displacement already, so that fairness and closeness rows are not at zero.
        // (a function of the position: the same at a vertex for every edge ending there).
        for (e, o) in p.offsets.iter_mut().enumerate() {
            for (k, v) in o.iter_mut().enumerate() {
                let c = problem.edges[e].curve_points[k];
                *v = 2e-3 * (3.0 * c.x + 2.0 * c.y - c.z).sin();
            }
        }
        let s = ContinuousSettings::default();
        let u = Unknowns::new(&problem, &p, &vec![true; p.panels.len()], &s);
        assert!(u.mold[0] != NONE && u.n > u.first_node);
        let smp = samples(&problem, &p, &u);
        let r0 = build(&problem, &p, &u, &smp, &s, true);
        let mold = u.mold[0] as usize..u.mold[0] as usize + shape.params.len();
        let classes: [(&str, &dyn Fn(usize) -> bool, f64); 3] = [
            ("twists", &|c| c < u.first_node && !mold.contains(&c), 1e-7),
            ("shape", &|c| mold.contains(&c), 1e-5),
            ("displacements", &|c| c >= u.first_node, 1e-6),
        ];
        let mut seed = 5u64;
        for (name, class, step) in classes {
            let x: Vec<f64> = (0..u.n).map(|c| if class(c) { step * lcg(&mut seed) } else { 0.0 }).collect();
            let q = u.apply(&problem, &p, &x, 1.0).unwrap();
            let r1 = build(&problem, &q, &u, &smp, &s, false);
            let (mut worst, mut scale): (f64, f64) = (0.0, 0.0);
            for r in 0..r0.len() {
                let jx: f64 = (r0.ptr[r] as usize..r0.ptr[r + 1] as usize).map(|t| r0.val[t] * x[r0.col[t] as usize]).sum();
                let d = r1.r[r] - r0.r[r];
                worst = worst.max((d - jx).abs());
                scale = scale.max(d.abs());
            }
            assert!(scale > 0.0 && worst < 0.05 * scale, "{:?} {name}: worst first-order error {worst:e} of {scale:e}", shape.kind);
        }
    }
}

