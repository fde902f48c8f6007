//! Editing (paper §6, Figs. 12–13): cut-outs (windows, doors, birds) and cut-line vertices
//! moved by hand. Edits are part of the options, so a project — model, settings, edits —
//! regenerates exactly; the pipeline re-verifies every edited card and refuses, with a reason,
//! an edit that would break it. (Moving the ground and backdrop is the `ground` and
//! `backdrop` options.)

use crate::card::{Depths, HOLE};
use crate::error::{Error, Result};
use crate::lattice::cut_graph;
use crate::layout::{SheetFrame, Vertices};
pub use crate::options::{Edits, VertexMove};
use crate::refine::SAFE;

/// Even–odd point-in-polygon test.
fn inside(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut c = false;
    let n = poly.len();
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        {
            c = !c;
        }
    }
    c
}

/// Cuts cut-out number `k` (for messages) out of card `s`; returns how many base faces went.
pub fn cut_out(s: &mut Depths, frame: &SheetFrame, poly: &[[f64; 2]], k: usize) -> Result<usize> {
    if poly.len() < 3 || poly.iter().flatten().any(|c| !c.is_finite()) {
        return Err(Error::options(format!(
            "cut-out {} needs at least three points with finite coordinates",
            k + 1
        )));
    }
    let d = s.dims;
    let mut removed = 0;
    for i in 0..d.nx {
        for m in s.rows() {
            if s.get(i, m) == HOLE {
                continue;
            }
            let c = frame.to_mm([i as f64 + 0.5, m as f64 + 0.5]);
            if inside(poly, c) {
                let ring = i == 0 || i + 1 == d.nx || m == d.m_min() || m + 1 == d.m_end();
                if ring {
                    return Err(Error::options(format!(
                        "cut-out {} reaches the outer edge of the card, which must stay whole so the card can be held: move it inwards",
                        k + 1
                    )));
                }
                s.set(i, m, HOLE);
                removed += 1;
            }
        }
    }
    if removed == 0 {
        return Err(Error::options(format!(
            "cut-out {} covers no cell of the layout: draw it larger or over the card",
            k + 1
        )));
    }
    Ok(removed)
}

/// Applies hand moves to the smoothed vertices of card `s`, each clamped to its safe zone.
pub fn move_vertices(
    s: &Depths,
    v: &mut Vertices,
    frame: &SheetFrame,
    moves: &[VertexMove],
) -> Result<()> {
    if moves.is_empty() {
        return Ok(());
    }
    let d = s.dims;
    let g = cut_graph(s, v);
    for mv in moves {
        let (i, m) = (mv.col as usize, mv.row);
        if i > d.nx || m < d.m_min() || m > d.m_end() {
            return Err(Error::options(format!(
                "vertex ({}, {}) is outside the layout (the resolution may have changed since it was moved)",
                mv.col, mv.row
            )));
        }
        let k = v.index(i, m);
        if g.deg[k] == 0 {
            return Err(Error::options(format!(
                "vertex ({}, {}) is not on a cut line: only cut-line vertices can be moved",
                mv.col, mv.row
            )));
        }
        if !mv.to_mm.iter().all(|c| c.is_finite()) {
            return Err(Error::options("a moved vertex needs finite coordinates"));
        }
        let to = frame.to_cells(mv.to_mm);
        let home = [i as f64, m as f64];
        let x = to[0].clamp(home[0] - SAFE, home[0] + SAFE);
        let y = if g.on_fold[k] { home[1] } else { to[1].clamp(home[1] - SAFE, home[1] + SAFE) };
        v.pos[k] = [x, y];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::{build, sheet_frame};
    use crate::verify::verify;

    /// The realized card of a wide box against the backdrop, at N = 32.
    fn card() -> Depths {
        let mesh = crate::sample::boxes(&[([0.0, 0.0, 0.0], [1.0, 0.8, 0.4])]);
        let opts = crate::Options { resolution: 32, ..Default::default() };
        let vox = crate::voxelize::voxelize(&mesh, &opts).unwrap();
        crate::realize::realize(&crate::visible::visible(&vox)).0
    }

    const SHEET: [f64; 2] = [210.0, 297.0];

    fn front_window(s: &Depths, frame: &SheetFrame) -> Vec<[f64; 2]> {
        // A window in the middle of the box's front face (vertical faces just above the ground).
        let mid = s.dims.nx as f64 / 2.0;
        let rows: Vec<i32> =
            s.rows().filter(|&m| m >= 0 && s.get(s.dims.nx / 2, m) % 2 == 1).collect();
        let (r0, r1) = (rows[0] as f64 + 2.0, *rows.last().unwrap() as f64 - 1.0);
        [[mid - 3.0, r0], [mid + 3.0, r0], [mid + 3.0, r1], [mid - 3.0, r1]]
            .map(|p| frame.to_mm(p))
            .to_vec()
    }

    #[test]
    fn a_window_in_a_wall_is_cut_out_and_the_card_still_verifies() {
        let mut s = card();
        let frame = sheet_frame(s.dims, SHEET, 10.0);
        let w = front_window(&s, &frame);
        let removed = cut_out(&mut s, &frame, &w, 0).unwrap();
        assert!(removed >= 6);
        let v = crate::refine::refine(&s, 10);
        let l = build(&s, &v, SHEET, 10.0);
        let r = verify(&l);
        assert!(r.ok, "{:?}", r.problems);
        // The window's outline is cut.
        assert!(l.cuts.len() >= 3);
        assert!(l.faces.iter().filter(|f| f.q == HOLE).count() == removed);
    }

    #[test]
    fn a_cut_out_that_severs_a_patch_is_refused_by_the_verifier() {
        // Cutting away the whole foot of the front face leaves the top and front hanging from
        // the backdrop by one fold: the card would flap.
        let mut s = card();
        let frame = sheet_frame(s.dims, SHEET, 10.0);
        let i0 = (0..s.dims.nx).find(|&i| s.get(i, 1) % 2 == 1).unwrap();
        let i1 = (0..s.dims.nx).rev().find(|&i| s.get(i, 1) % 2 == 1).unwrap();
        let foot = (0..s.dims.ny as i32).rev().find(|&m| s.get(s.dims.nx / 2, m) % 2 == 1).unwrap();
        let strip = [
            [i0 as f64, foot as f64],
            [i1 as f64 + 1.0, foot as f64],
            [i1 as f64 + 1.0, foot as f64 + 1.0],
            [i0 as f64, foot as f64 + 1.0],
        ]
        .map(|p| frame.to_mm(p))
        .to_vec();
        cut_out(&mut s, &frame, &strip, 0).unwrap();
        let l = build(&s, &crate::layout::Vertices::lattice(s.dims), SHEET, 10.0);
        let r = verify(&l);
        assert!(!r.ok, "a flap hinged only on the top must not pass");
        assert!(r.degrees_of_freedom > 0 || !r.order_failures.is_empty());
    }

    #[test]
    fn cut_outs_must_stay_off_the_outer_ring_and_cover_something() {
        let mut s = card();
        let frame = sheet_frame(s.dims, SHEET, 10.0);
        let edge =
            [[-1.0, -1.0], [3.0, -1.0], [3.0, 3.0], [-1.0, 3.0]].map(|p| frame.to_mm(p)).to_vec();
        let e = cut_out(&mut s.clone(), &frame, &edge, 0).unwrap_err();
        assert!(e.message.contains("outer edge"), "{e}");
        let tiny = [[5.1, 5.1], [5.2, 5.1], [5.2, 5.2]].map(|p| frame.to_mm(p)).to_vec();
        assert!(cut_out(&mut s, &frame, &tiny, 1).unwrap_err().message.contains("covers no cell"));
    }

    #[test]
    fn moved_vertices_stay_in_their_safe_zone() {
        let s = card();
        let frame = sheet_frame(s.dims, SHEET, 10.0);
        let mut v = crate::refine::refine(&s, 0);
        let g = cut_graph(&s, &v);
        // A vertex in the middle of a side cut (not on a fold line).
        let k = (0..v.pos.len()).find(|&k| g.deg[k] == 2 && !g.on_fold[k]).unwrap();
        let home = v.pos[k];
        let (i, m) = (home[0] as u32, home[1] as i32);
        let far = frame.to_mm([home[0] + 3.0, home[1] + 0.2]);
        move_vertices(&s, &mut v, &frame, &[VertexMove { col: i, row: m, to_mm: far }]).unwrap();
        assert!(
            (v.pos[k][0] - (home[0] + SAFE)).abs() < 1e-9
                && (v.pos[k][1] - (home[1] + 0.2)).abs() < 1e-9
        );
        let l = build(&s, &v, SHEET, 10.0);
        assert!(verify(&l).ok);
        // A vertex inside a patch cannot move.
        let inner = (0..v.pos.len()).find(|&k| g.deg[k] == 0).unwrap();
        let (ci, cm) =
            (inner / (s.dims.rows() + 1), (inner % (s.dims.rows() + 1)) as i32 + s.dims.m_min());
        assert_eq!(v.index(ci, cm), inner);
        let e = move_vertices(
            &s,
            &mut v,
            &frame,
            &[VertexMove { col: ci as u32, row: cm, to_mm: far }],
        )
        .unwrap_err();
        assert!(e.message.contains("not on a cut line"));
    }
}
