//! Geometric refinement (paper §5.3, DESIGN §3.5): Laplacian smoothing of the cut lines on the
//! layout, one vertex at a time, each vertex kept in its safe zone — a square of half-width
//! [`SAFE`] around its lattice point, or a segment along X for a vertex on a fold line. The
//! 3D patch boundaries follow by lifting each moved vertex onto its faces' planes
//! (`card::lift`), which moves a point of a horizontal patch by (Δx, Δs, 0) and of a vertical
//! one by (Δx, 0, −Δs), as the paper describes.

use crate::card::{column_edge, row_edge, Depths, EdgeKind};
use crate::layout::Vertices;

/// Half-width of a safe zone, in cells: under half a cell, so faces stay simple and disjoint.
pub const SAFE: f64 = 0.4;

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
                EdgeKind::Fold(_) => {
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

/// Smooths the cut lines of card `s` with `passes` Gauss–Seidel Laplacian sweeps.
/// Vertices where cuts meet or end stay fixed; the others move towards the middle of their
/// two neighbours along the cut, clamped to their safe zones.
pub fn refine(s: &Depths, passes: u32) -> Vertices {
    let mut v = Vertices::lattice(s.dims);
    if passes == 0 {
        return v;
    }
    let g = cut_graph(s, &v);
    let movable: Vec<usize> = (0..v.pos.len()).filter(|&k| g.deg[k] == 2).collect();
    let home = v.pos.clone();
    for _ in 0..passes {
        for &k in &movable {
            let [a, b, ..] = g.nbr[k];
            let (pa, pb) = (v.pos[a as usize], v.pos[b as usize]);
            let target = [(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0];
            let h = home[k];
            let x = target[0].clamp(h[0] - SAFE, h[0] + SAFE);
            let y = if g.on_fold[k] { h[1] } else { target[1].clamp(h[1] - SAFE, h[1] + SAFE) };
            v.pos[k] = [x, y];
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The realized card of a sphere: its outline gives cut lines with stair steps.
    fn staircase() -> Depths {
        let mesh = crate::sample::sphere([0.0, 0.5, 0.0], 0.5, 24);
        let opts = crate::Options { resolution: 24, ..Default::default() };
        let vox = crate::voxelize::voxelize(&mesh, &opts).unwrap();
        crate::realize::realize(&crate::visible::visible(&vox)).0
    }

    #[test]
    fn vertices_stay_in_their_safe_zones_and_fold_vertices_move_along_x() {
        let s = staircase();
        let v = refine(&s, 50);
        let lattice = Vertices::lattice(s.dims);
        let g = cut_graph(&s, &lattice);
        let mut moved = 0;
        for k in 0..v.pos.len() {
            let (p, h) = (v.pos[k], lattice.pos[k]);
            assert!((p[0] - h[0]).abs() <= SAFE + 1e-12 && (p[1] - h[1]).abs() <= SAFE + 1e-12);
            if g.on_fold[k] {
                assert_eq!(p[1], h[1]);
            }
            if g.deg[k] != 2 {
                assert_eq!(p, h, "junctions and ends stay put");
            }
            moved += (p != h) as usize;
        }
        assert!(moved > 0, "the staircase's corners are smoothed");
    }

    #[test]
    fn zero_passes_is_the_lattice() {
        let s = staircase();
        assert_eq!(refine(&s, 0).pos, Vertices::lattice(s.dims).pos);
    }
}
