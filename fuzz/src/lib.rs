//! The bodies of armkit's fuzz targets, as plain functions of a byte string so that both drivers run
//! them: `cargo +nightly fuzz run --features libfuzzer TARGET` (libFuzzer, coverage-guided; the
//! `fuzz_targets/*.rs` binaries) and the stable `cargo test -p armkit-fuzz` (tests/stable.rs: the
//! checked-in seeds plus seeded random bytes for a bounded time), which CI runs.
//!
//! Each body decodes the bytes into a scenario with [`arbitrary::Unstructured`] (running out of bytes
//! gives zeros, so every input decodes) and asserts the contract of issue 20: no panic, no hang (every
//! run is bounded in steps), and either an `Err` or an `Ok` whose outputs are finite.

pub mod control;
pub mod gen;
pub mod sim;
pub mod urdf;
