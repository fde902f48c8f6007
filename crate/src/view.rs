//! The view deviation: how far the folded card is from the model *as a person sees it*
//! (DESIGN §7.2).
//!
//! E (paper Eq. 3) compares depths along the 45° direction of the layout's projection, where the
//! sheet covers every ray exactly once: a cut-out is invisible there, and so is the gap between
//! two columns. Here both the card opened to 90° and the placed model are drawn as depth maps
//! by an orthographic software rasterizer, from the front (horizontal) and from 20° above the
//! front. Both scenes stand on a table (the ground plane z = 0) against a wall (the backdrop
//! plane y = 0), each as large as the card's ground and backdrop, so a ray through a hole in the
//! card meets the table or the wall, as it would on a desk. Per pixel:
//! - the *silhouette* of a scene is where the first surface met is not the table or the wall
//!   (the model; the card's patches off the two planes);
//! - the *deviation* is |Δdepth| along the view, in mm on the sheet.
//!
//! Reported per view and as the mean of the two views: the mean deviation over the union of
//! the two silhouettes, and the silhouettes' intersection over union (IoU).

use crate::card::{lift, plane, Depths, GridDims, HOLE};
use crate::layout::Layout;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// The two views: (name, degrees above the horizontal).
pub const VIEWS: [(&str, f64); 2] = [("front", 0.0), ("above", 20.0)];

/// Pixels across the card's width in each depth map of the reported figure.
pub const PIXELS_ACROSS: f64 = 160.0;
/// Pixels across for comparing two cards of one model (openings kept or not, placements).
pub const PIXELS_ACROSS_QUICK: f64 = 96.0;

/// The figures of one view.
#[derive(Debug, Clone, Serialize, Deserialize, Default, PartialEq)]
#[serde(rename_all = "camelCase")]
pub struct ViewFigure {
    pub view: Cow<'static, str>,
    pub elevation_deg: f64,
    /// Mean |Δdepth| over the union of the silhouettes, mm on the sheet.
    pub mean_mm: f64,
    /// Intersection over union of the card's and the model's silhouettes (0..1).
    pub iou: f64,
}

/// The view deviation of a card: the mean of its views, and each view.
#[derive(Debug, Clone, Serialize, Deserialize, Default, PartialEq)]
#[serde(rename_all = "camelCase")]
pub struct ViewDeviation {
    /// Mean over the views of the mean |Δdepth|, mm on the sheet.
    pub mean_mm: f64,
    /// Mean over the views of the silhouette IoU.
    pub iou: f64,
    pub views: Vec<ViewFigure>,
}

impl ViewDeviation {
    /// One number to rank cards by (lower is better): the mean deviation in mm, plus the
    /// silhouette's misses weighted as a deviation of a tenth of the card's height.
    pub fn score(&self, card_height_mm: f64) -> f64 {
        self.mean_mm + (1.0 - self.iou) * 0.1 * card_height_mm
    }
}

/// A triangle in the card frame (cells), with whether it is a pop-up surface (`true`) or
/// the table or the wall (`false`).
type Tri = ([[f64; 3]; 3], bool);

/// The card's faces at 90° (cells) off the table and the wall, holes left out. The faces on
/// the two planes are left out too: the planes' own rectangles cover them at the same depth.
/// Neighbours in a row with the same depth whose shared corners lie on the straight sides of
/// their union are drawn as one quadrilateral (the same surface, fewer triangles). Row by
/// row from the back, left to right in each; the faces are read in their own (column)
/// order, each row's open run kept aside, so the large layout is walked once in memory order.
fn card_triangles(layout: &Layout) -> Vec<Tri> {
    let rows = layout.dims.rows();
    triangles_of_faces(rows, layout.faces.iter().map(|f| (f.q, f.corners3d)))
}

/// [`card_triangles`] of the lattice layout of `s` (every vertex at its lattice point), from
/// the depths alone: the same triangles, without building the layout. On the lattice, faces
/// of one depth side by side in a row always merge (their shared corners are equal and lie on
/// the row's two lines), and a face lies on the table or the wall exactly when its plane is
/// z = 0 or y = 0, so a row's runs of one depth are its quadrilaterals.
fn lattice_triangles(s: &Depths) -> Vec<Tri> {
    let d = s.dims;
    let rows = d.rows();
    let mut quads: Vec<Vec<Tri>> = vec![Vec::new(); rows];
    // Per row: the open run's first column and depth.
    let mut open: Vec<Option<(usize, i32)>> = vec![None; rows];
    let close = |quads: &mut Vec<Tri>, m: i32, (i0, q): (usize, i32), i1: usize| {
        let (x0, x1, m0, m1) = (i0 as f64, i1 as f64, m as f64, (m + 1) as f64);
        let quad = [lift(m, q, x0, m0), lift(m, q, x1, m0), lift(m, q, x1, m1), lift(m, q, x0, m1)];
        quads.push(([quad[0], quad[1], quad[2]], true));
        quads.push(([quad[0], quad[2], quad[3]], true));
    };
    for i in 0..d.nx {
        for (t, (m, &q)) in s.rows().zip(s.column(i)).enumerate() {
            if let Some(run) = open[t] {
                if run.1 == q {
                    continue;
                }
                close(&mut quads[t], m, run, i);
                open[t] = None;
            }
            if q != HOLE && plane(m, q).1 != 0 {
                open[t] = Some((i, q));
            }
        }
    }
    for ((t, run), m) in open.into_iter().enumerate().zip(s.rows()) {
        if let Some(run) = run {
            close(&mut quads[t], m, run, d.nx);
        }
    }
    quads.concat()
}

/// The triangles of [`card_triangles`] from the faces (depth, 3D corners) in column order.
fn triangles_of_faces(rows: usize, faces: impl Iterator<Item = (i32, [[f64; 3]; 4])>) -> Vec<Tri> {
    let on_plane = |c: &[[f64; 3]; 4]| {
        c.iter().all(|p| p[2].abs() < 1e-9) || c.iter().all(|p| p[1].abs() < 1e-9)
    };
    let on_line = |a: [f64; 3], b: [f64; 3], p: [f64; 3]| {
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
        let c = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        c.iter().all(|x| x.abs() < 1e-9)
    };
    // Per row: its quads so far, and its open run (first corners, depth, last corners).
    type Run = ([[f64; 3]; 4], i32, [[f64; 3]; 4]);
    let mut quads: Vec<Vec<Tri>> = vec![Vec::new(); rows];
    let mut open: Vec<Option<Run>> = vec![None; rows];
    let close = |quads: &mut Vec<Tri>, (start, _, end): Run| {
        let quad = [start[0], end[1], end[2], start[3]];
        quads.push(([quad[0], quad[1], quad[2]], true));
        quads.push(([quad[0], quad[2], quad[3]], true));
    };
    for (k, (fq, c)) in faces.enumerate() {
        let t = k % rows;
        if let Some((start, q, end)) = open[t] {
            // The shared corners so far lie on the line from the start to the old end; if the
            // old end lies on the line to the new end, all of them do.
            if fq == q
                && c[0] == end[1]
                && c[3] == end[2]
                && on_line(start[0], c[1], end[1])
                && on_line(start[3], c[2], end[2])
            {
                open[t] = Some((start, q, c));
                continue;
            }
            close(&mut quads[t], (start, q, end));
            open[t] = None;
        }
        if fq != HOLE && !on_plane(&c) {
            open[t] = Some((c, fq, c));
        }
    }
    for (t, run) in open.into_iter().enumerate() {
        if let Some(run) = run {
            close(&mut quads[t], run);
        }
    }
    quads.concat()
}

/// An orthographic depth map: first depth and whether it is a pop-up surface, per pixel.
#[derive(Clone)]
struct DepthMap {
    depth: Vec<f64>,
    pop: Vec<bool>,
}

/// A view: direction into the scene `d`, image axes `u` (right) and `v` (up), all unit.
#[derive(Clone, Copy, Debug)]
struct Camera {
    d: [f64; 3],
    u: [f64; 3],
    v: [f64; 3],
    /// Image origin (u, v) and pixel size, cells.
    o: [f64; 2],
    px: f64,
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Camera {
    fn new(
        elevation_deg: f64,
        nx: f64,
        ys: [f64; 2],
        zs: [f64; 2],
        across: f64,
    ) -> (Camera, usize, usize) {
        let (s, c) = elevation_deg.to_radians().sin_cos();
        let d = [0.0, -c, -s];
        let u = [1.0, 0.0, 0.0];
        let v = [0.0, -s, c];
        // The image covers the projections of the box [0, nx] × [0, depth] × [0, height].
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for y in ys {
            for z in zs {
                let t = dot([0.0, y, z], v);
                lo = lo.min(t);
                hi = hi.max(t);
            }
        }
        let px = nx / across;
        let w = across as usize;
        let h = ((hi - lo) / px).ceil().max(1.0) as usize;
        (Camera { d, u, v, o: [0.0, lo], px }, w, h)
    }
}

/// The depth map of the table and the wall alone, ray by ray.
fn plane_map(cam: &Camera, w: usize, h: usize, nx: f64, stage: &Stage) -> DepthMap {
    let [wy, tz] = stage.planes;
    let (depth, height) = (stage.depth, stage.height);
    let mut map = DepthMap { depth: vec![f64::INFINITY; w * h], pop: vec![false; w * h] };
    for y in 0..h {
        for x in 0..w {
            let (a, b) =
                (cam.o[0] + (x as f64 + 0.5) * cam.px, cam.o[1] + (y as f64 + 0.5) * cam.px);
            let o = [0, 1, 2].map(|k| a * cam.u[k] + b * cam.v[k]);
            if !(0.0..=nx).contains(&o[0]) {
                continue;
            }
            let mut best = f64::INFINITY;
            // The wall y = wy, z ∈ [tz, height].
            if cam.d[1] != 0.0 {
                let t = (wy - o[1]) / cam.d[1];
                let z = o[2] + t * cam.d[2];
                if (tz..=height).contains(&z) {
                    best = best.min(t);
                }
            }
            // The table z = tz, y ∈ [wy, depth].
            if cam.d[2] != 0.0 {
                let t = (tz - o[2]) / cam.d[2];
                let yy = o[1] + t * cam.d[1];
                if (wy..=depth).contains(&yy) {
                    best = best.min(t);
                }
            }
            map.depth[y * w + x] = best;
        }
    }
    map
}

/// ⌊x⌋ as an integer, for the image's range ([`crate::num::floor`]: this runs for every
/// triangle of a dense model).
#[inline]
fn floor(x: f64) -> i64 {
    crate::num::floor(x.clamp(-1e15, 1e15)) as i64
}

/// ⌈x⌉, as [`floor`].
#[inline]
fn ceil(x: f64) -> i64 {
    -floor(-x)
}

/// Draws `tris` over `map` (nearest surface wins). With `clip` = [y, z], what lies behind the
/// wall y or under the table z is not drawn (the model is clipped there).
fn rasterize(
    cam: &Camera,
    w: usize,
    h: usize,
    tris: &[Tri],
    clip: Option<[f64; 2]>,
    mut map: DepthMap,
) -> DepthMap {
    let [cy0, cz0] = clip.unwrap_or([f64::NEG_INFINITY; 2]);
    for (t, pop) in tris {
        let p = t.map(|q| {
            [
                (dot(q, cam.u) - cam.o[0]) / cam.px,
                (dot(q, cam.v) - cam.o[1]) / cam.px,
                dot(q, cam.d),
            ]
        });
        let area =
            (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
        if area.abs() < 1e-12 {
            continue; // edge-on
        }
        // The pixel centres (x + ½, y + ½) inside the bounding box; none for most triangles of
        // a dense mesh, which are skipped before any more work.
        let (lo_x, hi_x) = (p[0][0].min(p[1][0]).min(p[2][0]), p[0][0].max(p[1][0]).max(p[2][0]));
        let (lo_y, hi_y) = (p[0][1].min(p[1][1]).min(p[2][1]), p[0][1].max(p[1][1]).max(p[2][1]));
        let x0 = ceil(lo_x - 0.5).max(0);
        let y0 = ceil(lo_y - 0.5).max(0);
        let x1 = (floor(hi_x - 0.5) + 1).min(w as i64);
        let y1 = (floor(hi_y - 0.5) + 1).min(h as i64);
        if x0 >= x1 || y0 >= y1 {
            continue;
        }
        let (x0, x1, y0, y1) = (x0 as usize, x1 as usize, y0 as usize, y1 as usize);
        // Barycentric weights, depth and the clipped coordinates as affine functions of the
        // pixel centre: f(x, y) = f[0]·x + f[1]·y + f[2].
        let inv = 1.0 / area;
        let lin = |a: [f64; 3], b: [f64; 3]| {
            [
                -(b[1] - a[1]) * inv,
                (b[0] - a[0]) * inv,
                ((b[1] - a[1]) * a[0] - (b[0] - a[0]) * a[1]) * inv,
            ]
        };
        let e = [lin(p[1], p[2]), lin(p[2], p[0]), lin(p[0], p[1])];
        let mix = |v: [f64; 3]| -> [f64; 3] {
            [0, 1, 2].map(|c| e[0][c] * v[0] + e[1][c] * v[1] + e[2][c] * v[2])
        };
        let fz = mix([p[0][2], p[1][2], p[2][2]]);
        let fy = mix([t[0][1], t[1][1], t[2][1]]);
        let fh = mix([t[0][2], t[1][2], t[2][2]]);
        let clip = clip.is_some() && *pop;
        let at = |f: &[f64; 3], x: f64, y: f64| f[0] * x + f[1] * y + f[2];
        for y in y0..y1 {
            let cy = y as f64 + 0.5;
            // The span of pixel centres inside all three edges on this row.
            let (mut lo, mut hi) = (x0 as f64 + 0.5, x1 as f64 - 0.5);
            for f in &e {
                let c = f[1] * cy + f[2] + 1e-9;
                if f[0] > 0.0 {
                    lo = lo.max(-c / f[0]);
                } else if f[0] < 0.0 {
                    hi = hi.min(-c / f[0]);
                } else if c < 0.0 {
                    hi = f64::NEG_INFINITY;
                }
            }
            if hi < lo {
                continue;
            }
            let xa = ceil(lo - 0.5).max(x0 as i64) as usize;
            let xb = (floor(hi - 0.5) + 1).clamp(0, x1 as i64) as usize;
            for x in xa..xb {
                let cx = x as f64 + 0.5;
                let z = at(&fz, cx, cy);
                let k = y * w + x;
                if z >= map.depth[k] {
                    continue;
                }
                // The model is clipped at the table and the wall: keep what is above and in
                // front of them.
                if clip && (at(&fy, cx, cy) < cy0 || at(&fh, cx, cy) < cz0) {
                    continue;
                }
                map.depth[k] = z;
                map.pop[k] = *pop;
            }
        }
    }
    map
}

/// Where the model stands: the wall's y and the table's z (cells of the card's grid), and
/// how far the scene reaches forward and up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stage {
    pub planes: [f64; 2],
    pub depth: f64,
    pub height: f64,
}

impl Stage {
    /// The card's own stage: the backdrop's and the ground's planes.
    pub fn of_card(layout: &Layout) -> Stage {
        Stage::of_grid(layout.dims)
    }
    /// The stage of a card on grid `d`.
    pub fn of_grid(d: GridDims) -> Stage {
        Stage { planes: [0.0, 0.0], depth: d.m_end() as f64, height: -d.m_min() as f64 }
    }
}

/// The depth maps (cards, model) of one view, and the camera's image size. The cards stand
/// on their own stage, the model on `stage`; the model is drawn once for all the cards, and
/// the empty stage once when the two stages are one.
fn maps<const C: usize>(
    dims: GridDims,
    cards: [&[Tri]; C],
    model: &[Tri],
    stage: &Stage,
    elevation_deg: f64,
    across: f64,
) -> (usize, usize, [DepthMap; C], DepthMap) {
    let own = Stage::of_grid(dims);
    let nx = dims.nx as f64;
    let ys = [stage.planes[0].min(0.0), own.depth.max(stage.depth)];
    let zs = [stage.planes[1].min(0.0), own.height.max(stage.height)];
    let (cam, w, h) = Camera::new(elevation_deg, nx, ys, zs, across);
    let empty = plane_map(&cam, w, h, nx, &own);
    let cards = cards.map(|t| rasterize(&cam, w, h, t, None, empty.clone()));
    let empty = if *stage == own { empty } else { plane_map(&cam, w, h, nx, stage) };
    let scene = rasterize(&cam, w, h, model, Some(stage.planes), empty);
    (w, h, cards, scene)
}

fn model_tris(model: &[[[f64; 3]; 3]]) -> Vec<Tri> {
    model.iter().map(|t| (*t, true)).collect()
}

/// The view deviation of `layout` against `model`, triangles in the card frame at 90°, in
/// cells (the ghost's frame before scaling to mm).
pub fn view_deviation(layout: &Layout, model: &[[[f64; 3]; 3]]) -> ViewDeviation {
    view_deviation_on(layout, model, &Stage::of_card(layout), PIXELS_ACROSS)
}

/// [`view_deviation`] with the model on its own `stage` (for comparing placements against the
/// whole model: the placement search).
/// `across` pixels across the card's width.
pub fn view_deviation_on(
    layout: &Layout,
    model: &[[[f64; 3]; 3]],
    stage: &Stage,
    across: f64,
) -> ViewDeviation {
    let card = card_triangles(layout);
    deviation_of(layout.dims, layout.sheet.mm_per_cell, &card, model, stage, across)
}

/// [`view_deviation_on`] of the lattice layout of card `s` (every vertex at its lattice
/// point) with `mm_per_cell`, read from the depths without building the layout — for comparing
/// cards the pipeline only checks (openings kept or not). The same figures, to the bit.
pub fn lattice_view_deviation_on(
    s: &Depths,
    mm_per_cell: f64,
    model: &[[[f64; 3]; 3]],
    stage: &Stage,
    across: f64,
) -> ViewDeviation {
    deviation_of(s.dims, mm_per_cell, &lattice_triangles(s), model, stage, across)
}

/// [`lattice_view_deviation_on`] of two cards on one grid (the model drawn once).
pub fn lattice_view_deviations_on(
    cards: [&Depths; 2],
    mm_per_cell: f64,
    model: &[[[f64; 3]; 3]],
    stage: &Stage,
    across: f64,
) -> [ViewDeviation; 2] {
    let dims = cards[0].dims;
    debug_assert_eq!(cards[1].dims, dims, "two cards on one grid");
    let [a, b] = cards.map(lattice_triangles);
    deviations_of(dims, mm_per_cell, [&a, &b], model, stage, across)
}

fn deviation_of(
    dims: GridDims,
    k: f64,
    card: &[Tri],
    model: &[[[f64; 3]; 3]],
    stage: &Stage,
    across: f64,
) -> ViewDeviation {
    let [v] = deviations_of(dims, k, [card], model, stage, across);
    v
}

/// The view deviations of several cards on one grid against one model.
fn deviations_of<const C: usize>(
    dims: GridDims,
    k: f64,
    cards: [&[Tri]; C],
    model: &[[[f64; 3]; 3]],
    stage: &Stage,
    across: f64,
) -> [ViewDeviation; C] {
    let model = model_tris(model);
    let mut views: [Vec<ViewFigure>; C] = std::array::from_fn(|_| Vec::new());
    for (name, elev) in VIEWS {
        let (w, h, cards, b) = maps(dims, cards, &model, stage, elev, across);
        for (a, views) in cards.iter().zip(&mut views) {
            let (mut sum, mut union, mut inter) = (0.0, 0usize, 0usize);
            for p in 0..w * h {
                if !(a.pop[p] || b.pop[p]) {
                    continue;
                }
                union += 1;
                inter += (a.pop[p] && b.pop[p]) as usize;
                let (da, db) = (a.depth[p], b.depth[p]);
                if da.is_finite() && db.is_finite() {
                    sum += (da - db).abs();
                }
            }
            views.push(ViewFigure {
                view: name.into(),
                elevation_deg: elev,
                mean_mm: sum / union.max(1) as f64 * k,
                iou: if union == 0 { 1.0 } else { inter as f64 / union as f64 },
            });
        }
    }
    views.map(|views| {
        let n = views.len() as f64;
        ViewDeviation {
            mean_mm: views.iter().map(|v| v.mean_mm).sum::<f64>() / n,
            iou: views.iter().map(|v| v.iou).sum::<f64>() / n,
            views,
        }
    })
}

/// The placed model alone as a depth map, `per_cell` pixels a cell, from `elevation_deg` above
/// the front (0: the front, 90: straight down), clipped at the table and the wall: where the
/// outline stage ([`crate::outline`]) reads the model's edges.
#[derive(Debug)]
pub(crate) struct ModelImage {
    cam: Camera,
    w: usize,
    h: usize,
    depth: Vec<f64>,
}

impl ModelImage {
    pub(crate) fn new(
        model: &[[[f64; 3]; 3]],
        dims: GridDims,
        elevation_deg: f64,
        per_cell: f64,
    ) -> Self {
        let st = Stage::of_grid(dims);
        let nx = dims.nx as f64;
        let across = (nx * per_cell).round().max(1.0);
        let (cam, w, h) = Camera::new(elevation_deg, nx, [0.0, st.depth], [0.0, st.height], across);
        let empty = DepthMap { depth: vec![f64::INFINITY; w * h], pop: vec![false; w * h] };
        let map = rasterize(&cam, w, h, &model_tris(model), Some([0.0, 0.0]), empty);
        ModelImage { cam, w, h, depth: map.depth }
    }
    /// The pixel size, cells.
    pub(crate) fn px(&self) -> f64 {
        self.cam.px
    }
    /// How far along the view point `p` lies (the depth a surface through it would have).
    pub(crate) fn depth_of(&self, p: [f64; 3]) -> f64 {
        dot(p, self.cam.d)
    }
    /// The depth of the model's first surface on the ray through `p` (its pixel), infinite
    /// where the ray meets none or leaves the image.
    pub(crate) fn depth_at(&self, p: [f64; 3]) -> f64 {
        let x = (dot(p, self.cam.u) - self.cam.o[0]) / self.cam.px;
        let y = (dot(p, self.cam.v) - self.cam.o[1]) / self.cam.px;
        if !(x >= 0.0 && y >= 0.0 && x < self.w as f64 && y < self.h as f64) {
            return f64::INFINITY;
        }
        self.depth[y as usize * self.w + x as usize]
    }
}

/// The depth maps of one view, rows from the bottom of the image up: per pixel the depth
/// along the view (cells) and whether the surface met is a pop-up surface, for the card and
/// for the placed model.
#[derive(Debug, Clone)]
pub struct DepthMaps {
    pub w: usize,
    pub h: usize,
    pub card_depth: Vec<f64>,
    pub card_pop: Vec<bool>,
    pub model_depth: Vec<f64>,
    pub model_pop: Vec<bool>,
}

/// [`DepthMaps`] of the card and its placed model from `elevation_deg` above the front.
pub fn depth_maps(layout: &Layout, model: &[[[f64; 3]; 3]], elevation_deg: f64) -> DepthMaps {
    let stage = Stage::of_card(layout);
    let card = card_triangles(layout);
    let (w, h, [a], b) =
        maps(layout.dims, [&card], &model_tris(model), &stage, elevation_deg, PIXELS_ACROSS);
    DepthMaps { w, h, card_depth: a.depth, card_pop: a.pop, model_depth: b.depth, model_pop: b.pop }
}

/// Depth maps of one view as images (card, model), for looking at: grey from near (dark) to
/// far (light), the silhouette tinted blue. Rows top to bottom, RGB.
pub fn depth_images(
    layout: &Layout,
    model: &[[[f64; 3]; 3]],
    elevation_deg: f64,
) -> (usize, usize, Vec<u8>, Vec<u8>) {
    let d = layout.dims;
    let far = (d.m_end() as f64).max(-d.m_min() as f64) * 1.5;
    let m = depth_maps(layout, model, elevation_deg);
    let (w, h) = (m.w, m.h);
    let img = |depth: &[f64], pop: &[bool]| {
        let mut out = Vec::with_capacity(w * h * 3);
        for y in (0..h).rev() {
            for x in 0..w {
                let k = y * w + x;
                let g = if depth[k].is_finite() {
                    (255.0 * (depth[k] + far * 0.5) / (far * 1.5)).clamp(0.0, 255.0) as u8
                } else {
                    255
                };
                if pop[k] {
                    out.extend_from_slice(&[g / 2, g / 2 + 40, 255 - g / 3]);
                } else {
                    out.extend_from_slice(&[g, g, g]);
                }
            }
        }
        out
    };
    (w, h, img(&m.card_depth, &m.card_pop), img(&m.model_depth, &m.model_pop))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::card::{Depths, GridDims};
    use crate::layout::{build, Vertices};

    /// A card and a model that agree: a box standing on the ground against the backdrop.
    fn box_card(nx: usize, w: [usize; 2], h: i32, dy: i32) -> Layout {
        let dims = GridDims { nx, ny: 12, nz: 12 };
        let mut s = Depths::new(dims, 0);
        for i in 0..nx {
            for m in s.rows() {
                s.set(i, m, crate::card::q_min(m));
                if !(w[0]..w[1]).contains(&i) {
                    continue;
                }
                // Box of depth dy and height h against the backdrop: its roof at z = h runs
                // from y = 0 to y = dy, its front at y = dy from z = h to 0.
                let q = if m < -h {
                    -2 * m - 1 // backdrop
                } else if m < dy - h {
                    2 * h // roof
                } else if m < dy {
                    2 * (dy - m - 1) + 1 // front face at y = dy
                } else {
                    0
                };
                s.set(i, m, q);
            }
        }
        build(&s, &Vertices::lattice(dims), [210.0, 297.0], 10.0)
    }

    fn boxes(lo: [f64; 3], hi: [f64; 3]) -> Vec<[[f64; 3]; 3]> {
        let mut m = crate::import::Mesh::default();
        crate::sample::push_box(
            &mut m,
            [lo[0], lo[2], lo[1]].map(|v| v as f32),
            [hi[0], hi[2], hi[1]].map(|v| v as f32),
        );
        // The box helper is in glTF's frame (Y up, front +Z): map to the card frame.
        m.triangles.iter().map(|t| t.map(|p| [p[0] as f64, p[2] as f64, p[1] as f64])).collect()
    }

    /// The card's quads as drawn row by row (the layout read across its columns): the
    /// order and the merging [`card_triangles`] must keep.
    fn card_triangles_by_rows(layout: &Layout) -> Vec<Tri> {
        let d = layout.dims;
        let mut out = Vec::new();
        let on_plane = |c: &[[f64; 3]; 4]| {
            c.iter().all(|p| p[2].abs() < 1e-9) || c.iter().all(|p| p[1].abs() < 1e-9)
        };
        let on_line = |a: [f64; 3], b: [f64; 3], p: [f64; 3]| {
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let v = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
            let c =
                [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
            c.iter().all(|x| x.abs() < 1e-9)
        };
        for m in d.m_min()..d.m_end() {
            let mut i = 0;
            while i < d.nx {
                let f = layout.face(i, m);
                if f.q == HOLE || on_plane(&f.corners3d) {
                    i += 1;
                    continue;
                }
                let (start, q, mut end) = (f.corners3d, f.q, f.corners3d);
                let mut j = i + 1;
                while j < d.nx {
                    let c = layout.face(j, m).corners3d;
                    if layout.face(j, m).q != q || c[0] != end[1] || c[3] != end[2] {
                        break;
                    }
                    if !(on_line(start[0], c[1], end[1]) && on_line(start[3], c[2], end[2])) {
                        break;
                    }
                    end = c;
                    j += 1;
                }
                out.push(([start[0], end[1], end[2]], true));
                out.push(([start[0], end[2], start[3]], true));
                i = j;
            }
        }
        out
    }

    #[test]
    fn card_triangles_are_those_drawn_row_by_row() {
        for (name, mesh) in [
            ("temple", crate::sample::temple()),
            ("colonnade", crate::sample::colonnade(6)),
            ("wedge", crate::sample::wedge()),
        ] {
            let o = crate::Options { resolution: 48, ..Default::default() };
            let card = crate::pipeline::generate_mesh(&mesh, &o, &mut |_, _| {}).unwrap();
            let (a, b) = (card_triangles(&card.layout), card_triangles_by_rows(&card.layout));
            assert!(!a.is_empty(), "{name}");
            assert_eq!(a, b, "{name}");
        }
    }

    /// The triangles and figures read from the depths are those of the lattice layout, on
    /// cards with holes (the colonnade's openings, a cut-away block) and without.
    #[test]
    fn the_lattice_view_from_the_depths_is_that_of_the_lattice_layout() {
        let mut holes = 0;
        for (name, mesh) in [
            ("colonnade", crate::sample::colonnade(6)),
            ("deep", crate::sample::deep_building()),
            ("wedge", crate::sample::wedge()),
        ] {
            let o = crate::Options { resolution: 48, ..Default::default() };
            let card = crate::pipeline::generate_mesh(&mesh, &o, &mut |_, _| {}).unwrap();
            assert!(crate::verify::verify(&card.layout).ok, "{name}");
            // The card, and its depths with a row of holes cut (a view's input, not a card).
            let mut s = card.realized.clone();
            for i in 3..9.min(s.dims.nx) {
                s.set(i, 2, HOLE);
            }
            for s in [card.realized.clone(), s] {
                holes += (0..s.dims.nx)
                    .flat_map(|i| s.column(i).to_vec())
                    .filter(|&q| q == HOLE)
                    .count();
                let l = crate::layout::build(
                    &s,
                    &Vertices::lattice(s.dims),
                    [o.sheet_width_mm, o.sheet_height_mm],
                    o.margin_mm,
                );
                assert_eq!(lattice_triangles(&s), card_triangles(&l), "{name}");
                let placed = crate::pipeline::placed_model(&mesh, &card.placement);
                let stage = Stage::of_card(&l);
                let k = l.sheet.mm_per_cell;
                let one = lattice_view_deviation_on(&s, k, &placed, &stage, PIXELS_ACROSS_QUICK);
                assert_eq!(
                    one,
                    view_deviation_on(&l, &placed, &stage, PIXELS_ACROSS_QUICK),
                    "{name}"
                );
                let r = &card.realized;
                let [a, b] =
                    lattice_view_deviations_on([&s, r], k, &placed, &stage, PIXELS_ACROSS_QUICK);
                assert_eq!(a, one, "{name}");
                assert_eq!(
                    b,
                    lattice_view_deviation_on(r, k, &placed, &stage, PIXELS_ACROSS_QUICK)
                );
                // On a stage of its own (the placement search's), the model's empty map is
                // drawn for it.
                let other = Stage { planes: [-2.0, -3.0], ..stage };
                assert_eq!(
                    lattice_view_deviation_on(&s, k, &placed, &other, PIXELS_ACROSS_QUICK),
                    view_deviation_on(&l, &placed, &other, PIXELS_ACROSS_QUICK),
                    "{name}"
                );
            }
        }
        assert!(holes > 0);
    }

    #[test]
    fn a_card_equal_to_its_model_deviates_by_nothing() {
        let l = box_card(20, [5, 15], 6, 4);
        let v = view_deviation(&l, &boxes([5.0, 0.0, 0.0], [15.0, 4.0, 6.0]));
        assert!(v.mean_mm < 0.05 * l.sheet.mm_per_cell, "{v:?}");
        assert!(v.iou > 0.97, "{v:?}");
    }

    #[test]
    fn a_deeper_card_deviates_by_the_difference_in_depth() {
        // The card's box stands 3 cells further forward than the model's.
        let l = box_card(20, [5, 15], 6, 7);
        let v = view_deviation(&l, &boxes([5.0, 0.0, 0.0], [15.0, 4.0, 6.0]));
        let front = &v.views[0];
        // From the front, every silhouette pixel is 3 cells off.
        assert!((front.mean_mm / l.sheet.mm_per_cell - 3.0).abs() < 0.2, "{v:?}");
        assert!(front.iou > 0.97, "{v:?}");
    }

    #[test]
    fn a_missing_part_lowers_the_iou() {
        let l = box_card(20, [5, 10], 6, 4);
        let v = view_deviation(&l, &boxes([5.0, 0.0, 0.0], [15.0, 4.0, 6.0]));
        assert!((v.views[0].iou - 0.5).abs() < 0.05, "{v:?}");
        assert!(v.mean_mm > 1.0, "{v:?}");
    }
}
