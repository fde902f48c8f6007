//! The JavaScript API (DESIGN §5): a thin layer over [`crate::pipeline`] for the page and its
//! Web Worker. No algorithm lives here; this module only converts values at the boundary.
//!
//! - `generate(files, options?, onProgress?, images?)` runs the pipeline on dropped files,
//!   with the texture images the browser decoded (`modelImages(files, options?)` lists them);
//! - `generateSample(options?, onProgress?)` runs it on the procedural temple of
//!   [`crate::sample::temple`] (the page's built-in sample);
//! - `cardFile(key, kind)` builds one of a card's files (the zips `separate`,
//!   `print-cut-silhouette`, `print-cut-cricut`, or `fold-simulator`, the FOLD file for
//!   Origami Simulator) when it is asked for, from the layout this module holds for the last
//!   [`HELD_CARDS`] cards it made (`CardResult.cardKey`);
//! - `defaultOptions()` and `version()`.
//!
//! Every failure comes back as a JS `Error` carrying the Rust message and a `kind`
//! (`input`, `unsupported`, `limit`, `options`, `internal`). Large arrays (the render mesh and
//! the ghost) are typed arrays built with `js_sys`, ready to be transferred between threads.

// Without `generator` (the renderer's module) only the small helpers are exported; the
// conversions they do not use are left for the linker to drop.
#![cfg_attr(not(feature = "generator"), allow(dead_code, unused_imports))]

use crate::error::{Error, ErrorKind};
use crate::export::{self, Part};
use crate::folded::{folded_mesh, FoldedMesh};
use crate::import::surface::Image;
use crate::import::DecodedImages;
use crate::lattice::cut_graph;
use crate::layout::Vertices;
use crate::options::{Limits, Options, SvgStyle};
use crate::pipeline::{self, Card, InputFile};
use js_sys::{
    Array, Float32Array, Float64Array, Function, Int32Array, Object, Reflect, Uint32Array,
    Uint8Array,
};
use serde::Serialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_namespace = console, js_name = error)]
    fn console_error(message: &str);
}

/// The TypeScript types of the results, written into `pkg/popup.d.ts`.
mod types;

// ---------------------------------------------------------------------------------------------
// Errors and panics

/// A JS `Error` with the message and a `kind` property.
fn js_error(e: &Error) -> JsValue {
    let err = js_sys::Error::new(&e.message);
    let kind = match e.kind {
        ErrorKind::Input => "input",
        ErrorKind::Unsupported => "unsupported",
        ErrorKind::Limit => "limit",
        ErrorKind::Options => "options",
        ErrorKind::Internal => "internal",
    };
    let _ = Reflect::set(&err, &"kind".into(), &kind.into());
    err.into()
}

/// Installs (once) a panic hook that leaves the message where the caller can read it after
/// the trap (`globalThis.__popupPanic`) and logs it: a panic is a bug, and the wasm instance
/// is unusable after one, so the worker reports it and starts afresh.
fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            let msg = info.to_string();
            let _ =
                Reflect::set(&js_sys::global(), &"__popupPanic".into(), &JsValue::from_str(&msg));
            console_error(&format!("popup panicked: {msg}"));
        }));
    });
}

// ---------------------------------------------------------------------------------------------
// Inputs

fn input_err(msg: impl Into<String>) -> JsValue {
    js_error(&Error::input(msg))
}

fn options_err(msg: impl Into<String>) -> JsValue {
    js_error(&Error::options(msg))
}

/// Reads `InputFile[]` (also accepts a single `InputFile`).
fn read_files(files: &JsValue) -> Result<Vec<InputFile>, JsValue> {
    let list: Vec<JsValue> = if Array::is_array(files) {
        Array::from(files).iter().collect()
    } else if files.is_object() {
        vec![files.clone()]
    } else {
        return Err(input_err("no files given: pass an array of {name, bytes} objects"));
    };
    if list.is_empty() {
        return Err(input_err("no files given: drop a .glb, a .gltf with its .bin files, an .obj with its .mtl, an .stl, or a .zip of one"));
    }
    let mut out = Vec::with_capacity(list.len());
    for (i, item) in list.iter().enumerate() {
        if !item.is_object() {
            return Err(input_err(format!("file {i} is not an object with name and bytes")));
        }
        let name = Reflect::get(item, &"name".into()).ok().and_then(|v| v.as_string()).ok_or_else(
            || input_err(format!("file {i} has no name: give each file a string `name`")),
        )?;
        let bytes = Reflect::get(item, &"bytes".into()).unwrap_or(JsValue::UNDEFINED);
        let bytes = if let Some(a) = bytes.dyn_ref::<Uint8Array>() {
            a.to_vec()
        } else if let Some(b) = bytes.dyn_ref::<js_sys::ArrayBuffer>() {
            Uint8Array::new(b).to_vec()
        } else {
            return Err(input_err(format!(
                "file '{name}' has no bytes: give `bytes` as a Uint8Array or an ArrayBuffer"
            )));
        };
        out.push(InputFile { name, bytes });
    }
    Ok(out)
}

/// Reads `DecodedImage[]` (absent: none).
fn read_images(images: &JsValue) -> Result<DecodedImages, JsValue> {
    let mut out = DecodedImages::new();
    if images.is_undefined() || images.is_null() {
        return Ok(out);
    }
    if !Array::is_array(images) {
        return Err(input_err(
            "images must be an array of {index, width, height, rgba} or {index, error} objects \
             (decodeImages gives one)",
        ));
    }
    for (k, item) in Array::from(images).iter().enumerate() {
        let get = |key: &str| Reflect::get(&item, &key.into()).unwrap_or(JsValue::UNDEFINED);
        let count = |key: &str| {
            get(key).as_f64().filter(|v| v.fract() == 0.0 && *v >= 0.0 && *v < 4294967296.0)
        };
        let Some(index) = count("index") else {
            return Err(input_err(format!(
                "images[{k}] has no index: give each decoded image the `index` of its ModelImage"
            )));
        };
        let index = index as usize;
        if let Some(why) = get("error").as_string() {
            out.insert(index, Err(why));
            continue;
        }
        let (Some(width), Some(height)) = (count("width"), count("height")) else {
            return Err(input_err(format!(
                "images[{k}] (image {index}) has no width and height: give them in pixels, or \
                 an `error` saying why it was not decoded"
            )));
        };
        let rgba = get("rgba");
        let rgba = if let Some(a) = rgba.dyn_ref::<Uint8Array>() {
            a.to_vec()
        } else if let Some(a) = rgba.dyn_ref::<js_sys::Uint8ClampedArray>() {
            a.to_vec()
        } else {
            return Err(input_err(format!(
                "images[{k}] (image {index}) has no pixels: give `rgba` as a Uint8Array or a \
                 Uint8ClampedArray (ImageData.data)"
            )));
        };
        let (width, height) = (width as usize, height as usize);
        out.insert(index, Ok(Image { width, height, rgba }));
    }
    Ok(out)
}

/// The names of a struct's fields as serialized (camelCase), from its default value.
fn field_names<T: Serialize>(value: &T) -> Vec<String> {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::Object(map)) => map.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

fn check_known_keys(obj: &JsValue, known: &[String], prefix: &str) -> Result<(), JsValue> {
    for key in Object::keys(obj.unchecked_ref::<Object>()).iter() {
        let key = key.as_string().unwrap_or_default();
        if !known.contains(&key) {
            return Err(options_err(format!(
                "unknown option '{prefix}{key}': known options are {}",
                known.iter().map(|k| format!("{prefix}{k}")).collect::<Vec<_>>().join(", ")
            )));
        }
    }
    Ok(())
}

/// Reads `GenerateOptions`: unknown keys and values of the wrong type are errors that name the
/// option; ranges are checked by [`Options::validate`].
fn read_options(options: &JsValue) -> Result<Options, JsValue> {
    if options.is_null() || options.is_undefined() {
        return Ok(Options::default());
    }
    if !options.is_object() || Array::is_array(options) {
        return Err(options_err("options must be an object such as {resolution: 128}"));
    }
    check_known_keys(options, &field_names(&Options::default()), "")?;
    let limits = Reflect::get(options, &"limits".into()).unwrap_or(JsValue::UNDEFINED);
    if !(limits.is_undefined() || limits.is_null()) {
        if !limits.is_object() || Array::is_array(&limits) {
            return Err(options_err(
                "option 'limits' must be an object such as {maxResolution: 512}",
            ));
        }
        check_known_keys(&limits, &field_names(&Limits::default()), "limits.")?;
    }
    // Each option alone first, so that a wrong type is reported with the option's name.
    for key in Object::keys(options.unchecked_ref::<Object>()).iter() {
        let value = Reflect::get(options, &key).unwrap_or(JsValue::UNDEFINED);
        if value.is_undefined() {
            continue;
        }
        let one = Object::new();
        let _ = Reflect::set(&one, &key, &value);
        if let Err(e) = serde_wasm_bindgen::from_value::<Options>(one.into()) {
            let key = key.as_string().unwrap_or_default();
            let shown = js_sys::JSON::stringify(&value)
                .ok()
                .and_then(|s| s.as_string())
                .unwrap_or_else(|| format!("{value:?}"));
            return Err(options_err(format!("option '{key}' has an invalid value {shown}: {e}")));
        }
    }
    let opts: Options = serde_wasm_bindgen::from_value(options.clone())
        .map_err(|e| options_err(format!("invalid options: {e}")))?;
    opts.validate().map_err(|e| js_error(&e))?;
    Ok(opts)
}

/// The model's name without directory and extension: the `.gltf`, `.glb`, `.obj`, `.stl` or
/// `.zip` among the files (the first kind found, in that order).
fn title_of(files: &[InputFile]) -> String {
    let pick = [[".gltf", ".glb"], [".obj", ".stl"], [".zip", ".zip"]]
        .iter()
        .find_map(|exts| {
            files.iter().find(|f| {
                let n = f.name.to_ascii_lowercase();
                exts.iter().any(|e| n.ends_with(e))
            })
        })
        .or(files.first());
    let name = pick.map(|f| f.name.as_str()).unwrap_or("card");
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    let stem = match base.rfind('.') {
        Some(i) if i > 0 => &base[..i],
        _ => base,
    };
    if stem.is_empty() {
        "card".to_string()
    } else {
        stem.to_string()
    }
}

// ---------------------------------------------------------------------------------------------
// Outputs

fn set(obj: &Object, key: &str, value: impl Into<JsValue>) {
    let _ = Reflect::set(obj, &JsValue::from_str(key), &value.into());
}

fn to_js<T: Serialize + ?Sized>(value: &T) -> JsValue {
    let ser = serde_wasm_bindgen::Serializer::json_compatible();
    value.serialize(&ser).unwrap_or(JsValue::NULL)
}

fn mesh_to_js(m: &FoldedMesh) -> Object {
    let o = Object::new();
    set(&o, "positions", Float32Array::from(&m.positions[..]));
    set(&o, "orientation", Uint8Array::from(&m.orientation[..]));
    set(&o, "patch", Uint32Array::from(&m.patch[..]));
    set(&o, "indices", Uint32Array::from(&m.indices[..]));
    set(&o, "lines", Float32Array::from(&m.lines[..]));
    set(&o, "lineKind", Uint8Array::from(&m.line_kind[..]));
    set(&o, "bounds", Float32Array::from(&m.bounds[..]));
    if !m.colour.is_empty() {
        set(&o, "colour", Uint8Array::from(&m.colour[..]));
    }
    o
}

fn sheet_mm(layout: &crate::layout::Layout, p: [f64; 2]) -> [f64; 2] {
    layout.sheet.to_mm(p)
}

// ---------------------------------------------------------------------------------------------
// The cards' zips, built on download (issue 25)

/// How many of the last cards made this module holds the layout of, for their zips: the one
/// on screen and the one before it (a card shown again from the page's history, or made in
/// another worker, is made again for its zip; the same options give the same card).
pub const HELD_CARDS: usize = 2;

/// What a card's files built on download are built from.
struct HeldCard {
    key: u32,
    layout: crate::layout::Layout,
    colours: Option<crate::colour::Colours>,
    perforate: Option<export::Perforation>,
    placement: crate::voxelize::Placement,
    title: String,
}

thread_local! {
    /// The last [`HELD_CARDS`] cards, oldest first, and the next card's key.
    static HELD: std::cell::RefCell<(Vec<HeldCard>, u32)> = const { std::cell::RefCell::new((Vec::new(), 1)) };
}

/// Holds `card`'s layout for its zips, the oldest held dropped; returns its key.
fn hold(card: Card, options: &Options, title: &str) -> u32 {
    HELD.with(|h| {
        let (list, next) = &mut *h.borrow_mut();
        let key = *next;
        *next = next.wrapping_add(1).max(1);
        if list.len() >= HELD_CARDS {
            list.remove(0);
        }
        list.push(HeldCard {
            key,
            layout: card.layout,
            colours: card.colours,
            perforate: options.perforate,
            placement: card.placement,
            title: title.to_string(),
        });
        key
    })
}

/// One of a card's files built on download, built now from the layout held under `key` (the
/// card's `cardKey`): `kind` is `separate`, `print-cut-silhouette`, `print-cut-cricut` (zips)
/// or `fold-simulator` (the FOLD file for Origami Simulator, UTF-8 JSON). `undefined` when the
/// card is no longer held (this module has made [`HELD_CARDS`] cards since, or is another
/// instance): make the card again with the same files and options, then ask again with its
/// key. Throws a `PopupError` of kind `options` when the card cannot take a print-then-cut
/// zip (`printCut[machine].error`) or `kind` is unknown.
#[cfg(feature = "generator")]
#[wasm_bindgen(js_name = cardFile, unchecked_return_type = "Uint8Array | undefined")]
pub fn card_file(
    key: u32,
    #[wasm_bindgen(unchecked_param_type = "FileKind")] kind: &str,
) -> Result<JsValue, JsValue> {
    install_panic_hook();
    let kind = export::CardFile::parse(kind).map_err(|e| js_error(&e))?;
    HELD.with(|h| {
        let (list, _) = &*h.borrow();
        let Some(c) = list.iter().find(|c| c.key == key) else {
            return Ok(JsValue::UNDEFINED);
        };
        let bytes = kind
            .build(
                &c.layout,
                &c.title,
                c.colours.as_ref(),
                c.perforate.as_ref(),
                Some(&c.placement),
            )
            .map_err(|e| js_error(&e))?;
        Ok(Uint8Array::from(&bytes[..]).into())
    })
}

/// The card as JS, its layout then held for its zips ([`hold`]).
fn card_to_js(card: Card, options: &Options, title: &str) -> Result<JsValue, JsValue> {
    let out = card_fields(&card, options, title)?;
    set(&out, "cardKey", hold(card, options, title));
    Ok(out.into())
}

fn card_fields(card: &Card, options: &Options, title: &str) -> Result<Object, JsValue> {
    let layout = &card.layout;
    let mesh = folded_mesh(layout, card.colours.as_ref());
    let out = Object::new();
    set(&out, "title", title);

    let image = card.colours.as_ref().map(|c| crate::colour::image(layout, c, export::COLOUR_DPI));
    let svg = Object::new();
    let perforate = options.perforate.as_ref();
    for style in SvgStyle::ALL {
        let text = export::svg_part(layout, style, title, image.as_ref(), perforate, Part::All);
        set(&svg, style.name(), text);
    }
    set(&out, "svg", svg);
    set(&out, "dxf", export::dxf(layout, perforate, Part::All));
    // The zips are built on download (`cardFile`); only whether each machine's print then cut
    // fits is told now (a check of the card's rectangle: no file written).
    let print_cut = Object::new();
    for m in export::PrintCutMachine::ALL {
        let o = Object::new();
        match export::CardFile::PrintCut(m).check(layout) {
            Ok(()) => set(&o, "error", JsValue::NULL),
            Err(e) => set(&o, "error", e.message),
        }
        set(&print_cut, m.name(), o);
    }
    set(&out, "printCut", print_cut);
    match (&card.colours, &image) {
        (Some(c), Some(img)) => {
            let o = Object::new();
            let flat: Vec<u8> = c.faces.iter().flatten().copied().collect();
            set(&o, "faces", Uint8Array::from(&flat[..]));
            set(&o, "paper", to_js(&c.paper));
            set(&o, "png", Uint8Array::from(&img.png[..]));
            set(&o, "rectMm", to_js(&img.rect_mm));
            set(&o, "dpi", img.dpi);
            set(&out, "colour", o);
        }
        _ => set(&out, "colour", JsValue::NULL),
    }
    set(&out, "warnings", to_js(&card.warnings));
    match &layout.message {
        Some(m) => {
            let o = Object::new();
            let (a, b) = (
                sheet_mm(layout, [m.bounds[0], m.bounds[1]]),
                sheet_mm(layout, [m.bounds[2], m.bounds[3]]),
            );
            set(&o, "on", to_js(&m.on));
            set(&o, "mode", to_js(&m.mode));
            set(&o, "sizeMm", m.size_mm);
            set(&o, "fromEdgeMm", m.from_edge_mm);
            set(&o, "bridgeMm", m.bridge_mm);
            set(&o, "boundsMm", to_js(&[a[0], a[1], b[0], b[1]]));
            set(&o, "letters", m.glyphs.len() as u32);
            set(&o, "pieces", m.pieces.len() as u32);
            set(&out, "message", o);
        }
        None => set(&out, "message", JsValue::NULL),
    }
    set(&out, "fold", export::fold_file_placed(layout, title, &card.placement));
    set(&out, "pdf", Uint8Array::from(&export::pdf_coloured(layout, title, image.as_ref())[..]));

    let mesh_triangles = mesh.indices.len() / 3;
    set(&out, "mesh", mesh_to_js(&mesh));
    set(&out, "ghost", Float32Array::from(&card.ghost[..]));

    let sheet = &layout.sheet;
    let patches = Array::new();
    for (index, p) in layout.patches.iter().enumerate() {
        let o = Object::new();
        set(&o, "index", index as u32);
        set(&o, "orientation", to_js(&p.orientation));
        let role = if index as u32 == layout.ground {
            "ground"
        } else if index as u32 == layout.backdrop {
            "backdrop"
        } else {
            "popup"
        };
        set(&o, "role", role);
        let loops = Array::new();
        for ring in &layout.outline(index) {
            let mut flat = Vec::with_capacity(ring.len() * 2);
            for &pt in ring {
                flat.extend_from_slice(&sheet.to_mm(pt));
            }
            loops.push(&Float64Array::from(&flat[..]));
        }
        set(&o, "outline", loops);
        patches.push(&o);
    }
    set(&out, "patches", patches);

    let s = Object::new();
    set(&s, "widthMm", sheet.width_mm);
    set(&s, "heightMm", sheet.height_mm);
    set(&s, "mmPerCell", sheet.mm_per_cell);
    let origin = Array::new();
    origin.push(&sheet.origin_mm[0].into());
    origin.push(&sheet.origin_mm[1].into());
    set(&s, "originMm", origin);
    set(&out, "sheet", s);
    let frame = Object::new();
    set(&frame, "mmPerCell", sheet.mm_per_cell);
    set(&frame, "originMm", Array::of2(&sheet.origin_mm[0].into(), &sheet.origin_mm[1].into()));
    set(&out, "frame", frame);
    set(&out, "cutVertices", cut_vertices_to_js(card));

    set(&out, "fidelity", to_js(&card.fidelity));
    set(&out, "view", to_js(&card.view));
    set(&out, "openings", to_js(&card.openings));
    set(&out, "held", to_js(&card.held));
    set(&out, "cost", to_js(&card.cost));
    set(&out, "budget", to_js(&card.budget));
    set(&out, "report", to_js(&card.report));
    set(&out, "timings", to_js(&card.timings));

    let stats = Object::new();
    set(&stats, "patches", layout.patches.len() as u32);
    set(&stats, "folds", (layout.mountains.len() + layout.valleys.len()) as u32);
    set(&stats, "mountains", layout.mountains.len() as u32);
    set(&stats, "valleys", layout.valleys.len() as u32);
    set(&stats, "cuts", layout.cuts.len() as u32);
    set(&stats, "triangles", card.triangles as u32);
    set(&stats, "resolution", options.resolution);
    set(&stats, "cellSizeMm", sheet.mm_per_cell);
    set(&stats, "cellSize", card.cell_size);
    let grid = Object::new();
    set(&grid, "nx", layout.dims.nx as u32);
    set(&grid, "ny", layout.dims.ny as u32);
    set(&grid, "nz", layout.dims.nz as u32);
    set(&stats, "grid", grid);
    set(&stats, "meshTriangles", mesh_triangles as u32);
    set(&stats, "sliversMerged", card.slivers_merged as u32);
    set(&stats, "pathWeight", card.path_weight);
    set(&out, "stats", stats);

    set(&out, "options", to_js(options));
    Ok(out)
}

/// The lattice vertices on cut lines of the card, with their positions after refinement (read
/// back from the layout's face corners), for picking a vertex to move in the page.
fn cut_vertices_to_js(card: &Card) -> Object {
    let layout = &card.layout;
    let d = layout.dims;
    let mut v = Vertices::lattice(d);
    for f in &layout.faces {
        let (i, m) = (f.col as usize, f.row);
        for (k, (di, dm)) in [(0, 0), (1, 0), (1, 1), (0, 1)].into_iter().enumerate() {
            let idx = v.index(i + di, m + dm);
            v.pos[idx] = f.corners[k];
        }
    }
    let g = cut_graph(&card.realized, &v);
    let (mut lattice, mut mm, mut on_fold) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..=d.nx {
        for m in d.m_min()..=d.m_end() {
            let k = v.index(i, m);
            if g.deg[k] == 0 {
                continue;
            }
            lattice.extend_from_slice(&[i as i32, m]);
            mm.extend_from_slice(&layout.sheet.to_mm(v.pos[k]));
            on_fold.push(g.on_fold[k] as u8);
        }
    }
    let o = Object::new();
    set(&o, "lattice", Int32Array::from(&lattice[..]));
    set(&o, "positionsMm", Float64Array::from(&mm[..]));
    set(&o, "onFold", Uint8Array::from(&on_fold[..]));
    o
}

fn progress_fn(on_progress: &Option<Function>) -> impl FnMut(&'static str, f64) + '_ {
    move |stage, fraction| {
        if let Some(f) = on_progress {
            // A throwing callback must not stop the run.
            let _ =
                f.call2(&JsValue::NULL, &JsValue::from_str(stage), &JsValue::from_f64(fraction));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Exports

#[cfg(feature = "generator")]
/// Makes a pop-up card from a glTF model: one `.glb`, or one `.gltf` with its `.bin` files.
/// Texture images are taken from `images`, decoded by the browser: the page's generator
/// module (`web/pkg`) has no image decoders of its own. `decodeImages(modelImages(files,
/// options))` (`web/images.js`) makes them; an image not given is left out of the card's
/// colour, with a warning that names it (a module built with the `decoders` feature decodes
/// it instead).
/// Throws a `PopupError` (with `kind`) if the files cannot be read or an option is invalid.
#[allow(non_snake_case)]
#[wasm_bindgen(js_name = generate, unchecked_return_type = "CardResult")]
pub fn generate(
    #[wasm_bindgen(unchecked_param_type = "InputFile[]")] files: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "GenerateOptions")] options: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "ProgressCallback")] onProgress: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "DecodedImage[]")] images: JsValue,
) -> Result<JsValue, JsValue> {
    install_panic_hook();
    let files = read_files(&files)?;
    let options = read_options(&options)?;
    let on_progress = callback(onProgress)?;
    let images = read_images(&images)?;
    let title = title_of(&files);
    let mut progress = progress_fn(&on_progress);
    let card = pipeline::generate_decoded(&files, images, &options, &mut progress)
        .map_err(|e| js_error(&e))?;
    card_to_js(card, &options, &title)
}

#[cfg(feature = "generator")]
/// The texture images the model may use, as its files hold them (from the GLB, data URIs or
/// the files given), each once, for the browser to decode (`decodeImages`, `web/images.js`) and
/// `generate` to take. Images that cannot be used (missing, over `limits.maxImageBytes` or
/// `maxImagePixels`, neither PNG nor JPEG) are left out; `generate` names them in warnings.
/// None when `options.colour` is false. Throws as `generate` does on a model it cannot read.
#[wasm_bindgen(js_name = modelImages, unchecked_return_type = "ModelImage[]")]
pub fn model_images(
    #[wasm_bindgen(unchecked_param_type = "InputFile[]")] files: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "GenerateOptions")] options: JsValue,
) -> Result<JsValue, JsValue> {
    install_panic_hook();
    let files = read_files(&files)?;
    let options = read_options(&options)?;
    let list = Array::new();
    if !options.colour {
        return Ok(list.into());
    }
    let images =
        crate::import::encoded_images(&files, &options.limits).map_err(|e| js_error(&e))?;
    for img in &images {
        let o = Object::new();
        set(&o, "index", img.index as u32);
        set(&o, "label", img.label.as_str());
        set(&o, "mime", img.mime);
        set(&o, "width", img.width);
        set(&o, "height", img.height);
        set(&o, "bytes", Uint8Array::from(&img.bytes[..]));
        list.push(&o);
    }
    Ok(list.into())
}

#[cfg(feature = "generator")]
/// Makes the card of the built-in sample, a procedural temple (no file involved).
#[allow(non_snake_case)]
#[wasm_bindgen(js_name = generateSample, unchecked_return_type = "CardResult")]
pub fn generate_sample(
    #[wasm_bindgen(unchecked_optional_param_type = "GenerateOptions")] options: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "ProgressCallback")] onProgress: JsValue,
) -> Result<JsValue, JsValue> {
    install_panic_hook();
    let options = read_options(&options)?;
    let on_progress = callback(onProgress)?;
    let mesh = crate::sample::temple();
    let mut progress = progress_fn(&on_progress);
    let card = pipeline::generate_mesh(&mesh, &options, &mut progress).map_err(|e| js_error(&e))?;
    card_to_js(card, &options, "temple")
}

#[cfg(feature = "generator")]
/// Searches placements (up axis, rotation, backdrop depth, ground height) for the card closest
/// to the model (DESIGN §1.1): `files` as for `generate`, or `null` for the built-in sample.
/// Slower than one card (tens of coarse cards and a few at full resolution): call it after
/// the first card is shown.
#[wasm_bindgen(js_name = searchPlacement, unchecked_return_type = "PlacementSearch")]
pub fn search_placement(
    #[wasm_bindgen(unchecked_param_type = "InputFile[] | null")] files: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "GenerateOptions")] options: JsValue,
) -> Result<JsValue, JsValue> {
    install_panic_hook();
    let options = read_options(&options)?;
    let mesh = shape_of(&files, &options)?;
    let s = crate::placement::search(&mesh, &options, None).map_err(|e| js_error(&e))?;
    let out = Object::new();
    set(&out, "upAxis", to_js(&s.up_axis));
    set(&out, "walls", to_js(&s.walls));
    set(&out, "tried", s.tried as u32);
    set(&out, "ms", s.ms);
    let list = Array::new();
    for c in &s.candidates {
        let o: Object = to_js(c).unchecked_into();
        if let Some(card) = &c.card {
            set(&o, "svg", export::svg(&card.layout, SvgStyle::Print, ""));
        }
        list.push(&o);
    }
    set(&out, "candidates", list);
    Ok(out.into())
}

#[cfg(feature = "generator")]
/// The model of `files` (`null`: the built-in sample) without its colours, for the placement
/// search and the up axis: their cards are not coloured, so no image is read.
fn shape_of(files: &JsValue, options: &Options) -> Result<crate::import::Mesh, JsValue> {
    if files.is_null() || files.is_undefined() {
        return Ok(crate::sample::temple());
    }
    let files = read_files(files)?;
    crate::import::load_with(&files, &options.limits, false, DecodedImages::new())
        .map_err(|e| js_error(&e))
}

#[cfg(feature = "generator")]
/// Which axis of the model's file points up, `"y"` or `"z"`, as the placement search would
/// detect it (`placement::detect_up`, a coarse grid: milliseconds): `files` as for
/// `searchPlacement` (`null`: the built-in sample). The page makes a newly opened model's
/// first card with it. Throws as `generate` does on a model it cannot read.
#[wasm_bindgen(js_name = detectUp, unchecked_return_type = "'y' | 'z'")]
pub fn detect_up(
    #[wasm_bindgen(unchecked_param_type = "InputFile[] | null")] files: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "GenerateOptions")] options: JsValue,
) -> Result<JsValue, JsValue> {
    install_panic_hook();
    let options = read_options(&options)?;
    let mesh = shape_of(&files, &options)?;
    Ok(to_js(&crate::placement::detect_up(&mesh)))
}

#[cfg(feature = "generator")]
/// A model read once for the placement search run in steps (the page's pool of workers, each
/// with one of these): `plan` starts a search, `searchStep` ranks, `grow` makes one try.
#[wasm_bindgen]
#[derive(Debug)]
pub struct PlacementModel {
    mesh: crate::import::Mesh,
}

#[cfg(feature = "generator")]
#[wasm_bindgen]
impl PlacementModel {
    /// Reads `files` as `generate` does (`null`: the built-in sample); throws as it does on a
    /// model it cannot read.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "InputFile[] | null")] files: JsValue,
        #[wasm_bindgen(unchecked_optional_param_type = "GenerateOptions")] options: JsValue,
    ) -> Result<PlacementModel, JsValue> {
        install_panic_hook();
        let options = read_options(&options)?;
        let mesh = shape_of(&files, &options)?;
        Ok(PlacementModel { mesh })
    }

    /// What a search with `options` works from (the up axis detected, the walls read): pass
    /// it to `searchStep`.
    #[wasm_bindgen(unchecked_return_type = "PlacementPlan")]
    pub fn plan(
        &self,
        #[wasm_bindgen(unchecked_optional_param_type = "GenerateOptions")] options: JsValue,
    ) -> Result<JsValue, JsValue> {
        install_panic_hook();
        let options = read_options(&options)?;
        let plan = crate::placement::plan(&self.mesh, &options, None).map_err(|e| js_error(&e))?;
        Ok(to_js(&plan))
    }

    /// Grows one try of `searchStep` (its options exactly as given there) and ranks it: the
    /// candidate, with its layout as a thumbnail (`svg`).
    #[wasm_bindgen(unchecked_return_type = "PlacementCandidate")]
    pub fn grow(
        &self,
        #[wasm_bindgen(unchecked_param_type = "PlacementTry")] options: JsValue,
    ) -> Result<JsValue, JsValue> {
        install_panic_hook();
        let o: Options = serde_wasm_bindgen::from_value(options).map_err(|e| {
            options_err(format!("a placement try is not as searchStep gave it: {e}"))
        })?;
        let mut c = crate::placement::grow(&self.mesh, &o).map_err(|e| js_error(&e))?;
        if let Some(card) = c.card.take() {
            c.svg = Some(export::svg(&card.layout, SvgStyle::Print, ""));
        }
        Ok(to_js(&c))
    }
}

#[cfg(feature = "generator")]
/// One outcome of a placement try as the page hands it back: the candidate `grow` gave, or
/// the error it threw (a worker that stopped: `kind` "internal").
#[derive(serde::Deserialize)]
#[serde(untagged)]
enum Outcome {
    Grown { candidate: Box<crate::placement::Candidate> },
    Failed { error: String, kind: ErrorKind },
}

#[cfg(feature = "generator")]
/// The placement search in steps (DESIGN §1.1; the same answer as `searchPlacement`): given
/// the `plan` and the outcomes of the rounds so far (each round's in the order of its tries),
/// `{grow: tries}` to grow next (`PlacementModel.grow`, in any worker) or `{done: search}`,
/// the answer (its `ms` 0: the caller times it). Ranking only: milliseconds.
#[wasm_bindgen(js_name = searchStep, unchecked_return_type = "PlacementStep")]
pub fn search_step(
    #[wasm_bindgen(unchecked_param_type = "PlacementPlan")] plan: JsValue,
    #[wasm_bindgen(unchecked_param_type = "PlacementOutcome[][]")] rounds: JsValue,
) -> Result<JsValue, JsValue> {
    install_panic_hook();
    let plan: crate::placement::Plan = serde_wasm_bindgen::from_value(plan)
        .map_err(|e| options_err(format!("the placement plan is not as plan() gave it: {e}")))?;
    let rounds: Vec<Vec<Outcome>> = serde_wasm_bindgen::from_value(rounds).map_err(|e| {
        options_err(format!("the placement outcomes are not candidates or errors: {e}"))
    })?;
    let rounds: Vec<Vec<crate::error::Result<crate::placement::Candidate>>> = rounds
        .into_iter()
        .map(|r| {
            r.into_iter()
                .map(|o| match o {
                    Outcome::Grown { candidate } => Ok(*candidate),
                    Outcome::Failed { error, kind } => Err(Error::new(kind, error)),
                })
                .collect()
        })
        .collect();
    let out = Object::new();
    match crate::placement::step(&plan, &rounds).map_err(|e| js_error(&e))? {
        crate::placement::Step::Grow(tries) => set(&out, "grow", to_js(&tries)),
        crate::placement::Step::Done(s, _) => set(&out, "done", to_js(&s)),
    }
    Ok(out.into())
}

/// The options of a preset (`"hand"`, `"cutter"` or `"laser"`), every field filled in:
/// spread your own over them to override (`{...presetOptions("hand"), resolution: 96}`).
#[wasm_bindgen(js_name = presetOptions, unchecked_return_type = "CardResult['options']")]
pub fn preset_options(
    #[wasm_bindgen(unchecked_param_type = "Preset")] name: &str,
) -> Result<JsValue, JsValue> {
    install_panic_hook();
    let p = crate::options::Preset::parse(name).map_err(|e| js_error(&e))?;
    Ok(to_js(&p.options()))
}

/// The default options, every field filled in.
#[wasm_bindgen(js_name = defaultOptions, unchecked_return_type = "CardResult['options']")]
pub fn default_options() -> JsValue {
    install_panic_hook();
    to_js(&Options::default())
}

/// Where the layout lattice of a card with grid `nx × ny × nz` lands on a sheet: the frame
/// `generate` would use (`layout::sheet_frame`). The page uses it to keep cut-outs on the same
/// cells when only the sheet or the margin changes.
#[allow(non_snake_case)]
#[wasm_bindgen(js_name = sheetFrame, unchecked_return_type = "LatticeFrame")]
pub fn sheet_frame(
    nx: u32,
    ny: u32,
    nz: u32,
    widthMm: f64,
    heightMm: f64,
    marginMm: f64,
) -> Result<JsValue, JsValue> {
    if nx == 0 || ny + nz == 0 {
        return Err(options_err("sheetFrame needs a grid of at least one column and one row"));
    }
    let dims = crate::card::GridDims { nx: nx as usize, ny: ny as usize, nz: nz as usize };
    let f = crate::layout::sheet_frame(dims, [widthMm, heightMm], marginMm);
    let o = Object::new();
    set(&o, "mmPerCell", f.mm_per_cell);
    set(&o, "originMm", Array::of2(&f.origin_mm[0].into(), &f.origin_mm[1].into()));
    Ok(o.into())
}

/// The library's version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

fn callback(value: JsValue) -> Result<Option<Function>, JsValue> {
    if value.is_undefined() || value.is_null() {
        Ok(None)
    } else {
        value
            .dyn_into::<Function>()
            .map(Some)
            .map_err(|_| options_err("onProgress must be a function (stage, fraction) => void"))
    }
}
