//! Print then cut (DESIGN §6.1, issue 24): the colour print and a matching cut file in the
//! same frame — the sheet, mm, origin its top-left corner — for a cutting machine that finds
//! the printed sheet by registration marks.
//!
//! - [`Machine::Silhouette`] (Silhouette Studio's Print & Cut, marks "Type 1" for the Cameo
//!   and Portrait): the print carries the three marks at Studio's default place — a filled
//!   [`SILHOUETTE_SQUARE_MM`] square at the top-left, L-shaped corners
//!   [`SILHOUETTE_LENGTH_MM`] long and [`SILHOUETTE_THICKNESS_MM`] thick at the top-right
//!   and the bottom-left, each [`SILHOUETTE_INSET_MM`] in from the sheet's edges. The cut
//!   file has no marks (Studio draws its own on the page and the machine reads them from the
//!   print). The card must stay clear of the marks ([`silhouette_keep_out`]).
//! - [`Machine::Cricut`] (Design Space's Print Then Cut): Design Space prints its own marks
//!   around what it is given, so the print has none; the card must fit Design Space's Print
//!   Then Cut area, [`CRICUT_MAX_MM`] (6.75 × 9.25 in), either way round.
//!
//! Either way the print is the print style (colours beneath the lines, no legend: nothing
//! may lie outside the card) as SVG and PDF, the cut the cutter style (outline and cuts red,
//! folds blue and green in layers of their own) as SVG and DXF, all four the sheet's size.

use super::{card_rect_mm, dxf, pdf::pdf_with, svg::svg_with, Part, Perforation};
use crate::colour::ColourImage;
use crate::error::{Error, Result};
use crate::layout::Layout;
use crate::options::SvgStyle;
use std::io::Write;

/// Silhouette Studio's registration marks: distance of the marks' outer edges from the
/// sheet's left/right and top/bottom edges, mm (Studio's default inset, also its minimum).
pub const SILHOUETTE_INSET_MM: f64 = 10.0;
/// Length of each arm of the L-shaped marks, mm (Studio's default).
pub const SILHOUETTE_LENGTH_MM: f64 = 20.0;
/// Thickness of the L-shaped marks' arms, mm (Studio's default).
pub const SILHOUETTE_THICKNESS_MM: f64 = 0.5;
/// Side of the filled square at the top-left, mm.
pub const SILHOUETTE_SQUARE_MM: f64 = 5.0;
/// Paper kept clear around each mark's square of [`SILHOUETTE_LENGTH_MM`], mm.
pub const MARK_CLEARANCE_MM: f64 = 1.0;
/// Design Space's Print Then Cut area, width × height, mm: 6.75 × 9.25 in.
pub const CRICUT_MAX_MM: [f64; 2] = [6.75 * 25.4, 9.25 * 25.4];

/// The cutting machine's print-then-cut software.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Machine {
    Silhouette,
    Cricut,
}

impl Machine {
    pub const ALL: [Machine; 2] = [Machine::Silhouette, Machine::Cricut];

    pub fn name(self) -> &'static str {
        match self {
            Machine::Silhouette => "silhouette",
            Machine::Cricut => "cricut",
        }
    }

    pub fn parse(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "silhouette" => Ok(Machine::Silhouette),
            "cricut" => Ok(Machine::Cricut),
            _ => Err(Error::options(format!(
                "print and cut for '{s}': give silhouette (Silhouette Studio's Print & Cut) or cricut (Design Space's Print Then Cut)"
            ))),
        }
    }
}

/// A polygon on the sheet, mm, x right, y down.
pub type Polygon = Vec<[f64; 2]>;

/// Silhouette's Type 1 marks on a `w` × `h` mm sheet, as filled polygons: the square at the
/// top-left, then the L at the top-right, then the L at the bottom-left (each L one polygon,
/// its outer corner at the inset, its arms running into the sheet).
pub fn silhouette_marks(w: f64, h: f64) -> Vec<Polygon> {
    let (i, s, l, t) =
        (SILHOUETTE_INSET_MM, SILHOUETTE_SQUARE_MM, SILHOUETTE_LENGTH_MM, SILHOUETTE_THICKNESS_MM);
    let square = vec![[i, i], [i + s, i], [i + s, i + s], [i, i + s]];
    let (r, b) = (w - i, h - i);
    let top_right =
        vec![[r - l, i], [r, i], [r, i + l], [r - t, i + l], [r - t, i + t], [r - l, i + t]];
    let bottom_left =
        vec![[i, b - l], [i + t, b - l], [i + t, b - t], [i + l, b - t], [i + l, b], [i, b]];
    vec![square, top_right, bottom_left]
}

/// The zones the card must keep out of on a `w` × `h` mm sheet, (left, top, right, bottom)
/// mm: each mark's square of [`SILHOUETTE_LENGTH_MM`] grown by [`MARK_CLEARANCE_MM`] into
/// the sheet, at the top-left, top-right and bottom-left.
pub fn silhouette_keep_out(w: f64, h: f64) -> [(&'static str, [f64; 4]); 3] {
    let (i, z) = (SILHOUETTE_INSET_MM, SILHOUETTE_LENGTH_MM + MARK_CLEARANCE_MM);
    [
        ("top-left", [i, i, i + z, i + z]),
        ("top-right", [w - i - z, i, w - i, i + z]),
        ("bottom-left", [i, h - i - z, i + z, h - i]),
    ]
}

fn mm(v: f64) -> String {
    super::svg::num((v * 100.0).round() / 100.0)
}

/// Whether `layout`'s card can be printed and cut with `machine`: an options error naming
/// the figures and what to do when it cannot.
pub fn check(layout: &Layout, machine: Machine) -> Result<()> {
    let (w, h) = (layout.sheet.width_mm, layout.sheet.height_mm);
    let (x0, y0, x1, y1) = card_rect_mm(layout);
    match machine {
        Machine::Silhouette => {
            let i = SILHOUETTE_INSET_MM;
            let z = i + SILHOUETTE_LENGTH_MM + MARK_CLEARANCE_MM;
            let clear = format!(
                "Silhouette's Type 1 registration marks sit {} mm in from the edges, {} mm long, and the card keeps {} mm from them: give a margin of {} mm or more (--margin {}, the page's Margin) so that the card stays clear of them",
                mm(i),
                mm(SILHOUETTE_LENGTH_MM),
                mm(MARK_CLEARANCE_MM),
                mm(z),
                mm(z)
            );
            if x0 < i || y0 < i || x1 > w - i || y1 > h - i {
                return Err(Error::options(format!(
                    "print and cut (Silhouette): the card ({} to {} × {} to {} mm on the {} × {} mm sheet) reaches outside the registration marks; {clear}",
                    mm(x0), mm(x1), mm(y0), mm(y1), mm(w), mm(h)
                )));
            }
            for (corner, r) in silhouette_keep_out(w, h) {
                if x0 < r[2] && x1 > r[0] && y0 < r[3] && y1 > r[1] {
                    return Err(Error::options(format!(
                        "print and cut (Silhouette): the card ({} to {} × {} to {} mm on the {} × {} mm sheet) overlaps the {corner} registration mark's zone ({} to {} × {} to {} mm); {clear}",
                        mm(x0), mm(x1), mm(y0), mm(y1), mm(w), mm(h), mm(r[0]), mm(r[2]), mm(r[1]), mm(r[3])
                    )));
                }
            }
            Ok(())
        }
        Machine::Cricut => {
            let (cw, ch) = (x1 - x0, y1 - y0);
            let [mw, mh] = CRICUT_MAX_MM;
            let fits = |a: f64, b: f64| a <= mw + 1e-9 && b <= mh + 1e-9;
            if fits(cw, ch) || fits(ch, cw) {
                return Ok(());
            }
            Err(Error::options(format!(
                "print then cut (Cricut): the card's printed area is {} × {} mm, larger than Design Space's Print Then Cut area of {} × {} mm (6.75 × 9.25 in, either way round); make the card smaller: a smaller sheet (--sheet a5, the page's Sheet: A5 is 148 × 210 mm) or a larger margin (--margin, Margin)",
                mm(cw), mm(ch), mm(mw), mm(mh)
            )))
        }
    }
}

/// The four files of print then cut.
#[derive(Debug, Clone)]
pub struct PrintCutFiles {
    /// The print, print style with the colours; with Silhouette's marks.
    pub print_svg: String,
    /// The same print as PDF, the sheet's size: print it at 100 %.
    pub print_pdf: Vec<u8>,
    /// The cut, cutter style: layers `outline`, `cut`, `mountain`, `valley`; no marks.
    pub cut_svg: String,
    /// The same cut as DXF (layers `OUTLINE`, `CUT`, `MOUNTAIN`, `VALLEY`).
    pub cut_dxf: String,
}

/// The print and the cut of `layout` for `machine`, or the error of [`check`].
pub fn print_cut(
    layout: &Layout,
    title: &str,
    colours: Option<&ColourImage>,
    perforation: Option<&Perforation>,
    machine: Machine,
) -> Result<PrintCutFiles> {
    check(layout, machine)?;
    let marks = match machine {
        Machine::Silhouette => silhouette_marks(layout.sheet.width_mm, layout.sheet.height_mm),
        Machine::Cricut => Vec::new(),
    };
    Ok(PrintCutFiles {
        print_svg: svg_with(
            layout,
            SvgStyle::Print,
            title,
            colours,
            None,
            Part::All,
            false,
            &marks,
        ),
        print_pdf: pdf_with(layout, title, colours, Some(&marks)),
        cut_svg: svg_with(layout, SvgStyle::Cutter, title, None, perforation, Part::All, true, &[]),
        cut_dxf: dxf(layout, perforation, Part::All),
    })
}

/// The files of [`print_cut`] with their names: `STEM-print.svg`, `STEM-print.pdf`,
/// `STEM-cut.svg`, `STEM-cut.dxf`.
pub fn print_cut_named(files: PrintCutFiles, stem: &str) -> Vec<(String, Vec<u8>)> {
    vec![
        (format!("{stem}-print.svg"), files.print_svg.into_bytes()),
        (format!("{stem}-print.pdf"), files.print_pdf),
        (format!("{stem}-cut.svg"), files.cut_svg.into_bytes()),
        (format!("{stem}-cut.dxf"), files.cut_dxf.into_bytes()),
    ]
}

/// [`print_cut`] as one zip archive (every file deflated), named from the title
/// ([`super::file_stem`]).
pub fn print_cut_zip(
    layout: &Layout,
    title: &str,
    colours: Option<&ColourImage>,
    perforation: Option<&Perforation>,
    machine: Machine,
) -> Result<Vec<u8>> {
    let files = print_cut(layout, title, colours, perforation, machine)?;
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .compression_level(Some(1));
    for (name, bytes) in print_cut_named(files, &super::file_stem(title)) {
        zip.start_file(name, opts).map_err(|e| Error::internal(format!("zip: {e}")))?;
        zip.write_all(&bytes).map_err(|e| Error::internal(format!("zip: {e}")))?;
    }
    zip.finish().map(|c| c.into_inner()).map_err(|e| Error::internal(format!("zip: {e}")))
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests;
