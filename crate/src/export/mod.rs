//! Exports of a finished layout (DESIGN §6): SVG in three styles and FOLD 1.2 JSON.
//!
//! All output is in millimetres on the sheet ([`SheetFrame::to_mm`]); numbers carry at most
//! three decimals.
//!
//! [`SheetFrame::to_mm`]: crate::layout::SheetFrame::to_mm

mod fold_file;
mod svg;
#[cfg(all(test, not(target_arch = "wasm32")))]
mod test_layouts;

pub use fold_file::fold_file;
pub use svg::{
    svg, CUTTER_CUT, CUTTER_MOUNTAIN, CUTTER_VALLEY, CUTTER_WIDTH_MM, PRINT_MOUNTAIN_DASH,
    PRINT_VALLEY_DASH, PRINT_WIDTH_MM,
};

use crate::layout::Layout;
use crate::options::SvgStyle;

/// Sizes of what the page builds from every card, in bytes.
#[derive(Debug, Clone, Copy, Default)]
pub struct OutputSizes {
    pub svg_print: usize,
    pub fold: usize,
    pub mesh: usize,
}

/// Builds everything the page builds from a card — the SVG in all three styles, the FOLD
/// file and the folded 3D mesh — and drops it again, returning the sizes (for the benchmarks).
pub fn page_outputs(layout: &Layout, title: &str) -> OutputSizes {
    let mut out = OutputSizes::default();
    for style in SvgStyle::ALL {
        let svg = svg(layout, style, title);
        if style == SvgStyle::Print {
            out.svg_print = svg.len();
        }
    }
    out.fold = fold_file(layout, title).len();
    let m = crate::folded::folded_mesh(layout);
    out.mesh = 4 * (m.positions.len() + m.indices.len() + m.lines.len())
        + m.orientation.len()
        + 4 * m.patch.len()
        + m.line_kind.len();
    out
}

/// The card's outer edge on the sheet, mm: (left, top, right, bottom).
pub(super) fn card_rect_mm(layout: &Layout) -> (f64, f64, f64, f64) {
    let (lo, hi) = layout.bounds();
    let (a, b) = (layout.sheet.to_mm(lo), layout.sheet.to_mm(hi));
    (a[0].min(b[0]), a[1].min(b[1]), a[0].max(b[0]), a[1].max(b[1]))
}

/// Rounds to three decimals; non-finite values become 0 and −0 becomes 0.
pub(super) fn round3(v: f64) -> f64 {
    if !v.is_finite() {
        return 0.0;
    }
    (v * 1000.0).round() / 1000.0 + 0.0
}
