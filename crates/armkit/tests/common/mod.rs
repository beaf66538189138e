//! Helpers shared by several integration tests (each test includes this with `mod common;`).

pub mod alloc;
