//! The DXF files read back with the `dxf` crate (a reader nobody here wrote) and compared
//! with the SVG read back with roxmltree.

use super::*;
use crate::export::test_layouts::*;
use crate::export::{svg, svg_part};
use crate::options::SvgStyle;
use dxf::entities::EntityType;
use dxf::enums::{AcadVersion, Units};
use dxf::Drawing;

/// What a DXF file holds, read by the `dxf` crate: polylines and lines per layer, in the SVG
/// frame (y down), mm.
#[derive(Default, Debug)]
pub(crate) struct Read {
    pub polylines: Vec<(String, Vec<[f64; 2]>, bool)>,
    pub lines: Vec<(String, [[f64; 2]; 2])>,
}

pub(crate) fn read(text: &str, sheet_h: f64) -> (Drawing, Read) {
    let d = Drawing::load(&mut text.as_bytes()).unwrap_or_else(|e| panic!("unreadable: {e}"));
    let mut r = Read::default();
    let down = |p: &dxf::Point| {
        assert_eq!(p.z, 0.0);
        [p.x, sheet_h - p.y]
    };
    for e in d.entities() {
        assert!(e.common.color.is_by_layer(), "colours by layer");
        let layer = e.common.layer.clone();
        match &e.specific {
            EntityType::Polyline(p) => {
                let pts = p.vertices().map(|v| down(&v.location)).collect();
                r.polylines.push((layer, pts, p.is_closed()));
            }
            EntityType::Line(l) => r.lines.push((layer, [down(&l.p1), down(&l.p2)])),
            other => panic!("unexpected entity {other:?}"),
        }
    }
    (d, r)
}

fn length(p: &[[f64; 2]], closed: bool) -> f64 {
    let mut s: f64 = p.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum();
    if closed && p.len() > 2 {
        s += (p[0][0] - p[p.len() - 1][0]).hypot(p[0][1] - p[p.len() - 1][1]);
    }
    s
}

fn nums(s: &str) -> Vec<f64> {
    s.split([' ', ',']).filter(|t| !t.is_empty()).map(|t| t.parse().unwrap()).collect()
}

/// The cutter SVG's cut polylines and the (x1, y1, x2, y2) of its mountain and valley lines.
#[allow(clippy::type_complexity)]
fn svg_lines(text: &str) -> (Vec<Vec<[f64; 2]>>, Vec<[f64; 4]>, Vec<[f64; 4]>) {
    let doc = roxmltree::Document::parse(text).unwrap();
    let layer =
        |id: &str| doc.descendants().find(|n| n.has_tag_name("g") && n.attribute("id") == Some(id));
    let cuts = layer("cut")
        .map(|g| {
            g.children()
                .filter(|n| n.has_tag_name("polyline"))
                .map(|n| {
                    nums(n.attribute("points").unwrap()).chunks(2).map(|c| [c[0], c[1]]).collect()
                })
                .collect()
        })
        .unwrap_or_default();
    let segs = |id: &str| -> Vec<[f64; 4]> {
        layer(id)
            .map(|g| {
                g.children()
                    .filter(|n| n.has_tag_name("line"))
                    .map(|n| {
                        ["x1", "y1", "x2", "y2"].map(|a| n.attribute(a).unwrap().parse().unwrap())
                    })
                    .collect()
            })
            .unwrap_or_default()
    };
    (cuts, segs("mountain"), segs("valley"))
}

#[test]
fn dxf_is_r12_in_millimetres_with_four_coloured_layers() {
    for (name, l) in cards() {
        let text = dxf(&l, None, Part::All);
        let (d, _) = read(&text, l.sheet.height_mm);
        assert_eq!(d.header.version, AcadVersion::R12, "{name}");
        assert_eq!(d.header.default_drawing_units, Units::Millimeters, "{name}");
        let layers: Vec<(String, Option<u8>)> =
            d.layers().map(|y| (y.name.clone(), y.color.index())).collect();
        for (want, colour) in [("OUTLINE", 1), ("CUT", 1), ("MOUNTAIN", 5), ("VALLEY", 3)] {
            assert!(layers.contains(&(want.to_string(), Some(colour))), "{name}: {layers:?}");
        }
        // The extents are the sheet.
        assert_eq!(
            (d.header.maximum_drawing_extents.x, d.header.maximum_drawing_extents.y),
            (l.sheet.width_mm, l.sheet.height_mm)
        );
    }
}

#[test]
fn dxf_cuts_and_folds_are_the_svgs() {
    for (name, l) in cards() {
        let h = l.sheet.height_mm;
        let (_, r) = read(&dxf(&l, None, Part::All), h);
        let (svg_cuts, svg_m, svg_v) = svg_lines(&svg(&l, SvgStyle::Cutter, "t"));
        // The outline: one closed polyline, the card's rectangle.
        let outline: Vec<_> = r.polylines.iter().filter(|p| p.0 == "OUTLINE").collect();
        assert_eq!(outline.len(), 1, "{name}");
        let (x0, y0, x1, y1) = card_rect_mm(&l);
        assert!(outline[0].2, "{name}: the outline is closed");
        assert!((length(&outline[0].1, true) - 2.0 * (x1 - x0 + y1 - y0)).abs() < 0.01);
        // The same cut length on CUT as on the SVG's cut layer, polyline by polyline.
        let cuts: Vec<_> = r.polylines.iter().filter(|p| p.0 == "CUT").collect();
        assert_eq!(cuts.len(), svg_cuts.len(), "{name}");
        let total: f64 = cuts.iter().map(|p| length(&p.1, p.2)).sum();
        let svg_total: f64 = svg_cuts.iter().map(|p| length(p, false)).sum();
        assert!((total - svg_total).abs() < 0.01, "{name}: {total} against {svg_total}");
        let raw: f64 = l
            .cuts
            .iter()
            .map(|c| length(&c.iter().map(|p| l.sheet.to_mm(*p)).collect::<Vec<_>>(), false))
            .sum();
        assert!((total - raw).abs() < 0.01, "{name}: the layout's cuts, {raw}");
        for (p, s) in cuts.iter().zip(&svg_cuts) {
            let q = if p.2 { [&p.1[..], &p.1[..1]].concat() } else { p.1.clone() };
            assert_eq!(q.len(), s.len(), "{name}: same vertices");
            for (a, b) in q.iter().zip(s) {
                assert!((a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6, "{name}");
            }
        }
        // The same folds, on their layers.
        for (layer, want) in [("MOUNTAIN", &svg_m), ("VALLEY", &svg_v)] {
            let got: Vec<[f64; 4]> = r
                .lines
                .iter()
                .filter(|x| x.0 == layer)
                .map(|x| [x.1[0][0], x.1[0][1], x.1[1][0], x.1[1][1]])
                .collect();
            assert_eq!(got.len(), want.len(), "{name} {layer}");
            for (a, b) in got.iter().zip(want.iter()) {
                for k in 0..4 {
                    assert!((a[k] - b[k]).abs() < 1e-6, "{name} {layer}: {a:?} {b:?}");
                }
            }
        }
        assert!(r.lines.iter().all(|x| x.0 == "MOUNTAIN" || x.0 == "VALLEY"));
    }
}

#[test]
fn separate_dxf_parts_hold_their_lines() {
    for (name, l) in cards() {
        let h = l.sheet.height_mm;
        let (_, all) = read(&dxf(&l, None, Part::All), h);
        let (_, cut) = read(&dxf(&l, None, Part::Cut), h);
        let (_, score) = read(&dxf(&l, None, Part::Score), h);
        assert!(cut.lines.is_empty(), "{name}");
        assert_eq!(cut.polylines, all.polylines, "{name}");
        assert!(score.polylines.is_empty(), "{name}");
        assert_eq!(score.lines, all.lines, "{name}");
    }
}

/// Every cut polyline of the SVG and DXF, and of the PDF: no vertex lies on the straight
/// segment between its neighbours unless another line meets it there.
#[test]
fn straight_runs_are_single_segments_in_every_output() {
    let (mut raw_all, mut written_all) = (0, 0);
    for (name, l) in cards() {
        let h = l.sheet.height_mm;
        let (_, r) = read(&dxf(&l, None, Part::All), h);
        let (svg_cuts, m, v) = svg_lines(&svg(&l, SvgStyle::Print, "t"));
        let mut ends: Vec<[f64; 2]> = m
            .iter()
            .chain(&v)
            .flat_map(|s| [[s[0], s[1]], [s[2], s[3]]])
            .chain(svg_cuts.iter().flat_map(|c| [c[0], c[c.len() - 1]]))
            .collect();
        let all_vertices: Vec<[f64; 2]> =
            svg_cuts.iter().flat_map(|c| c[1..c.len() - 1].to_vec()).collect();
        ends.extend(
            all_vertices.iter().filter(|p| all_vertices.iter().filter(|q| q == p).count() > 1),
        );
        let dxf_cuts: Vec<Vec<[f64; 2]>> =
            r.polylines.iter().filter(|p| p.0 == "CUT").map(|p| p.1.clone()).collect();
        // The layouts have vertices on straight runs (a point every cell; a card whose cuts
        // are all corners keeps them all): never more written, fewer over all the cards.
        let raw: usize = l.cuts.iter().map(|c| c.len()).sum();
        let written: usize = svg_cuts.iter().map(Vec::len).sum();
        assert!(written <= raw, "{name}: {written} of {raw} points");
        (raw_all, written_all) = (raw_all + raw, written_all + written);
        for c in svg_cuts.iter().chain(&dxf_cuts) {
            for w in c.windows(3) {
                let (a, b, c) = (w[0], w[1], w[2]);
                let d = [c[0] - a[0], c[1] - a[1]];
                let e = [b[0] - a[0], b[1] - a[1]];
                let len = d[0].hypot(d[1]);
                let off = (d[0] * e[1] - d[1] * e[0]).abs() / len;
                let t = (d[0] * e[0] + d[1] * e[1]) / (len * len);
                let junction =
                    ends.iter().any(|p| (p[0] - b[0]).abs() < 1e-3 && (p[1] - b[1]).abs() < 1e-3);
                // Written at three decimals: a vertex on the line is within rounding of it.
                assert!(
                    junction || off > 2e-3 || t <= 0.0 || t >= 1.0,
                    "{name}: {b:?} lies on the segment {a:?}-{c:?}"
                );
            }
        }
    }
    assert!(written_all < raw_all, "{written_all} of {raw_all} points written");
}

#[test]
fn perforated_folds_have_the_dash_and_gap_and_stop_short_of_the_ends() {
    let p = Perforation { dash_mm: 1.5, gap_mm: 1.0 };
    for (name, l) in cards() {
        let h = l.sheet.height_mm;
        let (_, r) = read(&dxf(&l, Some(&p), Part::All), h);
        let (_, plain) = read(&dxf(&l, None, Part::All), h);
        let svg_text = svg_part(&l, SvgStyle::Cutter, "t", None, Some(&p), Part::All);
        let (_, svg_m, svg_v) = svg_lines(&svg_text);
        let cut_points: Vec<[f64; 2]> = plain
            .polylines
            .iter()
            .flat_map(|x| x.1.clone())
            .chain(plain.lines.iter().flat_map(|x| x.1))
            .collect();
        for layer in ["MOUNTAIN", "VALLEY"] {
            let folds: Vec<[[f64; 2]; 2]> =
                plain.lines.iter().filter(|x| x.0 == layer).map(|x| x.1).collect();
            let dashes: Vec<[[f64; 2]; 2]> =
                r.lines.iter().filter(|x| x.0 == layer).map(|x| x.1).collect();
            let svg_dashes = if layer == "MOUNTAIN" { &svg_m } else { &svg_v };
            assert_eq!(dashes.len(), svg_dashes.len(), "{name}: the SVG has the same dashes");
            let long = folds
                .iter()
                .filter(|f| (f[1][0] - f[0][0]).hypot(f[1][1] - f[0][1]) > 10.0)
                .count();
            assert!(dashes.len() >= long, "{name} {layer}: every long fold is perforated");
            for dsh in &dashes {
                let len = (dsh[1][0] - dsh[0][0]).hypot(dsh[1][1] - dsh[0][1]);
                assert!((len - 1.5).abs() < 2e-3, "{name}: dash {len}");
                // On a fold, at least a gap from its ends and from any junction.
                let fold = folds
                    .iter()
                    .find(|f| on_segment(f, dsh[0]) && on_segment(f, dsh[1]))
                    .unwrap_or_else(|| panic!("{name}: dash {dsh:?} on no {layer} fold"));
                for q in cut_points.iter().chain(fold) {
                    if on_segment(fold, *q) {
                        let s = |x: [f64; 2]| proj(fold, x);
                        let (lo, hi) = (s(dsh[0]).min(s(dsh[1])), s(dsh[0]).max(s(dsh[1])));
                        let sq = s(*q);
                        assert!(
                            sq <= lo - 1.0 + 2e-3 || sq >= hi + 1.0 - 2e-3,
                            "{name}: dash {dsh:?} within a gap of the junction {q:?}"
                        );
                    }
                }
            }
            // Gaps between neighbouring dashes of one fold: exactly the gap.
            for f in &folds {
                let mut on: Vec<(f64, f64)> = dashes
                    .iter()
                    .filter(|d| on_segment(f, d[0]) && on_segment(f, d[1]))
                    .map(|d| {
                        let (a, b) = (proj(f, d[0]), proj(f, d[1]));
                        (a.min(b), a.max(b))
                    })
                    .collect();
                on.sort_by(|a, b| a.0.total_cmp(&b.0));
                for w in on.windows(2) {
                    let gap = w[1].0 - w[0].1;
                    assert!(gap >= 1.0 - 2e-3, "{name}: gap {gap}");
                }
            }
        }
        // The cuts do not change.
        assert_eq!(r.polylines, plain.polylines, "{name}");
    }
}

fn proj(f: &[[f64; 2]; 2], p: [f64; 2]) -> f64 {
    let d = [f[1][0] - f[0][0], f[1][1] - f[0][1]];
    ((p[0] - f[0][0]) * d[0] + (p[1] - f[0][1]) * d[1]) / d[0].hypot(d[1])
}

fn on_segment(f: &[[f64; 2]; 2], p: [f64; 2]) -> bool {
    let d = [f[1][0] - f[0][0], f[1][1] - f[0][1]];
    let len = d[0].hypot(d[1]);
    let e = [p[0] - f[0][0], p[1] - f[0][1]];
    let off = (d[0] * e[1] - d[1] * e[0]).abs() / len;
    let s = proj(f, p);
    off < 2e-3 && s > -2e-3 && s < len + 2e-3
}
