//! The discrete step's greedy + local search against the exact ILP optimum (good_lp with
//! microlp) on small random facility-location instances: within 5% on every instance.

use good_lp::{constraint, microlp, variable, Expression, ProblemVariables, Solution, SolverModel};
use paneling::molds::Motion;
use paneling::solve::discrete::{solve, Instance};

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn ilp(mold: &[f64], panel: &[f64], covers: &[Vec<(usize, Motion)>], fallback: &[f64]) -> f64 {
    let mut vars = ProblemVariables::new();
    let y: Vec<_> = mold.iter().map(|_| vars.add(variable().binary())).collect();
    let x: Vec<Vec<_>> = covers.iter().map(|c| c.iter().map(|_| vars.add(variable().binary())).collect()).collect();
    let z: Vec<_> = fallback.iter().map(|_| vars.add(variable().binary())).collect();
    let mut obj = Expression::from(0.0);
    for c in 0..mold.len() {
        obj += mold[c] * y[c];
        for k in 0..covers[c].len() {
            obj += panel[c] * x[c][k];
        }
    }
    for s in 0..fallback.len() {
        obj += fallback[s] * z[s];
    }
    let mut model = vars.minimise(obj.clone()).using(microlp);
    for s in 0..fallback.len() {
        let mut e = Expression::from(z[s]);
        for c in 0..mold.len() {
            for (k, (seg, _)) in covers[c].iter().enumerate() {
                if *seg == s {
                    e += x[c][k];
                }
            }
        }
        model = model.with(constraint!(e == 1));
    }
    for c in 0..mold.len() {
        for k in 0..covers[c].len() {
            model = model.with(constraint!(x[c][k] <= y[c]));
        }
    }
    let sol = model.solve().expect("ILP solves");
    sol.eval(&obj)
}

#[test]
fn greedy_is_within_five_percent_of_the_ilp_optimum() {
    let mut rng = Lcg(7);
    let mut worst: f64 = 0.0;
    for inst in 0..40 {
        let ns = 10 + (rng.next() * 20.0) as usize; // ≤ 30 segments
        let nc = 4 + (rng.next() * 10.0) as usize;
        let mold: Vec<f64> = (0..nc).map(|_| [1.0, 4.0, 6.0][(rng.next() * 3.0) as usize]).collect();
        let panel: Vec<f64> = mold.iter().map(|m| 1.0 + m / 4.0).collect();
        let covers: Vec<Vec<(usize, Motion)>> = (0..nc)
            .map(|_| {
                let centre = rng.next() * ns as f64;
                let width = 1.0 + rng.next() * 8.0;
                (0..ns).filter(|&s| (s as f64 - centre).abs() < width && rng.next() < 0.85).map(|s| (s, Motion::identity())).collect()
            })
            .collect();
        let fallback = vec![11.0; ns];
        let a = solve(&Instance { mold_cost: &mold, panel_cost: &panel, covers: &covers, fallback: &fallback });
        let cost = Instance { mold_cost: &mold, panel_cost: &panel, covers: &covers, fallback: &fallback }.cost(&a);
        let opt = ilp(&mold, &panel, &covers, &fallback);
        assert!(cost >= opt - 1e-6, "instance {inst}: heuristic {cost} below the optimum {opt}?");
        worst = worst.max(cost / opt - 1.0);
        assert!(cost <= 1.05 * opt + 1e-9, "instance {inst}: heuristic {cost} vs optimum {opt}");
    }
    eprintln!("greedy + local search: worst gap to the ILP optimum {:.2}%", 100.0 * worst);
}
