//! The solver's map stages: work that is independent per item — every segment's local fits,
//! every candidate mold's coverage registrations, every shared-refit trial, the first judging
//! of registrations at a threshold share — and needs only
//! the problem, the prepared fits at a threshold share and the item itself. A [`Job`] holds a
//! stage's items; a [`Mapper`] runs it and returns the results in item order. [`Local`] maps
//! the items on this process's threads (`par`: rayon natively, sequential in wasm); the page's
//! mapper (`web::shards`) sends interleaved shards of the items to its other workers, each
//! holding the same problem and fits, and merges them back in item order. A job's result is
//! the same whoever runs it, so a solve is identical with any number of threads or workers.
//!
//! Jobs, their fits and results travel between workers as postcard bytes ([`Shard`],
//! [`Context`], [`Done`]): f64s as their raw bits, so nothing is rounded on the way.

use std::future::Future;
use std::ops::Range;
use std::pin::Pin;

use serde::{Deserialize, Serialize};

use crate::io::error::Error;
use crate::molds::{LocalFrame, MoldType, Motion, Shape};
use crate::problem::Problem;

use super::candidates::{coverage, segment_fits, Candidate, SegmentFits};
use super::prepared::Prepared;
use super::rejudge::{judge_piece, JudgeItem, Judged};
use super::Progress;

/// A candidate mold to register: its type index, shape, signature and the anchor frame its
/// trial placements start from (see [`coverage`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CoverItem {
    pub type_index: usize,
    pub shape: Shape,
    pub sig: [f64; 6],
    pub anchor: Option<LocalFrame>,
    /// `Some((k, n))`: only the pairs k, k + n, … of its neighbour list (a piece of an item
    /// split by [`super::pairs::split`]); None: every pair.
    pub pairs: Option<(u32, u32)>,
}

/// A shared-refit trial: a mold (its shape and type index) refitted over a group of segments
/// placed by their motions, to convergence when `fine` (see `depot::refit_trial`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RefitItem {
    pub shape: Shape,
    pub type_index: usize,
    pub group: Vec<(usize, Motion)>,
    pub fine: bool,
}

/// (segment, motion, badness): one registration of a candidate.
pub type Cover = (usize, Motion, f64);

/// One map stage's items and the parameters every item shares.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Job {
    /// The local fits of `types` to each of `segments`.
    Fits { types: Vec<MoldType>, segments: Vec<usize> },
    /// The registrations of each candidate, judged at the fits prepared at `share`.
    Coverage { share: f64, radius: f64, max_pairs: usize, trial_ok: f64, items: Vec<CoverItem> },
    /// Each trial refitted and registered at the fits prepared at `share`.
    Refit { share: f64, radius: f64, max_pairs: usize, items: Vec<RefitItem> },
    /// Pieces of registered candidates judged at the sites prepared at `share` (`rejudge`).
    Judge { share: f64, items: Vec<JudgeItem> },
}

/// A job's results, in item order.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Done {
    Fits(Vec<SegmentFits>),
    Coverage(Vec<Vec<Cover>>),
    Refit(Vec<Option<Candidate>>),
    Judge(Vec<Judged>),
}

impl Job {
    pub fn len(&self) -> usize {
        match self {
            Job::Fits { segments, .. } => segments.len(),
            Job::Coverage { items, .. } => items.len(),
            Job::Refit { items, .. } => items.len(),
            Job::Judge { items, .. } => items.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The stage's name in progress reports and the report's `seconds`.
    pub fn stage(&self) -> &'static str {
        match self {
            Job::Fits { .. } => "fit",
            Job::Coverage { .. } => "register",
            Job::Refit { .. } => "refit",
            Job::Judge { .. } => "judge",
        }
    }

    /// The threshold share of the prepared fits this job is judged at (none for the fits).
    pub fn share(&self) -> Option<f64> {
        match self {
            Job::Fits { .. } => None,
            Job::Coverage { share, .. } | Job::Refit { share, .. } | Job::Judge { share, .. } => Some(*share),
        }
    }

    /// Items per thread between two progress reports (and cancellation checks) of [`Local`]:
    /// each chunk ends in a barrier where the threads wait for the slowest item, so chunks are
    /// long; a round's refit trials (a few dozen, some far longer than others) go as one.
    fn chunk(&self) -> usize {
        match self {
            Job::Fits { .. } => 64,
            Job::Coverage { .. } => 32,
            Job::Refit { items, .. } => items.len().max(1),
            Job::Judge { .. } => 8,
        }
    }

    /// The items `k`, `k + n`, `k + 2n`, … (shard `k` of `n`): interleaved, so that items of
    /// different cost spread evenly over the shards; [`Done::interleave`] puts them back.
    pub fn shard(&self, k: usize, n: usize) -> Job {
        let pick = |len: usize| (k..len).step_by(n.max(1));
        match self {
            Job::Fits { types, segments } => Job::Fits { types: types.clone(), segments: pick(segments.len()).map(|i| segments[i]).collect() },
            Job::Coverage { share, radius, max_pairs, trial_ok, items } => Job::Coverage {
                share: *share, radius: *radius, max_pairs: *max_pairs, trial_ok: *trial_ok,
                items: pick(items.len()).map(|i| items[i].clone()).collect(),
            },
            Job::Refit { share, radius, max_pairs, items } => Job::Refit {
                share: *share, radius: *radius, max_pairs: *max_pairs,
                items: pick(items.len()).map(|i| items[i].clone()).collect(),
            },
            Job::Judge { share, items } => Job::Judge { share: *share, items: pick(items.len()).map(|i| items[i].clone()).collect() },
        }
    }

    /// Runs items `range` (mapped on `par`'s threads). `prep`: the fits prepared at
    /// [`Job::share`] (None for the fits).
    pub fn run_range(&self, problem: &Problem, prep: Option<&Prepared>, range: Range<usize>) -> Result<Done, Error> {
        let need = || prep.ok_or_else(|| Error::Usage(format!("the {} stage needs the prepared fits", self.stage())));
        Ok(match self {
            Job::Fits { types, segments } => Done::Fits(crate::par::map_range(range, |i| segment_fits(problem, types, segments[i]))),
            Job::Coverage { radius, max_pairs, trial_ok, items, .. } => {
                let prep = need()?;
                Done::Coverage(crate::par::map_range(range, |i| {
                    let c = &items[i];
                    coverage(problem, &prep.fits, &prep.sites, &prep.tol, c.type_index, &c.shape, &c.sig, c.anchor.as_ref(), *radius, *max_pairs, &prep.coarse, &prep.index, *trial_ok, c.pairs.map(|(k, n)| (k as usize, n as usize)))
                }))
            }
            Job::Refit { radius, max_pairs, items, .. } => {
                let prep = need()?;
                Done::Refit(crate::par::map_range(range, |i| super::depot::refit_trial(problem, prep, *radius, *max_pairs, &items[i])))
            }
            Job::Judge { items, .. } => {
                let prep = need()?;
                Done::Judge(crate::par::map_range(range, |i| judge_piece(problem, prep, &items[i])))
            }
        })
    }

    /// Runs every item in chunks of [`Job::chunk`] per thread, reporting progress over `span`
    /// and checking for cancellation between chunks.
    pub fn run_chunked(&self, problem: &Problem, prep: Option<&Prepared>, progress: &mut dyn Progress, (from, to): (f64, f64)) -> Result<Done, Error> {
        let n = self.len();
        let chunk = self.chunk() * crate::par::threads();
        let mut parts = Vec::with_capacity(n.div_ceil(chunk));
        for start in (0..n).step_by(chunk) {
            if progress.cancelled() {
                return Err(Error::Cancelled);
            }
            progress.report(self.stage(), from + (to - from) * start as f64 / n as f64);
            parts.push(self.run_range(problem, prep, start..(start + chunk).min(n))?);
        }
        Done::concat(self, parts)
    }

}

impl Done {
    pub fn len(&self) -> usize {
        match self {
            Done::Fits(v) => v.len(),
            Done::Coverage(v) => v.len(),
            Done::Refit(v) => v.len(),
            Done::Judge(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Parts of `job`'s results, one after the other.
    pub fn concat(job: &Job, parts: Vec<Done>) -> Result<Done, Error> {
        Self::merge(job, parts, |lens, _| lens.iter().enumerate().flat_map(|(p, &l)| (0..l).map(move |i| (p, i))).collect())
    }

    /// `parts[k]` the results of [`Job::shard`]`(k, n)`: the results in item order.
    pub fn interleave(job: &Job, parts: Vec<Done>) -> Result<Done, Error> {
        let n = parts.len();
        Self::merge(job, parts, move |_, len| (0..len).map(|i| (i % n, i / n)).collect())
    }

    /// Puts `parts` together in the order `at` gives ((part, index in part) for each item),
    /// checking that each part is of `job`'s kind and that the lengths add up.
    fn merge(job: &Job, parts: Vec<Done>, at: impl FnOnce(&[usize], usize) -> Vec<(usize, usize)>) -> Result<Done, Error> {
        let len = job.len();
        let lens: Vec<usize> = parts.iter().map(Done::len).collect();
        if lens.iter().sum::<usize>() != len {
            return Err(Error::Usage(format!("the {} stage came back with {} results for {len} items", job.stage(), lens.iter().sum::<usize>())));
        }
        let order = at(&lens, len);
        fn pick<T>(parts: Vec<Vec<T>>, order: &[(usize, usize)]) -> Vec<T> {
            let mut its: Vec<std::vec::IntoIter<T>> = parts.into_iter().map(Vec::into_iter).collect();
            // Each part is consumed in order, so the next item of part p is at its front.
            order.iter().map(|&(p, _)| its[p].next().expect("lengths checked")).collect()
        }
        let wrong = || Error::Usage(format!("the {} stage came back with results of another stage", job.stage()));
        macro_rules! gather {
            ($variant:ident) => {{
                let mut vs = Vec::with_capacity(parts.len());
                for p in parts {
                    match p {
                        Done::$variant(v) => vs.push(v),
                        _ => return Err(wrong()),
                    }
                }
                Done::$variant(pick(vs, &order))
            }};
        }
        Ok(match job {
            Job::Fits { .. } => gather!(Fits),
            Job::Coverage { .. } => gather!(Coverage),
            Job::Refit { .. } => gather!(Refit),
            Job::Judge { .. } => gather!(Judge),
        })
    }

    pub fn encode(&self) -> Vec<u8> {
        postcard::to_allocvec(self).expect("results serialise")
    }

    pub fn decode(bytes: &[u8]) -> Result<Done, Error> {
        postcard::from_bytes(bytes).map_err(|e| Error::Usage(format!("a solver worker's results could not be read ({e})")))
    }
}

/// What every worker that runs jobs of one solve holds besides the problem: the local fits
/// (the prepared fits at any share are [`Prepared::assemble`]d from them).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    pub types: Vec<MoldType>,
    pub fits: Vec<SegmentFits>,
}

impl Context {
    /// The encoded context and its id (a fingerprint of the bytes). The fits go as the fits
    /// job gives them, unrated (every badness ∞), whatever share or kink limits they were rated
    /// at since: every assembly rates them again, and so the same fits keep one id — a warm
    /// re-solve's helpers recognise the fits they hold and derive their prepared fits from them.
    pub fn encode(types: &[MoldType], fits: &[SegmentFits]) -> (Vec<u8>, u64) {
        #[derive(Serialize)]
        struct Borrowed<'a> {
            types: &'a [MoldType],
            fits: &'a [SegmentFits],
        }
        let unrated: Vec<SegmentFits> = fits.iter().map(|f| SegmentFits { bad: vec![f64::INFINITY; f.bad.len()], ..f.clone() }).collect();
        let bytes = postcard::to_allocvec(&Borrowed { types, fits: &unrated }).expect("fits serialise");
        let id = crate::io::frontier::fnv1a64(&bytes);
        (bytes, id)
    }

    pub fn decode(bytes: &[u8]) -> Result<Context, Error> {
        postcard::from_bytes(bytes).map_err(|e| Error::Usage(format!("the solver's shared fits could not be read ({e})")))
    }
}

/// A job sent to another worker: the id of the [`Context`] it is judged with (0: none).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Shard {
    pub context: u64,
    pub job: Job,
}

impl Shard {
    pub fn encode(&self) -> Vec<u8> {
        postcard::to_allocvec(self).expect("a job serialises")
    }

    pub fn decode(bytes: &[u8]) -> Result<Shard, Error> {
        postcard::from_bytes(bytes).map_err(|e| Error::Usage(format!("a solver job could not be read ({e})")))
    }
}

/// A future of a map stage (not `Send`: the page's mapper waits on JS promises).
pub type MapFuture<'a> = Pin<Box<dyn Future<Output = Result<Done, Error>> + 'a>>;

/// Runs map stages.
pub trait Mapper {
    /// Runs `job`; `prep` is the fits prepared at the job's share (None for the fits).
    /// Progress over `span`.
    fn map<'a>(&'a self, problem: &'a Problem, prep: Option<&'a Prepared>, job: Job, progress: &'a mut dyn Progress, span: (f64, f64)) -> MapFuture<'a>;

    /// How many items run at once (threads or workers): the depot registers its own-fit
    /// fallbacks in rounds of this many per type.
    fn width(&self) -> usize;

    /// The local fits the coming jobs are judged with (`shares`: the shares they will be
    /// prepared at): a mapper that runs jobs elsewhere sends them ahead. Nothing for [`Local`].
    fn context(&self, _problem: &Problem, _fits: &[SegmentFits], _shares: &[f64]) {}
}

/// Maps on this process's threads.
pub struct Local;

impl Mapper for Local {
    fn width(&self) -> usize {
        crate::par::threads()
    }

    fn map<'a>(&'a self, problem: &'a Problem, prep: Option<&'a Prepared>, job: Job, progress: &'a mut dyn Progress, span: (f64, f64)) -> MapFuture<'a> {
        Box::pin(async move { job.run_chunked(problem, prep, progress, span) })
    }
}
