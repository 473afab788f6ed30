//! Independent work items (grid points, optimum scans) on all cores with the `parallel` feature
//! (rayon), one after the other without it. Each item is computed by the same code either way and
//! results keep the items' order, so both builds give the same numbers.

/// `f` of every item, in the items' order.
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.iter().map(f).collect()
    }
}

/// `f` on every item (in no particular order with `parallel`).
pub fn for_each<T: Sync>(items: &[T], f: impl Fn(&T) + Sync + Send) {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.par_iter().for_each(f)
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.iter().for_each(f)
    }
}

/// The number of worker threads `jobs` asks for: all cores when None (1 without `parallel`).
pub fn threads(jobs: Option<usize>) -> usize {
    if cfg!(feature = "parallel") {
        jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
            .max(1)
    } else {
        1
    }
}

/// Runs `work` with [`map`] and [`for_each`] on `jobs` worker threads (None: rayon's global
/// pool, all cores). Without `parallel` it simply runs `work`.
pub fn with_jobs<T: Send>(
    jobs: Option<usize>,
    work: impl FnOnce() -> T + Send,
) -> crate::Result<T> {
    #[cfg(feature = "parallel")]
    {
        use crate::error::Context;
        Ok(match jobs {
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(crate::limits::check_jobs(n.max(1))?)
                .build()
                .context("cannot start the worker threads")?
                .install(work),
            None => work(),
        })
    }
    #[cfg(not(feature = "parallel"))]
    {
        let _ = jobs;
        Ok(work())
    }
}
