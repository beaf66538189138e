//! The URDF reader's fuzz target: arbitrary bytes (as text when UTF-8) into the URDF reader and the
//! model builder; when the document parses, chains between some of its links are built and their
//! forward kinematics evaluated at the neutral configuration. The contract: no panic.

use armkit::{algo, io::urdf, Data};

/// One fuzz input (see the module docs).
pub fn run(bytes: &[u8]) {
    let Ok(text) = std::str::from_utf8(bytes) else { return };
    let Ok(builder) = urdf::parse_urdf(text) else { return };
    let names: Vec<&str> = builder.links.iter().map(|l| l.name.as_str()).collect();
    let n = names.len();
    let mut chains = vec![(None, None), (Some(names[0]), None), (None, Some(names[n - 1]))];
    chains.push((Some(names[n / 2]), Some(names[n - 1])));
    chains.push((Some(names[n - 1]), Some(names[0])));
    for (base, tip) in chains {
        if let Ok(model) = builder.build_chain(base, tip) {
            let mut data = Data::new(&model);
            algo::forward_kinematics_frames(&model, &mut data, &model.neutral());
        }
    }
    let _ = urdf::model_from_urdf(text, None, None);
}
