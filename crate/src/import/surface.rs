//! What colours the model's surface (DESIGN §3.10): per triangle its material, vertex colours
//! and texture coordinates, the materials' base colour (factor, texture, sampler, texture
//! transform) and the decoded images. Colours are linear RGBA except the images' texels,
//! which are sRGB as glTF stores them (§3.9.2).

/// Index into [`Surface::materials`] of a triangle drawn without a material: glTF's default
/// material (white, §3.9.6).
pub const NO_MATERIAL: u32 = u32::MAX;

/// The colour sources of a mesh, one entry per triangle of `Mesh::triangles` (same order).
/// Empty vectors mean "none anywhere": no material, white vertices, no texture coordinates.
#[derive(Debug, Clone, Default)]
pub struct Surface {
    /// Per triangle: its material, or [`NO_MATERIAL`].
    pub material: Vec<u32>,
    /// Per triangle corner: linear RGBA of COLOR_0 (white where a primitive has none).
    pub vertex_colour: Vec<[[f32; 4]; 3]>,
    /// Per triangle corner: the texture coordinates its material's base colour texture uses.
    pub uv: Vec<[[f32; 2]; 3]>,
    pub materials: Vec<Material>,
    /// Decoded images, by glTF image index; `None` when missing, broken or refused.
    pub images: Vec<Option<Image>>,
}

/// A material's base colour (§3.9.2).
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// `baseColorFactor`, linear RGBA.
    pub factor: [f32; 4],
    pub texture: Option<Texture>,
}

/// A base colour texture with its sampler and `KHR_texture_transform`.
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    /// Index into [`Surface::images`].
    pub image: usize,
    /// Which TEXCOORD_n set it reads.
    pub tex_coord: u32,
    /// `wrapS`, `wrapT`.
    pub wrap: [Wrap; 2],
    /// `magFilter` NEAREST (else bilinear, the default).
    pub nearest: bool,
    /// uv' = (m[0]·u + m[1]·v + m[2], m[3]·u + m[4]·v + m[5]): KHR_texture_transform's T·R·S.
    pub transform: [f32; 6],
}

/// A sampler's wrap mode (§3.8.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wrap {
    Repeat,
    Clamp,
    Mirror,
}

impl Wrap {
    pub fn from_gl(code: Option<u64>) -> Wrap {
        match code {
            Some(33071) => Wrap::Clamp,
            Some(33648) => Wrap::Mirror,
            _ => Wrap::Repeat,
        }
    }
    /// Texel index for integer coordinate `i` on an axis of `n` texels.
    fn index(self, i: i64, n: usize) -> usize {
        let n = n as i64;
        let k = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let p = i.rem_euclid(2 * n);
                if p < n {
                    p
                } else {
                    2 * n - 1 - p
                }
            }
        };
        k as usize
    }
}

/// A decoded image: sRGB RGBA8, row-major from the top (glTF's uv (0, 0) is the top-left).
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<u8>,
}

/// sRGB byte → linear (IEC 61966-2-1).
pub fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear → sRGB byte.
pub fn linear_to_srgb(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0).round() as u8
}

fn lut() -> &'static [f32; 256] {
    use std::sync::OnceLock;
    static LUT: OnceLock<[f32; 256]> = OnceLock::new();
    LUT.get_or_init(|| std::array::from_fn(|i| srgb_to_linear(i as u8)))
}

impl Image {
    fn texel(&self, x: usize, y: usize) -> [f32; 4] {
        let at = 4 * (y * self.width + x);
        let l = lut();
        let p = &self.rgba[at..at + 4];
        [l[p[0] as usize], l[p[1] as usize], l[p[2] as usize], p[3] as f32 / 255.0]
    }

    /// The linear colour at texture coordinates `uv` (texel centres at half-integers).
    pub fn sample(&self, uv: [f32; 2], wrap: [Wrap; 2], nearest: bool) -> [f32; 4] {
        let (w, h) = (self.width, self.height);
        let fx = uv[0] as f64 * w as f64;
        let fy = uv[1] as f64 * h as f64;
        if !(fx.is_finite() && fy.is_finite()) || w == 0 || h == 0 {
            return [1.0; 4];
        }
        let fx = fx.clamp(-1e9, 1e9);
        let fy = fy.clamp(-1e9, 1e9);
        if nearest {
            let x = wrap[0].index(fx.floor() as i64, w);
            let y = wrap[1].index(fy.floor() as i64, h);
            return self.texel(x, y);
        }
        let (gx, gy) = (fx - 0.5, fy - 0.5);
        let (x0, y0) = (gx.floor(), gy.floor());
        let (tx, ty) = ((gx - x0) as f32, (gy - y0) as f32);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let xs = [wrap[0].index(x0, w), wrap[0].index(x0 + 1, w)];
        let ys = [wrap[1].index(y0, h), wrap[1].index(y0 + 1, h)];
        let mut out = [0f32; 4];
        for (yi, wy) in [(ys[0], 1.0 - ty), (ys[1], ty)] {
            for (xi, wx) in [(xs[0], 1.0 - tx), (xs[1], tx)] {
                let t = self.texel(xi, yi);
                for c in 0..4 {
                    out[c] += wx * wy * t[c];
                }
            }
        }
        out
    }
}

impl Surface {
    /// Whether anything in the model is coloured other than glTF's default white.
    pub fn has_colour(&self) -> bool {
        let used = |m: &Material| {
            m.factor[..3].iter().any(|&c| (c - 1.0).abs() > 1e-3)
                || m.texture
                    .as_ref()
                    .is_some_and(|t| self.images.get(t.image).is_some_and(|i| i.is_some()))
        };
        !self.vertex_colour.is_empty() || self.materials.iter().any(used)
    }

    /// The linear colour of triangle `t` at barycentric coordinates `b` (weights of its three
    /// corners): texture × factor × vertex colour.
    pub fn colour_at(&self, t: usize, b: [f32; 3]) -> [f32; 4] {
        let mut c = [1.0f32; 4];
        let mat = self.material.get(t).copied().unwrap_or(NO_MATERIAL);
        if let Some(m) = self.materials.get(mat as usize) {
            c = m.factor;
            if let (Some(tex), Some(uv)) = (&m.texture, self.uv.get(t)) {
                if let Some(Some(img)) = self.images.get(tex.image) {
                    let u = b[0] * uv[0][0] + b[1] * uv[1][0] + b[2] * uv[2][0];
                    let v = b[0] * uv[0][1] + b[1] * uv[1][1] + b[2] * uv[2][1];
                    let m = &tex.transform;
                    let uv = [m[0] * u + m[1] * v + m[2], m[3] * u + m[4] * v + m[5]];
                    let s = img.sample(uv, tex.wrap, tex.nearest);
                    for k in 0..4 {
                        c[k] *= s[k];
                    }
                }
            }
        }
        if let Some(vc) = self.vertex_colour.get(t) {
            for k in 0..4 {
                c[k] *= b[0] * vc[0][k] + b[1] * vc[1][k] + b[2] * vc[2][k];
            }
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips() {
        for c in 0..=255u8 {
            assert_eq!(linear_to_srgb(srgb_to_linear(c)), c);
        }
    }

    #[test]
    fn wrap_modes_and_filters() {
        // 2 × 1: black, white.
        let img = Image { width: 2, height: 1, rgba: vec![0, 0, 0, 255, 255, 255, 255, 255] };
        let w = [Wrap::Repeat; 2];
        assert_eq!(img.sample([0.25, 0.5], w, true)[0], 0.0);
        assert_eq!(img.sample([0.75, 0.5], w, true)[0], 1.0);
        assert_eq!(img.sample([1.25, 0.5], w, true)[0], 0.0, "repeat");
        assert_eq!(img.sample([1.25, 0.5], [Wrap::Clamp; 2], true)[0], 1.0, "clamp");
        assert_eq!(img.sample([1.25, 0.5], [Wrap::Mirror; 2], true)[0], 1.0, "mirror");
        assert_eq!(img.sample([-0.25, 0.5], [Wrap::Mirror; 2], true)[0], 0.0, "mirror");
        // Bilinear halfway between the two texel centres.
        let mid = img.sample([0.5, 0.5], [Wrap::Clamp; 2], false)[0];
        assert!((mid - 0.5).abs() < 1e-6, "{mid}");
    }
}
