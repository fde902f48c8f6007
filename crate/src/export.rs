//! Exports of a finished layout (DESIGN §6): SVG in three styles and FOLD 1.2 JSON.
//!
//! All output is in millimetres on the sheet ([`SheetFrame::to_mm`]); numbers carry at most
//! three decimals.
//!
//! [`SheetFrame::to_mm`]: crate::layout::SheetFrame::to_mm

use crate::card::{self, EdgeKind, FoldKind};
use crate::layout::Layout;
use crate::options::SvgStyle;
use serde::Serialize;
use std::fmt::Write;

const SVG_NS: &str = "http://www.w3.org/2000/svg";
const INKSCAPE_NS: &str = "http://www.inkscape.org/namespaces/inkscape";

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
///   with `stroke-opacity="0.5"` (90°).
pub fn svg(layout: &Layout, style: SvgStyle, title: &str) -> String {
    let sheet = &layout.sheet;
    let (w, h) = (sheet.width_mm, sheet.height_mm);
    let mut out =
        String::with_capacity(4096 + 64 * (layout.mountains.len() + layout.valleys.len()));
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = write!(out, r#"<svg xmlns="{SVG_NS}""#);
    if style != SvgStyle::Simulator {
        let _ = write!(out, r#" xmlns:inkscape="{INKSCAPE_NS}""#);
    }
    let _ = writeln!(
        out,
        r#" version="1.1" width="{w}mm" height="{h}mm" viewBox="0 0 {w} {h}">"#,
        w = num(w),
        h = num(h)
    );
    if style == SvgStyle::Simulator {
        simulator_body(&mut out, layout);
    } else {
        let _ = writeln!(out, "<title>{}</title>", xml_escape(title));
        let [outline, cut, mountain, valley] = strokes(style);
        let (x0, y0, x1, y1) = card_rect_mm(layout);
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
        for c in layout.cuts.iter().filter(|c| c.len() >= 2) {
            out.push_str(r#"<polyline points=""#);
            for (k, p) in c.iter().enumerate() {
                let p = sheet.to_mm(*p);
                let _ = write!(out, "{}{},{}", if k > 0 { " " } else { "" }, num(p[0]), num(p[1]));
            }
            out.push_str("\"/>\n");
        }
        out.push_str("</g>\n");
        for (id, stroke, segs) in
            [("mountain", &mountain, &layout.mountains), ("valley", &valley, &layout.valleys)]
        {
            open_layer(&mut out, id, stroke);
            for s in segs {
                line(&mut out, sheet.to_mm(s[0]), sheet.to_mm(s[1]), "");
            }
            out.push_str("</g>\n");
        }
        if style == SvgStyle::Print {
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

/// The flat `<line>` list Origami Simulator reads.
fn simulator_body(out: &mut String, layout: &Layout) {
    let sheet = &layout.sheet;
    let (x0, y0, x1, y1) = card_rect_mm(layout);
    let border = r##" stroke="#000" stroke-width="0.2""##;
    for (a, b) in
        [([x0, y0], [x1, y0]), ([x1, y0], [x1, y1]), ([x1, y1], [x0, y1]), ([x0, y1], [x0, y0])]
    {
        line(out, a, b, border);
    }
    let mountain = r##" stroke="#f00" stroke-opacity="0.5" stroke-width="0.2""##;
    for s in &layout.mountains {
        line(out, sheet.to_mm(s[0]), sheet.to_mm(s[1]), mountain);
    }
    let valley = r##" stroke="#00f" stroke-opacity="0.5" stroke-width="0.2""##;
    for s in &layout.valleys {
        line(out, sheet.to_mm(s[0]), sheet.to_mm(s[1]), valley);
    }
    let cut = r##" stroke="#0f0" stroke-width="0.2""##;
    for c in &layout.cuts {
        for s in c.windows(2) {
            line(out, sheet.to_mm(s[0]), sheet.to_mm(s[1]), cut);
        }
    }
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

/// The card's outer edge on the sheet, mm: (left, top, right, bottom).
fn card_rect_mm(layout: &Layout) -> (f64, f64, f64, f64) {
    let (lo, hi) = layout.bounds();
    let (a, b) = (layout.sheet.to_mm(lo), layout.sheet.to_mm(hi));
    (a[0].min(b[0]), a[1].min(b[1]), a[0].max(b[0]), a[1].max(b[1]))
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

/// A number with at most three decimals, without trailing zeros (and never "-0").
fn num(v: f64) -> String {
    let r = round3(v);
    if r == 0.0 {
        return "0".into();
    }
    let s = format!("{r:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// Rounds to three decimals; non-finite values become 0 and −0 becomes 0.
fn round3(v: f64) -> f64 {
    if !v.is_finite() {
        return 0.0;
    }
    (v * 1000.0).round() / 1000.0 + 0.0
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

// ---------------------------------------------------------------------------------------------
// FOLD

/// The crease-pattern graph of a layout: one vertex per lattice vertex and side of the cuts
/// around it (those on a face's outline), one edge per outline segment and side, one face
/// per patch (or per layout face of a patch with holes).
/// Kept compact (`u32` ids, one byte per assignment): at N = 512 it has a million edges.
#[derive(Debug, Default)]
struct Graph {
    coords: Vec<[f64; 2]>,
    coords3d: Vec<[f64; 3]>,
    /// (u, v): the first face of `edges_faces` runs from u to v (it lies to the left).
    edges: Vec<[u32; 2]>,
    /// The faces of each edge, the second `NO_FACE` for an edge with one face.
    edges_faces: Vec<[u32; 2]>,
    /// FOLD's assignment letter of each edge: B, F, M, V or C.
    assignment: Vec<u8>,
    /// Vertices of each face, counter-clockwise: a patch's outline, or a layout face's corners.
    faces: Vec<Vec<u32>>,
}

const NO_FACE: u32 = u32::MAX;

struct UnionFind(Vec<u32>);

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind((0..n as u32).collect())
    }
    fn find(&mut self, a: usize) -> usize {
        let mut a = a as u32;
        while self.0[a as usize] != a {
            self.0[a as usize] = self.0[self.0[a as usize] as usize];
            a = self.0[a as usize];
        }
        a as usize
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb)] = ra.min(rb) as u32;
        }
    }
}

// Face corners, in the order of `Face::corners`.
const BL: usize = 0;
const BR: usize = 1;
const FR: usize = 2;
const FL: usize = 3;

fn graph(layout: &Layout) -> Graph {
    let dims = layout.dims;
    let (nx, rows, m0, m1) = (dims.nx, dims.rows(), dims.m_min(), dims.m_end());
    let nf = nx * rows;
    let mut g = Graph::default();
    if nf == 0 || layout.faces.len() != nf {
        return g;
    }
    let fid = |i: usize, m: i32| i * rows + (m - m0) as usize;
    let q = |i: usize, m: i32| layout.faces[fid(i, m)].q;

    // Corner slots (4 per face) joined across every edge that is not a cut.
    let mut uf = UnionFind::new(4 * nf);
    for i in 0..nx {
        for m in m0..m1 - 1 {
            if card::row_edge(q(i, m), q(i, m + 1)) != EdgeKind::Cut {
                let (b, f) = (fid(i, m), fid(i, m + 1));
                uf.union(4 * b + FL, 4 * f + BL);
                uf.union(4 * b + FR, 4 * f + BR);
            }
        }
    }
    for m in m0..m1 {
        for i in 0..nx.saturating_sub(1) {
            if card::column_edge(q(i, m), q(i + 1, m)) != EdgeKind::Cut {
                let (l, r) = (fid(i, m), fid(i + 1, m));
                uf.union(4 * l + BR, 4 * r + BL);
                uf.union(4 * l + FR, 4 * r + FL);
            }
        }
    }

    // Faces cut out by an edit have no paper: no FOLD face, and their sides are boundary.
    let present = |f: usize| layout.faces[f].q != card::HOLE;
    // The face across side k of face f (sides in corner order: back, right, front, left).
    let across = |f: usize, k: usize| -> Option<usize> {
        let (i, m) = (f / rows, (f % rows) as i32 + m0);
        let (ni, nm) = match k {
            0 => (i, m - 1),
            1 => (i + 1, m),
            2 => (i, m + 1),
            _ => (i.wrapping_sub(1), m),
        };
        (ni < nx && nm >= m0 && nm < m1).then(|| fid(ni, nm)).filter(|&g| present(g))
    };
    // A side is on its patch's boundary unless a flat join (same plane) continues the patch.
    let boundary = |f: usize, k: usize| -> bool {
        let Some(g) = across(f, k) else { return true };
        let (a, b) = (layout.faces[f].q, layout.faces[g].q);
        let kind = match k {
            0 => card::row_edge(b, a),
            1 => card::column_edge(a, b),
            2 => card::row_edge(a, b),
            _ => card::column_edge(b, a),
        };
        kind != EdgeKind::Flat
    };
    // Each patch becomes one polygon, traced along its boundary sides (face on the left),
    // when that boundary is one loop through distinct vertices; a patch with holes (or one
    // touching itself at a corner) keeps one quadrilateral per layout face. Interior lattice
    // vertices and the flat joins between them are then not written: at N = 512 that is most
    // of the file.
    let np = layout.patches.len();
    let mut loops = vec![0u32; np];
    let mut seen = vec![false; 4 * nf];
    let mut traced: Vec<Vec<(u32, u8)>> = vec![Vec::new(); np];
    for f in (0..nf).filter(|&f| present(f)) {
        let p = layout.faces[f].patch as usize;
        for k in 0..4 {
            if !boundary(f, k) || seen[4 * f + k] || p >= np {
                continue;
            }
            loops[p] = loops[p].saturating_add(1);
            let mut side = (f, k);
            let mut cycle = Vec::new();
            let closed = loop {
                seen[4 * side.0 + side.1] = true;
                cycle.push((side.0 as u32, side.1 as u8));
                // The next boundary side: turn around the end corner through the patch.
                let (mut h, mut c) = (side.0, (side.1 + 1) % 4);
                let mut turns = 0;
                while !boundary(h, c) && turns < 4 {
                    let Some(g) = across(h, c) else { break };
                    (h, c) = (g, (c + 3) % 4);
                    turns += 1;
                }
                if turns == 4 || cycle.len() > 4 * nf {
                    break false;
                }
                side = (h, c);
                if side == (f, k) {
                    break true;
                }
                if seen[4 * side.0 + side.1] {
                    break false;
                }
            };
            if !closed {
                loops[p] = u32::MAX;
            }
            if loops[p] == 1 {
                traced[p] = cycle;
            }
        }
    }
    let class = |uf: &mut UnionFind, f: usize, c: usize| uf.find(4 * f + c) as u32;
    let mut polygon = vec![false; np];
    for p in 0..np {
        if loops[p] == 1 {
            let mut classes: Vec<u32> =
                traced[p].iter().map(|&(f, k)| class(&mut uf, f as usize, k as usize)).collect();
            let n = classes.len();
            classes.sort_unstable();
            classes.dedup();
            polygon[p] = classes.len() == n && n >= 3;
        }
    }
    let merged = |f: usize| polygon.get(layout.faces[f].patch as usize).copied().unwrap_or(false);

    // FOLD faces (as corner-slot classes for now), in the order of their first layout face.
    let mut fold_face = vec![NO_FACE; nf];
    let mut poly_id = vec![NO_FACE; np];
    let mut faces: Vec<Vec<u32>> = Vec::new();
    for f in (0..nf).filter(|&f| present(f)) {
        let p = layout.faces[f].patch as usize;
        if merged(f) {
            if poly_id[p] == NO_FACE {
                poly_id[p] = faces.len() as u32;
                faces.push(
                    traced[p]
                        .iter()
                        .map(|&(h, k)| class(&mut uf, h as usize, k as usize))
                        .collect(),
                );
            }
            fold_face[f] = poly_id[p];
        } else {
            fold_face[f] = faces.len() as u32;
            faces.push((0..4).map(|c| class(&mut uf, f, c)).collect());
        }
    }
    let mut used = vec![false; 4 * nf];
    for &c in faces.iter().flatten() {
        used[c as usize] = true;
    }

    // One FOLD vertex per class that a face uses, numbered lattice vertex by lattice vertex.
    let sheet = &layout.sheet;
    let mut vid = vec![u32::MAX; 4 * nf];
    for i in 0..=nx {
        for m in m0..=m1 {
            let around = [
                (i.checked_sub(1), m - 1, FR),
                (Some(i), m - 1, FL),
                (i.checked_sub(1), m, BR),
                (Some(i), m, BL),
            ];
            for (fi, fm, corner) in around {
                let Some(fi) = fi else { continue };
                if fi >= nx || fm < m0 || fm >= m1 {
                    continue;
                }
                let f = fid(fi, fm);
                if !present(f) {
                    continue;
                }
                let r = uf.find(4 * f + corner);
                if used[r] && vid[r] == u32::MAX {
                    vid[r] = g.coords.len() as u32;
                    let face = &layout.faces[f];
                    let p = sheet.to_mm(face.corners[corner]);
                    g.coords.push([round3(p[0]), round3(p[1])]);
                    let p3 = face.corners3d[corner].map(|c| round3(c * sheet.mm_per_cell));
                    g.coords3d.push(p3);
                }
            }
        }
    }
    g.faces = faces.into_iter().map(|f| f.into_iter().map(|c| vid[c as usize]).collect()).collect();
    let mut v = |f: usize, c: usize| vid[uf.find(4 * f + c)];
    let present = |f: &usize| present(*f);

    // Edges. A face runs BL → BR → FR → FL, so for each side the face lies to the left of
    // (from, to) in that order.
    let n_edges = 2 * nf + nx + rows;
    g.edges.reserve(n_edges);
    g.edges_faces.reserve(n_edges);
    g.assignment.reserve(n_edges);
    let push = |g: &mut Graph, uv: [u32; 2], faces: &[usize], kind: Option<EdgeKind>| {
        let second = faces.get(1).map_or(NO_FACE, |&f| fold_face[f]);
        g.edges.push(uv);
        g.edges_faces.push([fold_face[faces[0]], second]);
        g.assignment.push(match kind {
            None => b'B',
            Some(EdgeKind::Flat) => b'F',
            Some(EdgeKind::Fold(FoldKind::Mountain)) => b'M',
            Some(EdgeKind::Fold(FoldKind::Valley)) => b'V',
            Some(EdgeKind::Cut) => b'C',
        });
    };
    // One lattice segment between face `a` (its side a0 → a1) and face `z` (side z0 → z1),
    // either of them missing at the paper's edge; `kind` classifies the edge from a to z.
    let mut segment = |g: &mut Graph,
                       a: Option<usize>,
                       z: Option<usize>,
                       kind: fn(i32, i32) -> EdgeKind,
                       (a0, a1): (usize, usize),
                       (z0, z1): (usize, usize)| match (a, z) {
        (None, Some(z)) => push(g, [v(z, z0), v(z, z1)], &[z], None),
        (Some(a), None) => push(g, [v(a, a0), v(a, a1)], &[a], None),
        (Some(a), Some(z)) => match kind(layout.faces[a].q, layout.faces[z].q) {
            // Inside a patch written as one polygon there is no edge.
            EdgeKind::Flat if merged(a) => {}
            EdgeKind::Cut => {
                push(g, [v(a, a0), v(a, a1)], &[a], Some(EdgeKind::Cut));
                push(g, [v(z, z0), v(z, z1)], &[z], Some(EdgeKind::Cut));
            }
            k => push(g, [v(a, a0), v(a, a1)], &[a, z], Some(k)),
        },
        (None, None) => {}
    };
    // Row lines s = m, between faces (i, m − 1) behind and (i, m) in front.
    for i in 0..nx {
        for m in m0..=m1 {
            let back = (m > m0).then(|| fid(i, m - 1)).filter(present);
            let front = (m < m1).then(|| fid(i, m)).filter(present);
            segment(&mut g, back, front, card::row_edge, (FR, FL), (BL, BR));
        }
    }
    // Column lines x = i, between faces (i − 1, m) on the left and (i, m) on the right.
    for m in m0..m1 {
        for i in 0..=nx {
            let left = (i > 0).then(|| fid(i - 1, m)).filter(present);
            let right = (i < nx).then(|| fid(i, m)).filter(present);
            segment(&mut g, left, right, card::column_edge, (BR, FR), (FL, BL));
        }
    }
    g
}

#[derive(Serialize)]
struct FoldFile<'a> {
    file_spec: f64,
    file_creator: &'a str,
    file_title: &'a str,
    file_classes: [&'a str; 1],
    frame_title: &'a str,
    frame_classes: [&'a str; 1],
    frame_attributes: [&'a str; 4],
    frame_unit: &'a str,
    vertices_coords: &'a [[f64; 2]],
    edges_vertices: &'a [[u32; 2]],
    edges_faces: EdgesFaces<'a>,
    edges_assignment: Assignments<'a>,
    #[serde(rename = "edges_foldAngle")]
    edges_fold_angle: FoldAngles<'a>,
    faces_vertices: &'a [Vec<u32>],
    file_frames: [FoldedFrame<'a>; 1],
}

#[derive(Serialize)]
struct FoldedFrame<'a> {
    frame_title: &'a str,
    frame_classes: [&'a str; 1],
    frame_attributes: [&'a str; 4],
    frame_parent: u32,
    frame_inherit: bool,
    vertices_coords: &'a [[f64; 3]],
}

/// `edges_faces` written from the compact pairs: `[f]` or `[f, g]`.
struct EdgesFaces<'a>(&'a [[u32; 2]]);
/// `edges_assignment` written from the letters.
struct Assignments<'a>(&'a [u8]);
/// `edges_foldAngle` from the letters: FOLD counts valleys positive.
struct FoldAngles<'a>(&'a [u8]);

impl Serialize for EdgesFaces<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for f in self.0 {
            if f[1] == NO_FACE {
                seq.serialize_element(&f[..1])?;
            } else {
                seq.serialize_element(f)?;
            }
        }
        seq.end()
    }
}

impl Serialize for Assignments<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|&a| match a {
            b'B' => "B",
            b'F' => "F",
            b'M' => "M",
            b'V' => "V",
            _ => "C",
        }))
    }
}

impl Serialize for FoldAngles<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|&a| match a {
            b'M' => -90.0,
            b'V' => 90.0,
            _ => 0.0f64,
        }))
    }
}

/// Length of a coordinate as serde_json writes it: coordinates are rounded to three
/// decimals, so `-123.4` or `7.0` (digits, a point, one to three decimals).
fn json_coord_len(v: f64) -> usize {
    let k = (v.abs() * 1000.0).round() as u64;
    let (int, frac) = (k / 1000, k % 1000);
    let decimals = match frac {
        0 => 1,
        f if f % 100 == 0 => 1,
        f if f % 10 == 0 => 2,
        _ => 3,
    };
    (v < 0.0) as usize + digits(int) + 1 + decimals
}

fn digits(mut n: u64) -> usize {
    let mut d = 1;
    while n >= 10 {
        n /= 10;
        d += 1;
    }
    d
}

/// The size of the FOLD text of `g` (exact up to the few header fields, which get slack),
/// so that it is written into one allocation instead of a buffer that doubles: at N = 512
/// the text is tens of MB.
fn fold_len(g: &Graph, title: &str) -> usize {
    let list = |n: usize| n.saturating_sub(1) + 2;
    let ids = |v: &[u32]| v.iter().map(|&x| digits(x as u64)).sum::<usize>();
    let v2: usize = g.coords.iter().map(|p| json_coord_len(p[0]) + json_coord_len(p[1]) + 3).sum();
    let v3: usize =
        g.coords3d.iter().map(|p| p.iter().map(|&c| json_coord_len(c)).sum::<usize>() + 4).sum();
    let ev: usize = g.edges.iter().map(|e| ids(e) + 3).sum();
    let ef: usize = g
        .edges_faces
        .iter()
        .map(|f| if f[1] == NO_FACE { ids(&f[..1]) + 2 } else { ids(f) + 3 })
        .sum();
    let ea = 3 * g.assignment.len();
    let angles: usize = g
        .assignment
        .iter()
        .map(|a| match a {
            b'M' => 5,
            b'V' => 4,
            _ => 3,
        })
        .sum();
    let fv: usize = g.faces.iter().map(|f| ids(f) + f.len() + 1).sum();
    let n = g.edges.len();
    1024 + 6 * title.len()
        + list(g.coords.len())
        + v2
        + list(g.coords3d.len())
        + v3
        + 4 * list(n)
        + ev
        + ef
        + ea
        + angles
        + list(g.faces.len())
        + fv
}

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
    out.fold = fold(layout, title).len();
    let m = crate::fold::folded_mesh(layout);
    out.mesh = 4 * (m.positions.len() + m.indices.len() + m.lines.len())
        + m.orientation.len()
        + 4 * m.patch.len()
        + m.line_kind.len();
    out
}

/// The layout as FOLD 1.2 JSON.
///
/// Frame 0 is the crease pattern in sheet millimetres (the coordinates of the SVG, y down).
/// Vertices are split along cuts: around each lattice vertex, the faces joined through
/// non-cut edges share one vertex, so the sides of a cut can separate. Each patch is one
/// face, the polygon of its outline through every lattice vertex on it (so neighbouring
/// faces share their vertices and edges); a patch with a hole, or touching itself at a
/// corner, is written as one quadrilateral per layout face instead (back-left, back-right,
/// front-right, front-left). Faces run counter-clockwise (positive signed area) in these
/// coordinates read as FOLD reads them, x right and y up, with the normals on the pop-up
/// side. Lattice vertices inside a polygon are not written. Edges: `B` the paper's edge (the
/// card's outline and cut-outs), `M`/`V` folds (`edges_foldAngle` −90/+90: FOLD counts
/// valleys positive), `F` joins between the quadrilaterals of one patch, `C` each side of a
/// cut (two edges, one per side); `edges_faces` lists the face on the left of
/// `edges_vertices` first.
/// Frame 1 (`foldedForm`, inheriting the rest) has the 3D vertices of the card opened to 90°,
/// in mm, in the card frame (DESIGN §1). Both frames are the card's mirror image when read in
/// a right-handed frame, consistently, so the assignments and fold angles hold in both.
pub fn fold(layout: &Layout, title: &str) -> String {
    let g = graph(layout);
    let cuts = if g.assignment.contains(&b'C') { "cuts" } else { "noCuts" };
    let file = FoldFile {
        file_spec: 1.2,
        file_creator: "popup",
        file_title: title,
        file_classes: ["singleModel"],
        frame_title: "crease pattern",
        frame_classes: ["creasePattern"],
        frame_attributes: ["2D", "manifold", "orientable", cuts],
        frame_unit: "mm",
        vertices_coords: &g.coords,
        edges_vertices: &g.edges,
        edges_faces: EdgesFaces(&g.edges_faces),
        edges_assignment: Assignments(&g.assignment),
        edges_fold_angle: FoldAngles(&g.assignment),
        faces_vertices: &g.faces,
        file_frames: [FoldedFrame {
            frame_title: "folded at 90°",
            frame_classes: ["foldedForm"],
            frame_attributes: ["3D", "manifold", "orientable", cuts],
            frame_parent: 0,
            frame_inherit: true,
            vertices_coords: &g.coords3d,
        }],
    };
    let mut out = Vec::with_capacity(fold_len(&g, title) + 1);
    if serde_json::to_writer(&mut out, &file).is_err() {
        return String::from("{}\n");
    }
    out.push(b'\n');
    // serde_json writes UTF-8 only.
    String::from_utf8(out).unwrap_or_else(|_| String::from("{}\n"))
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::card::{Depths, GridDims};
    use crate::layout::{Face, Patch, SheetFrame, Vertices};
    use serde_json::Value;
    use std::collections::{HashMap, HashSet};

    // ---- test layouts ------------------------------------------------------------------

    /// A layout of `d` built by hand (what `layout::build` does, without merging segments):
    /// unit cut and fold segments, patches by union over flat edges, the card centred on an
    /// A4 sheet with a 10 mm margin. `jitter` moves the inner lattice vertices as refinement
    /// would (along X only on fold lines).
    fn layout_of(d: &Depths, jitter: bool) -> Layout {
        let dims = d.dims;
        let (nx, rows, m0, m1) = (dims.nx, dims.rows(), dims.m_min(), dims.m_end());
        let mut v = Vertices::lattice(dims);
        if jitter {
            let is_fold = |k: EdgeKind| matches!(k, EdgeKind::Fold(_));
            for i in 1..nx {
                for m in m0 + 1..m1 {
                    let on_fold = is_fold(card::row_edge(d.get(i - 1, m - 1), d.get(i - 1, m)))
                        || is_fold(card::row_edge(d.get(i, m - 1), d.get(i, m)));
                    let h = (i as i64 * 7919 + m as i64 * 104_729).rem_euclid(1000) as f64;
                    let dx = (h / 1000.0 - 0.5) * 0.4;
                    let ds = if on_fold { 0.0 } else { ((h * 7.0) % 1000.0 / 1000.0 - 0.5) * 0.4 };
                    let k = v.index(i, m);
                    v.pos[k] = [i as f64 + dx, m as f64 + ds];
                }
            }
        }
        let fid = |i: usize, m: i32| i * rows + (m - m0) as usize;
        let mut uf = UnionFind::new(nx * rows);
        for i in 0..nx {
            for m in m0..m1 {
                if m + 1 < m1 && card::row_edge(d.get(i, m), d.get(i, m + 1)) == EdgeKind::Flat {
                    uf.union(fid(i, m), fid(i, m + 1));
                }
                if i + 1 < nx && card::column_edge(d.get(i, m), d.get(i + 1, m)) == EdgeKind::Flat {
                    uf.union(fid(i, m), fid(i + 1, m));
                }
            }
        }
        let mut patch_of_root = HashMap::new();
        let mut faces = Vec::new();
        let mut patches: Vec<Patch> = Vec::new();
        for i in 0..nx {
            for m in m0..m1 {
                let q = d.get(i, m);
                let root = uf.find(fid(i, m));
                let patch = *patch_of_root.entry(root).or_insert_with(|| {
                    let (orientation, plane) = card::plane(m, q);
                    patches.push(Patch { orientation, plane, faces: vec![], outline: vec![] });
                    patches.len() as u32 - 1
                });
                patches[patch as usize].faces.push(faces.len() as u32);
                let corners = [v.get(i, m), v.get(i + 1, m), v.get(i + 1, m + 1), v.get(i, m + 1)];
                let corners3d = corners.map(|p| card::lift(m, q, p[0], p[1]));
                faces.push(Face { col: i as u32, row: m, q, patch, corners, corners3d });
            }
        }
        let (mut cuts, mut mountains, mut valleys) = (vec![], vec![], vec![]);
        let mut add = |kind: EdgeKind, a: [f64; 2], b: [f64; 2]| match kind {
            EdgeKind::Cut => cuts.push(vec![a, b]),
            EdgeKind::Fold(FoldKind::Mountain) => mountains.push([a, b]),
            EdgeKind::Fold(FoldKind::Valley) => valleys.push([a, b]),
            EdgeKind::Flat => {}
        };
        for i in 0..nx {
            for m in m0..m1 {
                if m + 1 < m1 {
                    add(
                        card::row_edge(d.get(i, m), d.get(i, m + 1)),
                        v.get(i, m + 1),
                        v.get(i + 1, m + 1),
                    );
                }
                if i + 1 < nx {
                    add(
                        card::column_edge(d.get(i, m), d.get(i + 1, m)),
                        v.get(i + 1, m),
                        v.get(i + 1, m + 1),
                    );
                }
            }
        }
        let (w, h, margin) = (210.0, 297.0, 10.0);
        let mpc = ((w - 2.0 * margin) / nx as f64).min((h - 2.0 * margin) / rows as f64);
        let sheet = SheetFrame {
            width_mm: w,
            height_mm: h,
            mm_per_cell: mpc,
            origin_mm: [
                (w - nx as f64 * mpc) / 2.0,
                (h - rows as f64 * mpc) / 2.0 - m0 as f64 * mpc,
            ],
        };
        let ground = faces[fid(0, m1 - 1)].patch;
        let backdrop = faces[fid(0, m0)].patch;
        Layout { dims, faces, patches, ground, backdrop, cuts, mountains, valleys, sheet }
    }

    /// Ground and backdrop only.
    fn flat_depths(nx: usize, ny: usize, nz: usize) -> Depths {
        let dims = GridDims { nx, ny, nz };
        let mut d = Depths::new(dims, 0);
        for i in 0..nx {
            for m in d.rows() {
                d.set(i, m, card::q_min(m));
            }
        }
        d
    }

    /// A box 2 columns wide, 1 cell deep and 2 high standing against the backdrop.
    fn box_against() -> Depths {
        let mut d = flat_depths(4, 3, 3);
        for i in 1..3 {
            for (m, q) in [(-2, 4), (-1, 3), (0, 1)] {
                d.set(i, m, q);
            }
        }
        d
    }

    /// A box 3 columns wide and 1 high at y ∈ [1, 2], its top bridging back to the backdrop.
    fn box_away() -> Depths {
        let mut d = flat_depths(5, 4, 3);
        for i in 1..4 {
            for (m, q) in [(-1, 2), (0, 2), (1, 1)] {
                d.set(i, m, q);
            }
        }
        d
    }

    /// Any depths within the candidates of each row (not necessarily realizable).
    fn random_depths(seed: u64) -> Depths {
        let dims = GridDims { nx: 6, ny: 5, nz: 4 };
        let mut d = Depths::new(dims, 0);
        let mut s =
            seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        for i in 0..dims.nx {
            for m in d.rows() {
                s = s
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                let (lo, hi) = (card::q_min(m), dims.q_max(m));
                d.set(i, m, lo + ((s >> 33) % (hi - lo + 1) as u64) as i32);
            }
        }
        d
    }

    /// The layout of `d` by the real builder, after 20 smoothing passes.
    fn built(d: &Depths) -> Layout {
        crate::layout::build(d, &crate::refine::refine(d, 20), [210.0, 297.0], 10.0)
    }

    fn cards() -> Vec<(&'static str, Layout)> {
        vec![
            ("flat", layout_of(&flat_depths(4, 3, 3), false)),
            ("box against backdrop", layout_of(&box_against(), false)),
            ("box away from backdrop", layout_of(&box_away(), true)),
            ("built box away from backdrop", built(&box_away())),
            ("built random", built(&random_depths(3))),
        ]
    }

    // ---- SVG ---------------------------------------------------------------------------

    fn parse(text: &str) -> roxmltree::Document<'_> {
        roxmltree::Document::parse(text).unwrap_or_else(|e| panic!("not well-formed: {e}\n{text}"))
    }

    fn f(n: roxmltree::Node, a: &str) -> f64 {
        n.attribute(a).unwrap_or_else(|| panic!("no {a}")).parse().unwrap()
    }

    fn check_numbers(text: &str) {
        let doc = parse(text);
        for n in doc.descendants().filter(|n| n.is_element()) {
            for a in n.attributes() {
                for tok in a.value().split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
                {
                    if let Some((_, frac)) = tok.split_once('.') {
                        assert!(frac.len() <= 3, "{} = {}", a.name(), a.value());
                    }
                }
            }
        }
    }

    fn group<'a, 'i>(doc: &'a roxmltree::Document<'i>, id: &str) -> roxmltree::Node<'a, 'i> {
        doc.descendants()
            .find(|n| n.has_tag_name("g") && n.attribute("id") == Some(id))
            .unwrap_or_else(|| panic!("no layer {id}"))
    }

    fn children<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Vec<roxmltree::Node<'a, 'i>> {
        n.children().filter(|c| c.has_tag_name(tag)).collect()
    }

    #[test]
    fn svg_root_is_the_sheet_in_millimetres() {
        for (name, l) in cards() {
            for style in SvgStyle::ALL {
                let text = svg(&l, style, "card");
                let doc = parse(&text);
                let root = doc.root_element();
                assert!(root.has_tag_name((SVG_NS, "svg")), "{name}");
                assert_eq!(
                    root.attribute("width"),
                    Some(format!("{}mm", num(l.sheet.width_mm)).as_str())
                );
                assert_eq!(
                    root.attribute("height"),
                    Some(format!("{}mm", num(l.sheet.height_mm)).as_str())
                );
                assert_eq!(root.attribute("viewBox"), Some("0 0 210 297"));
                assert!(!text.contains("<style") && !text.contains("style="), "{name}: no CSS");
                check_numbers(&text);
            }
        }
    }

    #[test]
    fn print_and_cutter_layers_have_their_strokes_and_all_segments() {
        for (name, l) in cards() {
            for style in [SvgStyle::Print, SvgStyle::Cutter] {
                let text = svg(&l, style, "card");
                let doc = parse(&text);
                let expect: [(&str, &str, Option<&str>); 4] = match style {
                    SvgStyle::Print => [
                        ("outline", "#000000", None),
                        ("cut", "#000000", None),
                        ("mountain", "#000000", Some("4 1.2 0.8 1.2")),
                        ("valley", "#000000", Some("3 1.5")),
                    ],
                    _ => [
                        ("outline", "#ff0000", None),
                        ("cut", "#ff0000", None),
                        ("mountain", "#0000ff", None),
                        ("valley", "#00aa00", None),
                    ],
                };
                let width = if style == SvgStyle::Print { 0.25 } else { 0.1 };
                for (id, colour, dash) in expect {
                    let g = group(&doc, id);
                    assert_eq!(g.attribute((INKSCAPE_NS, "groupmode")), Some("layer"));
                    assert_eq!(g.attribute((INKSCAPE_NS, "label")), Some(id));
                    assert_eq!(g.attribute("stroke"), Some(colour), "{name} {id}");
                    assert_eq!(g.attribute("stroke-dasharray"), dash, "{name} {id}");
                    assert_eq!(g.attribute("fill"), Some("none"));
                    assert_eq!(f(g, "stroke-width"), width);
                    assert_eq!(g.parent(), Some(doc.root_element()));
                }
                let cut = children(group(&doc, "cut"), "polyline");
                assert_eq!(cut.len(), l.cuts.len(), "{name}");
                for (c, pl) in l.cuts.iter().zip(&cut) {
                    let want: Vec<String> = c
                        .iter()
                        .map(|p| l.sheet.to_mm(*p))
                        .map(|p| format!("{},{}", num(p[0]), num(p[1])))
                        .collect();
                    assert_eq!(pl.attribute("points"), Some(want.join(" ").as_str()));
                }
                assert_eq!(
                    children(group(&doc, "mountain"), "line").len(),
                    l.mountains.len(),
                    "{name}"
                );
                assert_eq!(
                    children(group(&doc, "valley"), "line").len(),
                    l.valleys.len(),
                    "{name}"
                );
                for (seg, ln) in l.valleys.iter().zip(children(group(&doc, "valley"), "line")) {
                    let (a, b) = (l.sheet.to_mm(seg[0]), l.sheet.to_mm(seg[1]));
                    assert_eq!(
                        [f(ln, "x1"), f(ln, "y1"), f(ln, "x2"), f(ln, "y2")],
                        [a[0], a[1], b[0], b[1]].map(round3)
                    );
                }
                // The outline is the card's outer edge, not the sheet.
                let r = children(group(&doc, "outline"), "rect")[0];
                let (x0, y0, x1, y1) = card_rect_mm(&l);
                assert_eq!(
                    [f(r, "x"), f(r, "y"), f(r, "width"), f(r, "height")],
                    [x0, y0, x1 - x0, y1 - y0].map(round3)
                );
                let texts = doc.descendants().filter(|n| n.has_tag_name("text")).count();
                if style == SvgStyle::Cutter {
                    assert_eq!(texts, 0, "cutters would cut text");
                    assert!(!text.contains("dasharray"));
                    assert!(!text.contains("legend"));
                } else {
                    assert!(texts >= 5);
                }
            }
        }
    }

    #[test]
    fn print_legend_sits_in_the_margin_with_a_10_mm_scale_bar() {
        let title = "Tom & Jerry's <\"house\">";
        for (name, l) in cards() {
            let text = svg(&l, SvgStyle::Print, title);
            let doc = parse(&text);
            assert_eq!(
                doc.descendants().find(|n| n.has_tag_name("title")).and_then(|n| n.text()),
                Some(title)
            );
            let g = group(&doc, "legend");
            let texts: Vec<_> = children(g, "text");
            assert_eq!(texts[0].text(), Some(title), "{name}");
            let labels: Vec<_> = texts.iter().filter_map(|t| t.text()).collect();
            for want in ["cut", "mountain", "valley", "10 mm"] {
                assert!(labels.contains(&want), "{name}: {labels:?}");
            }
            let bar = children(g, "line")
                .into_iter()
                .find(|n| n.attribute("id") == Some("scale-bar"))
                .unwrap();
            assert!((f(bar, "x2") - f(bar, "x1") - 10.0).abs() < 1e-9);
            assert_eq!(f(bar, "y1"), f(bar, "y2"));
            // Samples drawn as the layers are.
            for id in ["cut", "mountain", "valley"] {
                let sample = g
                    .children()
                    .find(|n| n.attribute("id") == Some(&format!("legend-{id}")))
                    .unwrap();
                let layer = group(&doc, id);
                for a in ["stroke", "stroke-width", "stroke-dasharray"] {
                    assert_eq!(sample.attribute(a), layer.attribute(a), "{id} {a}");
                }
            }
            // Inside the sheet and below the card.
            let (_, _, _, card_bottom) = card_rect_mm(&l);
            for n in g.children().filter(|n| n.is_element()) {
                for (xa, ya) in [("x", "y"), ("x1", "y1"), ("x2", "y2")] {
                    if let (Some(_), Some(_)) = (n.attribute(xa), n.attribute(ya)) {
                        let (x, y) = (f(n, xa), f(n, ya));
                        assert!((0.0..=l.sheet.width_mm).contains(&x), "{name}: x {x}");
                        assert!(y > card_bottom && y <= l.sheet.height_mm, "{name}: y {y}");
                    }
                }
            }
        }
    }

    #[test]
    fn legend_stays_on_a_small_sheet() {
        let mut l = layout_of(&box_against(), false);
        // A 40 × 30 mm sheet filled by the card but for 1 mm.
        l.sheet = SheetFrame {
            width_mm: 40.0,
            height_mm: 30.0,
            mm_per_cell: 28.0 / 6.0,
            origin_mm: [1.0, 15.0],
        };
        let text = svg(&l, SvgStyle::Print, "a rather long title that cannot fit on this sheet");
        let doc = parse(&text);
        for n in group(&doc, "legend").children().filter(|n| n.is_element()) {
            for a in ["x", "x1", "x2"] {
                if n.attribute(a).is_some() {
                    assert!((0.0..=40.0).contains(&f(n, a)), "{a}");
                }
            }
            for a in ["y", "y1", "y2"] {
                if n.attribute(a).is_some() {
                    assert!((0.0..=30.0).contains(&f(n, a)), "{a}");
                }
            }
        }
    }

    #[test]
    fn simulator_svg_is_flat_lines_in_its_colours() {
        for (name, l) in cards() {
            let text = svg(&l, SvgStyle::Simulator, "x & y");
            let doc = parse(&text);
            let root = doc.root_element();
            let mut count: HashMap<(String, Option<String>), usize> = HashMap::new();
            for n in root.children().filter(|n| n.is_element()) {
                assert!(
                    n.has_tag_name("line") || n.has_tag_name("path"),
                    "{name}: {:?}",
                    n.tag_name()
                );
                let key = (
                    n.attribute("stroke").unwrap().to_string(),
                    n.attribute("stroke-opacity").map(String::from),
                );
                *count.entry(key).or_default() += 1;
            }
            assert_eq!(
                root.descendants().filter(|n| n.is_element()).count(),
                root.children().filter(|n| n.is_element()).count() + 1
            );
            let get = |s: &str, o: Option<&str>| {
                count.get(&(s.to_string(), o.map(String::from))).copied().unwrap_or(0)
            };
            let half = Some("0.5");
            let cut_segments: usize = l.cuts.iter().map(|c| c.len().saturating_sub(1)).sum();
            assert_eq!(get("#000", None), 4, "{name}");
            assert_eq!(get("#f00", half), l.mountains.len(), "{name}");
            assert_eq!(get("#00f", half), l.valleys.len(), "{name}");
            assert_eq!(get("#0f0", None), cut_segments, "{name}");
            assert_eq!(
                count.values().sum::<usize>(),
                4 + l.mountains.len() + l.valleys.len() + cut_segments
            );
            // The border is the card's outer edge.
            let (x0, y0, x1, y1) = card_rect_mm(&l);
            for n in root.children().filter(|n| n.attribute("stroke") == Some("#000")) {
                for (a, lo, hi) in [("x1", x0, x1), ("x2", x0, x1), ("y1", y0, y1), ("y2", y0, y1)]
                {
                    let v = f(n, a);
                    assert!((v - round3(lo)).abs() < 1e-9 || (v - round3(hi)).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn numbers_and_escapes() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(-0.0001), "0");
        assert_eq!(num(12.34567), "12.346");
        assert_eq!(num(-3.5), "-3.5");
        assert_eq!(num(f64::NAN), "0");
        assert_eq!(xml_escape("a<b>&\"'\u{7}"), "a&lt;b&gt;&amp;&quot;&apos; ");
    }

    // ---- FOLD --------------------------------------------------------------------------

    #[derive(Debug, Default, PartialEq, Eq)]
    struct Counts {
        b: usize,
        m: usize,
        v: usize,
        f: usize,
        c: usize,
        vertices: usize,
        faces: usize,
        /// The most FOLD vertices at one lattice vertex.
        most_copies: usize,
        /// Connected pieces of paper.
        pieces: usize,
    }

    /// The FOLD graph of the box against the backdrop, by hand and from the builder alike.
    const BOX_AGAINST: Counts = Counts {
        b: 20,
        m: 2,
        v: 6,
        f: 0,
        c: 12,
        vertices: 35,
        faces: 4,
        most_copies: 2,
        pieces: 1,
    };
    /// The same for the box away from the backdrop.
    const BOX_AWAY: Counts = Counts {
        b: 24,
        m: 3,
        v: 8,
        f: 0,
        c: 12,
        vertices: 42,
        faces: 4,
        most_copies: 2,
        pieces: 1,
    };

    fn arr(v: &Value) -> &Vec<Value> {
        v.as_array().expect("array")
    }
    fn nums(v: &Value) -> Vec<f64> {
        arr(v).iter().map(|x| x.as_f64().unwrap()).collect()
    }
    fn idx(v: &Value) -> Vec<usize> {
        arr(v).iter().map(|x| x.as_u64().unwrap() as usize).collect()
    }
    fn sub(a: &[f64], b: &[f64]) -> [f64; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }
    fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    fn a_is_border(a: &str) -> bool {
        a == "B"
    }

    /// Parses the FOLD text of `l` back and checks every invariant of the export.
    fn check_fold(l: &Layout, text: &str) -> Counts {
        let j: Value = serde_json::from_str(text).expect("valid JSON");
        assert_eq!(j["file_spec"].as_f64(), Some(1.2));
        assert_eq!(j["file_creator"], "popup");
        assert_eq!(j["file_classes"], serde_json::json!(["singleModel"]));
        assert_eq!(j["frame_classes"], serde_json::json!(["creasePattern"]));
        assert_eq!(j["frame_attributes"][0], "2D");
        assert_eq!(j["frame_unit"], "mm");
        let frames = arr(&j["file_frames"]);
        assert_eq!(frames.len(), 1);
        let folded = &frames[0];
        assert_eq!(folded["frame_classes"], serde_json::json!(["foldedForm"]));
        assert_eq!(folded["frame_parent"], 0);
        assert_eq!(folded["frame_inherit"], true);
        assert_eq!(folded["frame_attributes"][0], "3D");

        let p2: Vec<Vec<f64>> = arr(&j["vertices_coords"]).iter().map(nums).collect();
        let p3: Vec<Vec<f64>> = arr(&folded["vertices_coords"]).iter().map(nums).collect();
        let ev: Vec<Vec<usize>> = arr(&j["edges_vertices"]).iter().map(idx).collect();
        let ef: Vec<Vec<usize>> = arr(&j["edges_faces"]).iter().map(idx).collect();
        let ea: Vec<&str> =
            arr(&j["edges_assignment"]).iter().map(|a| a.as_str().unwrap()).collect();
        let fa = nums(&j["edges_foldAngle"]);
        let fv: Vec<Vec<usize>> = arr(&j["faces_vertices"]).iter().map(idx).collect();
        let (nv, ne, nf) = (p2.len(), ev.len(), fv.len());
        assert_eq!(p3.len(), nv);
        assert!(p2.iter().all(|p| p.len() == 2) && p3.iter().all(|p| p.len() == 3));
        assert!(ef.len() == ne && ea.len() == ne && fa.len() == ne);
        let mpc = l.sheet.mm_per_cell;
        let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1.1e-3);
        let key = |p: &[f64]| ((p[0] * 1000.0).round() as i64, (p[1] * 1000.0).round() as i64);
        let shoelace = |ring: &[[f64; 2]]| -> f64 {
            (0..ring.len())
                .map(|c| {
                    let (a, b) = (ring[c], ring[(c + 1) % ring.len()]);
                    a[0] * b[1] - b[0] * a[1]
                })
                .sum::<f64>()
                / 2.0
        };
        // The layout's paper: each face's corners (patch and 3D point) by 2D position, each
        // face side by its 2D segment, and each patch's area.
        let present: Vec<usize> =
            (0..l.faces.len()).filter(|&k| l.faces[k].q != card::HOLE).collect();
        type Corners = Vec<(u32, [f64; 3])>;
        let mut corners_at: HashMap<(i64, i64), Corners> = HashMap::new();
        let mut sides_at: HashMap<[(i64, i64); 2], Vec<usize>> = HashMap::new();
        let mut patch_area = vec![0.0; l.patches.len()];
        for &k in &present {
            let face = &l.faces[k];
            let c2: Vec<[f64; 2]> = face.corners.iter().map(|&c| l.sheet.to_mm(c)).collect();
            for c in 0..4 {
                corners_at
                    .entry(key(&c2[c]))
                    .or_default()
                    .push((face.patch, face.corners3d[c].map(|x| x * mpc)));
                let mut seg = [key(&c2[c]), key(&c2[(c + 1) % 4])];
                seg.sort();
                sides_at.entry(seg).or_default().push(k);
            }
            patch_area[face.patch as usize] += shoelace(&c2);
        }
        // The sides of faces cut out by an edit: the paper's edge there too.
        let mut hole_sides: HashSet<[(i64, i64); 2]> = HashSet::new();
        for face in l.faces.iter().filter(|f| f.q == card::HOLE) {
            for c in 0..4 {
                let mut seg = [
                    key(&l.sheet.to_mm(face.corners[c])),
                    key(&l.sheet.to_mm(face.corners[(c + 1) % 4])),
                ];
                seg.sort();
                hole_sides.insert(seg);
            }
        }
        let layout_faces_of = |e: usize| -> Vec<usize> {
            let mut seg = [key(&p2[ev[e][0]]), key(&p2[ev[e][1]])];
            seg.sort();
            sides_at.get(&seg).cloned().unwrap_or_default()
        };

        // Faces: each the paper of one patch, as a polygon whose vertices are corners of that
        // patch's layout faces (in 2D and in 3D), counter-clockwise (positive signed area)
        // in these coordinates read as FOLD reads them, x right and y up; together they cover
        // each patch's area exactly; folded normals on the pop-up side.
        let mut used = vec![false; nv];
        let mut face_patch = vec![0u32; nf];
        let mut fold_area = vec![0.0; l.patches.len()];
        let mut fold_perimeter = vec![0.0; l.patches.len()];
        let mut normals = vec![[0.0; 3]; nf];
        for (k, vs) in fv.iter().enumerate() {
            assert!(vs.len() >= 3, "face {k} has {} vertices", vs.len());
            assert_eq!(
                vs.iter().collect::<HashSet<_>>().len(),
                vs.len(),
                "face {k} repeats a vertex"
            );
            let mut patches: Option<HashSet<u32>> = None;
            for &v in vs {
                assert!(v < nv);
                used[v] = true;
                let here: HashSet<u32> = corners_at
                    .get(&key(&p2[v]))
                    .into_iter()
                    .flatten()
                    .filter(|(_, q3)| close(&p3[v], q3))
                    .map(|(p, _)| *p)
                    .collect();
                assert!(!here.is_empty(), "face {k}: vertex {v} is no corner of the layout");
                patches = Some(match patches {
                    None => here,
                    Some(s) => s.intersection(&here).copied().collect(),
                });
            }
            let patches = patches.unwrap_or_default();
            assert_eq!(patches.len(), 1, "face {k}: vertices of patches {patches:?}");
            let p = *patches.iter().next().unwrap();
            face_patch[k] = p;
            let ring: Vec<[f64; 2]> = vs.iter().map(|&v| [p2[v][0], p2[v][1]]).collect();
            let area = shoelace(&ring);
            assert!(area > 0.0, "face {k} clockwise");
            fold_area[p as usize] += area;
            fold_perimeter[p as usize] += (0..ring.len())
                .map(|c| {
                    let (a, b) = (ring[c], ring[(c + 1) % ring.len()]);
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
                })
                .sum::<f64>();
            // Newell's normal of the folded face, toward the viewer along (0, 1, 1).
            let mut n = [0.0; 3];
            for c in 0..vs.len() {
                let (a, b) = (&p3[vs[c]], &p3[vs[(c + 1) % vs.len()]]);
                n[0] += (a[1] - b[1]) * (a[2] + b[2]);
                n[1] += (a[2] - b[2]) * (a[0] + b[0]);
                n[2] += (a[0] - b[0]) * (a[1] + b[1]);
            }
            assert!(dot(n, [0.0, 1.0, 1.0]) > 0.0, "face {k} normal {n:?}");
            normals[k] = n;
        }
        // Coordinates are rounded to 0.001 mm, which moves an area by at most that much times
        // the perimeter.
        for (p, (a, b)) in patch_area.iter().zip(&fold_area).enumerate() {
            assert!(
                (a - b).abs() <= 1e-3 * fold_perimeter[p] + 1e-9 * a,
                "patch {p}: {a} mm² of paper, {b} in FOLD faces"
            );
        }
        assert!(used.iter().all(|&u| u), "a vertex without faces");

        // Edges: one per vertex pair, each face side an existing edge, each edge used by its
        // faces in the right direction.
        let mut by_pair: HashMap<(usize, usize), usize> = HashMap::new();
        for (e, uv) in ev.iter().enumerate() {
            assert_eq!(uv.len(), 2);
            assert_ne!(uv[0], uv[1]);
            let key = (uv[0].min(uv[1]), uv[0].max(uv[1]));
            assert!(by_pair.insert(key, e).is_none(), "two edges {key:?}");
        }
        let mut uses = vec![Vec::new(); ne];
        for (k, vs) in fv.iter().enumerate() {
            for c in 0..vs.len() {
                let (a, b) = (vs[c], vs[(c + 1) % vs.len()]);
                let e = by_pair[&(a.min(b), a.max(b))];
                uses[e].push((k, ev[e][0] == a));
            }
        }
        let mut counts = Counts { vertices: nv, faces: nf, ..Counts::default() };
        for e in 0..ne {
            // The layout faces along this edge: one on the border, two elsewhere.
            let beside = layout_faces_of(e);
            assert_eq!(
                beside.len(),
                if a_is_border(ea[e]) { 1 } else { 2 },
                "edge {e} {}: layout faces {beside:?}",
                ea[e]
            );
            let (a, angle) = (ea[e], fa[e]);
            let mut want: Vec<usize> = uses[e].iter().map(|u| u.0).collect();
            // The face to the left of (u, v) comes first.
            want.sort_by_key(|&k| !uses[e].iter().any(|u| u.0 == k && u.1));
            assert_eq!(ef[e], want, "edge {e}");
            let forward = uses[e].iter().filter(|u| u.1).count();
            assert_eq!(forward, 1, "edge {e}: one face to the left of (u, v)");
            let expect_angle = match a {
                "M" => -90.0,
                "V" => 90.0,
                _ => 0.0,
            };
            assert_eq!(angle, expect_angle, "edge {e} {a}");
            match a {
                "B" | "C" => assert_eq!(uses[e].len(), 1, "edge {e} {a}"),
                "M" | "V" | "F" => assert_eq!(uses[e].len(), 2, "edge {e} {a}"),
                _ => panic!("assignment {a}"),
            }
            match a {
                "B" => {
                    counts.b += 1;
                    let (x0, y0, x1, y1) = card_rect_mm(l);
                    let on = |p: &[f64]| {
                        [p[0] - x0, p[0] - x1, p[1] - y0, p[1] - y1].iter().any(|d| d.abs() < 1e-3)
                    };
                    let mut seg = [key(&p2[ev[e][0]]), key(&p2[ev[e][1]])];
                    seg.sort();
                    assert!(
                        (on(&p2[ev[e][0]]) && on(&p2[ev[e][1]])) || hole_sides.contains(&seg),
                        "border edge {e} inside the card and not around a cut-out"
                    );
                }
                "C" => {
                    counts.c += 1;
                    // The other side of the cut: the same segment, another edge, not joined.
                    let twin = (0..ne).find(|&o| {
                        o != e && ea[o] == "C" && {
                            let (a0, a1, b0, b1) =
                                (&p2[ev[e][0]], &p2[ev[e][1]], &p2[ev[o][0]], &p2[ev[o][1]]);
                            (close(a0, b0) && close(a1, b1)) || (close(a0, b1) && close(a1, b0))
                        }
                    });
                    let o = twin.unwrap_or_else(|| panic!("cut edge {e} has no other side"));
                    assert_ne!(
                        face_patch[uses[e][0].0], face_patch[uses[o][0].0],
                        "cut {e} inside a patch"
                    );
                    let (fa_, fb) = (&l.faces[beside[0]], &l.faces[beside[1]]);
                    let kind = if fa_.col == fb.col {
                        let (b, f) = if fa_.row < fb.row { (fa_, fb) } else { (fb, fa_) };
                        card::row_edge(b.q, f.q)
                    } else {
                        let (lf, r) = if fa_.col < fb.col { (fa_, fb) } else { (fb, fa_) };
                        card::column_edge(lf.q, r.q)
                    };
                    assert_eq!(kind, EdgeKind::Cut);
                }
                _ => {
                    let (left, right) = (
                        uses[e].iter().find(|u| u.1).unwrap().0,
                        uses[e].iter().find(|u| !u.1).unwrap().0,
                    );
                    // The layout face of the left FOLD face's patch is the one on the left.
                    let (kl, kr) = if l.faces[beside[0]].patch == face_patch[left] {
                        (beside[0], beside[1])
                    } else {
                        (beside[1], beside[0])
                    };
                    let (fl, fr) = (&l.faces[kl], &l.faces[kr]);
                    assert_eq!(fl.patch, face_patch[left], "edge {e}: left face");
                    assert_eq!(fr.patch, face_patch[right], "edge {e}: right face");
                    let (pl, pr) = (card::plane(fl.row, fl.q), card::plane(fr.row, fr.q));
                    if a == "F" {
                        counts.f += 1;
                        assert_eq!(fl.patch, fr.patch, "flat edge {e} joins two patches");
                        assert_eq!(pl, pr, "flat edge {e} joins two planes");
                    } else {
                        assert_ne!(pl.0, pr.0, "fold {e} between parallel faces");
                        let (b, f) = if fl.row < fr.row { (fl, fr) } else { (fr, fl) };
                        let kind = if a == "M" { FoldKind::Mountain } else { FoldKind::Valley };
                        assert_eq!(card::row_edge(b.q, f.q), EdgeKind::Fold(kind));
                        if a == "M" {
                            counts.m += 1
                        } else {
                            counts.v += 1
                        }
                        // FOLD's meaning: at a valley the normals point into each other.
                        let n = normals[left];
                        let mid: Vec<f64> =
                            (0..3).map(|c| (p3[ev[e][0]][c] + p3[ev[e][1]][c]) / 2.0).collect();
                        // The middle of the layout face on the right, next to the fold.
                        let centre: Vec<f64> = (0..3)
                            .map(|c| fr.corners3d.iter().map(|p| p[c] * mpc).sum::<f64>() / 4.0)
                            .collect();
                        let side = dot(n, sub(&centre, &mid));
                        assert!(
                            if a == "V" { side > 0.0 } else { side < 0.0 },
                            "edge {e} {a}: {side}"
                        );
                    }
                }
            }
        }

        // No vertex inside another edge.
        for (e, uv) in ev.iter().enumerate() {
            let (a, b) = (&p2[uv[0]], &p2[uv[1]]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let len2 = d[0] * d[0] + d[1] * d[1];
            assert!(len2 > 1e-6, "edge {e} has no length");
            for p in &p2 {
                let t = ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2;
                let dist = ((p[0] - a[0]) * d[1] - (p[1] - a[1]) * d[0]).abs() / len2.sqrt();
                assert!(
                    !(dist < 1e-3 && t > 1e-3 && t < 1.0 - 1e-3),
                    "vertex {p:?} inside edge {e}"
                );
            }
        }

        // FOLD vertices at each lattice vertex: one per class of faces joined around it. For a
        // vertex with four faces that is max(1, cuts); on the border 1 + cuts; at a corner 1.
        let dims = l.dims;
        let (nx, m0, m1) = (dims.nx, dims.m_min(), dims.m_end());
        // FOLD vertices are found at their lattice vertex by position (vertices move within
        // disjoint safe zones, so positions tell lattice vertices apart).
        let mut lattice_of: HashMap<(i64, i64), (usize, i32)> = HashMap::new();
        for &k in &present {
            let face = &l.faces[k];
            let (i, m) = (face.col as usize, face.row);
            for (c, at) in [(i, m), (i + 1, m), (i + 1, m + 1), (i, m + 1)].into_iter().enumerate()
            {
                lattice_of.insert(key(&l.sheet.to_mm(face.corners[c])), at);
            }
        }
        let mut at: HashMap<(usize, i32), HashSet<usize>> = HashMap::new();
        for (v, p) in p2.iter().enumerate() {
            let lv = lattice_of
                .get(&key(p))
                .unwrap_or_else(|| panic!("vertex {v} at no lattice vertex"));
            at.entry(*lv).or_default().insert(v);
        }
        let q = |i: usize, m: i32| l.face(i, m).q;
        for i in 0..=nx {
            for m in m0..=m1 {
                // The faces around the vertex with paper, joined across the edges through it
                // that are not cuts: one FOLD vertex per class.
                let around: Vec<Option<(usize, i32)>> =
                    [(i.wrapping_sub(1), m - 1), (i, m - 1), (i.wrapping_sub(1), m), (i, m)]
                        .into_iter()
                        .map(|(ii, mm)| {
                            (ii < nx && mm >= m0 && mm < m1 && q(ii, mm) != card::HOLE)
                                .then_some((ii, mm))
                        })
                        .collect();
                let mut class = [0usize, 1, 2, 3];
                // Pairs around the vertex: left–right behind and in front, back–front on each side.
                for (x, y, row) in [(0, 1, false), (2, 3, false), (0, 2, true), (1, 3, true)] {
                    let (Some(fa), Some(fb)) = (around[x], around[y]) else { continue };
                    let kind = if row {
                        card::row_edge(q(fa.0, fa.1), q(fb.0, fb.1))
                    } else {
                        card::column_edge(q(fa.0, fa.1), q(fb.0, fb.1))
                    };
                    if kind != EdgeKind::Cut {
                        let (cx, cy) = (class[x], class[y]);
                        for c in class.iter_mut() {
                            if *c == cy {
                                *c = cx;
                            }
                        }
                    }
                }
                let classes = (0..4)
                    .filter(|&k| around[k].is_some())
                    .map(|k| class[k])
                    .collect::<HashSet<_>>()
                    .len();
                let inner = around.iter().flatten().count();
                // Inside a patch (four faces, four flat joins) a vertex may be left out, when
                // its patch is written as one polygon.
                let flat = |k: EdgeKind| k == EdgeKind::Flat;
                let interior = inner == 4
                    && i > 0
                    && [m - 1, m].iter().all(|&mm| flat(card::column_edge(q(i - 1, mm), q(i, mm))))
                    && [i - 1, i].iter().all(|&ii| flat(card::row_edge(q(ii, m - 1), q(ii, m))));
                let Some(copies) = at.get(&(i, m)) else {
                    // (inside a cut-out there is no paper at all)
                    assert!(
                        interior || classes == 0,
                        "lattice vertex ({i}, {m}) has no FOLD vertex"
                    );
                    continue;
                };
                assert_eq!(copies.len(), classes, "lattice vertex ({i}, {m})");
                counts.most_copies = counts.most_copies.max(classes);
                let first = &p2[*copies.iter().next().unwrap()];
                assert!(copies.iter().all(|&v| close(&p2[v], first)), "copies of ({i}, {m}) apart");
            }
        }
        assert_eq!(at.values().map(HashSet::len).sum::<usize>(), nv);

        // Euler: V − E + F = 2·components − boundary loops (a planar surface with boundary).
        let mut faces_uf = UnionFind::new(nf);
        for u in uses.iter().filter(|u| u.len() == 2) {
            faces_uf.union(u[0].0, u[1].0);
        }
        let components = (0..nf).filter(|&k| faces_uf.find(k) == k).count();
        let mut degree = vec![0; nv];
        let mut loops_uf = UnionFind::new(nv);
        for e in (0..ne).filter(|&e| uses[e].len() == 1) {
            degree[ev[e][0]] += 1;
            degree[ev[e][1]] += 1;
            loops_uf.union(ev[e][0], ev[e][1]);
        }
        assert!(degree.iter().all(|&d| d == 0 || d == 2), "boundary not a set of loops");
        let loops = (0..nv).filter(|&v| degree[v] > 0 && loops_uf.find(v) == v).count();
        assert_eq!(nv as i64 - ne as i64 + nf as i64, 2 * components as i64 - loops as i64);
        counts.pieces = components;
        let cuts = j["frame_attributes"][3].as_str().unwrap();
        assert_eq!(cuts, if counts.c > 0 { "cuts" } else { "noCuts" });
        counts
    }

    #[test]
    fn fold_of_a_flat_card() {
        let l = layout_of(&flat_depths(4, 3, 3), false);
        let c = check_fold(&l, &fold(&l, "flat"));
        assert_eq!(
            c,
            Counts {
                b: 20,
                m: 0,
                v: 4,
                f: 0,
                c: 0,
                vertices: 23,
                faces: 2,
                most_copies: 1,
                pieces: 1
            }
        );
    }

    #[test]
    fn fold_of_a_box_against_the_backdrop() {
        // 4 × 6 faces on 5 × 7 lattice vertices, in four patches (backdrop, ground, the box's
        // top and front), each one polygon. Side cuts at x = 1 and x = 3 in rows −2..0 (3
        // each, 12 C edges); 4 split vertices (s = −1, 0 on each side). Mountains: the box's
        // top front (2); valleys: the central fold beside the box (2), the top's back and the
        // front's foot (4). The 4 lattice vertices inside the backdrop and ground are left out.
        let l = layout_of(&box_against(), false);
        let text = fold(&l, "box");
        let c = check_fold(&l, &text);
        assert_eq!(c, BOX_AGAINST);
        assert_eq!((c.m, c.v, c.c), (l.mountains.len(), l.valleys.len(), 2 * l.cuts.len()));
        // The sides of a cut separate in 3D: at (1, −1) the backdrop and the box's top.
        let j: Value = serde_json::from_str(&text).unwrap();
        let p2: Vec<Vec<f64>> = arr(&j["vertices_coords"]).iter().map(nums).collect();
        let p3: Vec<Vec<f64>> =
            arr(&j["file_frames"][0]["vertices_coords"]).iter().map(nums).collect();
        let here = l.sheet.to_mm(l.face(0, -2).corners[FR]);
        let copies: Vec<&Vec<f64>> =
            (0..p2.len()).filter(|&v| close3(&p2[v], &here)).map(|v| &p3[v]).collect();
        let mpc = l.sheet.mm_per_cell;
        assert_eq!(copies.len(), 2, "two vertices at (1, −1)");
        let (backdrop, top) = ([mpc, 0.0, mpc], [mpc, mpc, 2.0 * mpc]);
        assert!(
            copies.iter().any(|p| close3(p, &backdrop)) && copies.iter().any(|p| close3(p, &top)),
            "{copies:?}"
        );
    }

    fn close3(a: &[f64], b: &[f64]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1.1e-3)
    }

    #[test]
    fn fold_of_a_box_away_from_the_backdrop() {
        // 5 × 7 faces on 6 × 8 lattice vertices (24 border edges), four patches. Side cuts at
        // x = 1 and x = 4 in rows −1..1 (6 cuts, 12 C edges), splitting (x, 0) and (x, 1) on
        // each side. Mountains: the top's front (3); valleys: the top's back (3), the front's
        // foot (3) and the central fold beside the box (2). Refined (jittered) vertices.
        let l = layout_of(&box_away(), true);
        let c = check_fold(&l, &fold(&l, "box away"));
        assert_eq!(c, BOX_AWAY);
    }

    #[test]
    fn fold_of_layouts_from_the_real_builder() {
        // Merged folds and chained, smoothed cuts: the graph is the same as by hand.
        let l = built(&box_against());
        let c = check_fold(&l, &fold(&l, "box"));
        assert_eq!(c, BOX_AGAINST);
        let l = built(&box_away());
        let c = check_fold(&l, &fold(&l, "box away"));
        assert_eq!(c, BOX_AWAY);
        for seed in 0..8 {
            let l = built(&random_depths(seed));
            check_fold(&l, &fold(&l, "random"));
        }
        // A whole card: the sample temple, with smoothed cuts and a cut-out window.
        let mut opts = crate::Options { resolution: 48, ..Default::default() };
        let card = crate::pipeline::generate_mesh(&crate::sample::temple(), &opts, &mut |_, _| {})
            .unwrap();
        let c = check_fold(&card.layout, &fold(&card.layout, "temple"));
        assert!(c.faces < card.layout.faces.len() / 10 && c.m > 0 && c.c > 0, "{c:?}");
        opts.edits.cutouts.push(vec![[95.0, 60.0], [115.0, 60.0], [115.0, 75.0], [95.0, 75.0]]);
        let card = crate::pipeline::generate_mesh(&crate::sample::temple(), &opts, &mut |_, _| {})
            .expect("the window is accepted");
        assert!(card.layout.faces.iter().any(|f| f.q == card::HOLE));
        check_fold(&card.layout, &fold(&card.layout, "temple with a window"));
    }

    #[test]
    fn fold_text_is_written_into_one_allocation_of_about_its_size() {
        for (k, l) in
            [built(&box_against()), built(&box_away()), built(&random_depths(3))].iter().enumerate()
        {
            let title = "a \"quoted\" title";
            let (text, want) = (fold(l, title), fold_len(&graph(l), title));
            assert!(
                want >= text.len() && want - text.len() < 1200,
                "layout {k}: {} bytes, {want} reserved",
                text.len()
            );
        }
    }

    #[test]
    fn fold_invariants_hold_for_any_depths() {
        let (mut most, mut polygons, mut quads) = (0, 0, 0);
        for seed in 0..24 {
            let l = layout_of(&random_depths(seed), seed % 2 == 1);
            let c = check_fold(&l, &fold(&l, "random"));
            most = most.max(c.most_copies);
            // Patches with holes (or touching themselves) are written face by face.
            if c.faces > l.patches.len() {
                quads += 1;
            }
            if c.faces < l.faces.len() {
                polygons += 1;
            }
        }
        assert_eq!(most, 4, "some vertex where four cuts meet");
        assert!(
            polygons == 24,
            "{polygons} layouts with merged patches, {quads} with a patch face by face"
        );
    }

    #[test]
    fn fold_of_a_card_with_a_cut_out_window() {
        // A hole in the backdrop: its patch has an inner boundary, so it is written face by
        // face (with flat joins), and the window's sides are border edges.
        let mut d = flat_depths(6, 4, 4);
        d.set(2, -2, card::HOLE);
        let l = built(&d);
        let c = check_fold(&l, &fold(&l, "window"));
        assert!(c.faces > l.patches.len() && c.f > 0, "{c:?}");
        assert_eq!(c.b, 2 * (6 + 8) + 4, "{c:?}");
    }

    #[test]
    fn fold_of_a_patch_inside_another() {
        // One backdrop face raised into a patch of its own, cut free on all four sides: the
        // backdrop around it has a hole and is written face by face; the island is a polygon.
        let mut d = flat_depths(6, 4, 4);
        d.set(2, -2, 5);
        let l = layout_of(&d, true);
        let c = check_fold(&l, &fold(&l, "island"));
        assert_eq!(l.patches.len(), 3);
        assert!(c.faces > l.patches.len() && c.faces < l.faces.len() && c.f > 0, "{c:?}");
    }

    #[test]
    fn fold_title_is_json_escaped_and_bad_layouts_do_not_panic() {
        let mut l = layout_of(&box_against(), false);
        let j: Value = serde_json::from_str(&fold(&l, "a \"b\"\n\\c")).unwrap();
        assert_eq!(j["file_title"], "a \"b\"\n\\c");
        l.faces.pop();
        let j: Value = serde_json::from_str(&fold(&l, "broken")).unwrap();
        assert_eq!(arr(&j["faces_vertices"]).len(), 0);
        let _ = svg(&l, SvgStyle::Print, "broken");
    }
}
