//! Warm re-solves: what a solve keeps for the next solve of the same input, so that moving the
//! kink slider skips the local fits and the registrations (the bulk of a cold solve), and the
//! valid panelings known so far, so that relaxing a threshold never makes the result dearer.
//!
//! Fits, signatures, coarse samples, reference normals and every registered (mold, segment)
//! motion depend on the samples, the mold types and the divergence and deviation thresholds,
//! not on the kink limits. A warm solve re-judges the kept fits and motions at the new limits,
//! runs the discrete step and one refit round (the cold solve's refits are kept as
//! candidates), and the guarantee. Its own result can differ from a cold solve at the same
//! limits (pairs a cold solve would register only because of the new limits are missing), so
//! every known valid paneling solved at thresholds no looser than the new ones (any divergence
//! and deviation of the same model) is evaluated at the new thresholds, and the cheapest
//! valid one wins ([`Warm::cheapest`]): a warm solve never returns a paneling dearer than one
//! known valid at tighter-or-equal thresholds.

use crate::problem::Problem;
use crate::quality::metrics::{evaluate, Evaluation};
use crate::solution::Paneling;

use super::candidates::Candidate;
use super::depot::Prepared;
use super::rejudge::Rejudge;

/// How many known panelings a [`Warm`] keeps (the most recent).
pub const KNOWN_MAX: usize = 64;

/// What the kept data depend on: a problem with the same key differs at most in kink limits.
#[derive(Debug, Clone, PartialEq)]
struct Key {
    /// The model: layout, samples, types and geometry (any thresholds).
    model: ModelKey,
    divergence: f64,
    deviation: f64,
}

#[derive(Debug, Clone, PartialEq)]
struct ModelKey {
    segments: usize,
    samples: usize,
    edge_samples: usize,
    types: Vec<String>,
    /// Position-weighted sums of all segment samples and normals (the geometry itself).
    fingerprint: [f64; 6],
}

impl Key {
    fn of(problem: &Problem) -> Key {
        let mut fp = [0.0; 6];
        let mut samples = 0;
        for (f, s) in problem.segments.iter().enumerate() {
            for (i, (p, n)) in s.points.iter().zip(&s.normals).enumerate() {
                let w = 1.0 + ((f * 31 + i) % 97) as f64;
                fp[0] += w * p.x;
                fp[1] += w * p.y;
                fp[2] += w * p.z;
                fp[3] += w * n.x;
                fp[4] += w * n.y;
                fp[5] += w * n.z;
            }
            samples += s.points.len();
        }
        Key {
            model: ModelKey {
                segments: problem.segments.len(),
                samples,
                edge_samples: problem.edges.iter().map(|e| e.curve_points.len()).sum(),
                types: problem.types.clone(),
                fingerprint: fp,
            },
            divergence: problem.divergence_tol(),
            deviation: problem.deviation_tol(),
        }
    }
}

/// A valid paneling and the thresholds it was solved (and found valid) at.
#[derive(Debug, Clone)]
pub struct Known {
    pub kink_deg: f64,
    pub divergence_mm: f64,
    pub deviation_mm: f64,
    pub paneling: Paneling,
}

impl Known {
    /// Whether a paneling valid at these thresholds is a candidate at `problem`'s: none looser.
    fn no_looser_than(&self, problem: &Problem) -> bool {
        let t = &problem.thresholds;
        self.kink_deg <= t.kink_deg && self.divergence_mm <= t.divergence_mm && self.deviation_mm <= t.deviation_mm
    }
}

/// The state a solve leaves for a warm re-solve of the same input: its fits and registrations
/// (when it ran the solver) and the valid panelings known for the model.
pub struct Warm {
    key: Key,
    fits: Option<(Prepared, Vec<Candidate>, Rejudge)>,
    known: Vec<Known>,
}

impl Warm {
    pub(crate) fn new(problem: &Problem, prep: Prepared, registered: Vec<Candidate>, rejudge: Rejudge, known: Vec<Known>) -> Warm {
        Warm { key: Key::of(problem), fits: Some((prep, registered, rejudge)), known }
    }

    /// Only the known panelings of `warm` (its fits dropped): the next solve is cold but keeps
    /// them as candidates (`paneling sweep --cold`).
    pub fn forget_fits(warm: Option<Warm>) -> Option<Warm> {
        warm.map(|w| Warm { fits: None, ..w })
    }

    /// A state holding only `known` panelings of `problem`'s model (the page hands in those it
    /// kept, or a frontier's), for the next solve to take as candidates.
    pub fn with_known(problem: &Problem, known: Vec<Known>) -> Warm {
        let mut w = Warm { key: Key::of(problem), fits: None, known: Vec::new() };
        for k in known {
            w.remember(k);
        }
        w
    }

    /// Adds a known valid paneling (the oldest goes beyond [`KNOWN_MAX`]).
    pub fn remember(&mut self, k: Known) {
        self.known.push(k);
        if self.known.len() > KNOWN_MAX {
            self.known.remove(0);
        }
    }

    /// Whether `problem` differs from the one this was made for at most in its kink limits
    /// (and fits are kept).
    pub fn fits(&self, problem: &Problem) -> bool {
        self.fits.is_some() && self.key == Key::of(problem)
    }

    /// Splits a state for a solve of `problem`: the kept fits re-judged at its limits where
    /// they fit it, and the known panelings where the model is the same.
    pub(crate) fn split(warm: Option<Warm>, problem: &Problem) -> (Option<(Prepared, Vec<Candidate>, Rejudge)>, Vec<Known>) {
        let Some(w) = warm else { return (None, Vec::new()) };
        let key = Key::of(problem);
        if w.key.model != key.model {
            return (None, Vec::new());
        }
        let fits = if w.key == key {
            w.fits.map(|(prep, registered, rejudge)| {
                let share = prep.tol.share;
                (prep.with_share(problem, share), registered, rejudge)
            })
        } else {
            None
        };
        (fits, w.known)
    }

    /// The cheapest of `best` (when valid) and the `known` panelings no looser than `problem`'s
    /// thresholds that are valid at them (evaluated here); `best` when none is. `ev` is
    /// `best`'s evaluation where the solver has it (else it is evaluated here). Also returns
    /// the known entry taken, if one was, and the result's evaluation.
    pub(crate) fn cheapest<'a>(problem: &Problem, best: Paneling, ev: Option<Evaluation>, known: &'a [Known]) -> (Paneling, Option<&'a Known>, Evaluation) {
        let ev = ev.unwrap_or_else(|| evaluate(problem, &best));
        let valid = ev.valid();
        let best_cost = if valid { best.cost(problem) } else { f64::INFINITY };
        let mut order: Vec<(f64, usize)> = known
            .iter()
            .enumerate()
            .filter(|(_, k)| k.no_looser_than(problem) && k.paneling.panels.len() == best.panels.len())
            .map(|(i, k)| (k.paneling.cost(problem), i))
            .filter(|(c, _)| *c < best_cost - 1e-9)
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (_, i) in order {
            let k = evaluate(problem, &known[i].paneling);
            if k.valid() {
                return (known[i].paneling.clone(), Some(&known[i]), k);
            }
        }
        (best, None, ev)
    }
}

impl Known {
    /// `paneling` as known at `problem`'s thresholds.
    pub fn at(problem: &Problem, paneling: Paneling) -> Known {
        let t = &problem.thresholds;
        Known { kink_deg: t.kink_deg, divergence_mm: t.divergence_mm, deviation_mm: t.deviation_mm, paneling }
    }
}
