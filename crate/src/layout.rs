//! The planar layout (DESIGN §3.6): one face per base face with its refined corners, patch
//! polygons, cut lines, mountain and valley folds, and the frame that places it on the sheet.

use crate::card::{Depths, GridDims, Orientation};
use serde::Serialize;

/// One base face of the layout and the card face that covers it.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Face {
    /// Column i (x ∈ [i, i+1]).
    pub col: u32,
    /// Row m (s ∈ [m, m+1]); negative rows are on the backdrop.
    pub row: i32,
    /// Depth q of the chosen candidate (DESIGN §2).
    pub q: i32,
    /// Index into [`Layout::patches`].
    pub patch: u32,
    /// Corners on the layout, in cells, after refinement: back-left (i, m), back-right (i+1, m),
    /// front-right (i+1, m+1), front-left (i, m+1), each moved within its safe zone.
    pub corners: [[f64; 2]; 4],
    /// The same corners on the card opened to 90°, in cells (x, y, z).
    pub corners3d: [[f64; 3]; 4],
}

/// A maximal set of coplanar faces joined through shared edges.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Patch {
    pub orientation: Orientation,
    /// z of a horizontal patch, y of a vertical one, in cells.
    pub plane: i32,
    /// Indices into [`Layout::faces`].
    pub faces: Vec<u32>,
    /// Boundary loops on the layout (outer boundary first, then holes), in cells.
    pub outline: Vec<Vec<[f64; 2]>>,
}

/// Where the layout sits on the sheet: a layout point p (cells) lands at
/// `origin_mm + p · mm_per_cell` (x to the right, s downwards: backdrop above the central fold).
#[derive(Debug, Clone, Copy, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SheetFrame {
    pub width_mm: f64,
    pub height_mm: f64,
    pub mm_per_cell: f64,
    pub origin_mm: [f64; 2],
}

impl SheetFrame {
    #[inline]
    pub fn to_mm(&self, p: [f64; 2]) -> [f64; 2] {
        [self.origin_mm[0] + p[0] * self.mm_per_cell, self.origin_mm[1] + p[1] * self.mm_per_cell]
    }
}

/// The finished layout of a card.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Layout {
    pub dims: GridDims,
    /// One face per base face, column-major: index `i * rows + (m − m_min)`.
    pub faces: Vec<Face>,
    pub patches: Vec<Patch>,
    /// Index of the ground and backdrop patches in `patches`.
    pub ground: u32,
    pub backdrop: u32,
    /// Cut lines as polylines (cells).
    pub cuts: Vec<Vec<[f64; 2]>>,
    /// Mountain folds as straight segments (cells), merged along each fold line.
    pub mountains: Vec<[[f64; 2]; 2]>,
    /// Valley folds, the central fold among them.
    pub valleys: Vec<[[f64; 2]; 2]>,
    pub sheet: SheetFrame,
}

impl Layout {
    /// The face covering base face (i, m).
    #[inline]
    pub fn face(&self, i: usize, m: i32) -> &Face {
        &self.faces[i * self.dims.rows() + (m - self.dims.m_min()) as usize]
    }
    /// The layout rectangle, in cells: x ∈ [0, nx], s ∈ [m_min, m_end].
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        (
            [0.0, self.dims.m_min() as f64],
            [self.dims.nx as f64, self.dims.m_end() as f64],
        )
    }
}

/// Positions of the layout's lattice vertices (i, m), i ∈ 0..=nx, m ∈ m_min..=m_end, after
/// refinement; `pos[i * (rows + 1) + (m − m_min)]`.
#[derive(Debug, Clone)]
pub struct Vertices {
    pub dims: GridDims,
    pub pos: Vec<[f64; 2]>,
}

impl Vertices {
    /// Every vertex where the lattice puts it (no refinement).
    pub fn lattice(dims: GridDims) -> Self {
        let mut pos = Vec::with_capacity((dims.nx + 1) * (dims.rows() + 1));
        for i in 0..=dims.nx {
            for m in dims.m_min()..=dims.m_end() {
                pos.push([i as f64, m as f64]);
            }
        }
        Vertices { dims, pos }
    }
    #[inline]
    pub fn index(&self, i: usize, m: i32) -> usize {
        i * (self.dims.rows() + 1) + (m - self.dims.m_min()) as usize
    }
    #[inline]
    pub fn get(&self, i: usize, m: i32) -> [f64; 2] {
        self.pos[self.index(i, m)]
    }
}

/// Builds the layout of card `s` with refined vertex positions `v`, on a sheet of the given
/// size and margin (the card is scaled to fit and centred).
pub fn build(_s: &Depths, _v: &Vertices, _sheet_mm: [f64; 2], _margin_mm: f64) -> Layout {
    unimplemented!("being written")
}
