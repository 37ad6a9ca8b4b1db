//! The own-fit fallbacks of the depot's candidates: every segment whose own fit of a type is
//! acceptable but that no kept candidate of that type covers (it was merged into a neighbour in
//! signature space that does not fit it) makes a candidate of its own fit, in segment order,
//! unless an own fit taken before it covers it.
//!
//! Taken one by one this is sequential, yet most of it is independent: a candidate covers only
//! segments within the registration radius of its signature, so a segment's outcome depends
//! only on the earlier segments near it. Each round therefore registers (as one map stage)
//! every pending segment that lies farther than the radius from all the earlier segments still
//! pending, whether they run in this round or wait for a later one. Whatever the rounds, each
//! segment is judged against exactly the earlier own fits the sequential order would have taken,
//! so the candidates are those of the sequential order, on any number of threads or workers.

use crate::io::error::Error;
use crate::molds::signature_distance;
use crate::problem::Problem;

use super::candidates::Candidate;
use super::depot::DepotSettings;
use super::prepared::Prepared;
use super::stages::{CoverItem, Done, Job, Mapper};
use super::Progress;

/// Segments registered per type and round, per item run at once.
const ROUND_PER_WORKER: usize = 8;

/// Pending segments a round looks at per type (those near an earlier pending one wait): bounds
/// a round's pairwise signature checks.
const SCAN: usize = 256;

/// The own-fit fallback candidates of each type (`covered[ti][f]`: segment f is covered by a
/// kept candidate of type ti), in segment order; `curved(ti)` picks the types that have them.
/// Registered at `prep`'s share in map stages on `mapper`.
#[allow(clippy::too_many_arguments)]
pub async fn register(
    problem: &Problem,
    prep: &Prepared,
    covered: &[Vec<bool>],
    curved: &dyn Fn(usize) -> bool,
    trial_ok: f64,
    settings: &DepotSettings,
    progress: &mut dyn Progress,
    mapper: &dyn Mapper,
) -> Result<Vec<Vec<Candidate>>, Error> {
    let nt = prep.types.len();
    let n = prep.fits.len();
    let radius = settings.pair_radius * problem.divergence_tol();
    let apart = |ti: usize, a: usize, b: usize| signature_distance(&prep.fits[a].sigs[ti], &prep.fits[b].sigs[ti]) > radius * (1.0 + 1e-6);
    let own_fit = |ti: usize, f: usize| prep.fits[f].fits[ti].as_ref().expect("acceptable fit exists");
    let cap = ROUND_PER_WORKER * mapper.width();
    // Per type: whether each segment is settled (registered, covered, or without an acceptable
    // own fit), and the first one that is not.
    let mut settled: Vec<Vec<bool>> = (0..nt).map(|ti| (0..n).map(|f| !curved(ti) || covered[ti][f] || prep.fits[f].bad[ti] > 1.0).collect()).collect();
    let mut first = vec![0usize; nt];
    let mut own: Vec<Vec<(usize, Candidate)>> = vec![Vec::new(); nt];
    loop {
        let mut round: Vec<(usize, usize)> = Vec::new();
        for ti in 0..nt {
            while first[ti] < n && settled[ti][first[ti]] {
                first[ti] += 1;
            }
            // The pending segments seen so far this round, those that run in it included.
            let mut seen: Vec<usize> = Vec::new();
            let mut taken = 0;
            for (f, _) in settled[ti].iter().enumerate().skip(first[ti]).filter(|(_, s)| !**s) {
                if taken == cap || seen.len() == SCAN {
                    break;
                }
                if seen.iter().all(|&g| apart(ti, f, g)) {
                    round.push((ti, f));
                    taken += 1;
                }
                seen.push(f);
            }
        }
        if round.is_empty() {
            break;
        }
        if progress.cancelled() {
            return Err(Error::Cancelled);
        }
        let items = round.iter().map(|&(ti, f)| CoverItem { type_index: ti, shape: own_fit(ti, f).shape.clone(), sig: prep.fits[f].sigs[ti], anchor: prep.anchor(ti, f), pairs: None }).collect();
        let job = Job::Coverage { share: prep.tol.share, radius, max_pairs: settings.max_pairs, trial_ok, items };
        let Done::Coverage(round_covers) = mapper.map(problem, Some(prep), job, progress, (0.65, 0.7)).await? else { unreachable!("a coverage job returns coverages") };
        for ((ti, f), covers) in round.into_iter().zip(round_covers) {
            debug_assert!(!settled[ti][f], "no segment of a round covers another of it");
            settled[ti][f] = true;
            for (g, _, b) in &covers {
                // Covered: skipped, as the sequential order skips it.
                settled[ti][*g] |= *b <= 1.0;
            }
            if covers.iter().any(|(_, _, b)| *b <= 1.0) {
                own[ti].push((f, Candidate { shape: own_fit(ti, f).shape.clone(), type_index: ti, sig: prep.fits[f].sigs[ti], covers }));
            }
        }
    }
    Ok(own.into_iter().map(|mut o| {
        o.sort_by_key(|(f, _)| *f);
        o.into_iter().map(|(_, c)| c).collect()
    }).collect())
}
