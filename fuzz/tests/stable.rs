//! The stable driver of the fuzz targets (CI has no nightly toolchain): each target runs over its
//! checked-in seeds (`fuzz/seeds/TARGET`: inputs libFuzzer found interesting, and every reproducer of a
//! fixed finding), then over random byte strings from a seeded generator for a bounded time,
//! `ARMKIT_FUZZ_SECONDS` per target (default 20; `ARMKIT_FUZZ_SEED` picks the stream, default 1). A
//! panic fails the test and prints the input as hex, to be added to the seeds once fixed.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::time::{Duration, Instant};

use armkit::sim::Rng;

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn check(target: &str, body: fn(&[u8]), bytes: &[u8]) {
    if catch_unwind(AssertUnwindSafe(|| body(bytes))).is_err() {
        panic!("fuzz target {target} panicked on the input (hex) {}", hex(bytes));
    }
}

fn drive(target: &str, body: fn(&[u8]), max_len: usize) {
    let seeds = Path::new(env!("CARGO_MANIFEST_DIR")).join("seeds").join(target);
    let mut n_seeds = 0;
    if let Ok(dir) = std::fs::read_dir(&seeds) {
        let mut files: Vec<_> = dir.filter_map(|e| e.ok()).map(|e| e.path()).collect();
        files.sort();
        for f in files {
            check(target, body, &std::fs::read(&f).expect("a readable seed"));
            n_seeds += 1;
        }
    }
    let budget = Duration::from_secs(env_or("ARMKIT_FUZZ_SECONDS", 20));
    let mut rng = Rng::new(env_or("ARMKIT_FUZZ_SEED", 1) ^ target.len() as u64);
    let start = Instant::now();
    let mut n = 0u64;
    let mut bytes = Vec::with_capacity(max_len);
    while start.elapsed() < budget {
        let len = (rng.next_u64() % max_len as u64) as usize;
        bytes.clear();
        bytes.extend((0..len).map(|_| rng.next_u64() as u8));
        check(target, body, &bytes);
        n += 1;
    }
    println!("{target}: {n_seeds} seeds and {n} random inputs in {:.1} s, no panic", start.elapsed().as_secs_f64());
    assert!(n > 0 || budget.is_zero());
}

#[test]
fn sim_never_panics() {
    drive("sim", armkit_fuzz::sim::run, 1024);
}

#[test]
fn control_never_panics() {
    drive("control", armkit_fuzz::control::run, 1024);
}

#[test]
fn urdf_never_panics() {
    // random bytes are rarely a URDF: the seeds (the embedded robots, byte-flipped) carry this one
    drive("urdf", armkit_fuzz::urdf::run, 4096);
}
