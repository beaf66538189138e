//! The simulator: integrates the forward dynamics of a "true" model with joint friction, limits, torque
//! saturation, environment contact and a force/torque sensor, with a [`crate::control::Controller`] (or
//! any closure) in the loop.
