//! `run_batch`: `B` independent runs of one [`Simulation`] from `B` initial states, each with its own
//! controller, on the current rayon pool (or one after the other, for controllers that must stay on the
//! calling thread).
//!
//! Every run reads the one [`SimModel`] (shared, immutable); each worker clones the [`SimData`] once and
//! resets it per run; each run allocates its own [`Log`] in the worker (so the allocations and their first touch run in parallel too). Every log has the batch's widest
//! reference and error (narrower controllers' rows are NaN-padded, see
//! [`Simulation::run_phases_into`]), so that the logs stack on a leading batch axis.

use rayon::prelude::*;

use super::{run, Log, LogContent, Phase, SimData, SimModel, Simulation};
use crate::control::Controller;
use crate::math::Real;
use crate::Error;

/// The first failed run of a batch: its index, the error, and its log up to the failed step.
#[derive(Debug)]
pub struct BatchFailure {
    /// The index of the run in the batch.
    pub index: usize,
    /// Why it stopped.
    pub error: Error,
    /// Its log up to the failed step.
    pub log: Log,
}

/// The options of a batch run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BatchOptions {
    /// The steps of each run.
    pub steps: usize,
    /// Record every `record_every` steps (>= 1).
    pub record_every: usize,
    /// What the logs record.
    pub content: LogContent,
    /// Whether the runs may go to the rayon pool (false: one after the other on the calling thread).
    pub parallel: bool,
}

/// Runs `B = controllers.len()` simulations cloned from `base`, run `i` from `q0[i nq..(i + 1) nq]`
/// (and `qd0` likewise, zero when `None`) with `controllers[i]` for `options.steps` steps (see
/// [`Simulation::run`]), and returns their logs in order. `interrupt`, polled between runs and every
/// [`super::INTERRUPT_EVERY`] steps, stops the batch (an `Error::Simulation` "interrupted").
///
/// Errors: `q0` / `qd0` of the wrong length (an `Error::Shape`), a log that would not fit (an
/// `Error::OutOfMemory`), or the first failed run (lowest index) as a [`BatchFailure`].
pub fn run_batch(
    base: &Simulation,
    q0: &[Real],
    qd0: Option<&[Real]>,
    controllers: &mut [Option<Box<dyn Controller>>],
    options: BatchOptions,
    interrupt: Option<&(dyn Fn() -> bool + Sync)>,
) -> std::result::Result<Vec<Log>, Box<BatchFailure>> {
    let nq = base.model().nq;
    let b = controllers.len();
    let early = |error: Error| Box::new(BatchFailure { index: 0, error, log: Log::default() });
    if q0.len() != b * nq {
        return Err(early(Error::Shape {
            what: "q0".into(),
            expected: format!("({b}, {nq})"),
            got: format!("{} values", q0.len()),
        }));
    }
    if let Some(qd) = qd0.filter(|qd| qd.len() != b * nq) {
        return Err(early(Error::Shape {
            what: "qd0".into(),
            expected: format!("({b}, {nq})"),
            got: format!("{} values", qd.len()),
        }));
    }
    // the batch's widest reference and error, so that every log has the same columns
    let views: Vec<&dyn Controller> = controllers.iter().filter_map(|c| c.as_deref()).collect();
    let phases: Vec<Phase> =
        (0..views.len().max(1)).map(|i| Phase { steps: 0, controller: (i < views.len()).then_some(i) }).collect();
    let template = base.new_phase_log(&phases, &views, options.record_every, options.content).map_err(early)?;
    let (nref, nerr) = (template.nref, template.nerr);
    let capacity = options.steps.div_ceil(options.record_every);
    let total = Log::bytes(nq, capacity, nref, nerr, options.content).saturating_mul(b as u128);
    if b > 0 {
        // the whole batch at once, before any run starts
        Log::check_fits(total, &format!("the logs of {b} runs of {capacity} rows")).map_err(early)?;
    }
    let zero = vec![0.0; nq];
    // one run: its log, or its error with the log up to the failed step
    type Outcome = std::result::Result<Log, Box<(Error, Log)>>;
    let model: &SimModel = base.sim_model();
    let one = |data: &mut SimData, i: usize, ctl: &mut Option<Box<dyn Controller>>| -> Outcome {
        let qd = qd0.map_or(&zero[..], |x| &x[i * nq..(i + 1) * nq]);
        data.reset(model, Some(&q0[i * nq..(i + 1) * nq]), Some(qd)).map_err(|e| Box::new((e, Log::default())))?;
        let mut log =
            Log::with_content(nq, capacity, nref, nerr, options.content).map_err(|e| Box::new((e, Log::default())))?;
        let steps = [Phase { steps: options.steps, controller: ctl.as_ref().map(|_| 0) }];
        let poll = interrupt.map(as_fn);
        let r = match ctl.as_deref_mut() {
            Some(c) => run::run_phases_into(model, data, &mut log, &steps, &mut [c], options.record_every, poll),
            None => run::run_phases_into(model, data, &mut log, &steps, &mut [], options.record_every, poll),
        };
        match r {
            Ok(()) => Ok(log),
            Err(e) => Err(Box::new((e, log))),
        }
    };
    let stopped = || interrupt.is_some_and(|f| f());
    let results: Vec<Outcome> = if options.parallel {
        controllers
            .par_iter_mut()
            .enumerate()
            .map_init(
                || base.data().clone(),
                |data, (i, ctl)| {
                    if stopped() {
                        return Err(Box::new((interrupted(), Log::default())));
                    }
                    one(data, i, ctl)
                },
            )
            .collect()
    } else {
        let mut data = base.data().clone();
        let mut out = Vec::with_capacity(b);
        for (i, ctl) in controllers.iter_mut().enumerate() {
            if stopped() {
                out.push(Err(Box::new((interrupted(), Log::default()))));
                break;
            }
            let r = one(&mut data, i, ctl);
            let failed = r.is_err();
            out.push(r);
            if failed {
                break;
            }
        }
        out
    };
    let mut logs = Vec::with_capacity(b);
    for (index, r) in results.into_iter().enumerate() {
        match r {
            Ok(log) => logs.push(log),
            Err(failed) => {
                let (error, log) = *failed;
                return Err(Box::new(BatchFailure { index, error, log }));
            }
        }
    }
    Ok(logs)
}

/// `&(dyn Fn() -> bool + Sync)` as the `&dyn Fn() -> bool` of [`Simulation::run_phases_into`].
fn as_fn(f: &(dyn Fn() -> bool + Sync)) -> &dyn Fn() -> bool {
    f
}

fn interrupted() -> Error {
    Error::Simulation { t: 0.0, step: 0, joint: None, message: "interrupted".into() }
}
