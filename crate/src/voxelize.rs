//! Placement (DESIGN §1) and exact voxelization (DESIGN §3.2, paper §5.1).
//!
//! The model is mapped into the card frame (X along the fold, Y towards the viewer, Z up),
//! rotated about Z, clipped at the ground and backdrop planes, and covered by a grid of cubic
//! cells with N cells along its largest extent. A cell is marked when a triangle touches it
//! (closed boxes), decided exactly by clipping each triangle to the cell's column.

use crate::card::GridDims;
use crate::error::{Error, Result};
use crate::import::Mesh;
use crate::num::{ceil, floor};
use crate::options::{Options, UpAxis};

mod fit;
pub use fit::{fit_grid, GridFit};

/// Empty cells kept left and right of the model (a vertex on a cell boundary touches both
/// neighbours, so two cells keep the outermost column empty).
pub const MARGIN_X: usize = 2;
/// Empty cells kept in front of and above the model.
pub const MARGIN_FRONT_TOP: usize = 1;
/// The model is voxelized half a cell back in Y and Z: a cell (i, j, k) takes what lies
/// within half a cell of its front face (y = j + 1) or its top (z = k + 1), so a wall or a
/// roof stands on the grid plane nearest to it, not on the next one out (DESIGN §3.2). The
/// shift is along (0, 1, 1), the line of sight: the layout (x, y − z) does not move.
pub const ROUND: f64 = 0.5;
/// What a column ignores at each side line, in cells: numerical noise of a vertex that lies
/// on the line.
const X_SLACK: f64 = 1e-6;
/// Grid coordinates are multiples of 1 / SNAP cells.
const SNAP: f64 = 65536.0;
/// How far the cell may stray from size / N to lay the grid on the model's planes.
pub const FIT_RANGE: f64 = 0.06;

/// How model coordinates map onto the grid: card-frame point p lies at grid coordinate
/// (p − origin) / cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    pub origin: [f64; 3],
    pub cell: f64,
    /// Rotation about Z, radians, applied after the axis map.
    pub rotate: f64,
    pub up: UpAxis,
}

impl Placement {
    /// Maps a model point (file frame) into the card frame, before scaling.
    #[inline]
    pub fn to_card(&self, p: [f32; 3]) -> [f64; 3] {
        to_card(p, self.up, self.rotate)
    }
    /// Maps a model point (file frame) to grid coordinates (cells).
    #[inline]
    pub fn to_grid(&self, p: [f32; 3]) -> [f64; 3] {
        let c = self.to_card(p);
        [
            (c[0] - self.origin[0]) / self.cell,
            (c[1] - self.origin[1]) / self.cell,
            (c[2] - self.origin[2]) / self.cell,
        ]
    }
}

/// glTF is Y-up with the front facing +Z: file (x, y, z) ↦ card (x, z, y). A Z-up file facing
/// −Y (the common CAD convention) maps as (x, −y, z). Both keep orientation in the
/// left-handed card frame. Then rotate about Z by `rot` (counter-clockwise seen from above).
#[inline]
fn to_card(p: [f32; 3], up: UpAxis, rot: f64) -> [f64; 3] {
    let [x, y, z] = p.map(|v| v as f64);
    let (cx, cy, cz) = match up {
        UpAxis::Y => (x, z, y),
        UpAxis::Z => (x, -y, z),
    };
    let (s, c) = rot.sin_cos();
    [c * cx - s * cy, s * cx + c * cy, cz]
}

/// The marked cells of the grid: bit ((i · ny) + j) · nz + k.
#[derive(Debug, Clone)]
pub struct Voxels {
    pub dims: GridDims,
    pub placement: Placement,
    bits: Vec<u64>,
    /// Triangles that touched the grid (degenerate ones dropped).
    pub triangles: usize,
    /// How the grid was laid on the model's planes (DESIGN §3.2.1).
    pub fit: GridFit,
}

impl Voxels {
    /// An empty grid (for tests and synthetic scenes).
    pub fn empty(dims: GridDims) -> Self {
        let n = dims.nx * dims.ny * dims.nz;
        Voxels {
            dims,
            placement: Placement { origin: [0.0; 3], cell: 1.0, rotate: 0.0, up: UpAxis::Y },
            bits: vec![0; n.div_ceil(64)],
            triangles: 0,
            fit: GridFit { cell: 1.0, phase: 0.0, misfit_before: 0.0, misfit: 0.0, planar: 0.0 },
        }
    }
    #[inline]
    fn bit(&self, i: usize, j: usize, k: usize) -> usize {
        (i * self.dims.ny + j) * self.dims.nz + k
    }
    #[inline]
    pub fn get(&self, i: usize, j: usize, k: usize) -> bool {
        let b = self.bit(i, j, k);
        self.bits[b >> 6] >> (b & 63) & 1 == 1
    }
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, k: usize) {
        let b = self.bit(i, j, k);
        self.bits[b >> 6] |= 1 << (b & 63);
    }
    /// Marks the cells k in [k0, k1] of column (i, j): consecutive bits, set a word at a time.
    #[inline]
    fn set_run(&mut self, i: usize, j: usize, k0: usize, k1: usize) {
        let (b0, b1) = (self.bit(i, j, k0), self.bit(i, j, k1) + 1);
        let (w0, w1) = (b0 >> 6, (b1 - 1) >> 6);
        let lo = u64::MAX << (b0 & 63);
        let hi = u64::MAX >> (63 - ((b1 - 1) & 63));
        if w0 == w1 {
            self.bits[w0] |= lo & hi;
        } else {
            self.bits[w0] |= lo;
            self.bits[w0 + 1..w1].fill(u64::MAX);
            self.bits[w1] |= hi;
        }
    }
    /// The grid coarsened by `f`: a coarse cell is marked when any of its f³ fine cells is.
    /// The margins stay empty (the outermost columns, the front row and the top layer), so the
    /// coarse grid is a valid, cheaper stand-in for voxelizing again at N / f.
    pub fn downsample(&self, f: usize) -> Voxels {
        let f = f.max(1);
        let d = self.dims;
        let mx = MARGIN_X;
        let dims = GridDims {
            nx: (d.nx.saturating_sub(2 * mx)).div_ceil(f) + 2 * mx,
            ny: (d.ny - 1).div_ceil(f) + 1,
            nz: (d.nz - 1).div_ceil(f) + 1,
        };
        let mut out = Voxels::empty(dims);
        out.placement = Placement { cell: self.placement.cell * f as f64, ..self.placement };
        out.triangles = self.triangles;
        out.fit = GridFit { cell: self.fit.cell * f as f64, ..self.fit };
        // The coarse index of each fine one, per axis (no division per cell).
        let ci: Vec<usize> = (0..d.nx)
            .map(|i| if i < mx { i } else { mx + (i - mx) / f }.min(dims.nx - 2))
            .collect();
        let cj: Vec<usize> = (0..d.ny).map(|j| (j / f).min(dims.ny - 2)).collect();
        let ck: Vec<usize> = (0..d.nz).map(|k| (k / f).min(dims.nz - 2)).collect();
        // Coarse column by coarse column: the fine columns it covers ORed a word at a time,
        // then run by run (`ck` never decreases and steps by at most one, so a run k0..=k1
        // marks the coarse cells ck[k0]..=ck[k1]).
        let spans = |map: &[usize]| {
            let mut out: Vec<(usize, std::ops::Range<usize>)> = Vec::new();
            for (fine, &c) in map.iter().enumerate() {
                match out.last_mut() {
                    Some((last, r)) if *last == c => r.end = fine + 1,
                    _ => out.push((c, fine..fine + 1)),
                }
            }
            out
        };
        let (si, sj) = (spans(&ci), spans(&cj));
        let words = self.column_words();
        let (mut col, mut acc) = (vec![0u64; words], vec![0u64; words]);
        for (ci, is) in &si {
            for (cj, js) in &sj {
                acc.fill(0);
                for i in is.clone() {
                    for j in js.clone() {
                        self.column(i, j, &mut col);
                        acc.iter_mut().zip(&col).for_each(|(a, c)| *a |= c);
                    }
                }
                for_runs(&acc, |k0, k1| out.set_run(*ci, *cj, ck[k0], ck[k1]));
            }
        }
        out
    }

    /// Words of one column's bits, `column` and friends (⌈nz / 64⌉).
    pub fn column_words(&self) -> usize {
        self.dims.nz.div_ceil(64)
    }
    /// The bits of column (i, j) — bit k of the result is cell (i, j, k) — into `out`
    /// ([`Self::column_words`] long): whole words at a time, for walks that treat a column's
    /// cells together.
    #[inline]
    pub fn column(&self, i: usize, j: usize, out: &mut [u64]) {
        let nz = self.dims.nz;
        let b0 = self.bit(i, j, 0);
        for (w, o) in out.iter_mut().enumerate() {
            let b = b0 + 64 * w;
            let (q, r) = (b >> 6, b & 63);
            let lo = self.bits[q] >> r;
            let hi = if r > 0 { self.bits.get(q + 1).map_or(0, |x| x << (64 - r)) } else { 0 };
            *o = lo | hi;
        }
        let tail = nz % 64;
        if tail > 0 {
            if let Some(last) = out.last_mut() {
                *last &= (1u64 << tail) - 1;
            }
        }
    }
    /// Number of marked cells.
    pub fn count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }
    /// Calls `f(i, j, k)` for every marked cell, in index order. The column (i, j) is
    /// followed as the bits go, without a division per cell.
    pub fn for_each(&self, mut f: impl FnMut(usize, usize, usize)) {
        let (ny, nz) = (self.dims.ny, self.dims.nz);
        // The column holding the current bit, and where it starts.
        let (mut i, mut j, mut start) = (0usize, 0usize, 0usize);
        for (w, &word) in self.bits.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let b = w * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if b >= start + nz {
                    // Skip whole columns at once: (b − start) / nz of them.
                    let skip = (b - start) / nz;
                    start += skip * nz;
                    j += skip;
                    if j >= ny {
                        i += j / ny;
                        j %= ny;
                    }
                }
                f(i, j, b - start);
            }
        }
    }
}

/// Calls `f(k0, k1)` for each maximal run k0..=k1 of set bits in `bits` (bit k of word k / 64),
/// in order.
pub fn for_runs(bits: &[u64], mut f: impl FnMut(usize, usize)) {
    let n = bits.len() * 64;
    let mut k = 0;
    while k < n {
        // The next set bit at or after k.
        let (w, r) = (k / 64, k % 64);
        let word = bits[w] >> r;
        if word == 0 {
            k = (w + 1) * 64;
            continue;
        }
        let k0 = k + word.trailing_zeros() as usize;
        // The next clear bit after k0.
        let mut e = k0;
        loop {
            let (w, r) = (e / 64, e % 64);
            let ones = (!(bits[w] >> r)).trailing_zeros() as usize;
            let ones = ones.min(64 - r);
            e += ones;
            if ones < 64 - r || e >= n {
                break;
            }
        }
        f(k0, e - 1);
        k = e;
    }
}

/// For each set bit k of `bits` (bit k of word k / 64), in order, `f(k)`.
#[inline]
pub fn for_bits(bits: &[u64], mut f: impl FnMut(usize)) {
    for (w, &word) in bits.iter().enumerate() {
        let mut x = word;
        while x != 0 {
            f(w * 64 + x.trailing_zeros() as usize);
            x &= x - 1;
        }
    }
}

/// Under this share of its area facing an axis a model is not fitted (DESIGN §3.2.1).
pub const MIN_PLANAR: f64 = 0.25;

/// Is the model (triangles in the card frame, x from `lo` to `hi`) mirror-symmetric across X
/// about its middle c? Its surface's moments of x − c, (x − c)·y and (x − c)·z (integrated
/// exactly over each triangle, so a quad split along either diagonal gives the same) vanish,
/// to 10⁻⁶ of their scale: a symmetric model's do up to float noise, a facade with a chimney
/// at one end's by far more.
fn mirror_symmetric(tris: &[[[f64; 3]; 3]], lo: f64, hi: f64) -> bool {
    let c = (lo + hi) / 2.0;
    let (mut m, mut scale) = ([0.0f64; 3], [0.0f64; 3]);
    for t in tris {
        let u = sub(t[1], t[0]);
        let v = sub(t[2], t[0]);
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        let a = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() / 2.0;
        let x = t.map(|p| p[0] - c);
        let sx: f64 = x.iter().sum();
        // ∫ g dA = A·mean(g) for linear g; ∫ g·h dA = A/12·(Σ gᵢhᵢ + Σgᵢ·Σhᵢ) for linear g, h.
        let quad = |k: usize| {
            let h = t.map(|p| p[k]);
            a / 12.0 * ((0..3).map(|i| x[i] * h[i]).sum::<f64>() + sx * h.iter().sum::<f64>())
        };
        let got = [a * sx / 3.0, quad(1), quad(2)];
        let size = a * x.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for k in 0..3 {
            m[k] += got[k];
            scale[k] +=
                if k == 0 { size } else { size * t.iter().map(|p| p[k].abs()).fold(0.0, f64::max) };
        }
    }
    (0..3).all(|k| m[k].abs() <= 1e-6 * scale[k].max(f64::MIN_POSITIVE))
}

/// The columns' phase that centres a model `w` cells wide in whole columns: its sides lie the
/// same fraction of a cell inside them, never on a column line, and its middle on a column
/// line or a column's middle.
fn centred_phase(w: f64) -> f64 {
    ((w.floor() + 1.0 - w) / 2.0).clamp(0.0, 0.5)
}

/// Places the model on the card and voxelizes it: with `fit_grid`, the grid laid on the
/// model's planes, each surface on the grid plane nearest to it (DESIGN §3.2.1); otherwise
/// the closed voxelization on the grid of size / N (§3.2).
pub fn voxelize(mesh: &Mesh, opts: &Options) -> Result<Voxels> {
    voxelize_as(mesh, opts, if opts.fit_grid { Lay::Fitted } else { Lay::Centred })
}

/// Places the model and marks every cell its surface touches, on the grid of size / N as it
/// falls: the closed, outward voxelization, for judging the model's shape (its up axis) rather
/// than making a card.
pub fn voxelize_closed(mesh: &Mesh, opts: &Options) -> Result<Voxels> {
    voxelize_as(mesh, opts, Lay::Closed)
}

/// How [`voxelize_as`] lays the grid and marks it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Lay {
    /// [`fit_grid`], surfaces rounded to the nearest grid plane, columns by their middles.
    Fitted,
    /// The grid of size / N centred across the model (its columns' coordinate snapped),
    /// every cell a surface touches: the plain grid of a card.
    Centred,
    /// The grid of size / N as it falls, every cell a surface touches.
    Closed,
}

fn voxelize_as(mesh: &Mesh, opts: &Options, lay: Lay) -> Result<Voxels> {
    let rot = opts.rotate_deg.to_radians();
    // Bounds of the non-degenerate triangles in the card frame.
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut tris: Vec<[[f64; 3]; 3]> = Vec::with_capacity(mesh.triangles.len());
    for t in &mesh.triangles {
        let p = t.map(|v| to_card(v, opts.up_axis, rot));
        if p.iter().flatten().any(|c| !c.is_finite()) {
            return Err(Error::input(
                "the model has a vertex position that is not a finite number",
            ));
        }
        tris.push(p);
        for v in &p {
            for a in 0..3 {
                lo[a] = lo[a].min(v[a]);
                hi[a] = hi[a].max(v[a]);
            }
        }
    }
    if tris.is_empty() {
        return Err(Error::input("the model has no triangles: export it with its meshes"));
    }
    let extent = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
    if !(extent.is_finite() && extent > 0.0) {
        return Err(Error::input(if extent.is_finite() {
            "the model is a single point: every vertex is at the same place".to_string()
        } else {
            "the model's coordinates are too large to place (its extent overflows)".to_string()
        }));
    }
    // Degenerate triangles (no area at the model's scale) are dropped.
    let eps = extent * extent * 1e-14;
    tris.retain(|t| {
        let u = sub(t[1], t[0]);
        let v = sub(t[2], t[0]);
        let c = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        c[0] * c[0] + c[1] * c[1] + c[2] * c[2] > eps * eps
    });
    if tris.is_empty() {
        return Err(Error::input(
            "every triangle of the model is degenerate (zero area): there is no surface to fold",
        ));
    }
    // Ground and backdrop planes, then what remains above and in front of them.
    let ground = lo[2] + opts.ground * (hi[2] - lo[2]);
    let backdrop = lo[1] + opts.backdrop * (hi[1] - lo[1]);
    let ext = [hi[0] - lo[0], hi[1] - backdrop, hi[2] - ground];
    let size = ext[0].max(ext[1]).max(ext[2]);
    let n = opts.resolution as f64;
    let cell = size / n;
    if !(cell.is_finite() && cell > 0.0) {
        return Err(Error::input("the model has no extent to place on the card"));
    }
    // The grid laid on the model's main planes (DESIGN §3.2.1): the cell within a few per
    // cent of size / N, the columns shifted by a fraction `phase` of a cell.
    // A model with few planes (an organic one) has nothing to lay the grid on: it keeps the
    // grid of size / N and the closed voxelization, whose outward cells keep thin parts.
    // The plain grid of a mirror-symmetric model is centred across it: the same slack of a
    // column at both sides, so that it is marked symmetrically (DESIGN §3.5.3). Any other
    // model keeps the grid as it falls (one phase is as good as another, and its cards stay
    // as they were).
    let symmetric = lay != Lay::Closed && mirror_symmetric(&tris, lo[0], hi[0]);
    let plain = if symmetric { Lay::Centred } else { Lay::Closed };
    let plain_fit = |fit: GridFit| GridFit {
        cell,
        phase: if symmetric { centred_phase(ext[0] / cell) } else { 0.0 },
        misfit_before: 0.0,
        misfit: 0.0,
        ..fit
    };
    let none = GridFit { cell, phase: 0.0, misfit_before: 0.0, misfit: 0.0, planar: 0.0 };
    let (lay, fit) = match lay {
        Lay::Fitted => {
            let fit = fit_grid(&tris, [lo[0], backdrop, ground], cell);
            if fit.planar < MIN_PLANAR {
                (plain, plain_fit(fit))
            } else {
                (Lay::Fitted, fit)
            }
        }
        Lay::Centred => (plain, plain_fit(none)),
        Lay::Closed => (Lay::Closed, none),
    };
    let GridFit { cell, phase, .. } = fit;
    let cells = |e: f64| (e / cell).floor() as usize + 1;
    let mut dims = GridDims {
        nx: ((ext[0] / cell + phase).floor() as usize + 1) + 2 * MARGIN_X,
        ny: cells(ext[1]) + MARGIN_FRONT_TOP,
        nz: cells(ext[2]) + MARGIN_FRONT_TOP,
    };
    // A band of empty cells for the message at the ground's front or the backdrop's top.
    let (front, top) = crate::message::room_cells(opts, dims);
    (dims.ny, dims.nz) = (dims.ny + front, dims.nz + top);
    let total = dims.nx as u64 * dims.ny as u64 * dims.nz as u64;
    if total > opts.limits.max_grid_cells {
        return Err(Error::limit(format!(
            "the voxel grid would have {total} cells ({} × {} × {}), above the limit of {}: lower the resolution, or raise limits.maxGridCells",
            dims.nx, dims.ny, dims.nz, opts.limits.max_grid_cells
        )));
    }
    // Voxelizing costs each triangle the grid columns its bounding box spans: bound the sum
    // before the work, or a small file repeating huge triangles would run for hours.
    let o = [lo[0] - (MARGIN_X as f64 + phase) * cell, backdrop, ground];
    let mut work: u64 = 0;
    for t in &tris {
        let (mut x0, mut x1, mut y0, mut y1) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for p in t {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
        }
        let span = |a: f64, b: f64, o: f64| floor((b - o) / cell) - floor((a - o) / cell) + 2.0;
        work += (span(x0, x1, o[0]).max(1.0) * span(y0, y1, o[1]).max(1.0)) as u64;
    }
    if work > opts.limits.max_voxel_work {
        return Err(Error::limit(format!(
            "the model's triangles span {work} grid columns in all, above the limit of {} (a file that repeats very large triangles does this): lower the resolution, or raise limits.maxVoxelWork",
            opts.limits.max_voxel_work
        )));
    }
    let placement = Placement { origin: o, cell, rotate: rot, up: opts.up_axis };
    let mut vox = Voxels::empty(dims);
    vox.placement = placement;
    vox.fit = fit;
    // Y and Z half a cell back: a surface marks the cells whose front or top face is the
    // grid plane nearest to it (DESIGN §3.2).
    // Snapped to 2⁻¹⁶ of a cell: a vertex that the fit put on a grid plane, or half a cell
    // off one, lies exactly there, whatever the last bits of the file's floats.
    // The centred grid (a mirror-symmetric model's) snaps its columns' coordinate alone, so
    // that a vertex and its mirror image (a float apart) touch the same columns, whichever
    // side of a column line the file's last bits put them; the grid as it falls takes the
    // floats as they are.
    let snap = |v: f64| crate::num::round(v * SNAP) / SNAP;
    vox.triangles = match lay {
        Lay::Fitted => {
            let grid = tris.iter().map(|t| {
                t.map(|p| {
                    [
                        snap((p[0] - o[0]) / cell),
                        snap((p[1] - o[1]) / cell) - ROUND,
                        snap((p[2] - o[2]) / cell) - ROUND,
                    ]
                })
            });
            mark_all(&mut vox, grid)
        }
        Lay::Centred | Lay::Closed => tris
            .iter()
            .filter(|t| {
                let x = |v: f64| if lay == Lay::Centred { snap(v) } else { v };
                let g = t
                    .map(|p| [x((p[0] - o[0]) / cell), (p[1] - o[1]) / cell, (p[2] - o[2]) / cell]);
                mark_triangle(&mut vox, dims, &g, Columns::Closed)
            })
            .count(),
    };
    Ok(vox)
}

#[inline]
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Where clipping writes a polygon: a small one on the stack ([`Poly`]), or a `Vec`.
trait Polygon: Default {
    fn clear(&mut self);
    fn push(&mut self, v: [f64; 3]);
    fn points(&self) -> &[[f64; 3]];
    /// Some vertices did not fit: the polygon is a subset of the true one's vertices.
    fn overflowed(&self) -> bool;
}

/// A polygon of at most [`Poly::CAP`] vertices on the stack: a triangle clipped to a column
/// has at most seven. Pushing more sets `over` (floating point can make a clipped polygon
/// a little non-convex); the caller then clips again into `Vec`s.
#[derive(Clone, Copy)]
struct Poly {
    p: [[f64; 3]; Poly::CAP],
    n: usize,
    over: bool,
}

impl Poly {
    const CAP: usize = 8;
}

impl Default for Poly {
    fn default() -> Self {
        Poly { p: [[0.0; 3]; Poly::CAP], n: 0, over: false }
    }
}

impl Polygon for Poly {
    #[inline]
    fn clear(&mut self) {
        self.n = 0;
    }
    #[inline]
    fn push(&mut self, v: [f64; 3]) {
        if self.n < Poly::CAP {
            self.p[self.n] = v;
            self.n += 1;
        } else {
            self.over = true;
        }
    }
    #[inline]
    fn points(&self) -> &[[f64; 3]] {
        &self.p[..self.n]
    }
    fn overflowed(&self) -> bool {
        self.over
    }
}

impl Polygon for Vec<[f64; 3]> {
    fn clear(&mut self) {
        Vec::clear(self);
    }
    fn push(&mut self, v: [f64; 3]) {
        Vec::push(self, v);
    }
    fn points(&self) -> &[[f64; 3]] {
        self
    }
    fn overflowed(&self) -> bool {
        false
    }
}

/// Clips a convex polygon to lo ≤ p[axis] ≤ hi (closed), Sutherland–Hodgman; `tmp` is
/// scratch.
#[inline]
fn clip<P: Polygon>(poly: &[[f64; 3]], axis: usize, lo: f64, hi: f64, tmp: &mut P, out: &mut P) {
    clip_half(poly, axis, lo, 1.0, tmp);
    clip_half(tmp.points(), axis, hi, -1.0, out);
}

/// Keeps the part of `poly` with sign·(p[axis] − at) ≥ 0.
#[inline]
fn clip_half<P: Polygon>(poly: &[[f64; 3]], axis: usize, at: f64, sign: f64, out: &mut P) {
    out.clear();
    let n = poly.len();
    if n == 0 {
        return;
    }
    for idx in 0..n {
        let a = poly[idx];
        let b = poly[if idx + 1 == n { 0 } else { idx + 1 }];
        let da = sign * (a[axis] - at);
        let db = sign * (b[axis] - at);
        if da >= 0.0 {
            out.push(a);
        }
        if (da > 0.0 && db < 0.0) || (da < 0.0 && db > 0.0) {
            let t = da / (da - db);
            let mut p =
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])];
            p[axis] = at;
            out.push(p);
        }
    }
}

/// Range of columns [lo, hi] whose extent [c, c+1], less [`X_SLACK`] at each side, meets
/// [a, b], clamped to [0, n): what only touches a column's side line (a side wall on a grid
/// line, the end of a front wall) does not mark it.
#[inline]
fn column_range(a: f64, b: f64, n: usize) -> Option<(usize, usize)> {
    let lo = ceil(a - 1.0 + X_SLACK).max(0.0);
    let hi = floor(b - X_SLACK).min(n as f64 - 1.0);
    if hi < lo {
        None
    } else {
        Some((lo as usize, hi as usize))
    }
}

/// Range of cells [lo, hi] whose closed extent [c, c+1] meets [a, b], clamped to [0, n).
#[inline]
fn cell_range(a: f64, b: f64, n: usize) -> Option<(usize, usize)> {
    let lo = (ceil(a) - 1.0).max(0.0);
    let hi = floor(b).min(n as f64 - 1.0);
    if hi < lo {
        None
    } else {
        Some((lo as usize, hi as usize))
    }
}

fn bounds(poly: &[[f64; 3]], axis: usize) -> (f64, f64) {
    poly.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p[axis]), h.max(p[axis])))
}

/// Where marking writes: the grid itself, or a list of runs to look at first.
trait Sink {
    fn run(&mut self, i: usize, j: usize, k0: usize, k1: usize);
}

impl Sink for Voxels {
    #[inline]
    fn run(&mut self, i: usize, j: usize, k0: usize, k1: usize) {
        if k0 == k1 {
            self.set(i, j, k0);
        } else {
            self.set_run(i, j, k0, k1);
        }
    }
}

/// Runs (i, j, k0, k1) of cells, in the order marked.
impl Sink for Vec<[usize; 4]> {
    #[inline]
    fn run(&mut self, i: usize, j: usize, k0: usize, k1: usize) {
        self.push([i, j, k0, k1]);
    }
}

/// Which columns a triangle meets (DESIGN §3.2): each column is the model's section through
/// its middle, x = i + ½ (`Middles`), so a wall ending between two middles ends on the column
/// line nearest to it; or, for what lies between two middles, every column whose extent less
/// [`X_SLACK`] it meets (`Slabs`); or every column whose closed extent it touches
/// (`Closed`, [`voxelize_closed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Columns {
    Middles,
    Slabs,
    Closed,
}

/// The columns whose middle x = i + ½ lies in [a, b], clamped to [0, n).
#[inline]
fn middle_range(a: f64, b: f64, n: usize) -> Option<(usize, usize)> {
    let lo = ceil(a - 0.5).max(0.0);
    let hi = floor(b - 0.5).min(n as f64 - 1.0);
    if hi < lo {
        None
    } else {
        Some((lo as usize, hi as usize))
    }
}

/// Marks every cell of the columns `cols` the triangle meets; exact for closed cells: the
/// triangle's part inside a column (or on its middle plane) is convex and connected, so it
/// meets exactly the cells its z-range spans. Inlined, so each caller's `cols` is a constant.
#[inline(always)]
fn mark_triangle<S: Sink>(vox: &mut S, d: GridDims, t: &[[f64; 3]; 3], cols: Columns) -> bool {
    match mark_triangle_in::<Poly, S, true>(vox, d, t, cols) {
        // A polygon overflowed: what was marked is a subset of the true cells (bounds of a
        // subset of the vertices), and clipping into `Vec`s marks the rest.
        None => mark_triangle_in::<Vec<[f64; 3]>, S, true>(vox, d, t, cols).unwrap_or(false),
        Some(any) => any,
    }
}

/// Marks the triangles of the model (grid coordinates, Y and Z already shifted by [`ROUND`])
/// and returns how many it used: marked a cell, or lie where the cells beside them stand for
/// them (below). A triangle spanning a column's middle is marked
/// there. One lying between two middles (a small triangle of a fine mesh, a thin post) marks
/// the cells of its column that no section marked beside it, in that column or the next
/// ones: the end of a finely meshed wall stays where the sections put it, a post thinner
/// than a cell is kept. Such a triangle facing sideways (within 60° of ±X) is a side wall,
/// whose sections the walls it joins already give, and marks nothing.
fn mark_all(vox: &mut Voxels, tris: impl Iterator<Item = [[f64; 3]; 3]>) -> usize {
    let d = vox.dims;
    let mut used = 0;
    let mut between: Vec<[[f64; 3]; 3]> = Vec::new();
    for g in tris {
        let (x0, x1) = bounds(&g, 0);
        if middle_range(x0, x1, d.nx).is_some() {
            if mark_triangle(vox, d, &g, Columns::Middles) {
                used += 1;
            }
        } else {
            between.push(g);
        }
    }
    let (mut runs, mut keep): (Vec<[usize; 4]>, Vec<[usize; 3]>) = (Vec::new(), Vec::new());
    for g in &between {
        let (u, v) = (sub(g[1], g[0]), sub(g[2], g[0]));
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        if n[0].abs() >= 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() {
            used += 1;
            continue;
        }
        runs.clear();
        if !mark_triangle(&mut runs, d, g, Columns::Slabs) {
            continue;
        }
        used += 1;
        for &[i, j, k0, k1] in &runs {
            for k in k0..=k1 {
                let beside =
                    (i.saturating_sub(1)..=(i + 1).min(d.nx - 1)).any(|c| vox.get(c, j, k));
                if !beside {
                    keep.push([i, j, k]);
                }
            }
        }
    }
    for [i, j, k] in keep {
        vox.set(i, j, k);
    }
    used
}

/// [`mark_triangle`] with polygons of type P; None if one of them overflowed. `FLAT`: mark a
/// slab lying inside one layer of cells without clipping it column by column.
#[inline(always)]
fn mark_triangle_in<P: Polygon, S: Sink, const FLAT: bool>(
    vox: &mut S,
    d: GridDims,
    t: &[[f64; 3]; 3],
    cols: Columns,
) -> Option<bool> {
    let (x0, x1) = bounds(t, 0);
    let range = match cols {
        Columns::Middles => middle_range(x0, x1, d.nx),
        Columns::Slabs => column_range(x0, x1, d.nx),
        Columns::Closed => cell_range(x0, x1, d.nx),
    };
    let Some((i0, i1)) = range else { return Some(false) };
    let mut any = false;
    let (mut slab, mut col, mut tmp) = (P::default(), P::default(), P::default());
    for i in i0..=i1 {
        let (a, b) = match cols {
            Columns::Middles => (i as f64 + 0.5, i as f64 + 0.5),
            Columns::Slabs | Columns::Closed => (i as f64, i as f64 + 1.0),
        };
        if x0 >= a && x1 <= b {
            // Inside the slab's closed x-range (a side wall): the triangle is its own clip.
            slab.clear();
            t.iter().for_each(|&p| slab.push(p));
        } else {
            clip(t, 0, a, b, &mut tmp, &mut slab);
        }
        if tmp.overflowed() || slab.overflowed() {
            return None;
        }
        if slab.points().is_empty() {
            continue;
        }
        let (y0, y1) = bounds(slab.points(), 1);
        // A surface lying in the backdrop plane (or behind it) is the backdrop itself.
        if y1 <= 0.0 {
            continue;
        }
        let Some((j0, j1)) = cell_range(y0, y1, d.ny) else { continue };
        // The slab's z-range well inside one cell (a horizontal surface): every column of
        // the slab's y-range meets the slab, and the part in it lies inside that cell, so
        // clipping each column would mark exactly this. The slack keeps a rounding error of
        // a clipped vertex from mattering.
        let (z0, z1) = bounds(slab.points(), 2);
        let k = floor(z0);
        if FLAT && z0 >= k + 1e-6 && z1 <= k + 1.0 - 1e-6 && k >= 0.0 && (k as usize) < d.nz {
            for j in j0..=j1 {
                vox.run(i, j, k as usize, k as usize);
            }
            any = true;
            continue;
        }
        // A slab of one height exactly (a horizontal surface on a cell boundary: clipping
        // keeps z exactly): each column of its y-range meets it, in the cells that height
        // touches, as clipping column by column would find.
        if FLAT && z0 == z1 {
            if z1 > 0.0 {
                if let Some((k0, k1)) = cell_range(z0, z1, d.nz) {
                    for j in j0..=j1 {
                        vox.run(i, j, k0, k1);
                    }
                    any = true;
                }
            }
            continue;
        }
        for j in j0..=j1 {
            // A slab inside the column's closed y-range (a wall facing the viewer) is its own
            // clip: every vertex is kept and none is added.
            let (z0, z1) = if y0 >= j as f64 && y1 <= j as f64 + 1.0 {
                (z0, z1)
            } else {
                clip(slab.points(), 1, j as f64, j as f64 + 1.0, &mut tmp, &mut col);
                if col.points().is_empty() {
                    continue;
                }
                bounds(col.points(), 2)
            };
            // Likewise a surface in the ground plane is the ground, not a slab on it.
            if z1 <= 0.0 {
                continue;
            }
            if let Some((k0, k1)) = cell_range(z0, z1, d.nz) {
                vox.run(i, j, k0, k1);
                any = true;
            }
        }
        if tmp.overflowed() || slab.overflowed() || col.overflowed() {
            return None;
        }
    }
    Some(any)
}

#[cfg(test)]
pub(crate) mod tests;
