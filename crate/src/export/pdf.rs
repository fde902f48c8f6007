//! The layout as a PDF at exact scale: one page the size of the sheet, vector lines in the
//! print style (solid cuts, dash-dot mountains, dashed valleys, 0.25 mm), the title, a 10 mm
//! scale bar and a note to print at 100 % ("actual size"). Written with `pdf-writer`,
//! uncompressed (a card's lines are a few hundred kilobytes at most).

use super::card_rect_mm;
use super::svg::{PRINT_MOUNTAIN_DASH, PRINT_VALLEY_DASH, PRINT_WIDTH_MM};
use crate::colour::ColourImage;
use crate::layout::Layout;
use crate::options::MessageMode;
use pdf_writer::{Content, Filter, Name, Pdf, Rect, Ref, Str};

/// Points per millimetre (PDF user space is 1/72 inch).
pub const PT_PER_MM: f64 = 72.0 / 25.4;

/// Length of the scale bar, mm.
pub const SCALE_BAR_MM: f64 = 10.0;

/// Text for the PDF's standard Helvetica: printable ASCII kept, anything else as `?`.
fn ascii(s: &str) -> Vec<u8> {
    s.chars().map(|c| if (' '..='~').contains(&c) { c as u8 } else { b'?' }).collect()
}

fn dash(pattern: &str) -> Vec<f32> {
    pattern.split_whitespace().filter_map(|v| v.parse().ok()).collect()
}

/// The PDF of `layout`.
pub fn pdf(layout: &Layout, title: &str) -> Vec<u8> {
    pdf_coloured(layout, title, None)
}

/// A PNG's pieces that PDF reads as they are: (width, height, indexed, palette, the zlib
/// stream of the IDAT chunks). PDF's FlateDecode with PNG predictors decodes that stream.
type PngParts = (u32, u32, bool, Vec<u8>, Vec<u8>);

fn png_parts(png: &[u8]) -> Option<PngParts> {
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    let mut at = 8;
    let (mut w, mut h, mut indexed, mut palette, mut idat) = (0, 0, false, Vec::new(), Vec::new());
    while at + 8 <= png.len() {
        let len = be(&png[at..]) as usize;
        let kind = &png[at + 4..at + 8];
        let body = png.get(at + 8..at + 8 + len)?;
        match kind {
            b"IHDR" => {
                (w, h) = (be(body), be(&body[4..]));
                // 8 bits, RGB (2) or indexed (3), no interlace: what `colour::encode_png` writes.
                if body[8] != 8 || !matches!(body[9], 2 | 3) || body[12] != 0 {
                    return None;
                }
                indexed = body[9] == 3;
            }
            b"PLTE" => palette = body.to_vec(),
            b"IDAT" => idat.extend_from_slice(body),
            _ => {}
        }
        at += 12 + len;
    }
    (w > 0 && h > 0).then_some((w, h, indexed, palette, idat))
}

/// [`pdf`], with the colour layer (`colour::image`) beneath the lines when given.
pub fn pdf_coloured(layout: &Layout, title: &str, colour: Option<&ColourImage>) -> Vec<u8> {
    pdf_with(layout, title, colour, None)
}

/// [`pdf_coloured`]; with `marks` (print then cut, [`super::print_cut`]) the registration
/// marks, filled black polygons in sheet mm, drawn after the lines, and no scale bar or note
/// (the marks hold the scale, and nothing else may lie near them).
pub(super) fn pdf_with(
    layout: &Layout,
    title: &str,
    colour: Option<&ColourImage>,
    marks: Option<&[Vec<[f64; 2]>]>,
) -> Vec<u8> {
    let sheet = &layout.sheet;
    let (w, h) = (sheet.width_mm, sheet.height_mm);
    let (catalog, tree, page, font, content_id) =
        (Ref::new(1), Ref::new(2), Ref::new(3), Ref::new(4), Ref::new(5));
    let mut pdf = Pdf::new();
    pdf.catalog(catalog).pages(tree);
    pdf.pages(tree).kids([page]).count(1);
    {
        let mut p = pdf.page(page);
        p.media_box(Rect::new(0.0, 0.0, (w * PT_PER_MM) as f32, (h * PT_PER_MM) as f32));
        p.parent(tree);
        p.contents(content_id);
        let mut res = p.resources();
        res.fonts().pair(Name(b"F1"), font);
        if colour.is_some() {
            res.x_objects().pair(Name(b"Colour"), Ref::new(6));
        }
    }
    pdf.type1_font(font).base_font(Name(b"Helvetica"));

    let mut c = Content::new();
    if let Some((img, (pw, ph, indexed, palette, idat))) =
        colour.and_then(|i| png_parts(&i.png).map(|p| (i, p)))
    {
        let mut x = pdf.image_xobject(Ref::new(6), &idat);
        x.filter(Filter::FlateDecode);
        x.width(pw as i32);
        x.height(ph as i32);
        x.bits_per_component(8);
        if indexed {
            x.color_space().indexed(Name(b"DeviceRGB"), (palette.len() / 3) as i32 - 1, &palette);
        } else {
            x.color_space().device_rgb();
        }
        x.decode_parms()
            .predictor(pdf_writer::types::Predictor::PngOptimum)
            .colors(if indexed { 1 } else { 3 })
            .bits_per_component(8)
            .columns(pw as i32);
        drop(x);
        // The image's unit square onto its rectangle (PDF points, y up).
        let r = img.rect_mm;
        let k = PT_PER_MM as f32;
        c.save_state();
        c.transform([
            (r[2] - r[0]) as f32 * k,
            0.0,
            0.0,
            (r[3] - r[1]) as f32 * k,
            r[0] as f32 * k,
            (h - r[3]) as f32 * k,
        ]);
        c.x_object(Name(b"Colour"));
        c.restore_state();
    }
    // Lines in sheet millimetres, y down, as the SVG: scale by points per mm, flip y.
    c.save_state();
    let k = PT_PER_MM as f32;
    c.transform([k, 0.0, 0.0, -k, 0.0, (h * PT_PER_MM) as f32]);
    // A printed message (DESIGN §6.2): its glyphs filled, beneath the lines.
    if let Some(m) = layout.message.as_ref().filter(|m| m.mode == MessageMode::Print) {
        c.set_fill_rgb(0.0, 0.0, 0.0);
        for g in m.outlines_mm(layout).iter().filter(|g| !g.is_empty()) {
            c.move_to(g[0][0] as f32, g[0][1] as f32);
            for q in &g[1..] {
                c.line_to(q[0] as f32, q[1] as f32);
            }
            c.close_path();
        }
        c.fill_nonzero();
    }
    c.set_line_width(PRINT_WIDTH_MM as f32);
    c.set_stroke_rgb(0.0, 0.0, 0.0);
    let (x0, y0, x1, y1) = card_rect_mm(layout);
    c.rect(x0 as f32, y0 as f32, (x1 - x0) as f32, (y1 - y0) as f32).stroke();
    // Cuts with their straight runs as single segments (`lines`).
    for line in &super::lines::sheet_lines(layout).cuts {
        c.move_to(line[0][0] as f32, line[0][1] as f32);
        for q in &line[1..] {
            c.line_to(q[0] as f32, q[1] as f32);
        }
        c.stroke();
    }
    for (segs, pattern) in
        [(&layout.mountains, PRINT_MOUNTAIN_DASH), (&layout.valleys, PRINT_VALLEY_DASH)]
    {
        c.set_dash_pattern(dash(pattern), 0.0);
        for s in segs {
            let (a, b) = (sheet.to_mm(s[0]), sheet.to_mm(s[1]));
            c.move_to(a[0] as f32, a[1] as f32).line_to(b[0] as f32, b[1] as f32).stroke();
        }
    }
    c.set_dash_pattern([], 0.0);
    if let Some(marks) = marks {
        c.set_fill_rgb(0.0, 0.0, 0.0);
        for m in marks.iter().filter(|m| !m.is_empty()) {
            c.move_to(m[0][0] as f32, m[0][1] as f32);
            for q in &m[1..] {
                c.line_to(q[0] as f32, q[1] as f32);
            }
            c.close_path();
            c.fill_nonzero();
        }
        c.restore_state();
        pdf.stream(content_id, &c.finish());
        return pdf.finish();
    }
    // The scale bar, in the bottom margin (or the top one when there is no room below).
    let below = h - y1;
    let base = if below >= 8.0 { y1 + below.min(14.0) - 3.0 } else { (y0 - 3.0).max(4.0) };
    let bx = x0.max(2.0);
    c.move_to(bx as f32, base as f32).line_to((bx + SCALE_BAR_MM) as f32, base as f32).stroke();
    for x in [bx, bx + SCALE_BAR_MM] {
        c.move_to(x as f32, (base - 1.0) as f32).line_to(x as f32, (base + 1.0) as f32).stroke();
    }
    c.restore_state();
    // Text in points, y up.
    let text = |c: &mut Content, x_mm: f64, y_mm: f64, size: f32, s: &[u8]| {
        c.begin_text();
        c.set_font(Name(b"F1"), size);
        c.next_line((x_mm * PT_PER_MM) as f32, ((h - y_mm) * PT_PER_MM) as f32);
        c.show(Str(s));
        c.end_text();
    };
    text(&mut c, bx + SCALE_BAR_MM + 2.0, base + 1.0, 7.0, b"10 mm");
    let note = format!(
        "{} - print at 100 % (actual size, no scaling): the bar is {} mm. Solid: cut; dash-dot: mountain; dashed: valley.",
        title, SCALE_BAR_MM
    );
    text(&mut c, bx + SCALE_BAR_MM + 12.0, base + 1.0, 7.0, &ascii(&note));
    pdf.stream(content_id, &c.finish());
    pdf.finish()
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::export::test_layouts::cards;

    /// The numbers before operator `op` in the PDF's content stream as lopdf reads it, one
    /// list per occurrence.
    fn ops(bytes: &[u8], op: &str) -> Vec<Vec<f64>> {
        let (_, all) = crate::export::test_layouts::read_pdf(bytes);
        all.into_iter().filter(|(o, _)| o == op).map(|(_, n)| n).collect()
    }

    #[test]
    fn the_page_is_the_sheet_and_the_scale_bar_is_ten_millimetres() {
        for (name, l) in cards() {
            let bytes = pdf(&l, "a card – with a dash");
            let text = String::from_utf8_lossy(&bytes);
            assert!(text.starts_with("%PDF-"), "{name}");
            // The page: the sheet in points.
            let (v, _) = crate::export::test_layouts::read_pdf(&bytes);
            assert!((v[2] / PT_PER_MM - l.sheet.width_mm).abs() < 0.01, "{name}: {v:?}");
            assert!((v[3] / PT_PER_MM - l.sheet.height_mm).abs() < 0.01, "{name}: {v:?}");
            // Drawing in mm: one transform of PT_PER_MM, y flipped; no colour layer.
            assert!(!text.contains("/Colour"));
            let cm = ops(&bytes, "cm");
            assert_eq!(cm.len(), 1, "{name}");
            assert!((cm[0][0] - PT_PER_MM).abs() < 1e-4 && (cm[0][3] + PT_PER_MM).abs() < 1e-4);
            // The scale bar: a horizontal line of exactly 10 mm (the first of the three strokes
            // drawn last before the text).
            let (m, li) = (ops(&bytes, "m"), ops(&bytes, "l"));
            let (a, b) = (&m[m.len() - 3], &li[li.len() - 3]);
            assert!(
                (b[0] - a[0] - SCALE_BAR_MM).abs() < 1e-4 && (b[1] - a[1]).abs() < 1e-6,
                "{a:?} {b:?}"
            );
            // Every cut segment (straight runs as one) and fold is drawn: one line-to per
            // segment.
            let cuts = crate::export::lines::sheet_lines(&l).cuts;
            let segs: usize = cuts.iter().map(|c| c.len() - 1).sum::<usize>()
                + l.mountains.len()
                + l.valleys.len()
                + 3;
            assert_eq!(li.len(), segs, "{name}");
            assert!(text.contains("print at 100 %"));
            assert!(text.contains("a card ? with a dash"), "non-ASCII replaced");
        }
    }

    #[test]
    fn the_colour_layer_is_the_png_beneath_the_lines() {
        let files =
            [crate::InputFile { name: "c.glb".into(), bytes: crate::sample::coloured_glb() }];
        let o = crate::Options { resolution: 48, ..Default::default() };
        let card = crate::generate(&files, &o).unwrap();
        let img = crate::colour::image(&card.layout, card.colours.as_ref().unwrap(), 300.0);
        let (w, h, indexed, palette, idat) = png_parts(&img.png).expect("our PNG");
        assert_eq!((w as usize, h as usize, indexed), (img.width, img.height, true));
        assert!(!palette.is_empty() && !idat.is_empty());
        let bytes = pdf_coloured(&card.layout, "c", Some(&img));
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("/Subtype /Image") && text.contains("/Predictor 15"));
        assert!(text.contains(&format!("/Width {w}")) && text.contains(&format!("/Height {h}")));
        // Drawn first (beneath the lines), placed on its rectangle in points.
        let (_, all) = crate::export::test_layouts::read_pdf(&bytes);
        let before = &all[..all.iter().position(|(o, _)| o == "Do").expect("the image drawn")];
        let cm: Vec<&Vec<f64>> = before.iter().filter(|(o, _)| o == "cm").map(|(_, n)| n).collect();
        let content = text.split("/Colour Do").next().unwrap();
        let r = img.rect_mm;
        let want = [(r[2] - r[0]) * PT_PER_MM, (r[3] - r[1]) * PT_PER_MM, r[0] * PT_PER_MM];
        let got = cm.last().unwrap();
        assert!((got[0] - want[0]).abs() < 0.01 && (got[3] - want[1]).abs() < 0.01);
        assert!((got[4] - want[2]).abs() < 0.01, "{got:?} {want:?}");
        assert!(!content.contains(" re\n"), "no line before the colour layer");
    }
}
