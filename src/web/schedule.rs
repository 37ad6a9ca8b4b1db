//! The page's [`Mapper`]: a map stage's items cut into chunks ([`Job::shard`], interleaved, so
//! that items of different cost spread evenly), run by the solving worker and its helpers. Each
//! helper is reached through its own `MessagePort` (the page is not on the way, so a busy page
//! delays nothing). The helpers get their share of the chunks at once, dealt from the back, and
//! run them from the back; this worker runs chunks from the front, and when none is left it
//! takes back a chunk a helper holds and has not started (the helper skips it;
//! [`takeback::choose`] says which, and leaves a helper the chunk it is likely starting), so a
//! slow or late helper delays the job by one chunk at most. A chunk a helper declines (it does
//! not hold the problem or the fits yet) goes back to the pool, and so does every chunk it held
//! when it is lost (a crash: the page hands over a port to its respawn). The merged results are
//! in item order whoever ran each chunk, so the report is bit-identical for any number of
//! workers.
//!
//! The JS side (`www/worker.js`) gives a `dispatch` object: `helpers()` (slots), `token()` (a
//! job's number, unique in the worker), `send(i, msg)` (the number of the port it went on, -1
//! without one), `take()` (what arrived: `{helper, type, token, chunk, bytes, why}` of type
//! `started`, `done` or `declined`, and `{helper, type: 'port', gen}` for a new port), `next()`
//! (a promise of the next arrival), `nextWithin(ms)` (the same, or after `ms` at most),
//! `pause()` (a promise after one turn of the event loop, for arrivals to come in) and
//! `stats(sent, reclaimed, here)`.

use std::cell::{Cell, RefCell};
use std::collections::{BTreeMap, VecDeque};

use js_sys::{Array, Function, Object, Promise, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;
use wasm_bindgen_futures::JsFuture;

use crate::clock::Stopwatch;
use crate::io::error::Error;
use crate::problem::Problem;
use crate::solve::candidates::SegmentFits;
use crate::solve::pairs;
use crate::solve::prepared::Prepared;
use crate::solve::stages::{Context, Done, Job, MapFuture, Mapper, Shard};
use crate::solve::takeback::{self, Held, State, TakeBack};
use crate::solve::Progress;

/// Chunks per worker of a job: the last chunk of a slow worker bounds the job's tail.
const CHUNKS_PER_WORKER: usize = 6;

/// Pieces per worker of a coverage round of few candidates split by pairs ([`pairs::split`]):
/// an own-fit fallback round's registration takes 5–20 ms, so more pieces would cost more in
/// messages than they even out.
const PAIR_PIECES_PER_WORKER: usize = 2;

/// The map stages of a solve in the page, over the helpers reached through `dispatch`.
pub(super) struct WebMapper {
    dispatch: Object,
    helpers: usize,
    /// The solve's problem key (see `www/shards.js`): a helper holding another declines.
    key: String,
    /// The fits the coming jobs need ([`Mapper::context`]).
    context: RefCell<Option<Fits>>,
    /// Per helper, the id of the fits sent and the port they went on (0: none).
    sent_context: RefCell<Vec<(u64, u32)>>,
    /// Per helper, whether it was sent fits and has started nothing since (it is assembling
    /// them: [`takeback::choose`] need not leave it its next chunk).
    assembling: RefCell<Vec<bool>>,
    /// Chunks sent to helpers and chunks taken back from them, over the solve.
    sent: Cell<u32>,
    reclaimed: Cell<u32>,
    /// Chunks this worker ran, of jobs that had helpers.
    here: Cell<u32>,
    /// Seconds spent in map stages over the solve (with or without helpers), per stage: the
    /// rest of a solve, and of each of its stages, is what stays in this worker.
    mapped: RefCell<BTreeMap<&'static str, f64>>,
}

/// The fits of a solve as sent to the helpers: (id, postcard bytes, shares).
type Fits = (u64, Vec<u8>, Vec<f64>);

/// The number of the port a message went out on (`dispatch.send`), or None without one.
type PortGen = Option<u32>;

fn js_message(e: &JsValue) -> String {
    e.dyn_ref::<js_sys::Error>().map(|e| String::from(e.message())).or_else(|| e.as_string()).unwrap_or_else(|| format!("{e:?}"))
}

fn get(o: &JsValue, k: &str) -> JsValue {
    Reflect::get(o, &JsValue::from_str(k)).unwrap_or(JsValue::UNDEFINED)
}

/// A port message: `{type: kind, ...fields}`.
fn message(kind: &str, fields: &[(&str, JsValue)]) -> Object {
    let o = Object::new();
    Reflect::set(&o, &"type".into(), &kind.into()).ok();
    for (k, v) in fields {
        Reflect::set(&o, &(*k).into(), v).ok();
    }
    o
}

impl WebMapper {
    pub(super) fn new(dispatch: Object, key: String) -> Result<WebMapper, Error> {
        let mut m = WebMapper {
            dispatch, helpers: 0, key, context: RefCell::new(None), sent_context: RefCell::new(Vec::new()), assembling: RefCell::new(Vec::new()),
            sent: Cell::new(0), reclaimed: Cell::new(0), here: Cell::new(0), mapped: RefCell::new(BTreeMap::new()),
        };
        let n = m.call("helpers", &[])?.as_f64().unwrap_or(0.0);
        m.helpers = if n.is_finite() && n > 0.0 { n as usize } else { 0 };
        m.sent_context = RefCell::new(vec![(0, 0); m.helpers]);
        m.assembling = RefCell::new(vec![false; m.helpers]);
        Ok(m)
    }

    /// Seconds spent in map stages over the solve so far, per stage (`Job::stage`).
    pub(super) fn mapped(&self) -> BTreeMap<&'static str, f64> {
        self.mapped.borrow().clone()
    }

    fn call(&self, method: &str, args: &[JsValue]) -> Result<JsValue, Error> {
        let reach = |e: JsValue| Error::Usage(format!("cannot reach the page's solver workers: {}", js_message(&e)));
        let f: Function = get(&self.dispatch, method).dyn_into().map_err(|_| Error::Usage(format!("the solver workers' dispatch has no {method}")))?;
        let args: Array = args.iter().collect();
        f.apply(&self.dispatch, &args).map_err(reach)
    }

    async fn wait(&self, method: &str, args: &[JsValue]) -> Result<(), Error> {
        let p: Promise = self.call(method, args)?.dyn_into().map_err(|_| Error::Usage(format!("the dispatch's {method} gave no promise")))?;
        JsFuture::from(p).await.map_err(|e| Error::Usage(format!("the solver workers failed: {}", js_message(&e))))?;
        Ok(())
    }

    fn send(&self, helper: usize, msg: &Object) -> Result<PortGen, Error> {
        Ok(self.call("send", &[JsValue::from(helper as u32), msg.into()])?.as_f64().filter(|g| *g >= 0.0).map(|g| g as u32))
    }

    /// Sends helper `h` the fits the job needs unless its port has them already.
    fn ensure_context(&self, h: usize) -> Result<bool, Error> {
        let ctx = self.context.borrow();
        let Some((id, bytes, shares)) = ctx.as_ref() else { return Ok(true) };
        if self.sent_context.borrow()[h].0 == *id {
            return Ok(true);
        }
        let o = message("context", &[
            ("id", JsValue::from_str(&format!("{id:016x}"))),
            ("bytes", Uint8Array::from(&bytes[..]).into()),
            ("shares", shares.iter().map(|s| JsValue::from_f64(*s)).collect::<Array>().into()),
        ]);
        let Some(gen) = self.send(h, &o)? else { return Ok(false) };
        self.sent_context.borrow_mut()[h] = (*id, gen);
        self.assembling.borrow_mut()[h] = true;
        Ok(true)
    }

    /// Sends chunk `k` of job `token` to helper `h` (the fits first where it lacks them):
    /// the port it went on, None where it has none.
    fn hand(&self, h: usize, k: usize, token: u32, context: u64, needs_fits: bool, chunk: &Job) -> Result<PortGen, Error> {
        if needs_fits && !self.ensure_context(h)? {
            return Ok(None);
        }
        let o = message("job", &[
            ("token", token.into()),
            ("chunk", (k as u32).into()),
            ("key", JsValue::from_str(&self.key)),
            ("bytes", Uint8Array::from(&Shard { context, job: chunk.clone() }.encode()[..]).into()),
        ]);
        let gen = self.send(h, &o)?;
        if gen.is_some() {
            self.sent.set(self.sent.get() + 1);
        }
        Ok(gen)
    }

    /// Runs `job` over this worker and the helpers.
    async fn run(&self, problem: &Problem, prep: Option<&Prepared>, job: Job, progress: &mut dyn Progress, (from, to): (f64, f64)) -> Result<Done, Error> {
        let c = job.len().min((self.helpers + 1) * CHUNKS_PER_WORKER);
        let chunks: Vec<Job> = (0..c).map(|k| job.shard(k, c)).collect();
        let mut results: Vec<Option<Done>> = (0..c).map(|_| None).collect();
        let mut free: VecDeque<usize> = (0..c).collect();
        // Per helper: the chunks it holds, and whether it takes more in this job.
        let mut held: Vec<Vec<Held>> = vec![Vec::new(); self.helpers];
        let clock = Stopwatch::start();
        let mut open = vec![true; self.helpers];
        let token = self.call("token", &[])?.as_f64().unwrap_or(0.0) as u32;
        let needs_fits = job.share().is_some();
        let context = if needs_fits { self.context.borrow().as_ref().map_or(0, |c| c.0) } else { 0 };
        let mut done = 0;
        let mut dealt = false;
        while done < c {
            // What arrived: results, starts, refusals and new ports.
            let arrived: Array = self.call("take", &[])?.dyn_into().map_err(|_| Error::Usage("the dispatch's take gave no list".into()))?;
            for a in arrived.iter() {
                let h = get(&a, "helper").as_f64().unwrap_or(-1.0);
                if !(h >= 0.0 && (h as usize) < self.helpers) {
                    continue;
                }
                let h = h as usize;
                let kind = get(&a, "type").as_string().unwrap_or_default();
                if kind == "port" {
                    // A new port (a respawned helper): what went out on older ones is lost.
                    let gen = get(&a, "gen").as_f64().unwrap_or(0.0) as u32;
                    let mut sc = self.sent_context.borrow_mut();
                    if sc[h].1 < gen {
                        sc[h] = (0, 0);
                        self.assembling.borrow_mut()[h] = false;
                    }
                    let (lost, kept): (Vec<_>, Vec<_>) = held[h].drain(..).partition(|x| x.port < gen);
                    held[h] = kept;
                    for Held { chunk: k, .. } in lost {
                        if results[k].is_none() {
                            free.push_front(k);
                            self.reclaimed.set(self.reclaimed.get() + 1);
                        }
                    }
                    open[h] = true;
                    continue;
                }
                if get(&a, "token").as_f64() != Some(token as f64) {
                    continue;
                }
                if kind == "started" || kind == "done" {
                    // It runs chunks: whatever fits it was sent are assembled.
                    self.assembling.borrow_mut()[h] = false;
                }
                let Some(k) = get(&a, "chunk").as_f64().map(|k| k as usize).filter(|&k| k < c) else { continue };
                let Some(at) = held[h].iter().position(|x| x.chunk == k) else { continue };
                match kind.as_str() {
                    "started" => held[h][at].state = State::Started,
                    "done" => {
                        held[h].remove(at);
                        if results[k].is_none() {
                            let bytes: Uint8Array = get(&a, "bytes").dyn_into().map_err(|_| Error::Usage("a solver worker returned no bytes".into()))?;
                            results[k] = Some(Done::decode(&bytes.to_vec())?);
                            done += 1;
                        }
                    }
                    _ => {
                        // Declined: it lacks the problem (kept out of this job) or the fits
                        // (sent again with its next chunk).
                        held[h].remove(at);
                        if get(&a, "why").as_string().is_some_and(|w| w.starts_with("no-context")) {
                            self.sent_context.borrow_mut()[h] = (0, 0);
                        } else {
                            open[h] = false;
                        }
                        if results[k].is_none() {
                            free.push_front(k);
                            self.reclaimed.set(self.reclaimed.get() + 1);
                        }
                    }
                }
            }
            if done == c {
                break;
            }
            if !dealt {
                dealt = true;
                // The helpers' share of the chunks from the back, dealt round robin (each runs its
                // own from the back too, so this worker and they meet in the middle).
                for j in 0..c * self.helpers / (self.helpers + 1) {
                    let h = j % self.helpers;
                    let k = free.pop_back().expect("fewer than c handed out");
                    match open[h].then(|| self.hand(h, k, token, context, needs_fits, &chunks[k])).transpose()?.flatten() {
                        Some(port) => held[h].push(Held { chunk: k, state: State::Sent, port, sent_at: clock.seconds() }),
                        None => {
                            open[h] = false;
                            free.push_back(k);
                        }
                    }
                }
            }
            // Run the next chunk here: from the front, else one a helper holds and has not
            // started, unless it is likely starting it now (then wait for a while).
            let mut until = None;
            let mine = match free.pop_front() {
                Some(k) => Some(k),
                None => match takeback::choose(&held, &self.assembling.borrow(), clock.seconds()) {
                    TakeBack::Chunk { helper: h, at } => {
                        let k = held[h].remove(at).chunk;
                        self.reclaimed.set(self.reclaimed.get() + 1);
                        // The helper skips it (when it has not begun it by then).
                        let _ = self.send(h, &message("revoke", &[("token", token.into()), ("chunk", (k as u32).into())]));
                        Some(k)
                    }
                    TakeBack::WaitUntil(t) => {
                        until = Some(t);
                        None
                    }
                    TakeBack::Wait => None,
                },
            };
            match mine {
                Some(k) if results[k].is_none() => {
                    if progress.cancelled() {
                        return Err(Error::Cancelled);
                    }
                    progress.report(job.stage(), from + (to - from) * done as f64 / c as f64);
                    results[k] = Some(chunks[k].run_range(problem, prep, 0..chunks[k].len())?);
                    self.here.set(self.here.get() + 1);
                    done += 1;
                    if done < c {
                        self.wait("pause", &[]).await?;
                    }
                }
                Some(_) => {}
                None => match until {
                    Some(t) => self.wait("nextWithin", &[JsValue::from_f64(((t - clock.seconds()) * 1e3).max(0.0).ceil())]).await?,
                    None => self.wait("next", &[]).await?,
                },
            }
        }
        let _ = self.call("stats", &[JsValue::from(self.sent.get()), JsValue::from(self.reclaimed.get()), JsValue::from(self.here.get())]);
        Done::interleave(&job, results.into_iter().map(|r| r.expect("every chunk done")).collect())
    }
}

impl Mapper for WebMapper {
    fn width(&self) -> usize {
        self.helpers + 1
    }

    fn map<'a>(&'a self, problem: &'a Problem, prep: Option<&'a Prepared>, job: Job, progress: &'a mut dyn Progress, span: (f64, f64)) -> MapFuture<'a> {
        Box::pin(async move {
            let clock = Stopwatch::start();
            let stage = job.stage();
            let want = (self.helpers + 1) * PAIR_PIECES_PER_WORKER;
            let split = if self.helpers == 0 { None } else { prep.and_then(|p| pairs::split(&job, p, want)) };
            let done = match split {
                // A coverage round of few candidates (an own-fit fallback round): shared by
                // pairs, as rayon's threads share it natively.
                Some((pieces_job, pieces)) => self.run(problem, prep, pieces_job, progress, span).await.and_then(|d| pairs::join(&pieces, d)),
                None if self.helpers == 0 || job.len() < 2 => job.run_chunked(problem, prep, progress, span),
                None => self.run(problem, prep, job, progress, span).await,
            };
            *self.mapped.borrow_mut().entry(stage).or_insert(0.0) += clock.seconds();
            done
        })
    }

    fn context(&self, problem: &Problem, fits: &[SegmentFits], shares: &[f64]) {
        if self.helpers == 0 {
            return;
        }
        let types = crate::solve::depot::enabled_types(problem);
        let (bytes, id) = Context::encode(&types, fits);
        *self.context.borrow_mut() = Some((id, bytes, shares.to_vec()));
        // Sent ahead, so that the helpers assemble them while this worker does.
        for h in 0..self.helpers {
            let _ = self.ensure_context(h);
        }
    }
}
