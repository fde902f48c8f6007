//! The JS API (`crate::wasm`) in a real browser: headless Chromium via wasm-bindgen-test.
//!
//!     CHROMEDRIVER=/usr/bin/chromedriver cargo test -p popup --target wasm32-unknown-unknown --test web
//!
//! The shared model is read at compile time from the repository's `tests/models/`.
#![cfg(target_arch = "wasm32")]

use js_sys::{Array, Float32Array, Object, Reflect, Uint32Array, Uint8Array, JSON};
use popup::wasm;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::closure::Closure;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

static BUILDING: &[u8] = include_bytes!("../../tests/models/building-small-b.glb");

fn get(v: &JsValue, key: &str) -> JsValue {
    Reflect::get(v, &JsValue::from_str(key)).unwrap_or_else(|_| panic!("no property {key}"))
}

fn file(name: &str, bytes: &[u8]) -> JsValue {
    let o = Object::new();
    Reflect::set(&o, &"name".into(), &name.into()).unwrap();
    Reflect::set(&o, &"bytes".into(), &Uint8Array::from(bytes)).unwrap();
    o.into()
}

fn files(list: &[(&str, &[u8])]) -> JsValue {
    let a = Array::new();
    for (n, b) in list {
        a.push(&file(n, b));
    }
    a.into()
}

fn options(json: &str) -> JsValue {
    JSON::parse(json).unwrap()
}

fn error_message(e: &JsValue) -> String {
    let err = e.dyn_ref::<js_sys::Error>().expect("errors are JS Error objects");
    String::from(err.message())
}

fn error_kind(e: &JsValue) -> String {
    get(e, "kind").as_string().unwrap_or_default()
}

/// The checks every generated card must pass at the boundary.
fn check_card(card: &JsValue) {
    let report = get(card, "report");
    assert_eq!(
        get(&report, "ok").as_bool(),
        Some(true),
        "the verifier rejected the card: {:?}",
        JSON::stringify(&get(&report, "problems")).ok()
    );

    let svg = get(card, "svg");
    for style in ["print", "cutter"] {
        let s = get(&svg, style).as_string().unwrap();
        assert!(s.contains("<svg"), "{style} SVG has no <svg>");
        for layer in ["cut", "mountain", "valley"] {
            assert!(s.contains(&format!("id=\"{layer}\"")), "{style} SVG has no {layer} layer");
        }
        assert!(s.contains("mm\""), "{style} SVG is not in millimetres");
    }
    let sim = get(&svg, "simulator").as_string().unwrap();
    assert!(sim.contains("<svg") && sim.contains("<line"));

    let fold = get(card, "fold").as_string().unwrap();
    let parsed = JSON::parse(&fold).expect("FOLD is JSON");
    assert!(get(&parsed, "vertices_coords").is_object(), "FOLD has vertices_coords");
    assert!(get(&parsed, "edges_assignment").is_object(), "FOLD has edges_assignment");

    let mesh = get(card, "mesh");
    let positions: Float32Array =
        get(&mesh, "positions").dyn_into().expect("positions is a Float32Array");
    let indices: Uint32Array = get(&mesh, "indices").dyn_into().expect("indices is a Uint32Array");
    let orientation: Uint8Array =
        get(&mesh, "orientation").dyn_into().expect("orientation is a Uint8Array");
    let patch: Uint32Array = get(&mesh, "patch").dyn_into().expect("patch is a Uint32Array");
    let lines: Float32Array = get(&mesh, "lines").dyn_into().expect("lines is a Float32Array");
    let line_kind: Uint8Array =
        get(&mesh, "lineKind").dyn_into().expect("lineKind is a Uint8Array");
    let bounds: Float32Array = get(&mesh, "bounds").dyn_into().expect("bounds is a Float32Array");
    let nv = positions.length() / 3;
    assert!(nv > 0 && positions.length().is_multiple_of(3));
    assert_eq!(orientation.length(), nv);
    assert_eq!(patch.length(), nv);
    assert!(indices.length() > 0 && indices.length().is_multiple_of(3));
    assert!(indices.to_vec().iter().all(|&i| i < nv));
    assert_eq!(lines.length() % 6, 0);
    assert_eq!(line_kind.length(), lines.length() / 6);
    assert!(line_kind.to_vec().iter().all(|&k| k <= 2));
    assert_eq!(bounds.length(), 6);
    let b = bounds.to_vec();
    assert!(b[0] <= b[3] && b[1] <= b[4] && b[2] <= b[5]);

    let ghost: Float32Array = get(card, "ghost").dyn_into().expect("ghost is a Float32Array");
    assert!(ghost.length() > 0 && ghost.length().is_multiple_of(9));

    let patches: Array = get(card, "patches").dyn_into().unwrap();
    let stats = get(card, "stats");
    let n_patches = get(&stats, "patches").as_f64().unwrap() as u32;
    assert_eq!(patches.length(), n_patches);
    assert!(n_patches >= 3, "a pop-up has ground, backdrop and something standing");
    let max_patch = patch.to_vec().into_iter().max().unwrap();
    assert!(max_patch < n_patches);
    let sheet = get(card, "sheet");
    let (w, h) =
        (get(&sheet, "widthMm").as_f64().unwrap(), get(&sheet, "heightMm").as_f64().unwrap());
    for p in patches.iter() {
        let role = get(&p, "role").as_string().unwrap();
        assert!(["ground", "backdrop", "popup"].contains(&role.as_str()));
        let outline: Array = get(&p, "outline").dyn_into().unwrap();
        assert!(outline.length() >= 1);
        for ring in outline.iter() {
            let ring: js_sys::Float64Array =
                ring.dyn_into().expect("outline rings are Float64Arrays");
            assert!(ring.length() >= 6 && ring.length().is_multiple_of(2));
            for (k, v) in ring.to_vec().into_iter().enumerate() {
                let lim = if k % 2 == 0 { w } else { h };
                assert!((-1e-6..=lim + 1e-6).contains(&v), "outline point off the sheet: {v}");
            }
        }
    }
    for key in
        ["folds", "cuts", "triangles", "resolution", "cellSizeMm", "sliversMerged", "pathWeight"]
    {
        assert!(get(&stats, key).as_f64().is_some(), "stats.{key}");
    }
    let fidelity = get(card, "fidelity");
    assert!(get(&fidelity, "meanDeviation").as_f64().is_some());
    let share = get(&fidelity, "exactShare").as_f64().unwrap();
    assert!((0.0..=1.0).contains(&share));
    let timings: Array = get(card, "timings").dyn_into().unwrap();
    assert!(timings.length() > 0);

    // The lattice frame equals the sheet's, and the cut vertices sit within their safe zones
    // (0.4 cell) of their lattice points, inside the layout.
    let frame = get(card, "frame");
    let k = get(&frame, "mmPerCell").as_f64().unwrap();
    assert_eq!(Some(k), get(&sheet, "mmPerCell").as_f64());
    let origin: Array = get(&frame, "originMm").dyn_into().unwrap();
    let (ox, oy) = (origin.get(0).as_f64().unwrap(), origin.get(1).as_f64().unwrap());
    let cv = get(card, "cutVertices");
    let lattice: js_sys::Int32Array =
        get(&cv, "lattice").dyn_into().expect("cutVertices.lattice is an Int32Array");
    let at: js_sys::Float64Array =
        get(&cv, "positionsMm").dyn_into().expect("cutVertices.positionsMm is a Float64Array");
    let on_fold: Uint8Array =
        get(&cv, "onFold").dyn_into().expect("cutVertices.onFold is a Uint8Array");
    let n = on_fold.length() as usize;
    assert!(n > 0, "a card has cut vertices");
    assert_eq!(lattice.length() as usize, 2 * n);
    assert_eq!(at.length() as usize, 2 * n);
    let (lattice, at) = (lattice.to_vec(), at.to_vec());
    let grid = get(&stats, "grid");
    let [nx, ny, nz] = ["nx", "ny", "nz"].map(|c| get(&grid, c).as_f64().unwrap() as i32);
    for j in 0..n {
        let (col, row) = (lattice[2 * j], lattice[2 * j + 1]);
        assert!(
            (0..=nx).contains(&col) && (-nz..=ny).contains(&row),
            "vertex ({col}, {row}) in the layout"
        );
        let dx = (at[2 * j] - (ox + col as f64 * k)) / k;
        let dy = (at[2 * j + 1] - (oy + row as f64 * k)) / k;
        assert!(
            dx.abs() <= 0.4 + 1e-9 && dy.abs() <= 0.4 + 1e-9,
            "vertex ({col}, {row}) off by ({dx}, {dy}) cells"
        );
    }
}

#[wasm_bindgen_test]
fn building_makes_a_verified_card() {
    let calls: Rc<RefCell<Vec<(String, f64)>>> = Rc::default();
    let sink = calls.clone();
    let record = Closure::<dyn FnMut(String, f64)>::new(move |stage: String, fraction: f64| {
        sink.borrow_mut().push((stage, fraction));
    });
    let card = wasm::generate(
        files(&[("building-small-b.glb", BUILDING)]),
        options(r#"{"resolution": 64}"#),
        record.as_ref().clone(),
        JsValue::UNDEFINED,
    )
    .map_err(|e| error_message(&e))
    .expect("building-small-b.glb makes a card");
    check_card(&card);
    assert_eq!(get(&card, "title").as_string().unwrap(), "building-small-b");
    assert_eq!(get(&get(&card, "stats"), "resolution").as_f64(), Some(64.0));
    let calls = calls.borrow();
    assert!(!calls.is_empty(), "progress was reported");
    for (stage, fraction) in calls.iter() {
        assert!(!stage.is_empty());
        assert!((0.0..=1.0).contains(fraction), "{stage}: {fraction}");
    }
}

#[wasm_bindgen_test]
fn sample_temple_makes_a_verified_card() {
    let card = wasm::generate_sample(JsValue::UNDEFINED, JsValue::UNDEFINED)
        .map_err(|e| error_message(&e))
        .expect("the sample makes a card");
    check_card(&card);
    assert_eq!(get(&card, "title").as_string().unwrap(), "temple");
    assert_eq!(get(&get(&card, "stats"), "resolution").as_f64(), Some(128.0));
}

#[wasm_bindgen_test]
fn corrupt_input_is_an_error_with_a_message() {
    // A GLB header that promises more than is there.
    let mut bytes = b"glTF".to_vec();
    bytes.extend_from_slice(&2u32.to_le_bytes());
    bytes.extend_from_slice(&4096u32.to_le_bytes());
    bytes.extend_from_slice(b"this is not a model");
    for input in [
        files(&[("broken.glb", &bytes)]),
        files(&[("noise.glb", &[7u8; 100])]),
        files(&[("empty.gltf", b"")]),
    ] {
        let err = wasm::generate(input, JsValue::UNDEFINED, JsValue::UNDEFINED, JsValue::UNDEFINED)
            .expect_err("corrupt input fails");
        let msg = error_message(&err);
        assert!(!msg.trim().is_empty(), "the error has a message");
        assert_eq!(error_kind(&err), "input", "kind of: {msg}");
    }
    // No files, or not files at all.
    let err = wasm::generate(
        Array::new().into(),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .unwrap_err();
    assert!(error_message(&err).contains("no files"));
    let err = wasm::generate(
        JsValue::from_f64(3.0),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .unwrap_err();
    assert!(!error_message(&err).is_empty());
    let no_bytes = options(r#"[{"name": "a.glb"}]"#);
    let err = wasm::generate(no_bytes, JsValue::UNDEFINED, JsValue::UNDEFINED, JsValue::UNDEFINED)
        .unwrap_err();
    assert!(error_message(&err).contains("a.glb"));
}

#[wasm_bindgen_test]
fn invalid_options_name_the_option() {
    let cases = [
        (r#"{"resolution": 8}"#, "resolution"),
        (r#"{"resolution": 100000}"#, "resolution"),
        (r#"{"resolution": "high"}"#, "resolution"),
        (r#"{"ground": 1.5}"#, "ground"),
        (r#"{"backdrop": -0.1}"#, "backdrop"),
        (r#"{"sheetWidthMm": 1}"#, "sheet width"),
        (r#"{"smoothing": -1}"#, "smoothing"),
        (r#"{"upAxis": "x"}"#, "upAxis"),
        (r#"{"resolutoin": 64}"#, "resolutoin"),
        (r#"{"limits": {"maxTriangle": 5}}"#, "limits.maxTriangle"),
    ];
    for (json, name) in cases {
        let err = wasm::generate_sample(options(json), JsValue::UNDEFINED).expect_err(json);
        let msg = error_message(&err);
        assert!(msg.contains(name), "error for {json} names {name}: {msg}");
        let kind = error_kind(&err);
        assert!(kind == "options" || kind == "limit", "kind for {json}: {kind}");
    }
    let err = wasm::generate_sample(JsValue::from_str("fast"), JsValue::UNDEFINED).unwrap_err();
    assert!(error_message(&err).contains("options"));
    let err = wasm::generate_sample(JsValue::UNDEFINED, JsValue::from_f64(1.0)).unwrap_err();
    assert!(error_message(&err).contains("onProgress"));
}

/// The box of a sheet-mm rectangle from cells (x0, s0)–(x1, s1) of a card's frame.
fn cell_rect(card: &JsValue, x0: f64, s0: f64, x1: f64, s1: f64) -> String {
    let frame = get(card, "frame");
    let k = get(&frame, "mmPerCell").as_f64().unwrap();
    let origin: Array = get(&frame, "originMm").dyn_into().unwrap();
    let (ox, oy) = (origin.get(0).as_f64().unwrap(), origin.get(1).as_f64().unwrap());
    let p = |x: f64, s: f64| format!("[{}, {}]", ox + x * k, oy + s * k);
    format!("[{}, {}, {}, {}]", p(x0, s0), p(x1, s0), p(x1, s1), p(x0, s1))
}

#[wasm_bindgen_test]
fn edits_cut_out_a_window_and_refuse_what_breaks_the_card() {
    let input = || files(&[("building-small-b.glb", BUILDING)]);
    let plain = wasm::generate(
        input(),
        options(r#"{"resolution": 64}"#),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .expect("the plain card");
    // A window in the middle of the widest wall: a 4 × 4 cell square two cells inside it.
    let patches: Array = get(&plain, "patches").dyn_into().unwrap();
    let frame = get(&plain, "frame");
    let k = get(&frame, "mmPerCell").as_f64().unwrap();
    let origin: Array = get(&frame, "originMm").dyn_into().unwrap();
    let (ox, oy) = (origin.get(0).as_f64().unwrap(), origin.get(1).as_f64().unwrap());
    let mut window = None;
    'search: for p in patches.iter() {
        if get(&p, "role").as_string().unwrap() != "popup"
            || get(&p, "orientation").as_string().unwrap() != "vertical"
        {
            continue;
        }
        // The outline in cells (x, s), all rings (even–odd).
        let rings: Vec<Vec<[f64; 2]>> = Array::from(&get(&p, "outline"))
            .iter()
            .map(|r| {
                let r = r.dyn_into::<js_sys::Float64Array>().unwrap().to_vec();
                r.chunks(2).map(|q| [(q[0] - ox) / k, (q[1] - oy) / k]).collect()
            })
            .collect();
        let inside = |x: f64, y: f64| {
            let mut c = false;
            for r in &rings {
                for i in 0..r.len() {
                    let (a, b) = (r[i], r[(i + 1) % r.len()]);
                    if (a[1] > y) != (b[1] > y)
                        && x < a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
                    {
                        c = !c;
                    }
                }
            }
            c
        };
        let (lo, hi) = rings[0].iter().fold(([f64::MAX; 2], [f64::MIN; 2]), |(lo, hi), q| {
            ([lo[0].min(q[0]), lo[1].min(q[1])], [hi[0].max(q[0]), hi[1].max(q[1])])
        });
        // A 4 × 4 cell square with two cells of wall all round it.
        for cy in (lo[1].ceil() as i32 + 2)..(hi[1].floor() as i32 - 5) {
            for cx in (lo[0].ceil() as i32 + 2)..(hi[0].floor() as i32 - 5) {
                let (x, y) = (cx as f64, cy as f64);
                let all = (0..=16).all(|a| {
                    (0..=16).all(|b| {
                        inside(x - 2.0 + a as f64 * 0.5 + 0.01, y - 2.0 + b as f64 * 0.5 + 0.01)
                    })
                });
                if all {
                    window = Some((x + 0.2, y + 0.2, x + 3.8, y + 3.8));
                    break 'search;
                }
            }
        }
    }
    let (x0, s0, x1, s1) = window.expect("a wall with room for a 4 × 4 cell window");
    let win = cell_rect(&plain, x0, s0, x1, s1);
    let card = wasm::generate(
        input(),
        options(&format!(r#"{{"resolution": 64, "edits": {{"cutouts": [{win}]}}}}"#)),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .map_err(|e| error_message(&e))
    .expect("the window is cut out");
    check_card(&card);
    assert_eq!(get(&get(&card, "report"), "holes").as_f64(), Some(16.0), "a 4 × 4 window");
    assert_eq!(
        get(&get(&get(&card, "options"), "edits"), "cutouts").dyn_into::<Array>().unwrap().length(),
        1
    );

    // A second cut-out over the card's corner is refused and named.
    let grid = get(&get(&plain, "stats"), "grid");
    let nz = get(&grid, "nz").as_f64().unwrap();
    let corner = cell_rect(&plain, -2.0, -nz - 2.0, 3.0, -nz + 3.0);
    let err = wasm::generate(
        input(),
        options(&format!(r#"{{"resolution": 64, "edits": {{"cutouts": [{win}, {corner}]}}}}"#)),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .expect_err("a cut-out on the outer edge is refused");
    let msg = error_message(&err);
    assert!(msg.contains("cut-out 2") && msg.contains("outer edge"), "{msg}");
    assert_eq!(error_kind(&err), "options");

    // Moving a vertex that is not on a cut: refused with the vertex named. Moving a cut vertex:
    // a new, verified card.
    let cv = get(&plain, "cutVertices");
    let lattice = get(&cv, "lattice").dyn_into::<js_sys::Int32Array>().unwrap().to_vec();
    let on_cut = |c: i32, r: i32| lattice.chunks(2).any(|p| p[0] == c && p[1] == r);
    let (c, r) = (1..)
        .flat_map(|c| (-(nz as i32) + 1..0).map(move |r| (c, r)))
        .find(|&(c, r)| !on_cut(c, r))
        .unwrap();
    let err = wasm::generate(
        input(),
        options(&format!(r#"{{"resolution": 64, "edits": {{"moves": [{{"col": {c}, "row": {r}, "toMm": [50, 50]}}]}}}}"#)),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .expect_err("a vertex off the cuts cannot move");
    assert!(
        error_message(&err).contains(&format!("vertex ({c}, {r}) is not on a cut line")),
        "{}",
        error_message(&err)
    );
    let (c, r) = (lattice[0], lattice[1]);
    let moved = wasm::generate(
        input(),
        options(&format!(r#"{{"resolution": 64, "edits": {{"moves": [{{"col": {c}, "row": {r}, "toMm": [{}, {}]}}]}}}}"#, ox + c as f64 * k + 1.0, oy + r as f64 * k)),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .map_err(|e| error_message(&e))
    .expect("a cut vertex moves");
    check_card(&moved);
}

#[wasm_bindgen_test]
fn sheet_frame_is_the_frame_of_generate() {
    for json in [
        r#"{"resolution": 48}"#,
        r#"{"resolution": 48, "sheetWidthMm": 210, "sheetHeightMm": 148, "marginMm": 4}"#,
    ] {
        let card = wasm::generate_sample(options(json), JsValue::UNDEFINED).expect(json);
        let o = get(&card, "options");
        let grid = get(&get(&card, "stats"), "grid");
        let [nx, ny, nz] = ["nx", "ny", "nz"].map(|c| get(&grid, c).as_f64().unwrap() as u32);
        let f = wasm::sheet_frame(
            nx,
            ny,
            nz,
            get(&o, "sheetWidthMm").as_f64().unwrap(),
            get(&o, "sheetHeightMm").as_f64().unwrap(),
            get(&o, "marginMm").as_f64().unwrap(),
        )
        .unwrap();
        assert_eq!(
            JSON::stringify(&f).unwrap(),
            JSON::stringify(&get(&card, "frame")).unwrap(),
            "{json}"
        );
    }
    assert!(wasm::sheet_frame(0, 1, 1, 210.0, 297.0, 10.0).is_err());
}

#[wasm_bindgen_test]
fn defaults_and_version() {
    let d = wasm::default_options();
    assert_eq!(get(&d, "resolution").as_f64(), Some(128.0));
    assert!(get(&d, "sheetWidthMm").as_f64().is_some());
    assert_eq!(get(&d, "marginMm").as_f64(), Some(10.0));
    assert_eq!(get(&d, "minFeatureMm").as_f64(), Some(1.0));
    assert!(get(&get(&d, "edits"), "cutouts").is_object());
    assert!(!wasm::version().is_empty());
}

#[wasm_bindgen_test]
fn a_coloured_model_returns_its_colours() {
    static TEXTURE: &[u8] = include_bytes!("../../tests/models/Textures/colormap.png");
    let list = [("building-small-b.glb", BUILDING), ("Textures/colormap.png", TEXTURE)];
    let card = wasm::generate(
        files(&list),
        options(r#"{"resolution": 64}"#),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .map_err(|e| error_message(&e))
    .expect("a card");
    check_card(&card);
    assert_eq!(get(&card, "warnings").dyn_into::<Array>().unwrap().length(), 0);
    let colour = get(&card, "colour");
    let faces = get(&colour, "faces").dyn_into::<Uint8Array>().unwrap().to_vec();
    let grid = get(&get(&card, "stats"), "grid");
    let n = |k: &str| get(&grid, k).as_f64().unwrap() as usize;
    assert_eq!(faces.len(), 3 * n("nx") * (n("ny") + n("nz")));
    assert!(
        faces.chunks_exact(3).any(|c| c != [255, 255, 255]),
        "some face has the model's colour"
    );
    let png = get(&colour, "png").dyn_into::<Uint8Array>().unwrap().to_vec();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
    assert_eq!(get(&colour, "dpi").as_f64(), Some(300.0));
    let print = get(&get(&card, "svg"), "print").as_string().unwrap();
    assert!(print.contains(r#"<g id="colour""#) && print.contains("data:image/png;base64,"));
    let mesh = get(&card, "mesh");
    let verts = get(&mesh, "positions").dyn_into::<Float32Array>().unwrap().length();
    assert_eq!(get(&mesh, "colour").dyn_into::<Uint8Array>().unwrap().length(), verts / 3 * 4);
    // Off: no colour, the same card; without the texture: a warning naming it.
    let off = wasm::generate(
        files(&list),
        options(r#"{"resolution": 64, "colour": false}"#),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .expect("a card");
    assert!(get(&off, "colour").is_null());
    assert!(get(&get(&off, "mesh"), "colour").is_undefined());
    assert_eq!(
        get(&get(&off, "stats"), "patches").as_f64(),
        get(&get(&card, "stats"), "patches").as_f64()
    );
    let bare = wasm::generate(
        files(&list[..1]),
        options(r#"{"resolution": 64}"#),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .expect("a card");
    let w = get(&bare, "warnings").dyn_into::<Array>().unwrap();
    assert!(w.get(0).as_string().unwrap().contains("Textures/colormap.png"));
    let err = wasm::generate(
        files(&list),
        options(r##"{"paper": "#12345"}"##),
        JsValue::UNDEFINED,
        JsValue::UNDEFINED,
    )
    .expect_err("a bad paper colour");
    assert_eq!(error_kind(&err), "options");
}

#[wasm_bindgen_test]
fn images_decoded_by_the_browser_give_the_same_card() {
    // The page's generator module has no image decoders: it lists the images (modelImages),
    // the browser decodes them and generate takes the pixels. Here the Rust decoder stands in
    // for the browser's; the card must be the one this module makes decoding them itself.
    static TEXTURE: &[u8] = include_bytes!("../../tests/models/Textures/colormap.png");
    let list = [("building-small-b.glb", BUILDING), ("Textures/colormap.png", TEXTURE)];
    let opts = r#"{"resolution": 64}"#;
    let listed = wasm::model_images(files(&list), options(opts)).expect("a list");
    let listed = listed.dyn_into::<Array>().unwrap();
    assert_eq!(listed.length(), 1);
    let image = listed.get(0);
    assert_eq!(get(&image, "index").as_f64(), Some(0.0));
    assert_eq!(get(&image, "mime").as_string().as_deref(), Some("image/png"));
    assert!(get(&image, "label").as_string().unwrap().starts_with("image 0"));
    assert_eq!(get(&image, "bytes").dyn_into::<Uint8Array>().unwrap().to_vec(), TEXTURE);
    let img = popup::import::decode_image(TEXTURE, u64::MAX).unwrap();
    assert_eq!(get(&image, "width").as_f64(), Some(img.width as f64));
    assert_eq!(get(&image, "height").as_f64(), Some(img.height as f64));
    let decoded = Object::new();
    Reflect::set(&decoded, &"index".into(), &0.into()).unwrap();
    Reflect::set(&decoded, &"width".into(), &(img.width as u32).into()).unwrap();
    Reflect::set(&decoded, &"height".into(), &(img.height as u32).into()).unwrap();
    let rgba = js_sys::Uint8ClampedArray::from(&img.rgba[..]);
    Reflect::set(&decoded, &"rgba".into(), &rgba).unwrap();
    let given = wasm::generate(
        files(&list),
        options(opts),
        JsValue::UNDEFINED,
        Array::of1(&decoded).into(),
    )
    .map_err(|e| error_message(&e))
    .expect("a card");
    let here = wasm::generate(files(&list), options(opts), JsValue::UNDEFINED, JsValue::UNDEFINED)
        .expect("a card");
    let faces = |c: &JsValue| get(&get(c, "colour"), "faces").dyn_into::<Uint8Array>().unwrap();
    assert_eq!(faces(&given).to_vec(), faces(&here).to_vec());
    assert_eq!(get(&given, "warnings").dyn_into::<Array>().unwrap().length(), 0);
    // One the browser could not decode: a warning that names it and says why.
    let failed = options(
        r#"[{"index": 0, "error": "its PNG data is broken (the browser could not decode it: no)"}]"#,
    );
    let card = wasm::generate(files(&list), options(opts), JsValue::UNDEFINED, failed).unwrap();
    let w = get(&card, "warnings").dyn_into::<Array>().unwrap().get(0).as_string().unwrap();
    assert!(w.starts_with("image 0") && w.contains("the browser could not decode it"), "{w}");
    // Not an array, or an entry without pixels: an input error naming it.
    let err =
        wasm::generate(files(&list), options(opts), JsValue::UNDEFINED, 7.into()).unwrap_err();
    assert_eq!(error_kind(&err), "input");
    let bad = options(r#"[{"index": 0, "width": 512, "height": 512}]"#);
    let err = wasm::generate(files(&list), options(opts), JsValue::UNDEFINED, bad).unwrap_err();
    assert!(error_message(&err).contains("images[0]"), "{}", error_message(&err));
    // Colour off: nothing to decode.
    let off = wasm::model_images(files(&list), options(r#"{"colour": false}"#)).unwrap();
    assert_eq!(off.dyn_into::<Array>().unwrap().length(), 0);
}
