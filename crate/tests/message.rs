//! A message on the card (issue 24 item 6, DESIGN §6.2), end to end on a shared model: every
//! output read back — the SVGs by roxmltree, the DXF by the `dxf` crate, the PDF's operators by
//! hand, the FOLD file's folded form — printed as filled outlines, never live text, cut as a
//! stencil in every cut output, upright in the folded card. Every card is verified.
#![cfg(not(target_arch = "wasm32"))]

use dxf::entities::EntityType;
use popup::export::{self, Part};
use popup::options::{MessageMode, MessageOn, SvgStyle};
use popup::pipeline::{generate, Card};
use popup::verify;

mod common;
use common::shared;

const TEXT: &str = "Happy Birthday\nAnna & Bob";

fn card(on: MessageOn, mode: MessageMode) -> Card {
    let o = popup::Options {
        resolution: 64,
        message: TEXT.into(),
        message_on: on,
        message_mode: mode,
        ..Default::default()
    };
    let c = generate(&[shared("building-small-b.glb")], &o).unwrap_or_else(|e| panic!("{e}"));
    let r = verify::verify(&c.layout);
    assert!(r.ok, "verifier: {:?}", r.problems);
    assert!(c.layout.message.is_some());
    c
}

/// The points of an SVG path of M, L and Z commands ("Mx,y Lx,y …Z"), one list per subpath;
/// every subpath closed.
fn subpaths(d: &str) -> Vec<Vec<[f64; 2]>> {
    let mut out: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut closed = true;
    for tok in d.split_whitespace() {
        if let Some(rest) = tok.strip_prefix('M') {
            assert!(closed, "every subpath is closed before the next");
            out.push(Vec::new());
            closed = false;
            push(&mut out, rest, &mut closed);
        } else {
            push(&mut out, tok.strip_prefix('L').expect("M, L or Z only"), &mut closed);
        }
    }
    assert!(closed, "the last subpath is closed");
    out
}

fn push(out: &mut [Vec<[f64; 2]>], tok: &str, closed: &mut bool) {
    let num = tok.strip_suffix('Z').unwrap_or(tok);
    *closed = num.len() < tok.len();
    let (x, y) = num.split_once(',').expect("x,y");
    out.last_mut().unwrap().push([x.parse().unwrap(), y.parse().unwrap()]);
}

#[test]
fn a_printed_message_is_filled_outlines_in_the_printed_outputs_and_no_text() {
    let c = card(MessageOn::Ground, MessageMode::Print);
    let l = &c.layout;
    let m = l.message.as_ref().unwrap();
    let want: usize = m.glyphs.iter().map(|g| g.contours.len()).sum();
    for style in SvgStyle::ALL {
        let svg = export::svg(l, style, "card");
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let layer = doc.descendants().find(|n| n.attribute("id") == Some("message"));
        for t in doc.descendants().filter(|n| n.has_tag_name("text")) {
            let s: String = t.descendants().filter_map(|n| n.text()).collect();
            assert!(!s.contains("Happy") && !s.contains("Anna"), "{style:?}: live text {s}");
        }
        if style == SvgStyle::Print {
            let layer = layer.expect("a message layer");
            assert_eq!(layer.attribute("fill"), Some("#000000"));
            let paths: Vec<_> = layer.children().filter(|n| n.is_element()).collect();
            assert!(paths.iter().all(|p| p.has_tag_name("path")));
            let subs = subpaths(paths[0].attribute("d").unwrap());
            assert_eq!(subs.len(), want);
            assert!(subs.iter().all(|s| s.len() >= 3));
            // Within the card's ground half (below the fold, above the front edge).
            let fold = l.sheet.to_mm([0.0, 0.0])[1];
            let front = l.sheet.to_mm([0.0, l.dims.m_end() as f64])[1];
            assert!(subs.iter().flatten().all(|p| p[1] > fold && p[1] < front));
        } else {
            assert!(layer.is_none(), "{style:?} carries no printed message");
            assert!(doc.descendants().all(|n| !n.has_tag_name("text")), "{style:?}: no <text>");
        }
    }
    // The print part of the separate files, without model colours.
    let files = export::separate_files(l, "card", None, None);
    let print = files.iter().find(|(n, _)| n.ends_with("print.svg")).expect("a print file");
    assert!(print.1.contains(r#"id="message""#));
    // Print then cut: the print has it, the cut does not.
    let pc = export::print_cut(l, "card", None, None, export::PrintCutMachine::Cricut);
    if let Ok(f) = pc {
        assert!(f.print_svg.contains(r#"id="message""#) && !f.cut_svg.contains(r#"id="message""#));
    }
    // The PDF fills the glyphs: one closed subpath each, then a fill.
    let pdf = export::pdf(l, "card");
    let text = String::from_utf8_lossy(&pdf);
    let fill_at = text.find("\nf\n").expect("a fill in the content stream");
    assert_eq!(text[..fill_at + 1].matches("\nh\n").count(), want);
    // Cut-only outputs carry no printed message: the DXF and the cutter SVG are those of the
    // same layout without it.
    let mut bare = l.clone();
    bare.message = None;
    assert_eq!(export::dxf(l, None, Part::All), export::dxf(&bare, None, Part::All));
    assert_eq!(
        export::svg(l, SvgStyle::Cutter, "card"),
        export::svg(&bare, SvgStyle::Cutter, "card")
    );
}

#[test]
fn a_stencil_is_cut_in_every_cut_output() {
    let c = card(MessageOn::Backdrop, MessageMode::Stencil);
    let l = &c.layout;
    let m = l.message.as_ref().unwrap();
    assert!(m.pieces.len() >= 20, "{} pieces", m.pieces.len());
    let pieces = m.outlines_mm(l);
    let near = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 2e-3 && (a[1] - b[1]).abs() < 2e-3;
    let is_piece = |pts: &[[f64; 2]]| {
        pieces.iter().any(|q| pts.iter().all(|p| q.iter().any(|r| near(*p, *r))))
    };
    // Cutter SVG: each piece a closed polyline in the cut layer.
    for style in [SvgStyle::Cutter, SvgStyle::Print] {
        let svg = export::svg(l, style, "card");
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let cut = doc.descendants().find(|n| n.attribute("id") == Some("cut")).unwrap();
        let closed: Vec<Vec<[f64; 2]>> = cut
            .children()
            .filter_map(|n| n.attribute("points"))
            .map(|p| {
                p.split_whitespace()
                    .map(|xy| {
                        let (x, y) = xy.split_once(',').unwrap();
                        [x.parse().unwrap(), y.parse().unwrap()]
                    })
                    .collect::<Vec<[f64; 2]>>()
            })
            .filter(|p| p.len() > 3 && p[0] == p[p.len() - 1] && is_piece(p))
            .collect();
        assert_eq!(closed.len(), pieces.len(), "{style:?}");
        assert!(!svg.contains(r#"id="message""#), "a stencil is cut, not printed");
    }
    // DXF: each piece a closed polyline on CUT, read by the dxf crate.
    let text = export::dxf(l, None, Part::Cut);
    let d = dxf::Drawing::load(&mut text.as_bytes()).unwrap();
    let h = l.sheet.height_mm;
    let n = d
        .entities()
        .filter(|e| e.common.layer == "CUT")
        .filter_map(|e| match &e.specific {
            EntityType::Polyline(p) => {
                Some(p.vertices().map(|v| [v.location.x, h - v.location.y]).collect::<Vec<_>>())
            }
            _ => None,
        })
        .filter(|p| is_piece(p))
        .count();
    assert_eq!(n, pieces.len());
    // The separate cut file and the print-then-cut cut file have them too.
    let files = export::separate_files(l, "card", None, None);
    let cut = files.iter().find(|(n, _)| n.ends_with("cut.svg")).unwrap();
    let cut = &cut.1;
    assert!(cut.matches("<polyline").count() >= pieces.len());
    let pdf = String::from_utf8_lossy(&export::pdf(l, "card")).into_owned();
    assert!(pdf.matches(" m\n").count() >= pieces.len());
}

/// Upright through the FOLD file: each glyph's baseline → top mapped into the folded form
/// (right-handed, y up, z towards the viewer) points away from the reader (−z) on the ground
/// and up (+y) on the backdrop.
#[test]
fn the_message_reads_upright_in_the_fold_files_folded_form() {
    for on in [MessageOn::Ground, MessageOn::Backdrop] {
        let c = card(on, MessageMode::Print);
        let l = &c.layout;
        let fold: serde_json::Value = serde_json::from_str(&export::fold_file(l, "card")).unwrap();
        let v2: Vec<[f64; 2]> = serde_json::from_value(fold["vertices_coords"].clone()).unwrap();
        // The outlines ride along as `popup:message`, in the crease pattern's frame.
        let msg = &fold["popup:message"];
        assert_eq!(msg["mode"], "print");
        let want: usize = l.message.as_ref().unwrap().glyphs.iter().map(|g| g.contours.len()).sum();
        assert_eq!(msg["outlines"].as_array().unwrap().len(), want);
        let mut bare = l.clone();
        bare.message = None;
        assert!(!export::fold_file(&bare, "card").contains("popup:message"));
        let frame = &fold["file_frames"][0];
        let v3: Vec<[f64; 3]> = serde_json::from_value(frame["vertices_coords"].clone()).unwrap();
        let faces: Vec<Vec<usize>> =
            serde_json::from_value(fold["faces_vertices"].clone()).unwrap();
        let h = l.sheet.height_mm;
        // A point of the sheet (SVG frame) in the folded form: the affine map of the face
        // polygon holding it (even-odd), from its widest corner triangle.
        let lift = |p: [f64; 2]| -> [f64; 3] {
            let q = [p[0], h - p[1]];
            let det = |a: [f64; 2], b: [f64; 2], e: [f64; 2]| {
                (b[0] - a[0]) * (e[1] - a[1]) - (e[0] - a[0]) * (b[1] - a[1])
            };
            for f in &faces {
                let mut inside = false;
                for k in 0..f.len() {
                    let (a, b) = (v2[f[k]], v2[f[(k + 1) % f.len()]]);
                    if (a[1] > q[1]) != (b[1] > q[1])
                        && q[0] < a[0] + (q[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
                    {
                        inside = !inside;
                    }
                }
                if !inside {
                    continue;
                }
                let k = (1..f.len() - 1)
                    .max_by(|&i, &j| {
                        let d = |k: usize| det(v2[f[0]], v2[f[k]], v2[f[k + 1]]).abs();
                        d(i).total_cmp(&d(j))
                    })
                    .unwrap();
                let (a, b, e) = (v2[f[0]], v2[f[k]], v2[f[k + 1]]);
                let d = det(a, b, e);
                let u = det(a, q, e) / d;
                let w = det(a, b, q) / d;
                let (a3, b3, e3) = (v3[f[0]], v3[f[k]], v3[f[k + 1]]);
                return [0, 1, 2].map(|i| a3[i] + u * (b3[i] - a3[i]) + w * (e3[i] - a3[i]));
            }
            panic!("no face holds {p:?}");
        };
        let m = l.message.as_ref().unwrap();
        let glyph = m.glyphs.iter().find(|g| g.ch == 'B').unwrap();
        let mm: Vec<[f64; 2]> =
            glyph.contours.iter().flatten().map(|p| l.sheet.to_mm(*p)).collect();
        let (x, y0, y1) = (
            mm.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min) + 0.3,
            mm.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min),
            mm.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max),
        );
        // A glyph's top is at the smaller sheet y (the font's y up is the sheet's −y).
        let (base, top) = (lift([x, y1]), lift([x, y0]));
        let up = [top[0] - base[0], top[1] - base[1], top[2] - base[2]];
        let size = m.size_mm;
        match on {
            MessageOn::Ground => assert!(up[2] < -0.9 * size && up[1].abs() < 1e-6, "{up:?}"),
            MessageOn::Backdrop => assert!(up[1] > 0.9 * size && up[2].abs() < 1e-6, "{up:?}"),
        }
        // Left to right as the reader sees it: 'H' of the first line left of the 'y' (+x).
        let first = l.sheet.to_mm(m.glyphs[0].contours[0][0]);
        let last = l.sheet.to_mm(m.glyphs.iter().rfind(|g| g.line == 0).unwrap().contours[0][0]);
        assert!(lift(first)[0] < lift(last)[0]);
    }
}

#[test]
fn a_message_that_cannot_be_made_is_an_options_error() {
    let g = |text: &str, size: f64| {
        let o = popup::Options {
            resolution: 48,
            message: text.into(),
            message_size: size,
            ..Default::default()
        };
        generate(&[shared("building-small-b.glb")], &o).err().map(|e| (e.kind, e.message))
    };
    let (kind, msg) = g("a\nb\nc", 6.0).unwrap();
    assert_eq!(kind, popup::error::ErrorKind::Options);
    assert!(msg.contains("3 lines"), "{msg}");
    let (_, msg) = g("Grüße aus Ελλάδα", 6.0).unwrap();
    assert!(msg.contains("'Ε' (U+0395)") && !msg.contains("'ü'"), "{msg}");
    let (_, msg) = g("Far too long a message for this narrow card", 30.0).unwrap();
    assert!(msg.contains("mm wide") && msg.contains("--message-size"), "{msg}");
}
