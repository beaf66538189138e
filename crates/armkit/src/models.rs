//! Embedded robot models that need no file: URDF descriptions written from published parameters (the
//! files in the repository's `models/` directory; each file's header comment cites its sources), and a
//! DH-table convenience.
//!
//! | name | robot | nq | default end effector |
//! |---|---|---|---|
//! | `panda` | Franka Emika Panda, no fingers | 7 | `panda_hand_tcp` |
//! | `ur5` | Universal Robots UR5 (CB) | 6 | `tool0` |
//! | `iiwa14` | KUKA LBR iiwa 14 R820 | 7 | `iiwa_link_ee` |
//! | `planar2r` | planar 2R test arm (l = 1.0, 0.8) | 2 | `tool` |
//! | `planar3r` | planar 3R test arm (l = 1.0, 0.8, 0.5) | 3 | `tool` |

use crate::model::{dh, DhConvention, DhRow, Model};
use crate::{Error, Result};

/// `(name, URDF text, default end-effector link)` of every embedded robot.
const EMBEDDED: [(&str, &str, &str); 5] = [
    ("panda", include_str!("../../../models/panda.urdf"), "panda_hand_tcp"),
    ("ur5", include_str!("../../../models/ur5.urdf"), "tool0"),
    ("iiwa14", include_str!("../../../models/iiwa14.urdf"), "iiwa_link_ee"),
    ("planar2r", include_str!("../../../models/planar2r.urdf"), "tool"),
    ("planar3r", include_str!("../../../models/planar3r.urdf"), "tool"),
];

const NAMES: [&str; 5] = [EMBEDDED[0].0, EMBEDDED[1].0, EMBEDDED[2].0, EMBEDDED[3].0, EMBEDDED[4].0];

/// Names of the embedded robots, in a fixed order.
pub fn names() -> &'static [&'static str] {
    &NAMES
}

fn entry(name: &str) -> Result<&'static (&'static str, &'static str, &'static str)> {
    EMBEDDED.iter().find(|e| e.0 == name).ok_or_else(|| Error::UnknownName {
        kind: "robot",
        name: name.into(),
        hint: crate::model::suggest(name, NAMES.iter().copied()),
    })
}

/// The URDF text of an embedded robot. Errors: [`Error::UnknownName`] for a name not in [`names`].
pub fn urdf(name: &str) -> Result<&'static str> {
    Ok(entry(name)?.1)
}

/// Loads an embedded robot (the whole tree), with its default end effector set (see the module table).
/// Errors: [`Error::UnknownName`] for a name not in [`names`].
pub fn load(name: &str) -> Result<Model> {
    let (_, text, ee) = entry(name)?;
    let mut builder = crate::io::urdf::parse_urdf(text)?;
    builder.end_effector = Some((*ee).into());
    builder.build()
}

/// A model from a DH table (see [`crate::model::dh`] for the conventions): links `base`, `link1` ..
/// `linkN`, joints `joint1` .. `jointN`, default end effector `linkN`.
/// Errors: an empty table, a non-finite entry, `lower > upper` or a bad inertial ([`Error::Model`]).
pub fn from_dh(name: &str, rows: &[DhRow], convention: DhConvention) -> Result<Model> {
    dh::builder_from_dh(name, rows, convention)?.build()
}
