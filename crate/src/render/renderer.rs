//! The renderer the page drives: browser helpers, the folded mesh read from JS, and the
//! canvas renderer exported to JS.

use super::camera::Camera;
use super::device::{new_instance, Api, Gpu};
use super::scene::{usable_bounds, validate_mesh, Scene};
use crate::folded::FoldedMesh;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::JsFuture;
use web_sys::HtmlCanvasElement;

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_name = setTimeout)]
    fn set_timeout(handler: &js_sys::Function, ms: i32) -> JsValue;
}

/// Yields to the browser's event loop for about `ms` milliseconds.
pub(super) async fn sleep(ms: i32) {
    let p = js_sys::Promise::new(&mut |resolve, _reject| {
        set_timeout(&resolve, ms);
    });
    let _ = JsFuture::from(p).await;
}

/// A fresh canvas with the old one's id, class, style, width and height, put in its place in
/// the DOM (a canvas keeps the first context type it was asked for).
fn replace_canvas(old: &HtmlCanvasElement) -> Result<HtmlCanvasElement, String> {
    let doc = web_sys::window()
        .and_then(|w| w.document())
        .or_else(|| old.owner_document())
        .ok_or("no document to create a canvas in")?;
    let new: HtmlCanvasElement = doc
        .create_element("canvas")
        .map_err(|e| format!("createElement: {e:?}"))?
        .dyn_into()
        .map_err(|_| "createElement('canvas') is not a canvas".to_string())?;
    new.set_id(&old.id());
    new.set_class_name(&old.class_name());
    if let Some(style) = old.get_attribute("style") {
        let _ = new.set_attribute("style", &style);
    }
    new.set_width(old.width());
    new.set_height(old.height());
    if old.parent_node().is_some() {
        old.replace_with_with_node_1(&new).map_err(|e| format!("replaceWith: {e:?}"))?;
    }
    Ok(new)
}

fn pick_format(caps: &wgpu::SurfaceCapabilities) -> Option<wgpu::TextureFormat> {
    let ok = |f: &wgpu::TextureFormat| {
        matches!(
            f.remove_srgb_suffix(),
            wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Bgra8Unorm
        )
    };
    caps.formats
        .iter()
        .copied()
        .find(|f| ok(f) && !f.is_srgb())
        .or_else(|| caps.formats.iter().copied().find(ok))
        .or_else(|| caps.formats.first().copied())
}

struct Attempt {
    pub(super) gpu: Gpu,
    pub(super) surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
}

/// Why an attempt failed, and whether the canvas was touched (asked for a context).
struct AttemptError {
    pub(super) msg: String,
    touched: bool,
}

async fn attempt(api: Api, canvas: &HtmlCanvasElement) -> Result<Attempt, AttemptError> {
    let untouched = |msg: String| AttemptError { msg, touched: false };
    let touched = |msg: String| AttemptError { msg, touched: true };
    let instance = new_instance(api).await.map_err(untouched)?;
    let surface = instance
        .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
        .map_err(|e| touched(format!("{}: cannot use the canvas: {e}", api.name())))?;
    let gpu = Gpu::open(instance, api, Some(&surface)).await.map_err(touched)?;
    let caps = surface.get_capabilities(&gpu.adapter);
    let format = pick_format(&caps)
        .ok_or_else(|| touched(format!("{}: the canvas offers no format", api.name())))?;
    let alpha_mode = if caps.alpha_modes.contains(&wgpu::CompositeAlphaMode::Opaque) {
        wgpu::CompositeAlphaMode::Opaque
    } else {
        caps.alpha_modes.first().copied().unwrap_or(wgpu::CompositeAlphaMode::Auto)
    };
    let present_mode =
        if caps.present_modes.contains(&wgpu::PresentMode::Fifo) || caps.present_modes.is_empty() {
            wgpu::PresentMode::Fifo
        } else {
            caps.present_modes[0]
        };
    let max = gpu.device.limits().max_texture_dimension_2d.max(1);
    let config = wgpu::SurfaceConfiguration {
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        format,
        color_space: wgpu::SurfaceColorSpace::Auto,
        width: canvas.width().clamp(1, max),
        height: canvas.height().clamp(1, max),
        desired_maximum_frame_latency: 2,
        present_mode,
        alpha_mode,
        view_formats: vec![],
    };
    surface.configure(&gpu.device, &config);
    gpu.take_errors()
        .map_err(|e| touched(format!("{}: configuring the canvas failed: {e}", api.name())))?;
    Ok(Attempt { gpu, surface, config })
}

// ------------------------------------------------------------------------------------------
// JS input

fn field(obj: &JsValue, name: &str) -> Result<Option<JsValue>, String> {
    let v = js_sys::Reflect::get(obj, &JsValue::from_str(name))
        .map_err(|e| format!("{name}: {e:?}"))?;
    Ok((!v.is_undefined() && !v.is_null()).then_some(v))
}

macro_rules! typed_field {
    ($fn:ident, $arr:ty, $elem:ty) => {
        /// A typed array (or plain array of numbers) field; `None` when absent.
        fn $fn(obj: &JsValue, name: &str) -> Result<Option<Vec<$elem>>, String> {
            let Some(v) = field(obj, name)? else { return Ok(None) };
            if let Some(a) = v.dyn_ref::<$arr>() {
                Ok(Some(a.to_vec()))
            } else if js_sys::Array::is_array(&v) {
                Ok(Some(<$arr>::new(&v).to_vec()))
            } else {
                Err(format!("{name}: expected a {} or an array of numbers", stringify!($arr)))
            }
        }
    };
}
typed_field!(f32_field, js_sys::Float32Array, f32);
typed_field!(u8_field, js_sys::Uint8Array, u8);
typed_field!(u32_field, js_sys::Uint32Array, u32);

/// Reads the JS object given to `setCard` (see [`Renderer::set_card`]).
pub fn mesh_from_js(v: &JsValue) -> Result<FoldedMesh, String> {
    if !v.is_object() {
        return Err("setCard expects an object { positions, orientation, patch, indices, lines, lineKind, bounds }".into());
    }
    let need = |o: Option<Vec<f32>>, n: &str| o.ok_or_else(|| format!("{n}: missing"));
    let mut m = FoldedMesh {
        positions: need(f32_field(v, "positions")?, "positions")?,
        orientation: u8_field(v, "orientation")?.ok_or("orientation: missing")?,
        patch: u32_field(v, "patch")?.ok_or("patch: missing")?,
        indices: u32_field(v, "indices")?.ok_or("indices: missing")?,
        lines: f32_field(v, "lines")?.unwrap_or_default(),
        line_kind: match u8_field(v, "lineKind")? {
            Some(k) => k,
            None => u8_field(v, "line_kind")?.unwrap_or_default(),
        },
        bounds: [0.0; 6],
        colour: u8_field(v, "colour")?.unwrap_or_default(),
    };
    if let Some(b) = f32_field(v, "bounds")? {
        if b.len() != 6 {
            return Err(format!("bounds: expected 6 numbers, got {}", b.len()));
        }
        m.bounds.copy_from_slice(&b);
    }
    validate_mesh(&m)?;
    Ok(m)
}

// ------------------------------------------------------------------------------------------
// The canvas renderer (exported to JS)

/// The 3D view of the folded card on a canvas.
#[wasm_bindgen]
pub struct Renderer {
    pub(super) scene: Scene,
    pub(super) surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    canvas: HtmlCanvasElement,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("backend", &self.backend())
            .field("size", &(self.config.width, self.config.height))
            .finish_non_exhaustive()
    }
}

fn js_err(msg: impl AsRef<str>) -> JsError {
    JsError::new(msg.as_ref())
}

#[wasm_bindgen]
impl Renderer {
    /// Tries WebGPU, then WebGL2 (`prefer`: "webgpu", "webgl2" or nothing for automatic),
    /// those of them this module was built with (features `webgpu`, `webgl`).
    /// Before an attempt on a canvas that an earlier attempt asked for a context, the canvas is
    /// replaced in the DOM by a fresh one (same id, class, style, width, height); `canvas()`
    /// gives the one in use.
    #[wasm_bindgen(js_name = create)]
    pub async fn create(
        canvas: HtmlCanvasElement,
        prefer: Option<String>,
    ) -> Result<Renderer, JsError> {
        let order: &[Api] = match prefer.as_deref().map(str::trim) {
            None | Some("") | Some("auto") => &[Api::WebGpu, Api::WebGl2],
            Some(s) => match Api::parse(s) {
                Some(Api::WebGpu) => &[Api::WebGpu],
                Some(Api::WebGl2) => &[Api::WebGl2],
                None => {
                    return Err(js_err(format!(
                        "unknown backend {s:?}: use \"webgpu\", \"webgl2\" or nothing"
                    )))
                }
            },
        };
        let order: Vec<Api> = order.iter().copied().filter(|a| a.built()).collect();
        if order.is_empty() {
            return Err(js_err(format!(
                "this module has no {} backend: load the one built with it (web/pkg-webgpu or web/pkg-webgl)",
                prefer.as_deref().unwrap_or("graphics")
            )));
        }
        let mut canvas = canvas;
        let mut dirty = false;
        let mut errors = Vec::new();
        for api in order {
            // A failure on a canvas that already has another context type is worth one retry
            // on a fresh canvas.
            for retry in [false, true] {
                if dirty {
                    canvas = replace_canvas(&canvas).map_err(js_err)?;
                    dirty = false;
                }
                match attempt(api, &canvas).await {
                    Ok(a) => {
                        let (w, h) = (a.config.width, a.config.height);
                        let scene = Scene::new(a.gpu, a.config.format, w, h);
                        if let Err(e) = scene.gpu.take_errors() {
                            errors.push(format!("{}: {e}", api.name()));
                            dirty = true;
                            break;
                        }
                        return Ok(Renderer {
                            scene,
                            surface: a.surface,
                            config: a.config,
                            canvas,
                        });
                    }
                    Err(e) => {
                        errors.push(e.msg);
                        dirty |= e.touched;
                        if !e.touched || retry {
                            break;
                        }
                    }
                }
            }
        }
        Err(js_err(format!("no usable graphics backend:\n{}", errors.join("\n"))))
    }

    /// "WebGPU" or "WebGL2".
    pub fn backend(&self) -> String {
        self.scene.gpu.api.name().to_string()
    }

    /// The canvas in use (possibly a replacement of the one given to `create`).
    pub fn canvas(&self) -> HtmlCanvasElement {
        self.canvas.clone()
    }

    /// The folded card: `{ positions: Float32Array (xyz at 90°, mm), orientation: Uint8Array
    /// (0 horizontal, 1 vertical, per vertex), patch: Uint32Array (per vertex), indices:
    /// Uint32Array, lines: Float32Array (pairs of xyz), lineKind: Uint8Array (0 cut, 1 mountain,
    /// 2 valley), bounds: Float32Array(6) }`. Plain arrays of numbers are accepted too.
    /// The first card sets the default view; later ones keep the user's orbit and zoom.
    #[wasm_bindgen(js_name = setCard)]
    pub fn set_card(&mut self, mesh: JsValue) -> Result<(), JsError> {
        let m = mesh_from_js(&mesh).map_err(js_err)?;
        self.scene.set_mesh(m).map_err(js_err)
    }

    /// A triangle soup in the card frame (mm, 9 floats a triangle), drawn translucent as given;
    /// `undefined` removes it.
    #[wasm_bindgen(js_name = setGhost)]
    pub fn set_ghost(&mut self, positions: Option<js_sys::Float32Array>) {
        let v = positions.map(|p| p.to_vec());
        if let Err(e) = self.scene.set_ghost(v.as_deref()) {
            web_sys::console::warn_1(&format!("popup renderer: ghost dropped: {e}").into());
            self.scene.ghost = None;
        }
    }

    /// Opening angle in degrees: 180 flat, 90 standing, 0 closed (clamped to 0..180).
    #[wasm_bindgen(js_name = setAngle)]
    pub fn set_angle(&mut self, degrees: f32) {
        self.scene.set_angle(degrees);
    }

    /// Rotates the view by a pointer drag of (`dx`, `dy`) CSS pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.scene.camera.orbit(dx, dy);
    }

    /// `factor` > 1 zooms in, < 1 zooms out.
    pub fn zoom(&mut self, factor: f32) {
        self.scene.camera.zoom_by(factor);
    }

    /// Moves the view so the card follows a drag of (`dx`, `dy`) pixels.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let (w, h) = (self.scene.width, self.scene.height);
        self.scene.camera.pan_by(dx, dy, w, h);
    }

    /// Back to the default view of the current card.
    #[wasm_bindgen(js_name = resetView)]
    pub fn reset_view(&mut self) {
        self.scene.camera = Camera::framing(usable_bounds(&self.scene.mesh));
    }

    /// Tints one patch; −1 (or any negative) for none.
    #[wasm_bindgen(js_name = setHighlight)]
    pub fn set_highlight(&mut self, patch: i32) {
        self.scene.highlight = patch.max(-1);
    }

    /// The drawing-buffer size in device pixels (the page applies devicePixelRatio). Sets the
    /// canvas's width and height attributes.
    pub fn resize(&mut self, width: u32, height: u32) {
        let (w, h) = self.scene.clamp_size(width, height);
        if self.canvas.width() != w {
            self.canvas.set_width(w);
        }
        if self.canvas.height() != h {
            self.canvas.set_height(h);
        }
        if (w, h) != (self.config.width, self.config.height) {
            self.config.width = w;
            self.config.height = h;
            self.surface.configure(&self.scene.gpu.device, &self.config);
        }
        self.scene.resize(w, h);
    }

    /// Draws one frame. Returns the GPU errors raised since the last frame, if any.
    pub fn render(&mut self) -> Result<(), JsError> {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(())
            }
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.scene.gpu.device, &self.config);
                match self.surface.get_current_texture() {
                    wgpu::CurrentSurfaceTexture::Success(t)
                    | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
                    _ => return self.scene.gpu.take_errors().map_err(js_err),
                }
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                let e = self.scene.gpu.take_errors().err().unwrap_or_default();
                return Err(js_err(format!("cannot get the canvas texture: {e}")));
            }
        };
        let tex = &frame.texture;
        if (tex.width(), tex.height()) != (self.scene.width, self.scene.height) {
            self.scene.resize(tex.width().max(1), tex.height().max(1));
        }
        let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = self
            .scene
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("popup") });
        self.scene.encode(&mut encoder, &view);
        self.scene.gpu.queue.submit([encoder.finish()]);
        self.scene.gpu.queue.present(frame);
        self.scene.gpu.take_errors().map_err(js_err)
    }

    /// The patch under CSS pixel (`x`, `y`) of the canvas, or −1.
    #[wasm_bindgen(js_name = pickPatch)]
    pub fn pick_patch(&self, x: f32, y: f32) -> i32 {
        let (cw, ch) = (self.canvas.client_width(), self.canvas.client_height());
        let sx = if cw > 0 { self.scene.width as f32 / cw as f32 } else { 1.0 };
        let sy = if ch > 0 { self.scene.height as f32 / ch as f32 } else { 1.0 };
        self.scene.pick(x * sx, y * sy)
    }
}

impl Renderer {
    /// The camera (for tests and tools).
    pub fn camera(&self) -> &Camera {
        &self.scene.camera
    }

    /// Pixel coordinates in the drawing buffer of a card point given at 90°, at the current
    /// angle.
    pub fn project(&self, p: [f32; 3]) -> Option<[f32; 2]> {
        self.scene.camera.project_card(p, self.scene.angle, self.scene.width, self.scene.height)
    }
}
