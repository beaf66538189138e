//! The one batching helper: evaluate a per-configuration closure over `n` items, in parallel with the
//! GIL released, writing each item's results into preallocated output buffers.
//!
//! A call has `K` inputs (e.g. `[q]`, or `[q, qd, qdd]`) and `M` outputs (e.g. `[pose]`, or
//! `[q_solution, status]`). Each input is either batched (`stride = item_len`) or broadcast to every item
//! (`stride = 0`). The closure sees one item's input slices and output slices and a `Data`:
//!
//! ```ignore
//! // one output per item: Robot::map allocates it, (n, 6) when any input is batched, else (6,)
//! let (q, qd) = (robot.joint_input(q, "q")?, robot.joint_input(qd, "qd")?);
//! robot.map(py, [(&q, "q"), (&qd, "qd")], &[6], batch::CHEAP, |m, d, [q, qd], out| {
//!     convert::write_motion(&algo::frame_velocity(m, d, q, qd, frame, reference), out);
//!     Ok(())
//! })
//!
//! // several outputs per item (e.g. a solution and a status): call run directly
//! batch::run(py, robot, n, [In::of(&q)], [Out::of(q_out, nq), Out::of(status, 1)], batch::EXPENSIVE,
//!     |m, d, [q], [q_out, status]| { /* ... */ Ok(()) })
//! ```
//!
//! Small batches (fewer than `min_parallel` items) run inline, with the GIL held, on the robot's own
//! `Data`; larger ones release the GIL and split the items into chunks over rayon's pool, one fresh
//! `Data` per chunk. A core error at item `i` becomes the matching Python exception, prefixed by
//! `batch item i` when the call was batched; a panic (a bug) becomes a `RuntimeError`, never an unwind
//! into Python. Results do not depend on the path taken: every item is the same function of its inputs.

use pyo3::prelude::*;
use rayon::prelude::*;

use armkit::{Data, Model};

use crate::convert::Batch;
use crate::errors::{internal_err, panic_err, to_py, to_py_at};
use crate::threads;

/// What a batch runs on: a model, and a scratch `Data` for the inline path (`Robot` is one; this file
/// does not depend on it).
pub trait Evaluator {
    /// The model every item is evaluated on.
    fn model(&self) -> &Model;
    /// Runs `f` on a scratch `Data` sized for [`Evaluator::model`] (never waiting for a lock).
    fn with_data<R>(&self, f: impl FnOnce(&mut Data) -> R) -> R;
}

/// `min_parallel` for sub-microsecond work per item (kinematics, Jacobians).
pub const CHEAP: usize = 512;
/// `min_parallel` for work of some microseconds per item (dynamics, mass matrices).
pub const MODERATE: usize = 64;
/// `min_parallel` for work of tens of microseconds or more per item (inverse kinematics).
pub const EXPENSIVE: usize = 2;

/// One input of a batched call: a flat buffer of items `len` long, `stride` apart (0 = broadcast).
#[derive(Clone, Copy)]
pub struct In<'a> {
    data: &'a [f64],
    stride: usize,
    len: usize,
}

impl<'a> In<'a> {
    /// A [`Batch`] input (broadcast when it had no batch axis).
    pub fn of(b: &'a Batch<'_>) -> Self {
        In { data: b.as_slice(), stride: if b.batched { b.item_len } else { 0 }, len: b.item_len }
    }

    /// The same slice for every item.
    pub fn broadcast(data: &'a [f64]) -> Self {
        In { data, stride: 0, len: data.len() }
    }

    #[inline]
    fn item(&self, i: usize) -> &'a [f64] {
        let s = i * self.stride;
        &self.data[s..s + self.len]
    }
}

/// One output of a batched call: item `i` owns `buf[i * stride .. (i + 1) * stride]`.
pub struct Out<'a> {
    ptr: *mut f64,
    len: usize,
    stride: usize,
    _buf: std::marker::PhantomData<&'a mut [f64]>,
}

// SAFETY: an `Out` hands each item a disjoint sub-slice of one exclusively borrowed buffer.
unsafe impl Send for Out<'_> {}
unsafe impl Sync for Out<'_> {}

impl<'a> Out<'a> {
    /// `buf` split into items of `stride` scalars (`buf.len()` must be `n * stride`).
    pub fn of(buf: &'a mut [f64], stride: usize) -> Self {
        Out { ptr: buf.as_mut_ptr(), len: buf.len(), stride, _buf: std::marker::PhantomData }
    }

    /// Item `i`'s slice.
    ///
    /// # Safety
    /// `i < n` and no two live slices for the same `i` (each item is visited by exactly one worker).
    #[inline]
    unsafe fn item(&self, i: usize) -> &'a mut [f64] {
        std::slice::from_raw_parts_mut(self.ptr.add(i * self.stride), self.stride)
    }
}

/// Checks that every input holds its `n` items (a binding bug otherwise, reported as such).
fn check_sizes<const K: usize, const M: usize>(n: usize, inputs: &[In<'_>; K], outputs: &[Out<'_>; M]) -> PyResult<()> {
    for o in outputs.iter() {
        if o.len < n * o.stride {
            return Err(internal_err(&format!("batch output holds {} scalars, {} needed", o.len, n * o.stride)));
        }
    }
    for x in inputs.iter() {
        let needed = if n == 0 { 0 } else { (n - 1) * x.stride + x.len };
        if x.data.len() < needed {
            return Err(internal_err(&format!("batch input holds {} scalars, {needed} needed", x.data.len())));
        }
    }
    Ok(())
}

/// Runs `f` on items `0..n`. See the module docs. `outputs[j]` must hold `n * stride_j` scalars.
pub fn run<const K: usize, const M: usize, F>(
    py: Python<'_>,
    robot: &impl Evaluator,
    n: usize,
    inputs: [In<'_>; K],
    outputs: [Out<'_>; M],
    min_parallel: usize,
    f: F,
) -> PyResult<()>
where
    F: Fn(&Model, &mut Data, [&[f64]; K], [&mut [f64]; M]) -> armkit::Result<()> + Sync,
{
    check_sizes(n, &inputs, &outputs)?;
    if n == 0 {
        return Ok(());
    }
    let model: &Model = robot.model();
    let one = |data: &mut Data, i: usize| -> armkit::Result<()> {
        let ins: [&[f64]; K] = std::array::from_fn(|k| inputs[k].item(i));
        // SAFETY: i < n, and each item index is visited once.
        let outs: [&mut [f64]; M] = std::array::from_fn(|k| unsafe { outputs[k].item(i) });
        f(model, data, ins, outs)
    };
    let batched_prefix = |i: usize, e: armkit::Error| if n > 1 { to_py_at(e, i) } else { to_py(e) };

    if n < min_parallel.max(2) || threads::current() < 2 {
        // inline, GIL held, on the robot's Data
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            robot.with_data(|data| {
                for i in 0..n {
                    one(data, i).map_err(|e| (i, e))?;
                }
                Ok::<(), (usize, armkit::Error)>(())
            })
        }));
        return match r {
            Ok(Ok(())) => Ok(()),
            Ok(Err((i, e))) => Err(batched_prefix(i, e)),
            Err(payload) => Err(panic_err(&*payload)),
        };
    }

    // parallel, GIL released, one Data per chunk, on the pool of `threads`
    let chunks = (threads::current() * 4).min(n);
    let chunk = n.div_ceil(chunks);
    let result: Result<(), Failure> = py.detach(|| {
        threads::install(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                (0..n.div_ceil(chunk))
                    .into_par_iter()
                    .map(|c| {
                        let mut data = Data::new(model);
                        for i in c * chunk..((c + 1) * chunk).min(n) {
                            one(&mut data, i).map_err(|e| Failure::Item(i, e))?;
                        }
                        Ok(())
                    })
                    // keep the error of the lowest item index, whatever the scheduling
                    .reduce(
                        || Ok(()),
                        |a, b| match (a, b) {
                            (Err(Failure::Item(i, x)), Err(Failure::Item(j, y))) => {
                                Err(if i <= j { Failure::Item(i, x) } else { Failure::Item(j, y) })
                            }
                            (Err(x), _) | (_, Err(x)) => Err(x),
                            (Ok(()), Ok(())) => Ok(()),
                        },
                    )
            }))
            .unwrap_or_else(|payload| Err(Failure::Panic(crate::errors::panic_message(&*payload))))
        })
    });
    match result {
        Ok(()) => Ok(()),
        Err(Failure::Item(i, e)) => Err(batched_prefix(i, e)),
        Err(Failure::Panic(msg)) => Err(internal_err(&msg)),
    }
}

/// Why a parallel batch stopped.
enum Failure {
    /// The core rejected item `i`.
    Item(usize, armkit::Error),
    /// A panic (a bug), with its message.
    Panic(String),
}
