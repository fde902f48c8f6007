//! Automatic openings (paper §6, Fig. 13, done without the user; DESIGN §3.8).
//!
//! A card's column is one monotone staircase, so where the model is open under a part that
//! must stay — the gaps between columns under an entablature, the arches of a bridge, a
//! free-standing arcade — the realized surface S fills the opening with a vertical face in
//! front of it. Seen from the front, the view through such a face, were it cut away, meets
//! what stands behind the card (the wall of the backdrop's plane, DESIGN §7.2). A base face of
//! S becomes part of an opening when
//! - it is vertical, at depth Y, and the model seen horizontally through its centre is set
//!   back by at least [`MIN_SETBACK_MM`] (and two cells), and
//! - the model there is nearer the wall than the face (its front-most surface at depth
//!   below Y / 2): then the void shows the model's depth better than the filler does. Under
//!   eaves, where the wall is just behind the filler, nothing is cut.
//!
//! The candidate faces are grouped into connected regions of one plane; a region too small to
//! cut (under the minimum feature width in either direction), one that reaches the card's
//! outer edge, one that would cut its patch in two, or one the user closed, stays. The regions
//! are cut together and the card is compared with the model and verified; if either refuses,
//! the largest [`MAX_TRIED`] are tried alone, each on top of what was kept. The verifier
//! decides what holds, never this module's bookkeeping.

use crate::card::{column_edge, orientation, plane, row_edge, Depths, EdgeKind, Orientation, HOLE};
use crate::layout::SheetFrame;
use crate::voxelize::Voxels;
use serde::Serialize;

/// The least set-back of the model behind a face, on the sheet, for the face to open.
pub const MIN_SETBACK_MM: f64 = 2.0;

/// The narrowest opening cut, on the sheet, in either direction (a slit is fragile, and
/// reads as a cut line rather than as a view through).
pub const MIN_OPENING_MM: f64 = 4.0;

/// Regions tried alone when the card refuses them all together (the largest first).
pub const MAX_TRIED: usize = 5;

/// One opening cut by the generator.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[serde(rename_all = "camelCase")]
pub struct Opening {
    /// Base faces cut away.
    pub faces: usize,
    /// Its bounding box on the sheet, mm: [x0, y0, x1, y1] (the SVG's frame).
    pub bbox_mm: [f64; 4],
    /// A point inside the opening, mm on the sheet: give it in `edits.closedOpenings` to keep
    /// the opening closed.
    pub anchor_mm: [f64; 2],
    /// Area cut away on the sheet, mm².
    pub area_mm2: f64,
}

/// A candidate region: its base faces (column, row).
struct Region {
    faces: Vec<(usize, i32)>,
}

/// For each column i and layer k, the front of the model: one past the front-most marked
/// cell's j, or 0 where the model is absent.
fn fronts(vox: &Voxels) -> Vec<u32> {
    let d = vox.dims;
    let mut f = vec![0u32; d.nx * d.nz];
    // From the front row back, a word of layers at a time: a layer's front is the first row
    // that marks it.
    let words = vox.column_words();
    let (mut col, mut seen) = (vec![0u64; words], vec![0u64; words]);
    for i in 0..d.nx {
        seen.fill(0);
        for j in (0..d.ny).rev() {
            vox.column(i, j, &mut col);
            for w in 0..words {
                col[w] &= !seen[w];
                seen[w] |= col[w];
            }
            crate::voxelize::for_bits(&col, |k| f[i * d.nz + k] = j as u32 + 1);
        }
    }
    f
}

/// The candidate regions of card `s`, largest first.
fn regions(s: &Depths, vox: &Voxels, setback_cells: f64, min_cells: usize) -> Vec<Region> {
    let d = s.dims;
    let front = fronts(vox);
    let rows = d.rows();
    let idx = |i: usize, m: i32| i * rows + (m - d.m_min()) as usize;
    let mut cand = vec![false; d.nx * rows];
    for i in 1..d.nx.saturating_sub(1) {
        for m in d.m_min() + 1..d.m_end() - 1 {
            let q = s.get(i, m);
            if q == HOLE || orientation(q) != Orientation::Vertical {
                continue;
            }
            let y = plane(m, q).1;
            let k = y - m - 1; // the face spans z ∈ [k, k + 1]
            if k < 0 || k as usize >= d.nz {
                continue;
            }
            let behind = front[i * d.nz + k as usize] as f64;
            let y = y as f64;
            if y - behind >= setback_cells && behind < y / 2.0 {
                cand[idx(i, m)] = true;
            }
        }
    }
    let mut seen = vec![false; cand.len()];
    let mut out = Vec::new();
    for i in 0..d.nx {
        for m in s.rows() {
            if !cand[idx(i, m)] || seen[idx(i, m)] {
                continue;
            }
            // Flood fill over faces of the same plane: (i ± 1, m) with the same q, and
            // (i, m ± 1) with q ∓ 2 (one row forward on a vertical plane is one level down).
            let mut faces = Vec::new();
            let mut stack = vec![(i, m)];
            seen[idx(i, m)] = true;
            let mut edge = false;
            while let Some((a, b)) = stack.pop() {
                faces.push((a, b));
                let q = s.get(a, b);
                let mut next = Vec::with_capacity(4);
                if a > 0 {
                    next.push((a - 1, b, q));
                }
                if a + 1 < d.nx {
                    next.push((a + 1, b, q));
                }
                if b > d.m_min() {
                    next.push((a, b - 1, q + 2));
                }
                if b + 1 < d.m_end() {
                    next.push((a, b + 1, q - 2));
                }
                for (na, nb, nq) in next {
                    let k = idx(na, nb);
                    if s.get(na, nb) != nq || seen[k] {
                        continue;
                    }
                    if cand[k] {
                        seen[k] = true;
                        stack.push((na, nb));
                    }
                }
                edge |= a == 0 || a + 1 == d.nx || b == d.m_min() || b + 1 == d.m_end();
            }
            let (c0, c1) =
                faces.iter().fold((usize::MAX, 0), |(lo, hi), f| (lo.min(f.0), hi.max(f.0)));
            let (r0, r1) =
                faces.iter().fold((i32::MAX, i32::MIN), |(lo, hi), f| (lo.min(f.1), hi.max(f.1)));
            // Large enough to cut and to see: each side at least the minimum feature, and
            // four times its square in area.
            let wide = c1 + 1 - c0 >= min_cells
                && (r1 + 1 - r0) as usize >= min_cells
                && faces.len() >= 4 * min_cells * min_cells;
            if wide && !edge {
                out.push(Region { faces });
            }
        }
    }
    out.sort_by_key(|r| std::cmp::Reverse(r.faces.len()));
    out
}

/// The faces joined to (i, m) through flat edges (same patch), in card `s`.
fn flat_neighbours(s: &Depths, i: usize, m: i32) -> impl Iterator<Item = (usize, i32)> + '_ {
    let d = s.dims;
    let q = s.get(i, m);
    let mut out = [None; 4];
    if i > 0 && column_edge(s.get(i - 1, m), q) == EdgeKind::Flat {
        out[0] = Some((i - 1, m));
    }
    if i + 1 < d.nx && column_edge(q, s.get(i + 1, m)) == EdgeKind::Flat {
        out[1] = Some((i + 1, m));
    }
    if m > d.m_min() && row_edge(s.get(i, m - 1), q) == EdgeKind::Flat {
        out[2] = Some((i, m - 1));
    }
    if m + 1 < d.m_end() && row_edge(q, s.get(i, m + 1)) == EdgeKind::Flat {
        out[3] = Some((i, m + 1));
    }
    out.into_iter().flatten()
}

/// Would cutting `r` split the patch it lies in? A piece cut off from the rest of its patch
/// hangs on fewer folds and usually moves (the verifier would refuse the card): such a
/// region is not tried. Every face of the patch outside `r` is joined to one of `r`'s
/// neighbours outside it (its way into `r` passes one), so the rest is one piece exactly when
/// those neighbours are joined without `r`: a breadth-first search from one of them stops as
/// soon as it has met them all (around a window, after a ring about it), else it runs out.
/// `mark` is scratch space, one byte per base face, all 0 on entry and left so on return.
fn splits_patch(s: &Depths, r: &Region, mark: &mut [u8]) -> bool {
    const REGION: u8 = 1;
    const BORDER: u8 = 2;
    const REACHED: u8 = 4;
    let d = s.dims;
    let rows = d.rows();
    let idx = |i: usize, m: i32| i * rows + (m - d.m_min()) as usize;
    for &(i, m) in &r.faces {
        mark[idx(i, m)] = REGION;
    }
    // The region's neighbours in its patch.
    let mut border = Vec::new();
    for &(i, m) in &r.faces {
        for (a, b) in flat_neighbours(s, i, m) {
            let e = &mut mark[idx(a, b)];
            if *e == 0 {
                *e = BORDER;
                border.push((a, b));
            }
        }
    }
    let mut touched = border.clone();
    let mut split = false;
    if border.len() > 1 {
        let mut left = border.len() - 1;
        mark[idx(border[0].0, border[0].1)] |= REACHED;
        let mut queue = std::collections::VecDeque::from([border[0]]);
        while left > 0 {
            let Some((i, m)) = queue.pop_front() else {
                split = true;
                break;
            };
            for (a, b) in flat_neighbours(s, i, m) {
                let e = &mut mark[idx(a, b)];
                if *e & (REGION | REACHED) != 0 {
                    continue;
                }
                if *e == BORDER {
                    left -= 1;
                } else {
                    touched.push((a, b));
                }
                *e |= REACHED;
                queue.push_back((a, b));
            }
        }
    }
    for &(i, m) in r.faces.iter().chain(&touched) {
        mark[idx(i, m)] = 0;
    }
    split
}

fn describe(r: &Region, frame: &SheetFrame) -> Opening {
    let mut bb = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    for &(i, m) in &r.faces {
        for c in [[i as f64, m as f64], [i as f64 + 1.0, m as f64 + 1.0]] {
            let p = frame.to_mm(c);
            bb = [bb[0].min(p[0]), bb[1].min(p[1]), bb[2].max(p[0]), bb[3].max(p[1])];
        }
    }
    // The anchor: the face nearest the region's centre of mass.
    let n = r.faces.len() as f64;
    let cx = r.faces.iter().map(|f| f.0 as f64 + 0.5).sum::<f64>() / n;
    let cy = r.faces.iter().map(|f| f.1 as f64 + 0.5).sum::<f64>() / n;
    let a = r
        .faces
        .iter()
        .min_by(|a, b| {
            let da = (a.0 as f64 + 0.5 - cx).powi(2) + (a.1 as f64 + 0.5 - cy).powi(2);
            let db = (b.0 as f64 + 0.5 - cx).powi(2) + (b.1 as f64 + 0.5 - cy).powi(2);
            da.total_cmp(&db)
        })
        .expect("a region has faces");
    let k = frame.mm_per_cell;
    Opening {
        faces: r.faces.len(),
        bbox_mm: bb,
        anchor_mm: frame.to_mm([a.0 as f64 + 0.5, a.1 as f64 + 0.5]),
        area_mm2: n * k * k,
    }
}

/// Does base face (i, m) lie under the point `p` (mm)?
fn covers(frame: &SheetFrame, i: usize, m: i32, p: [f64; 2]) -> bool {
    let c = frame.to_cells(p);
    c[0] >= i as f64 && c[0] < i as f64 + 1.0 && c[1] >= m as f64 && c[1] < m as f64 + 1.0
}

/// Cuts the openings of card `s` (in place) that make it look no less like the model —
/// `looks_ok(before, after)`, a quick comparison of the two cards' views, asked first — and
/// that `ok`, the verifier on the card with them, accepts; returns what was cut. `closed` are
/// points (mm) of openings the user kept closed; `min_feature_mm` is the narrowest opening cut.
pub fn open(
    s: &mut Depths,
    vox: &Voxels,
    frame: &SheetFrame,
    min_feature_mm: f64,
    closed: &[[f64; 2]],
    mut looks_ok: impl FnMut(&Depths, &Depths) -> bool,
    mut ok: impl FnMut(&Depths) -> bool,
) -> Vec<Opening> {
    let k = frame.mm_per_cell;
    let setback = (MIN_SETBACK_MM / k).max(2.0);
    let min_cells = ((min_feature_mm.max(MIN_OPENING_MM)) / k).ceil().max(2.0) as usize;
    let mut regs = regions(s, vox, setback, min_cells);
    regs.retain(|r| !r.faces.iter().any(|&(i, m)| closed.iter().any(|p| covers(frame, i, m, *p))));
    let mut mark = vec![0u8; s.dims.nx * s.dims.rows()];
    regs.retain(|r| !splits_patch(s, r, &mut mark));
    if regs.is_empty() {
        return Vec::new();
    }
    // All together first (one verification when the card takes them all); else the largest
    // ones alone, each on top of what was kept. The view is compared before the verifier
    // runs: it costs a fraction of a verification, and most refusals are its.
    let cut = |s: &Depths, set: &[Region]| {
        let mut t = s.clone();
        for &(i, m) in set.iter().flat_map(|r| &r.faces) {
            t.set(i, m, HOLE);
        }
        t
    };
    let all = cut(s, &regs);
    if looks_ok(s, &all) && ok(&all) {
        *s = all;
        return regs.iter().map(|r| describe(r, frame)).collect();
    }
    let mut kept = Vec::new();
    for r in regs.iter().take(MAX_TRIED) {
        let t = cut(s, std::slice::from_ref(r));
        if looks_ok(s, &t) && ok(&t) {
            *s = t;
            kept.push(describe(r, frame));
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::card::patch_ids;

    /// The view is asked before the verifier, and each decides: a try the view refuses is
    /// never verified; all regions together are one verification when both accept; when
    /// the verifier refuses them together, the largest are tried alone.
    #[test]
    fn a_try_is_verified_only_when_the_view_takes_it() {
        let o = crate::Options { openings: false, ..Default::default() };
        let mesh = crate::sample::hard_building("bridge").unwrap();
        let card = crate::pipeline::generate_mesh(&mesh, &o, &mut |_, _| {}).unwrap();
        assert!(crate::verify::verify(&card.layout).ok);
        let vox = crate::voxelize::voxelize(&mesh, &o).unwrap();
        let frame = crate::layout::sheet_frame(card.realized.dims, [210.0, 297.0], 10.0);
        let run = |looks: bool, verifier: &dyn Fn(usize) -> bool| {
            let mut s = card.realized.clone();
            let (mut views, mut verified) = (0, 0);
            let got = open(
                &mut s,
                &vox,
                &frame,
                1.0,
                &[],
                |_, _| {
                    views += 1;
                    looks
                },
                |_| {
                    verified += 1;
                    verifier(verified)
                },
            );
            (got.len(), views, verified, s != card.realized)
        };
        let (n, views, verified, changed) = run(false, &|_| true);
        assert_eq!((n, verified, changed), (0, 0, false));
        assert!(views >= 2, "the regions together, then alone: {views} views");
        let (n, views, verified, changed) = run(true, &|_| true);
        assert!(n >= 2 && changed, "{n} openings");
        assert_eq!((views, verified), (1, 1));
        // The verifier refuses the first try (all together) only.
        let (alone, _, verified, changed) = run(true, &|k| k > 1);
        assert!(alone >= 1 && changed);
        assert_eq!(verified, 1 + alone.min(MAX_TRIED));
    }

    #[test]
    fn fronts_are_the_front_most_cell_of_each_layer() {
        let dims = crate::card::GridDims { nx: 4, ny: 25, nz: 75 };
        let v = crate::voxelize::tests::random_grid(dims, 5);
        let mut want = vec![0u32; dims.nx * dims.nz];
        v.for_each(|i, j, k| want[i * dims.nz + k] = want[i * dims.nz + k].max(j as u32 + 1));
        assert_eq!(fronts(&v), want);
        assert!(want.iter().any(|&f| f > 0));
        assert!(fronts(&Voxels::empty(dims)).iter().all(|&f| f == 0));
    }

    /// `splits_patch` against the patches of the card with the region cut away, on
    /// rectangles of one patch of real cards, from windows to strips across a wall.
    #[test]
    fn a_region_splits_its_patch_exactly_when_the_cut_card_has_more_pieces() {
        let mut seed = 1u64;
        let mut r = |n: usize| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 33) as usize % n.max(1)
        };
        let (mut splits, mut whole) = (0, 0);
        for mesh in [crate::sample::deep_building(), crate::sample::colonnade(6)] {
            let o = crate::Options { resolution: 48, openings: false, ..Default::default() };
            let s = crate::pipeline::generate_mesh(&mesh, &o, &mut |_, _| {}).unwrap().realized;
            let d = s.dims;
            let (ids, _) = patch_ids(&s);
            let id = |i: usize, m: i32| ids[i * d.rows() + (m - d.m_min()) as usize];
            let mut mark = vec![0u8; d.nx * d.rows()];
            for _ in 0..400 {
                let (i0, m0) = (r(d.nx), d.m_min() + r(d.rows()) as i32);
                let (i1, m1) = ((i0 + 1 + r(20)).min(d.nx), (m0 + 1 + r(20) as i32).min(d.m_end()));
                let p = id(i0, m0);
                let faces: Vec<(usize, i32)> = (i0..i1)
                    .flat_map(|i| (m0..m1).map(move |m| (i, m)))
                    .filter(|&(i, m)| id(i, m) == p)
                    .collect();
                let mut cut = s.clone();
                for &(i, m) in &faces {
                    cut.set(i, m, HOLE);
                }
                let (after, _) = patch_ids(&cut);
                let mut pieces: Vec<u32> = (0..d.nx)
                    .flat_map(|i| s.rows().map(move |m| (i, m)))
                    .filter(|&(i, m)| id(i, m) == p && cut.get(i, m) != HOLE)
                    .map(|(i, m)| after[i * d.rows() + (m - d.m_min()) as usize])
                    .collect();
                pieces.sort_unstable();
                pieces.dedup();
                let want = pieces.len() > 1;
                let got = splits_patch(&s, &Region { faces }, &mut mark);
                assert_eq!(got, want, "rectangle {i0}..{i1} × {m0}..{m1}");
                assert!(mark.iter().all(|&x| x == 0));
                if want {
                    splits += 1;
                } else {
                    whole += 1;
                }
            }
        }
        assert!(splits > 20 && whole > 20, "{splits} splits, {whole} not");
    }
}
