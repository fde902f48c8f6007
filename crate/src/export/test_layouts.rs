//! Layouts the export tests share: built by hand (with or without refinement's jitter) and by
//! the real builder.

use super::fold_file::UnionFind;
use crate::card::{self, CreaseKind, Depths, EdgeKind, GridDims};
use crate::layout::{Face, Layout, Patch, SheetFrame, Vertices};
use std::collections::HashMap;

/// A layout of `d` built by hand (what `layout::build` does, without merging segments):
/// unit cut and fold segments, patches by union over flat edges, the card centred on an
/// A4 sheet with a 10 mm margin. `jitter` moves the inner lattice vertices as refinement
/// would (along X only on fold lines).
pub(super) fn layout_of(d: &Depths, jitter: bool) -> Layout {
    let dims = d.dims;
    let (nx, rows, m0, m1) = (dims.nx, dims.rows(), dims.m_min(), dims.m_end());
    let mut v = Vertices::lattice(dims);
    if jitter {
        let is_fold = |k: EdgeKind| matches!(k, EdgeKind::Crease(_));
        for i in 1..nx {
            for m in m0 + 1..m1 {
                let on_fold = is_fold(card::row_edge(d.get(i - 1, m - 1), d.get(i - 1, m)))
                    || is_fold(card::row_edge(d.get(i, m - 1), d.get(i, m)));
                let h = (i as i64 * 7919 + m as i64 * 104_729).rem_euclid(1000) as f64;
                let dx = (h / 1000.0 - 0.5) * 0.4;
                let ds = if on_fold { 0.0 } else { ((h * 7.0) % 1000.0 / 1000.0 - 0.5) * 0.4 };
                let k = v.index(i, m);
                v.pos[k] = [i as f64 + dx, m as f64 + ds];
            }
        }
    }
    let fid = |i: usize, m: i32| i * rows + (m - m0) as usize;
    let mut uf = UnionFind::new(nx * rows);
    for i in 0..nx {
        for m in m0..m1 {
            if m + 1 < m1 && card::row_edge(d.get(i, m), d.get(i, m + 1)) == EdgeKind::Flat {
                uf.union(fid(i, m), fid(i, m + 1));
            }
            if i + 1 < nx && card::column_edge(d.get(i, m), d.get(i + 1, m)) == EdgeKind::Flat {
                uf.union(fid(i, m), fid(i + 1, m));
            }
        }
    }
    let mut patch_of_root = HashMap::new();
    let mut faces = Vec::new();
    let mut patches: Vec<Patch> = Vec::new();
    for i in 0..nx {
        for m in m0..m1 {
            let q = d.get(i, m);
            let root = uf.find(fid(i, m));
            let patch = *patch_of_root.entry(root).or_insert_with(|| {
                let (orientation, plane) = card::plane(m, q);
                patches.push(Patch { orientation, plane, faces: vec![] });
                patches.len() as u32 - 1
            });
            patches[patch as usize].faces.push(faces.len() as u32);
            let corners = [v.get(i, m), v.get(i + 1, m), v.get(i + 1, m + 1), v.get(i, m + 1)];
            let corners3d = corners.map(|p| card::lift(m, q, p[0], p[1]));
            faces.push(Face { col: i as u32, row: m, q, patch, corners, corners3d });
        }
    }
    let (mut cuts, mut mountains, mut valleys) = (vec![], vec![], vec![]);
    let mut add = |kind: EdgeKind, a: [f64; 2], b: [f64; 2]| match kind {
        EdgeKind::Cut => cuts.push(vec![a, b]),
        EdgeKind::Crease(CreaseKind::Mountain) => mountains.push([a, b]),
        EdgeKind::Crease(CreaseKind::Valley) => valleys.push([a, b]),
        EdgeKind::Flat => {}
    };
    for i in 0..nx {
        for m in m0..m1 {
            if m + 1 < m1 {
                add(
                    card::row_edge(d.get(i, m), d.get(i, m + 1)),
                    v.get(i, m + 1),
                    v.get(i + 1, m + 1),
                );
            }
            if i + 1 < nx {
                add(
                    card::column_edge(d.get(i, m), d.get(i + 1, m)),
                    v.get(i + 1, m),
                    v.get(i + 1, m + 1),
                );
            }
        }
    }
    let (w, h, margin) = (210.0, 297.0, 10.0);
    let mpc = ((w - 2.0 * margin) / nx as f64).min((h - 2.0 * margin) / rows as f64);
    let sheet = SheetFrame {
        width_mm: w,
        height_mm: h,
        mm_per_cell: mpc,
        origin_mm: [(w - nx as f64 * mpc) / 2.0, (h - rows as f64 * mpc) / 2.0 - m0 as f64 * mpc],
    };
    let ground = faces[fid(0, m1 - 1)].patch;
    let backdrop = faces[fid(0, m0)].patch;
    Layout {
        dims,
        faces,
        patches,
        ground,
        backdrop,
        cuts,
        mountains,
        valleys,
        sheet,
        message: None,
    }
}

/// Ground and backdrop only.
pub(super) fn flat_depths(nx: usize, ny: usize, nz: usize) -> Depths {
    let dims = GridDims { nx, ny, nz };
    let mut d = Depths::new(dims, 0);
    for i in 0..nx {
        for m in d.rows() {
            d.set(i, m, card::q_min(m));
        }
    }
    d
}

/// A box 2 columns wide, 1 cell deep and 2 high standing against the backdrop.
pub(super) fn box_against() -> Depths {
    let mut d = flat_depths(4, 3, 3);
    for i in 1..3 {
        for (m, q) in [(-2, 4), (-1, 3), (0, 1)] {
            d.set(i, m, q);
        }
    }
    d
}

/// A box 3 columns wide and 1 high at y ∈ [1, 2], its top bridging back to the backdrop.
pub(super) fn box_away() -> Depths {
    let mut d = flat_depths(5, 4, 3);
    for i in 1..4 {
        for (m, q) in [(-1, 2), (0, 2), (1, 1)] {
            d.set(i, m, q);
        }
    }
    d
}

/// Any depths within the candidates of each row (not necessarily realizable).
pub(super) fn random_depths(seed: u64) -> Depths {
    let dims = GridDims { nx: 6, ny: 5, nz: 4 };
    let mut d = Depths::new(dims, 0);
    let mut s =
        seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
    for i in 0..dims.nx {
        for m in d.rows() {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let (lo, hi) = (card::q_min(m), dims.q_max(m));
            d.set(i, m, lo + ((s >> 33) % (hi - lo + 1) as u64) as i32);
        }
    }
    d
}

/// The layout of `d` by the real builder, after 20 smoothing passes.
pub(super) fn built(d: &Depths) -> Layout {
    crate::layout::build(d, &crate::refine::refine(d, 20), [210.0, 297.0], 10.0)
}

pub(super) fn cards() -> Vec<(&'static str, Layout)> {
    vec![
        ("flat", layout_of(&flat_depths(4, 3, 3), false)),
        ("box against backdrop", layout_of(&box_against(), false)),
        ("box away from backdrop", layout_of(&box_away(), true)),
        ("built box away from backdrop", built(&box_away())),
        ("built random", built(&random_depths(3))),
    ]
}

/// A PDF of one page read back by lopdf (its objects, page tree and content stream, decoded):
/// the page's media box in points (its own or its page tree's) and the content stream's
/// operators with their numeric operands, in order.
#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn read_pdf(bytes: &[u8]) -> ([f64; 4], Vec<(String, Vec<f64>)>) {
    let doc = lopdf::Document::load_mem(bytes).expect("lopdf reads the PDF");
    let pages = doc.get_pages();
    assert_eq!(pages.len(), 1, "one page");
    let page = *pages.values().next().unwrap();
    let mut node = doc.get_dictionary(page).unwrap();
    let mb = loop {
        if let Ok(b) = node.get(b"MediaBox") {
            break doc.dereference(b).unwrap().1.as_array().unwrap().clone();
        }
        let parent = node.get(b"Parent").expect("a media box").as_reference().unwrap();
        node = doc.get_dictionary(parent).unwrap();
    };
    let num = |o: &lopdf::Object| o.as_float().ok().map(f64::from);
    let v: Vec<f64> = mb.iter().filter_map(num).collect();
    assert_eq!(v.len(), 4, "a media box of four numbers");
    let content = doc.get_page_content(page);
    let ops = lopdf::content::Content::decode(&content).expect("a content stream").operations;
    let ops = ops.into_iter().map(|op| (op.operator, op.operands.iter().filter_map(num).collect()));
    ([v[0], v[1], v[2], v[3]], ops.collect())
}
