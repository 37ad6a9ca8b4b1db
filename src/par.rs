//! Deterministic data parallelism for the solver's independent per-item loops (local fits per
//! segment, coverage registrations per candidate, frontier points and rows). With the `parallel` feature on a native
//! target the items are mapped on rayon's pool; otherwise (and always in wasm) sequentially.
//! Either way the results come back in item order, so a solve is identical with and without it.

use std::ops::Range;

/// Whether this build maps items on rayon's pool.
pub const ENABLED: bool = cfg!(all(feature = "parallel", not(target_arch = "wasm32")));

/// Threads that [`map_range`] uses (1 without the `parallel` feature).
pub fn threads() -> usize {
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(all(feature = "parallel", not(target_arch = "wasm32"))))]
    {
        1
    }
}

/// `f(i)` for each `i` in `range`, in order.
pub fn map_range<R: Send>(range: Range<usize>, f: impl Fn(usize) -> R + Sync + Send) -> Vec<R> {
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        use rayon::prelude::*;
        range.into_par_iter().map(f).collect()
    }
    #[cfg(not(all(feature = "parallel", not(target_arch = "wasm32"))))]
    {
        range.map(f).collect()
    }
}

/// `f(item)` for each item, in order.
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    map_range(0..items.len(), |i| f(&items[i]))
}

/// Runs a future that never waits (the solver's pipeline on the [`crate::solve::stages::Local`]
/// mapper, whose map stages complete at once) to its end on this thread.
pub fn block_on<F: std::future::Future>(f: F) -> F::Output {
    let mut f = std::pin::pin!(f);
    let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
    match f.as_mut().poll(&mut cx) {
        std::task::Poll::Ready(v) => v,
        std::task::Poll::Pending => unreachable!("block_on: the future waited (only futures that complete at once are run here)"),
    }
}

/// Sets the size of rayon's global pool (once per process, before the first parallel map).
/// Without the `parallel` feature only 1 is accepted.
pub fn set_threads(n: usize) -> Result<(), String> {
    if n == 0 {
        return Err("threads must be at least 1".into());
    }
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().map_err(|e| format!("cannot set up {n} threads: {e}"))?;
        Ok(())
    }
    #[cfg(not(all(feature = "parallel", not(target_arch = "wasm32"))))]
    {
        if n == 1 {
            Ok(())
        } else {
            Err(format!("{n} threads asked for, but this build has no `parallel` feature (it is on by default natively; built with --no-default-features?)"))
        }
    }
}

/// Runs `f` with every map inside it on a pool of its own of `n` threads (natively with the
/// `parallel` feature; otherwise `f` runs as it is): tests and benchmarks compare thread counts
/// in one process this way.
pub fn with_threads<R: Send>(n: usize, f: impl FnOnce() -> R + Send) -> Result<R, String> {
    if n == 0 {
        return Err("threads must be at least 1".into());
    }
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| format!("cannot set up {n} threads: {e}"))?;
        Ok(pool.install(f))
    }
    #[cfg(not(all(feature = "parallel", not(target_arch = "wasm32"))))]
    {
        Ok(f())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn par_map_keeps_order() {
        let v: Vec<usize> = (0..1000).collect();
        assert_eq!(map(&v, |x| x * 2), v.iter().map(|x| x * 2).collect::<Vec<_>>());
        assert_eq!(map_range(3..7, |i| i), vec![3, 4, 5, 6]);
        assert!(threads() >= 1);
        assert!(set_threads(0).is_err());
    }
}
