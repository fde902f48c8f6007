//! The layout as a PDF at exact scale: one page the size of the sheet, vector lines in the
//! print style (solid cuts, dash-dot mountains, dashed valleys, 0.25 mm), the title, a 10 mm
//! scale bar and a note to print at 100 % ("actual size"). Written with `pdf-writer`,
//! uncompressed (a card's lines are a few hundred kilobytes at most).

use super::card_rect_mm;
use super::svg::{PRINT_MOUNTAIN_DASH, PRINT_VALLEY_DASH, PRINT_WIDTH_MM};
use crate::layout::Layout;
use pdf_writer::{Content, Name, Pdf, Rect, Ref, Str};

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
        p.resources().fonts().pair(Name(b"F1"), font);
    }
    pdf.type1_font(font).base_font(Name(b"Helvetica"));

    let mut c = Content::new();
    // Lines in sheet millimetres, y down, as the SVG: scale by points per mm, flip y.
    c.save_state();
    let k = PT_PER_MM as f32;
    c.transform([k, 0.0, 0.0, -k, 0.0, (h * PT_PER_MM) as f32]);
    c.set_line_width(PRINT_WIDTH_MM as f32);
    c.set_stroke_rgb(0.0, 0.0, 0.0);
    let (x0, y0, x1, y1) = card_rect_mm(layout);
    c.rect(x0 as f32, y0 as f32, (x1 - x0) as f32, (y1 - y0) as f32).stroke();
    for line in layout.cuts.iter().filter(|l| l.len() >= 2) {
        let p = sheet.to_mm(line[0]);
        c.move_to(p[0] as f32, p[1] as f32);
        for q in &line[1..] {
            let q = sheet.to_mm(*q);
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

    /// The numbers before operator `op` in the content stream, one list per occurrence.
    fn ops(text: &str, op: &str) -> Vec<Vec<f64>> {
        let mut out = Vec::new();
        let mut nums: Vec<f64> = Vec::new();
        for tok in text.split_whitespace() {
            match tok.parse::<f64>() {
                Ok(v) => nums.push(v),
                Err(_) => {
                    if tok == op {
                        out.push(nums.clone());
                    }
                    nums.clear();
                }
            }
        }
        out
    }

    #[test]
    fn the_page_is_the_sheet_and_the_scale_bar_is_ten_millimetres() {
        for (name, l) in cards() {
            let bytes = pdf(&l, "a card – with a dash");
            let text = String::from_utf8_lossy(&bytes);
            assert!(text.starts_with("%PDF-"), "{name}");
            // The page: the sheet in points.
            let mb = text.split("/MediaBox [").nth(1).expect("a media box");
            let v: Vec<f64> = mb
                .split(']')
                .next()
                .unwrap()
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            assert!((v[2] / PT_PER_MM - l.sheet.width_mm).abs() < 0.01, "{name}: {v:?}");
            assert!((v[3] / PT_PER_MM - l.sheet.height_mm).abs() < 0.01, "{name}: {v:?}");
            // Drawing in mm: one transform of PT_PER_MM, y flipped.
            let cm = ops(&text, "cm");
            assert_eq!(cm.len(), 1, "{name}");
            assert!((cm[0][0] - PT_PER_MM).abs() < 1e-4 && (cm[0][3] + PT_PER_MM).abs() < 1e-4);
            // The scale bar: a horizontal line of exactly 10 mm (the first of the three strokes
            // drawn last before the text).
            let (m, li) = (ops(&text, "m"), ops(&text, "l"));
            let (a, b) = (&m[m.len() - 3], &li[li.len() - 3]);
            assert!(
                (b[0] - a[0] - SCALE_BAR_MM).abs() < 1e-4 && (b[1] - a[1]).abs() < 1e-6,
                "{a:?} {b:?}"
            );
            // Every cut segment and fold is drawn: one line-to per segment.
            let segs: usize =
                l.cuts.iter().filter(|c| c.len() >= 2).map(|c| c.len() - 1).sum::<usize>()
                    + l.mountains.len()
                    + l.valleys.len()
                    + 3;
            assert_eq!(li.len(), segs, "{name}");
            assert!(text.contains("print at 100 %"));
            assert!(text.contains("a card ? with a dash"), "non-ASCII replaced");
        }
    }
}
