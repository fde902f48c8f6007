//! Popup: origamic-architecture pop-up cards from 3D models.
//!
//! An implementation of Li, Shen, Huang, Ju and Hu, *Popup: Automatic Paper Architectures from
//! 3D Models* (SIGGRAPH 2010). Modules follow the pipeline in order (DESIGN §3); data flows one
//! way: bytes → triangles → grid → S0 → S → refined layout → exports and render meshes.
//!
//! The algorithm is plain Rust. The wasm boundary ([`wasm`]) and the wgpu renderer
//! ([`render`]) are thin outer layers compiled for the browser only (but for the render
//! camera, which builds and is tested natively).

pub mod card;
pub mod error;
pub mod options;

pub mod edit;
pub mod export;
pub mod folded;
pub mod import;
pub mod lattice;
pub mod layout;
pub mod openings;
pub mod realize;
pub mod refine;
pub mod verify;
pub mod visible;
pub mod voxelize;

pub mod fidelity;
pub mod pipeline;
pub mod placement;
pub mod sample;
pub mod view;

pub mod render;

#[cfg(target_arch = "wasm32")]
pub mod bench_wasm;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, ErrorKind};
pub use import::InputFile;
pub use options::Options;
pub use pipeline::{generate, Card};
