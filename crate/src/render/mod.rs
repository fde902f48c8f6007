//! The 3D view: a thin wgpu renderer of the folded card, browser only (WebGPU, else WebGL2).
//!
//! No application logic lives here: the page hands over a [`FoldedMesh`] (the card at 90°), an
//! optional ghost (the input model as a triangle soup), the opening angle, the highlighted patch
//! and pointer gestures; the renderer draws and answers picking queries.
//!
//! Conventions (DESIGN §1, §3.7):
//! - The card frame is left-handed: X along the central fold to the viewer's right, Y towards
//!   the viewer, Z up. The render world is right-handed, X right, Y up, Z towards the viewer:
//!   world = (x, z, y). That map is a reflection, so winding flips; nothing here depends on
//!   winding: there is no back-face culling and lighting is two-sided.
//! - The opening angle θ is applied in the vertex shader with exactly Eq. 2: the point at
//!   (x, y, z) at 90° sits at (x, y + z·cos θ, z·sin θ). Normals in the card frame: (0, 0, 1)
//!   for horizontal faces, (0, sin θ, −cos θ) for vertical ones. [`Renderer::set_angle`] only
//!   updates a uniform.
//! - The ghost is drawn as given (the model at 90°, not folded: it is a solid, not paper),
//!   translucent, depth-tested against the card, without depth writes.
//!
//! Errors never panic: wgpu's uncaptured-error handler (which panics by default) is replaced
//! by one that logs to the console and records the message; [`Renderer::render`] returns the
//! recorded messages as a `JsError`.

pub mod camera;
#[cfg(all(target_arch = "wasm32", feature = "render"))]
mod device;
#[cfg(all(target_arch = "wasm32", feature = "render"))]
mod offscreen;
#[cfg(all(target_arch = "wasm32", feature = "render"))]
mod pipelines;
#[cfg(all(target_arch = "wasm32", feature = "render"))]
mod renderer;
#[cfg(all(target_arch = "wasm32", feature = "render"))]
mod scene;

pub use camera::{card_to_world, pose_f32, Camera};
#[cfg(all(target_arch = "wasm32", feature = "render"))]
pub use device::Api;
#[cfg(all(target_arch = "wasm32", feature = "render"))]
pub use offscreen::{render_pixels, Offscreen};
#[cfg(all(target_arch = "wasm32", feature = "render"))]
pub use renderer::{mesh_from_js, Renderer};
#[cfg(all(target_arch = "wasm32", feature = "render"))]
pub use scene::validate_mesh;

/// The clear colour, as 8-bit sRGB: a neutral light grey with a hint of blue.
pub const BACKGROUND: [u8; 3] = [200, 204, 211];
/// Paper colour of horizontal faces (ground-parallel), 8-bit sRGB, before lighting.
pub const PAPER_HORIZONTAL: [u8; 3] = [247, 242, 230];
/// Paper colour of vertical faces (backdrop-parallel), 8-bit sRGB, before lighting.
pub const PAPER_VERTICAL: [u8; 3] = [240, 232, 216];
