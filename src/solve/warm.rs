//! Warm re-solves: what a solve keeps for the next solve of the same input, so that moving the
//! kink slider skips the local fits and the registrations (the bulk of a cold solve).
//!
//! Fits, signatures, coarse samples, reference normals and every registered (mold, segment)
//! motion depend on the samples, the mold types and the divergence and deviation thresholds,
//! not on the kink limits. A warm solve re-judges the kept fits and motions at the new limits,
//! runs the discrete step and one refit round (the cold solve's refits are kept as
//! candidates), and the guarantee. The result can differ from a cold solve at the same limits:
//! pairs a cold solve would register only because of the new limits (an own-fit candidate for
//! a segment that the old limits did not accept) are missing.

use crate::problem::Problem;

use super::candidates::Candidate;
use super::depot::Prepared;

/// What the kept data depend on: a problem with the same key differs at most in kink limits.
#[derive(Debug, Clone, PartialEq)]
struct Key {
    segments: usize,
    samples: usize,
    divergence: f64,
    deviation: f64,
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
            segments: problem.segments.len(),
            samples,
            divergence: problem.divergence_tol(),
            deviation: problem.deviation_tol(),
            types: problem.types.clone(),
            fingerprint: fp,
        }
    }
}

/// The state a solve leaves for a warm re-solve of the same input.
pub struct Warm {
    key: Key,
    pub(crate) prep: Prepared,
    pub(crate) registered: Vec<Candidate>,
}

impl Warm {
    pub(crate) fn new(problem: &Problem, prep: Prepared, registered: Vec<Candidate>) -> Warm {
        Warm { key: Key::of(problem), prep, registered }
    }

    /// Whether `problem` differs from the one this was made for at most in its kink limits.
    pub fn fits(&self, problem: &Problem) -> bool {
        self.key == Key::of(problem)
    }

    /// The kept fits re-judged at `problem`'s limits, and the kept registrations.
    pub(crate) fn take(self, problem: &Problem) -> (Prepared, Vec<Candidate>) {
        let share = self.prep.tol.share;
        (self.prep.with_share(problem, share), self.registered)
    }
}
