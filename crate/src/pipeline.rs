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
    /// Input triangles used (after dropping degenerate ones).
    pub triangles: usize,
    /// The placed input model as a triangle soup in the card frame at 90°, mm on the sheet
    /// (flattened xyz), for drawing a translucent ghost over the card.
    pub ghost: Vec<f32>,
}

/// Called between stages with the stage about to run and the share of the work done (0..1).
pub type Progress<'a> = &'a mut dyn FnMut(&'static str, f64);

#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Timing {
    pub stage: &'static str,
    pub ms: f64,
}

/// Runs the pipeline on an already imported mesh (glTF frame: Y up).
pub fn generate_mesh(_mesh: &crate::import::Mesh, _options: &Options, _progress: Progress) -> Result<Card> {
    unimplemented!("being written")
}

/// Runs import → place/voxelize → visible → realize → refine → layout → verify.
pub fn generate(files: &[InputFile], options: &Options) -> Result<Card> {
    generate_with(files, options, &mut |_, _| {})
}

/// [`generate`] with a progress callback.
pub fn generate_with(_files: &[InputFile], _options: &Options, _progress: Progress) -> Result<Card> {
    unimplemented!("being written")
}
