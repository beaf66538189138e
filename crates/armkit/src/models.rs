//! Embedded robot models that need no file (placeholder).

use crate::model::{DhConvention, DhRow, Model};
use crate::{Error, Result};

/// Names of the embedded robots.
pub fn names() -> Vec<&'static str> {
    vec!["planar2r"]
}

/// Loads an embedded robot by name.
pub fn load(name: &str) -> Result<Model> {
    match name {
        "planar2r" => {
            let rows = [DhRow::revolute(1.0, 0.0, 0.0, 0.0), DhRow::revolute(0.8, 0.0, 0.0, 0.0)];
            let mut b = crate::model::dh::builder_from_dh("planar2r", &rows, DhConvention::Standard)?;
            b.links.push(crate::model::LinkSpec { name: "tool".into(), ..Default::default() });
            b.add_joint(crate::model::JointSpec::new(
                "tool_joint",
                crate::model::JointType::Fixed,
                "link2",
                "tool",
                crate::spatial::Se3::identity(),
            ));
            b.end_effector = Some("tool".into());
            b.build()
        }
        _ => Err(Error::UnknownName {
            kind: "robot",
            name: name.into(),
            hint: format!(" (known: {})", names().join(", ")),
        }),
    }
}
