//! Print then cut read back: the SVGs by roxmltree, the PDF by lopdf (its objects, page tree
//! and content stream), the zip by the `zip` crate.

use super::*;
use crate::export::test_layouts::{box_away, random_depths};
use crate::export::PT_PER_MM;
use std::io::Read;

type Pt = [f64; 2];

fn built(d: &crate::card::Depths, sheet: [f64; 2], margin: f64) -> Layout {
    crate::layout::build(d, &crate::refine::refine(d, 20), sheet, margin)
}

/// Cards clear of the marks: A4, Letter landscape and A5, a 32 mm margin.
fn clear_cards() -> Vec<(String, Layout)> {
    let mut out = Vec::new();
    for (sheet, name) in
        [([210.0, 297.0], "a4"), ([279.4, 215.9], "letter-l"), ([148.0, 210.0], "a5")]
    {
        out.push((format!("box {name}"), built(&box_away(), sheet, 32.0)));
        out.push((format!("random {name}"), built(&random_depths(5), sheet, 32.0)));
    }
    out
}

fn points(s: &str) -> Vec<Pt> {
    let v: Vec<f64> = s.split([' ', ',']).map(|t| t.parse().unwrap()).collect();
    v.chunks(2).map(|c| [c[0], c[1]]).collect()
}

/// What an SVG holds: (width, height, viewBox) as written, the polygons of `registration`,
/// the polylines of `cut`, the outline rect (x0, y0, x1, y1), and the ids of its layers.
struct Svg {
    size: (String, String, String),
    marks: Vec<Vec<Pt>>,
    cuts: Vec<Vec<Pt>>,
    outline: [f64; 4],
    layers: Vec<String>,
}

fn read_svg(text: &str) -> Svg {
    let doc = roxmltree::Document::parse(text).expect("well-formed");
    let root = doc.root_element();
    let attr = |k: &str| root.attribute(k).unwrap().to_string();
    let mut s = Svg {
        size: (attr("width"), attr("height"), attr("viewBox")),
        marks: Vec::new(),
        cuts: Vec::new(),
        outline: [f64::NAN; 4],
        layers: Vec::new(),
    };
    for g in doc.descendants().filter(|n| n.has_tag_name("g")) {
        let id = g.attribute("id").unwrap_or_default();
        s.layers.push(id.to_string());
        for n in g.children().filter(|n| n.is_element()) {
            match (id, n.tag_name().name()) {
                ("registration", "polygon") => s.marks.push(points(n.attribute("points").unwrap())),
                ("cut", "polyline") => s.cuts.push(points(n.attribute("points").unwrap())),
                ("outline", "rect") => {
                    let a = |k: &str| n.attribute(k).unwrap().parse::<f64>().unwrap();
                    s.outline = [a("x"), a("y"), a("x") + a("width"), a("y") + a("height")];
                }
                _ => {}
            }
        }
    }
    s
}

/// The PDF's page size in mm, its transforms, its filled paths and its stroked paths (in
/// the coordinates the content stream gives them).
struct Pdf {
    page_mm: [f64; 2],
    cm: Vec<Vec<f64>>,
    filled: Vec<Vec<Pt>>,
    stroked: Vec<Vec<Pt>>,
}

fn read_pdf(bytes: &[u8]) -> Pdf {
    let (v, ops) = crate::export::test_layouts::read_pdf(bytes);
    let mut p = Pdf {
        page_mm: [(v[2] - v[0]) / PT_PER_MM, (v[3] - v[1]) / PT_PER_MM],
        cm: Vec::new(),
        filled: Vec::new(),
        stroked: Vec::new(),
    };
    let mut path: Vec<Pt> = Vec::new();
    for (op, nums) in ops {
        match op.as_str() {
            "cm" => p.cm.push(nums),
            "m" | "l" if nums.len() == 2 => path.push([nums[0], nums[1]]),
            "re" if nums.len() == 4 => {
                path.extend([[nums[0], nums[1]], [nums[0] + nums[2], nums[1] + nums[3]]]);
            }
            "f" => p.filled.push(std::mem::take(&mut path)),
            "S" => p.stroked.push(std::mem::take(&mut path)),
            _ => {}
        }
    }
    p
}

fn near(a: &[Pt], b: &[Pt], tol: f64) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(p, q)| (p[0] - q[0]).abs() <= tol && (p[1] - q[1]).abs() <= tol)
}

fn bbox(p: &[Pt]) -> [f64; 4] {
    p.iter().fold([f64::MAX, f64::MAX, f64::MIN, f64::MIN], |b, q| {
        [b[0].min(q[0]), b[1].min(q[1]), b[2].max(q[0]), b[3].max(q[1])]
    })
}

fn area(p: &[Pt]) -> f64 {
    let n = p.len();
    (0..n).map(|k| p[k][0] * p[(k + 1) % n][1] - p[(k + 1) % n][0] * p[k][1]).sum::<f64>().abs()
        / 2.0
}

fn close(a: [f64; 4], b: [f64; 4]) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= 0.01)
}

#[test]
fn the_marks_sit_where_silhouette_studio_puts_them_in_the_svg_and_the_pdf() {
    for (name, l) in clear_cards() {
        let (w, h) = (l.sheet.width_mm, l.sheet.height_mm);
        let f = print_cut(&l, "card", None, None, Machine::Silhouette).unwrap();
        let svg = read_svg(&f.print_svg);
        // Studio's Type 1 defaults, written out here: inset 10, square 5, arms 20 × 0.5.
        assert_eq!(svg.marks.len(), 3, "{name}");
        let [sq, tr, bl] = [&svg.marks[0], &svg.marks[1], &svg.marks[2]];
        assert!(close(bbox(sq), [10.0, 10.0, 15.0, 15.0]), "{name}: square {sq:?}");
        assert!((area(sq) - 25.0).abs() < 0.01);
        assert!(close(bbox(tr), [w - 30.0, 10.0, w - 10.0, 30.0]), "{name}: {tr:?}");
        assert!(close(bbox(bl), [10.0, h - 30.0, 30.0, h - 10.0]), "{name}: {bl:?}");
        // Two arms 20 × 0.5 sharing their corner square: 2·10 − 0.25 mm².
        for m in [tr, bl] {
            assert_eq!(m.len(), 6);
            assert!((area(m) - 19.75).abs() < 0.01, "{name}: {m:?}");
        }
        // The outer corners on the inset, the inner ones 0.5 mm in.
        let has = |m: &Vec<Pt>, p: Pt| m.iter().any(|q| (q[0] - p[0]).hypot(q[1] - p[1]) < 0.01);
        assert!(has(tr, [w - 10.0, 10.0]) && has(tr, [w - 10.5, 10.5]));
        assert!(has(bl, [10.0, h - 10.0]) && has(bl, [10.5, h - 10.5]));
        // No legend beside the card in the print; no mark in the cut.
        assert!(!svg.layers.iter().any(|g| g == "legend"), "{name}");
        let cut = read_svg(&f.cut_svg);
        assert!(cut.marks.is_empty() && !cut.layers.iter().any(|g| g == "registration"));

        // The PDF: the sheet's page, one transform into sheet mm (y down), the same marks.
        let pdf = read_pdf(&f.print_pdf);
        assert!((pdf.page_mm[0] - w).abs() < 0.01 && (pdf.page_mm[1] - h).abs() < 0.01);
        assert_eq!(pdf.cm.len(), 1, "{name}: {:?}", pdf.cm);
        let k = PT_PER_MM;
        let cm = &pdf.cm[0];
        assert!(
            (cm[0] - k).abs() < 1e-4 && (cm[3] + k).abs() < 1e-4 && (cm[5] - h * k).abs() < 0.01
        );
        assert_eq!(pdf.filled.len(), 3, "{name}");
        for (a, b) in pdf.filled.iter().zip(&svg.marks) {
            assert!(near(a, b, 0.01), "{name}: pdf {a:?} svg {b:?}");
        }
        assert!(!String::from_utf8_lossy(&f.print_pdf).contains("BT"), "no text near the marks");
    }
}

#[test]
fn the_cut_file_is_in_the_prints_frame_and_the_card_clear_of_the_marks() {
    for (name, l) in clear_cards() {
        let (w, h) = (l.sheet.width_mm, l.sheet.height_mm);
        for machine in Machine::ALL {
            let f = print_cut(&l, "card", None, None, machine).unwrap();
            let (print, cut) = (read_svg(&f.print_svg), read_svg(&f.cut_svg));
            assert_eq!(print.size, cut.size, "{name}");
            assert_eq!(print.size.0, format!("{}mm", crate::export::num(w)));
            assert!(!cut.cuts.is_empty());
            assert_eq!(print.cuts.len(), cut.cuts.len(), "{name}");
            for (a, b) in print.cuts.iter().zip(&cut.cuts) {
                assert!(near(a, b, 0.01), "{name}");
            }
            assert!(close(print.outline, cut.outline), "{name}");
            // The PDF strokes the same outline and cuts (after its scale-bar-free body).
            let pdf = read_pdf(&f.print_pdf);
            assert!((pdf.page_mm[0] - w).abs() < 0.01 && (pdf.page_mm[1] - h).abs() < 0.01);
            let o = bbox(&pdf.stroked[0]);
            assert!(close(o, cut.outline), "{name}: {o:?} {:?}", cut.outline);
            for (a, b) in pdf.stroked[1..=cut.cuts.len()].iter().zip(&cut.cuts) {
                assert!(near(a, b, 0.01), "{name}: pdf cut off the svg's");
            }
            // The card inside the marks and out of each mark's 21 mm zone.
            let [x0, y0, x1, y1] = cut.outline;
            assert!(x0 >= 10.0 && y0 >= 10.0 && x1 <= w - 10.0 && y1 <= h - 10.0);
            if machine == Machine::Silhouette {
                for z in [
                    [10.0, 10.0, 31.0, 31.0],
                    [w - 31.0, 10.0, w - 10.0, 31.0],
                    [10.0, h - 31.0, 31.0, h - 10.0],
                ] {
                    let overlap = x0 < z[2] && x1 > z[0] && y0 < z[3] && y1 > z[1];
                    assert!(!overlap, "{name}: card {:?} on {z:?}", cut.outline);
                }
                assert_eq!(print.marks.len(), 3);
            } else {
                assert!(print.marks.is_empty(), "Design Space prints its own marks");
                let (cw, ch) = (x1 - x0, y1 - y0);
                assert!(cw.min(ch) <= 171.45 && cw.max(ch) <= 234.95);
            }
        }
    }
}

#[test]
fn a_card_on_the_marks_or_too_large_for_cricut_is_refused_with_the_figures() {
    // The usual 10 mm margin puts the card's corners on the marks.
    let l = built(&box_away(), [210.0, 297.0], 10.0);
    let e = print_cut(&l, "card", None, None, Machine::Silhouette).unwrap_err();
    assert_eq!(e.kind, crate::error::ErrorKind::Options);
    for want in ["Silhouette", "10 mm in from the edges", "20 mm long", "--margin 31", "mark"] {
        assert!(e.message.contains(want), "{want}: {}", e.message);
    }
    // Too large for Design Space's 6.75 × 9.25 in.
    let l = built(&random_depths(5), [400.0, 400.0], 10.0);
    let (x0, y0, x1, y1) = card_rect_mm(&l);
    assert!((x1 - x0).max(y1 - y0) > 234.95);
    let e = print_cut_zip(&l, "card", None, None, Machine::Cricut).unwrap_err();
    for want in ["Cricut", "171.45 × 234.95 mm", "6.75 × 9.25 in", "--sheet", "--margin"] {
        assert!(e.message.contains(want), "{want}: {}", e.message);
    }
    // A5 fits.
    let l = built(&random_depths(5), [148.0, 210.0], 10.0);
    assert!(print_cut(&l, "card", None, None, Machine::Cricut).is_ok());
    assert_eq!(Machine::parse(" Cricut").unwrap(), Machine::Cricut);
    assert!(Machine::parse("brother").unwrap_err().message.contains("silhouette"));
}

#[test]
fn the_zip_holds_the_four_files_as_written() {
    let l = built(&box_away(), [210.0, 297.0], 32.0);
    let p = Perforation::CARD;
    let bytes = print_cut_zip(&l, "a/b", None, Some(&p), Machine::Silhouette).unwrap();
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(&bytes)).unwrap();
    let want =
        print_cut_named(print_cut(&l, "a/b", None, Some(&p), Machine::Silhouette).unwrap(), "a_b");
    assert_eq!(z.len(), 4);
    for (k, (n, data)) in want.iter().enumerate() {
        let mut f = z.by_index(k).unwrap();
        assert_eq!(f.name().unwrap(), n.as_str());
        let mut got = Vec::new();
        f.read_to_end(&mut got).unwrap();
        assert_eq!(&got, data, "{n}");
    }
    let names: Vec<&str> = want.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["a_b-print.svg", "a_b-print.pdf", "a_b-cut.svg", "a_b-cut.dxf"]);
    // The cut's folds are perforated, the print's are fold lines.
    let cut = String::from_utf8_lossy(&want[2].1).into_owned();
    assert_eq!(cut, svg_with(&l, SvgStyle::Cutter, "a/b", None, Some(&p), Part::All, true, &[]));
}

/// A zip's files, names and contents (its timestamps aside).
fn entries(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    (0..z.len())
        .map(|k| {
            let mut f = z.by_index(k).unwrap();
            let mut got = Vec::new();
            f.read_to_end(&mut got).unwrap();
            (f.name().unwrap().to_string(), got)
        })
        .collect()
}

#[test]
fn a_card_file_is_checked_without_building_it_and_built_as_the_zips_and_the_fold_are() {
    use crate::export::{separate_zip, CardFile};
    let p = Perforation::CARD;
    for (sheet, margin) in [([210.0, 297.0], 10.0), ([210.0, 297.0], 32.0), ([148.0, 210.0], 32.0)]
    {
        let l = built(&random_depths(5), sheet, margin);
        for m in Machine::ALL {
            let zip = print_cut_zip(&l, "a/b", None, Some(&p), m);
            let check = CardFile::PrintCut(m).check(&l);
            assert_eq!(
                check.as_ref().err().map(|e| (&e.message, e.kind)),
                zip.as_ref().err().map(|e| (&e.message, e.kind)),
                "{m:?} on {sheet:?} at {margin} mm: the check alone says what the zip would"
            );
            let built = CardFile::PrintCut(m).build(&l, "a/b", None, Some(&p), None);
            match (zip, built) {
                (Ok(a), Ok(b)) => assert_eq!(entries(&a), entries(&b)),
                (Err(_), Err(e)) => assert_eq!(Some(e.message), check.err().map(|e| e.message)),
                _ => panic!("{m:?}: build and print_cut_zip disagree"),
            }
        }
        assert!(CardFile::Separate.check(&l).is_ok());
        let sep = CardFile::Separate.build(&l, "a/b", None, Some(&p), None).unwrap();
        assert_eq!(entries(&sep), entries(&separate_zip(&l, "a/b", None, Some(&p))));
        // The simulator's FOLD file, as `fold_file_simulator` writes it.
        let fold = CardFile::SimulatorFold.build(&l, "a/b", None, None, None).unwrap();
        assert_eq!(fold, crate::export::fold_file_simulator(&l, "a/b", None).into_bytes());
    }
    for z in CardFile::ALL {
        assert_eq!(CardFile::parse(z.name()).unwrap(), z);
    }
    let e = CardFile::parse("print-cut-brother").unwrap_err();
    assert_eq!(e.kind, crate::error::ErrorKind::Options);
    assert!(e.message.contains("print-cut-silhouette"), "{}", e.message);
}
