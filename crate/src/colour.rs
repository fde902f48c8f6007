//! The card's colours (DESIGN §3.10): each base face takes the model's colour where the
//! viewer's line of sight through it meets the model. It changes no geometry.
//!
//! Every candidate of a base face lies on one line of sight along (0, −1, −1) (DESIGN §2), so
//! the question is 2D: which model triangles cover the face's point (x, s = y − z) in the
//! layout plane, and at which height z along the line. Where the card keeps S0 (q = q0) the
//! first surface the viewer meets there is taken (largest z); where the card differs from S0
//! (a filled overhang, a pushed patch) the model surface nearest to the card's face along the
//! line. Faces of the ground and backdrop patches, and holes, are paper.

use crate::card::{Depths, HOLE};
use crate::import::surface::{linear_to_srgb, srgb_to_linear};
use crate::import::Surface;
use crate::layout::Layout;

/// One colour per layout face (sRGB), and the paper colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Colours {
    /// Per face of `Layout::faces` (same index): sRGB.
    pub faces: Vec<[u8; 3]>,
    pub paper: [u8; 3],
    /// Faces whose colour came from the model (the others are paper or a neighbour's).
    pub hits: usize,
}

/// The triangles bucketed by the base faces their projection's bounding box covers.
struct Buckets {
    rows: usize,
    m_min: i32,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Buckets {
    fn new(layout: &Layout, tris: &[[[f64; 3]; 3]], proj: &[Option<Proj>]) -> Buckets {
        let d = layout.dims;
        let (nx, rows, m_min) = (d.nx, d.rows(), d.m_min());
        // Per triangle, per column its projection crosses, the rows its part in that column's
        // slab spans (exact: the triangle clipped to the slab), so that thin diagonal
        // triangles land in few buckets.
        let spans = |t: &[[f64; 3]; 3], out: &mut Vec<(usize, usize, usize)>| {
            out.clear();
            let p = t.map(|v| [v[0], v[1] - v[2]]);
            if !p.iter().flatten().all(|c| c.is_finite()) {
                return;
            }
            let x_lo = p.iter().map(|v| v[0]).fold(f64::INFINITY, f64::min);
            let x_hi = p.iter().map(|v| v[0]).fold(f64::NEG_INFINITY, f64::max);
            if x_hi < 0.0 || x_lo > nx as f64 {
                return;
            }
            let i0 = (x_lo.floor().max(0.0) as usize).min(nx - 1);
            let i1 = (x_hi.floor().max(0.0) as usize).min(nx - 1);
            for i in i0..=i1 {
                let (a, b) = (i as f64, i as f64 + 1.0);
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                let mut take = |s: f64| {
                    lo = lo.min(s);
                    hi = hi.max(s);
                };
                for k in 0..3 {
                    let (u, v) = (p[k], p[(k + 1) % 3]);
                    if u[0] >= a && u[0] <= b {
                        take(u[1]);
                    }
                    for x in [a, b] {
                        if (u[0] - x) * (v[0] - x) < 0.0 {
                            take(u[1] + (x - u[0]) * (v[1] - u[1]) / (v[0] - u[0]));
                        }
                    }
                }
                if lo > hi || hi < m_min as f64 || lo > (m_min as f64 + rows as f64) {
                    continue;
                }
                let r0 = ((lo - m_min as f64).floor().max(0.0) as usize).min(rows - 1);
                let r1 = ((hi - m_min as f64).floor().max(0.0) as usize).min(rows - 1);
                out.push((i, r0, r1));
            }
        };
        let mut count = vec![0u32; nx * rows + 1];
        let mut buf = Vec::new();
        for (t, _) in tris.iter().zip(proj).filter(|(_, p)| p.is_some()) {
            spans(t, &mut buf);
            for &(i, r0, r1) in &buf {
                for c in &mut count[i * rows + r0 + 1..=i * rows + r1 + 1] {
                    *c += 1;
                }
            }
        }
        for k in 1..count.len() {
            count[k] += count[k - 1];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; *count.last().unwrap_or(&0) as usize];
        for (t, tri) in tris.iter().enumerate().filter(|&(t, _)| proj[t].is_some()) {
            spans(tri, &mut buf);
            for &(i, r0, r1) in &buf {
                for k in i * rows + r0..=i * rows + r1 {
                    items[fill[k] as usize] = t as u32;
                    fill[k] += 1;
                }
            }
        }
        Buckets { rows, m_min, start: count, items }
    }

    fn at(&self, x: f64, s: f64, nx: usize) -> &[u32] {
        let i = (x.floor().max(0.0) as usize).min(nx - 1);
        let r = ((s - self.m_min as f64).floor().max(0.0) as usize).min(self.rows - 1);
        let k = i * self.rows + r;
        &self.items[self.start[k] as usize..self.start[k + 1] as usize]
    }
}

/// A triangle projected to the layout plane (x, s = y − z), ready for [`Proj::hit`]; `None`
/// when it is seen edge-on (no area in the view).
struct Proj {
    o: [f64; 2],
    e1: [f64; 2],
    e2: [f64; 2],
    inv_d: f64,
    z: [f64; 3],
}

impl Proj {
    fn new(t: &[[f64; 3]; 3]) -> Option<Proj> {
        let p = t.map(|v| [v[0], v[1] - v[2]]);
        let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1]];
        let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1]];
        let d = e1[0] * e2[1] - e2[0] * e1[1];
        (d.abs() >= 1e-12 && d.is_finite()).then(|| Proj {
            o: p[0],
            e1,
            e2,
            inv_d: 1.0 / d,
            z: t.map(|v| v[2]),
        })
    }

    /// Where the line of sight through layout point (x, s) meets the triangle: its height z
    /// and the barycentric weights, if it meets it above the ground and in front of the
    /// backdrop.
    #[inline]
    fn hit(&self, x: f64, s: f64) -> Option<(f64, [f32; 3])> {
        let (dx, ds) = (x - self.o[0], s - self.o[1]);
        let b1 = (dx * self.e2[1] - self.e2[0] * ds) * self.inv_d;
        let b2 = (self.e1[0] * ds - dx * self.e1[1]) * self.inv_d;
        let b0 = 1.0 - b1 - b2;
        const EPS: f64 = -1e-9;
        if b0 < EPS || b1 < EPS || b2 < EPS {
            return None;
        }
        let z = b0 * self.z[0] + b1 * self.z[1] + b2 * self.z[2];
        if z < -1e-9 || s + z < -1e-9 {
            return None; // Below the ground or behind the backdrop: clipped away.
        }
        Some((z, [b0 as f32, b1 as f32, b2 as f32]))
    }
}

/// The colour of every face of `layout` from the placed model (`tris`, in cells, the same
/// triangles and order as the mesh `surface` describes), S0 `s0` of the same grid, and the
/// paper colour for the ground, the backdrop, holes and faces no model surface covers.
pub fn colour(
    layout: &Layout,
    s0: &Depths,
    tris: &[[[f64; 3]; 3]],
    surface: &Surface,
    paper: [u8; 3],
) -> Colours {
    let nx = layout.dims.nx;
    let proj: Vec<Option<Proj>> = tris.iter().map(Proj::new).collect();
    let buckets = Buckets::new(layout, tris, &proj);
    let paper_lin = paper.map(srgb_to_linear);
    let n = layout.faces.len();
    let mut faces: Vec<Option<[u8; 3]>> = vec![None; n];
    let mut hits = 0;
    for (k, f) in layout.faces.iter().enumerate() {
        if f.q == HOLE || f.patch == layout.ground || f.patch == layout.backdrop {
            faces[k] = Some(paper);
            continue;
        }
        let seen = s0.get(f.col as usize, f.row) == f.q;
        let centre = mean(&f.corners);
        let centre3 = [0, 1, 2].map(|a| f.corners3d.iter().map(|c| c[a]).sum::<f64>() / 4.0);
        let z_card = centre3[2];
        // The centre, then points halfway to the corners.
        let points = std::iter::once(centre)
            .chain(f.corners.iter().map(|c| [(c[0] + centre[0]) / 2.0, (c[1] + centre[1]) / 2.0]));
        for [x, s] in points {
            let mut best: Option<(f64, u32, [f32; 3])> = None;
            for &t in buckets.at(x, s, nx) {
                let Some(p) = &proj[t as usize] else { continue };
                let Some((z, b)) = p.hit(x, s) else { continue };
                let key = if seen { -z } else { (z - z_card).abs() };
                if best.is_none_or(|(k, _, _)| key < k) {
                    best = Some((key, t, b));
                }
            }
            if let Some((_, t, b)) = best {
                let c = surface.colour_at(t as usize, b);
                let a = c[3].clamp(0.0, 1.0);
                let rgb = [0, 1, 2].map(|i| linear_to_srgb(c[i] * a + paper_lin[i] * (1.0 - a)));
                faces[k] = Some(rgb);
                hits += 1;
                break;
            }
        }
    }
    // A pop-up face no model surface covers (a filler under an overhang seen edge-on, say)
    // takes a neighbour's colour in its patch, breadth first.
    let rows = layout.dims.rows();
    let mut queue: std::collections::VecDeque<usize> =
        (0..n).filter(|&k| faces[k].is_some()).collect();
    while let Some(k) = queue.pop_front() {
        let (i, r) = (k / rows, k % rows);
        let mut nb = Vec::with_capacity(4);
        if i > 0 {
            nb.push(k - rows);
        }
        if i + 1 < nx {
            nb.push(k + rows);
        }
        if r > 0 {
            nb.push(k - 1);
        }
        if r + 1 < rows {
            nb.push(k + 1);
        }
        for j in nb {
            if faces[j].is_none() && layout.faces[j].patch == layout.faces[k].patch {
                faces[j] = faces[k];
                queue.push_back(j);
            }
        }
    }
    Colours { faces: faces.into_iter().map(|c| c.unwrap_or(paper)).collect(), paper, hits }
}

fn mean(c: &[[f64; 2]; 4]) -> [f64; 2] {
    [(c[0][0] + c[1][0] + c[2][0] + c[3][0]) / 4.0, (c[0][1] + c[1][1] + c[2][1] + c[3][1]) / 4.0]
}

/// The most pixels the colour layer has: 300 dpi up to about A2; a larger sheet gets a lower
/// resolution (`ColourImage::dpi` says which), so that the raster stays a few tens of MB.
pub const MAX_COLOUR_PIXELS: f64 = 36e6;

/// A raster of the card's rectangle on the sheet at `px_per_mm`: each face's quad filled
/// (pixel centres inside, even–odd) with the index of its colour in `palette`, index 0 (the
/// paper) elsewhere. Returns (width, height, one index per pixel, palette) and the rectangle
/// in mm (left, top, right, bottom). `palette` holds the paper first, then each colour once;
/// with more than 65 536 colours the rest take the nearest earlier one's index (never met by
/// per-face colours of a card below N = 256 and unlikely above).
#[allow(clippy::type_complexity)]
pub fn raster(
    layout: &Layout,
    colours: &Colours,
    px_per_mm: f64,
) -> (usize, usize, Vec<u16>, Vec<[u8; 3]>, [f64; 4]) {
    let (lo, hi) = layout.bounds();
    let sheet = &layout.sheet;
    let (a, b) = (sheet.to_mm(lo), sheet.to_mm(hi));
    let rect = [a[0].min(b[0]), a[1].min(b[1]), a[0].max(b[0]), a[1].max(b[1])];
    let w = ((rect[2] - rect[0]) * px_per_mm).ceil().max(1.0) as usize;
    let h = ((rect[3] - rect[1]) * px_per_mm).ceil().max(1.0) as usize;
    let mut palette = vec![colours.paper];
    let mut index: std::collections::HashMap<[u8; 3], u16> = [(colours.paper, 0)].into();
    let face_index: Vec<u16> = colours
        .faces
        .iter()
        .map(|c| {
            *index.entry(*c).or_insert_with(|| {
                if palette.len() < 1 << 16 {
                    palette.push(*c);
                }
                (palette.len() - 1) as u16
            })
        })
        .collect();
    let mut px = vec![0u16; w * h];
    let to_px = |p: [f64; 2]| {
        let m = sheet.to_mm(p);
        [(m[0] - rect[0]) * px_per_mm, (m[1] - rect[1]) * px_per_mm]
    };
    for (f, &ci) in layout.faces.iter().zip(&face_index) {
        if ci == 0 {
            continue;
        }
        let q = f.corners.map(to_px);
        let y0 = q.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
        let y1 = q.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
        if !(y0.is_finite() && y1.is_finite()) {
            continue;
        }
        let r0 = (y0 - 0.5).ceil().max(0.0) as usize;
        let r1 = ((y1 - 0.5).floor().min(h as f64 - 1.0)).max(-1.0);
        if r1 < 0.0 {
            continue;
        }
        for row in r0..=(r1 as usize) {
            let y = row as f64 + 0.5;
            let mut xs = [0f64; 4];
            let mut nxs = 0;
            for e in 0..4 {
                let (p, q2) = (q[e], q[(e + 1) % 4]);
                if (p[1] <= y) != (q2[1] <= y) {
                    xs[nxs] = p[0] + (y - p[1]) * (q2[0] - p[0]) / (q2[1] - p[1]);
                    nxs += 1;
                }
            }
            let xs = &mut xs[..nxs];
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks_exact(2) {
                let c0 = (pair[0] - 0.5).ceil().max(0.0) as usize;
                let c1 = (pair[1] - 0.5).floor().min(w as f64 - 1.0);
                if c1 < 0.0 || c0 > c1 as usize {
                    continue;
                }
                px[row * w + c0..=row * w + c1 as usize].fill(ci);
            }
        }
    }
    (w, h, px, palette, rect)
}

/// The colour layer of the outputs: [`raster`] as a PNG (indexed when the card has at most
/// 256 colours, else RGB) and where it lies on the sheet.
#[derive(Debug, Clone)]
pub struct ColourImage {
    pub png: Vec<u8>,
    /// (left, top, right, bottom) on the sheet, mm.
    pub rect_mm: [f64; 4],
    pub width: usize,
    pub height: usize,
    /// The resolution: the one asked for, or lower on a sheet that would pass
    /// [`MAX_COLOUR_PIXELS`].
    pub dpi: f64,
}

/// [`raster`] at `dpi` (at most [`MAX_COLOUR_PIXELS`]) as a [`ColourImage`].
pub fn image(layout: &Layout, colours: &Colours, dpi: f64) -> ColourImage {
    let (lo, hi) = layout.bounds();
    let k = layout.sheet.mm_per_cell;
    let area_in2 = (hi[0] - lo[0]) * k * (hi[1] - lo[1]) * k / (25.4 * 25.4);
    let dpi = dpi.min((MAX_COLOUR_PIXELS / area_in2.max(1e-9)).sqrt()).max(1.0);
    let (width, height, px, palette, rect_mm) = raster(layout, colours, dpi / 25.4);
    ColourImage { png: encode_png(width, height, &px, &palette), rect_mm, width, height, dpi }
}

/// Encodes a palette raster as a PNG: indexed when there are at most 256 colours, else RGB
/// (empty for a size PNG cannot hold).
pub fn encode_png(w: usize, h: usize, px: &[u16], palette: &[[u8; 3]]) -> Vec<u8> {
    if palette.len() <= 256 {
        let data: Vec<u8> = px.iter().map(|&i| i as u8).collect();
        png::encode(w, h, png::Pixels::Indexed(palette), &data)
    } else {
        let data: Vec<u8> = px
            .iter()
            .flat_map(|&i| palette.get(i as usize).copied().unwrap_or(palette[0]))
            .collect();
        png::encode(w, h, png::Pixels::Rgb, &data)
    }
}

/// The alternative to [`raster`]: vector fills, one `<path>` per colour whose subpaths are the
/// maximal runs of one colour along each row (the faces' refined corners, collinear points
/// dropped). Kept to measure against the raster (DESIGN §3.10).
pub fn vector_fills(layout: &Layout, colours: &Colours) -> String {
    use std::fmt::Write;
    let d = layout.dims;
    let rows = d.rows();
    let sheet = &layout.sheet;
    let mut by_colour: std::collections::BTreeMap<[u8; 3], String> = Default::default();
    let r3 = |v: f64| (v * 1000.0).round() / 1000.0;
    for r in 0..rows {
        let mut i = 0;
        while i < d.nx {
            let c = colours.faces[i * rows + r];
            let mut j = i + 1;
            while j < d.nx && colours.faces[j * rows + r] == c {
                j += 1;
            }
            if c != colours.paper {
                let f = |k: usize| &layout.faces[k * rows + r];
                let mut pts: Vec<[f64; 2]> = (i..j).map(|k| f(k).corners[0]).collect();
                pts.push(f(j - 1).corners[1]);
                pts.push(f(j - 1).corners[2]);
                pts.extend((i..j).rev().map(|k| f(k).corners[3]));
                let pts: Vec<[f64; 2]> = pts.iter().map(|p| sheet.to_mm(*p)).collect();
                let n = pts.len();
                let d = by_colour.entry(c).or_default();
                let mut first = true;
                for k in 0..n {
                    let (a, b, e) = (pts[(k + n - 1) % n], pts[k], pts[(k + 1) % n]);
                    let cross = (b[0] - a[0]) * (e[1] - b[1]) - (b[1] - a[1]) * (e[0] - b[0]);
                    if cross.abs() < 1e-9 {
                        continue;
                    }
                    let _ = write!(d, "{}{},{}", if first { "M" } else { " " }, r3(b[0]), r3(b[1]));
                    first = false;
                }
                d.push('Z');
            }
            i = j;
        }
    }
    let mut out = String::new();
    for (c, d) in by_colour {
        let _ = writeln!(out, r##"<path fill="#{:02x}{:02x}{:02x}" d="{d}"/>"##, c[0], c[1], c[2]);
    }
    out
}

mod png;

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests;
