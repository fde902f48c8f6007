//! The orbit camera and the picking ray (no GPU, no browser: it builds and is tested
//! natively). The render world is right-handed: X right, Y up, Z towards the viewer.

use glam::{Mat4, Vec3, Vec4};

/// Vertical field of view of the camera.
const FOV_Y: f32 = 0.55; // ≈ 31.5°
const DEFAULT_YAW: f32 = 0.35; // ≈ 20° to the right of the card's axis of symmetry
const DEFAULT_PITCH: f32 = 0.72; // ≈ 41° above the horizon: roughly along (0, −1, −1)
const ORBIT_RAD_PER_PX: f32 = 0.008;
const MAX_PITCH: f32 = 1.55;
/// Share of the view the default framing fills.
const FILL: f32 = 0.9;

/// Card frame → render world: (x, y, z) ↦ (x, z, y).
#[inline]
pub fn card_to_world(p: [f32; 3]) -> Vec3 {
    Vec3::new(p[0], p[2], p[1])
}

/// Eq. 2 in f32 (the same formula as [`crate::folded::pose`] and the vertex shader).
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

/// Möller–Trumbore, two-sided: the distance along the ray, if it hits.
pub fn ray_triangle(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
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
