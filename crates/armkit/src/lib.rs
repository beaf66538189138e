//! # armkit
//!
//! Robot manipulators, from a URDF to a simulated, force-controlled task: kinematics, Jacobians,
//! inverse kinematics, dynamics, control and simulation.
//!
//! The design is Model / Data / free functions: an immutable [`Model`] (built once, shared between
//! threads), a per-thread scratch [`Data`], and algorithms `fn algo(&Model, &mut Data, inputs)` in
//! [`algo`] that allocate nothing.
//!
//! ```
//! use armkit::{algo, io, Data};
//! let model = armkit::models::load("planar2r").unwrap();
//! let mut data = Data::new(&model);
//! algo::forward_kinematics_frames(&model, &mut data, &[0.0, 0.0]);
//! let tool = model.frame_index("tool").unwrap();
//! assert!((data.world_from_frame[tool].trans.x - 1.8).abs() < 1e-12);
//! # let _ = io::urdf::parse_urdf;
//! ```

pub mod algo;
pub mod checked;
pub mod control;
pub mod data;
pub mod error;
pub mod identification;
pub mod ik;
pub mod io;
pub mod math;
pub mod model;
pub mod models;
pub mod optimize;
pub mod sim;
pub mod spatial;
pub mod trajectory;

pub use data::Data;
pub use error::{Error, Result};
pub use model::Model;
