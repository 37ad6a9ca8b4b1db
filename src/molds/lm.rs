//! A small dense Levenberg–Marquardt solver on the stack: normal equations of fixed capacity
//! `M` (6 for registration, 12 for shape + motion), Jacobi-scaled Cholesky with pivot clamping
//! (gauge directions such as a cylinder's axial slide get a zero step instead of a blow-up),
//! Marquardt damping `λ·diag(JᵀJ)` with Nielsen's update, an active set for parameter bounds,
//! and a stop when the Gauss–Newton model promises no further RMS gain worth having.

/// Weighted normal equations `A = Σ w JᵢᵀJᵢ` (upper triangle), `g = Σ w Jᵢ rᵢ`, plus the cost
/// `Σ w r²`, the weight sum and `max |r|`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Normal<const M: usize> {
    pub a: [[f64; M]; M],
    pub g: [f64; M],
    pub cost: f64,
    pub wsum: f64,
    pub max: f64,
}

impl<const M: usize> Normal<M> {
    pub fn new() -> Self {
        Normal { a: [[0.0; M]; M], g: [0.0; M], cost: 0.0, wsum: 0.0, max: 0.0 }
    }

    /// Adds one residual `r` with Jacobian row `row[..n]` and weight `w`.
    #[inline(always)]
    pub fn add(&mut self, row: &[f64; M], n: usize, r: f64, w: f64) {
        for i in 0..n {
            let wi = w * row[i];
            self.g[i] += wi * r;
            for j in i..n {
                self.a[i][j] += wi * row[j];
            }
        }
        self.add_cost(r, w);
    }

    /// Adds a residual to the cost only.
    #[inline(always)]
    pub fn add_cost(&mut self, r: f64, w: f64) {
        self.cost += w * r * r;
        self.wsum += w;
        if w > 0.0 && r.abs() > self.max {
            self.max = r.abs();
        }
    }

    /// Weighted RMS residual.
    pub fn rms(&self) -> f64 {
        if self.wsum > 0.0 {
            (self.cost / self.wsum).sqrt()
        } else {
            0.0
        }
    }

    /// The damped Gauss–Newton step: `(A + λ diag A) dx = −g`.
    pub fn step(&self, n: usize, lambda: f64) -> [f64; M] {
        let mut rhs = [0.0; M];
        for i in 0..n {
            rhs[i] = -self.g[i];
        }
        solve_sym(&self.a, &rhs, n, lambda)
    }

    /// `dxᵀ A dx` (= |J dx|²_w, the predicted change of the residuals).
    pub fn quad(&self, dx: &[f64; M], n: usize) -> f64 {
        let mut s = 0.0;
        for i in 0..n {
            s += self.a[i][i] * dx[i] * dx[i];
            for j in i + 1..n {
                s += 2.0 * self.a[i][j] * dx[i] * dx[j];
            }
        }
        s
    }
}

/// Solves `(A + λ diag A) x = b` for symmetric positive semi-definite `A` (upper triangle of
/// `a[..n][..n]` read). Jacobi scaling makes the diagonal 1; a pivot that falls below 1e-12 marks
/// a (numerically) dependent variable, which gets 0, as does a variable with zero diagonal.
pub(crate) fn solve_sym<const M: usize>(a: &[[f64; M]; M], b: &[f64; M], n: usize, lambda: f64) -> [f64; M] {
    SymFactor::new(a, n, lambda).solve(b)
}

/// The factorisation behind [`solve_sym`], for solving several right-hand sides with one
/// matrix (the shared refit's per-segment blocks: the gradient and one column per shape
/// parameter).
pub(crate) struct SymFactor<const M: usize> {
    n: usize,
    /// Jacobi scaling (0 for a variable with zero diagonal).
    s: [f64; M],
    /// Lower Cholesky factor of the scaled, damped matrix.
    l: [[f64; M]; M],
    /// Variables with a pivot above 1e-12.
    live: [bool; M],
}

impl<const M: usize> SymFactor<M> {
    pub fn new(a: &[[f64; M]; M], n: usize, lambda: f64) -> Self {
        let mut dmax: f64 = 0.0;
        for i in 0..n {
            dmax = dmax.max(a[i][i]);
        }
        let mut s = [0.0; M];
        for i in 0..n {
            if a[i][i] > 1e-30 * dmax && a[i][i].is_finite() {
                s[i] = 1.0 / a[i][i].sqrt();
            }
        }
        let mut l = [[0.0; M]; M];
        let mut live = [false; M];
        for j in 0..n {
            if s[j] == 0.0 {
                continue;
            }
            let mut d = 1.0 + lambda;
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if !(d > 1e-12) {
                continue;
            }
            let dj = d.sqrt();
            l[j][j] = dj;
            live[j] = true;
            for i in j + 1..n {
                if s[i] == 0.0 {
                    continue;
                }
                let mut t = a[j][i] * s[i] * s[j];
                for k in 0..j {
                    t -= l[i][k] * l[j][k];
                }
                l[i][j] = t / dj;
            }
        }
        SymFactor { n, s, l, live }
    }

    pub fn solve(&self, b: &[f64; M]) -> [f64; M] {
        let (n, s, l, live) = (self.n, &self.s, &self.l, &self.live);
        let mut y = [0.0; M];
        for j in 0..n {
            if !live[j] {
                continue;
            }
            let mut t = b[j] * s[j];
            for k in 0..j {
                t -= l[j][k] * y[k];
            }
            y[j] = t / l[j][j];
        }
        let mut x = [0.0; M];
        for j in (0..n).rev() {
            if !live[j] {
                continue;
            }
            let mut t = y[j];
            for k in j + 1..n {
                t -= l[k][j] * x[k];
            }
            x[j] = t / l[j][j];
        }
        for j in 0..n {
            x[j] *= s[j];
        }
        x
    }
}

/// Damping of the convergence test's Gauss–Newton step (see [`minimize`]).
const TEST_DAMPING: f64 = 1e-9;

/// Stopping rules for [`minimize`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Config {
    /// Most evaluations (each is one pass over the samples).
    pub max_eval: usize,
    /// Stop once the undamped Gauss–Newton step could lower the RMS by at most
    /// `tol_abs + tol_rel · rms` (metres).
    pub tol_abs: f64,
    pub tol_rel: f64,
    /// Initial damping.
    pub lambda0: f64,
    /// `(evals, rms)`: give up once `evals` evaluations leave the RMS above `rms` (the cost
    /// only falls, so a trial that is this far off after that many passes is hopeless; a
    /// quarter of the solver's trial registrations would otherwise run to `max_eval`).
    pub give_up: Option<(usize, f64)>,
    /// Stop after an accepted step that lowered the RMS by at most this share of it (0: never).
    pub stall: f64,
}

/// Levenberg–Marquardt: `eval(x, bound)` linearises at a state (normal equations + cost), and
/// may give None instead once the cost it sums reaches `bound` (the step to `x` is rejected
/// then, whatever the rest of the sum; the first state is evaluated with an infinite bound);
/// `apply` adds a step (None if the result is invalid). Returns the best state and its
/// evaluation.
pub(crate) fn minimize<S: Copy, const M: usize>(
    x0: S,
    n: usize,
    cfg: &Config,
    mut eval: impl FnMut(&S, f64) -> Option<Normal<M>>,
    mut apply: impl FnMut(&S, &[f64; M]) -> Option<S>,
    blocked: impl Fn(&S, &[f64; M]) -> Option<usize>,
) -> (S, Normal<M>) {
    let mut x = x0;
    let mut cur = eval(&x, f64::INFINITY).expect("an evaluation stops only at a finite bound");
    let mut lambda = cfg.lambda0;
    let mut nu = 2.0;
    let mut evals = 1;
    // The damped step, with the variables that `blocked` reports frozen one by one.
    let solve = |cur: &Normal<M>, x: &S, lambda: f64| {
        let mut dx = cur.step(n, lambda);
        if let Some(mut j) = blocked(x, &dx) {
            let mut fz = *cur;
            while j < n && fz.a[j][j] != 0.0 {
                fz.a[j][j] = 0.0;
                dx = fz.step(n, lambda);
                match blocked(x, &dx) {
                    Some(k) => j = k,
                    None => break,
                }
            }
        }
        dx
    };
    // Reduction of the cost that the linear model promises for a step.
    let gain = |cur: &Normal<M>, dx: &[f64; M]| {
        let mut gdx = 0.0;
        for i in 0..n {
            gdx += cur.g[i] * dx[i];
        }
        -(2.0 * gdx + cur.quad(dx, n))
    };
    while evals < cfg.max_eval {
        if !(cur.cost > 1e-300) {
            break;
        }
        if let Some((after, rms)) = cfg.give_up {
            if evals >= after && cur.rms() > rms {
                break;
            }
        }
        // Converged when even a (nearly) undamped Gauss–Newton step cannot lower the RMS by
        // `tol`. The test step keeps a damping of 1e-9 on the Jacobi-scaled system: a
        // near-gauge direction (a noisy cylinder's turn about its own axis, whose pivot is small
        // but not zero) would otherwise get a step of 10⁵ rad whose predicted gain is lost to
        // rounding, and the fit would stop at its start.
        let tol = cfg.tol_abs + cfg.tol_rel * cur.rms();
        let best = (cur.cost - gain(&cur, &solve(&cur, &x, TEST_DAMPING)).max(0.0)).max(0.0);
        let w = cur.wsum.max(1e-300);
        if (cur.cost / w).sqrt() - (best / w).sqrt() <= tol {
            break;
        }
        let mut dx = solve(&cur, &x, lambda);
        // A step into an invalid region is halved (a few times) towards its boundary.
        let mut xn = apply(&x, &dx);
        for _ in 0..6 {
            if xn.is_some() {
                break;
            }
            dx.iter_mut().for_each(|v| *v *= 0.5);
            xn = apply(&x, &dx);
        }
        let pred_gain = gain(&cur, &dx);
        let next = xn.and_then(|xn| Some((xn, eval(&xn, cur.cost)?)));
        evals += 1;
        match next {
            Some((xn, new)) if new.cost < cur.cost && new.cost.is_finite() => {
                let rho = if pred_gain > 0.0 { (cur.cost - new.cost) / pred_gain } else { 1.0 };
                lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                lambda = lambda.max(1e-15);
                nu = 2.0;
                let stalled = cur.rms() - new.rms() <= cfg.stall * cur.rms();
                x = xn;
                cur = new;
                if stalled {
                    break;
                }
            }
            _ => {
                if lambda > 1e12 {
                    break;
                }
                lambda *= nu;
                nu *= 2.0;
            }
        }
    }
    (x, cur)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_spd_and_zeroes_gauge_directions() {
        let mut a = [[0.0; 4]; 4];
        let m = [[4.0, 1.0, 0.0, 0.0], [1.0, 3.0, 0.0, 0.5], [0.0, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 2.0]];
        for i in 0..4 {
            for j in i..4 {
                a[i][j] = m[i][j];
            }
        }
        let b = [1.0, 2.0, 0.0, -1.0];
        let x = solve_sym(&a, &b, 4, 0.0);
        assert_eq!(x[2], 0.0);
        for i in 0..4 {
            let r: f64 = (0..4).map(|j| m[i][j] * x[j]).sum::<f64>() - b[i];
            assert!(r.abs() < 1e-12, "{i} {r}");
        }
    }

    /// A bound: min (p − 2)² subject to p ≤ 1, with the active set.
    #[test]
    fn respects_an_active_bound() {
        let eval = |p: &[f64; 1], _: f64| {
            let mut ne = Normal::<1>::new();
            ne.add(&[1.0], 1, p[0] - 2.0, 1.0);
            ne.add(&[1.0], 1, 0.5 * (p[0] - 2.0), 1.0);
            Some(ne)
        };
        let cfg = Config { max_eval: 20, tol_abs: 1e-14, tol_rel: 1e-10, lambda0: 1e-3, give_up: None, stall: 0.0 };
        let (p, _) = minimize([0.0], 1, &cfg, eval, |p, d| Some([(p[0] + d[0]).min(1.0)]), |p, d| (p[0] >= 1.0 && d[0] > 0.0).then_some(0));
        assert_eq!(p[0], 1.0);
    }

    /// Fits y = p0 exp(p1 t) exactly.
    #[test]
    fn minimizes_a_small_problem() {
        let ts: Vec<f64> = (0..20).map(|i| i as f64 * 0.1).collect();
        let truth = [2.0, -0.7];
        let eval = |p: &[f64; 2], _: f64| {
            let mut ne = Normal::<2>::new();
            for &t in &ts {
                let e = (p[1] * t).exp();
                let r = p[0] * e - truth[0] * (truth[1] * t).exp();
                ne.add(&[e, p[0] * t * e], 2, r, 1.0);
            }
            Some(ne)
        };
        let cfg = Config { max_eval: 50, tol_abs: 1e-14, tol_rel: 1e-10, lambda0: 1e-3, give_up: None, stall: 0.0 };
        let (p, ne) = minimize([1.0, 0.0], 2, &cfg, eval, |p, d| Some([p[0] + d[0], p[1] + d[1]]), |_, _| None);
        assert!((p[0] - 2.0).abs() < 1e-9 && (p[1] + 0.7).abs() < 1e-9, "{p:?}");
        assert!(ne.rms() < 1e-9);
    }
}
