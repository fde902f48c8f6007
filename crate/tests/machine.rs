//! Machine-ready outputs of real cards (issue 24): every output read back by a reader nobody
//! here wrote — the DXF by the `dxf` crate, the SVG by roxmltree, the PDF's operators by
//! hand — and compared: the same cut lines, straight runs as single segments, perforations
//! with the asked dash and gap. Every card goes through the verifier.
#![cfg(not(target_arch = "wasm32"))]

use dxf::entities::EntityType;
use popup::export::{self, Part, Perforation};
use popup::options::{Preset, SvgStyle};
use popup::pipeline::{generate, Card};
use popup::verify;

mod common;
use common::shared;

fn card(name: &str, n: u32) -> Card {
    let o = popup::Options { resolution: n, ..Preset::Cutter.options() };
    let c = generate(&[shared(name)], &o).unwrap_or_else(|e| panic!("{name}: {e}"));
    let r = verify::verify(&c.layout);
    assert!(r.ok, "{name}: verifier: {:?}", r.problems);
    c
}

type Pt = [f64; 2];

fn len(p: &[Pt]) -> f64 {
    p.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum()
}

/// A DXF polyline: its layer, its points and whether it is closed.
type Poly = (String, Vec<Pt>, bool);
/// A DXF line: its layer and its ends.
type Line = (String, [Pt; 2]);

/// The DXF's polylines and lines by layer, in the SVG frame (y down).
fn read_dxf(text: &str, h: f64) -> (Vec<Poly>, Vec<Line>) {
    let d = dxf::Drawing::load(&mut text.as_bytes()).expect("the dxf crate reads it");
    assert_eq!(d.header.default_drawing_units, dxf::enums::Units::Millimeters);
    let (mut polys, mut lines) = (Vec::new(), Vec::new());
    for e in d.entities() {
        let down = |p: &dxf::Point| [p.x, h - p.y];
        match &e.specific {
            EntityType::Polyline(p) => polys.push((
                e.common.layer.clone(),
                p.vertices().map(|v| down(&v.location)).collect(),
                p.is_closed(),
            )),
            EntityType::Line(l) => lines.push((e.common.layer.clone(), [down(&l.p1), down(&l.p2)])),
            other => panic!("unexpected {other:?}"),
        }
    }
    (polys, lines)
}

/// The SVG's cut polylines (layer `cut`) and fold lines (layers `mountain`, `valley`).
fn read_svg(text: &str) -> (Vec<Vec<Pt>>, Vec<[Pt; 2]>) {
    common::read_svg_lines(text)
}

/// Inner vertices (polyline, index) of `cuts` lying on the straight segment between their
/// neighbours (within `tol` mm) where no other line meets them.
fn collinear(cuts: &[Vec<Pt>], folds: &[[Pt; 2]], tol: f64) -> Vec<(usize, usize)> {
    let near = |p: Pt, q: Pt| (p[0] - q[0]).abs() < 1e-3 && (p[1] - q[1]).abs() < 1e-3;
    let on_fold = |p: Pt| {
        folds.iter().any(|f| {
            (f[0][1] - p[1]).abs() < 1e-3
                && (f[1][1] - p[1]).abs() < 1e-3
                && p[0] >= f[0][0].min(f[1][0]) - 1e-3
                && p[0] <= f[0][0].max(f[1][0]) + 1e-3
        })
    };
    let ends: Vec<Pt> = cuts.iter().flat_map(|c| [c[0], c[c.len() - 1]]).collect();
    let mut n = Vec::new();
    for (i, c) in cuts.iter().enumerate() {
        for (j, w) in c.windows(3).enumerate() {
            let (a, b, d) = (w[0], w[1], w[2]);
            let v = [d[0] - a[0], d[1] - a[1]];
            let e = [b[0] - a[0], b[1] - a[1]];
            let l2 = v[0] * v[0] + v[1] * v[1];
            let off = (v[0] * e[1] - v[1] * e[0]).abs() / l2.sqrt();
            let t = (v[0] * e[0] + v[1] * e[1]) / l2;
            let junction = on_fold(b) || ends.iter().any(|&q| near(q, b));
            if off <= tol && t > 0.0 && t < 1.0 && !junction {
                n.push((i, j + 1));
            }
        }
    }
    n
}

#[test]
fn dxf_and_svg_cut_the_same_lines_with_straight_runs_as_single_segments() {
    for name in ["building-small-b.glb", "grass-trees-tall.glb"] {
        let c = card(name, 64);
        let l = &c.layout;
        let h = l.sheet.height_mm;
        // Before: the layout's cut polylines, a point every cell.
        let raw: Vec<Vec<Pt>> =
            l.cuts.iter().map(|c| c.iter().map(|p| l.sheet.to_mm(*p)).collect()).collect();
        let raw_folds: Vec<[Pt; 2]> = l
            .mountains
            .iter()
            .chain(&l.valleys)
            .map(|s| [l.sheet.to_mm(s[0]), l.sheet.to_mm(s[1])])
            .collect();
        let before = collinear(&raw, &raw_folds, 1e-6).len();
        assert!(before > 0, "{name}: the layout has straight runs to merge");
        // The lines every export writes, unrounded: no vertex on a straight run is left.
        let kept = export::lines::sheet_lines(l);
        assert_eq!(collinear(&kept.cuts, &raw_folds, 1e-6), vec![], "{name}");
        let raw_len: f64 = raw.iter().map(|c| len(c)).sum();
        for style in [SvgStyle::Print, SvgStyle::Cutter] {
            let (cuts, folds) = read_svg(&export::svg(l, style, "t"));
            // Written at three decimals, a vertex that looks straight in the file is one of
            // the lines kept (the same polyline and index), off its run by more than the
            // tolerance before rounding.
            assert_eq!(cuts.len(), kept.cuts.len());
            for (i, j) in collinear(&cuts, &folds, 1e-3) {
                assert_eq!(cuts[i].len(), kept.cuts[i].len(), "{name}");
                let k = &kept.cuts[i];
                let q = &cuts[i][j];
                assert!(
                    (k[j][0] - q[0]).abs() <= 5e-4 + 1e-9 && (k[j][1] - q[1]).abs() <= 5e-4 + 1e-9
                );
                let tri = vec![k[j - 1], k[j], k[j + 1]];
                assert!(collinear(&[tri], &raw_folds, 1e-6).is_empty(), "{name}: {q:?} on a run");
            }
            let n: usize = cuts.iter().map(Vec::len).sum();
            let n_raw: usize = raw.iter().map(Vec::len).sum();
            assert!(n < n_raw, "{name}: {n} points, {n_raw} before");
            let total: f64 = cuts.iter().map(|c| len(c)).sum();
            assert!((total - raw_len).abs() < 0.01 + 1e-3 * n_raw as f64, "{name}");
        }
        let (svg_cuts, svg_folds) = read_svg(&export::svg(l, SvgStyle::Cutter, "t"));
        let (polys, lines) = read_dxf(&export::dxf(l, None, Part::All), h);
        let dxf_cuts: Vec<Vec<Pt>> = polys
            .iter()
            .filter(|p| p.0 == "CUT")
            .map(|p| if p.2 { [&p.1[..], &p.1[..1]].concat() } else { p.1.clone() })
            .collect();
        assert_eq!(dxf_cuts.len(), svg_cuts.len(), "{name}");
        let (a, b): (f64, f64) =
            (dxf_cuts.iter().map(|c| len(c)).sum(), svg_cuts.iter().map(|c| len(c)).sum());
        assert!((a - b).abs() < 0.01, "{name}: DXF {a} mm of cut, SVG {b} mm");
        assert_eq!(
            collinear(&dxf_cuts, &svg_folds, 1e-3),
            collinear(&svg_cuts, &svg_folds, 1e-3),
            "{name}: the DXF's vertices are the SVG's"
        );
        for (p, q) in dxf_cuts.iter().zip(&svg_cuts) {
            assert_eq!(p.len(), q.len());
            assert!((len(p) - len(q)).abs() < 0.01);
        }
        let dxf_folds: Vec<[Pt; 2]> = lines.iter().filter(|x| x.0 != "CUT").map(|x| x.1).collect();
        assert_eq!(dxf_folds.len(), svg_folds.len(), "{name}: same folds");
        for (p, q) in dxf_folds.iter().zip(&svg_folds) {
            for k in 0..2 {
                assert!((p[k][0] - q[k][0]).abs() < 1e-6 && (p[k][1] - q[k][1]).abs() < 1e-6);
            }
        }
        // The separate files hold the whole between them.
        let (cut_polys, cut_lines) = read_dxf(&export::dxf(l, None, Part::Cut), h);
        let (score_polys, score_lines) = read_dxf(&export::dxf(l, None, Part::Score), h);
        assert!(cut_lines.is_empty() && score_polys.is_empty(), "{name}");
        assert_eq!((cut_polys, score_lines), (polys, lines), "{name}");
    }
}

#[test]
fn perforated_folds_of_a_card_have_the_dash_and_gap_and_stop_short_of_junctions() {
    let c = card("building-small-b.glb", 64);
    let l = &c.layout;
    let h = l.sheet.height_mm;
    let (plain_polys, plain_lines) = read_dxf(&export::dxf(l, None, Part::All), h);
    for p in [Perforation::CARD, Perforation { dash_mm: 4.0, gap_mm: 0.5 }] {
        let (polys, lines) = read_dxf(&export::dxf(l, Some(&p), Part::All), h);
        assert_eq!(polys, plain_polys, "the cuts stay");
        let svg = export::svg_part(l, SvgStyle::Cutter, "t", None, Some(&p), Part::All);
        let (_, svg_dashes) = read_svg(&svg);
        assert_eq!(svg_dashes.len(), lines.len(), "the SVG has the DXF's dashes");
        let stops: Vec<Pt> = plain_polys
            .iter()
            .flat_map(|x| x.1.clone())
            .chain(plain_lines.iter().flat_map(|x| x.1))
            .collect();
        let mut perforated = 0;
        for (layer, f) in &plain_lines {
            let along = |q: Pt| (q[0] - f[0][0]) * (f[1][0] - f[0][0]).signum();
            let flen = (f[1][0] - f[0][0]).abs();
            assert!((f[0][1] - f[1][1]).abs() < 1e-9, "folds are horizontal on the sheet");
            let mut on: Vec<(f64, f64)> = lines
                .iter()
                .filter(|(k, d)| {
                    k == layer
                        && d.iter().all(|q| {
                            (q[1] - f[0][1]).abs() < 1e-3
                                && along(*q) > -1e-3
                                && along(*q) < flen + 1e-3
                        })
                })
                .map(|(_, d)| (along(d[0]).min(along(d[1])), along(d[0]).max(along(d[1]))))
                .collect();
            on.sort_by(|a, b| a.0.total_cmp(&b.0));
            if flen >= p.dash_mm + 2.0 * p.gap_mm + 0.01 {
                assert!(!on.is_empty(), "a fold of {flen} mm has a dash");
            }
            perforated += on.len();
            for &(a, b) in &on {
                assert!((b - a - p.dash_mm).abs() < 2e-3, "dash {}", b - a);
                // A gap from the ends of the fold and from every point where a line meets it.
                for q in stops.iter().filter(|q| (q[1] - f[0][1]).abs() < 1e-3) {
                    let s = along(*q);
                    if (-1e-3..=flen + 1e-3).contains(&s) {
                        assert!(s <= a - p.gap_mm + 2e-3 || s >= b + p.gap_mm - 2e-3, "{q:?}");
                    }
                }
            }
            for w in on.windows(2) {
                assert!(w[1].0 - w[0].1 >= p.gap_mm - 2e-3, "gap {}", w[1].0 - w[0].1);
            }
        }
        assert_eq!(perforated, lines.len(), "every dash lies on a fold of its layer");
    }
}

/// The separate files in one zip (the page's download), of a real coloured card, read back
/// with the `zip` crate: cut, score and print SVG and cut and score DXF; the cut files hold the
/// whole card's cuts and no fold, the score files its folds and no cut, the print file the
/// colour image and no line.
#[test]
fn the_separate_zip_splits_a_coloured_card_into_cut_score_and_print() {
    let o = popup::Options { resolution: 64, ..Preset::Cutter.options() };
    let files = [shared("building-small-b.glb"), shared("Textures/colormap.png")];
    let c = generate(&files, &o).unwrap();
    let r = verify::verify(&c.layout);
    assert!(r.ok, "verifier: {:?}", r.problems);
    let l = &c.layout;
    let image = c.colours.as_ref().map(|k| popup::colour::image(l, k, export::COLOUR_DPI));
    assert!(image.is_some(), "the card is coloured");
    let p = Perforation::CARD;
    let bytes = export::separate_zip(l, "house", image.as_ref(), Some(&p));
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(&bytes)).expect("the zip crate reads it");
    let mut got = std::collections::BTreeMap::new();
    for i in 0..z.len() {
        let mut f = z.by_index(i).unwrap();
        let mut text = String::new();
        std::io::Read::read_to_string(&mut f, &mut text).unwrap();
        got.insert(f.name().unwrap().into_owned(), text);
    }
    let names: Vec<&str> = got.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        ["house-cut.dxf", "house-cut.svg", "house-print.svg", "house-score.dxf", "house-score.svg"]
    );
    let (all_cuts, _) = read_svg(&export::svg(l, SvgStyle::Cutter, "house"));
    let (cuts, folds) = read_svg(&got["house-cut.svg"]);
    assert!(folds.is_empty() && !cuts.is_empty());
    assert_eq!(cuts, all_cuts);
    let (cuts, folds) = read_svg(&got["house-score.svg"]);
    assert!(cuts.is_empty() && !folds.is_empty());
    let (cuts, folds) = read_svg(&got["house-print.svg"]);
    assert!(cuts.is_empty() && folds.is_empty());
    assert!(got["house-print.svg"].contains("<image"), "the print file holds the colours");
    let h = l.sheet.height_mm;
    let (polys, lines) = read_dxf(&got["house-cut.dxf"], h);
    assert!(lines.is_empty() && polys.iter().all(|p| p.0 == "CUT" || p.0 == "OUTLINE"));
    let (polys, lines) = read_dxf(&got["house-score.dxf"], h);
    assert!(polys.is_empty() && !lines.is_empty());
    assert!(lines.iter().all(|s| s.0 == "MOUNTAIN" || s.0 == "VALLEY"));
    // The perforations: every fold of the score DXF is a dash of 1.5 mm.
    for (_, s) in &lines {
        let len = (s[1][0] - s[0][0]).hypot(s[1][1] - s[0][1]);
        assert!((len - p.dash_mm).abs() < 2e-3, "dash {len}");
    }
}

/// The filled polygons of the print SVG's `registration` layer, and its outline rect.
fn read_marks(text: &str) -> (Vec<Vec<Pt>>, [f64; 4]) {
    let doc = roxmltree::Document::parse(text).expect("well-formed");
    let (mut marks, mut rect) = (Vec::new(), [f64::NAN; 4]);
    for n in doc.descendants().filter(|n| n.is_element()) {
        let parent = n.parent().and_then(|p| p.attribute("id"));
        match (parent, n.tag_name().name()) {
            (Some("registration"), "polygon") => {
                marks.push(common::points(n.attribute("points").unwrap()));
            }
            (Some("outline"), "rect") => {
                let a = |k: &str| n.attribute(k).unwrap().parse::<f64>().unwrap();
                rect = [a("x"), a("y"), a("x") + a("width"), a("y") + a("height")];
            }
            _ => {}
        }
    }
    (marks, rect)
}

#[test]
fn print_then_cut_of_a_coloured_card_puts_the_marks_and_the_cut_in_one_frame() {
    let files = [shared("building-small-b.glb"), shared("Textures/colormap.png")];
    let mut o = popup::Options { resolution: 64, ..Preset::Cutter.options() };
    o.margin_mm = 31.0;
    let c = generate(&files, &o).unwrap();
    let r = verify::verify(&c.layout);
    assert!(r.ok, "verifier: {:?}", r.problems);
    let l = &c.layout;
    let (w, h) = (l.sheet.width_mm, l.sheet.height_mm);
    let image = c.colours.as_ref().map(|k| popup::colour::image(l, k, export::COLOUR_DPI));
    assert!(image.is_some(), "the card is coloured");
    let bytes = export::print_cut_zip(
        l,
        "house",
        image.as_ref(),
        None,
        export::PrintCutMachine::Silhouette,
    )
    .expect("clear of the marks at a 31 mm margin");
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(&bytes)).expect("the zip crate reads it");
    let mut got = std::collections::BTreeMap::new();
    for i in 0..z.len() {
        let mut f = z.by_index(i).unwrap();
        let mut data = Vec::new();
        std::io::Read::read_to_end(&mut f, &mut data).unwrap();
        got.insert(f.name().unwrap().into_owned(), data);
    }
    let names: Vec<&str> = got.keys().map(String::as_str).collect();
    assert_eq!(names, ["house-cut.dxf", "house-cut.svg", "house-print.pdf", "house-print.svg"]);
    let text = |n: &str| String::from_utf8(got[n].clone()).unwrap();
    let (print, cut) = (text("house-print.svg"), text("house-cut.svg"));
    assert!(print.contains("<image"), "the print keeps the colours");
    // The marks: Type 1 at Silhouette Studio's defaults, within 0.01 mm.
    let (marks, outline) = read_marks(&print);
    assert_eq!(marks.len(), 3);
    let bbox = |p: &[Pt]| {
        p.iter().fold([f64::MAX, f64::MAX, f64::MIN, f64::MIN], |b, q| {
            [b[0].min(q[0]), b[1].min(q[1]), b[2].max(q[0]), b[3].max(q[1])]
        })
    };
    let want = [
        [10.0, 10.0, 15.0, 15.0],
        [w - 30.0, 10.0, w - 10.0, 30.0],
        [10.0, h - 30.0, 30.0, h - 10.0],
    ];
    for (m, b) in marks.iter().zip(want) {
        let got = bbox(m);
        assert!(got.iter().zip(b).all(|(x, y)| (x - y).abs() <= 0.01), "{got:?} {b:?}");
    }
    // The same page, the same cut lines; the card clear of each mark's 21 mm zone.
    let size = |t: &str| {
        let d = roxmltree::Document::parse(t).unwrap();
        let r = d.root_element();
        ["width", "height", "viewBox"].map(|k| r.attribute(k).unwrap().to_string())
    };
    assert_eq!(size(&print), size(&cut));
    let ((pc, _), (cc, cf)) = (read_svg(&print), read_svg(&cut));
    assert!(!cc.is_empty() && !cf.is_empty(), "the cut file holds the cuts and the folds");
    assert_eq!(pc.len(), cc.len());
    for (a, b) in pc.iter().zip(&cc) {
        assert!(
            a.len() == b.len()
                && a.iter().zip(b).all(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]) <= 0.01)
        );
    }
    let (polys, _) = read_dxf(&text("house-cut.dxf"), h);
    let dxf_cuts: Vec<&Vec<Pt>> = polys.iter().filter(|p| p.0 == "CUT").map(|p| &p.1).collect();
    assert_eq!(dxf_cuts.len(), cc.len());
    for (a, b) in dxf_cuts.iter().zip(&cc) {
        let n = b.len() - usize::from(a.len() < b.len()); // a closed loop drops its repeat
        assert!(a.iter().take(n).zip(b).all(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]) <= 0.01));
    }
    let [x0, y0, x1, y1] = outline;
    for zone in [
        [10.0, 10.0, 31.0, 31.0],
        [w - 31.0, 10.0, w - 10.0, 31.0],
        [10.0, h - 31.0, 31.0, h - 10.0],
    ] {
        assert!(
            !(x0 < zone[2] && x1 > zone[0] && y0 < zone[3] && y1 > zone[1]),
            "{outline:?} {zone:?}"
        );
    }
    let pdf = String::from_utf8_lossy(&got["house-print.pdf"]);
    assert!(pdf.contains("/Subtype /Image"), "the PDF print keeps the colours");
    let filled = pdf.lines().filter(|t| *t == "f").count();
    assert_eq!(filled, 3, "three filled marks, nothing else filled");
    // At the usual 10 mm margin the card is 277 mm tall on A4: too tall for Cricut's area.
    let o = popup::Options { resolution: 64, ..Preset::Cutter.options() };
    let c = generate(&files, &o).unwrap();
    assert!(verify::verify(&c.layout).ok);
    let e = export::print_cut(&c.layout, "house", None, None, export::PrintCutMachine::Cricut)
        .expect_err("taller than 9.25 in");
    for want in ["Cricut", "171.45 × 234.95 mm", "--sheet", "--margin"] {
        assert!(e.message.contains(want), "{want}: {}", e.message);
    }
}
