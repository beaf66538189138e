//! The thread pool behind every parallel batch (`batch::run`, `ik_batch`): rayon's global pool (one
//! thread per core, or `RAYON_NUM_THREADS`) until `armkit.set_num_threads(n)` installs a pool of `n`
//! threads; `set_num_threads(0)` goes back to the global pool. Results never depend on the thread count.

use std::sync::{Arc, RwLock};

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// The pool installed by `set_num_threads`, `None` for rayon's global pool.
static POOL: RwLock<Option<Arc<rayon::ThreadPool>>> = RwLock::new(None);

fn pool() -> Option<Arc<rayon::ThreadPool>> {
    POOL.read().unwrap_or_else(|e| e.into_inner()).clone()
}

/// Runs `f` inside the current pool (rayon's parallel iterators in `f` use its threads).
pub fn install<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    match pool() {
        Some(p) => p.install(f),
        None => f(),
    }
}

/// The number of threads a parallel batch uses now.
pub fn current() -> usize {
    pool().map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
}

/// set_num_threads(n) -> None
///
/// Batched calls run on `n` threads from now on (`n = 0`: rayon's default, one per core or
/// `RAYON_NUM_THREADS`). Batches already running keep the pool they started on.
#[pyfunction]
pub fn set_num_threads(n: usize) -> PyResult<()> {
    let new = if n == 0 {
        None
    } else {
        let p = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start {n} threads: {e}")))?;
        Some(Arc::new(p))
    };
    *POOL.write().unwrap_or_else(|e| e.into_inner()) = new;
    Ok(())
}

/// get_num_threads() -> int
///
/// The number of threads batched calls use.
#[pyfunction]
pub fn get_num_threads() -> usize {
    current()
}
