//! What a test does when an optional oracle is missing (Python, Pinocchio, example-robot-data): on a
//! developer's machine it says so and returns; when the environment variable `CI` is set (`.ci/run` sets
//! it) it fails, so that a CI run cannot report "ok" for a comparison that never ran.

/// True when `CI` is set to anything but "", "0", "false" or "no".
pub fn in_ci() -> bool {
    std::env::var("CI").map(|v| !matches!(v.trim().to_lowercase().as_str(), "" | "0" | "false" | "no")).unwrap_or(false)
}

/// Reports a missing oracle: panics under CI, else prints `skipped: {what}` (the caller then returns).
pub fn missing(what: &str) {
    assert!(!in_ci(), "{what}: CI is set, so every test dependency must be installed");
    eprintln!("skipped: {what}");
}
