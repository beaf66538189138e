//! libFuzzer driver of [`armkit_fuzz::sim::run`] (see its docs for the scenario and the contract).
//!
//! Run (nightly, from the repository root):
//!     cargo +nightly fuzz run --features libfuzzer sim fuzz/corpus/sim fuzz/seeds/sim -- -max_total_time=600
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| armkit_fuzz::sim::run(bytes));
