//! What a card costs to make (DESIGN §3.9): folds, cut lines and their length, the narrowest
//! feature, and an estimate of the time to cut and fold it by hand.

use crate::card::HOLE;
use crate::layout::Layout;
use serde::Serialize;

/// Cutting speed of a craft knife along a line, mm per second.
pub const KNIFE_MM_PER_S: f64 = 8.0;
/// Seconds to stop, turn the sheet and start again at a corner of a cut line.
pub const CORNER_S: f64 = 2.0;
/// Seconds to score and crease one fold segment.
pub const FOLD_S: f64 = 4.0;
/// A turn sharper than this (degrees) is a corner.
pub const CORNER_DEG: f64 = 30.0;

/// What making a card takes.
#[derive(Debug, Clone, Serialize, Default, PartialEq)]
#[serde(rename_all = "camelCase")]
pub struct Cost {
    pub mountains: usize,
    pub valleys: usize,
    /// Cut polylines.
    pub cut_lines: usize,
    /// Total length of the cut lines on the sheet, mm.
    pub cut_length_mm: f64,
    /// Corners along the cut lines (turns sharper than [`CORNER_DEG`]).
    pub corners: usize,
    /// The narrowest pop-up patch: the shorter side of its bounding box on the sheet, mm.
    pub narrowest_mm: f64,
    /// Hand-cutting and folding time, minutes: cut length at [`KNIFE_MM_PER_S`], plus
    /// [`CORNER_S`] per corner and [`FOLD_S`] per fold.
    pub hand_minutes: f64,
}

/// The cost of `layout`.
pub fn cost(layout: &Layout) -> Cost {
    let k = layout.sheet.mm_per_cell;
    let mut length = 0.0;
    let mut corners = 0;
    let cos_corner = CORNER_DEG.to_radians().cos();
    // A stencil message's pieces are cut too (DESIGN §6.2), each a closed line.
    let stencil: Vec<Vec<[f64; 2]>> = layout
        .message
        .iter()
        .flat_map(|m| m.pieces.iter())
        .filter(|p| !p.is_empty())
        .map(|p| p.iter().chain(&p[..1]).copied().collect())
        .collect();
    for line in layout.cuts.iter().chain(&stencil) {
        let closed = line.len() > 2 && line.first() == line.last();
        for w in line.windows(2) {
            length += ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt() * k;
        }
        let n = line.len();
        for t in 1..n.saturating_sub(1) + usize::from(closed) {
            let (a, b) = (line[t - 1], line[t]);
            let c = if t + 1 < n { line[t + 1] } else { line[1] };
            let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
            let (lu, lv) = ((u[0] * u[0] + u[1] * u[1]).sqrt(), (v[0] * v[0] + v[1] * v[1]).sqrt());
            if lu > 1e-9 && lv > 1e-9 && (u[0] * v[0] + u[1] * v[1]) / (lu * lv) < cos_corner {
                corners += 1;
            }
        }
    }
    let narrowest = widths(layout).map(|(_, w)| w * k).fold(f64::INFINITY, f64::min);
    let (mountains, valleys) = (layout.mountains.len(), layout.valleys.len());
    let seconds =
        length / KNIFE_MM_PER_S + corners as f64 * CORNER_S + (mountains + valleys) as f64 * FOLD_S;
    Cost {
        mountains,
        valleys,
        cut_lines: layout.cuts.len() + stencil.len(),
        cut_length_mm: length,
        corners,
        narrowest_mm: if narrowest.is_finite() { narrowest } else { 0.0 },
        hand_minutes: seconds / 60.0,
    }
}

/// The width of each pop-up patch of `layout` (not the ground's or the backdrop's): the
/// shorter side of its bounding box on the sheet, cells; with the patch's index.
pub(crate) fn widths(layout: &Layout) -> impl Iterator<Item = (usize, f64)> + '_ {
    layout.patches.iter().enumerate().filter_map(|(p, patch)| {
        if p as u32 == layout.ground || p as u32 == layout.backdrop {
            return None;
        }
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for &f in &patch.faces {
            let face = &layout.faces[f as usize];
            if face.q == HOLE {
                continue;
            }
            for c in face.corners {
                for a in 0..2 {
                    lo[a] = lo[a].min(c[a]);
                    hi[a] = hi[a].max(c[a]);
                }
            }
        }
        lo[0].is_finite().then(|| (p, (hi[0] - lo[0]).min(hi[1] - lo[1])))
    })
}
