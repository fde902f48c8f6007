//! The layout lattice (DESIGN §3.5, §3.6): where its vertices (i, m) sit after refinement, and
//! the cut edges at each of them — what smoothing (`refine`), the layout (`layout`) and
//! hand edits (`edit`) all walk.

use crate::card::{column_edge, row_edge, Depths, EdgeKind, GridDims};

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

/// The cut edges at each lattice vertex and whether it lies on a fold line.
pub(crate) struct CutGraph {
    /// For each vertex, up to four neighbouring vertices along cut edges.
    pub nbr: Vec<[u32; 4]>,
    pub deg: Vec<u8>,
    pub on_fold: Vec<bool>,
}

pub(crate) fn cut_graph(s: &Depths, v: &Vertices) -> CutGraph {
    let d = s.dims;
    let n = v.pos.len();
    let mut g = CutGraph { nbr: vec![[u32::MAX; 4]; n], deg: vec![0; n], on_fold: vec![false; n] };
    let link = |g: &mut CutGraph, a: usize, b: usize| {
        for (x, y) in [(a, b), (b, a)] {
            let k = g.deg[x] as usize;
            if k < 4 {
                g.nbr[x][k] = y as u32;
                g.deg[x] += 1;
            }
        }
    };
    for i in 0..d.nx {
        // Edges along X at s = m between rows m − 1 and m.
        for m in d.m_min() + 1..d.m_end() {
            let (a, b) = (v.index(i, m), v.index(i + 1, m));
            match row_edge(s.get(i, m - 1), s.get(i, m)) {
                EdgeKind::Cut => link(&mut g, a, b),
                EdgeKind::Crease(_) => {
                    g.on_fold[a] = true;
                    g.on_fold[b] = true;
                }
                EdgeKind::Flat => {}
            }
        }
        // Edges along s at x = i between columns i − 1 and i.
        if i > 0 {
            for m in d.m_min()..d.m_end() {
                if column_edge(s.get(i - 1, m), s.get(i, m)) == EdgeKind::Cut {
                    link(&mut g, v.index(i, m), v.index(i, m + 1));
                }
            }
        }
    }
    g
}
