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

#[cfg(test)]
mod tests {
    use super::*;

    /// A card 200 mm wide, 100 deep and 120 high at 90°, in the card frame.
    const BOUNDS: [f32; 6] = [0.0, 0.0, 0.0, 200.0, 100.0, 120.0];
    const W: u32 = 640;
    const H: u32 = 480;

    fn corners() -> Vec<[f32; 3]> {
        (0..8)
            .map(|i| {
                let c = |bit: usize, a: usize| BOUNDS[a + 3 * (i >> bit & 1)];
                [c(0, 0), c(1, 1), c(2, 2)]
            })
            .collect()
    }

    #[test]
    fn card_frame_to_world_and_the_pop_up_transform() {
        assert_eq!(card_to_world([1.0, 2.0, 3.0]), Vec3::new(1.0, 3.0, 2.0));
        let p = [5.0, 10.0, 20.0];
        assert_eq!(pose_f32(p, 90.0).map(|c| c.round()), p);
        let flat = pose_f32(p, 180.0);
        assert!((flat[1] + 10.0).abs() < 1e-4 && flat[2].abs() < 1e-4, "{flat:?}");
        let closed = pose_f32(p, 0.0);
        assert!((closed[1] - 30.0).abs() < 1e-4 && closed[2].abs() < 1e-4, "{closed:?}");
        for theta in [0.0, 45.0, 90.0, 135.0, 180.0] {
            let q = pose_f32(p, theta);
            let (x, y, z) = (q[0] as f64, q[1] as f64, q[2] as f64);
            let want = crate::folded::pose([5.0, 10.0, 20.0], theta as f64);
            assert!((x - want[0]).abs() + (y - want[1]).abs() + (z - want[2]).abs() < 1e-4);
        }
    }

    #[test]
    fn the_default_view_frames_the_card_from_the_front_above() {
        let cam = Camera::framing(BOUNDS);
        assert_eq!(cam.center, Vec3::new(100.0, 60.0, 50.0));
        let back = cam.back();
        assert!(back.y > 0.0 && back.z > 0.0, "from above and in front: {back}");
        assert!((back.length() - 1.0).abs() < 1e-5);
        for p in corners() {
            let [x, y] = cam.project_card(p, 90.0, W, H).expect("in front of the eye");
            assert!((0.0..=W as f32).contains(&x) && (0.0..=H as f32).contains(&y), "{p:?}");
        }
        // The ground's front edge is below the backdrop's top on screen (y down).
        let front = cam.project_card([100.0, 100.0, 0.0], 90.0, W, H).unwrap();
        let top = cam.project_card([100.0, 0.0, 120.0], 90.0, W, H).unwrap();
        assert!(front[1] > top[1]);
    }

    #[test]
    fn the_ray_through_a_projected_point_passes_through_it() {
        let mut cam = Camera::framing(BOUNDS);
        cam.orbit(40.0, -25.0);
        cam.zoom_by(1.3);
        cam.pan_by(12.0, -7.0, W, H);
        for p in corners() {
            let world = card_to_world(p);
            let [x, y] = cam.project_world(world, W, H).unwrap();
            let (o, d) = cam.ray(x, y, W, H).unwrap();
            let miss = (world - o).cross(d).length();
            assert!(miss < 1e-2 * cam.radius, "{p:?}: {miss}");
        }
    }

    #[test]
    fn gestures_stay_in_range() {
        let mut cam = Camera::framing(BOUNDS);
        cam.orbit(0.0, 1e6);
        assert_eq!(cam.pitch, MAX_PITCH);
        cam.orbit(f32::NAN, 3.0);
        assert_eq!(cam.pitch, MAX_PITCH);
        cam.zoom_by(1e9);
        assert_eq!(cam.zoom, 0.02);
        cam.zoom_by(0.0);
        assert_eq!(cam.zoom, 0.02);
        cam.pan_by(1e9, 0.0, W, H);
        assert!(cam.pan.abs().max_element() <= 20.0);
        // Bad bounds keep the last framing.
        let before = cam.clone();
        cam.refit([f32::NAN; 6]);
        cam.refit([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(cam, before);
    }

    #[test]
    fn rays_hit_triangles_from_both_sides() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let t = ray_triangle(Vec3::new(0.2, 0.2, 5.0), -Vec3::Z, a, b, c);
        assert_eq!(t, Some(5.0));
        let t = ray_triangle(Vec3::new(0.2, 0.2, -2.0), Vec3::Z, a, b, c);
        assert_eq!(t, Some(2.0));
        assert_eq!(ray_triangle(Vec3::new(0.8, 0.8, 5.0), -Vec3::Z, a, b, c), None);
        assert_eq!(ray_triangle(Vec3::new(0.2, 0.2, 5.0), Vec3::Z, a, b, c), None);
        assert_eq!(ray_triangle(Vec3::new(0.2, 0.2, 5.0), Vec3::X, a, b, c), None);
    }
}
