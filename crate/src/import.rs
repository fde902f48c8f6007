//! Import (DESIGN §3.1): every triangle of a glTF 2.0 scene in world space.
//! Being written; see the contract in `load`.

use crate::error::Result;
use crate::options::Limits;
use crate::pipeline::InputFile;

/// Triangles in the file's own world space (glTF: Y up, metres), node transforms applied,
/// wound counter-clockwise seen from the front (mirroring transforms flipped back).
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    pub triangles: Vec<[[f32; 3]; 3]>,
}

/// Loads the model among `files`: one `.glb`, or one `.gltf` with its external `.bin` files
/// matched by name. Never touches the file system or the network.
pub fn load(_files: &[InputFile], _limits: &Limits) -> Result<Mesh> {
    unimplemented!("being written")
}
