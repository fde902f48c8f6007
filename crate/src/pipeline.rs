//! The whole pipeline, stage by stage (DESIGN §3), with the time of each stage.

use crate::card::Depths;
use crate::error::Result;
use crate::fidelity::Fidelity;
use crate::layout::Layout;
use crate::options::Options;
use crate::verify::Report;
use serde::Serialize;

/// One input file: its name (used to match external buffers of a `.gltf`) and its bytes.
#[derive(Debug, Clone)]
pub struct InputFile {
    pub name: String,
    pub bytes: Vec<u8>,
}

/// A finished, verified card.
#[derive(Debug, Clone)]
pub struct Card {
    /// Edge of one cell in model units (metres for glTF).
    pub cell_size: f64,
    /// The visible surface S0 (paper §5.1).
    pub visible: Depths,
    /// The realizable surface S (paper §5.2).
    pub realized: Depths,
    pub layout: Layout,
    pub fidelity: Fidelity,
    pub report: Report,
    pub timings: Vec<Timing>,
    /// Input triangles used (after clipping away degenerate ones).
    pub triangles: usize,
}

#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Timing {
    pub stage: &'static str,
    pub ms: f64,
}

/// Runs the pipeline on an already imported mesh (glTF frame: Y up).
pub fn generate_mesh(_mesh: &crate::import::Mesh, _options: &Options) -> Result<Card> {
    unimplemented!("being written")
}

/// Runs import → place/voxelize → visible → realize → refine → layout → verify.
pub fn generate(_files: &[InputFile], _options: &Options) -> Result<Card> {
    unimplemented!("being written")
}
