//! Outlines from the model (DESIGN §3.5.2, issue 23 item 2; Le et al. 2014 keep the model's
//! contours): the cut lines' vertices placed on the model's own edges, not on the lattice.
//!
//! The placed model is drawn twice as a depth map ([`ModelImage`]): from the front, where a
//! vertical patch is seen, and from above, where a horizontal one is. A cut separates two
//! faces; the nearer of them (along the card's diagonal view (0, 1, 1)) is the one whose edge
//! the cut is. Along a line across the cut at the middle of each of its lattice edges, in that
//! face's plane, the model's depth is read in the face's view; its step away from the viewer
//! nearest the cut, from the face's side (the model there within [`BEHIND`] of the face) to
//! the other's, within [`REACH`] of the lattice line, is where the model's edge crosses. A
//! step, not a depth: the grid's rounding puts every face up to two cells in front of the
//! surface it stands for, but the model's edge is where its surface drops, wherever the faces
//! are.
//!
//! Targets are given to the vertices whose place the model defines: the runs of cut that
//! stand for one straight edge of the model ([`targets`]), each moved across to it whole, so
//! it stays one straight cut and its corners stay sharp. A staircase, a slope, a curve get
//! none: smoothing and straightening place them as before (`refine`). A target is clamped
//! to the vertex's safe zone, so the verifier's half-cell rule (DESIGN §4, check 1) holds
//! whatever the model is; a fold's vertices never leave its line.

use crate::card::{lift, orientation, plane, Depths, Orientation, HOLE, UNSET};
use crate::lattice::{CutGraph, Vertices};
use crate::view::ModelImage;

/// How far from its lattice point a vertex looks for the model's edge, cells. An edge farther
/// off is not this cut's.
pub const REACH: f64 = 1.0;

/// Pixels a cell in the model's depth maps, at most (fewer past 512 columns, to bound memory).
const PER_CELL: f64 = 4.0;

/// How far apart (cells) a run's crossings may lie and the run still be one straight edge
/// of the model: about two pixels of its depth maps.
pub const STRAIGHT: f64 = 0.3;

/// Two parallel faces closer than this along the view (cells) are not told apart: no target.
const MIN_GAP: f64 = 0.9;

/// The smallest step in the model's depth (cells) taken for an edge.
const MIN_JUMP: f64 = 0.5;

/// Where the model is empty, its depth for comparing steps: this far behind the face, cells.
const FAR: f64 = 64.0;

/// How far behind a face (cells) the model's surface may lie and still be that face's: the
/// grid's rounding puts a face up to two cells in front of the surface it stands for.
const BEHIND: f64 = 2.5;

/// The model drawn for reading its edges: from the front and from above.
#[derive(Debug)]
pub struct Outlines {
    front: ModelImage,
    top: ModelImage,
}

impl Outlines {
    /// The depth maps of the placed model (triangles in cells of the card's grid `dims`).
    pub fn new(model: &[[[f64; 3]; 3]], dims: crate::card::GridDims) -> Self {
        // Whole pixels a cell, so that the pixels' edges fall on the lattice's lines.
        let per_cell = PER_CELL.min((2048 / dims.nx.max(1)) as f64).max(1.0);
        // Across the fold snapped to 2⁻¹⁶ of a cell, as the voxelization does: a vertex and
        // its mirror image (a float apart) then cover the same pixels of a symmetric model.
        let snap = |v: f64| crate::num::round(v * 65536.0) / 65536.0;
        let model: Vec<[[f64; 3]; 3]> =
            model.iter().map(|t| t.map(|p| [snap(p[0]), p[1], p[2]])).collect();
        Outlines {
            front: ModelImage::new(&model, dims, 0.0, per_cell),
            top: ModelImage::new(&model, dims, 90.0, per_cell),
        }
    }
    fn image(&self, o: Orientation) -> &ModelImage {
        match o {
            Orientation::Vertical => &self.front,
            Orientation::Horizontal => &self.top,
        }
    }
}

/// A face of the card next to a cut: its row and depth.
#[derive(Clone, Copy)]
struct Face {
    m: i32,
    q: i32,
}

fn face(s: &Depths, i: isize, m: i32) -> Option<Face> {
    if i < 0 || i as usize >= s.cols() || m < s.dims.m_min() || m >= s.dims.m_end() {
        return None;
    }
    let q = s.get(i as usize, m);
    (q != HOLE && q != UNSET).then_some(Face { m, q })
}

/// Where the model's edge crosses the line through `(x, s)` along `axis` (0: x, 1: s) between
/// face `a` (on the side of smaller coordinates) and face `b`: the coordinate, if the model
/// has an edge there within [`REACH`].
fn crossing(
    o: &Outlines,
    a: Option<Face>,
    b: Option<Face>,
    at: [f64; 2],
    axis: usize,
) -> Option<f64> {
    let point = |f: Face, t: f64| {
        let p = if axis == 0 { [t, at[1]] } else { [at[0], t] };
        lift(f.m, f.q, p[0], p[1])
    };
    let c = at[axis];
    let near = |f: Face| {
        let p = point(f, c);
        p[1] + p[2]
    };
    // The nearer face, whose edge the cut is, and whether it lies on the low side.
    let (f, other, low) = match (a, b) {
        (Some(a), Some(b)) if near(a) >= near(b) => (a, Some(b), true),
        (Some(a), Some(b)) => (b, Some(a), false),
        (Some(a), None) => (a, None, true),
        (None, Some(b)) => (b, None, false),
        (None, None) => return None,
    };
    if plane(f.m, f.q).1 == 0 {
        return None; // the ground or the backdrop: no edge of the model's
    }
    let img = o.image(orientation(f.q));
    let df = img.depth_of(point(f, c));
    // The smallest step in the model's depth that is this edge: half the faces' distance
    // when they are parallel, else half a cell.
    let min_jump = match other {
        Some(g) if orientation(g.q) == orientation(f.q) => {
            let dg = img.depth_of(point(g, c));
            if dg - df < MIN_GAP {
                return None;
            }
            (0.5 * (dg - df)).max(MIN_JUMP)
        }
        _ => MIN_JUMP,
    };
    let px = img.px();
    let steps = (REACH / px).ceil() as i32;
    // Depth along the view, the empty far away (finite, so that jumps compare).
    let depth = |t: f64| img.depth_at(point(f, t)).min(df + FAR);
    // The model's edge: its step in depth from f's side (near f's plane) to the other's
    // nearest to c.
    let mut found: Vec<(f64, f64)> = Vec::new();
    // Samples at the pixels' centres (a pixel's edges fall on the lattice's lines): a step
    // between two is at the edge between their pixels.
    let mut prev = depth(c - (steps as f64 - 0.5) * px);
    for k in -steps + 1..steps {
        let t = c + k as f64 * px;
        let now = depth(t + px / 2.0);
        let (near, jump) = if low { (prev, now - prev) } else { (now, prev - now) };
        if jump >= min_jump && near < df + BEHIND {
            found.push((t, jump));
        }
        prev = now;
    }
    // The nearest; two as near on both sides are the mirror of each other: then neither.
    let dist = |t: f64| (t - c).abs();
    let best = found.iter().map(|f| f.0).min_by(|a, b| dist(*a).total_cmp(&dist(*b)))?;
    let tie = found.iter().any(|f| f.0 != best && (dist(f.0) - dist(best)).abs() < 1e-9);
    (!tie).then_some(best)
}

/// Per lattice vertex of card `s`, where the model puts it (x, s), `NaN` where it does not:
/// each already within `safe` of the lattice point (Δs = 0 on a fold line).
///
/// A straight run of cut (two edges or more along one lattice line) is one edge of the model
/// when the model's edge crosses at least half of its edges, each at its middle, all within
/// [`STRAIGHT`] of one another: then every vertex of the run, its ends too, goes to their
/// median across the run. A curve or a slope crosses a run's edges at places that drift
/// apart, so its runs keep their lattice places for smoothing and straightening to round.
pub(crate) fn targets(
    s: &Depths,
    g: &CutGraph,
    v: &Vertices,
    o: &Outlines,
    safe: f64,
) -> Vec<[f64; 2]> {
    let d = s.dims;
    let mut raw = vec![[f64::NAN; 2]; v.pos.len()];
    let linked = |a: usize, b: usize| g.nbr[a][..(g.deg[a] as usize).min(4)].contains(&(b as u32));
    // The run's edges' crossings → the run's place, if it is one edge of the model.
    let place = |found: &mut Vec<f64>, edges: usize| {
        if found.len() < 2 || found.len() * 2 < edges {
            return None;
        }
        found.sort_by(f64::total_cmp);
        let (lo, hi) = (found[0], found[found.len() - 1]);
        // The median, the middle two's mean when they are even: a run and its mirror image
        // are placed alike.
        let n = found.len();
        (hi - lo <= STRAIGHT).then(|| 0.5 * (found[(n - 1) / 2] + found[n / 2]))
    };
    let mut run: Vec<usize> = Vec::new();
    let mut found: Vec<f64> = Vec::new();
    let px = o.front.px();
    // Along x = i: runs of vertical cut edges; edge m spans rows m, between columns i − 1, i.
    for i in 0..=d.nx {
        let mut m0 = d.m_min();
        for m in d.m_min()..=d.m_end() {
            let k = v.index(i, m);
            run.push(k);
            let on = m < d.m_end() && linked(k, v.index(i, m + 1));
            if !on {
                if run.len() > 2 {
                    found.clear();
                    for e in m0..m {
                        let (a, b) = (face(s, i as isize - 1, e), face(s, i as isize, e));
                        found.extend(crossing(o, a, b, [i as f64, e as f64 + 0.5], 0));
                    }
                    if let Some(x) = place(&mut found, run.len() - 1) {
                        for &k in &run {
                            raw[k][0] = x;
                        }
                    }
                }
                run.clear();
                m0 = m + 1;
            }
        }
    }
    // Along s = m: runs of cut edges across; edge i spans column i, between rows m − 1, m.
    // A run that ends on a fold line stays on it (the fold is straight).
    for m in d.m_min()..=d.m_end() {
        let mut i0 = 0;
        for i in 0..=d.nx {
            let k = v.index(i, m);
            run.push(k);
            let on = i < d.nx && linked(k, v.index(i + 1, m));
            if !on {
                if run.len() > 2 && !run.iter().any(|&k| g.on_fold[k]) {
                    found.clear();
                    for e in i0..i {
                        let (a, b) = (face(s, e as isize, m - 1), face(s, e as isize, m));
                        // Read at the two pixels either side of the column's middle (a pixel
                        // edge), so that a column and its mirror image read the same.
                        let x = e as f64 + 0.5;
                        let at = |x: f64| crossing(o, a, b, [x, m as f64], 1);
                        let two = [at(x - px / 2.0), at(x + px / 2.0)];
                        let got: Vec<f64> = two.into_iter().flatten().collect();
                        if !got.is_empty() {
                            found.push(got.iter().sum::<f64>() / got.len() as f64);
                        }
                    }
                    if let Some(y) = place(&mut found, run.len() - 1) {
                        for &k in &run {
                            raw[k][1] = y;
                        }
                    }
                }
                run.clear();
                i0 = i + 1;
            }
        }
    }
    let mut out = vec![[f64::NAN; 2]; v.pos.len()];
    for (k, t) in raw.iter().enumerate() {
        let h = v.pos[k];
        for ax in 0..2 {
            if t[ax].is_finite() {
                out[k][ax] = t[ax].clamp(h[ax] - safe, h[ax] + safe);
            }
        }
    }
    out
}

/// The lattice vertices of the patches of `layout` narrower than `min_mm` on the sheet (the
/// shorter side of a patch's bounding box, as [`crate::cost`] measures it), but the ground's
/// and the backdrop's: where the outlines may not move the cut lines.
pub(crate) fn narrow(layout: &crate::layout::Layout, min_mm: f64) -> Vec<bool> {
    let d = layout.dims;
    let rows = d.rows();
    let v = Vertices::lattice(d);
    let mut off = vec![false; v.pos.len()];
    let k = layout.sheet.mm_per_cell;
    for (p, w) in crate::cost::widths(layout) {
        if w * k < min_mm - 1e-9 {
            for &f in &layout.patches[p].faces {
                let (i, m) = (f as usize / rows, (f as usize % rows) as i32 + d.m_min());
                for (di, dm) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    off[v.index(i + di, m + dm)] = true;
                }
            }
        }
    }
    off
}
