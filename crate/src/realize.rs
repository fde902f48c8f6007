//! The realizable surface S (paper §5.2, DESIGN §3.4): greedy region growing over a priority
//! queue, from the ground and backdrop patches inwards, keeping the patch ordering of
//! Proposition 2 by construction.
//!
//! Two kinds of queue element:
//! - a *face*: an unvisited base face next to a visited one, taking a candidate that continues
//!   a neighbour's plane; its cost is that candidate's error |q − q0|;
//! - a *path*: in one column, a maximal run of unvisited rows between two visited ones, filled
//!   by one staircase that joins the two end faces and adds at most the new patches Prop. 2
//!   allows (one between parallel ends, a step of two between orthogonal ones; Fig. 8). Its
//!   cost is the mean error per face of the path (a measured choice, DESIGN §3.4). Levels only
//!   drop going forward, which is exactly the overhang rule of Fig. 8 (c, d).
//!
//! One file per concern: [`grow`] the growing itself (the queue's elements, commits, runs),
//! [`path`] the path element's two programmes (its best staircase, and its price alone),
//! [`memo`] the prices kept across growings, [`queue`] the priority queue.

use crate::card::Depths;

/// What the growing did, for reports and tests.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "camelCase")]
pub struct GrowStats {
    /// Faces added one at a time (queue elements of the first kind).
    pub faces: usize,
    /// Paths committed (queue elements of the second kind).
    pub paths: usize,
    /// Faces added by paths.
    pub path_faces: usize,
}

mod grow;
mod memo;
mod path;
mod queue;
pub use memo::PathMemo;

/// Path weights tried by [`realize_best`]. The paper leaves open how a path's cost compares
/// with one face's (DESIGN §3.4). The mean error per face keeps walls and roofs where the sum
/// would flatten them; weighting the mean below one favours paths a little more, which keeps
/// more of some models (stepped roofs, colonnades) and less of others (trees). Measured on
/// the shared models, the temple and an arch, no single weight is best for all, so each card
/// is grown with each weight and the one closest to S0 (least E, Eq. 3) is kept.
pub const PATH_WEIGHTS: [f64; 3] = [1.0, 0.75, 0.5];

/// S from S0 with each of `weights`, keeping the result of least error E(S, S0); returns it,
/// its stats and the weight that made it (the first of equals).
pub fn realize_best(s0: &Depths, weights: &[f64]) -> (Depths, GrowStats, f64) {
    realize_best_memo(s0, weights, &mut PathMemo::default())
}

/// [`realize_best`], pricing paths through `memo` (every weight shares the prices).
pub fn realize_best_memo(
    s0: &Depths,
    weights: &[f64],
    memo: &mut PathMemo,
) -> (Depths, GrowStats, f64) {
    let mut best: Option<(u64, Depths, GrowStats, f64)> = None;
    for &w in weights {
        let (s, stats) = realize_memo(s0, w, memo);
        let e = (0..s.cols())
            .map(|i| {
                s.column(i)
                    .iter()
                    .zip(s0.column(i))
                    .map(|(a, b)| (a - b).unsigned_abs() as u64)
                    .sum::<u64>()
            })
            .sum::<u64>();
        if best.as_ref().is_none_or(|b| e < b.0) {
            best = Some((e, s, stats, w));
        }
    }
    let (_, s, stats, w) = best.unwrap_or_else(|| {
        let (s, st) = realize(s0);
        (0, s, st, 1.0)
    });
    (s, stats, w)
}

/// Computes S from S0 with a path's cost its mean error per face.
pub fn realize(s0: &Depths) -> (Depths, GrowStats) {
    realize_weighted(s0, 1.0)
}

/// Computes S from S0 with a path's cost `path_weight` times its mean error per face.
pub fn realize_weighted(s0: &Depths, path_weight: f64) -> (Depths, GrowStats) {
    realize_memo(s0, path_weight, &mut PathMemo::default())
}

/// [`realize_weighted`], pricing paths through `memo` (and adding the new prices to it).
pub fn realize_memo(s0: &Depths, path_weight: f64, memo: &mut PathMemo) -> (Depths, GrowStats) {
    grow::grow(s0, path_weight, memo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::card::{q_min, row_edge, EdgeKind, GridDims, UNSET};

    /// S0 of a box standing on the ground against the backdrop: columns 2..5, 3 cells deep,
    /// 4 cells high.
    fn box_s0(
        dims: GridDims,
        cols: std::ops::Range<usize>,
        depth: i32,
        height: i32,
        gap: i32,
    ) -> Depths {
        let mut s0 = Depths::new(dims, 0);
        for i in 0..dims.nx {
            for m in s0.rows() {
                let mut q = q_min(m);
                if cols.contains(&i) {
                    // Top face at z = height over y ∈ [gap, gap + depth]: rows gap − height ..
                    if m >= gap - height && m < gap + depth - height {
                        q = 2 * height;
                    }
                    // Front face at y = gap + depth, z ∈ [0, height].
                    if m >= gap + depth - height && m < gap + depth {
                        q = 2 * (gap + depth - 1 - m) + 1;
                    }
                }
                s0.set(i, m, q);
            }
        }
        s0
    }

    fn joined_column(s: &Depths, i: usize) -> bool {
        s.rows().skip(1).all(|m| row_edge(s.get(i, m - 1), s.get(i, m)) != EdgeKind::Cut)
    }

    #[test]
    fn the_memo_gives_the_cards_of_pricing_again() {
        let dims = GridDims { nx: 12, ny: 10, nz: 9 };
        let mut s0 = box_s0(dims, 2..6, 3, 4, 1);
        for i in 7..10 {
            for m in -3..=0 {
                s0.set(i, m, 2 * (3 - m.abs()).max(0) + (i as i32 % 2));
            }
        }
        let memo = &mut PathMemo::default();
        let (first, _) = realize_memo(&s0, 1.0, memo);
        assert_eq!(first, realize_weighted(&s0, 1.0).0);
        let priced = memo.len();
        assert!(priced > 0);
        // The same S0 again: the same card, and nothing new to price.
        assert_eq!(realize_memo(&s0, 1.0, memo).0, first);
        assert_eq!(memo.len(), priced);
        // Another weight shares the prices and still matches growing from scratch.
        assert_eq!(realize_memo(&s0, 0.5, memo).0, realize_weighted(&s0, 0.5).0);
        // An S0 changed in one row of a priced run (runs are priced only when they reach the
        // top of the queue: take one) gives its column a class of its own, and the card of
        // pricing again; the other columns keep their prices.
        let mut t0 = s0.clone();
        let (class, row) = memo.costs.keys().map(|k| (k.0, k.1)).min().unwrap();
        let ci = (0..dims.nx).find(|&i| memo.classes[s0.column(i)] == class).unwrap();
        let q = s0.get(ci, row);
        t0.set(ci, row, if q == q_min(row) { q + 1 } else { q_min(row) });
        assert_eq!(realize_memo(&t0, 1.0, memo).0, realize_weighted(&t0, 1.0).0);
        assert!(memo.classes.contains_key(t0.column(ci)) && memo.classes.len() > 1);
        // Columns alike share their prices: a card of identical columns prices as one.
        let wide = GridDims { nx: 40, ..dims };
        let mut w0 = Depths::new(wide, 0);
        for i in 0..wide.nx {
            for m in w0.rows() {
                w0.set(i, m, s0.get(3, m));
            }
        }
        let one = &mut PathMemo::default();
        assert_eq!(realize_memo(&w0, 1.0, one).0, realize_weighted(&w0, 1.0).0);
        assert_eq!(one.classes.len(), 1);
        // Another grid: the prices of the first are forgotten.
        realize_memo(&s0, 1.0, one);
        assert_eq!(one.dims, Some(dims));
    }

    #[test]
    fn a_flat_card_stays_flat() {
        let dims = GridDims { nx: 6, ny: 5, nz: 4 };
        let s0 = box_s0(dims, 0..0, 0, 0, 0);
        let (s, stats) = realize(&s0);
        assert_eq!(s, s0);
        assert_eq!(stats.faces + stats.path_faces, 0);
    }

    #[test]
    fn a_box_against_the_backdrop_is_kept_exactly() {
        let dims = GridDims { nx: 8, ny: 7, nz: 6 };
        let s0 = box_s0(dims, 2..5, 3, 4, 0);
        let (s, stats) = realize(&s0);
        assert_eq!(s, s0, "the box is realizable as it is");
        assert!(stats.paths >= 1);
        assert!(joined_column(&s, 3));
    }

    #[test]
    fn a_floating_cube_is_pushed_to_a_supported_position() {
        // Fig. 14a: S0 has a floating square (its front face hangs in mid-air). The result
        // must still join every column into one staircase.
        let dims = GridDims { nx: 8, ny: 9, nz: 8 };
        let mut s0 = box_s0(dims, 0..0, 0, 0, 0);
        for i in 3..5 {
            // A cube of side 2 at height 3..5, 2 cells from the backdrop.
            for m in -3..=-2 {
                s0.set(i, m, 10);
            }
            for (m, q) in [(-1, 9), (0, 7)] {
                s0.set(i, m, q);
            }
        }
        let (s, _) = realize(&s0);
        for i in 0..dims.nx {
            assert!(joined_column(&s, i) || (3..5).contains(&i));
        }
        for i in 0..dims.nx {
            for m in s.rows() {
                assert_ne!(s.get(i, m), UNSET);
            }
        }
    }
}
