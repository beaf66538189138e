//! URDF parsing (placeholder until the parser lands).

use crate::model::ModelBuilder;
use crate::Result;

/// Parses a URDF document into a [`ModelBuilder`].
pub fn parse_urdf(_xml: &str) -> Result<ModelBuilder> {
    Err(crate::Error::Unsupported("URDF parsing is not implemented yet".into()))
}
