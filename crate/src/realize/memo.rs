//! The path prices kept across growings (DESIGN §3.4): columns alike in S0 share them, and
//! the other path weights and the detail pass's growings reuse them.

use crate::card::{Depths, FastMap, GridDims};
use std::collections::HashMap;

/// The total errors of path elements already priced, by the content of their column, rows
/// and end faces. A path's total error depends on nothing else but S0 in its rows and the
/// grid (not on the column's place, nor on the path weight), so columns alike in S0 — the
/// bays of a facade, every column of an extruded wedge — share their prices, and growing the
/// same S0 again with another weight, or a changed S0 (the detail pass), reuses every price
/// of a column it leaves as it was: the results are exactly those of pricing again.
#[derive(Debug, Default)]
pub struct PathMemo {
    /// (column class, first row, last row, end face before, end face after) → total error,
    /// or `NONE`.
    pub(super) costs: FastMap<(u32, i32, i32, i32, i32), u32>,
    /// The same key → the lower bound of [`PathCost::lower_bound`] (`NONE`: no path), for the
    /// runs queued before they are priced: the other weights' growings ask again.
    pub(super) bounds: FastMap<(u32, i32, i32, i32, i32), u32>,
    /// The S0 columns seen, each with its class: the index it was first seen at.
    pub(super) classes: HashMap<Vec<i32>, u32>,
    /// The grid the prices are for (a price holds only on the grid it was made on).
    pub(super) dims: Option<GridDims>,
}

impl PathMemo {
    /// The class of each column of `s0` (columns with the same S0 share one), for pricing on
    /// its grid; forgets every price if the grid is another.
    pub(super) fn classes_of(&mut self, s0: &Depths) -> Vec<u32> {
        if self.dims != Some(s0.dims) {
            self.costs.clear();
            self.bounds.clear();
            self.classes.clear();
            self.dims = Some(s0.dims);
        }
        (0..s0.cols())
            .map(|i| {
                let col = s0.column(i);
                match self.classes.get(col) {
                    Some(&c) => c,
                    None => {
                        let c = self.classes.len() as u32;
                        self.classes.insert(col.to_vec(), c);
                        c
                    }
                }
            })
            .collect()
    }

    /// How many prices it holds.
    pub fn len(&self) -> usize {
        self.costs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.costs.is_empty()
    }
}
