//! Optimal control: the algebraic Riccati equations of the linear-quadratic regulator
//! ([`riccati`]: continuous and discrete).

pub mod riccati;

pub use riccati::{dlqr_gain, lqr_gain, solve_care, solve_dare, solve_lyapunov};
