//! Which chunk the page's solving worker takes back from its helpers once it has run out of
//! chunks of its own (`web::schedule`, which holds what each helper was sent, in the order
//! sent: the order a helper runs them in).
//!
//! A helper tells the solving worker when it starts a chunk, and that message can take a while
//! to arrive: between the page's workers, with both cores busy, some took 5–10 ms. A chunk
//! taken back that the helper has in fact started runs twice — once here, once there, on the
//! same cores — and gains nothing. So the chunk a helper would start next while it runs
//! nothing known (its *head*) stays with it for [`GRACE_S`] after it was sent: its start is
//! likely on the way. Any chunk behind another in a helper's queue, the head of a helper known
//! to be busy otherwise (assembling the fits it was just sent), and a head older than that (a
//! helper late for another reason) can be taken back at once. Of those, the one
//! with the lowest index goes: helpers run their share from the back, so that is the chunk the
//! helper holding it would reach last.

/// Whether a helper has started a chunk it holds (as far as the solving worker knows).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum State {
    Sent,
    Started,
}

/// A chunk a helper holds: its index in the job, whether it started, the number of the port it
/// went out on, and when it was sent (seconds on the solving worker's clock).
#[derive(Clone, Copy, Debug)]
pub struct Held {
    pub chunk: usize,
    pub state: State,
    pub port: u32,
    pub sent_at: f64,
}

/// How long a helper's head chunk is left to it after it was sent (see the module doc).
pub const GRACE_S: f64 = 0.02;

/// What the solving worker does once it has no chunk of its own left.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum TakeBack {
    /// Takes back `held[helper][at]`.
    Chunk { helper: usize, at: usize },
    /// Waits for an arrival, until this time at most (a head's grace runs out then).
    WaitUntil(f64),
    /// Waits for an arrival: every chunk a helper holds has started.
    Wait,
}

/// The choice at time `now`, over what each helper holds (`held[h]`, in the order sent);
/// `assembling[h]`: helper h was sent fits it is still assembling (it starts nothing before).
pub fn choose(held: &[Vec<Held>], assembling: &[bool], now: f64) -> TakeBack {
    let mut best: Option<(usize, usize, usize)> = None;
    let mut due: Option<f64> = None;
    for (h, list) in held.iter().enumerate() {
        let busy = assembling.get(h).copied().unwrap_or(false) || list.iter().any(|x| x.state == State::Started);
        for (i, (at, x)) in list.iter().enumerate().filter(|(_, x)| x.state == State::Sent).enumerate() {
            let head = i == 0 && !busy;
            if head && now - x.sent_at < GRACE_S {
                let t = x.sent_at + GRACE_S;
                due = Some(due.map_or(t, |d| d.min(t)));
                continue;
            }
            if best.is_none_or(|b| x.chunk < b.0) {
                best = Some((x.chunk, h, at));
            }
        }
    }
    match (best, due) {
        (Some((_, helper, at)), _) => TakeBack::Chunk { helper, at },
        (None, Some(t)) => TakeBack::WaitUntil(t),
        (None, None) => TakeBack::Wait,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn held(chunk: usize, state: State, sent_at: f64) -> Held {
        Held { chunk, state, port: 1, sent_at }
    }

    #[test]
    fn an_idle_helpers_next_chunk_stays_with_it_for_the_grace() {
        // A fallback round: one chunk each, the helper's sent just now and not yet reported.
        let h = vec![vec![held(1, State::Sent, 1.0)]];
        assert_eq!(choose(&h, &[], 1.0 + GRACE_S / 2.0), TakeBack::WaitUntil(1.0 + GRACE_S));
        // Once the grace has passed the helper is late: the chunk comes back.
        assert_eq!(choose(&h, &[], 1.0 + 2.0 * GRACE_S), TakeBack::Chunk { helper: 0, at: 0 });
    }

    #[test]
    fn a_chunk_behind_another_comes_back_at_once_lowest_index_first() {
        // The opening deal of a large job: the helper runs 11, 10, 9 … in that order.
        let h = vec![vec![held(11, State::Sent, 0.0), held(10, State::Sent, 0.0), held(9, State::Sent, 0.0)]];
        assert_eq!(choose(&h, &[], 0.001), TakeBack::Chunk { helper: 0, at: 2 });
        // A helper running a chunk: its next one is behind it, so it can come back too.
        let h = vec![vec![held(11, State::Started, 0.0), held(10, State::Sent, 0.0)]];
        assert_eq!(choose(&h, &[], 0.001), TakeBack::Chunk { helper: 0, at: 1 });
    }

    #[test]
    fn a_helper_assembling_its_fits_gives_its_next_chunk_back_at_once() {
        let h = vec![vec![held(1, State::Sent, 1.0)], vec![held(2, State::Sent, 1.0)]];
        assert_eq!(choose(&h, &[false, true], 1.001), TakeBack::Chunk { helper: 1, at: 0 });
        assert_eq!(choose(&h, &[false, false], 1.001), TakeBack::WaitUntil(1.0 + GRACE_S));
    }

    #[test]
    fn started_chunks_are_never_taken_back() {
        let h = vec![vec![held(3, State::Started, 0.0)], vec![]];
        assert_eq!(choose(&h, &[], 10.0), TakeBack::Wait);
        assert_eq!(choose(&[], &[], 10.0), TakeBack::Wait);
    }

    #[test]
    fn the_earliest_grace_bounds_the_wait_and_any_helper_can_give_one_back() {
        let h = vec![vec![held(5, State::Sent, 2.0)], vec![held(4, State::Sent, 1.995)]];
        assert_eq!(choose(&h, &[], 2.001), TakeBack::WaitUntil(1.995 + GRACE_S));
        let h = vec![vec![held(5, State::Sent, 2.0)], vec![held(6, State::Started, 1.9), held(4, State::Sent, 1.9)]];
        assert_eq!(choose(&h, &[], 2.001), TakeBack::Chunk { helper: 1, at: 1 });
    }
}
