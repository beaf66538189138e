//! Helpers shared by several integration tests (each test includes this with `mod common;`).

// not every test crate that includes `common` uses all of them
#[allow(dead_code)]
pub mod alloc;
#[allow(dead_code)]
pub mod pd;
#[allow(dead_code)]
pub mod random_model;
#[allow(dead_code)]
pub mod sim;
