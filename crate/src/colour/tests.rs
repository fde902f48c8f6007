use super::*;
use crate::import::{decode_image, InputFile};
use crate::options::{Options, SvgStyle};
use crate::pipeline::{generate, Card};
use crate::sample::{coloured_glb, coloured_gltf, CHECKER, COLOURED_FACTOR, COLOURED_VERTEX};

fn coloured_card(files: Vec<InputFile>, o: &Options) -> Card {
    let c = generate(&files, o).unwrap();
    let r = crate::verify::verify(&c.layout);
    assert!(r.ok, "{:?}", r.problems);
    c
}

fn glb_file() -> Vec<InputFile> {
    vec![InputFile { name: "coloured.glb".into(), bytes: coloured_glb() }]
}

/// The colour each face of the coloured model's card must have, where it is sure: `None` near
/// the edges of the boxes and of the checker's quadrants (within 1.5 cells).
fn expected(c: &Card, k: usize) -> Option<[u8; 3]> {
    let l = &c.layout;
    let f = &l.faces[k];
    if f.patch == l.ground || f.patch == l.backdrop {
        return Some([255; 3]);
    }
    let p = &c.placement;
    let g = [0, 1, 2].map(|a| f.corners3d.iter().map(|v| v[a]).sum::<f64>() / 4.0);
    let card = [0, 1, 2].map(|a| g[a] * p.cell + p.origin[a]);
    let [x, y, z] = [card[0], card[2], card[1]]; // glTF (x, y up, z front)
    let tol = 1.5 * p.cell;
    let inside = |v: f64, a: f64, b: f64| v > a + tol && v < b - tol;
    // The card stands up to a cell in front of and above the model (closed cells, DESIGN §3.2).
    let vertical = f.q % 2 != 0;
    if vertical
        && (z - 1.0).abs() < 1.5 * p.cell
        && inside(x, 0.0, 2.0)
        && inside(y, 0.0, 1.0)
        && (x - 1.0).abs() > tol
        && (y - 0.5).abs() > tol
    {
        let (u, v) = (x / 2.0, 1.0 - y);
        return Some(CHECKER[(v >= 0.5) as usize * 2 + (u >= 0.5) as usize]);
    }
    if !vertical && (y - 1.0).abs() < 1.5 * p.cell && inside(x, 0.0, 2.0) && inside(z, 0.0, 1.0) {
        return Some(COLOURED_FACTOR);
    }
    if inside(x, 3.0, 4.0) {
        return Some(COLOURED_VERTEX);
    }
    None
}

/// The PNG of the print SVG's colour layer, decoded, and its rectangle (x, y, w, h), mm.
fn svg_raster(svg: &str) -> (crate::import::surface::Image, [f64; 4]) {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let layer =
        doc.descendants().find(|n| n.attribute("id") == Some("colour")).expect("a colour layer");
    assert_eq!(
        layer.attribute(("http://www.inkscape.org/namespaces/inkscape", "groupmode")),
        Some("layer")
    );
    assert_eq!(
        layer.attribute(("http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd", "insensitive")),
        Some("true")
    );
    // Beneath the lines: the first layer.
    let first = doc.root_element().children().find(|n| n.has_tag_name("g")).unwrap();
    assert_eq!(first.attribute("id"), Some("colour"));
    let img = layer.children().find(|n| n.has_tag_name("image")).unwrap();
    let href = img.attribute(("http://www.w3.org/1999/xlink", "href")).unwrap();
    let b64 = href.strip_prefix("data:image/png;base64,").unwrap();
    use base64::Engine as _;
    let png = base64::engine::general_purpose::STANDARD.decode(b64).unwrap();
    let n = |a: &str| img.attribute(a).unwrap().parse::<f64>().unwrap();
    (decode_image(&png, u64::MAX).unwrap(), [n("x"), n("y"), n("width"), n("height")])
}

#[test]
fn known_faces_carry_the_models_colours_in_the_card_and_the_svg() {
    let o = Options { resolution: 64, ..Options::default() };
    let c = coloured_card(glb_file(), &o);
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    let cols = c.colours.as_ref().expect("a coloured model gives a coloured card");
    assert_eq!(cols.faces.len(), c.layout.faces.len());
    let mut seen = std::collections::HashMap::new();
    for k in 0..cols.faces.len() {
        if let Some(e) = expected(&c, k) {
            assert_eq!(
                cols.faces[k], e,
                "face {k} ({}, {})",
                c.layout.faces[k].col, c.layout.faces[k].row
            );
            *seen.entry(e).or_insert(0) += 1;
        }
    }
    for e in CHECKER.iter().chain([&COLOURED_FACTOR, &COLOURED_VERTEX, &[255; 3]]) {
        assert!(seen.get(e).copied().unwrap_or(0) >= 4, "colour {e:?} on too few faces: {seen:?}");
    }
    // The print SVG's raster: each face's centre pixel is its colour; ≥ 300 dpi.
    let image = image(&c.layout, cols, crate::export::COLOUR_DPI);
    let svg = crate::export::svg_coloured(&c.layout, SvgStyle::Print, "coloured", Some(&image));
    let (img, r) = svg_raster(&svg);
    let ppmm = img.width as f64 / r[2];
    assert!(ppmm >= 300.0 / 25.4 - 1e-6, "{ppmm} px/mm");
    let sheet = &c.layout.sheet;
    for (k, f) in c.layout.faces.iter().enumerate() {
        let m = sheet.to_mm(mean(&f.corners));
        let (px, py) = (((m[0] - r[0]) * ppmm) as usize, ((m[1] - r[1]) * ppmm) as usize);
        let at = 4 * (py * img.width + px);
        assert_eq!(img.rgba[at..at + 3], cols.faces[k], "face {k} in the raster");
    }
    // The 3D card: each face's four vertices carry its colour.
    let mesh = crate::folded::folded_mesh(&c.layout, Some(cols));
    let faces: Vec<usize> =
        (0..c.layout.faces.len()).filter(|&k| c.layout.faces[k].q != crate::card::HOLE).collect();
    assert_eq!(mesh.colour.len(), 4 * mesh.positions.len() / 3);
    assert_eq!(mesh.positions.len() / 3, 4 * faces.len());
    for (j, &k) in faces.iter().enumerate() {
        for v in 4 * j..4 * j + 4 {
            assert_eq!(mesh.colour[4 * v..4 * v + 3], cols.faces[k], "face {k}, vertex {v}");
        }
        for (idx, t) in [(6 * j, 0), (6 * j + 5, 3)] {
            assert_eq!(mesh.indices[idx] as usize, 4 * j + t);
        }
    }
    assert!(crate::folded::folded_mesh(&c.layout, None).colour.is_empty());
    // The other styles stay line-only.
    for style in [SvgStyle::Cutter, SvgStyle::Simulator] {
        let s = crate::export::svg_coloured(&c.layout, style, "coloured", Some(&image));
        assert!(!s.contains("<image"), "{style:?}");
    }
    // Colour changes no geometry.
    let plain = coloured_card(glb_file(), &Options { colour: false, ..o.clone() });
    assert!(plain.colours.is_none());
    assert_eq!(plain.realized, c.realized);
    assert_eq!(
        crate::export::svg(&plain.layout, SvgStyle::Print, "x"),
        crate::export::svg(&c.layout, SvgStyle::Print, "x")
    );
}

#[test]
fn paper_colour_and_a_broken_texture() {
    let o = Options { resolution: 48, paper: "#ffeedd".into(), ..Options::default() };
    let c = coloured_card(glb_file(), &o);
    let cols = c.colours.as_ref().unwrap();
    assert_eq!(cols.paper, [0xff, 0xee, 0xdd]);
    let g = c.layout.faces.iter().position(|f| f.patch == c.layout.ground).unwrap();
    assert_eq!(cols.faces[g], [0xff, 0xee, 0xdd]);
    let e = generate(&glb_file(), &Options { paper: "white".into(), ..o.clone() }).unwrap_err();
    assert_eq!(e.kind, crate::ErrorKind::Options);
    assert!(e.message.contains("paper colour 'white'") && e.message.contains("#rrggbb"), "{e}");
    // A corrupt PNG beside a .gltf: the card, a warning naming the image, no colour from it
    // (the checker face is the material's white), the other colours kept.
    let (mut json, bin) = coloured_gltf(Some("checker.png"));
    json["buffers"][0]["uri"] = serde_json::json!("coloured.bin");
    let files = vec![
        InputFile { name: "coloured.gltf".into(), bytes: serde_json::to_vec(&json).unwrap() },
        InputFile { name: "coloured.bin".into(), bytes: bin },
        InputFile { name: "checker.png".into(), bytes: b"\x89PNG\r\n\x1a\nbroken".to_vec() },
    ];
    let c = coloured_card(files, &Options { resolution: 48, ..Options::default() });
    assert!(
        c.warnings.iter().any(|w| w.contains("image 0 ('checker')") && w.contains("PNG")),
        "{:?}",
        c.warnings
    );
    let cols = c.colours.as_ref().unwrap();
    assert!(!cols.faces.iter().any(|f| CHECKER.contains(f)));
    assert!(cols.faces.contains(&COLOURED_FACTOR) && cols.faces.contains(&COLOURED_VERTEX));
}

#[test]
fn an_uncoloured_model_has_no_colours() {
    let files = vec![InputFile {
        name: "t.glb".into(),
        bytes: crate::sample::glb(&crate::sample::temple()),
    }];
    let c = coloured_card(files, &Options { resolution: 48, ..Options::default() });
    assert!(c.colours.is_none());
}

#[test]
fn indexed_and_rgb_pngs_decode_back() {
    let palette: Vec<[u8; 3]> =
        (0..300u32).map(|i| [(i % 256) as u8, (i / 256) as u8 * 40, 7]).collect();
    for (w, h, n) in [(10usize, 3usize, 30usize), (300, 1, 300)] {
        let px: Vec<u16> = (0..(w * h) as u16).collect();
        let img = decode_image(&encode_png(w, h, &px, &palette[..n]), u64::MAX).unwrap();
        let rgb: Vec<[u8; 3]> = img.rgba.chunks_exact(4).map(|p| [p[0], p[1], p[2]]).collect();
        assert_eq!(rgb, palette[..n], "{n} colours");
    }
}

#[test]
fn a_huge_sheet_gets_a_lower_resolution() {
    let o = Options {
        resolution: 32,
        sheet_width_mm: 2000.0,
        sheet_height_mm: 3000.0,
        ..Options::default()
    };
    let c = coloured_card(glb_file(), &o);
    let img = image(&c.layout, c.colours.as_ref().unwrap(), crate::export::COLOUR_DPI);
    assert!(
        img.dpi < 300.0 && (img.width * img.height) as f64 <= MAX_COLOUR_PIXELS * 1.01,
        "{} dpi",
        img.dpi
    );
    let a4 = coloured_card(glb_file(), &Options { resolution: 32, ..Options::default() });
    assert_eq!(image(&a4.layout, a4.colours.as_ref().unwrap(), 300.0).dpi, 300.0);
}

#[test]
fn an_a4_print_svg_stays_under_3_mb_even_with_a_colour_per_face() {
    // The worst case for the raster: every face a different colour (an RGB PNG), on a fine
    // grid (N = 256: small faces).
    let o = Options { resolution: 256, ..Options::default() };
    let name = "building-small-c.glb";
    let files = vec![
        InputFile { name: name.into(), bytes: crate::test_util::model_bytes(name) },
        InputFile {
            name: "Textures/colormap.png".into(),
            bytes: crate::test_util::model_bytes("Textures/colormap.png"),
        },
    ];
    let c = coloured_card(files, &o);
    let mut cols = c.colours.clone().unwrap();
    let mut x = 0x2545_f491_u32;
    for f in &mut cols.faces {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        *f = [x as u8, (x >> 8) as u8, (x >> 16) as u8];
    }
    let img = image(&c.layout, &cols, crate::export::COLOUR_DPI);
    assert_eq!(img.dpi, 300.0);
    let svg = crate::export::svg_coloured(&c.layout, SvgStyle::Print, "worst", Some(&img));
    assert!(svg.len() < 3 << 20, "{} bytes", svg.len());
    eprintln!(
        "A4, {} faces of distinct colours: print SVG {} KB",
        cols.faces.len(),
        svg.len() / 1024
    );
}

/// What `encode_png` wrote with the `png` crate before `colour::png`.
#[cfg(feature = "decoders")]
fn png_crate(w: usize, h: usize, px: &[u16], palette: &[[u8; 3]]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut enc = ::png::Encoder::new(&mut out, w as u32, h as u32);
    enc.set_depth(::png::BitDepth::Eight);
    enc.set_compression(::png::Compression::Fast);
    let data: Vec<u8> = if palette.len() <= 256 {
        enc.set_color(::png::ColorType::Indexed);
        enc.set_palette(palette.iter().flatten().copied().collect::<Vec<u8>>());
        px.iter().map(|&i| i as u8).collect()
    } else {
        enc.set_color(::png::ColorType::Rgb);
        px.iter().flat_map(|&i| palette[i as usize]).collect()
    };
    let mut wr = enc.write_header().unwrap();
    wr.write_image_data(&data).unwrap();
    wr.finish().unwrap();
    out
}

#[cfg(feature = "decoders")]
#[test]
fn the_png_writer_writes_the_bytes_the_png_crate_wrote() {
    // A pseudo-random sequence (LCG), for noise the compressor cannot shrink.
    let mut seed = 12345u32;
    let mut rand = move || {
        seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12345);
        (seed >> 16) as u16
    };
    let palette: Vec<[u8; 3]> =
        (0..400).map(|i| [(i * 7) as u8, (i * 13) as u8, (i / 2) as u8]).collect();
    let cases: Vec<(usize, usize, Vec<u16>, usize)> = vec![
        (1, 1, vec![0], 1),
        (37, 23, (0..37 * 23).map(|k| ((k % 37) / 8 + (k / 37) / 5) as u16).collect(), 9),
        (64, 48, (0..64 * 48).map(|_| rand() % 256).collect(), 256),
        (50, 30, (0..50 * 30).map(|k| (k % 300) as u16).collect(), 300),
        (64, 64, (0..64 * 64).map(|_| rand() % 400).collect(), 400),
    ];
    for (w, h, px, n) in cases {
        let ours = encode_png(w, h, &px, &palette[..n]);
        assert_eq!(ours, png_crate(w, h, &px, &palette[..n]), "{w} × {h}, {n} colours");
        let img = decode_image(&ours, u64::MAX).unwrap();
        assert_eq!((img.width, img.height), (w, h));
    }
    assert!(encode_png(0, 5, &[], &palette[..1]).is_empty());
}
