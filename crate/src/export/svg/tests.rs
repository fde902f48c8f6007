use super::*;
use crate::export::test_layouts::*;
use crate::layout::SheetFrame;
use std::collections::HashMap;

fn parse(text: &str) -> roxmltree::Document<'_> {
    roxmltree::Document::parse(text).unwrap_or_else(|e| panic!("not well-formed: {e}\n{text}"))
}

fn f(n: roxmltree::Node<'_, '_>, a: &str) -> f64 {
    n.attribute(a).unwrap_or_else(|| panic!("no {a}")).parse().unwrap()
}

fn check_numbers(text: &str) {
    let doc = parse(text);
    for n in doc.descendants().filter(|n| n.is_element()) {
        for a in n.attributes() {
            for tok in a.value().split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-')) {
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
            // The simulator style counts in hundredths of a mm; the others in mm.
            let vb = if style == SvgStyle::Simulator { "0 0 21000 29700" } else { "0 0 210 297" };
            assert_eq!(root.attribute("viewBox"), Some(vb));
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
            let lines = crate::export::lines::sheet_lines(&l);
            for (c, pl) in lines.cuts.iter().zip(&cut) {
                let want: Vec<String> =
                    c.iter().map(|p| format!("{},{}", num(p[0]), num(p[1]))).collect();
                assert_eq!(pl.attribute("points"), Some(want.join(" ").as_str()));
            }
            assert_eq!(
                children(group(&doc, "mountain"), "line").len(),
                l.mountains.len(),
                "{name}"
            );
            assert_eq!(children(group(&doc, "valley"), "line").len(), l.valleys.len(), "{name}");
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
            let sample =
                g.children().find(|n| n.attribute("id") == Some(&format!("legend-{id}"))).unwrap();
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
            assert!(n.has_tag_name("line") || n.has_tag_name("path"), "{name}: {:?}", n.tag_name());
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
        let cut_segments: usize = crate::export::lines::sheet_lines(&l)
            .cuts
            .iter()
            .map(|c| c.len().saturating_sub(1))
            .sum();
        assert_eq!(get("#000", None), 4, "{name}");
        assert_eq!(get("#f00", half), l.mountains.len(), "{name}");
        assert_eq!(get("#00f", half), l.valleys.len(), "{name}");
        assert_eq!(get("#0f0", None), cut_segments, "{name}");
        assert_eq!(
            count.values().sum::<usize>(),
            4 + l.mountains.len() + l.valleys.len() + cut_segments
        );
        // The border is the card's outer edge, in hundredths of a mm.
        let k = super::SIMULATOR_UNITS_PER_MM;
        let (x0, y0, x1, y1) = card_rect_mm(&l);
        for n in root.children().filter(|n| n.attribute("stroke") == Some("#000")) {
            for (a, lo, hi) in [("x1", x0, x1), ("x2", x0, x1), ("y1", y0, y1), ("y2", y0, y1)] {
                let v = f(n, a);
                assert!((v - round3(lo * k)).abs() < 1e-6 || (v - round3(hi * k)).abs() < 1e-6);
            }
        }
        // The sheet keeps its size in mm; the view box is in the finer unit.
        assert_eq!(
            root.attribute("width"),
            Some(format!("{}mm", round3(l.sheet.width_mm)).as_str())
        );
        let vb: Vec<f64> =
            root.attribute("viewBox").unwrap().split(' ').map(|v| v.parse().unwrap()).collect();
        assert!((vb[2] - l.sheet.width_mm * k).abs() < 1e-6);
        // Origami Simulator merges points closer than 3 user units: distinct points of the
        // layout must be farther apart than that.
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for n in root.children().filter(|n| n.is_element()) {
            pts.push((f(n, "x1"), f(n, "y1")));
            pts.push((f(n, "x2"), f(n, "y2")));
        }
        pts.sort_by(|a, b| a.partial_cmp(b).unwrap());
        pts.dedup();
        for (i, a) in pts.iter().enumerate() {
            for b in &pts[i + 1..] {
                if b.0 - a.0 >= 3.0 {
                    break;
                }
                let d = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
                assert!(d >= 3.0, "{name}: points {a:?} and {b:?} are {d} units apart");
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

/// `num` writes what formatting `round3`'s value with three decimals and trimming the zeros
/// would, "-0" never.
#[test]
fn numbers_from_thousandths_are_the_float_formatting() {
    let reference = |v: f64| {
        let r = round3(v);
        if r == 0.0 {
            return "0".to_string();
        }
        let s = format!("{r:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    let mut xs = vec![
        0.0,
        -0.0,
        0.0004,
        -0.0004,
        0.0005,
        -0.0005,
        0.001,
        -0.001,
        1.0,
        -1.0,
        1.5,
        10.25,
        0.125,
        -2.0625,
        999.9995,
        1e12,
        -1e12,
        4.5e12,
        1e300,
        -1e300,
        f64::NAN,
        f64::INFINITY,
    ];
    let mut rng = crate::test_util::Lcg(9);
    for _ in 0..200_000 {
        let seed = rng.next_u64();
        let scale = [1.0, 300.0, 1e5, 1e13][(seed >> 62) as usize];
        xs.push(((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * scale);
        // Exact thousandths and halves between them.
        xs.push((seed % 2_000_001) as f64 / 1000.0 - 1000.0);
        xs.push(((seed % 2_000_001) as f64 + 0.5) / 1000.0 - 1000.0);
    }
    for v in xs {
        assert_eq!(num(v), reference(v), "{v:e}");
    }
}
