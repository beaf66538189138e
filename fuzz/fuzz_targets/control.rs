//! libFuzzer driver of [`armkit_fuzz::control::run`] (see its docs for the scenario and the contract).
//!
//! Run (nightly, from the repository root):
//!     cargo +nightly fuzz run --features libfuzzer control fuzz/corpus/control fuzz/seeds/control -- -max_total_time=600
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| armkit_fuzz::control::run(bytes));
