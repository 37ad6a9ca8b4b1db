//! The guarantee: after the last optimisation step every panel that still takes part in a
//! violation is re-chosen against its actual neighbours — the cheapest of its own acceptable
//! local fits (any type) with which none of its seams, interior or boundary samples violates,
//! else custom — until the paneling is valid.
//!
//! Judging the replacement against the neighbours as they stand (not against F with a share of
//! each threshold, as the cover does) is what stops cascades: where a custom panel (F's facets)
//! cannot meet an analytic neighbour planned against the smooth reference, that neighbour
//! takes the fit that does meet it instead of turning custom and passing the problem on.
//! Only the changed panels and their neighbours are re-checked between rounds.
//!
//! Its counterpart, [`downgrade`], runs on the valid result the other way: panels on molds of
//! their own move down to cheaper own fits wherever their neighbours as they stand allow it.

use crate::molds::{MoldType, Motion};
use crate::problem::Problem;
use crate::quality::metrics::panel_violates;
use crate::solution::{Mold, Panel, Paneling};

use super::depot::Prepared;

/// Rounds of re-choosing before the last resort (everything still in violation custom).
const ROUNDS: usize = 8 + MoldType::ALL.len();

/// Re-chooses violating panels until the paneling is valid (or only custom panels remain in
/// violation, which happens only where F itself kinks across an unmarked seam).
pub fn guarantee(problem: &Problem, prep: Option<&Prepared>, p: &mut Paneling) {
    let bad = (0..p.panels.len()).map(|i| panel_violates(problem, p, i)).collect();
    guarantee_from(problem, prep, p, bad);
}

/// [`guarantee`] of a paneling whose violating panels are known: `bad` is its evaluation's
/// [`Evaluation::bad_panels`](crate::quality::metrics::Evaluation::bad_panels), which
/// `panel_violates` agrees with panel for panel, so the guarantee's first check of every
/// panel is skipped (and a valid paneling is left as it is at once).
pub fn guarantee_from(problem: &Problem, prep: Option<&Prepared>, p: &mut Paneling, mut bad: Vec<bool>) {
    let n = p.panels.len();
    assert_eq!(bad.len(), n, "guarantee_from: one flag per panel");
    for _ in 0..ROUNDS {
        let mut changed = Vec::new();
        for i in 0..n {
            // A neighbour's change earlier in this round may have mended it.
            if !bad[i] || p.panel_kind(i) == MoldType::Custom || !panel_violates(problem, p, i) {
                continue;
            }
            rechoose(problem, prep, p, i);
            changed.push(i);
        }
        if changed.is_empty() {
            break;
        }
        p.compact();
        recheck(problem, p, &changed, &mut bad);
    }
    // Last resort: everything still in violation becomes custom, until nothing changes (custom
    // panels meet each other exactly, so this ends valid wherever F itself is smooth).
    loop {
        let changed: Vec<usize> = (0..n).filter(|&i| bad[i] && p.panel_kind(i) != MoldType::Custom).collect();
        if changed.is_empty() {
            break;
        }
        for &i in &changed {
            set_custom(p, i);
        }
        p.compact();
        recheck(problem, p, &changed, &mut bad);
    }
}

/// Panel `i` takes the cheapest of its segment's own acceptable fits (by mold + panel cost, ties
/// by type order) that does not violate against its current neighbours, else custom.
fn rechoose(problem: &Problem, prep: Option<&Prepared>, p: &mut Paneling, i: usize) {
    let seg = p.panels[i].segment;
    let taken = prep.is_some_and(|prep| take_own_fit(problem, prep, p, i, |ti, _| prep.fits[seg].bad[ti] <= 1.0));
    if !taken {
        set_custom(p, i);
    }
}

/// Panel `i` takes the cheapest of its segment's own fits (by mold + panel cost, ties by type
/// order) that `keep(type index, cost)` allows and with which it does not violate against its
/// current neighbours, on a mold of its own; true when one was taken (else `p` is unchanged).
fn take_own_fit(problem: &Problem, prep: &Prepared, p: &mut Paneling, i: usize, keep: impl Fn(usize, f64) -> bool) -> bool {
    let seg = p.panels[i].segment;
    let mut options: Vec<(f64, usize)> = (0..prep.types.len())
        .filter(|&ti| prep.fits[seg].fits[ti].is_some())
        .map(|ti| (problem.costs.own_mold(prep.types[ti].name()), ti))
        .filter(|&(c, ti)| keep(ti, c))
        .collect();
    options.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let before = p.panels[i].clone();
    for (_, ti) in options {
        let fit = prep.fits[seg].fits[ti].as_ref().expect("filtered");
        p.molds.push(Mold { shape: fit.shape.clone() });
        p.panels[i] = Panel { segment: seg, mold: p.molds.len() - 1, motion: fit.motion };
        if !panel_violates(problem, p, i) {
            return true;
        }
        p.molds.pop();
        p.panels[i] = before.clone();
    }
    false
}

/// The guarantee's counterpart, on a valid paneling: every panel on a mold of its own (custom
/// ones included) takes the cheapest own fit of its segment of a cheaper type with which none
/// of its samples violates against its neighbours as they stand, so the paneling stays valid.
/// The depot judges fits against a common seam reference at a share of each threshold (what
/// guarantees its seams); against the actual neighbours more of them pass: on `facade` with
/// cylinders only 2194.2 → 1903.8 (a k-means baseline made valid by the guarantee had reached
/// 2185.4, below the solver without this), `tower` 2889.2 → 2846.7. Returns whether a panel
/// moved (else only the molds' numbering may have changed, which no evaluation sees).
pub fn downgrade(problem: &Problem, prep: &Prepared, p: &mut Paneling) -> bool {
    let reuse = p.reuse();
    let mut moved = false;
    for i in 0..p.panels.len() {
        if reuse[p.panels[i].mold] == 1 {
            let now = problem.costs.own_mold(p.panel_kind(i).name());
            moved |= take_own_fit(problem, prep, p, i, |_, c| c < now - 1e-12);
        }
    }
    p.compact();
    moved
}

fn set_custom(p: &mut Paneling, i: usize) {
    p.molds.push(Mold::custom());
    p.panels[i].mold = p.molds.len() - 1;
    p.panels[i].motion = Motion::identity();
}

/// Re-checks the changed panels and their neighbours (no other panel's samples moved).
fn recheck(problem: &Problem, p: &Paneling, changed: &[usize], bad: &mut [bool]) {
    let mut touched = vec![false; bad.len()];
    for &i in changed {
        touched[i] = true;
        for j in problem.layout.neighbours(p.panels[i].segment) {
            touched[j] = true;
        }
    }
    for (i, t) in touched.iter().enumerate() {
        if *t {
            bad[i] = panel_violates(problem, p, i);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::molds::{register, Shape};
    use crate::quality::metrics::evaluate;
    use crate::solve::candidates::samples;

    /// A cylinder layout whose every segment is registered to one cylinder of radius `r`.
    fn on_one_cylinder(problem: &Problem, r: f64) -> Paneling {
        let shape = Shape::new(MoldType::Cylinder, &[r]);
        let panels = (0..problem.segments.len())
            .map(|f| Panel { segment: f, mold: 0, motion: register(&shape, &samples(problem, f), None).expect("registration").motion })
            .collect();
        Paneling { molds: vec![Mold { shape }], panels, offsets: problem.edges.iter().map(|e| vec![0.0; e.curve_points.len()]).collect(), curve_points: None }
    }

    #[test]
    fn the_guarantee_from_an_evaluation_equals_the_guarantee() {
        let mut project = crate::analytic::cylinder(8.0, 1.5, 8.0, 6, 3);
        project.thresholds.deviation_mm = 5.0;
        let problem = Problem::from_project(&project).unwrap();
        let mut seen = [false; 2];
        for r in [8.0, 8.6] {
            let p = on_one_cylinder(&problem, r);
            let ev = evaluate(&problem, &p);
            seen[ev.valid() as usize] = true;
            let (mut a, mut b) = (p.clone(), p.clone());
            guarantee(&problem, None, &mut a);
            guarantee_from(&problem, None, &mut b, ev.bad_panels.clone());
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "radius {r}");
            assert!(evaluate(&problem, &b).valid(), "radius {r}");
            if ev.valid() {
                assert_eq!(format!("{b:?}"), format!("{p:?}"), "a valid paneling is left as it is");
            } else {
                assert!(b.panels.iter().any(|q| q.mold != 0), "radius {r}: the violating panels were re-chosen");
            }
        }
        assert_eq!(seen, [true, true], "one valid and one violating paneling");
    }
}
