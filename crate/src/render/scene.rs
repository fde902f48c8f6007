//! The scene: GPU buffers and view state shared by the canvas and the offscreen renderer.

use super::camera::{card_to_world, pose_f32, ray_triangle, Camera};
use super::device::Gpu;
use super::pipelines::{rgb, Pipelines, Uniforms, DEPTH_FORMAT};
use super::{BACKGROUND, PAPER_HORIZONTAL, PAPER_VERTICAL};
use crate::folded::FoldedMesh;
use glam::Vec3;
use wgpu::util::DeviceExt;

struct MeshBuffers {
    vertices: wgpu::Buffer,
    pub(super) indices: wgpu::Buffer,
    index_count: u32,
    pub(super) lines: Option<(wgpu::Buffer, u32)>,
}

pub(super) struct Scene {
    pub(super) gpu: Gpu,
    pipes: Pipelines,
    pub(super) mesh: FoldedMesh,
    mesh_buffers: Option<MeshBuffers>,
    pub(super) ghost: Option<(wgpu::Buffer, u32)>,
    pub(super) angle: f32,
    pub(super) highlight: i32,
    pub(super) camera: Camera,
    framed: bool,
    pub(super) width: u32,
    pub(super) height: u32,
    depth: wgpu::TextureView,
}

fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn depth_view(device: &wgpu::Device, width: u32, height: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("popup depth"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default())
}

/// Checks a mesh for consistency (every index in range, lengths matching).
pub fn validate_mesh(m: &FoldedMesh) -> Result<(), String> {
    if !m.positions.len().is_multiple_of(3) {
        return Err(format!("positions: length {} is not a multiple of 3", m.positions.len()));
    }
    let n = m.positions.len() / 3;
    if m.orientation.len() != n {
        return Err(format!("orientation: {} entries for {n} vertices", m.orientation.len()));
    }
    if m.patch.len() != n {
        return Err(format!("patch: {} entries for {n} vertices", m.patch.len()));
    }
    if !m.colour.is_empty() && m.colour.len() != 4 * n {
        return Err(format!(
            "colour: {} bytes for {n} vertices (expected 4 each, or none)",
            m.colour.len()
        ));
    }
    if !m.indices.len().is_multiple_of(3) {
        return Err(format!("indices: length {} is not a multiple of 3", m.indices.len()));
    }
    if let Some(bad) = m.indices.iter().find(|&&i| i as usize >= n) {
        return Err(format!("indices: {bad} out of range for {n} vertices"));
    }
    if m.lines.len() != 6 * m.line_kind.len() {
        return Err(format!(
            "lines: {} floats for {} line kinds (expected 6 per segment)",
            m.lines.len(),
            m.line_kind.len()
        ));
    }
    Ok(())
}

/// The mesh's bounds if they are usable, else the bounds of its finite positions.
pub(super) fn usable_bounds(m: &FoldedMesh) -> [f32; 6] {
    let b = m.bounds;
    if b.iter().all(|v| v.is_finite()) && (0..3).all(|a| b[a] <= b[a + 3]) && b != [0.0; 6] {
        return b;
    }
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in m.positions.chunks_exact(3) {
        if p.iter().all(|v| v.is_finite()) {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
    }
    if lo[0].is_finite() {
        [lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]]
    } else {
        [-100.0, 0.0, 0.0, 100.0, 100.0, 100.0]
    }
}

impl Scene {
    pub(super) fn new(gpu: Gpu, format: wgpu::TextureFormat, width: u32, height: u32) -> Scene {
        let pipes = Pipelines::new(&gpu.device, format);
        let depth = depth_view(&gpu.device, width, height);
        Scene {
            gpu,
            pipes,
            mesh: FoldedMesh::default(),
            mesh_buffers: None,
            ghost: None,
            angle: 90.0,
            highlight: -1,
            camera: Camera::framing([-100.0, 0.0, 0.0, 100.0, 100.0, 100.0]),
            framed: false,
            width,
            height,
            depth,
        }
    }

    pub(super) fn clamp_size(&self, width: u32, height: u32) -> (u32, u32) {
        let max = self.gpu.device.limits().max_texture_dimension_2d.max(1);
        (width.clamp(1, max), height.clamp(1, max))
    }

    pub(super) fn resize(&mut self, width: u32, height: u32) {
        if (width, height) != (self.width, self.height) {
            self.width = width;
            self.height = height;
            self.depth = depth_view(&self.gpu.device, width, height);
        }
    }

    pub(super) fn check_size(&self, bytes: usize) -> Result<(), String> {
        let max = self.gpu.device.limits().max_buffer_size;
        if bytes as u64 > max {
            Err(format!("mesh too large for the GPU: {bytes} bytes in one buffer, limit {max}"))
        } else {
            Ok(())
        }
    }

    pub(super) fn set_mesh(&mut self, mesh: FoldedMesh) -> Result<(), String> {
        validate_mesh(&mesh)?;
        let device = &self.gpu.device;
        let n = mesh.positions.len() / 3;
        let mut verts = Vec::with_capacity(n * 9);
        for i in 0..n {
            verts.extend_from_slice(&mesh.positions[3 * i..3 * i + 3]);
            verts.push(if mesh.orientation[i] == 0 { 0.0 } else { 1.0 });
            verts.push(mesh.patch[i] as f32);
            // The face's colour (sRGB, alpha 1), or alpha 0: the paper tints.
            match mesh.colour.get(4 * i..4 * i + 4) {
                Some(c) => verts.extend(c.iter().map(|&v| v as f32 / 255.0)),
                None => verts.extend_from_slice(&[0.0; 4]),
            }
        }
        let mut segs = Vec::with_capacity(mesh.line_kind.len() * 7);
        for (k, seg) in mesh.line_kind.iter().zip(mesh.lines.chunks_exact(6)) {
            segs.extend_from_slice(seg);
            segs.push(*k as f32);
        }
        self.check_size(verts.len() * 4)?;
        self.check_size(mesh.indices.len() * 4)?;
        self.check_size(segs.len() * 4)?;
        let index_count =
            u32::try_from(mesh.indices.len()).map_err(|_| "too many indices".to_string())?;
        self.mesh_buffers = if index_count == 0 && segs.is_empty() {
            None
        } else {
            let lines = (!segs.is_empty()).then(|| {
                let b = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("popup lines"),
                    contents: bytemuck::cast_slice(&segs),
                    usage: wgpu::BufferUsages::VERTEX,
                });
                (b, mesh.line_kind.len() as u32)
            });
            // Never zero-sized: a dummy element keeps the buffers valid for an empty list.
            let v: &[f32] = if verts.is_empty() { &[0.0; 5] } else { &verts };
            let ix: &[u32] = if mesh.indices.is_empty() { &[0, 0, 0] } else { &mesh.indices };
            Some(MeshBuffers {
                vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("popup vertices"),
                    contents: bytemuck::cast_slice(v),
                    usage: wgpu::BufferUsages::VERTEX,
                }),
                indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("popup indices"),
                    contents: bytemuck::cast_slice(ix),
                    usage: wgpu::BufferUsages::INDEX,
                }),
                index_count,
                lines,
            })
        };
        let bounds = usable_bounds(&mesh);
        if self.framed {
            self.camera.refit(bounds);
        } else {
            self.camera = Camera::framing(bounds);
            self.framed = true;
        }
        self.mesh = mesh;
        Ok(())
    }

    /// Triangle soup (9 floats a triangle, card frame, mm); a trailing partial triangle and
    /// triangles with non-finite coordinates are dropped.
    pub(super) fn set_ghost(&mut self, tris: Option<&[f32]>) -> Result<(), String> {
        let Some(tris) = tris else {
            self.ghost = None;
            return Ok(());
        };
        let mut out = Vec::with_capacity(tris.len() / 9 * 18);
        for t in tris.chunks_exact(9) {
            if !t.iter().all(|v| v.is_finite()) {
                continue;
            }
            let a = Vec3::new(t[0], t[1], t[2]);
            let b = Vec3::new(t[3], t[4], t[5]);
            let c = Vec3::new(t[6], t[7], t[8]);
            let n = (b - a).cross(c - a).normalize_or_zero();
            for p in [a, b, c] {
                out.extend_from_slice(&[p.x, p.y, p.z, n.x, n.y, n.z]);
            }
        }
        self.check_size(out.len() * 4)?;
        self.ghost = (!out.is_empty()).then(|| {
            let b = self.gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("popup ghost"),
                contents: bytemuck::cast_slice(&out),
                usage: wgpu::BufferUsages::VERTEX,
            });
            (b, (out.len() / 6) as u32)
        });
        Ok(())
    }

    pub(super) fn set_angle(&mut self, degrees: f32) {
        if degrees.is_finite() {
            self.angle = degrees.clamp(0.0, 180.0);
        }
    }

    pub(super) fn uniforms(&self) -> Uniforms {
        let aspect = self.width as f32 / self.height as f32;
        let eye = self.camera.eye(aspect);
        let (s, c) = self.angle.to_radians().sin_cos();
        let lift = 0.003 * self.camera.distance(aspect);
        let half_width = (self.height.min(self.width) as f32 / 450.0).clamp(0.75, 3.0);
        let paper = |c: [u8; 3]| {
            let v = rgb(c);
            [v[0], v[1], v[2], 1.0]
        };
        Uniforms {
            view_proj: self.camera.view_proj(aspect).to_cols_array_2d(),
            eye: [eye.x, eye.y, eye.z, lift],
            fold: [c, s, self.highlight as f32, if self.pipes.srgb { 1.0 } else { 0.0 }],
            viewport: [self.width as f32, self.height as f32, half_width, 0.0],
            paper_h: paper(PAPER_HORIZONTAL),
            paper_v: paper(PAPER_VERTICAL),
        }
    }

    fn clear_color(&self) -> wgpu::Color {
        let f = |c: u8| {
            let v = c as f64 / 255.0;
            if self.pipes.srgb {
                srgb_to_linear(v)
            } else {
                v
            }
        };
        wgpu::Color { r: f(BACKGROUND[0]), g: f(BACKGROUND[1]), b: f(BACKGROUND[2]), a: 1.0 }
    }

    /// Encodes one frame into `target` (which must be `self.width` × `self.height`).
    pub(super) fn encode(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView) {
        self.gpu.queue.write_buffer(&self.pipes.uniforms, 0, bytemuck::bytes_of(&self.uniforms()));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("popup frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(self.clear_color()),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.pipes.bind_group, &[]);
        if let Some(mb) = &self.mesh_buffers {
            if mb.index_count > 0 {
                pass.set_pipeline(&self.pipes.faces);
                pass.set_vertex_buffer(0, mb.vertices.slice(..));
                pass.set_index_buffer(mb.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..mb.index_count, 0, 0..1);
            }
            if let Some((lines, count)) = &mb.lines {
                pass.set_pipeline(&self.pipes.lines);
                pass.set_vertex_buffer(0, lines.slice(..));
                pass.draw(0..6, 0..*count);
            }
        }
        if let Some((ghost, count)) = &self.ghost {
            pass.set_pipeline(&self.pipes.ghost);
            pass.set_vertex_buffer(0, ghost.slice(..));
            pass.draw(0..*count, 0..1);
        }
    }

    /// The patch under pixel (`px`, `py`) of the target, or −1: a CPU ray cast against the
    /// triangles posed at the current angle.
    pub(super) fn pick(&self, px: f32, py: f32) -> i32 {
        if !(px.is_finite() && py.is_finite()) {
            return -1;
        }
        let Some((o, d)) = self.camera.ray(px, py, self.width, self.height) else {
            return -1;
        };
        let m = &self.mesh;
        let vertex = |i: u32| {
            let i = i as usize * 3;
            card_to_world(pose_f32(
                [m.positions[i], m.positions[i + 1], m.positions[i + 2]],
                self.angle,
            ))
        };
        let mut best = (f32::INFINITY, -1i32);
        for t in m.indices.chunks_exact(3) {
            if let Some(dist) = ray_triangle(o, d, vertex(t[0]), vertex(t[1]), vertex(t[2])) {
                if dist < best.0 {
                    best = (dist, i32::try_from(m.patch[t[0] as usize]).unwrap_or(-1));
                }
            }
        }
        best.1
    }
}
