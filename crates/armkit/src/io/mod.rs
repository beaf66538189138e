//! Robot description formats: text in, [`crate::model::ModelBuilder`] out.

pub mod files;
pub mod urdf;
