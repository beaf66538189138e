//! Arbitrary bytes (as text when UTF-8) into the URDF reader and the model builder: nothing may panic.
//! When the document parses, also build chains between some of its links and run forward kinematics
//! at the neutral configuration.
//!
//! Run (stable toolchain, from `fuzz/`), seeding the corpus with the embedded robots:
//!     mkdir -p corpus/urdf && cp ../models/*.urdf corpus/urdf/
//!     RUSTC_BOOTSTRAP=1 cargo fuzz run -O urdf corpus/urdf -- -dict=urdf.dict -max_len=20000 -timeout=10
#![no_main]

use armkit::{algo, io::urdf, Data};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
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
});
