//! Check 3: joins from the snapped 3D geometry, and the patches, ground and backdrop rebuilt
//! from them.

use super::faces::Cells;
use super::sheet::{Plane, Sheet, E_BORDER, E_CUT, E_FLAT, E_MISSING, E_MOUNTAIN, E_VALLEY, K_H};
use super::NONE;

fn find(uf: &mut [u32], mut x: u32) -> u32 {
    while uf[x as usize] != x {
        let g = uf[uf[x as usize] as usize];
        uf[x as usize] = g;
        x = g;
    }
    x
}

fn union(uf: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(uf, a), find(uf, b));
    if ra != rb {
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        uf[hi as usize] = lo;
    }
}

/// The class of the row-line edge at s between face a (behind) and face b (in front), from the
/// snapped 3D geometry: joined when they share the whole 3D edge; a joined pair in different
/// planes is a fold, a valley when the faces' mid-point lies towards the viewer from the edge
/// (((a + b) / 2 − e) · (0, 1, 1) > 0, like the central fold), else a mountain.
fn classify_row(pa: Option<Plane>, pb: Option<Plane>, s: i64) -> u8 {
    let (Some(a), Some(b)) = (pa, pb) else { return E_MISSING };
    let e = a.yz(s);
    if e != b.yz(s) {
        return E_CUT;
    }
    if a == b {
        return E_FLAT;
    }
    let ca = a.yz2(2 * s - 1);
    let cb = b.yz2(2 * s + 1);
    let d = (ca.0 + cb.0 - 4 * e.0) + (ca.1 + cb.1 - 4 * e.1);
    if d > 0 {
        E_VALLEY
    } else {
        E_MOUNTAIN
    }
}

/// The class of the column-line edge between faces a (left) and b (right) of row m.
fn classify_column(pa: Option<Plane>, pb: Option<Plane>, m: i64) -> u8 {
    let (Some(a), Some(b)) = (pa, pb) else { return E_MISSING };
    let joined = a.yz(m) == b.yz(m) && a.yz(m + 1) == b.yz(m + 1);
    // Two distinct lines in the YZ plane cannot share two points: joined implies coplanar.
    if joined && a == b {
        E_FLAT
    } else {
        E_CUT
    }
}

pub(super) struct Patch {
    pub(super) plane: Plane,
    /// The first base face (column-major) of the patch, used to name it.
    rep: u32,
    pub(super) faces: u32,
}

pub(super) struct Topology {
    /// Class of each row-line / column-line edge.
    pub(super) h: Vec<u8>,
    pub(super) v: Vec<u8>,
    /// Patch of each cell (NONE if the cell has no usable face).
    pub(super) patch_of: Vec<u32>,
    pub(super) patches: Vec<Patch>,
}

/// An edge at a hole: paper beside a hole is cut free of it; inside a hole nothing is drawn.
fn hole_edge(cells: &Cells, a: usize, b: usize) -> Option<u8> {
    match (cells.hole[a], cells.hole[b]) {
        (false, false) => None,
        (true, true) => Some(E_FLAT),
        _ => Some(E_CUT),
    }
}

pub(super) fn build_topology(sh: &Sheet, cells: &Cells) -> Topology {
    let n = sh.cells();
    let mut uf: Vec<u32> = (0..n as u32).collect();
    let mut h = vec![E_BORDER; sh.hedges()];
    let mut v = vec![E_BORDER; sh.vedges()];
    for i in 0..sh.nx as i64 {
        for r in 0..sh.rows {
            let m = sh.m_min + r as i64;
            let a = sh.cell(i, m);
            let pa = cells.plane(a);
            if r + 1 < sh.rows {
                let b = a + 1;
                let k = hole_edge(cells, a, b)
                    .unwrap_or_else(|| classify_row(pa, cells.plane(b), m + 1));
                h[sh.hedge(i, m + 1)] = k;
                if k == E_FLAT {
                    union(&mut uf, a as u32, b as u32);
                }
            }
            if (i as usize) + 1 < sh.nx {
                let b = a + sh.rows;
                let k = hole_edge(cells, a, b)
                    .unwrap_or_else(|| classify_column(pa, cells.plane(b), m));
                v[sh.vedge(i + 1, m)] = k;
                if k == E_FLAT {
                    union(&mut uf, a as u32, b as u32);
                }
            }
        }
    }
    let mut patch_of = vec![NONE; n];
    let mut patches: Vec<Patch> = Vec::new();
    for cell in 0..n {
        let Some(pl) = cells.plane(cell) else { continue };
        let r = find(&mut uf, cell as u32) as usize;
        // Roots are the smallest cell of their set, so a root is seen before its members.
        if patch_of[r] == NONE {
            patch_of[r] = patches.len() as u32;
            patches.push(Patch { plane: pl, rep: cell as u32, faces: 0 });
        }
        let p = patch_of[r];
        patch_of[cell] = p;
        patches[p as usize].faces += 1;
    }
    Topology { h, v, patch_of, patches }
}

pub(super) fn patch_name(sh: &Sheet, p: &Patch) -> String {
    let (i, m) = sh.cell_coords(p.rep as usize);
    let (o, a) = if p.plane.kind == K_H { ("horizontal", "z") } else { ("vertical", "y") };
    format!("{o} patch {a} = {} (base face col {i}, row {m})", p.plane.c)
}
