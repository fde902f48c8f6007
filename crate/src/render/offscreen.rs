//! Offscreen rendering and pixel read-back (tests, thumbnails).

use super::camera::Camera;
use super::device::{new_instance, Api, Gpu};
use super::renderer::sleep;
use super::scene::Scene;
use crate::folded::FoldedMesh;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::JsCast;
use web_sys::HtmlCanvasElement;

const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Renders into an offscreen RGBA8 texture and reads the pixels back.
pub struct Offscreen {
    pub(super) scene: Scene,
    pub(super) target: wgpu::Texture,
    // WebGL: the context lives in the surface's canvas; keep it alive.
    _surface: Option<wgpu::Surface<'static>>,
}

impl std::fmt::Debug for Offscreen {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (backend, size) = (self.backend(), self.size());
        f.debug_struct("Offscreen").field("backend", &backend).field("size", &size).finish()
    }
}

impl Offscreen {
    /// A renderer of `width` × `height` pixels on exactly `api` (no fallback).
    pub async fn new(api: Api, width: u32, height: u32) -> Result<Offscreen, String> {
        let instance = new_instance(api).await?;
        let surface = if api == Api::WebGl2 {
            // WebGL2 adapters come from a canvas context; a detached canvas will do.
            let target = match web_sys::window().and_then(|w| w.document()) {
                Some(doc) => {
                    let c: HtmlCanvasElement = doc
                        .create_element("canvas")
                        .map_err(|e| format!("createElement: {e:?}"))?
                        .dyn_into()
                        .map_err(|_| "not a canvas".to_string())?;
                    c.set_width(width.max(1));
                    c.set_height(height.max(1));
                    wgpu::SurfaceTarget::Canvas(c)
                }
                None => wgpu::SurfaceTarget::OffscreenCanvas(
                    web_sys::OffscreenCanvas::new(width.max(1), height.max(1))
                        .map_err(|e| format!("OffscreenCanvas: {e:?}"))?,
                ),
            };
            Some(
                instance
                    .create_surface(target)
                    .map_err(|e| format!("WebGL2: cannot create a context: {e}"))?,
            )
        } else {
            None
        };
        let gpu = Gpu::open(instance, api, surface.as_ref()).await?;
        let max = gpu.device.limits().max_texture_dimension_2d.max(1);
        let (w, h) = (width.clamp(1, max), height.clamp(1, max));
        let target = Self::make_target(&gpu.device, w, h);
        let scene = Scene::new(gpu, OFFSCREEN_FORMAT, w, h);
        scene.gpu.take_errors()?;
        Ok(Offscreen { scene, target, _surface: surface })
    }

    fn make_target(device: &wgpu::Device, width: u32, height: u32) -> wgpu::Texture {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some("popup offscreen"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: OFFSCREEN_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        })
    }

    /// "WebGPU" or "WebGL2".
    pub fn backend(&self) -> &'static str {
        self.scene.gpu.api.name()
    }

    pub fn size(&self) -> (u32, u32) {
        (self.scene.width, self.scene.height)
    }

    pub fn resize(&mut self, width: u32, height: u32) {
        let (w, h) = self.scene.clamp_size(width, height);
        if (w, h) != self.size() {
            self.target = Self::make_target(&self.scene.gpu.device, w, h);
            self.scene.resize(w, h);
        }
    }

    pub fn set_card(&mut self, mesh: &FoldedMesh) -> Result<(), String> {
        self.scene.set_mesh(mesh.clone())
    }

    pub fn set_ghost(&mut self, triangles: Option<&[f32]>) -> Result<(), String> {
        self.scene.set_ghost(triangles)
    }

    pub fn set_angle(&mut self, degrees: f32) {
        self.scene.set_angle(degrees);
    }

    pub fn set_highlight(&mut self, patch: i32) {
        self.scene.highlight = patch.max(-1);
    }

    pub fn camera(&self) -> &Camera {
        &self.scene.camera
    }

    pub fn camera_mut(&mut self) -> &mut Camera {
        &mut self.scene.camera
    }

    /// Pixel coordinates of a card point given at 90°, posed at the current angle.
    pub fn project(&self, p: [f32; 3]) -> Option<[f32; 2]> {
        self.scene.camera.project_card(p, self.scene.angle, self.scene.width, self.scene.height)
    }

    /// The patch under pixel (`x`, `y`), or −1.
    pub fn pick(&self, x: f32, y: f32) -> i32 {
        self.scene.pick(x, y)
    }

    /// Renders one frame and returns its pixels: RGBA8, rows top to bottom, `width * 4` bytes
    /// a row.
    pub async fn render_pixels(&mut self) -> Result<Vec<u8>, String> {
        let (w, h) = self.size();
        let gpu = &self.scene.gpu;
        let unpadded = w * 4;
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let bpr = unpadded.div_ceil(align) * align;
        let size = bpr as u64 * h as u64;
        self.scene.check_size(size as usize)?;
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("popup readback"),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let view = self.target.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("popup offscreen"),
        });
        self.scene.encode(&mut encoder, &view);
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.target,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(bpr),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        );
        gpu.queue.submit([encoder.finish()]);
        gpu.take_errors()?;

        // WebGL: poll(Wait) times out and the callback never runs; poll and yield instead.
        let done: Rc<RefCell<Option<Result<(), wgpu::BufferAsyncError>>>> = Rc::default();
        let slot = done.clone();
        readback.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            *slot.borrow_mut() = Some(r);
        });
        let start = js_sys::Date::now();
        loop {
            let _ = gpu.device.poll(wgpu::PollType::Poll);
            if let Some(r) = done.borrow_mut().take() {
                r.map_err(|e| format!("mapping the readback buffer failed: {e}"))?;
                break;
            }
            if js_sys::Date::now() - start > 20_000.0 {
                return Err("timed out after 20 s waiting for the GPU readback".into());
            }
            sleep(1).await;
        }
        let mut pixels = Vec::with_capacity((unpadded * h) as usize);
        {
            let data = readback
                .slice(..)
                .get_mapped_range()
                .map_err(|e| format!("reading the readback buffer: {e}"))?;
            for row in data.chunks_exact(bpr as usize).take(h as usize) {
                pixels.extend_from_slice(&row[..unpadded as usize]);
            }
        }
        readback.unmap();
        gpu.take_errors()?;
        Ok(pixels)
    }
}

/// Renders `mesh` (and an optional ghost) at `angle_deg` from the default view into a
/// `width` × `height` offscreen texture on exactly `api`, and returns the RGBA8 pixels (rows
/// top to bottom).
pub async fn render_pixels(
    api: Api,
    mesh: &FoldedMesh,
    ghost: Option<&[f32]>,
    angle_deg: f32,
    width: u32,
    height: u32,
) -> Result<Vec<u8>, String> {
    let mut r = Offscreen::new(api, width, height).await?;
    r.set_card(mesh)?;
    r.set_ghost(ghost)?;
    r.set_angle(angle_deg);
    r.render_pixels().await
}
