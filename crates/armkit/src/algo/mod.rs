//! Algorithms as free functions over `(&Model, &mut Data, inputs)`, one family per file.

pub mod aba;
pub mod coriolis;
pub mod crba;
pub mod derivatives;
pub mod energy;
pub mod jacobian;
pub mod kinematics;
pub mod redundancy;
pub mod regressor;
pub mod rnea;
pub mod rnea_lanes;
pub mod singularity;
pub mod statics;
pub mod task_space;

pub use aba::*;
pub use coriolis::*;
pub use crba::*;
pub use derivatives::*;
pub use energy::*;
pub use jacobian::*;
pub use kinematics::*;
pub use regressor::{joint_torque_regressor, RegressorWorkspace};
pub use rnea::*;
pub use rnea_lanes::RneaLanes;
pub use statics::*;
pub use task_space::*;
