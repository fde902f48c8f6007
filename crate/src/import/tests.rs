use super::*;
use crate::error::ErrorKind;
use base64::Engine as _;
use serde_json::json;
use serde_json::Value;

type Tri = [[f32; 3]; 3];

fn file(name: &str, bytes: Vec<u8>) -> InputFile {
    InputFile { name: name.into(), bytes }
}

/// A binary buffer with its buffer views and accessors, written as a test builds them.
#[derive(Default)]
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn view(&mut self, data: &[u8], stride: Option<usize>) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len()});
        if let Some(s) = stride {
            v["byteStride"] = json!(s);
        }
        self.bytes.extend_from_slice(data);
        self.views.push(v);
        self.views.len() - 1
    }
    fn accessor(&mut self, a: Value) -> usize {
        self.accessors.push(a);
        self.accessors.len() - 1
    }
    fn floats(p: &[[f32; 3]]) -> Vec<u8> {
        p.iter().flatten().flat_map(|x| x.to_le_bytes()).collect()
    }
    fn positions(&mut self, p: &[[f32; 3]]) -> usize {
        let view = self.view(&Self::floats(p), None);
        self.accessor(
            json!({"bufferView": view, "componentType": 5126, "type": "VEC3", "count": p.len()}),
        )
    }
    fn indices(&mut self, ix: &[u32], comp: u32) -> usize {
        let bytes: Vec<u8> = match comp {
            5121 => ix.iter().map(|&i| i as u8).collect(),
            5123 => ix.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
            _ => ix.iter().flat_map(|&i| i.to_le_bytes()).collect(),
        };
        let view = self.view(&bytes, None);
        self.accessor(
            json!({"bufferView": view, "componentType": comp, "type": "SCALAR", "count": ix.len()}),
        )
    }
    /// A document with one scene of `roots`.
    fn doc(&self, meshes: Value, nodes: Value, roots: Value) -> Value {
        json!({
            "asset": {"version": "2.0", "generator": "popup tests"},
            "scene": 0,
            "scenes": [{"nodes": roots}],
            "nodes": nodes,
            "meshes": meshes,
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [{"byteLength": self.bytes.len()}],
            "images": [{"uri": "Textures/colormap.png"}],
        })
    }
}

fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    crate::sample::glb_container(&serde_json::to_vec(json).unwrap(), bin)
}

fn with_uri(json: &Value, uri: &str) -> Vec<u8> {
    let mut j = json.clone();
    j["buffers"][0]["uri"] = json!(uri);
    serde_json::to_vec_pretty(&j).unwrap()
}

fn data_uri(bin: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bin)
    )
}

fn load_ok(files: Vec<InputFile>) -> Vec<Tri> {
    match load(&files, &Limits::default()) {
        Ok(m) => m.triangles,
        Err(e) => panic!("load failed: {e}"),
    }
}

fn load_err_with(files: Vec<InputFile>, limits: &Limits) -> Error {
    match load(&files, limits) {
        Ok(m) => panic!("expected an error, got {} triangles", m.triangles.len()),
        Err(e) => e,
    }
}

fn load_err(files: Vec<InputFile>) -> Error {
    load_err_with(files, &Limits::default())
}

fn assert_err(e: &Error, kind: ErrorKind, words: &[&str]) {
    assert_eq!(e.kind, kind, "wrong kind for: {}", e.message);
    for w in words {
        assert!(e.message.contains(w), "message {:?} should mention {w:?}", e.message);
    }
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn normal(t: &Tri) -> [f32; 3] {
    cross(sub(t[1], t[0]), sub(t[2], t[0]))
}
fn centroid(t: &Tri) -> [f32; 3] {
    [0, 1, 2].map(|c| (t[0][c] + t[1][c] + t[2][c]) / 3.0)
}
fn all_outward(tris: &[Tri], center: [f32; 3]) -> bool {
    tris.iter().all(|t| dot(normal(t), sub(centroid(t), center)) > 0.0)
}
fn bbox(tris: &[Tri]) -> ([f32; 3], [f32; 3]) {
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for v in tris.iter().flatten() {
        for c in 0..3 {
            lo[c] = lo[c].min(v[c]);
            hi[c] = hi[c].max(v[c]);
        }
    }
    (lo, hi)
}
fn close(a: [f32; 3], b: [f32; 3]) -> bool {
    (0..3).all(|c| (a[c] - b[c]).abs() < 1e-5)
}

/// The unit cube [0,1]³: 8 vertices, 12 triangles wound counter-clockwise seen from outside.
fn cube() -> (Vec<[f32; 3]>, Vec<u32>) {
    let verts: Vec<[f32; 3]> =
        (0..8).map(|v| [(v & 1) as f32, ((v >> 1) & 1) as f32, ((v >> 2) & 1) as f32]).collect();
    let quads =
        [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let mut idx = Vec::new();
    for [a, b, c, d] in quads {
        for mut t in [[a, b, c], [a, c, d]] {
            let tri = t.map(|i| verts[i as usize]);
            if dot(normal(&tri), sub(centroid(&tri), [0.5; 3])) < 0.0 {
                t.swap(1, 2);
            }
            idx.extend_from_slice(&t);
        }
    }
    (verts, idx)
}

/// The cube as one mesh under one node with the given extra node properties.
fn cube_doc_with(comp: u32, node: Value) -> (Value, Vec<u8>) {
    let (v, i) = cube();
    let mut b = Bin::default();
    let pos = b.positions(&v);
    let ix = b.indices(&i, comp);
    let mut n = node;
    n["mesh"] = json!(0);
    let doc = b.doc(
        json!([{"name": "Cube", "primitives": [{"attributes": {"POSITION": pos}, "indices": ix, "material": 0}]}]),
        json!([n]),
        json!([0]),
    );
    (doc, b.bytes)
}

fn cube_doc() -> (Value, Vec<u8>) {
    cube_doc_with(5123, json!({"name": "CubeNode"}))
}

fn check_cube(tris: &[Tri]) {
    assert_eq!(tris.len(), 12);
    assert_eq!(bbox(tris), ([0.0; 3], [1.0; 3]));
    assert!(all_outward(tris, [0.5; 3]));
}

#[test]
fn cube_glb() {
    let (doc, bin) = cube_doc();
    check_cube(&load_ok(vec![file("cube.glb", glb(&doc, &bin))]));
}

#[test]
fn cube_gltf_data_uri() {
    let (doc, bin) = cube_doc();
    check_cube(&load_ok(vec![file("cube.gltf", with_uri(&doc, &data_uri(&bin)))]));
}

#[test]
fn cube_gltf_external_bin() {
    let (doc, bin) = cube_doc();
    let tris = load_ok(vec![
        file("cube.gltf", with_uri(&doc, "cube.bin")),
        file("cube.bin", bin.clone()),
        file("Textures/unrelated.png", vec![1, 2, 3]),
    ]);
    check_cube(&tris);
    // Percent-encoded URI, files dropped as a folder, relative subfolder.
    let tris = load_ok(vec![
        file("model/my cube.gltf", with_uri(&doc, "./data/my%20cube.bin")),
        file("model/data/my cube.bin", bin),
    ]);
    check_cube(&tris);
}

#[test]
fn detects_format_by_content() {
    let (doc, bin) = cube_doc();
    check_cube(&load_ok(vec![file("upload", glb(&doc, &bin))]));
    check_cube(&load_ok(vec![file("blob", with_uri(&doc, &data_uri(&bin)))]));
}

#[test]
fn index_component_types() {
    for comp in [5121, 5123, 5125] {
        let (doc, bin) = cube_doc_with(comp, json!({}));
        check_cube(&load_ok(vec![file("cube.glb", glb(&doc, &bin))]));
    }
}

#[test]
fn non_indexed() {
    let (v, i) = cube();
    let soup: Vec<[f32; 3]> = i.iter().map(|&k| v[k as usize]).collect();
    let mut b = Bin::default();
    let pos = b.positions(&soup);
    let doc = b.doc(
        json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
        json!([{"mesh": 0}]),
        json!([0]),
    );
    check_cube(&load_ok(vec![file("soup.glb", glb(&doc, &b.bytes))]));
}

#[test]
fn byte_stride_is_honoured() {
    let (v, i) = cube();
    let mut interleaved = Vec::new();
    for p in &v {
        interleaved.extend(Bin::floats(&[*p, [9.0, 9.0, 9.0]]));
    }
    let mut b = Bin::default();
    let view = b.view(&interleaved, Some(24));
    let pos =
        b.accessor(json!({"bufferView": view, "componentType": 5126, "type": "VEC3", "count": 8}));
    let ix = b.indices(&i, 5125);
    let doc = b.doc(
        json!([{"primitives": [{"attributes": {"POSITION": pos}, "indices": ix}]}]),
        json!([{"mesh": 0}]),
        json!([0]),
    );
    check_cube(&load_ok(vec![file("strided.glb", glb(&doc, &b.bytes))]));
}

/// One triangle (0,0,0) (1,0,0) (0,1,0) as mesh 0; `nodes` and `roots` as given.
fn triangle_scene(nodes: Value, roots: Value) -> Vec<Tri> {
    let mut b = Bin::default();
    let pos = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let doc = b.doc(json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]), nodes, roots);
    load_ok(vec![file("tri.glb", glb(&doc, &b.bytes))])
}

fn one_triangle(node: Value) -> Tri {
    let mut n = node;
    n["mesh"] = json!(0);
    let t = triangle_scene(json!([n]), json!([0]));
    assert_eq!(t.len(), 1);
    t[0]
}

#[test]
fn node_transforms() {
    let t = one_triangle(json!({"translation": [1.0, 2.0, 3.0]}));
    assert!(
        close(t[0], [1.0, 2.0, 3.0])
            && close(t[1], [2.0, 2.0, 3.0])
            && close(t[2], [1.0, 3.0, 3.0]),
        "{t:?}"
    );
    let t = one_triangle(json!({"scale": [2.0, 3.0, 4.0]}));
    assert!(close(t[1], [2.0, 0.0, 0.0]) && close(t[2], [0.0, 3.0, 0.0]), "{t:?}");
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let t = one_triangle(json!({"rotation": [0.0, 0.0, s, s]}));
    assert!(close(t[1], [0.0, 1.0, 0.0]) && close(t[2], [-1.0, 0.0, 0.0]), "{t:?}");
    // Column-major: uniform scale 2, then translation (5, 6, 7).
    let m = [2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 5.0, 6.0, 7.0, 1.0];
    let t = one_triangle(json!({"matrix": m}));
    assert!(
        close(t[0], [5.0, 6.0, 7.0])
            && close(t[1], [7.0, 6.0, 7.0])
            && close(t[2], [5.0, 8.0, 7.0]),
        "{t:?}"
    );
    // TRS order: scale, then rotate, then translate.
    let t = one_triangle(
        json!({"translation": [1.0, 0.0, 0.0], "rotation": [0.0, 0.0, s, s], "scale": [2.0, 2.0, 2.0]}),
    );
    assert!(close(t[1], [1.0, 2.0, 0.0]) && close(t[2], [-1.0, 0.0, 0.0]), "{t:?}");
}

#[test]
fn parent_child_chain() {
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let nodes = json!([
        {"name": "a", "translation": [10.0, 0.0, 0.0], "children": [1]},
        {"name": "b", "scale": [2.0, 2.0, 2.0], "children": [2]},
        {"name": "c", "rotation": [0.0, 0.0, s, s], "mesh": 0},
    ]);
    let t = triangle_scene(nodes, json!([0]));
    assert_eq!(t.len(), 1);
    // World = T(a) · S(b) · R(c): (1,0,0) → (0,1,0) → (0,2,0) → (10,2,0).
    assert!(
        close(t[0][0], [10.0, 0.0, 0.0])
            && close(t[0][1], [10.0, 2.0, 0.0])
            && close(t[0][2], [8.0, 0.0, 0.0]),
        "{t:?}"
    );
}

#[test]
fn instanced_mesh_and_no_scene() {
    let mut b = Bin::default();
    let pos = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let mut doc = b.doc(
        json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
        json!([{"mesh": 0}, {"mesh": 0, "translation": [0.0, 0.0, 5.0]}, {"children": [1]}]),
        json!([0, 2]),
    );
    assert_eq!(load_ok(vec![file("a.glb", glb(&doc, &b.bytes))]).len(), 2);
    // Without scenes, every root node is drawn (nodes 0 and 2).
    let obj = doc.as_object_mut().unwrap();
    obj.remove("scene");
    obj.remove("scenes");
    let t = load_ok(vec![file("a.glb", glb(&doc, &b.bytes))]);
    assert_eq!(t.len(), 2);
    assert!(close(t[1][0], [0.0, 0.0, 5.0]));
}

#[test]
fn mirroring_flips_winding() {
    for scale in [[-1.0, 1.0, 1.0], [1.0, 1.0, -1.0], [-1.0, -1.0, -1.0]] {
        let (doc, bin) = cube_doc_with(5123, json!({"scale": scale}));
        let tris = load_ok(vec![file("cube.glb", glb(&doc, &bin))]);
        let (lo, hi) = bbox(&tris);
        let center = [0, 1, 2].map(|c| (lo[c] + hi[c]) / 2.0);
        assert!(all_outward(&tris, center), "scale {scale:?}");
    }
    // A mirror in the parent, undone by a mirror in the child: no flip.
    let nodes = json!([{"scale": [-1.0, 1.0, 1.0], "children": [1]}, {"scale": [1.0, -1.0, 1.0], "mesh": 0}]);
    let t = triangle_scene(nodes, json!([0]));
    assert!(normal(&t[0])[2] > 0.0);
    let t = one_triangle(json!({"scale": [-1.0, 1.0, 1.0]}));
    assert!(normal(&t)[2] > 0.0, "a mirrored triangle keeps facing +z: {t:?}");
}

fn mode_result(points: &[[f32; 3]], mode: u32, indexed: bool) -> Result<Mesh> {
    let mut b = Bin::default();
    let pos = b.positions(points);
    let mut prim = json!({"attributes": {"POSITION": pos}, "mode": mode});
    if indexed {
        let ix: Vec<u32> = (0..points.len() as u32).collect();
        prim["indices"] = json!(b.indices(&ix, 5121));
    }
    let doc = b.doc(
        json!([{"primitives": [prim, {"attributes": {"POSITION": pos}, "mode": 1}]}]),
        json!([{"mesh": 0}]),
        json!([0]),
    );
    load(&[file("m.glb", glb(&doc, &b.bytes))], &Limits::default())
}

fn mode_test(points: &[[f32; 3]], mode: u32, indexed: bool) -> Vec<Tri> {
    mode_result(points, mode, indexed).unwrap_or_else(|e| panic!("{e}")).triangles
}

#[test]
fn strips_and_fans() {
    let strip = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 2.0, 0.0],
        [1.0, 2.0, 0.0],
    ];
    let fan =
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 1.0, 0.0]];
    for indexed in [false, true] {
        let t = mode_test(&strip, 5, indexed);
        assert_eq!(t.len(), 4);
        let area: f32 = t.iter().map(|t| normal(t)[2] / 2.0).sum();
        assert!(t.iter().all(|t| normal(t)[2] > 0.0), "{t:?}");
        assert!((area - 2.0).abs() < 1e-6);
        let t = mode_test(&fan, 6, indexed);
        assert_eq!(t.len(), 3);
        assert!(t.iter().all(|t| normal(t)[2] > 0.0 && t.contains(&[0.0; 3])), "{t:?}");
        let area: f32 = t.iter().map(|t| normal(t)[2] / 2.0).sum();
        assert!((area - 1.5).abs() < 1e-6);
        // Lines (the second primitive, mode 1) were skipped; points and line loops too.
        for mode in [0, 2, 3] {
            let e = mode_result(&strip, mode, indexed).unwrap_err();
            assert_err(&e, ErrorKind::Input, &["no triangles"]);
        }
        assert_eq!(mode_test(&strip, 4, indexed).len(), 2);
    }
}

#[test]
fn sparse_accessors() {
    let mut b = Bin::default();
    let base = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [7.0, 7.0, 7.0]]);
    let iv = b.view(&2u16.to_le_bytes(), None);
    let vv = b.view(&Bin::floats(&[[0.0, 5.0, 0.0]]), None);
    b.accessors[base]["sparse"] = json!({"count": 1, "indices": {"bufferView": iv, "componentType": 5123}, "values": {"bufferView": vv}});
    // No bufferView: zeros, then vertices 1 and 2 substituted.
    let iv = b.view(&[1, 2], None);
    let vv = b.view(&Bin::floats(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), None);
    let zeros = b.accessor(json!({"componentType": 5126, "type": "VEC3", "count": 3, "sparse":
        {"count": 2, "indices": {"bufferView": iv, "componentType": 5121}, "values": {"bufferView": vv}}}));
    let doc = b.doc(
        json!([{"primitives": [{"attributes": {"POSITION": base}}, {"attributes": {"POSITION": zeros}}]}]),
        json!([{"mesh": 0}]),
        json!([0]),
    );
    let t = load_ok(vec![file("s.glb", glb(&doc, &b.bytes))]);
    assert_eq!(
        t,
        vec![
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 5.0, 0.0]],
            [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        ]
    );
}

#[test]
fn quantized_positions() {
    let mut b = Bin::default();
    let q: Vec<u8> = [[0u16, 0, 0, 0], [65535, 0, 0, 0], [0, 65535, 0, 0]]
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let view = b.view(&q, Some(8));
    let pos = b.accessor(json!({"bufferView": view, "componentType": 5123, "normalized": true, "type": "VEC3", "count": 3}));
    let mut doc = b.doc(
        json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
        json!([{"mesh": 0, "scale": [2.0, 2.0, 2.0]}]),
        json!([0]),
    );
    // Undeclared (three.js's GLTFExporter writes such files): read as the extension defines
    // the integers, with a warning.
    let m = load(&[file("q.glb", glb(&doc, &b.bytes))], &Limits::default()).unwrap();
    assert_eq!(m.triangles, vec![[[0.0; 3], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]]);
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("UNSIGNED_SHORT") && w.contains("KHR_mesh_quantization")),
        "{:?}",
        m.warnings
    );
    doc["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
    doc["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    let m = load(&[file("q.glb", glb(&doc, &b.bytes))], &Limits::default()).unwrap();
    assert_eq!(m.triangles, vec![[[0.0; 3], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]]);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    // Not normalized UNSIGNED_BYTE, undeclared: the integers themselves.
    let mut b = Bin::default();
    let q: Vec<u8> =
        [[0u8, 0, 0, 0], [3, 0, 0, 0], [0, 5, 0, 0]].iter().flatten().copied().collect();
    let view = b.view(&q, Some(4));
    let pos =
        b.accessor(json!({"bufferView": view, "componentType": 5121, "type": "VEC3", "count": 3}));
    let doc = b.doc(
        json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
        json!([{"mesh": 0}]),
        json!([0]),
    );
    let m = load(&[file("three.glb", glb(&doc, &b.bytes))], &Limits::default()).unwrap();
    assert_eq!(m.triangles, vec![[[0.0; 3], [3.0, 0.0, 0.0], [0.0, 5.0, 0.0]]]);
    assert!(m.warnings.iter().any(|w| w.contains("UNSIGNED_BYTE")), "{:?}", m.warnings);
}

#[test]
fn huge_coordinates() {
    let mut b = Bin::default();
    let pos = b.positions(&[[0.0, 0.0, 0.0], [1e30, 0.0, 0.0], [0.0, 1e30, 0.0]]);
    let mut doc = b.doc(
        json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
        json!([{"mesh": 0}]),
        json!([0]),
    );
    let t = load_ok(vec![file("big.glb", glb(&doc, &b.bytes))]);
    assert_eq!(t[0][1][0], 1e30);
    doc["nodes"][0]["scale"] = json!([1e10, 1.0, 1.0]);
    let e = load_err(vec![file("big.glb", glb(&doc, &b.bytes))]);
    assert_err(&e, ErrorKind::Input, &["accessor 0", "node 0", "32-bit"]);
}

#[test]
fn real_models() {
    let models = [
        ("building-garage.glb", 196, [1.00, 0.55, 1.00]),
        ("building-small-b.glb", 600, [1.00, 1.63, 1.00]),
        ("building-small-c.glb", 834, [1.00, 1.75, 1.00]),
        ("grass-trees-tall.glb", 472, [1.07, 0.76, 1.01]),
    ];
    assert_eq!(models.map(|m| m.0), crate::test_util::MODELS);
    for (name, count, size) in models {
        let t = load_ok(vec![file(name, crate::test_util::model_bytes(name))]);
        assert_eq!(t.len(), count, "{name}");
        let (lo, hi) = bbox(&t);
        for c in 0..3 {
            assert!(
                (hi[c] - lo[c] - size[c]).abs() < 0.01,
                "{name}: size {:?} vs {size:?}",
                sub(hi, lo)
            );
        }
    }
}

// ---- errors ----

#[test]
fn not_gltf_and_empty() {
    let e = load_err(vec![file("model.txt", b"v 0 0 0\nf 1 1 1\n".to_vec())]);
    assert_err(&e, ErrorKind::Input, &["not a glTF model", "model.txt", ".glb", ".obj", ".stl"]);
    // An OBJ is read as OBJ: one without faces says so.
    let e = load_err(vec![file("model.obj", b"v 0 0 0\nv 1 0 0\n".to_vec())]);
    assert_err(&e, ErrorKind::Input, &["'model.obj' has no faces"]);
    let e = load_err(vec![file("cube.glb", vec![])]);
    assert_err(&e, ErrorKind::Input, &["empty", "cube.glb"]);
    let e = load_err(vec![file("x", vec![])]);
    assert_err(&e, ErrorKind::Input, &["not a glTF model", "empty"]);
    let e = load_err(vec![]);
    assert_err(&e, ErrorKind::Input, &["no file"]);
    let (doc, bin) = cube_doc();
    let e = load_err(vec![file("a.glb", glb(&doc, &bin)), file("b.glb", glb(&doc, &bin))]);
    assert_err(&e, ErrorKind::Input, &["a.glb", "b.glb"]);
}

#[test]
fn glb_header_errors() {
    let (doc, bin) = cube_doc();
    let good = glb(&doc, &bin);
    let e = load_err(vec![file("cube.glb", good[..good.len() / 2].to_vec())]);
    assert_err(
        &e,
        ErrorKind::Input,
        &["truncated", &good.len().to_string(), &(good.len() / 2).to_string()],
    );
    let e = load_err(vec![file("cube.glb", good[..7].to_vec())]);
    assert_err(&e, ErrorKind::Input, &["truncated", "12"]);
    let mut bad = good.clone();
    bad[..4].copy_from_slice(b"gLTX");
    let e = load_err(vec![file("cube.glb", bad)]);
    assert_err(&e, ErrorKind::Input, &["magic", "cube.glb"]);
    let mut bad = good.clone();
    bad[12..16].copy_from_slice(&0x7fff_fff0u32.to_le_bytes());
    let e = load_err(vec![file("cube.glb", bad)]);
    assert_err(&e, ErrorKind::Input, &["chunk 0", &0x7fff_fff0u32.to_string()]);
    let mut bad = good.clone();
    bad[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = load_err(vec![file("cube.glb", bad)]);
    assert_err(&e, ErrorKind::Input, &[&u32::MAX.to_string(), &good.len().to_string()]);
    let mut bad = good.clone();
    bad[4..8].copy_from_slice(&1u32.to_le_bytes());
    assert_err(&load_err(vec![file("cube.glb", bad)]), ErrorKind::Unsupported, &["version 1"]);
}

#[test]
fn json_errors() {
    let e = load_err(vec![file(
        "cube.gltf",
        b"{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [".to_vec(),
    )]);
    assert_err(&e, ErrorKind::Input, &["malformed", "cube.gltf"]);
    let e = load_err(vec![file("cube.gltf", b"{\"meshes\": 3}".to_vec())]);
    assert_err(&e, ErrorKind::Input, &["not valid glTF 2.0"]);
    let e = load_err(vec![file("old.gltf", b"{\"asset\": {\"version\": \"1.0\"}}".to_vec())]);
    assert_err(&e, ErrorKind::Unsupported, &["1.0"]);
}

fn cube_err(edit: impl FnOnce(&mut Value)) -> Error {
    let (mut doc, bin) = cube_doc();
    edit(&mut doc);
    load_err(vec![file("cube.glb", glb(&doc, &bin))])
}

#[test]
fn accessor_errors() {
    let e = cube_err(|d| d["accessors"][0]["type"] = json!("VEC2"));
    assert_err(&e, ErrorKind::Input, &["POSITION", "accessor 0", "VEC2", "mesh 0 ('Cube')"]);
    let e = cube_err(|d| d["accessors"][0]["componentType"] = json!(5125));
    assert_err(&e, ErrorKind::Input, &["POSITION", "accessor 0", "UNSIGNED_INT"]);
    let e = cube_err(|d| d["accessors"][0]["componentType"] = json!(1234));
    assert_err(&e, ErrorKind::Input, &["accessor 0", "componentType"]);
    let e = cube_err(|d| d["accessors"][1]["componentType"] = json!(5126));
    assert_err(&e, ErrorKind::Input, &["indices", "accessor 1", "FLOAT"]);
    let e = cube_err(|d| d["bufferViews"][0]["byteLength"] = json!(100_000));
    assert_err(&e, ErrorKind::Input, &["buffer view 0", "runs past", "100000"]);
    let e = cube_err(|d| d["bufferViews"][0]["byteOffset"] = json!(u64::MAX));
    assert_err(&e, ErrorKind::Input, &["buffer view 0"]);
    let e = cube_err(|d| d["accessors"][0]["count"] = json!(9));
    assert_err(&e, ErrorKind::Input, &["accessor 0", "runs past", "buffer view 0"]);
    let e = cube_err(|d| d["accessors"][0]["byteOffset"] = json!(u64::MAX / 2));
    assert_err(&e, ErrorKind::Input, &["accessor 0"]);
    let e = cube_err(|d| d["bufferViews"][0]["byteStride"] = json!(4));
    assert_err(&e, ErrorKind::Input, &["byteStride 4"]);
    let e = cube_err(|d| d["accessors"][0]["bufferView"] = json!(17));
    assert_err(&e, ErrorKind::Input, &["buffer view 17", "does not exist"]);
    let e = cube_err(|d| d["meshes"][0]["primitives"][0]["indices"] = json!(5));
    assert_err(&e, ErrorKind::Input, &["accessor 5", "does not exist"]);
    let e = cube_err(|d| d["buffers"][0]["byteLength"] = json!(1_000_000));
    assert_err(&e, ErrorKind::Input, &["buffer 0", "1000000"]);
}

#[test]
fn index_out_of_range() {
    let mut b = Bin::default();
    let pos = b.positions(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let ix = b.indices(&[0, 1, 99], 5123);
    let doc = b.doc(
        json!([{"name": "M", "primitives": [{"attributes": {"POSITION": pos}, "indices": ix}]}]),
        json!([{"mesh": 0}]),
        json!([0]),
    );
    let e = load_err(vec![file("i.glb", glb(&doc, &b.bytes))]);
    assert_err(&e, ErrorKind::Input, &["index 99", "out of range", "mesh 0 ('M')", "accessor 1"]);
}

#[test]
fn nan_position() {
    let mut b = Bin::default();
    let pos = b.positions(&[[0.0; 3], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let doc = b.doc(
        json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
        json!([{"mesh": 0}]),
        json!([0]),
    );
    let e = load_err(vec![file("n.glb", glb(&doc, &b.bytes))]);
    assert_err(&e, ErrorKind::Input, &["POSITION accessor 0", "non-finite", "NaN"]);
    let mut b = Bin::default();
    let pos = b.positions(&[[0.0; 3], [f32::INFINITY, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let doc = b.doc(
        json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
        json!([{"mesh": 0}]),
        json!([0]),
    );
    let e = load_err(vec![file("n.glb", glb(&doc, &b.bytes))]);
    assert_err(&e, ErrorKind::Input, &["accessor 0", "non-finite"]);
}

#[test]
fn node_errors() {
    let e = cube_err(|d| {
        d["nodes"] = json!([{"name": "top", "children": [1]}, {"children": [2]}, {"children": [0], "mesh": 0}]);
    });
    assert_err(&e, ErrorKind::Input, &["cycle", "node 0 ('top')"]);
    let e = cube_err(|d| d["nodes"] = json!([{"children": [0], "mesh": 0}]));
    assert_err(&e, ErrorKind::Input, &["cycle"]);
    let e = cube_err(|d| {
        d["nodes"] = json!([{"children": [1]}, {"children": [0], "mesh": 0}]);
        d.as_object_mut().unwrap().remove("scenes");
        d.as_object_mut().unwrap().remove("scene");
    });
    assert_err(&e, ErrorKind::Input, &["cycle"]);
    let e = cube_err(|d| d["nodes"][0]["children"] = json!([4]));
    assert_err(&e, ErrorKind::Input, &["node 4", "does not exist"]);
    let e = cube_err(|d| d["nodes"][0]["mesh"] = json!(3));
    assert_err(&e, ErrorKind::Input, &["mesh 3", "does not exist"]);
    let e = cube_err(|d| d["scene"] = json!(2));
    assert_err(&e, ErrorKind::Input, &["scene 2"]);
    let e = cube_err(|d| d["nodes"][0]["rotation"] = json!([0.0, 0.0, 0.0, 0.0]));
    assert_err(&e, ErrorKind::Input, &["node 0", "quaternion"]);
    // A long chain is walked without recursion.
    let (mut doc, bin) = cube_doc();
    let n = 100_000;
    let mut nodes: Vec<Value> = (1..n).map(|i| json!({"children": [i]})).collect();
    nodes.push(json!({"mesh": 0}));
    doc["nodes"] = json!(nodes);
    assert_eq!(load_ok(vec![file("deep.glb", glb(&doc, &bin))]).len(), 12);
}

#[test]
fn uri_errors() {
    let (doc, bin) = cube_doc();
    let gltf =
        |uri: &str| vec![file("cube.gltf", with_uri(&doc, uri)), file("cube.bin", bin.clone())];
    let e = load_err(vec![file("cube.gltf", with_uri(&doc, "cube.bin"))]);
    assert_err(&e, ErrorKind::Input, &["cube.bin", "buffer 0", "never fetched"]);
    for uri in [
        "http://example.com/cube.bin",
        "https://example.com/cube.bin",
        "//example.com/cube.bin",
        "file:///tmp/cube.bin",
        "C:\\models\\cube.bin",
    ] {
        let e = load_err(gltf(uri));
        assert_err(&e, ErrorKind::Input, &[uri, "never fetched"]);
    }
    for uri in ["../cube.bin", "sub/../../cube.bin", "%2E%2E/cube.bin", "/tmp/cube.bin"] {
        let e = load_err(gltf(uri));
        assert_err(&e, ErrorKind::Input, &[uri, "outside the model's folder", "never fetched"]);
    }
    let e = load_err(gltf("data:application/octet-stream;base64,@@@not base64@@@"));
    assert_err(&e, ErrorKind::Input, &["base64", "buffer 0"]);
    // A GLB whose buffer names a file that was not given.
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!("other.bin");
    let e = load_err(vec![file("cube.glb", glb(&d, &[]))]);
    assert_err(&e, ErrorKind::Input, &["other.bin"]);
    // A GLB without a BIN chunk, whose buffer has no uri.
    let e = load_err(vec![file("cube.glb", glb(&doc, &[]))]);
    assert_err(&e, ErrorKind::Input, &["buffer 0", "no data"]);
}

#[test]
fn extension_errors() {
    let e = cube_err(|d| {
        d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
        d["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    });
    assert_err(&e, ErrorKind::Unsupported, &["Draco", "uncompressed"]);
    let e = cube_err(|d| d["extensionsRequired"] = json!(["EXT_meshopt_compression"]));
    assert_err(&e, ErrorKind::Unsupported, &["meshopt", "uncompressed"]);
    let e =
        cube_err(|d| d["extensionsRequired"] = json!(["KHR_materials_unlit", "EXT_unknown_thing"]));
    assert_err(&e, ErrorKind::Unsupported, &["EXT_unknown_thing"]);
    // Draco used but not required, with positions only in the compressed stream.
    let e = cube_err(|d| {
        d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
        d["accessors"][0].as_object_mut().unwrap().remove("bufferView");
        d["meshes"][0]["primitives"][0]["extensions"] =
            json!({"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}});
    });
    assert_err(&e, ErrorKind::Unsupported, &["Draco"]);
    // Material extensions required: harmless for geometry.
    let (mut doc, bin) = cube_doc();
    doc["extensionsRequired"] = json!(["KHR_materials_unlit", "KHR_texture_transform"]);
    check_cube(&load_ok(vec![file("cube.glb", glb(&doc, &bin))]));
}

#[test]
fn limits() {
    let (doc, bin) = cube_doc();
    let bytes = glb(&doc, &bin);
    let n = bytes.len();
    let limits = Limits { max_input_bytes: 100, ..Limits::default() };
    let e = load_err_with(vec![file("cube.glb", bytes.clone())], &limits);
    assert_err(&e, ErrorKind::Limit, &["limits.maxInputBytes", &n.to_string(), "100"]);
    let limits = Limits { max_triangles: 11, ..Limits::default() };
    let e = load_err_with(vec![file("cube.glb", bytes.clone())], &limits);
    assert_err(&e, ErrorKind::Limit, &["limits.maxTriangles", "12", "11"]);
    // Counted before anything is read: a huge zero-filled accessor is refused by the limit.
    let mut d = doc.clone();
    d["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({"componentType": 5126, "type": "VEC3", "count": 3_000_000_000u64}));
    d["meshes"][0]["primitives"] = json!([{"attributes": {"POSITION": 2}}]);
    let e = load_err(vec![file("cube.glb", glb(&d, &bin))]);
    assert_err(&e, ErrorKind::Limit, &["limits.maxTriangles", "1000000000"]);
    let limits = Limits { max_triangles: 12, ..Limits::default() };
    assert!(load(&[file("cube.glb", bytes)], &limits).is_ok());
}

#[test]
fn no_mesh() {
    let e = cube_err(|d| d["nodes"] = json!([{"name": "empty"}]));
    assert_err(&e, ErrorKind::Input, &["no triangles"]);
    let e = load_err(vec![file("e.gltf", b"{\"asset\": {\"version\": \"2.0\"}}".to_vec())]);
    assert_err(&e, ErrorKind::Input, &["no triangles"]);
    let e = cube_err(|d| d["meshes"][0]["primitives"][0]["mode"] = json!(0));
    assert_err(&e, ErrorKind::Input, &["no triangles"]);
}

/// The colour tests (DESIGN §3.10), in their own file.
mod colour;
