//! The DXF writer (DESIGN §6): AutoCAD R12 ASCII (`AC1009`), what the basic edition of
//! Silhouette Studio, laser software and CAD programs open.
//!
//! Written here as text rather than with the `dxf` crate: that crate makes every drawing with
//! a random GUID and the local time (`uuid` v4, `chrono`), which do not build for
//! wasm32-unknown-unknown without a JavaScript randomness source, and it carries every entity
//! of the format. The tests read the files back with it.
//!
//! Millimetres (`$INSUNITS` 4, `$MEASUREMENT` 1), the sheet from (0, 0) to (width, height)
//! seen from the pop-up side with y up: (x, y) = (x_svg, sheet height − y_svg), as the FOLD
//! crease pattern. Four layers, each with its colour, every entity `BYLAYER`:
//! [`DXF_OUTLINE`] (the card's outer edge, one closed polyline, red), [`DXF_CUT`] (the cuts,
//! red), [`DXF_MOUNTAIN`] (blue) and [`DXF_VALLEY`] (green). Cuts and the outline are
//! `POLYLINE`s (R12 has no `LWPOLYLINE`) with straight runs as single segments; folds, and
//! their perforation dashes, are `LINE`s.

use super::lines::{perforated, sheet_lines, Perforation};
use super::{card_rect_mm, num, Part};
use crate::layout::Layout;
use std::fmt::Write;

/// Layer of the card's outer edge, and its AutoCAD colour index (1, red: cut).
pub const DXF_OUTLINE: (&str, u8) = ("OUTLINE", 1);
/// Layer of the cut lines (1, red).
pub const DXF_CUT: (&str, u8) = ("CUT", 1);
/// Layer of the mountain folds (5, blue: score or perforate).
pub const DXF_MOUNTAIN: (&str, u8) = ("MOUNTAIN", 5);
/// Layer of the valley folds (3, green: score or perforate).
pub const DXF_VALLEY: (&str, u8) = ("VALLEY", 3);

/// One group: its code right-aligned in three columns, then its value.
fn pair(out: &mut String, code: u16, value: &str) {
    let _ = write!(out, "{code:>3}\n{value}\n");
}

fn point(out: &mut String, base: u16, p: [f64; 2]) {
    pair(out, base, &num(p[0]));
    pair(out, base + 10, &num(p[1]));
    pair(out, base + 20, "0");
}

/// The layout as DXF R12 in mm ([`Part::All`], [`Part::Cut`]: outline and cuts,
/// [`Part::Score`]: the folds; [`Part::Print`] has nothing to draw and is the empty sheet),
/// the folds as perforation dashes when `perforation` is given.
pub fn dxf(layout: &Layout, perforation: Option<&Perforation>, part: Part) -> String {
    let (w, h) = (layout.sheet.width_mm, layout.sheet.height_mm);
    let up = |p: [f64; 2]| [p[0], h - p[1]];
    let lines = sheet_lines(layout);
    let mut out = String::with_capacity(
        2048 + 40 * lines.cuts.iter().map(Vec::len).sum::<usize>()
            + 90 * (lines.mountains.len() + lines.valleys.len()),
    );
    let o = &mut out;
    pair(o, 0, "SECTION");
    pair(o, 2, "HEADER");
    pair(o, 9, "$ACADVER");
    pair(o, 1, "AC1009");
    pair(o, 9, "$INSUNITS");
    pair(o, 70, "4");
    pair(o, 9, "$MEASUREMENT");
    pair(o, 70, "1");
    for (name, p) in [("$EXTMIN", [0.0, 0.0]), ("$EXTMAX", [w, h])] {
        pair(o, 9, name);
        point(o, 10, p);
    }
    for (name, p) in [("$LIMMIN", [0.0, 0.0]), ("$LIMMAX", [w, h])] {
        pair(o, 9, name);
        pair(o, 10, &num(p[0]));
        pair(o, 20, &num(p[1]));
    }
    pair(o, 0, "ENDSEC");
    // Tables: the continuous line type and the four layers.
    pair(o, 0, "SECTION");
    pair(o, 2, "TABLES");
    pair(o, 0, "TABLE");
    pair(o, 2, "LTYPE");
    pair(o, 70, "1");
    pair(o, 0, "LTYPE");
    pair(o, 2, "CONTINUOUS");
    pair(o, 70, "0");
    pair(o, 3, "Solid line");
    pair(o, 72, "65");
    pair(o, 73, "0");
    pair(o, 40, "0.0");
    pair(o, 0, "ENDTAB");
    pair(o, 0, "TABLE");
    pair(o, 2, "LAYER");
    pair(o, 70, "4");
    for (name, colour) in [DXF_OUTLINE, DXF_CUT, DXF_MOUNTAIN, DXF_VALLEY] {
        pair(o, 0, "LAYER");
        pair(o, 2, name);
        pair(o, 70, "0");
        pair(o, 62, &colour.to_string());
        pair(o, 6, "CONTINUOUS");
    }
    pair(o, 0, "ENDTAB");
    pair(o, 0, "ENDSEC");
    pair(o, 0, "SECTION");
    pair(o, 2, "BLOCKS");
    pair(o, 0, "ENDSEC");
    pair(o, 0, "SECTION");
    pair(o, 2, "ENTITIES");
    if matches!(part, Part::All | Part::Cut) {
        let (x0, y0, x1, y1) = card_rect_mm(layout);
        let rect = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        polyline(o, DXF_OUTLINE.0, &rect.map(up), true);
        for c in &lines.cuts {
            let closed = c.len() > 3 && c[0] == c[c.len() - 1];
            let pts: Vec<[f64; 2]> =
                c[..if closed { c.len() - 1 } else { c.len() }].iter().map(|p| up(*p)).collect();
            polyline(o, DXF_CUT.0, &pts, closed);
        }
    }
    if matches!(part, Part::All | Part::Score) {
        let (m, v) = match perforation {
            Some(p) => perforated(&lines, p),
            None => (lines.mountains, lines.valleys),
        };
        for (layer, segs) in [(DXF_MOUNTAIN.0, &m), (DXF_VALLEY.0, &v)] {
            for s in segs {
                pair(o, 0, "LINE");
                pair(o, 8, layer);
                point(o, 10, up(s[0]));
                point(o, 11, up(s[1]));
            }
        }
    }
    pair(o, 0, "ENDSEC");
    pair(o, 0, "EOF");
    out
}

/// An R12 `POLYLINE` on `layer`: its vertices, then `SEQEND`; flag 1 when closed.
fn polyline(out: &mut String, layer: &str, pts: &[[f64; 2]], closed: bool) {
    pair(out, 0, "POLYLINE");
    pair(out, 8, layer);
    pair(out, 66, "1");
    point(out, 10, [0.0, 0.0]);
    pair(out, 70, if closed { "1" } else { "0" });
    for p in pts {
        pair(out, 0, "VERTEX");
        pair(out, 8, layer);
        point(out, 10, *p);
    }
    pair(out, 0, "SEQEND");
    pair(out, 8, layer);
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests;
