//! A coverage job of fewer items than the workers have chunks — an own-fit fallback round,
//! often of one or two candidates — split by pairs. Natively a registration maps its pairs on
//! rayon's threads (`candidates::coverage`); the page's workers share a job by items, so a
//! round of one candidate would run in one worker. [`split`] makes each item a few pieces,
//! each registering every n-th pair of the item's neighbour list (`SigIndex::near`), and
//! [`join`] puts each item's registrations back in the list's order. Every pair is registered
//! on its own, so the joined results are the unsplit job's, bit for bit.

use crate::io::error::Error;

use super::prepared::Prepared;
use super::stages::{Cover, CoverItem, Done, Job};

/// How one item of a split job was cut: into `count` pieces and, when more than one, the
/// segments of its neighbour list in the list's order, which [`join`] sorts its registrations
/// back into.
pub struct Pieces {
    count: usize,
    order: Vec<usize>,
}

/// `job` as about `want` pieces, with how each of its items was cut, when it is a coverage job
/// of fewer than `want` items (of unsplit pairs); None otherwise.
pub fn split(job: &Job, prep: &Prepared, want: usize) -> Option<(Job, Vec<Pieces>)> {
    let Job::Coverage { share, radius, max_pairs, trial_ok, items } = job else { return None };
    if items.is_empty() || items.len() >= want || items.iter().any(|c| c.pairs.is_some()) {
        return None;
    }
    let per = want.div_ceil(items.len());
    let mut pieces = Vec::with_capacity(items.len());
    let mut split = Vec::new();
    for c in items {
        let near = prep.index.near(c.type_index, &c.sig, *radius, *max_pairs);
        let p = per.min(near.len()).max(1);
        split.extend((0..p).map(|k| CoverItem { pairs: (p > 1).then_some((k as u32, p as u32)), ..c.clone() }));
        pieces.push(Pieces { count: p, order: if p > 1 { near.iter().map(|x| x.1).collect() } else { Vec::new() } });
    }
    Some((Job::Coverage { share: *share, radius: *radius, max_pairs: *max_pairs, trial_ok: *trial_ok, items: split }, pieces))
}

/// The results of the unsplit job from those of its [`split`] (`done`; `pieces` per item).
pub fn join(pieces: &[Pieces], done: Done) -> Result<Done, Error> {
    let Done::Coverage(parts) = done else {
        return Err(Error::Usage("a split coverage job came back with results of another stage".into()));
    };
    if parts.len() != pieces.iter().map(|p| p.count).sum::<usize>() {
        return Err(Error::Usage(format!("a split coverage job came back with {} pieces for {} items", parts.len(), pieces.len())));
    }
    let mut parts = parts.into_iter();
    let mut joined = Vec::with_capacity(pieces.len());
    for p in pieces {
        let mut covers: Vec<Cover> = parts.by_ref().take(p.count).flatten().collect();
        if p.count > 1 {
            // Piece k holds pairs k, k + count, …: back in the neighbour list's order (one
            // entry per segment).
            covers.sort_by_key(|(f, _, _)| p.order.iter().position(|g| g == f));
        }
        joined.push(covers);
    }
    Ok(Done::Coverage(joined))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Problem;
    use crate::solve::candidates::segment_fits;
    use crate::solve::prepared::enabled_types;

    /// A job of a few own fits registered whole and split into pieces (run as the page's
    /// workers run them: interleaved shards, merged back) gives the same registrations, bit for
    /// bit; a job of as many items as pieces is left whole.
    #[test]
    fn a_job_split_by_pairs_registers_what_it_registers_whole() {
        let problem = Problem::from_project(&crate::datasets::to_project::project("facade").unwrap()).unwrap();
        let types = enabled_types(&problem);
        let fits: Vec<_> = (0..problem.segments.len()).map(|f| segment_fits(&problem, &types, f)).collect();
        let settings = crate::solve::depot::DepotSettings::default();
        let share = settings.candidate_share;
        let prep = Prepared::assemble(&problem, types.clone(), fits.clone(), share);
        let items: Vec<CoverItem> = (0..types.len())
            .filter(|&ti| types[ti] != crate::molds::MoldType::Plane)
            .flat_map(|ti| fits.iter().enumerate().filter_map(move |(f, sf)| Some((ti, f, sf.fits[ti].as_ref()?, sf.sigs[ti]))).step_by(97).take(2))
            .map(|(ti, f, fit, sig)| CoverItem { type_index: ti, shape: fit.shape.clone(), sig, anchor: prep.anchor(ti, f), pairs: None })
            .take(3)
            .collect();
        assert_eq!(items.len(), 3);
        let radius = settings.pair_radius * problem.divergence_tol();
        let job = Job::Coverage { share, radius, max_pairs: settings.max_pairs, trial_ok: 1.0, items };
        let whole = job.run_range(&problem, Some(&prep), 0..job.len()).unwrap();
        let Done::Coverage(w) = &whole else { unreachable!() };
        assert!(w.iter().all(|c| c.len() > 2), "each candidate covers a few segments: {:?}", w.iter().map(Vec::len).collect::<Vec<_>>());
        for want in [4, 12] {
            let (pieces_job, pieces) = split(&job, &prep, want).expect("fewer items than pieces");
            assert!(pieces.iter().all(|p| p.count > 1) && pieces_job.len() >= want, "{:?}", pieces.iter().map(|p| p.count).collect::<Vec<_>>());
            let c = 5.min(pieces_job.len());
            let parts = (0..c).map(|k| {
                let s = pieces_job.shard(k, c);
                s.run_range(&problem, Some(&prep), 0..s.len()).unwrap()
            }).collect();
            let merged = Done::interleave(&pieces_job, parts).unwrap();
            let joined = join(&pieces, merged).unwrap();
            assert!(joined.encode() == whole.encode(), "split {want} ways: not the registrations of the whole job");
        }
        assert!(split(&job, &prep, 3).is_none());
    }
}
