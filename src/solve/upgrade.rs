//! The guarantee: after the last optimisation step every panel that still takes part in a
//! violation moves up the type ladder — to its own mold of a costlier type whose local fit is
//! acceptable, and finally to custom — until the paneling is valid.

use crate::molds::MoldType;
use crate::problem::Problem;
use crate::quality::metrics::evaluate;
use crate::solution::{Mold, Panel, Paneling};

use super::depot::Prepared;

/// Upgrades violating panels until the evaluation is valid (or only custom panels remain in
/// violation, which happens only where F itself kinks across an unmarked seam).
pub fn guarantee(problem: &Problem, prep: Option<&Prepared>, p: &mut Paneling) {
    for _ in 0..(8 + MoldType::ALL.len()) {
        let ev = evaluate(problem, p);
        if ev.valid() {
            return;
        }
        let mut changed = false;
        for i in 0..p.panels.len() {
            if !ev.bad_panels[i] {
                continue;
            }
            let cur = p.panel_kind(i);
            if cur == MoldType::Custom {
                continue;
            }
            let seg = p.panels[i].segment;
            // The next costlier type whose own local fit is acceptable, else custom.
            let cur_cost = problem.costs.panel(cur.name()) + problem.costs.mold(cur.name());
            let mut best: Option<(f64, Panel, Mold)> = None;
            if let Some(prep) = prep {
                for (ti, t) in prep.types.iter().enumerate() {
                    let c = problem.costs.panel(t.name()) + problem.costs.mold(t.name());
                    if c <= cur_cost || prep.fits[seg].bad[ti] > 1.0 {
                        continue;
                    }
                    if best.as_ref().is_none_or(|b| c < b.0) {
                        let fit = prep.fits[seg].fits[ti].as_ref().expect("acceptable fit exists");
                        best = Some((c, Panel { segment: seg, mold: usize::MAX, motion: fit.motion }, Mold { shape: fit.shape.clone() }));
                    }
                }
            }
            let (panel, mold) = match best {
                Some((_, panel, mold)) => (panel, mold),
                None => (Panel { segment: seg, mold: usize::MAX, motion: crate::molds::Motion::identity() }, Mold::custom()),
            };
            p.molds.push(mold);
            p.panels[i] = Panel { mold: p.molds.len() - 1, ..panel };
            changed = true;
        }
        p.compact();
        if !changed {
            return;
        }
    }
    // Last resort: everything still in violation becomes custom, until nothing changes (custom
    // panels meet each other exactly, so this ends valid wherever F itself is smooth).
    loop {
        let ev = evaluate(problem, p);
        let mut changed = false;
        for i in 0..p.panels.len() {
            if ev.bad_panels[i] && p.panel_kind(i) != MoldType::Custom {
                p.molds.push(Mold::custom());
                p.panels[i].mold = p.molds.len() - 1;
                p.panels[i].motion = crate::molds::Motion::identity();
                changed = true;
            }
        }
        p.compact();
        if !changed {
            break;
        }
    }
}
