//! Slopes as designed steps (DESIGN §3.3.1): the visible surface S0's one-cell stairs of a
//! roof or a ramp redrawn as steps of about `h` cells, as a designer would draw them, before
//! region growing takes S0 as its target.
//!
//! In one column the faces of S0 between two cuts form a monotone path in the (y, z) plane
//! (card.rs: a horizontal face q = 2k moves one cell towards the viewer at height k, a
//! vertical face q = 2k + 1 one cell down at depth m + k + 1). Its *plateaus* are the runs of
//! faces of one orientation: a wall, a floor, or one tread or riser of a stair. A run of
//! plateaus each shorter than `h` is a slope: its points are rounded to the lattice of
//! multiples of `h` (fixed to the grid, so neighbouring columns of one roof get the same
//! steps), its ends kept where they are, and it is drawn again through the rounded points.
//! The path keeps its ends and its number of faces, so every row still has one face and
//! nothing beyond the run changes; a run is redrawn only if that leaves it fewer creases.

use crate::card::{back_level, row_edge, Depths, EdgeKind, HOLE, UNSET};

/// What [`design_steps`] did: the slopes redrawn and the creases of S0 they saved.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stepped {
    /// The step asked, in cells (below 2: none drawn).
    pub cells: i32,
    /// Slopes redrawn (one column's run each).
    pub runs: usize,
    pub creases_saved: usize,
}

/// S0 with its slopes drawn as steps of `h` cells (nothing changes for h < 2).
pub fn design_steps(s0: &Depths, h: i32) -> (Depths, Stepped) {
    let mut out = s0.clone();
    let mut done = Stepped { cells: h, ..Stepped::default() };
    if h < 2 {
        return (out, done);
    }
    let m_min = s0.dims.m_min();
    for i in 0..s0.cols() {
        let col = s0.column(i).to_vec();
        // Connected segments of the column: no cut (and no hole) between their rows.
        let mut a = 0;
        for t in 1..=col.len() {
            let joined = t < col.len()
                && ![col[t - 1], col[t]].iter().any(|&q| q == HOLE || q == UNSET)
                && row_edge(col[t - 1], col[t]) != EdgeKind::Cut;
            if !joined {
                for (r0, r1) in slope_runs(&col[a..t], h) {
                    let (r0, r1) = (a + r0, a + r1);
                    if let Some((q, saved)) = redraw(&col[r0..r1], m_min + r0 as i32, h) {
                        for (k, &v) in q.iter().enumerate() {
                            out.set(i, m_min + (r0 + k) as i32, v);
                        }
                        done.runs += 1;
                        done.creases_saved += saved;
                    }
                }
                a = t;
            }
        }
    }
    (out, done)
}

/// The row ranges [r0, r1) of a connected segment that are slopes: maximal runs of at least
/// three plateaus, each shorter than `h`.
fn slope_runs(seg: &[i32], h: i32) -> Vec<(usize, usize)> {
    let mut plateaus: Vec<(usize, usize)> = Vec::new();
    for (t, &q) in seg.iter().enumerate() {
        match plateaus.last_mut() {
            Some((_, end)) if (seg[*end - 1] & 1) == (q & 1) => *end = t + 1,
            _ => plateaus.push((t, t + 1)),
        }
    }
    let mut runs = Vec::new();
    let mut k = 0;
    while k < plateaus.len() {
        let mut e = k;
        while e < plateaus.len() && ((plateaus[e].1 - plateaus[e].0) as i32) < h {
            e += 1;
        }
        if e - k >= 3 {
            runs.push((plateaus[k].0, plateaus[e - 1].1));
        }
        k = e.max(k + 1);
    }
    runs
}

/// Creases inside a run: changes of orientation.
fn creases(run: &[i32]) -> usize {
    run.windows(2).filter(|w| (w[0] & 1) != (w[1] & 1)).count()
}

/// The run (faces of rows m0, m0 + 1, …) redrawn as steps of `h` cells, and the creases that
/// saves; None if it saves none.
///
/// Along its major axis — towards the viewer (y) for a slope shallower than 45°, down (−z)
/// for a steeper one — the slope is cut at multiples of `h` from the grid's origin, so the
/// same roof in the next column is cut at the same places; each piece becomes one tread (or
/// riser) at the mean of the run's other coordinate over that piece, rounded to a cell.
fn redraw(run: &[i32], m0: i32, h: i32) -> Option<(Vec<i32>, usize)> {
    // The run as moves along u = y (a horizontal face) and w = −z (a vertical face): both
    // grow along the path. `start` is the point before the first face.
    let q0 = run[0];
    let start = (m0 + back_level(q0), -back_level(q0));
    let horizontal: Vec<bool> = run.iter().map(|&q| q & 1 == 0).collect();
    let du = horizontal.iter().filter(|&&b| b).count() as i32;
    let dw = run.len() as i32 - du;
    // Major moves are the faces along the major axis; (major, minor) coordinates of start.
    let shallow = du >= dw;
    let (mut a, mut b) = if shallow { (start.0, start.1) } else { (start.1, start.0) };
    let (a_end, b_end) = (a + if shallow { du } else { dw }, b + if shallow { dw } else { du });
    // The minor coordinate of each major move, in order.
    let mut at: Vec<(i32, i32)> = Vec::with_capacity(run.len());
    for &hz in &horizontal {
        if hz == shallow {
            at.push((a, b));
            a += 1;
        } else {
            b += 1;
        }
    }
    // Pieces [c, c + h) of the major axis at multiples of h; each one's mean minor value.
    let (a0, b0) = if shallow { (start.0, start.1) } else { (start.1, start.0) };
    let mut moves: Vec<bool> = Vec::with_capacity(run.len()); // true: a major move
    let (mut a, mut b) = (a0, b0);
    let mut k = 0;
    while a < a_end {
        let next = ((a.div_euclid(h) + 1) * h).min(a_end);
        let piece = &at[k..k + (next - a) as usize];
        let mean = piece.iter().map(|p| p.1 as f64).sum::<f64>() / piece.len() as f64;
        let level = (crate::num::round(mean) as i32).clamp(b, b_end);
        moves.extend(std::iter::repeat_n(false, (level - b) as usize));
        moves.extend(std::iter::repeat_n(true, (next - a) as usize));
        (a, b, k) = (next, level, k + piece.len());
    }
    moves.extend(std::iter::repeat_n(false, (b_end - b) as usize));
    // Back to faces: a horizontal face at height z is q = 2z, a vertical one from z down is
    // q = 2z − 1.
    let (mut y, mut z) = start;
    let mut q = Vec::with_capacity(run.len());
    for major in moves {
        if major == shallow {
            q.push(2 * -z);
            y += 1;
        } else {
            q.push(2 * -z - 1);
            z += 1;
        }
    }
    debug_assert_eq!((y, z), if shallow { (a_end, b_end) } else { (b_end, a_end) });
    let (before, after) = (creases(run), creases(&q));
    (q.len() == run.len() && after < before).then(|| (q, before - after))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::card::GridDims;

    /// A column whose ground rows hold a 45° slope of one-cell steps from height `top` down to
    /// the ground, below a wall; the backdrop above it.
    fn slope_card(top: i32) -> Depths {
        let dims = GridDims { nx: 3, ny: 40, nz: 40 };
        let mut s = Depths::new(dims, 0);
        for i in 0..dims.nx {
            for m in s.rows() {
                s.set(i, m, crate::card::q_min(m));
            }
            // The slope: row m = 0 … 2·top − 1, q from 2·top down by one a row.
            for t in 0..2 * top {
                s.set(i, t, 2 * top - t);
            }
        }
        s
    }

    fn valid(s: &Depths) {
        for i in 0..s.cols() {
            for m in s.rows() {
                assert!(s.get(i, m) >= crate::card::q_min(m), "face below the ground at {i}, {m}");
                assert!(s.get(i, m) <= s.dims.q_max(m), "face out of the grid at {i}, {m}");
            }
        }
    }

    #[test]
    fn a_slope_of_one_cell_steps_becomes_steps_of_h() {
        let s0 = slope_card(12);
        let (s, done) = design_steps(&s0, 4);
        valid(&s);
        let col = s.column(1);
        let rows = |m: i32| col[(m - s.dims.m_min()) as usize];
        // Plateaus of 4 faces: treads q even for 4 rows, risers q odd for 4 rows.
        let seq: Vec<i32> = (0..24).map(rows).collect();
        let plateaus = seq.windows(2).filter(|w| (w[0] & 1) != (w[1] & 1)).count() + 1;
        assert!(plateaus <= 7, "{seq:?}");
        assert_eq!(done.runs, 3, "one run per column");
        assert!(done.creases_saved >= 3 * 15, "{done:?}");
        // The ends stay: the slope still starts at height 12 and ends on the ground.
        assert_eq!(crate::card::back_level(rows(0)), 12);
        assert_eq!(crate::card::front_level(rows(23)), 0);
        // Every column gets the same steps.
        assert_eq!(s.column(0), s.column(1));
        // Nothing else moves: no new cut inside the slope.
        for m in 0..23 {
            assert_ne!(row_edge(rows(m), rows(m + 1)), EdgeKind::Cut, "row {m}: {seq:?}");
        }
    }

    #[test]
    fn walls_floors_and_small_h_are_left_alone() {
        let s0 = slope_card(12);
        assert_eq!(design_steps(&s0, 1).0, s0);
        assert_eq!(design_steps(&s0, 0).0, s0);
        // A plain card (only ground and backdrop): nothing to redraw.
        let dims = GridDims { nx: 2, ny: 10, nz: 10 };
        let mut plain = Depths::new(dims, 0);
        for m in plain.rows() {
            for i in 0..2 {
                plain.set(i, m, crate::card::q_min(m));
            }
        }
        let (s, done) = design_steps(&plain, 4);
        assert_eq!(s, plain);
        assert_eq!(done, Stepped { cells: 4, ..Stepped::default() });
    }

    #[test]
    fn a_stair_already_as_coarse_as_h_is_kept() {
        // Steps of 4 × 4 cells: each plateau is already h long.
        let dims = GridDims { nx: 1, ny: 40, nz: 40 };
        let mut s0 = Depths::new(dims, 0);
        for m in s0.rows() {
            s0.set(0, m, crate::card::q_min(m));
        }
        let (mut y, mut z, mut m) = (0, 16, 0);
        while z > 0 {
            for _ in 0..4 {
                s0.set(0, m, 2 * z);
                m += 1;
                y += 1;
            }
            for _ in 0..4 {
                s0.set(0, m, 2 * z - 1);
                m += 1;
                z -= 1;
            }
        }
        assert!(y > 0);
        assert_eq!(design_steps(&s0, 4).0, s0);
        // With larger steps asked, it is redrawn with fewer creases.
        let (s, done) = design_steps(&s0, 8);
        valid(&s);
        assert!(done.creases_saved > 0, "{done:?}");
    }
}
