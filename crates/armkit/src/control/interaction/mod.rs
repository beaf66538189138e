//! Interaction control: explicit force control ([`ForceMotion`], behind the Python classes `DirectForce`
//! and `HybridForceMotion`), impedance ([`Impedance`]) and admittance ([`Admittance`]), on top of the
//! frame quantities of [`crate::control::task`]. Each reads the force/torque sensor through
//! [`crate::control::task::TaskCore::evaluate`] (world axes, moment about the controlled frame's origin).

pub mod admittance;
pub mod force;
pub mod impedance;

pub use admittance::Admittance;
pub use force::ForceMotion;
pub use impedance::Impedance;
