//! Hostile input, end to end through `popup::generate` (the path the page and the command line
//! use): every case ends in a clear error (the right kind, a message that names the problem,
//! never `Internal`) or in a card the verifier accepts. No panic, no hang, no huge allocation.
//! The files are built here, procedurally; the shared models are read from tests/models.
#![cfg(not(target_arch = "wasm32"))]
// The global allocator that measures the largest allocation is unsafe by nature.
#![allow(unsafe_code)]

use popup::import::Mesh;
use popup::pipeline::{generate_mesh, Card};
use popup::{generate, sample, verify, Error, ErrorKind, InputFile, Options};
use serde_json::{json, Value};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::{Duration, Instant};

mod common;
use common::{file, opts, shared, MODELS};

// ---- the largest single allocation, per thread (each test runs on its own thread) ----

struct Tracking;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

fn note(size: usize) {
    let _ = LARGEST.try_with(|l| {
        if size > l.get() {
            l.set(size);
        }
    });
}

unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note(l.size());
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note(l.size());
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        note(new);
        unsafe { System.realloc(p, l, new) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static ALLOC: Tracking = Tracking;

/// Runs `f`, returning its result and the largest single allocation it made on this thread.
fn largest_allocation<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LARGEST.with(|l| l.set(0));
    let r = f();
    (r, LARGEST.with(|l| l.get()))
}

// ---- helpers ----

/// The error of a generation that must fail, checked: its kind, never Internal, and every
/// word of `words` in its message (case-insensitive).
fn assert_error(r: popup::error::Result<Card>, kind: ErrorKind, words: &[&str]) -> Error {
    let e = match r {
        Ok(c) => panic!(
            "expected a {kind:?} error naming {words:?}, got a card ({} patches)",
            c.layout.patches.len()
        ),
        Err(e) => e,
    };
    assert_ne!(e.kind, ErrorKind::Internal, "internal error: {e}");
    assert_eq!(e.kind, kind, "wrong kind for: {e}");
    let low = e.message.to_lowercase();
    for w in words {
        assert!(low.contains(&w.to_lowercase()), "the message does not say '{w}': {e}");
    }
    e
}

fn expect_error(files: Vec<InputFile>, o: &Options, kind: ErrorKind, words: &[&str]) -> Error {
    assert_error(generate(&files, o), kind, words)
}

/// A card, checked by the verifier again.
fn assert_card(r: popup::error::Result<Card>) -> Card {
    let c = r.unwrap_or_else(|e| panic!("expected a card, got a {:?} error: {e}", e.kind));
    let rep = verify::verify(&c.layout);
    assert!(rep.ok, "the verifier rejects the card: {:?}", rep.problems);
    c
}

/// Either a verified card or a clear (non-internal) error.
fn card_or_clear_error(what: &str, r: popup::error::Result<Card>) -> Result<Card, Error> {
    match r {
        Ok(c) => {
            let rep = verify::verify(&c.layout);
            assert!(rep.ok, "{what}: the verifier rejects the card: {:?}", rep.problems);
            eprintln!("{what}: a card of {} patches", c.layout.patches.len());
            Ok(c)
        }
        Err(e) => {
            assert_ne!(e.kind, ErrorKind::Internal, "{what}: internal error: {e}");
            eprintln!("{what}: {:?} error: {e}", e.kind);
            assert!(!e.message.is_empty());
            Err(e)
        }
    }
}

fn timed<T>(limit: Duration, what: &str, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let r = f();
    let dt = t.elapsed();
    assert!(dt <= limit, "{what} took {dt:?}, more than {limit:?}");
    r
}

// ---- a small glTF writer ----

/// A binary buffer with its buffer views and accessors.
#[derive(Default, Clone)]
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn view(&mut self, data: &[u8]) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        self.views
            .push(json!({"buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len()}));
        self.bytes.extend_from_slice(data);
        self.views.len() - 1
    }
    fn accessor(&mut self, a: Value) -> usize {
        self.accessors.push(a);
        self.accessors.len() - 1
    }
    fn positions(&mut self, p: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = p.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessor(
            json!({"bufferView": view, "componentType": 5126, "type": "VEC3", "count": p.len()}),
        )
    }
    fn indices(&mut self, ix: &[u32]) -> usize {
        let bytes: Vec<u8> = ix.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessor(
            json!({"bufferView": view, "componentType": 5125, "type": "SCALAR", "count": ix.len()}),
        )
    }
    /// A document: one mesh of one primitive (POSITION `pos`, optional indices) under one node.
    fn doc(&self, pos: usize, indices: Option<usize>) -> Value {
        let mut prim = json!({"attributes": {"POSITION": pos}});
        if let Some(i) = indices {
            prim["indices"] = json!(i);
        }
        json!({
            "asset": {"version": "2.0", "generator": "popup hostile tests"},
            "scene": 0,
            "scenes": [{"nodes": [0]}],
            "nodes": [{"mesh": 0, "name": "model"}],
            "meshes": [{"primitives": [prim]}],
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [{"byteLength": self.bytes.len()}],
        })
    }
}

/// A GLB (glTF §4.4): header, JSON chunk, BIN chunk when `bin` is not empty.
fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    glb_raw(&serde_json::to_vec(json).unwrap(), bin)
}

fn glb_raw(json: &[u8], bin: &[u8]) -> Vec<u8> {
    sample::glb_container(json, bin)
}

/// A box as 8 vertices and 12 indexed triangles.
fn cube_bin(lo: [f32; 3], hi: [f32; 3]) -> (Bin, usize, usize) {
    let mut b = Bin::default();
    let v: Vec<[f32; 3]> = (0..8)
        .map(|i| {
            let c = |bit: usize, a: usize| if i >> bit & 1 == 1 { hi[a] } else { lo[a] };
            [c(0, 0), c(1, 1), c(2, 2)]
        })
        .collect();
    #[rustfmt::skip]
    let ix = [
        0, 2, 1, 1, 2, 3, // -z
        4, 5, 6, 5, 7, 6, // +z
        0, 1, 4, 1, 5, 4, // -y
        2, 6, 3, 3, 6, 7, // +y
        0, 4, 2, 2, 4, 6, // -x
        1, 3, 5, 3, 7, 5, // +x
    ];
    let pos = b.positions(&v);
    let idx = b.indices(&ix);
    (b, pos, idx)
}

/// A unit cube GLB, with `edit` applied to its JSON first.
fn cube_glb_with(edit: impl FnOnce(&mut Value, &mut Vec<u8>)) -> Vec<u8> {
    let (b, pos, idx) = cube_bin([0.0; 3], [1.0; 3]);
    let mut doc = b.doc(pos, Some(idx));
    let mut bytes = b.bytes.clone();
    edit(&mut doc, &mut bytes);
    glb(&doc, &bytes)
}

/// A mesh as an indexed GLB, vertices shared by exact position.
fn mesh_glb(mesh: &Mesh) -> Vec<u8> {
    sample::glb(mesh)
}

fn triangles_glb(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    mesh_glb(&Mesh::plain(tris.to_vec()))
}

// ---- not glTF at all ----

#[test]
fn a_png_is_not_gltf() {
    let png =
        b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10\0\0\0\x10\x08\x06\0\0\0\x1f\xf3\xffa".to_vec();
    expect_error(
        vec![file("picture.png", png.clone())],
        &opts(32),
        ErrorKind::Input,
        &["not a glTF model", "picture.png"],
    );
    // Named .glb, it is caught by its magic.
    expect_error(
        vec![file("model.glb", png)],
        &opts(32),
        ErrorKind::Input,
        &["not a GLB file", "magic"],
    );
}

#[test]
fn random_bytes_are_not_gltf() {
    let mut x = Rng(0x9E37_79B9_7F4A_7C15);
    let bytes: Vec<u8> = (0..4096).map(|_| x.next() as u8).collect();
    expect_error(
        vec![file("noise.bin", bytes.clone())],
        &opts(32),
        ErrorKind::Input,
        &["not a glTF model"],
    );
    expect_error(vec![file("noise.glb", bytes.clone())], &opts(32), ErrorKind::Input, &["magic"]);
    // Named .gltf, it is parsed as JSON and refused as such.
    expect_error(vec![file("noise.gltf", bytes)], &opts(32), ErrorKind::Input, &["JSON"]);
}

#[test]
fn a_text_file_is_not_gltf() {
    let text = b"solid cube\n  facet normal 0 0 1\n    outer loop\n".to_vec();
    expect_error(
        vec![file("cube.txt", text.clone())],
        &opts(32),
        ErrorKind::Input,
        &["not a glTF model", "cube.txt"],
    );
    // Named .stl it is read as STL: cut off in its first facet, it says so.
    expect_error(
        vec![file("cube.stl", text)],
        &opts(32),
        ErrorKind::Input,
        &["'cube.stl' cannot be read as STL at triangle 1"],
    );
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec();
    expect_error(vec![file("model.gltf", obj)], &opts(32), ErrorKind::Input, &["malformed"]);
}

#[test]
fn an_empty_file() {
    expect_error(
        vec![file("model.glb", vec![])],
        &opts(32),
        ErrorKind::Input,
        &["empty", "model.glb"],
    );
    expect_error(vec![file("model.gltf", vec![])], &opts(32), ErrorKind::Input, &["empty"]);
    expect_error(vec![file("x", vec![])], &opts(32), ErrorKind::Input, &["empty"]);
    expect_error(vec![], &opts(32), ErrorKind::Input, &["no file"]);
}

// ---- GLB container ----

#[test]
fn truncated_glb_every_997_bytes() {
    for name in MODELS {
        let full = shared(name).bytes;
        let mut cuts: Vec<usize> = (0..full.len()).step_by(997).collect();
        cuts.extend([1, 3, 4, 11, 12, 19, 20, 21, full.len() - 1]);
        for cut in cuts {
            let r = generate(&[file(name, full[..cut].to_vec())], &opts(32));
            let words: &[&str] = match cut {
                0 => &["empty"],
                1..=3 => &["not a GLB file"],
                _ => &["truncated"],
            };
            let e = assert_error(r, ErrorKind::Input, words);
            assert!(e.message.contains(name), "{name} cut at {cut}: {e}");
        }
    }
}

#[test]
fn truncated_external_bin() {
    let (b, pos, idx) = cube_bin([0.0; 3], [1.0; 3]);
    let mut doc = b.doc(pos, Some(idx));
    doc["buffers"][0]["uri"] = json!("cube.bin");
    let gltf = serde_json::to_vec(&doc).unwrap();
    for cut in [0, 1, b.bytes.len() / 2, b.bytes.len() - 1] {
        let files =
            vec![file("cube.gltf", gltf.clone()), file("cube.bin", b.bytes[..cut].to_vec())];
        expect_error(files, &opts(32), ErrorKind::Input, &["buffer 0", "truncated"]);
    }
    let files = vec![file("cube.gltf", gltf), file("cube.bin", b.bytes)];
    assert_card(generate(&files, &opts(32)));
}

#[test]
fn wrong_magic() {
    let mut g = cube_glb_with(|_, _| {});
    g[..4].copy_from_slice(b"glTX");
    expect_error(
        vec![file("cube.glb", g.clone())],
        &opts(32),
        ErrorKind::Input,
        &["not a GLB file", "magic"],
    );
    // Wrong version.
    let mut v = cube_glb_with(|_, _| {});
    v[4..8].copy_from_slice(&7u32.to_le_bytes());
    expect_error(vec![file("cube.glb", v)], &opts(32), ErrorKind::Input, &["version 7", "2.0"]);
    let mut v1 = cube_glb_with(|_, _| {});
    v1[4..8].copy_from_slice(&1u32.to_le_bytes());
    expect_error(vec![file("cube.glb", v1)], &opts(32), ErrorKind::Unsupported, &["version 1"]);
    // First chunk not JSON.
    let mut c = cube_glb_with(|_, _| {});
    c[16..20].copy_from_slice(b"BIN\0");
    expect_error(
        vec![file("cube.glb", c)],
        &opts(32),
        ErrorKind::Input,
        &["first GLB chunk must be JSON"],
    );
}

#[test]
fn lengths_far_beyond_the_file_allocate_nothing_huge() {
    let good = cube_glb_with(|_, _| {});
    let run = |bytes: Vec<u8>, words: &[&str], kind: ErrorKind| {
        let (_, big) = largest_allocation(|| {
            timed(Duration::from_secs(2), "a lying length", || {
                expect_error(vec![file("cube.glb", bytes)], &opts(32), kind, words)
            })
        });
        assert!(big < 8 << 20, "a {big}-byte allocation for a length that lies ({words:?})");
    };
    // The header's total length.
    let mut h = good.clone();
    h[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    run(h, &["truncated", "4294967295"], ErrorKind::Input);
    // The JSON chunk's length.
    let mut j = good.clone();
    j[12..16].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    run(j, &["chunk 0", "declares 4294967280 bytes"], ErrorKind::Input);
    // The BIN chunk's length.
    let jlen = u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize;
    let mut b = good.clone();
    b[20 + jlen..24 + jlen].copy_from_slice(&0x7FFF_FFFFu32.to_le_bytes());
    run(b, &["chunk 1", "declares 2147483647 bytes"], ErrorKind::Input);
    // The buffer's byteLength in the JSON.
    let l = cube_glb_with(|d, _| d["buffers"][0]["byteLength"] = json!(1u64 << 50));
    run(l, &["buffer 0", "byteLength 1125899906842624", "truncated"], ErrorKind::Input);
    // A buffer view's byteLength.
    let v = cube_glb_with(|d, _| d["bufferViews"][0]["byteLength"] = json!(u64::MAX >> 1));
    run(v, &["buffer view 0", "runs past the end of buffer 0"], ErrorKind::Input);
    // An accessor's count, with data: counted against the triangle limit before anything is read.
    let a = cube_glb_with(|d, _| d["accessors"][1]["count"] = json!(3_000_000_000u64));
    run(a, &["1000000000 triangles", "maxTriangles"], ErrorKind::Limit);
    // An accessor's count within the triangle limit, but beyond its buffer view.
    let a = cube_glb_with(|d, _| d["accessors"][1]["count"] = json!(3_000_000u64));
    run(a, &["indices accessor 1", "runs past the end of its buffer view"], ErrorKind::Input);
    // A zero-filled accessor (no buffer view) of a huge count.
    let z = cube_glb_with(|d, _| {
        d["accessors"][0] = json!({"componentType": 5126, "type": "VEC3", "count": u32::MAX});
        d["meshes"][0]["primitives"][0] = json!({"attributes": {"POSITION": 0}});
    });
    run(z, &["maxTriangles"], ErrorKind::Limit);
    // A sparse accessor claiming more substitutions than elements.
    let s = cube_glb_with(|d, _| {
        d["accessors"][0]["sparse"] = json!({
            "count": 1u64 << 40,
            "indices": {"bufferView": 1, "componentType": 5125},
            "values": {"bufferView": 0},
        });
    });
    run(s, &["sparse"], ErrorKind::Input);
}

// ---- JSON ----

#[test]
fn malformed_json() {
    let g = glb_raw(b"{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [", &[]);
    expect_error(vec![file("m.glb", g)], &opts(32), ErrorKind::Input, &["JSON is malformed"]);
    let t = b"{\"asset\": {\"version\": \"2.0\"}, \"scenes\": [{\"nodes\": [0,]}]}".to_vec();
    expect_error(vec![file("m.gltf", t)], &opts(32), ErrorKind::Input, &["JSON is malformed"]);
    // Valid JSON, wrong shape.
    let w = b"{\"asset\": {\"version\": \"2.0\"}, \"nodes\": {\"mesh\": 0}}".to_vec();
    expect_error(
        vec![file("m.gltf", w)],
        &opts(32),
        ErrorKind::Input,
        &["not valid glTF 2.0 JSON"],
    );
    let arr = b"[1, 2, 3]".to_vec();
    expect_error(vec![file("m.gltf", arr)], &opts(32), ErrorKind::Input, &["not an object"]);
    // Not UTF-8.
    let bad = glb_raw(b"{\"asset\": {\"version\": \"2.\xff\xfe\"}}", &[]);
    expect_error(vec![file("m.glb", bad)], &opts(32), ErrorKind::Input, &["malformed"]);
    // glTF 1.0.
    let old = b"{\"asset\": {\"version\": \"1.0\"}}".to_vec();
    expect_error(
        vec![file("m.gltf", old)],
        &opts(32),
        ErrorKind::Unsupported,
        &["glTF 1.0", "2.0"],
    );
}

#[test]
fn deeply_nested_json_is_refused_without_overflowing_the_stack() {
    let depth = 200_000;
    let mut j = b"{\"asset\": {\"version\": \"2.0\"}, \"extras\": ".to_vec();
    j.extend(std::iter::repeat_n(b'[', depth));
    j.extend(std::iter::repeat_n(b']', depth));
    j.push(b'}');
    let e = timed(Duration::from_secs(5), "deep JSON", || {
        expect_error(vec![file("deep.gltf", j)], &opts(32), ErrorKind::Input, &["JSON"])
    });
    assert!(e.message.contains("recursion"), "{e}");
}

// ---- accessors, views, indices ----

#[test]
fn position_accessor_of_the_wrong_type() {
    let vec2 = cube_glb_with(|d, _| d["accessors"][0]["type"] = json!("VEC2"));
    expect_error(
        vec![file("c.glb", vec2)],
        &opts(32),
        ErrorKind::Input,
        &["POSITION", "VEC2", "must be VEC3"],
    );
    let scalar = cube_glb_with(|d, _| d["accessors"][0]["type"] = json!("SCALAR"));
    expect_error(
        vec![file("c.glb", scalar)],
        &opts(32),
        ErrorKind::Input,
        &["POSITION", "must be VEC3"],
    );
    let bogus = cube_glb_with(|d, _| d["accessors"][0]["type"] = json!("VEC7"));
    expect_error(
        vec![file("c.glb", bogus)],
        &opts(32),
        ErrorKind::Input,
        &["POSITION", "unknown type"],
    );
}

#[test]
fn position_accessor_of_the_wrong_component_type() {
    let uint = cube_glb_with(|d, _| d["accessors"][0]["componentType"] = json!(5125));
    expect_error(
        vec![file("c.glb", uint)],
        &opts(32),
        ErrorKind::Input,
        &["POSITION", "UNSIGNED_INT", "must be FLOAT"],
    );
    // SHORT positions without KHR_mesh_quantization are read as that extension defines them
    // (three.js's GLTFExporter writes such files), with a warning: the float bytes become
    // other integers, so a verified card or a clear error.
    let short = cube_glb_with(|d, _| d["accessors"][0]["componentType"] = json!(5122));
    if let Ok(c) =
        card_or_clear_error("SHORT positions", generate(&[file("c.glb", short)], &opts(32)))
    {
        assert!(
            c.warnings.iter().any(|w| w.contains("SHORT") && w.contains("KHR_mesh_quantization")),
            "{:?}",
            c.warnings
        );
    }
    let unknown = cube_glb_with(|d, _| d["accessors"][0]["componentType"] = json!(1234));
    expect_error(
        vec![file("c.glb", unknown)],
        &opts(32),
        ErrorKind::Input,
        &["POSITION", "unknown componentType"],
    );
    // Float indices.
    let fidx = cube_glb_with(|d, _| d["accessors"][1]["componentType"] = json!(5126));
    expect_error(vec![file("c.glb", fidx)], &opts(32), ErrorKind::Input, &["indices", "FLOAT"]);
}

#[test]
fn buffer_view_past_its_buffer() {
    let g = cube_glb_with(|d, _| d["bufferViews"][1]["byteOffset"] = json!(1_000_000));
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["buffer view 1", "runs past the end of buffer 0"],
    );
    let g = cube_glb_with(|d, _| d["bufferViews"][0]["byteLength"] = json!(100_000));
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["buffer view 0", "runs past the end"],
    );
    // Offset plus length overflowing.
    let g = cube_glb_with(|d, _| {
        d["bufferViews"][0]["byteOffset"] = json!(u64::MAX - 4);
        d["bufferViews"][0]["byteLength"] = json!(96);
    });
    expect_error(vec![file("c.glb", g)], &opts(32), ErrorKind::Input, &["buffer view 0"]);
    // A buffer view of a buffer that does not exist.
    let g = cube_glb_with(|d, _| d["bufferViews"][0]["buffer"] = json!(9));
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["buffer 9", "does not exist"],
    );
    // An accessor past its view, and a stride too small.
    let g = cube_glb_with(|d, _| d["accessors"][0]["byteOffset"] = json!(40));
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["POSITION", "runs past the end of its buffer view"],
    );
    let g = cube_glb_with(|d, _| d["bufferViews"][0]["byteStride"] = json!(4));
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["byteStride 4", "smaller than one element"],
    );
}

#[test]
fn index_out_of_range() {
    let g = cube_glb_with(|_, bin| {
        // Index 7 of the first triangle (bytes 96..100: after 8 vertices of 12 bytes) becomes 8.
        bin[96 + 4..96 + 8].copy_from_slice(&8u32.to_le_bytes());
    });
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["index 8", "out of range", "8 vertices"],
    );
    let g = cube_glb_with(|_, bin| bin[96..100].copy_from_slice(&u32::MAX.to_le_bytes()));
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["index 4294967295", "out of range"],
    );
    // An accessor index that does not exist.
    let g = cube_glb_with(|d, _| d["meshes"][0]["primitives"][0]["indices"] = json!(5));
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["indices accessor 5", "does not exist"],
    );
}

#[test]
fn nan_positions() {
    let g = cube_glb_with(|_, bin| bin[12..16].copy_from_slice(&f32::NAN.to_le_bytes()));
    expect_error(vec![file("c.glb", g)], &opts(32), ErrorKind::Input, &["non-finite", "NaN"]);
}

#[test]
fn infinite_positions() {
    let g = cube_glb_with(|_, bin| bin[4..8].copy_from_slice(&f32::INFINITY.to_le_bytes()));
    expect_error(vec![file("c.glb", g)], &opts(32), ErrorKind::Input, &["non-finite", "inf"]);
    let g = cube_glb_with(|_, bin| bin[20..24].copy_from_slice(&f32::NEG_INFINITY.to_le_bytes()));
    expect_error(vec![file("c.glb", g)], &opts(32), ErrorKind::Input, &["non-finite"]);
    // Finite positions that a node's scale takes to infinity.
    let g = cube_glb_with(|d, _| {
        d["nodes"][0]["scale"] = json!([1e38, 1.0, 1.0]);
        d["nodes"][0]["translation"] = json!([3e38, 0.0, 0.0]);
    });
    let e = expect_error(vec![file("c.glb", g)], &opts(32), ErrorKind::Input, &["32-bit floats"]);
    assert!(e.message.contains("node 0"), "{e}");
}

#[test]
fn coordinates_near_1e30() {
    let (b, pos, idx) = cube_bin([-1e30; 3], [1e30, 0.5e30, 1e30]);
    let g = glb(&b.doc(pos, Some(idx)), &b.bytes);
    let c = assert_card(generate(&[file("huge.glb", g)], &opts(32)));
    assert!(c.cell_size > 1e28 && c.cell_size.is_finite(), "cell {}", c.cell_size);
    assert!(c.ghost.iter().all(|x| x.is_finite()));
    // Near the end of f32 (3.4e38): still a card or a clear error, never a panic.
    let (b, pos, idx) = cube_bin([-3.3e38; 3], [3.3e38; 3]);
    let g = glb(&b.doc(pos, Some(idx)), &b.bytes);
    let _ = card_or_clear_error("cube of ±3.3e38", generate(&[file("huger.glb", g)], &opts(32)));
    // A tiny model far from the origin: the extent is lost in f32 rounding.
    let (b, pos, idx) = cube_bin([1e30, 1e30, 1e30], [1e30 + 1.0, 1e30 + 1.0, 1e30 + 1.0]);
    let g = glb(&b.doc(pos, Some(idx)), &b.bytes);
    expect_error(vec![file("far.glb", g)], &opts(32), ErrorKind::Input, &["single point"]);
    // A tiny model: 1e-30 m.
    let (b, pos, idx) = cube_bin([0.0; 3], [1e-30; 3]);
    let g = glb(&b.doc(pos, Some(idx)), &b.bytes);
    let _ = card_or_clear_error("cube of 1e-30", generate(&[file("tiny.glb", g)], &opts(32)));
}

#[test]
fn only_degenerate_triangles() {
    let tris = [
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], // collinear
        [[0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1.0]], // two equal corners
        [[0.5, 0.5, 0.5], [0.5, 0.5, 0.5], [0.5, 0.5, 0.5]], // a point
    ];
    expect_error(
        vec![file("d.glb", triangles_glb(&tris))],
        &opts(32),
        ErrorKind::Input,
        &["degenerate"],
    );
    // Every vertex at one place.
    let point = [[[3.0f32; 3]; 3]; 4];
    expect_error(
        vec![file("p.glb", triangles_glb(&point))],
        &opts(32),
        ErrorKind::Input,
        &["single point"],
    );
}

/// All z equal: a wall in the glTF x-y plane, facing the viewer (it stands at the backdrop).
const WALL: [[[f32; 3]; 3]; 2] = [
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
    [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
];
/// All y equal: a plate lying on the ground.
const PLATE: [[[f32; 3]; 3]; 2] = [
    [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 1.0]],
    [[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [1.0, 0.0, 0.0]],
];

fn is_flat(d: &popup::card::Depths) -> bool {
    (0..d.cols()).all(|i| d.rows().all(|m| d.get(i, m) == popup::card::q_min(m)))
}

#[test]
fn a_perfectly_flat_model_gives_a_valid_card() {
    for (name, tris) in [("wall.glb", WALL), ("plate.glb", PLATE)] {
        let c = assert_card(generate(&[file(name, triangles_glb(&tris))], &opts(32)));
        // At most a one-cell step: ground, backdrop, and the step's top and front.
        assert!(c.layout.patches.len() <= 4, "{name}: {} patches", c.layout.patches.len());
    }
}

/// BUG (voxelize.rs / visible.rs): a model with no thickness on the ground or backdrop plane
/// is voxelized into the cells beside the plane (closed cells), so it pops up as a one-cell
/// slab with two cuts instead of lying flat. generator.rs `a_flat_model_gives_a_flat_card`
/// fails the same way.
#[test]
fn a_perfectly_flat_model_gives_a_flat_card() {
    let mut raised = Vec::new();
    for (name, tris) in [("plate.glb", PLATE), ("wall.glb", WALL)] {
        let c = assert_card(generate(&[file(name, triangles_glb(&tris))], &opts(32)));
        if !(is_flat(&c.realized) && c.layout.cuts.is_empty()) {
            raised.push(format!(
                "{name}: {} patches, {} cuts, {} mountain folds",
                c.layout.patches.len(),
                c.layout.cuts.len(),
                c.layout.mountains.len()
            ));
        }
    }
    assert!(raised.is_empty(), "a model with no thickness is not flat: {raised:?}");
}

// ---- scene graph ----

#[test]
fn a_scene_with_no_mesh() {
    let g = cube_glb_with(|d, _| d["nodes"] = json!([{"name": "camera holder"}]));
    expect_error(vec![file("s.glb", g)], &opts(32), ErrorKind::Input, &["no triangles"]);
    let g = cube_glb_with(|d, _| d["scenes"] = json!([{"nodes": []}]));
    expect_error(vec![file("s.glb", g)], &opts(32), ErrorKind::Input, &["no triangles"]);
    let empty = b"{\"asset\": {\"version\": \"2.0\"}}".to_vec();
    expect_error(vec![file("s.gltf", empty)], &opts(32), ErrorKind::Input, &["no triangles"]);
    // Points and lines only.
    let g = cube_glb_with(|d, _| d["meshes"][0]["primitives"][0]["mode"] = json!(1));
    expect_error(vec![file("s.glb", g)], &opts(32), ErrorKind::Input, &["no triangles"]);
}

#[test]
fn a_node_hierarchy_with_a_cycle() {
    let g = cube_glb_with(|d, _| {
        d["nodes"] = json!([
            {"mesh": 0, "children": [1]},
            {"name": "b", "children": [2]},
            {"name": "c", "children": [0]},
        ]);
    });
    expect_error(vec![file("cycle.glb", g)], &opts(32), ErrorKind::Input, &["cycle"]);
    // A node its own child.
    let g = cube_glb_with(|d, _| d["nodes"] = json!([{"mesh": 0, "children": [0]}]));
    expect_error(vec![file("self.glb", g)], &opts(32), ErrorKind::Input, &["cycle", "node 0"]);
    // No scene, every node a child: no root at all.
    let g = cube_glb_with(|d, _| {
        d.as_object_mut().unwrap().remove("scene");
        d.as_object_mut().unwrap().remove("scenes");
        d["nodes"] = json!([{"mesh": 0, "children": [1]}, {"children": [0]}]);
    });
    expect_error(vec![file("roots.glb", g)], &opts(32), ErrorKind::Input, &["cycle"]);
    // A child that does not exist, a mesh that does not exist, a scene that does not exist.
    let g = cube_glb_with(|d, _| d["nodes"][0]["children"] = json!([99]));
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["node 99", "does not exist"],
    );
    let g = cube_glb_with(|d, _| d["nodes"][0]["mesh"] = json!(3));
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["mesh 3", "does not exist"],
    );
    let g = cube_glb_with(|d, _| d["scene"] = json!(4));
    expect_error(
        vec![file("c.glb", g)],
        &opts(32),
        ErrorKind::Input,
        &["scene 4", "does not exist"],
    );
}

#[test]
fn a_deep_node_chain_is_walked_without_recursion() {
    // 20 000 nested nodes, the mesh at the bottom.
    let n = 20_000;
    let g = cube_glb_with(|d, _| {
        let mut nodes: Vec<Value> = (0..n - 1).map(|i| json!({"children": [i + 1]})).collect();
        nodes.push(json!({"mesh": 0}));
        d["nodes"] = Value::Array(nodes);
    });
    timed(Duration::from_secs(10), "a deep node chain", || {
        assert_card(generate(&[file("deep.glb", g)], &opts(32)))
    });
}

// ---- buffers ----

fn cube_gltf(uri: &str) -> Vec<u8> {
    let (b, pos, idx) = cube_bin([0.0; 3], [1.0; 3]);
    let mut d = b.doc(pos, Some(idx));
    d["buffers"][0]["uri"] = json!(uri);
    serde_json::to_vec(&d).unwrap()
}

fn cube_bytes() -> Vec<u8> {
    cube_bin([0.0; 3], [1.0; 3]).0.bytes
}

#[test]
fn a_missing_external_bin() {
    let files = vec![file("cube.gltf", cube_gltf("cube.bin"))];
    expect_error(files, &opts(32), ErrorKind::Input, &["cube.bin", "not given", "drop it"]);
    // Given under another name.
    let files = vec![file("cube.gltf", cube_gltf("cube.bin")), file("other.bin", cube_bytes())];
    expect_error(files, &opts(32), ErrorKind::Input, &["cube.bin", "not given"]);
    // Given: a card.
    let files = vec![file("cube.gltf", cube_gltf("cube.bin")), file("cube.bin", cube_bytes())];
    assert_card(generate(&files, &opts(32)));
}

#[test]
fn a_buffer_on_another_host_is_never_fetched() {
    for uri in [
        "https://example.com/a.bin",
        "http://127.0.0.1:1/a.bin",
        "//example.com/a.bin",
        "file:///etc/passwd",
        "ftp://x/a.bin",
    ] {
        // Even with a dropped file of the same name, the remote URI is refused.
        let files = vec![file("m.gltf", cube_gltf(uri)), file("a.bin", cube_bytes())];
        let e = timed(Duration::from_secs(1), "a remote URI", || {
            expect_error(files, &opts(32), ErrorKind::Input, &["never fetched"])
        });
        assert!(e.message.contains("another host") || e.message.contains("scheme"), "{uri}: {e}");
    }
}

#[test]
fn a_buffer_outside_the_models_folder_is_never_read() {
    // A file of that name is among the dropped files: it is not used either.
    for uri in [
        "../a.bin",
        "textures/../../a.bin",
        "/etc/passwd",
        "%2e%2e/a.bin",
        "..\\a.bin",
        "C:\\a.bin",
    ] {
        let files = vec![
            file("m.gltf", cube_gltf(uri)),
            file("a.bin", cube_bytes()),
            file("passwd", cube_bytes()),
        ];
        let e = expect_error(files, &opts(32), ErrorKind::Input, &["never"]);
        assert!(
            e.message.contains("outside the model's folder") || e.message.contains("another host"),
            "{uri}: {e}"
        );
    }
}

#[test]
fn bad_base64_in_a_data_uri() {
    let files =
        vec![file("m.gltf", cube_gltf("data:application/octet-stream;base64,AAAA$$$$****"))];
    expect_error(files, &opts(32), ErrorKind::Input, &["buffer 0", "bad base64"]);
    let files = vec![file("m.gltf", cube_gltf("data:application/octet-stream;base64"))];
    expect_error(files, &opts(32), ErrorKind::Input, &["data URI", "','"]);
    // Good base64, too short for the declared byteLength.
    let files = vec![file("m.gltf", cube_gltf("data:application/octet-stream;base64,AAAAAAAA"))];
    expect_error(files, &opts(32), ErrorKind::Input, &["byteLength", "truncated"]);
}

#[test]
fn a_required_extension_we_do_not_support() {
    let g = cube_glb_with(|d, _| {
        d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
        d["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    });
    expect_error(
        vec![file("draco.glb", g)],
        &opts(32),
        ErrorKind::Unsupported,
        &["Draco", "uncompressed"],
    );
    let g = cube_glb_with(|d, _| d["extensionsRequired"] = json!(["EXT_meshopt_compression"]));
    expect_error(vec![file("meshopt.glb", g)], &opts(32), ErrorKind::Unsupported, &["meshopt"]);
    let g = cube_glb_with(|d, _| d["extensionsRequired"] = json!(["ACME_teleport"]));
    expect_error(vec![file("acme.glb", g)], &opts(32), ErrorKind::Unsupported, &["ACME_teleport"]);
    // Draco used (not required) without an uncompressed fallback.
    let g = cube_glb_with(|d, _| {
        d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
        d["meshes"][0]["primitives"][0]["extensions"] =
            json!({"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}});
        d["accessors"][0].as_object_mut().unwrap().remove("bufferView");
    });
    expect_error(vec![file("draco.glb", g)], &opts(32), ErrorKind::Unsupported, &["Draco"]);
}

// ---- size and limits ----

#[test]
fn two_million_triangles() {
    let t0 = Instant::now();
    let mesh = sample::organic(2_000_000);
    assert!(mesh.triangles.len() >= 1_990_000, "{}", mesh.triangles.len());
    let g = mesh_glb(&mesh);
    drop(mesh);
    let made = t0.elapsed();
    let files = [file("organic.glb", g)];
    let c = timed(Duration::from_secs(40), "two million triangles at the default limits", || {
        assert_card(generate(&files, &Options::default()))
    });
    assert!(c.triangles > 1_000_000, "{} triangles used", c.triangles);
    // The same file under a lower triangle limit: refused before reading the buffers.
    let mut o = Options::default();
    o.limits.max_triangles = 1_000_000;
    let e = timed(Duration::from_secs(2), "the triangle limit", || {
        assert_error(generate(&files, &o), ErrorKind::Limit, &["maxTriangles", "1000000"])
    });
    eprintln!("two million triangles: GLB made in {made:?}; {e}");
}

#[test]
fn limit_max_input_bytes() {
    let mut o = opts(32);
    o.limits.max_input_bytes = 1000;
    let files = vec![shared("building-garage.glb")];
    expect_error(files, &o, ErrorKind::Limit, &["maxInputBytes", "19204 bytes", "1000"]);
    // Counted over every dropped file.
    let mut o = opts(32);
    let gltf = cube_gltf("cube.bin");
    o.limits.max_input_bytes = gltf.len() as u64 + 10;
    let files = vec![file("cube.gltf", gltf), file("cube.bin", cube_bytes())];
    expect_error(files, &o, ErrorKind::Limit, &["maxInputBytes"]);
}

#[test]
fn limit_max_triangles() {
    let mut o = opts(32);
    o.limits.max_triangles = 100;
    expect_error(
        vec![shared("building-garage.glb")],
        &o,
        ErrorKind::Limit,
        &["maxTriangles", "196", "100"],
    );
    // Instancing counts: one cube under 10 nodes is 120 triangles.
    let g = cube_glb_with(|d, _| {
        d["nodes"] = Value::Array(
            (0..10)
                .map(|i| json!({"mesh": 0, "translation": [i as f32 * 2.0, 0.0, 0.0]}))
                .collect(),
        );
        d["scenes"][0]["nodes"] = json!((0..10).collect::<Vec<_>>());
    });
    expect_error(vec![file("ten.glb", g.clone())], &o, ErrorKind::Limit, &["maxTriangles", "120"]);
    o.limits.max_triangles = 120;
    assert_card(generate(&[file("ten.glb", g)], &o));
}

#[test]
fn limit_resolution_above_max() {
    let e = expect_error(
        vec![shared("building-garage.glb")],
        &opts(513),
        ErrorKind::Limit,
        &["resolution 513", "maxResolution", "512"],
    );
    assert!(e.message.contains("limits.maxResolution"), "{e}");
    let mut o = opts(100);
    o.limits.max_resolution = 64;
    expect_error(
        vec![shared("building-garage.glb")],
        &o,
        ErrorKind::Limit,
        &["resolution 100", "maxResolution", "64"],
    );
    // The check comes before any work, even on a huge resolution.
    let e = timed(Duration::from_millis(500), "resolution u32::MAX", || {
        expect_error(
            vec![shared("building-garage.glb")],
            &opts(u32::MAX),
            ErrorKind::Limit,
            &["maxResolution"],
        )
    });
    assert!(e.message.contains(&u32::MAX.to_string()));
}

#[test]
fn limit_max_grid_cells() {
    let mut o = opts(64);
    o.limits.max_grid_cells = 50_000;
    let (_, big) = largest_allocation(|| {
        expect_error(
            vec![shared("building-small-c.glb")],
            &o,
            ErrorKind::Limit,
            &["voxel grid", "maxGridCells", "50000"],
        )
    });
    assert!(big < 4 << 20, "{big} bytes allocated before the grid limit");
    // At the largest resolution the default limit holds every grid: a cube at N = 512 passes
    // the check (only the check is timed here: a cube takes long to generate at 512).
    let mut o = opts(512);
    o.limits.max_grid_cells = 512 * 512 * 512;
    expect_error(
        vec![file("c.glb", cube_glb_with(|_, _| {}))],
        &o,
        ErrorKind::Limit,
        &["maxGridCells"],
    );
}

// ---- options out of range ----

#[test]
fn option_resolution_8() {
    let e = expect_error(
        vec![shared("building-garage.glb")],
        &opts(8),
        ErrorKind::Options,
        &["resolution 8", "at least 16"],
    );
    assert!(!e.message.contains("limits"), "{e}");
    expect_error(
        vec![shared("building-garage.glb")],
        &opts(0),
        ErrorKind::Options,
        &["resolution 0"],
    );
}

#[test]
fn option_ground_1_5() {
    let o = Options { ground: 1.5, ..opts(32) };
    expect_error(
        vec![shared("building-garage.glb")],
        &o,
        ErrorKind::Options,
        &["ground", "1.5", "below 1"],
    );
    for g in [1.0, -0.1, f64::NAN, f64::INFINITY] {
        let o = Options { ground: g, ..opts(32) };
        expect_error(vec![shared("building-garage.glb")], &o, ErrorKind::Options, &["ground"]);
    }
    let o = Options { backdrop: -2.0, ..opts(32) };
    expect_error(vec![shared("building-garage.glb")], &o, ErrorKind::Options, &["backdrop", "-2"]);
    // Close to 1 is allowed: a sliver above the ground, or a clear error.
    let o = Options { ground: 0.999, backdrop: 0.999, ..opts(32) };
    let _ = card_or_clear_error(
        "ground and backdrop 0.999",
        generate(&[shared("building-garage.glb")], &o),
    );
}

#[test]
fn option_nan_rotation() {
    for r in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let o = Options { rotate_deg: r, ..opts(32) };
        expect_error(
            vec![shared("building-garage.glb")],
            &o,
            ErrorKind::Options,
            &["rotation", "finite"],
        );
    }
    // Any finite rotation works, however large.
    let o = Options { rotate_deg: 1e300, ..opts(24) };
    assert_card(generate(&[shared("building-garage.glb")], &o));
}

#[test]
fn option_sheet_1_mm() {
    let o = Options { sheet_width_mm: 1.0, ..opts(32) };
    expect_error(
        vec![shared("building-garage.glb")],
        &o,
        ErrorKind::Options,
        &["sheet width", "1 mm", "20 to 5000"],
    );
    let o = Options { sheet_height_mm: 1.0, ..opts(32) };
    expect_error(
        vec![shared("building-garage.glb")],
        &o,
        ErrorKind::Options,
        &["sheet height", "20 to 5000"],
    );
    let o = Options { sheet_width_mm: f64::NAN, ..opts(32) };
    expect_error(vec![shared("building-garage.glb")], &o, ErrorKind::Options, &["sheet width"]);
    let o = Options { margin_mm: 100.0, ..opts(32) };
    expect_error(
        vec![shared("building-garage.glb")],
        &o,
        ErrorKind::Options,
        &["margin", "100 mm"],
    );
    let o = Options { smoothing: 5000, ..opts(32) };
    expect_error(vec![shared("building-garage.glb")], &o, ErrorKind::Options, &["smoothing"]);
    // The smallest sheet still makes a card.
    let o = Options { sheet_width_mm: 20.0, sheet_height_mm: 20.0, margin_mm: 0.0, ..opts(16) };
    assert_card(generate(&[shared("building-garage.glb")], &o));
}

#[test]
fn options_are_checked_before_the_file_is_read() {
    // A broken file and a broken option: the option is reported (generate_mesh agrees).
    let o = opts(8);
    expect_error(vec![file("x.glb", b"junk".to_vec())], &o, ErrorKind::Options, &["resolution"]);
    assert_error(
        generate_mesh(&sample::temple(), &o, &mut |_, _| {}),
        ErrorKind::Options,
        &["resolution"],
    );
}

// ---- fuzz smoke: deterministic mutations of the shared models ----

/// xorshift64*.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// One mutant of `src`: bit flips anywhere, bit flips inside the JSON chunk, byte insertions,
/// byte deletions, or an interesting 32-bit value over an aligned word.
fn mutate(src: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = src.to_vec();
    let json_end = 20 + u32::from_le_bytes(src[12..16].try_into().unwrap()) as usize;
    for _ in 0..1 + rng.below(4) {
        match rng.below(6) {
            0 => {
                for _ in 0..1 + rng.below(8) {
                    let i = rng.below(b.len());
                    b[i] ^= 1 << rng.below(8);
                }
            }
            1 => {
                // Inside the JSON text: the header stays valid and the parser gets the bytes.
                let i = 20 + rng.below(json_end.min(b.len()).saturating_sub(20));
                if i < b.len() {
                    const CHARS: &[u8] = b"{}[],:\"0123456789-.e \\x";
                    b[i] = CHARS[rng.below(CHARS.len())];
                }
            }
            2 => {
                let at = rng.below(b.len() + 1);
                let n = 1 + rng.below(16);
                let ins: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
                b.splice(at..at, ins);
            }
            3 => {
                if !b.is_empty() {
                    let at = rng.below(b.len());
                    let n = (1 + rng.below(64)).min(b.len() - at);
                    b.drain(at..at + n);
                }
            }
            4 => {
                if b.len() >= 4 {
                    let at = rng.below(b.len() / 4) * 4;
                    let v = [
                        0u32,
                        1,
                        0x7FFF_FFFF,
                        0xFFFF_FFFF,
                        0x8000_0000,
                        b.len() as u32,
                        3,
                        0x7F80_0000,
                    ][rng.below(8)];
                    b[at..at + 4].copy_from_slice(&v.to_le_bytes());
                }
            }
            _ => {
                // A digit in the JSON changed: lengths, offsets, counts and indices.
                let digits: Vec<usize> =
                    (20..json_end.min(b.len())).filter(|&i| b[i].is_ascii_digit()).collect();
                if !digits.is_empty() {
                    let i = digits[rng.below(digits.len())];
                    b[i] = b'0' + rng.below(10) as u8;
                }
            }
        }
    }
    b
}

#[test]
fn fuzz_smoke_mutated_shared_models() {
    let models: Vec<InputFile> = MODELS.iter().map(|m| shared(m)).collect();
    let mut rng = Rng(0x5EED_0FC0_FFEE);
    let o = Options { resolution: 16, ..Options::default() };
    let (mut cards, mut errors) = (0, 0);
    let t0 = Instant::now();
    for v in 0..300 {
        let m = &models[v % models.len()];
        let state = rng.0;
        let bytes = mutate(&m.bytes, &mut rng);
        let files = [file(&m.name, bytes.clone())];
        let r = std::panic::catch_unwind(|| generate(&files, &o));
        let r = r.unwrap_or_else(|_| {
            panic!(
                "variant {v} of {} (rng state {state:#x}) panicked; its {} bytes start {:02x?}",
                m.name,
                bytes.len(),
                &bytes[..bytes.len().min(32)]
            )
        });
        match r {
            Ok(c) => {
                let rep = verify::verify(&c.layout);
                assert!(
                    rep.ok,
                    "variant {v} of {} (rng state {state:#x}): {:?}",
                    m.name, rep.problems
                );
                cards += 1;
            }
            Err(e) => {
                assert_ne!(
                    e.kind,
                    ErrorKind::Internal,
                    "variant {v} of {} (rng state {state:#x}): {e}",
                    m.name
                );
                assert!(!e.message.is_empty());
                errors += 1;
            }
        }
    }
    eprintln!("fuzz smoke: 300 variants, {cards} cards, {errors} errors, {:?}", t0.elapsed());
    assert!(
        cards > 10 && errors > 10,
        "{cards} cards, {errors} errors: the mutations are too mild or too harsh"
    );
}

/// Runs `f` on its own thread; panics if it has not finished within `limit` (the thread is
/// left behind and ends with the test process) or if it panicked.
fn within<T: Send + 'static>(
    limit: Duration,
    what: &str,
    f: impl FnOnce() -> T + Send + 'static,
) -> T {
    use std::sync::mpsc::{channel, RecvTimeoutError};
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(limit) {
        Ok(v) => v,
        Err(RecvTimeoutError::Timeout) => panic!("{what} did not finish within {limit:?}"),
        Err(RecvTimeoutError::Disconnected) => panic!("{what} panicked"),
    }
}

/// Two triangles spanning the model's whole extent, repeated `copies` times through the
/// index buffer, the mesh instanced by `nodes` nodes: a few tens of kilobytes.
fn spanning_triangles_glb(copies: usize, nodes: usize) -> Vec<u8> {
    let mut b = Bin::default();
    let pos = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0], [1.0, 1.0, 0.0]]);
    let ix: Vec<u32> = (0..copies).flat_map(|_| [0u32, 1, 2, 1, 3, 2]).collect();
    let idx = b.indices(&ix);
    let mut d = b.doc(pos, Some(idx));
    d["nodes"] = Value::Array((0..nodes).map(|_| json!({"mesh": 0})).collect());
    d["scenes"][0]["nodes"] = json!((0..nodes).collect::<Vec<_>>());
    glb(&d, &b.bytes)
}

/// Voxelization costs triangles × the grid columns each one spans, and the triangle and
/// grid limits bound the two factors apart. A 50 KB file of 4 000 000 triangles (the default
/// maxTriangles; 2 000 large triangles instanced by 2 000 nodes) would take over an hour at
/// N = 128; the work limit (`limits.maxVoxelWork`), checked before voxelizing, refuses it at
/// once with an error that names the option.
#[test]
fn many_large_triangles_within_the_default_limits_do_not_hang() {
    let g = spanning_triangles_glb(1000, 2000);
    assert!(g.len() < 64 << 10, "{} bytes", g.len());
    let r = within(
        Duration::from_secs(20),
        "4 000 000 large triangles from a 50 KB file at N = 128",
        move || generate(&[file("spanning.glb", g)], &Options::default()),
    );
    let e = r.expect_err("4 000 000 spanning triangles are over the work limit");
    assert_eq!(e.kind, ErrorKind::Limit);
    assert!(e.message.contains("maxVoxelWork"), "{e}");
}

/// The same shape within reach: 2 000 large triangles at N = 64 make a card quickly.
#[test]
fn a_few_large_triangles_make_a_card() {
    let g = spanning_triangles_glb(1000, 1);
    let c = timed(Duration::from_secs(20), "2 000 large triangles at N = 64", || {
        assert_card(generate(&[file("spanning.glb", g)], &opts(64)))
    });
    assert_eq!(c.triangles, 2000);
}
