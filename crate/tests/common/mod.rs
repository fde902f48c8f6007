//! What the integration tests share: the shared test models (the same file as the unit
//! tests' `test_util`), as input files, and options at a resolution.
// Each test binary uses some of these.
#![allow(dead_code, unused_imports)]

#[path = "../../src/test_util.rs"]
mod test_util;

pub use test_util::{model_bytes, model_path, MODELS};

use popup::{InputFile, Options};

/// An input file of `bytes` called `name`.
pub fn file(name: &str, bytes: Vec<u8>) -> InputFile {
    InputFile { name: name.into(), bytes }
}

/// The shared test model `name` as an input file.
pub fn shared(name: &str) -> InputFile {
    file(name, model_bytes(name))
}

/// The default options at resolution `n`.
pub fn opts(n: u32) -> Options {
    Options { resolution: n, ..Options::default() }
}
