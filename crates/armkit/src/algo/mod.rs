//! Algorithms as free functions over `(&Model, &mut Data, inputs)`, one family per file.

pub mod jacobian;
pub mod kinematics;

pub use jacobian::*;
pub use kinematics::*;
