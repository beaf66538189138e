//! A run: [`Phase`]s of steps back to back with one clock and one [`Log`] ([`run_phases_into`]), and the
//! checks and sizes around it.

use super::data::SimData;
use super::log::{Log, LogContent};
use super::model::SimModel;
use super::record::{self, Recorder};
use super::step::{step, StepPlan};
use crate::control::Controller;
use crate::math::Real;
use crate::{Error, Result};

/// The most steps one run may take (2^48: 8,900 years of simulated time at dt = 1 ms).
pub const MAX_STEPS: usize = 1 << 48;

/// How often (in steps) a run polls its interrupt (see [`run_phases_into`]).
pub const INTERRUPT_EVERY: usize = 4096;

/// One phase of a run ([`run_phases_into`]): `steps` steps with the controller of index `controller`
/// (`None`: zero commanded torque).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Phase {
    /// The number of steps.
    pub steps: usize,
    /// The index of the phase's controller in the run's controller list.
    pub controller: Option<usize>,
}

/// The steps of every phase together (an `Error::Invalid` beyond [`MAX_STEPS`]).
pub(crate) fn total_steps(phases: &[Phase]) -> Result<usize> {
    let n = phases.iter().try_fold(0usize, |a, p| a.checked_add(p.steps)).filter(|&n| n <= MAX_STEPS);
    n.ok_or_else(|| Error::invalid("phases", format!("more than {MAX_STEPS} steps in all")))
}

/// The number of steps of a run of `duration` seconds: `round(duration / dt)` (an `Error::Invalid`
/// for a negative or non-finite duration, or one of more than [`MAX_STEPS`] steps).
pub fn steps_for(model: &SimModel, duration: Real) -> Result<usize> {
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(Error::invalid("duration", format!("{duration} is not a finite time >= 0")));
    }
    let dt = model.options().dt;
    let n = (duration / dt).round();
    if !(n <= MAX_STEPS as Real) {
        return Err(Error::invalid(
            "duration",
            format!("{duration} s at dt = {dt} s is {n:e} steps, more than the {MAX_STEPS:e} one run may take"),
        ));
    }
    Ok(n as usize)
}

/// An `Error` when `controller` cannot run `model`: another number of coordinates (`Error::Shape`), or
/// a law that needs a force/torque sensor on a simulation without one.
pub fn check_controller(model: &SimModel, controller: &dyn Controller) -> Result<()> {
    let nq = model.robot().nq;
    if controller.nq() != nq {
        return Err(Error::Shape {
            what: format!("controller '{}'", controller.name()),
            expected: format!("{nq} coordinates"),
            got: format!("{} coordinates", controller.nq()),
        });
    }
    if controller.needs_ft_sensor() && model.sensor().is_none() {
        return Err(Error::invalid(
            "controller",
            format!("'{}' needs a force/torque sensor: build the simulation with one", controller.name()),
        ));
    }
    Ok(())
}

/// An empty log for the run of `phases` (their controllers indexed into `controllers`): room for
/// `ceil(sum steps / record_every)` rows, the reference and error as wide as the widest controller's.
/// An `Error::OutOfMemory` when it would not fit (see [`Log::with_content`]).
pub fn new_phase_log(
    model: &SimModel,
    phases: &[Phase],
    controllers: &[&dyn Controller],
    record_every: usize,
    content: LogContent,
) -> Result<Log> {
    if record_every == 0 {
        return Err(Error::invalid("record_every", "must be >= 1"));
    }
    let nsteps = total_steps(phases)?;
    let (mut nref, mut nerr) = (0, 0);
    for p in phases {
        if let Some(i) = p.controller {
            let c = controllers.get(i).ok_or_else(|| Error::invalid("phase", format!("no controller {i}")))?;
            nref = nref.max(c.diagnostics().reference.len());
            nerr = nerr.max(c.diagnostics().error.len());
        }
    }
    Log::with_content(model.robot().nq, nsteps.div_ceil(record_every), nref, nerr, content)
}

/// Runs `phases` back to back from `data`'s state, with one clock, one state and one log (`log.phase`
/// holds each row's phase index): phase `p` takes `phases[p].steps` steps with the controller
/// `controllers[phases[p].controller]` (reset at the start of the phase; `None`: zero commanded torque).
/// The control period restarts with each phase (its controller runs at the phase's first step); the
/// recording period and the counts run over the whole run. Rows of a phase whose controller's reference
/// or error is narrower than the log's are NaN-padded.
///
/// `interrupt`, polled every [`INTERRUPT_EVERY`] steps, stops the run with an `Error::Simulation`
/// ("interrupted") when it returns true. On an error the log holds every row recorded before the failed
/// step (with its derived quantities and the counts). Allocates nothing (for a log made by
/// [`new_phase_log`]).
#[allow(clippy::too_many_arguments)]
pub fn run_phases_into(
    model: &SimModel,
    data: &mut SimData,
    log: &mut Log,
    phases: &[Phase],
    controllers: &mut [&mut (dyn Controller + '_)],
    record_every: usize,
    interrupt: Option<&dyn Fn() -> bool>,
) -> Result<()> {
    if record_every == 0 {
        return Err(Error::invalid("record_every", "must be >= 1"));
    }
    let nsteps = total_steps(phases)?;
    if log.capacity() < nsteps.div_ceil(record_every) || log.nq != model.robot().nq {
        return Err(Error::invalid("log", "too small for this run (make it with Simulation::new_log)"));
    }
    for p in phases {
        if let Some(i) = p.controller {
            let c = controllers.get(i).ok_or_else(|| Error::invalid("phase", format!("no controller {i}")))?;
            check_controller(model, &**c)?;
            if c.diagnostics().reference.len() > log.nref || c.diagnostics().error.len() > log.nerr {
                return Err(Error::invalid("log", "made for another controller"));
            }
        }
    }
    SimData::check_clock(data.t, model.options().dt)?;
    data.clear_counts();
    log.rows = 0;
    let derive = record::derives_inline(model, log.content);
    let control_every = model.options().control_every;
    let mut result = Ok(());
    let mut index = 0usize;
    'phases: for (phase_index, phase) in phases.iter().enumerate() {
        let mut controller: Option<&mut (dyn Controller + '_)> = match phase.controller {
            Some(i) => Some(&mut *controllers[i]),
            None => None,
        };
        match controller.as_deref_mut() {
            Some(c) => c.reset(),
            None => data.tau_cmd.fill(0.0),
        }
        for local in 0..phase.steps {
            if index % INTERRUPT_EVERY == INTERRUPT_EVERY - 1 && interrupt.is_some_and(|f| f()) {
                result = Err(data.failure(model, index as u64, None, "interrupted".into()));
                break 'phases;
            }
            let plan = StepPlan {
                index: index as u64,
                control: local.is_multiple_of(control_every),
                record: index.is_multiple_of(record_every).then_some(Recorder {
                    log: &mut *log,
                    phase: phase_index as u32,
                    derive,
                }),
            };
            if let Err(e) = step(model, data, controller.as_deref_mut(), plan) {
                result = Err(e);
                break 'phases;
            }
            index += 1;
        }
    }
    log.saturation_count.copy_from_slice(&data.saturation_count);
    log.limit_count.copy_from_slice(&data.limit_count);
    log.velocity_count.copy_from_slice(&data.velocity_count);
    if !derive {
        log.finish(model.robot(), &mut data.kin, model.ee_frame(), 0);
    }
    result
}
