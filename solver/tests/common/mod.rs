//! Shared helpers of the native-scale integration tests.
#![allow(dead_code)] // each test binary uses a different subset

use solver::material::{Material, MaterialSpec};

/// A material from `examples/`, validated.
pub fn example(name: &str) -> Material {
    let path = format!("{}/../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    MaterialSpec::from_json(&text).unwrap().validate().unwrap()
}

/// A material from `solver/tests/fixtures/` (lattices of our own, outside the built-in
/// examples), validated.
pub fn fixture(name: &str) -> Material {
    let path = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    MaterialSpec::from_json(&text).unwrap().validate().unwrap()
}
