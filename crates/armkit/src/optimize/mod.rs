//! Optimal control: the algebraic Riccati equations of the linear-quadratic regulator
//! ([`riccati`]: continuous and discrete), and control-limited DDP over the robot's dynamics ([`ddp`], with
//! its cost terms in [`costs`] and the box QP of its control step in [`boxqp`]).

pub mod boxqp;
pub mod costs;
pub mod ddp;
pub mod riccati;

pub use costs::{Cost, CostKind};
pub use ddp::{Ddp, DdpOptions, DdpProblem, StopReason};
pub use riccati::{dlqr_gain, lqr_gain, solve_care, solve_dare, solve_lyapunov};
