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

/// Greedy facility location followed by local search.
pub fn solve(inst: &Instance) -> Assignment {
    let ns = inst.fallback.len();
    let nc = inst.mold_cost.len();
    let mut cost: Vec<f64> = inst.fallback.to_vec();
    let mut choice: Vec<Option<Offer>> = vec![None; ns];
    let mut open = vec![false; nc];
    // Greedy with lazy gains: a candidate's gain only falls as segments get cheaper.
    let gain = |c: usize, cost: &[f64], open: &[bool]| -> f64 {
        let saving: f64 = inst.covers[c].iter().map(|(s, _)| (cost[*s] - inst.panel_cost[c]).max(0.0)).sum();
        saving - if open[c] { 0.0 } else { inst.mold_cost[c] }
    };
    let mut heap: Vec<(f64, usize)> = (0..nc).map(|c| (gain(c, &cost, &open), c)).collect();
    loop {
        // pick the best up-to-date gain (lazy: re-evaluate the top until it is fresh)
        heap.retain(|(g, _)| *g > 1e-12);
        if heap.is_empty() {
            break;
        }
        heap.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
        let (g_old, c) = *heap.last().expect("non-empty");
        let g = gain(c, &cost, &open);
        let next = heap.len().checked_sub(2).map(|i| heap[i].0).unwrap_or(f64::NEG_INFINITY);
        if g + 1e-12 < g_old && g < next {
            let last = heap.len() - 1;
            heap[last].0 = g;
            continue;
        }
        heap.pop();
        if g <= 1e-12 {
            continue;
        }
        open[c] = true;
        for (s, m) in &inst.covers[c] {
            if inst.panel_cost[c] < cost[*s] - 1e-12 {
                cost[*s] = inst.panel_cost[c];
                choice[*s] = Some(Offer { candidate: c, motion: *m });
            }
        }
    }
    let mut a = Assignment { choice };
    local_search(inst, &mut a);
    a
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
    for _round in 0..10 {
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
        if !improved {
            break;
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
