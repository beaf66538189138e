//! A test-local PD law towards a fixed configuration, `tau = kp (q_ref - q) - kd qd`, that reports its
//! reference and error (so a full simulation log records both). Tests of the simulator use it instead of
//! the library's controllers, so that a bug there cannot hide one here.

use armkit::control::{ControlInput, Controller};

#[derive(Clone, Debug)]
pub struct Pd {
    pub q_ref: Vec<f64>,
    pub err: Vec<f64>,
    pub kp: f64,
    pub kd: f64,
}

impl Pd {
    pub fn new(q_ref: Vec<f64>, kp: f64, kd: f64) -> Self {
        let err = vec![0.0; q_ref.len()];
        Pd { q_ref, err, kp, kd }
    }
}

impl Controller for Pd {
    fn name(&self) -> &'static str {
        "TestPd"
    }
    fn nq(&self) -> usize {
        self.q_ref.len()
    }
    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [f64]) -> armkit::Result<()> {
        for k in 0..tau.len() {
            self.err[k] = self.q_ref[k] - input.q[k];
            tau[k] = self.kp * self.err[k] - self.kd * input.qd[k];
        }
        Ok(())
    }
    fn reset(&mut self) {}
    fn diagnostics(&self) -> armkit::control::Diagnostics<'_> {
        armkit::control::Diagnostics { reference: &self.q_ref, error: &self.err, ..Default::default() }
    }
}
