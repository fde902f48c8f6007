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

use crate::fold::FoldedMesh;
use glam::{Mat4, Vec3, Vec4};
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::{Arc, Mutex};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::JsFuture;
use web_sys::HtmlCanvasElement;
use wgpu::util::DeviceExt;

/// The clear colour, as 8-bit sRGB: a neutral light grey with a hint of blue.
pub const BACKGROUND: [u8; 3] = [200, 204, 211];
/// Paper colour of horizontal faces (ground-parallel), 8-bit sRGB, before lighting.
pub const PAPER_HORIZONTAL: [u8; 3] = [247, 242, 230];
/// Paper colour of vertical faces (backdrop-parallel), 8-bit sRGB, before lighting.
pub const PAPER_VERTICAL: [u8; 3] = [240, 232, 216];

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;
/// Vertical field of view of the camera.
const FOV_Y: f32 = 0.55; // ≈ 31.5°
const DEFAULT_YAW: f32 = 0.35; // ≈ 20° to the right of the card's axis of symmetry
const DEFAULT_PITCH: f32 = 0.72; // ≈ 41° above the horizon: roughly along (0, −1, −1)
const ORBIT_RAD_PER_PX: f32 = 0.008;
const MAX_PITCH: f32 = 1.55;
/// Share of the view the default framing fills.
const FILL: f32 = 0.9;

// ------------------------------------------------------------------------------------------
// Backends

/// A graphics API of the browser.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Api {
    WebGpu,
    WebGl2,
}

impl Api {
    /// "WebGPU" or "WebGL2".
    pub fn name(self) -> &'static str {
        match self {
            Api::WebGpu => "WebGPU",
            Api::WebGl2 => "WebGL2",
        }
    }

    /// Parses "webgpu" / "webgl2" (any case).
    pub fn parse(s: &str) -> Option<Api> {
        match s.trim().to_ascii_lowercase().as_str() {
            "webgpu" => Some(Api::WebGpu),
            "webgl2" | "webgl" => Some(Api::WebGl2),
            _ => None,
        }
    }

    fn backends(self) -> wgpu::Backends {
        match self {
            Api::WebGpu => wgpu::Backends::BROWSER_WEBGPU,
            Api::WebGl2 => wgpu::Backends::GL,
        }
    }
}

/// An instance restricted to one API. For WebGPU it first checks that the browser really has
/// an adapter (Chromium on Linux may expose `navigator.gpu` without one).
async fn new_instance(api: Api) -> Result<wgpu::Instance, String> {
    if api == Api::WebGpu && !wgpu::util::is_browser_webgpu_supported().await {
        return Err(
            "WebGPU is not available: navigator.gpu is missing or requestAdapter() gave no adapter"
                .into(),
        );
    }
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = api.backends();
    Ok(wgpu::Instance::new(desc))
}

type ErrorLog = Arc<Mutex<Vec<String>>>;

/// Adapter, device and queue, with the uncaptured-error handler installed.
struct Gpu {
    _instance: wgpu::Instance,
    adapter: wgpu::Adapter,
    device: wgpu::Device,
    queue: wgpu::Queue,
    api: Api,
    errors: ErrorLog,
}

impl Gpu {
    async fn open(
        instance: wgpu::Instance,
        api: Api,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, String> {
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: surface,
                ..Default::default()
            })
            .await
            .map_err(|e| format!("{}: no adapter: {e}", api.name()))?;
        let got = match adapter.get_info().backend {
            wgpu::Backend::BrowserWebGpu => Api::WebGpu,
            wgpu::Backend::Gl => Api::WebGl2,
            other => return Err(format!("unexpected backend {other:?}")),
        };
        if got != api {
            return Err(format!("asked for {} but got a {} adapter", api.name(), got.name()));
        }
        let limits = wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits());
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("popup"),
                required_features: wgpu::Features::empty(),
                required_limits: limits,
                ..Default::default()
            })
            .await
            .map_err(|e| format!("{}: no device: {e}", api.name()))?;
        let errors: ErrorLog = Arc::default();
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let msg = e.to_string();
            web_sys::console::error_1(&format!("popup renderer: {msg}").into());
            if let Ok(mut v) = sink.lock() {
                if v.len() < 8 {
                    v.push(msg);
                }
            }
        }));
        device.set_device_lost_callback(|reason, msg| {
            if reason == wgpu::DeviceLostReason::Destroyed {
                return;
            }
            web_sys::console::warn_1(
                &format!("popup renderer: device lost ({reason:?}): {msg}").into(),
            );
        });
        Ok(Gpu { _instance: instance, adapter, device, queue, api, errors })
    }

    /// The errors recorded since the last call, as one message.
    fn take_errors(&self) -> Result<(), String> {
        let msgs = match self.errors.lock() {
            Ok(mut v) => std::mem::take(&mut *v),
            Err(_) => return Err("renderer error log poisoned".into()),
        };
        if msgs.is_empty() {
            Ok(())
        } else {
            Err(msgs.join("\n"))
        }
    }
}

// ------------------------------------------------------------------------------------------
// Camera

/// Card frame → render world: (x, y, z) ↦ (x, z, y).
#[inline]
pub fn card_to_world(p: [f32; 3]) -> Vec3 {
    Vec3::new(p[0], p[2], p[1])
}

/// Eq. 2 in f32 (the same formula as [`crate::fold::pose`] and the vertex shader).
#[inline]
pub fn pose_f32(p: [f32; 3], theta_deg: f32) -> [f32; 3] {
    let (s, c) = theta_deg.to_radians().sin_cos();
    [p[0], p[1] + p[2] * c, p[2] * s]
}

/// Right-handed view matrix (camera looks along −Z).
fn look_at_rh(eye: Vec3, center: Vec3, up: Vec3) -> Mat4 {
    let f = (center - eye).normalize_or_zero();
    let s = f.cross(up).normalize_or_zero();
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// Right-handed perspective projection with depth in 0..1 (WebGPU's convention, which wgpu
/// also uses on WebGL).
fn perspective_rh(fov_y: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let f = 1.0 / (0.5 * fov_y).tan();
    let r = far / (near - far);
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, r, -1.0),
        Vec4::new(0.0, 0.0, r * near, 0.0),
    )
}

/// The camera's (back, right, up) unit vectors for an azimuth and elevation.
fn basis(yaw: f32, pitch: f32) -> (Vec3, Vec3, Vec3) {
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let back = Vec3::new(cp * sy, sp, cp * cy);
    let right = Vec3::new(cy, 0.0, -sy);
    (back, right, back.cross(right))
}

/// An orbit camera around a target in the render world.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Centre of the framed bounds (world).
    pub center: Vec3,
    /// Half extents of the framed bounds (world, mm).
    pub half: Vec3,
    /// Radius of the framed bounds (world units = mm), > 0.
    pub radius: f32,
    /// Azimuth about world Y, radians; 0 looks straight at the card's front.
    pub yaw: f32,
    /// Elevation above the horizon, radians.
    pub pitch: f32,
    /// Distance multiplier (1 = framed; smaller is closer).
    pub zoom: f32,
    /// Target offset from `center`, in units of `radius` (world directions).
    pub pan: Vec3,
}

impl Camera {
    /// The default view framing `bounds` (card frame, min xyz then max xyz) from the front
    /// above, slightly from the right.
    pub fn framing(bounds: [f32; 6]) -> Camera {
        let mut c = Camera {
            center: Vec3::ZERO,
            half: Vec3::splat(50.0),
            radius: 100.0,
            yaw: DEFAULT_YAW,
            pitch: DEFAULT_PITCH,
            zoom: 1.0,
            pan: Vec3::ZERO,
        };
        c.refit(bounds);
        c
    }

    /// Re-centres on new bounds, keeping the orientation, zoom and (relative) pan.
    pub fn refit(&mut self, bounds: [f32; 6]) {
        if bounds.iter().all(|v| v.is_finite()) && (0..3).all(|a| bounds[a] <= bounds[a + 3]) {
            let lo = card_to_world([bounds[0], bounds[1], bounds[2]]);
            let hi = card_to_world([bounds[3], bounds[4], bounds[5]]);
            self.center = (lo + hi) * 0.5;
            self.half = (hi - lo) * 0.5;
            self.radius = self.half.length().max(1e-3);
        }
    }

    fn half_fov(aspect: f32) -> (f32, f32) {
        let hy = FOV_Y * 0.5;
        let hx = (hy.tan() * aspect).atan();
        (hy, hx)
    }

    /// Distance from the eye to the target for a target of this aspect ratio: the distance at
    /// which the bounds' corners fill about 90 % of the view from the default direction (so
    /// orbiting does not dolly), times `zoom`.
    pub fn distance(&self, aspect: f32) -> f32 {
        let (hy, hx) = Self::half_fov(aspect.max(1e-3));
        let (ty, tx) = (hy.tan() * FILL, hx.tan() * FILL);
        let (back, right, up) = basis(DEFAULT_YAW, DEFAULT_PITCH);
        let mut d: f32 = 0.0;
        for i in 0..8 {
            let s = Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            let r = self.half * s;
            let z = r.dot(back);
            d = d.max(z + r.dot(right).abs() / tx).max(z + r.dot(up).abs() / ty);
        }
        self.zoom * d.max(self.radius * 0.5)
    }

    pub fn target(&self) -> Vec3 {
        self.center + self.pan * self.radius
    }

    /// Unit vector from the target to the eye.
    pub fn back(&self) -> Vec3 {
        basis(self.yaw, self.pitch).0
    }

    pub fn eye(&self, aspect: f32) -> Vec3 {
        self.target() + self.back() * self.distance(aspect)
    }

    pub fn view(&self, aspect: f32) -> Mat4 {
        look_at_rh(self.eye(aspect), self.target(), Vec3::Y)
    }

    pub fn proj(&self, aspect: f32) -> Mat4 {
        let aspect = aspect.max(1e-3);
        // Every opening angle stays within about 2.5 radii of the 90° centre.
        let reach = 3.0 * self.radius;
        let d = (self.eye(aspect) - self.center).length();
        let far = d + reach;
        let near = (d - reach).max(far * 2e-3);
        perspective_rh(FOV_Y, aspect, near, far)
    }

    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.proj(aspect) * self.view(aspect)
    }

    /// Pixel coordinates (origin top-left, y down) of a world point in a target of
    /// `width` × `height` pixels; `None` behind the eye.
    pub fn project_world(&self, p: Vec3, width: u32, height: u32) -> Option<[f32; 2]> {
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        let c = self.view_proj(w / h) * p.extend(1.0);
        if c.w <= 1e-6 {
            return None;
        }
        let n = c.truncate() / c.w;
        Some([(n.x + 1.0) * 0.5 * w, (1.0 - n.y) * 0.5 * h])
    }

    /// Pixel coordinates of a card point given at 90°, posed at `angle_deg`.
    pub fn project_card(
        &self,
        p: [f32; 3],
        angle_deg: f32,
        width: u32,
        height: u32,
    ) -> Option<[f32; 2]> {
        self.project_world(card_to_world(pose_f32(p, angle_deg)), width, height)
    }

    /// The world ray (origin, unit direction) through pixel (`px`, `py`).
    pub fn ray(&self, px: f32, py: f32, width: u32, height: u32) -> Option<(Vec3, Vec3)> {
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        let inv = self.view_proj(w / h).inverse();
        let nx = px / w * 2.0 - 1.0;
        let ny = 1.0 - py / h * 2.0;
        let a = inv * Vec4::new(nx, ny, 0.0, 1.0);
        let b = inv * Vec4::new(nx, ny, 1.0, 1.0);
        if a.w.abs() < 1e-12 || b.w.abs() < 1e-12 {
            return None;
        }
        let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
        let d = (b - a).normalize_or_zero();
        (d != Vec3::ZERO && a.is_finite()).then_some((a, d))
    }

    /// Rotates about the target by pointer deltas in pixels (drag right turns the card to the
    /// right, drag down looks from higher up).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        if dx.is_finite() && dy.is_finite() {
            self.yaw = (self.yaw - dx * ORBIT_RAD_PER_PX).rem_euclid(std::f32::consts::TAU);
            self.pitch = (self.pitch + dy * ORBIT_RAD_PER_PX).clamp(-MAX_PITCH, MAX_PITCH);
        }
    }

    /// `factor` > 1 moves closer (magnifies), < 1 moves away.
    pub fn zoom_by(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.zoom = (self.zoom / factor).clamp(0.02, 50.0);
        }
    }

    /// Moves the target so the scene follows a drag of (`dx`, `dy`) pixels in a target
    /// `height` pixels tall.
    pub fn pan_by(&mut self, dx: f32, dy: f32, width: u32, height: u32) {
        if !(dx.is_finite() && dy.is_finite()) {
            return;
        }
        let aspect = width.max(1) as f32 / height.max(1) as f32;
        let per_px = 2.0 * self.distance(aspect) * (FOV_Y * 0.5).tan() / height.max(1) as f32;
        let (_, right, up) = basis(self.yaw, self.pitch);
        let delta = (-right * dx + up * dy) * per_px / self.radius;
        self.pan = (self.pan + delta).clamp(Vec3::splat(-20.0), Vec3::splat(20.0));
    }
}

// ------------------------------------------------------------------------------------------
// Shaders and pipelines

const SHADER: &str = r#"
struct Uniforms {
    view_proj: mat4x4<f32>,
    // xyz: eye (world); w: how far lines are lifted towards the eye (world units)
    eye: vec4<f32>,
    // x: cos θ, y: sin θ, z: highlighted patch (< 0: none), w: 1 when the target is sRGB
    fold: vec4<f32>,
    // xy: target size in pixels; z: line half-width in pixels
    viewport: vec4<f32>,
    paper_h: vec4<f32>,
    paper_v: vec4<f32>,
};
@group(0) @binding(0) var<uniform> u: Uniforms;

// Eq. 2 in the card frame, then card (x, y, z) -> world (x, z, y).
fn pose(p: vec3<f32>) -> vec3<f32> {
    let c = vec3<f32>(p.x, p.y + p.z * u.fold.x, p.z * u.fold.y);
    return vec3<f32>(c.x, c.z, c.y);
}

fn card_to_world(v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(v.x, v.z, v.y);
}

fn shade(normal: vec3<f32>, world: vec3<f32>) -> f32 {
    var n = normalize(normal);
    if (dot(n, u.eye.xyz - world) < 0.0) {
        n = -n;
    }
    // Key light from above, a little from the front left; a weak fill from the front right.
    let key = normalize(vec3<f32>(-0.3, 1.0, 0.45));
    let fill = normalize(vec3<f32>(0.6, 0.25, 0.8));
    return 0.5 + 0.42 * max(dot(n, key), 0.0) + 0.15 * max(dot(n, fill), 0.0);
}

fn out_color(c: vec3<f32>, a: f32) -> vec4<f32> {
    let s = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    if (u.fold.w > 0.5) {
        return vec4<f32>(pow(s, vec3<f32>(2.2)), a);
    }
    return vec4<f32>(s, a);
}

struct FaceIn {
    @location(0) pos: vec3<f32>,
    // x: 0 horizontal / 1 vertical; y: patch index
    @location(1) attr: vec2<f32>,
};

struct FaceOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) base: vec3<f32>,
};

@vertex
fn vs_face(v: FaceIn) -> FaceOut {
    var out: FaceOut;
    let w = pose(v.pos);
    var n = vec3<f32>(0.0, 0.0, 1.0);
    var base = u.paper_h.rgb;
    if (v.attr.x > 0.5) {
        n = vec3<f32>(0.0, u.fold.y, -u.fold.x);
        base = u.paper_v.rgb;
    }
    if (u.fold.z >= 0.0 && abs(v.attr.y - u.fold.z) < 0.5) {
        base = mix(base, vec3<f32>(1.0, 0.62, 0.22), 0.5);
    }
    out.clip = u.view_proj * vec4<f32>(w, 1.0);
    out.world = w;
    out.normal = card_to_world(n);
    out.base = base;
    return out;
}

@fragment
fn fs_face(f: FaceOut) -> @location(0) vec4<f32> {
    return out_color(f.base * shade(f.normal, f.world), 1.0);
}

struct LineIn {
    @location(0) a: vec3<f32>,
    @location(1) b: vec3<f32>,
    @location(2) kind: f32,
};

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec3<f32>,
};

fn lift(p: vec3<f32>) -> vec3<f32> {
    let d = u.eye.xyz - p;
    let l = length(d);
    if (l < 1e-6) {
        return p;
    }
    return p + d * (u.eye.w / l);
}

// One screen-space quad per segment (instanced), 6 vertices.
@vertex
fn vs_line(l: LineIn, @builtin(vertex_index) vi: u32) -> LineOut {
    var out: LineOut;
    let t = select(0.0, 1.0, vi == 1u || vi == 2u || vi == 4u);
    let side = select(-1.0, 1.0, vi == 2u || vi == 4u || vi == 5u);
    let ca = u.view_proj * vec4<f32>(lift(pose(l.a)), 1.0);
    let cb = u.view_proj * vec4<f32>(lift(pose(l.b)), 1.0);
    let half = u.viewport.xy * 0.5;
    let sa = ca.xy / max(ca.w, 1e-6) * half;
    let sb = cb.xy / max(cb.w, 1e-6) * half;
    var d = sb - sa;
    if (length(d) < 1e-4) {
        d = vec2<f32>(1.0, 0.0);
    } else {
        d = normalize(d);
    }
    let nrm = vec2<f32>(-d.y, d.x);
    var c = select(ca, cb, t > 0.5);
    let off = (nrm * side + d * (t * 2.0 - 1.0)) * u.viewport.z;
    c = vec4<f32>(c.xy + off / half * c.w, c.z, c.w);
    if (ca.w <= 0.0 || cb.w <= 0.0) {
        c = vec4<f32>(0.0, 0.0, -2.0, 1.0);
    }
    out.clip = c;
    var col = vec3<f32>(0.12, 0.12, 0.13);
    if (l.kind > 1.5) {
        col = vec3<f32>(0.12, 0.32, 0.86);
    } else if (l.kind > 0.5) {
        col = vec3<f32>(0.86, 0.13, 0.11);
    }
    out.color = col;
    return out;
}

@fragment
fn fs_line(f: LineOut) -> @location(0) vec4<f32> {
    return out_color(f.color, 1.0);
}

struct GhostIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct GhostOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_ghost(g: GhostIn) -> GhostOut {
    var out: GhostOut;
    let w = card_to_world(g.pos);
    out.clip = u.view_proj * vec4<f32>(w, 1.0);
    out.world = w;
    out.normal = card_to_world(g.normal);
    return out;
}

@fragment
fn fs_ghost(f: GhostOut) -> @location(0) vec4<f32> {
    return out_color(vec3<f32>(0.32, 0.48, 0.78) * shade(f.normal, f.world), 0.3);
}
"#;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Uniforms {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    fold: [f32; 4],
    viewport: [f32; 4],
    paper_h: [f32; 4],
    paper_v: [f32; 4],
}

fn rgb(c: [u8; 3]) -> [f32; 4] {
    [c[0] as f32 / 255.0, c[1] as f32 / 255.0, c[2] as f32 / 255.0, 1.0]
}

struct Pipelines {
    faces: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    ghost: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    srgb: bool,
}

impl Pipelines {
    fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Pipelines {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("popup shader"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("popup uniforms"),
            size: std::mem::size_of::<Uniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("popup uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<Uniforms>() as u64),
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("popup uniforms"),
            layout: &bgl,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("popup"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });

        let face_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x2];
        let line_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32];
        let ghost_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let depth = |write: bool, compare: wgpu::CompareFunction| {
            Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(write),
                depth_compare: Some(compare),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            })
        };
        let make = |label: &str,
                    vs: &str,
                    fs: &str,
                    buffer: wgpu::VertexBufferLayout<'_>,
                    depth_stencil: Option<wgpu::DepthStencilState>,
                    blend: Option<wgpu::BlendState>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &[Some(buffer)],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let faces = make(
            "popup faces",
            "vs_face",
            "fs_face",
            wgpu::VertexBufferLayout {
                array_stride: 20,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &face_attrs,
            },
            depth(true, wgpu::CompareFunction::Less),
            None,
        );
        let lines = make(
            "popup lines",
            "vs_line",
            "fs_line",
            wgpu::VertexBufferLayout {
                array_stride: 28,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &line_attrs,
            },
            depth(true, wgpu::CompareFunction::LessEqual),
            None,
        );
        // Translucent: colour blended over, destination alpha kept (the canvas stays opaque).
        let ghost_blend = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::SrcAlpha,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::Zero,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
        };
        let ghost = make(
            "popup ghost",
            "vs_ghost",
            "fs_ghost",
            wgpu::VertexBufferLayout {
                array_stride: 24,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &ghost_attrs,
            },
            depth(false, wgpu::CompareFunction::Less),
            Some(ghost_blend),
        );
        Pipelines { faces, lines, ghost, uniforms, bind_group, srgb: format.is_srgb() }
    }
}

// ------------------------------------------------------------------------------------------
// Scene: GPU buffers and view state shared by the canvas and the offscreen renderer

struct MeshBuffers {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    lines: Option<(wgpu::Buffer, u32)>,
}

struct Scene {
    gpu: Gpu,
    pipes: Pipelines,
    mesh: FoldedMesh,
    mesh_buffers: Option<MeshBuffers>,
    ghost: Option<(wgpu::Buffer, u32)>,
    angle: f32,
    highlight: i32,
    camera: Camera,
    framed: bool,
    width: u32,
    height: u32,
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
fn usable_bounds(m: &FoldedMesh) -> [f32; 6] {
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
    fn new(gpu: Gpu, format: wgpu::TextureFormat, width: u32, height: u32) -> Scene {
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

    fn clamp_size(&self, width: u32, height: u32) -> (u32, u32) {
        let max = self.gpu.device.limits().max_texture_dimension_2d.max(1);
        (width.clamp(1, max), height.clamp(1, max))
    }

    fn resize(&mut self, width: u32, height: u32) {
        if (width, height) != (self.width, self.height) {
            self.width = width;
            self.height = height;
            self.depth = depth_view(&self.gpu.device, width, height);
        }
    }

    fn check_size(&self, bytes: usize) -> Result<(), String> {
        let max = self.gpu.device.limits().max_buffer_size;
        if bytes as u64 > max {
            Err(format!("mesh too large for the GPU: {bytes} bytes in one buffer, limit {max}"))
        } else {
            Ok(())
        }
    }

    fn set_mesh(&mut self, mesh: FoldedMesh) -> Result<(), String> {
        validate_mesh(&mesh)?;
        let device = &self.gpu.device;
        let n = mesh.positions.len() / 3;
        let mut verts = Vec::with_capacity(n * 5);
        for i in 0..n {
            verts.extend_from_slice(&mesh.positions[3 * i..3 * i + 3]);
            verts.push(if mesh.orientation[i] == 0 { 0.0 } else { 1.0 });
            verts.push(mesh.patch[i] as f32);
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
    fn set_ghost(&mut self, tris: Option<&[f32]>) -> Result<(), String> {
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

    fn set_angle(&mut self, degrees: f32) {
        if degrees.is_finite() {
            self.angle = degrees.clamp(0.0, 180.0);
        }
    }

    fn uniforms(&self) -> Uniforms {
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
    fn encode(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView) {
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
    fn pick(&self, px: f32, py: f32) -> i32 {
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

/// Möller–Trumbore, two-sided: the distance along the ray, if it hits.
fn ray_triangle(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let e1 = b - a;
    let e2 = c - a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(-1e-6..=1.0 + 1e-6).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < -1e-6 || u + v > 1.0 + 1e-6 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0 && t.is_finite()).then_some(t)
}

// ------------------------------------------------------------------------------------------
// Browser helpers

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_name = setTimeout)]
    fn set_timeout(handler: &js_sys::Function, ms: i32) -> JsValue;
}

/// Yields to the browser's event loop for about `ms` milliseconds.
async fn sleep(ms: i32) {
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
    gpu: Gpu,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
}

/// Why an attempt failed, and whether the canvas was touched (asked for a context).
struct AttemptError {
    msg: String,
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
    scene: Scene,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    canvas: HtmlCanvasElement,
}

fn js_err(msg: impl AsRef<str>) -> JsError {
    JsError::new(msg.as_ref())
}

#[wasm_bindgen]
impl Renderer {
    /// Tries WebGPU, then WebGL2 (`prefer`: "webgpu", "webgl2" or nothing for automatic).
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
        let mut canvas = canvas;
        let mut dirty = false;
        let mut errors = Vec::new();
        for &api in order {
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

// ------------------------------------------------------------------------------------------
// Offscreen rendering (tests, thumbnails)

const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Renders into an offscreen RGBA8 texture and reads the pixels back.
pub struct Offscreen {
    scene: Scene,
    target: wgpu::Texture,
    // WebGL: the context lives in the surface's canvas; keep it alive.
    _surface: Option<wgpu::Surface<'static>>,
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
