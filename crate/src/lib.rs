//! Popup: origamic-architecture pop-up cards from 3D models.
//!
//! An implementation of Li, Shen, Huang, Ju and Hu, *Popup: Automatic Paper Architectures from
//! 3D Models* (SIGGRAPH 2010). Modules follow the pipeline in order (DESIGN §3); data flows one
//! way: bytes → triangles → grid → S0 → S → refined layout → exports and render meshes, and no
//! module imports one later in the pipeline.
//!
//! The algorithm is plain Rust. The wasm boundary ([`wasm`]) and the wgpu renderer
//! ([`render`]) are thin outer layers compiled for the browser only (but for the render
//! camera, which builds and is tested natively). On wasm the feature `generator` adds the
//! pipeline's exports (`generate`, …) and `render` the wgpu renderer: the page builds one
//! module of each (DESIGN §5).

#![forbid(unsafe_code)]

// In pipeline order: a module uses only the modules above it (tests apart).
pub mod error;
pub mod num;
pub mod options;
pub mod card;
pub mod import;
pub mod voxelize;
pub mod visible;
pub mod steps;
pub mod realize;
pub mod lattice;
pub mod refine;
pub mod outline;
pub mod support;
pub mod layout;
pub mod message;
pub mod verify;
pub mod colour;
pub mod folded;
pub mod export;
pub mod edit;
pub mod openings;
pub mod sample;
pub mod fidelity;
pub mod view;
pub mod cost;
pub mod par;
pub mod pipeline;
pub mod placement;

pub mod render;
#[cfg(target_arch = "wasm32")]
pub mod wasm;
#[cfg(all(target_arch = "wasm32", feature = "generator"))]
pub mod bench_wasm;

#[cfg(test)]
mod test_util;

pub use error::{Error, ErrorKind};
pub use import::InputFile;
pub use options::Options;
pub use pipeline::{generate, Card};
