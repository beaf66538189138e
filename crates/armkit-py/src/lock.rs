//! The one lock discipline of the pyclasses that GIL-released code uses (a controller run by a simulation
//! with the GIL released, a simulation itself): [`Busy`] wraps a `Mutex` that is only ever *tried*, never
//! awaited, so no thread waits for a lock while holding the GIL (which the lock's holder may need to
//! finish: a deadlock). A busy object raises `ArmkitError` saying who holds it: a re-entrant call from the
//! thread that holds it (a Python callback of the running simulation), or another thread.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, TryLockError};

use pyo3::PyResult;

use crate::errors::value_err;

/// A small, process-unique id of the calling thread (never 0).
fn thread_tag() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    thread_local! {
        static TAG: u64 = NEXT.fetch_add(1, Ordering::Relaxed);
    }
    TAG.with(|t| *t)
}

/// A value behind a try-only lock (see the module docs).
#[derive(Debug)]
pub struct Busy<T> {
    value: Mutex<T>,
    /// The thread holding the lock (0: none).
    owner: AtomicU64,
}

/// The guard of [`Busy::lock`]: the value, released (and its owner cleared) on drop.
pub struct BusyGuard<'a, T> {
    guard: MutexGuard<'a, T>,
    owner: &'a AtomicU64,
}

impl<T> Busy<T> {
    /// `value` behind the lock.
    pub fn new(value: T) -> Self {
        Busy { value: Mutex::new(value), owner: AtomicU64::new(0) }
    }

    /// The value, or `ArmkitError("the <what> is in use ...")` when it is held: by this thread (a re-entrant
    /// call, e.g. from a callback of the simulation running it) or by another thread. A lock poisoned by
    /// a panic is taken over (`recover` puts the value back in a usable state first).
    pub fn lock_or(&self, what: &str, recover: impl FnOnce(&mut T)) -> PyResult<BusyGuard<'_, T>> {
        self.try_acquire(recover).map_err(|holder| {
            value_err(match holder {
                Holder::ThisThread => format!(
                    "the {what} is in use by a call running in this thread (a re-entrant call, e.g. from a \
                     callback of the simulation that runs it): use it after the run returns"
                ),
                Holder::OtherThread => {
                    format!("the {what} is in use by another thread (a running simulation): wait for it to finish")
                }
            })
        })
    }

    /// The value, or who holds it (for a caller with its own message); never waits. A lock poisoned by
    /// a panic is taken over (`recover` puts the value back in a usable state first).
    pub fn try_acquire(&self, recover: impl FnOnce(&mut T)) -> Result<BusyGuard<'_, T>, Holder> {
        let guard = match self.value.try_lock() {
            Ok(g) => g,
            Err(TryLockError::Poisoned(p)) => {
                let mut g = p.into_inner();
                recover(&mut g);
                self.value.clear_poison();
                g
            }
            Err(TryLockError::WouldBlock) => {
                return Err(if self.owner.load(Ordering::Acquire) == thread_tag() {
                    Holder::ThisThread
                } else {
                    Holder::OtherThread
                });
            }
        };
        self.owner.store(thread_tag(), Ordering::Release);
        Ok(BusyGuard { guard, owner: &self.owner })
    }
}

/// Who holds a busy [`Busy`] value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Holder {
    /// The calling thread (a re-entrant call).
    ThisThread,
    /// Another thread.
    OtherThread,
}

impl<T> Drop for BusyGuard<'_, T> {
    fn drop(&mut self) {
        self.owner.store(0, Ordering::Release);
    }
}

impl<T> std::ops::Deref for BusyGuard<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.guard
    }
}

impl<T> std::ops::DerefMut for BusyGuard<'_, T> {
    fn deref_mut(&mut self) -> &mut T {
        &mut self.guard
    }
}
