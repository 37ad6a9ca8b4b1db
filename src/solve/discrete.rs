//! The discrete step: choose the mold depot and assign each segment to a mold (or custom) to
//! minimise Σ mold cost + Σ panel cost, each segment only onto molds that cover it.
//!
//! This is an uncapacitated facility-location problem (set cover with per-element costs). We
//! use the greedy rule — open the candidate with the largest net saving, again and again — and
//! then local search that closes molds whose panels are cheaper elsewhere. Greedy is within a
//! logarithmic factor of optimal; on small instances the tests compare it with the exact ILP.

use crate::molds::Motion;

/// One choice a segment can make.
#[derive(Debug, Clone, Copy)]
pub struct Offer {
    pub candidate: usize,
    pub motion: Motion,
}

/// The instance: per candidate its mold cost, its panel cost and the segments it covers; each
/// segment can always fall back to `fallback[s]` (custom).
pub struct Instance<'a> {
    pub mold_cost: &'a [f64],
    pub panel_cost: &'a [f64],
    pub covers: &'a [Vec<(usize, Motion)>],
    pub fallback: &'a [f64],
}

/// The chosen assignment: per segment Some(offer) or None (fallback).
#[derive(Debug, Clone)]
pub struct Assignment {
    pub choice: Vec<Option<Offer>>,
}

impl Instance<'_> {
    pub fn cost(&self, a: &Assignment) -> f64 {
        let mut open = vec![false; self.mold_cost.len()];
        let mut total = 0.0;
        for (s, c) in a.choice.iter().enumerate() {
            match c {
                Some(o) => {
                    total += self.panel_cost[o.candidate];
                    open[o.candidate] = true;
                }
                None => total += self.fallback[s],
            }
        }
        total + open.iter().zip(self.mold_cost).filter(|(o, _)| **o).map(|(_, c)| c).sum::<f64>()
    }
}

/// Instances up to this many (segments × candidates) also get the open and swap moves.
const SEARCH_LIMIT: usize = 60_000;

/// Number of restarts of the greedy, each forced to open one of the best first choices.
const RESTARTS: usize = 8;

/// Greedy facility location followed by local search, restarted from the best few first
/// choices (greedy's classic failure is a good-looking first mold that blocks a better pair).
/// The plain run and the restarts are independent: they run side by side (`par`, in order) and
/// the first of the cheapest is kept, as in one run after another.
pub fn solve(inst: &Instance) -> Assignment {
    let nc = inst.mold_cost.len();
    let cost0 = inst.fallback.to_vec();
    let open0 = vec![false; nc];
    let mut first: Vec<(f64, usize)> = (0..nc).map(|c| (gain(inst, c, &cost0, &open0), c)).filter(|g| g.0 > 0.0).collect();
    first.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let starts: Vec<Option<usize>> = std::iter::once(None).chain(first.iter().take(RESTARTS).map(|f| Some(f.1))).collect();
    let runs = crate::par::map(&starts, |&start| {
        let mut a = greedy(inst, start);
        local_search(inst, &mut a);
        let cost = inst.cost(&a);
        (a, cost)
    });
    let mut runs = runs.into_iter();
    let (mut best, mut best_cost) = runs.next().expect("the plain run");
    for (a, cost) in runs {
        if cost < best_cost - 1e-9 {
            best = a;
            best_cost = cost;
        }
    }
    best
}

/// A candidate's (possibly stale) gain in the greedy's heap: the largest gain first, the
/// smallest index among equal gains.
#[derive(Clone, Copy, PartialEq)]
struct Entry(f64, usize);
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0).then(o.1.cmp(&self.1))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

/// Net saving of opening candidate `c` given the segments' current costs.
fn gain(inst: &Instance, c: usize, cost: &[f64], open: &[bool]) -> f64 {
    let saving: f64 = inst.covers[c].iter().map(|(s, _)| (cost[*s] - inst.panel_cost[c]).max(0.0)).sum();
    saving - if open[c] { 0.0 } else { inst.mold_cost[c] }
}

/// The greedy rule: open the candidate with the largest net saving until none saves;
/// `first`, when given, is opened before anything else.
fn greedy(inst: &Instance, first: Option<usize>) -> Assignment {
    let ns = inst.fallback.len();
    let nc = inst.mold_cost.len();
    let mut cost: Vec<f64> = inst.fallback.to_vec();
    let mut choice: Vec<Option<Offer>> = vec![None; ns];
    let mut open = vec![false; nc];
    let take = |c: usize, cost: &mut [f64], open: &mut [bool], choice: &mut [Option<Offer>]| {
        open[c] = true;
        for (s, m) in &inst.covers[c] {
            if inst.panel_cost[c] < cost[*s] - 1e-12 {
                cost[*s] = inst.panel_cost[c];
                choice[*s] = Some(Offer { candidate: c, motion: *m });
            }
        }
    };
    if let Some(c) = first {
        take(c, &mut cost, &mut open, &mut choice);
    }
    // Greedy with lazy gains: a candidate's gain only falls as segments get cheaper, so the
    // top of the heap is re-evaluated until it is fresh (entries of no gain drop out).
    let mut heap: std::collections::BinaryHeap<Entry> = (0..nc).map(|c| Entry(gain(inst, c, &cost, &open), c)).filter(|e| e.0 > 1e-12).collect();
    while let Some(Entry(g_old, c)) = heap.pop() {
        let g = gain(inst, c, &cost, &open);
        let next = heap.peek().map_or(f64::NEG_INFINITY, |e| e.0);
        if g + 1e-12 < g_old && g < next {
            if g > 1e-12 {
                heap.push(Entry(g, c));
            }
            continue;
        }
        if g <= 1e-12 {
            continue;
        }
        take(c, &mut cost, &mut open, &mut choice);
    }
    Assignment { choice }
}

/// For each segment, its cheapest option among open candidates (excluding `skip`).
fn best_open(inst: &Instance, by_seg: &[Vec<(usize, usize)>], open: &[bool], s: usize, skip: usize) -> (f64, Option<Offer>) {
    let mut best = (inst.fallback[s], None);
    for &(c, k) in &by_seg[s] {
        if c != skip && open[c] && inst.panel_cost[c] < best.0 {
            best = (inst.panel_cost[c], Some(Offer { candidate: c, motion: inst.covers[c][k].1 }));
        }
    }
    best
}

/// Close molds whose panels are cheaper elsewhere; move panels to cheaper open molds.
pub fn local_search(inst: &Instance, a: &mut Assignment) {
    let ns = inst.fallback.len();
    let nc = inst.mold_cost.len();
    let mut by_seg: Vec<Vec<(usize, usize)>> = vec![Vec::new(); ns];
    for c in 0..nc {
        for (k, (s, _)) in inst.covers[c].iter().enumerate() {
            by_seg[*s].push((c, k));
        }
    }
    for _round in 0..100 {
        let mut improved = false;
        let mut open = vec![false; nc];
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); nc];
        for (s, c) in a.choice.iter().enumerate() {
            if let Some(o) = c {
                open[o.candidate] = true;
                members[o.candidate].push(s);
            }
        }
        // Move each panel to its cheapest open option.
        for s in 0..ns {
            let cur = a.choice[s].map(|o| inst.panel_cost[o.candidate]).unwrap_or(inst.fallback[s]);
            let (c, o) = best_open(inst, &by_seg, &open, s, usize::MAX);
            if c < cur - 1e-12 {
                a.choice[s] = o;
                improved = true;
            }
        }
        // Try closing each open mold, smallest first.
        let mut order: Vec<usize> = (0..nc).filter(|&c| open[c]).collect();
        order.sort_by_key(|&c| (members[c].len(), c));
        for c in order {
            let ms: Vec<usize> = a.choice.iter().enumerate().filter(|(_, o)| o.map(|o| o.candidate) == Some(c)).map(|(s, _)| s).collect();
            let mut delta = -inst.mold_cost[c];
            let mut moves = Vec::with_capacity(ms.len());
            for &s in &ms {
                let (alt, o) = best_open(inst, &by_seg, &open, s, c);
                delta += alt - inst.panel_cost[c];
                moves.push((s, o));
            }
            if delta < -1e-12 {
                open[c] = false;
                for (s, o) in moves {
                    a.choice[s] = o;
                }
                improved = true;
            }
        }
        // The moves below cost O(candidates × segments) per round: for small instances only.
        if ns * nc > SEARCH_LIMIT {
            if !improved {
                break;
            }
            continue;
        }
        // Open a closed candidate (its segments move where it is cheaper), then close what
        // that leaves nearly empty: kept when the total falls.
        let before = inst.cost(a);
        let mut open = vec![false; nc];
        for o in a.choice.iter().flatten() {
            open[o.candidate] = true;
        }
        for c in 0..nc {
            if open[c] {
                continue;
            }
            let mut trial = a.clone();
            for (s, m) in &inst.covers[c] {
                let cur = trial.choice[*s].map(|o| inst.panel_cost[o.candidate]).unwrap_or(inst.fallback[*s]);
                if inst.panel_cost[c] < cur - 1e-12 {
                    trial.choice[*s] = Some(Offer { candidate: c, motion: *m });
                }
            }
            let mut topen = open.clone();
            topen[c] = true;
            close_pass(inst, &by_seg, &mut trial, &mut topen);
            if inst.cost(&trial) < before - 1e-9 {
                *a = trial;
                improved = true;
                break;
            }
        }
        if !improved {
            // Swap: close an open mold and open a candidate that covers one of its panels.
            'swap: for m in (0..nc).filter(|&m| open[m]) {
                let members: Vec<usize> = a.choice.iter().enumerate().filter(|(_, o)| o.map(|o| o.candidate) == Some(m)).map(|(s, _)| s).collect();
                let mut tried = vec![false; nc];
                for &s in &members {
                    for &(c, _) in &by_seg[s] {
                        if open[c] || tried[c] {
                            continue;
                        }
                        tried[c] = true;
                        let mut trial = a.clone();
                        let mut topen = open.clone();
                        topen[m] = false;
                        topen[c] = true;
                        for t in 0..ns {
                            let (_, o) = best_open(inst, &by_seg, &topen, t, usize::MAX);
                            let cur_c = trial.choice[t].map(|o| o.candidate);
                            if cur_c == Some(m) || o.is_some_and(|o| inst.panel_cost[o.candidate] < cur_c.map(|x| inst.panel_cost[x]).unwrap_or(inst.fallback[t])) {
                                trial.choice[t] = o;
                            }
                        }
                        close_pass(inst, &by_seg, &mut trial, &mut topen);
                        if inst.cost(&trial) < before - 1e-9 {
                            *a = trial;
                            improved = true;
                            break 'swap;
                        }
                    }
                }
            }
        }
        if !improved {
            break;
        }
    }
}

/// Closes each open candidate whose panels are cheaper elsewhere (smallest first).
fn close_pass(inst: &Instance, by_seg: &[Vec<(usize, usize)>], a: &mut Assignment, open: &mut [bool]) {
    let nc = inst.mold_cost.len();
    let mut count = vec![0usize; nc];
    for o in a.choice.iter().flatten() {
        count[o.candidate] += 1;
    }
    let mut order: Vec<usize> = (0..nc).filter(|&c| open[c]).collect();
    order.sort_by_key(|&c| (count[c], c));
    for c in order {
        let ms: Vec<usize> = a.choice.iter().enumerate().filter(|(_, o)| o.map(|o| o.candidate) == Some(c)).map(|(s, _)| s).collect();
        let mut delta = -inst.mold_cost[c];
        let mut moves = Vec::with_capacity(ms.len());
        for &s in &ms {
            let (alt, o) = best_open(inst, by_seg, open, s, c);
            delta += alt - inst.panel_cost[c];
            moves.push((s, o));
        }
        if delta < -1e-12 || ms.is_empty() {
            open[c] = false;
            for (s, o) in moves {
                a.choice[s] = o;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greedy_opens_the_shared_mold() {
        // 4 segments; candidate 0 covers all at mold 5 + panel 1; candidate 1 covers {0} at 1 + 1.
        let m = Motion::identity();
        let covers = vec![(0..4).map(|s| (s, m)).collect(), vec![(0, m)]];
        let inst = Instance { mold_cost: &[5.0, 1.0], panel_cost: &[1.0, 1.0], covers: &covers, fallback: &[11.0; 4] };
        let a = solve(&inst);
        assert!((inst.cost(&a) - 9.0).abs() < 1e-12);
        assert!(a.choice.iter().all(|c| c.map(|o| o.candidate) == Some(0)));
    }
}
