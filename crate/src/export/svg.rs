//! The SVG writer: the layout in sheet millimetres, in the print, cutter and Origami Simulator
//! styles.

use super::lines::{perforated, sheet_lines, Perforation};
use super::{card_rect_mm, round3, Part};
use crate::colour::ColourImage;
use crate::layout::Layout;
use crate::options::{MessageMode, SvgStyle};
use std::fmt::Write;

const SVG_NS: &str = "http://www.w3.org/2000/svg";

/// Simulator style: user units per mm. Origami Simulator merges vertices closer than 3 user
/// units on import; in hundredths of a millimetre the points of a card (0.5–2 mm apart at the
/// finest) stay apart. `width` and `height` stay in mm, so the sheet prints at its size.
pub const SIMULATOR_UNITS_PER_MM: f64 = 100.0;
const INKSCAPE_NS: &str = "http://www.inkscape.org/namespaces/inkscape";
const SODIPODI_NS: &str = "http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd";
const XLINK_NS: &str = "http://www.w3.org/1999/xlink";

/// Resolution of the print style's colour layer, dots per inch.
pub const COLOUR_DPI: f64 = 300.0;

/// Print style: stroke width of every line, mm.
pub const PRINT_WIDTH_MM: f64 = 0.25;
/// Print style: dash pattern of valley folds (dashed), mm.
pub const PRINT_VALLEY_DASH: &str = "3 1.5";
/// Print style: dash pattern of mountain folds (dash-dot), mm.
pub const PRINT_MOUNTAIN_DASH: &str = "4 1.2 0.8 1.2";
/// Cutter style: hairline stroke width, mm.
pub const CUTTER_WIDTH_MM: f64 = 0.1;
/// Cutter style: colour of cuts and of the card outline (red: the usual "cut" colour of laser
/// and blade cutters).
pub const CUTTER_CUT: &str = "#ff0000";
/// Cutter style: colour of mountain folds (blue: score or perforate).
pub const CUTTER_MOUNTAIN: &str = "#0000ff";
/// Cutter style: colour of valley folds (green: score or perforate).
pub const CUTTER_VALLEY: &str = "#00aa00";

/// One kind of line in one style.
#[derive(Debug, Clone, Copy)]
struct Stroke {
    colour: &'static str,
    width: f64,
    dash: Option<&'static str>,
}

impl Stroke {
    fn attrs(&self) -> String {
        let mut s = format!(r#"stroke="{}" stroke-width="{}""#, self.colour, num(self.width));
        if let Some(d) = self.dash {
            let _ = write!(s, r#" stroke-dasharray="{d}""#);
        }
        s
    }
}

/// Strokes of (outline, cut, mountain, valley) in the print and cutter styles.
fn strokes(style: SvgStyle) -> [Stroke; 4] {
    match style {
        SvgStyle::Cutter => {
            let w = CUTTER_WIDTH_MM;
            [
                Stroke { colour: CUTTER_CUT, width: w, dash: None },
                Stroke { colour: CUTTER_CUT, width: w, dash: None },
                Stroke { colour: CUTTER_MOUNTAIN, width: w, dash: None },
                Stroke { colour: CUTTER_VALLEY, width: w, dash: None },
            ]
        }
        _ => {
            let w = PRINT_WIDTH_MM;
            [
                Stroke { colour: "#000000", width: w, dash: None },
                Stroke { colour: "#000000", width: w, dash: None },
                Stroke { colour: "#000000", width: w, dash: Some(PRINT_MOUNTAIN_DASH) },
                Stroke { colour: "#000000", width: w, dash: Some(PRINT_VALLEY_DASH) },
            ]
        }
    }
}

/// The layout as SVG in millimetres (`width="…mm"`, `viewBox` in mm), with plain presentation
/// attributes and no CSS.
///
/// - [`SvgStyle::Print`]: layers (`<g>`, also marked as Inkscape layers) `outline` (the card's
///   outer edge), `cut` (solid), `mountain` (dash-dot), `valley` (dashed), all black, 0.25 mm,
///   and a `legend` layer in the sheet margin with the title, line samples and a 10 mm scale
///   bar.
/// - [`SvgStyle::Cutter`]: the same four layers, all solid 0.1 mm hairlines, colour-coded: cuts
///   and outline [`CUTTER_CUT`] (red), mountains [`CUTTER_MOUNTAIN`] (blue), valleys
///   [`CUTTER_VALLEY`] (green); no text.
/// - [`SvgStyle::Simulator`]: Origami Simulator's importer: only `<line>` children of the root,
///   border `#000` (the card's outer edge), mountain `#f00`, valley `#00f`, cut `#0f0`, folds
///   with `stroke-opacity="0.5"` (90°); coordinates in hundredths of a mm
///   ([`SIMULATOR_UNITS_PER_MM`]) so that the importer's merge tolerance keeps them apart.
pub fn svg(layout: &Layout, style: SvgStyle, title: &str) -> String {
    svg_coloured(layout, style, title, None)
}

/// [`svg`]; in the print style with `colours`, a locked `colour` layer beneath the lines: the
/// faces' colours as one PNG (made at [`COLOUR_DPI`] by `colour::image`) over the card's
/// rectangle (DESIGN §3.10, §6). The cutter and simulator styles stay line-only.
pub fn svg_coloured(
    layout: &Layout,
    style: SvgStyle,
    title: &str,
    colours: Option<&ColourImage>,
) -> String {
    svg_part(layout, style, title, colours, None, Part::All)
}

/// [`svg_coloured`], or one [`Part`] of it, with the folds as perforations when `perforation`
/// is given (the cutter style only: the print style stays the guide to fold by, the simulator
/// style folds). Cut and perforation lines are written with straight runs as single segments
/// ([`super::lines`]). The simulator style is always whole.
///
/// - [`Part::Cut`]: the `outline` and `cut` layers.
/// - [`Part::Score`]: the `mountain` and `valley` layers (scored, or perforated).
/// - [`Part::Print`]: the print style's `colour` layer alone (an empty sheet without colours).
pub fn svg_part(
    layout: &Layout,
    style: SvgStyle,
    title: &str,
    colours: Option<&ColourImage>,
    perforation: Option<&Perforation>,
    part: Part,
) -> String {
    svg_with(layout, style, title, colours, perforation, part, true, &[])
}

/// [`svg_part`], with the legend or without it, and with `marks` (filled black polygons in
/// sheet mm, a `registration` layer above the lines: print then cut, [`super::print_cut`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn svg_with(
    layout: &Layout,
    style: SvgStyle,
    title: &str,
    colours: Option<&ColourImage>,
    perforation: Option<&Perforation>,
    part: Part,
    legend_shown: bool,
    marks: &[Vec<[f64; 2]>],
) -> String {
    let sheet = &layout.sheet;
    let part = if style == SvgStyle::Simulator { Part::All } else { part };
    let (w, h) = (sheet.width_mm, sheet.height_mm);
    let mut out =
        String::with_capacity(4096 + 64 * (layout.mountains.len() + layout.valleys.len()));
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = write!(out, r#"<svg xmlns="{SVG_NS}""#);
    let colours =
        colours.filter(|_| (style == SvgStyle::Print && part == Part::All) || part == Part::Print);
    if style != SvgStyle::Simulator {
        let _ = write!(out, r#" xmlns:inkscape="{INKSCAPE_NS}""#);
    }
    if colours.is_some() {
        let _ = write!(out, r#" xmlns:sodipodi="{SODIPODI_NS}" xmlns:xlink="{XLINK_NS}""#);
    }
    let u = if style == SvgStyle::Simulator { SIMULATOR_UNITS_PER_MM } else { 1.0 };
    let _ = writeln!(
        out,
        r#" version="1.1" width="{w}mm" height="{h}mm" viewBox="0 0 {vw} {vh}">"#,
        w = num(w),
        h = num(h),
        vw = num(w * u),
        vh = num(h * u)
    );
    if style == SvgStyle::Simulator {
        simulator_body(&mut out, layout);
    } else {
        let _ = writeln!(out, "<title>{}</title>", xml_escape(title));
        let [outline, cut, mountain, valley] = strokes(style);
        if let Some(c) = colours {
            colour_layer(&mut out, c);
        }
        if (style == SvgStyle::Print && part == Part::All) || part == Part::Print {
            message_layer(&mut out, layout);
        }
        let lines = sheet_lines(layout);
        let (x0, y0, x1, y1) = card_rect_mm(layout);
        if matches!(part, Part::All | Part::Cut) {
            open_layer(&mut out, "outline", &outline);
            let _ = writeln!(
                out,
                r#"<rect x="{}" y="{}" width="{}" height="{}"/>"#,
                num(x0),
                num(y0),
                num(x1 - x0),
                num(y1 - y0)
            );
            out.push_str("</g>\n");
            open_layer(&mut out, "cut", &cut);
            for c in &lines.cuts {
                out.push_str(r#"<polyline points=""#);
                for (k, p) in c.iter().enumerate() {
                    let sep = if k > 0 { " " } else { "" };
                    let _ = write!(out, "{sep}{},{}", num(p[0]), num(p[1]));
                }
                out.push_str("\"/>\n");
            }
            out.push_str("</g>\n");
        }
        if matches!(part, Part::All | Part::Score) {
            let perforation = perforation.filter(|_| style == SvgStyle::Cutter);
            let (m, v) = match perforation {
                Some(p) => perforated(&lines, p),
                None => (lines.mountains, lines.valleys),
            };
            for (id, stroke, segs) in [("mountain", &mountain, &m), ("valley", &valley, &v)] {
                open_layer(&mut out, id, stroke);
                for s in segs {
                    line(&mut out, s[0], s[1], "");
                }
                out.push_str("</g>\n");
            }
        }
        if !marks.is_empty() {
            out.push_str(
                r##"<g id="registration" inkscape:groupmode="layer" inkscape:label="registration" fill="#000000" stroke="none">"##,
            );
            out.push('\n');
            for m in marks {
                out.push_str(r#"<polygon points=""#);
                for (k, p) in m.iter().enumerate() {
                    let sep = if k > 0 { " " } else { "" };
                    let _ = write!(out, "{sep}{},{}", num(p[0]), num(p[1]));
                }
                out.push_str("\"/>\n");
            }
            out.push_str("</g>\n");
        }
        if style == SvgStyle::Print && part == Part::All && legend_shown {
            legend(
                &mut out,
                layout,
                title,
                [("cut", cut), ("mountain", mountain), ("valley", valley)],
            );
        }
    }
    out.push_str("</svg>\n");
    out
}

/// The flat `<line>` list Origami Simulator reads, in [`SIMULATOR_UNITS_PER_MM`] units.
fn simulator_body(out: &mut String, layout: &Layout) {
    let k = SIMULATOR_UNITS_PER_MM;
    let (x0, y0, x1, y1) = card_rect_mm(layout);
    let (x0, y0, x1, y1) = (x0 * k, y0 * k, x1 * k, y1 * k);
    let border = r##" stroke="#000" stroke-width="20""##;
    for (a, b) in
        [([x0, y0], [x1, y0]), ([x1, y0], [x1, y1]), ([x1, y1], [x0, y1]), ([x0, y1], [x0, y0])]
    {
        line(out, a, b, border);
    }
    let lines = sheet_lines(layout);
    let at = |p: [f64; 2]| [p[0] * k, p[1] * k];
    let mountain = r##" stroke="#f00" stroke-opacity="0.5" stroke-width="20""##;
    for s in &lines.mountains {
        line(out, at(s[0]), at(s[1]), mountain);
    }
    let valley = r##" stroke="#00f" stroke-opacity="0.5" stroke-width="20""##;
    for s in &lines.valleys {
        line(out, at(s[0]), at(s[1]), valley);
    }
    let cut = r##" stroke="#0f0" stroke-width="20""##;
    for c in &lines.cuts {
        for s in c.windows(2) {
            line(out, at(s[0]), at(s[1]), cut);
        }
    }
}

/// A printed message (DESIGN §6.2): its glyphs as one filled path (no `<text>`: cutting
/// software refuses live text), in a `message` layer.
fn message_layer(out: &mut String, layout: &Layout) {
    let Some(m) = layout.message.as_ref().filter(|m| m.mode == MessageMode::Print) else {
        return;
    };
    out.push_str(
        r##"<g id="message" inkscape:groupmode="layer" inkscape:label="message" fill="#000000" fill-rule="nonzero" stroke="none">"##,
    );
    out.push_str("\n<path d=\"");
    for (k, c) in m.outlines_mm(layout).iter().enumerate() {
        for (j, p) in c.iter().enumerate() {
            let cmd = if j == 0 {
                if k == 0 {
                    "M"
                } else {
                    " M"
                }
            } else {
                " L"
            };
            let _ = write!(out, "{cmd}{},{}", num(p[0]), num(p[1]));
        }
        out.push('Z');
    }
    out.push_str("\"/>\n</g>\n");
}

/// The locked `colour` layer: one PNG of the card's rectangle, as a data URI.
fn colour_layer(out: &mut String, c: &ColourImage) {
    use base64::Engine as _;
    let (png, r) = (&c.png, c.rect_mm);
    let _ = writeln!(
        out,
        r#"<g id="colour" inkscape:groupmode="layer" inkscape:label="colour" sodipodi:insensitive="true">"#
    );
    let _ = writeln!(
        out,
        r#"<image x="{}" y="{}" width="{}" height="{}" preserveAspectRatio="none" image-rendering="optimizeSpeed" xlink:href="data:image/png;base64,{}"/>"#,
        num(r[0]),
        num(r[1]),
        num(r[2] - r[0]),
        num(r[3] - r[1]),
        base64::engine::general_purpose::STANDARD.encode(png)
    );
    out.push_str("</g>\n");
}

fn open_layer(out: &mut String, id: &str, stroke: &Stroke) {
    let _ = writeln!(
        out,
        r#"<g id="{id}" inkscape:groupmode="layer" inkscape:label="{id}" fill="none" stroke-linejoin="round" {}>"#,
        stroke.attrs()
    );
}

fn line(out: &mut String, a: [f64; 2], b: [f64; 2], attrs: &str) {
    let _ = writeln!(
        out,
        r#"<line x1="{}" y1="{}" x2="{}" y2="{}"{attrs}/>"#,
        num(a[0]),
        num(a[1]),
        num(b[0]),
        num(b[1])
    );
}

/// Title, line samples and a 10 mm scale bar, below the card (above it if there is no room
/// below), scaled down when the sheet is narrow or the margin thin; the scale bar stays 10 mm.
fn legend(out: &mut String, layout: &Layout, title: &str, kinds: [(&str, Stroke); 3]) {
    const TITLE_FONT: f64 = 3.0;
    const FONT: f64 = 2.5;
    const CHAR: f64 = 0.6; // mean glyph width / font size, generous for sans-serif
    const SAMPLE: f64 = 8.0;
    const PAD: f64 = 1.5;
    const GAP: f64 = 4.0;
    const BAR: f64 = 10.0;
    const HEIGHT: f64 = 7.5; // at k = 1: title row, sample row, descenders
    const SCALE_LABEL: &str = "10 mm";
    let (w, h) = (layout.sheet.width_mm, layout.sheet.height_mm);
    let (x0, y0, _, y1) = card_rect_mm(layout);
    let text_w = |s: &str, f: f64| s.chars().count() as f64 * CHAR * f;
    // Row width at scale k is BAR + a·k.
    let a = kinds.iter().map(|(l, _)| SAMPLE + PAD + text_w(l, FONT) + GAP).sum::<f64>()
        + PAD
        + text_w(SCALE_LABEL, FONT);
    let mut k = ((w - 2.0 - BAR) / a).clamp(0.2, 1.0);
    let below = h - y1 - 2.0;
    let above = y0 - 2.0;
    let top = if below >= HEIGHT * k {
        y1 + 1.0
    } else if above >= HEIGHT * k {
        y0 - 1.0 - HEIGHT * k
    } else {
        k = (below.max(above) / HEIGHT).clamp(0.2, 1.0).min(k);
        if below >= above {
            y1 + 1.0
        } else {
            y0 - 1.0 - HEIGHT * k
        }
    };
    let top = top.min(h - HEIGHT * k).max(0.0);
    let width = BAR + a * k;
    let left = x0.min(w - 1.0 - width).max(0.0);

    let _ = writeln!(
        out,
        r##"<g id="legend" inkscape:groupmode="layer" inkscape:label="legend" font-family="sans-serif" fill="#000000">"##
    );
    // Title, cut short to stay on the sheet.
    let room = ((w - left - 1.0) / (CHAR * TITLE_FONT * k)).floor().max(1.0) as usize;
    let shown: String = if title.chars().count() > room {
        title.chars().take(room.saturating_sub(1)).chain(std::iter::once('…')).collect()
    } else {
        title.to_string()
    };
    if !shown.is_empty() {
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-size="{}">{}</text>"#,
            num(left),
            num(top + 3.0 * k),
            num(TITLE_FONT * k),
            xml_escape(&shown)
        );
    }
    let row = top + 6.0 * k;
    let baseline = row + 0.35 * FONT * k;
    let mut x = left;
    for (label, stroke) in kinds {
        let _ = writeln!(
            out,
            r#"<line id="legend-{label}" x1="{}" y1="{}" x2="{}" y2="{}" fill="none" {}/>"#,
            num(x),
            num(row),
            num(x + SAMPLE * k),
            num(row),
            stroke.attrs()
        );
        x += (SAMPLE + PAD) * k;
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-size="{}">{label}</text>"#,
            num(x),
            num(baseline),
            num(FONT * k)
        );
        x += (text_w(label, FONT) + GAP) * k;
    }
    let bar = format!(r##"stroke="#000000" stroke-width="{}""##, num(PRINT_WIDTH_MM));
    let tick = 0.8 * k;
    let _ = writeln!(
        out,
        r#"<line id="scale-bar" x1="{}" y1="{}" x2="{}" y2="{}" {bar}/>"#,
        num(x),
        num(row),
        num(x + BAR),
        num(row)
    );
    for tx in [x, x + BAR] {
        let _ = writeln!(
            out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" {bar}/>"#,
            num(tx),
            num(row - tick),
            num(tx),
            num(row + tick)
        );
    }
    let _ = writeln!(
        out,
        r#"<text x="{}" y="{}" font-size="{}">{SCALE_LABEL}</text>"#,
        num(x + BAR + PAD * k),
        num(baseline),
        num(FONT * k)
    );
    out.push_str("</g>\n");
}

/// A number with at most three decimals, without trailing zeros (and never "-0"): the
/// digits of [`round3`] written from its integer thousandths (a layout has thousands of them;
/// float formatting is the slow way to the same text).
pub(super) fn num(v: f64) -> String {
    let k = if v.is_finite() { (v * 1000.0).round() } else { 0.0 };
    if k.abs() >= 1e15 {
        // Thousandths past the integers a double holds exactly: float formatting.
        let r = round3(v);
        let s = format!("{r:.3}");
        return s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    let k = k as i64;
    if k == 0 {
        return "0".into();
    }
    let (whole, mut frac) = (k.unsigned_abs() / 1000, k.unsigned_abs() % 1000);
    let mut s = String::with_capacity(12);
    if k < 0 {
        s.push('-');
    }
    s.push_str(&whole.to_string());
    if frac != 0 {
        let mut digits = 3;
        while frac % 10 == 0 {
            frac /= 10;
            digits -= 1;
        }
        s.push('.');
        s.push_str(&format!("{frac:0digits$}"));
    }
    s
}
/// Escapes text for XML content and attributes; control characters become spaces.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if c.is_control() || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests;
