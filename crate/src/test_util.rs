//! What the tests share: the shared test models of the repository's `tests/models`.
//!
//! One file for both kinds of test: the unit tests reach it as `crate::test_util`, and the
//! integration tests include this same file from `crate/tests/common`. So it uses only `std`
//! (no `crate::` path means the same thing in both). GLB files are written with
//! `sample::glb` and `sample::glb_container`.

/// The four CC0 models in `tests/models` (see the licence there).
pub const MODELS: [&str; 4] =
    ["building-garage.glb", "building-small-b.glb", "building-small-c.glb", "grass-trees-tall.glb"];

/// The path of the shared test model `name`.
pub fn model_path(name: &str) -> String {
    format!("{}/../tests/models/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The bytes of the shared test model `name`; panics, saying where the models live, when it
/// cannot be read.
pub fn model_bytes(name: &str) -> Vec<u8> {
    let path = model_path(name);
    std::fs::read(&path).unwrap_or_else(|e| {
        panic!("cannot read {path}: {e} (the test models live in tests/models of the repository)")
    })
}

/// A small deterministic generator for randomized tests (Knuth's MMIX linear congruence).
pub struct Lcg(pub u64);

impl Lcg {
    /// The next state (all 64 bits; the high ones are the better).
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0
    }
    /// A number below `n` (n > 0), from the high bits.
    pub fn below(&mut self, n: u64) -> u64 {
        (self.next_u64() >> 33) % n
    }
}
