//! libFuzzer driver of [`armkit_fuzz::urdf::run`], seeded with the embedded robots and a dictionary.
//!
//! Run (nightly, from the repository root):
//!     mkdir -p fuzz/corpus/urdf && cp models/*.urdf fuzz/corpus/urdf/
//!     cargo +nightly fuzz run --features libfuzzer urdf fuzz/corpus/urdf -- -dict=fuzz/urdf.dict -max_len=20000 -timeout=10
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| armkit_fuzz::urdf::run(bytes));
