//! Exports of a finished layout (DESIGN §6): SVG in three styles ([`svg`]), PDF ([`pdf`]),
//! DXF ([`dxf`]) and FOLD 1.2 JSON ([`fold_file`]), their lines made machine-ready by
//! [`lines`] (straight runs as single segments, perforated folds); the cut, score and print
//! parts as separate files in one zip ([`separate_zip`]); print then cut ([`print_cut`]).
//!
//! All output is in millimetres ([`SheetFrame::to_mm`]); numbers carry at most three
//! decimals.
//!
//! # Frames
//!
//! - **SVG**: the sheet, x to the right and y down (SVG's frame), origin at the sheet's
//!   top-left corner; backdrop above the central fold, ground below, seen from the pop-up
//!   side. Cut-out polygons of the edits are given in this frame too.
//! - **FOLD crease pattern** (frame 0): the same sheet seen from the same side, y up: (x, y) =
//!   (x_svg, sheet height − y_svg), origin at the sheet's bottom-left corner. Faces run
//!   counter-clockwise in it, so their normals (+z) point out of the pop-up side, and
//!   mountain and valley are as seen from that side (`edges_foldAngle` −90 and +90).
//! - **FOLD folded form** (frame 1, `foldedForm`): the card opened to 90°, right-handed, x to
//!   the right along the central fold, y up, z towards the viewer (the FOLD and Origami
//!   Simulator convention): ground in the plane y = 0 (z ≥ 0), backdrop in the plane z = 0
//!   (y ≥ 0), the central fold on the x axis. From the card frame (X, Y, Z) of DESIGN §1 it
//!   is (x, y, z) = (X, Z, Y). The backdrop lies as in frame 0 (moved), the ground is turned
//!   about the fold; normals point up on horizontal faces and towards the viewer on vertical
//!   ones.
//! - **Render mesh** ([`folded_mesh`]): the card frame of DESIGN §1 itself, left-handed: X
//!   along the central fold to the right, Y towards the viewer, Z up; ground z = 0, backdrop
//!   y = 0. The renderer maps it to its right-handed world by the same (X, Z, Y) and applies
//!   Eq. 2 in the card frame.
//!
//! [`SheetFrame::to_mm`]: crate::layout::SheetFrame::to_mm
//! [`folded_mesh`]: crate::folded::folded_mesh

mod archive;
mod dxf;
mod fold_file;
pub mod lines;
mod pdf;
pub mod print_cut;
mod svg;
#[cfg(all(test, not(target_arch = "wasm32")))]
mod test_layouts;

pub use archive::{file_stem, separate_files, separate_zip};
pub use dxf::{dxf, DXF_CUT, DXF_MOUNTAIN, DXF_OUTLINE, DXF_VALLEY};
pub use fold_file::{fold_file, fold_file_placed, fold_file_simulator, model_to_folded};
pub use lines::Perforation;
pub use pdf::{pdf, pdf_coloured, PT_PER_MM, SCALE_BAR_MM};
pub use print_cut::{print_cut, print_cut_zip, Machine as PrintCutMachine, PrintCutFiles};
use svg::num;
pub use svg::{
    svg, svg_coloured, svg_part, COLOUR_DPI, CUTTER_CUT, CUTTER_MOUNTAIN, CUTTER_VALLEY,
    CUTTER_WIDTH_MM, PRINT_MOUNTAIN_DASH, PRINT_VALLEY_DASH, PRINT_WIDTH_MM,
};

use crate::layout::Layout;
use crate::options::SvgStyle;

/// What a file holds, for cutting and scoring in separate runs of the machine (DESIGN §6):
/// everything, the cut lines only (outline and cuts), the score lines only (mountain and
/// valley folds, or their perforations), or the colour print only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Part {
    #[default]
    All,
    Cut,
    Score,
    Print,
}

impl Part {
    /// The parts written as separate files, and the suffix of each file's name.
    pub const SEPARATE: [(Part, &'static str); 3] =
        [(Part::Cut, "cut"), (Part::Score, "score"), (Part::Print, "print")];
}

/// A file of a card built only when asked for (the page's and `<popup-card>`'s downloads,
/// issue 25): a zip of the separate cut, score and print files ([`separate_zip`]), a zip of
/// one machine's print then cut ([`print_cut_zip`]), or the FOLD file in Origami Simulator's
/// form ([`fold_file_simulator`]: every face a triangle, megabytes at N = 128).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CardFile {
    Separate,
    PrintCut(PrintCutMachine),
    SimulatorFold,
}

impl CardFile {
    pub const ALL: [CardFile; 4] = [
        CardFile::Separate,
        CardFile::PrintCut(PrintCutMachine::Silhouette),
        CardFile::PrintCut(PrintCutMachine::Cricut),
        CardFile::SimulatorFold,
    ];

    /// `separate`, `print-cut-silhouette`, `print-cut-cricut` or `fold-simulator` (the
    /// download's name).
    pub fn name(self) -> &'static str {
        match self {
            CardFile::Separate => "separate",
            CardFile::PrintCut(PrintCutMachine::Silhouette) => "print-cut-silhouette",
            CardFile::PrintCut(PrintCutMachine::Cricut) => "print-cut-cricut",
            CardFile::SimulatorFold => "fold-simulator",
        }
    }

    pub fn parse(s: &str) -> crate::error::Result<Self> {
        Self::ALL.into_iter().find(|z| z.name() == s.trim()).ok_or_else(|| {
            crate::error::Error::options(format!(
                "no card file '{s}': give separate, print-cut-silhouette, print-cut-cricut or fold-simulator"
            ))
        })
    }

    /// Whether `layout`'s card can have this file: [`print_cut::check`] for print then cut
    /// (the figures and the fix when it cannot), always for the others. Cheap: no file is
    /// written.
    pub fn check(self, layout: &Layout) -> crate::error::Result<()> {
        match self {
            CardFile::Separate | CardFile::SimulatorFold => Ok(()),
            CardFile::PrintCut(m) => print_cut::check(layout, m),
        }
    }

    /// Builds the file of `layout`'s card (placed by `placement`, for the FOLD file's
    /// model-to-folded transform), its colour print from `colours` (at [`COLOUR_DPI`], as the
    /// page's other outputs), or the error of [`CardFile::check`].
    pub fn build(
        self,
        layout: &Layout,
        title: &str,
        colours: Option<&crate::colour::Colours>,
        perforation: Option<&Perforation>,
        placement: Option<&crate::voxelize::Placement>,
    ) -> crate::error::Result<Vec<u8>> {
        self.check(layout)?;
        let image = || colours.map(|c| crate::colour::image(layout, c, COLOUR_DPI));
        match self {
            CardFile::Separate => Ok(separate_zip(layout, title, image().as_ref(), perforation)),
            CardFile::PrintCut(m) => print_cut_zip(layout, title, image().as_ref(), perforation, m),
            CardFile::SimulatorFold => {
                Ok(fold_file_simulator(layout, title, placement).into_bytes())
            }
        }
    }
}

/// Sizes of what the page builds from every card, in bytes.
#[derive(Debug, Clone, Copy, Default)]
pub struct OutputSizes {
    pub svg_print: usize,
    pub fold: usize,
    pub dxf: usize,
    pub mesh: usize,
    /// How many of the card's files built on download it can have ([`CardFile::check`]): the
    /// files themselves are built on download only.
    pub zips: usize,
}

/// Builds everything the page builds from every card — the SVG in all three styles, the FOLD
/// file, the DXF, the zips' checks (not the zips: they are built on download, [`CardFile`])
/// and the folded 3D mesh — and drops it again, returning the sizes (for the benchmarks).
pub fn page_outputs(
    layout: &Layout,
    colours: Option<&crate::colour::Colours>,
    title: &str,
) -> OutputSizes {
    let mut out = OutputSizes::default();
    let image = colours.map(|c| crate::colour::image(layout, c, COLOUR_DPI));
    for style in SvgStyle::ALL {
        let svg = svg_coloured(layout, style, title, image.as_ref());
        if style == SvgStyle::Print {
            out.svg_print = svg.len();
        }
    }
    out.fold = fold_file(layout, title).len();
    out.dxf = dxf(layout, None, Part::All).len();
    out.zips = CardFile::ALL.iter().filter(|z| z.check(layout).is_ok()).count();
    let m = crate::folded::folded_mesh(layout, colours);
    out.mesh = 4 * (m.positions.len() + m.indices.len() + m.lines.len())
        + m.orientation.len()
        + 4 * m.patch.len()
        + m.line_kind.len()
        + m.colour.len();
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
