//! Models as people get them (issue 24 part 4, DESIGN §3.1.1-3.1.2): a Sketchfab-style zip,
//! a GLB inside a zip, an OBJ with its MTL and PNG (loose and zipped), and a binary and an
//! ASCII STL, all written here from one real model, give the same card as the GLB of the same
//! mesh; hostile archives get an error naming the file. Every card goes through the verifier.
#![cfg(not(target_arch = "wasm32"))]

use popup::import::{self, surface::NO_MATERIAL, Mesh};
use popup::options::SvgStyle;
use popup::pipeline::{generate, Card};
use popup::{export, verify, InputFile};
use std::fmt::Write as _;
use std::io::Write as _;

mod common;
use common::{file, model_bytes, opts};

const N: u32 = 64;
const MODEL: &str = "building-small-b.glb";
const PNG: &str = "Textures/colormap.png";

fn card(files: &[InputFile]) -> Card {
    let c = generate(files, &opts(N)).unwrap_or_else(|e| panic!("{}: {e}", files[0].name));
    let r = verify::verify(&c.layout);
    assert!(r.ok, "{}: verifier: {:?}", files[0].name, r.problems);
    c
}

/// Two cards are the same: the same cut sheet (the cutter SVG, every line) and colours.
fn assert_same(a: &Card, b: &Card, what: &str) {
    assert_eq!(
        export::svg(&a.layout, SvgStyle::Cutter, ""),
        export::svg(&b.layout, SvgStyle::Cutter, ""),
        "{what}: the cut sheets differ"
    );
    let faces = |c: &Card| c.colours.as_ref().map(|c| c.faces.clone());
    let (fa, fb) = (faces(a), faces(b));
    if fa != fb {
        let (fa, fb) = (fa.unwrap_or_default(), fb.unwrap_or_default());
        let differ = fa.iter().zip(&fb).filter(|(x, y)| x != y).count();
        panic!("{what}: the colours differ: {} and {} faces, {differ} differ", fa.len(), fb.len());
    }
}

fn zip_of(entries: &[(&str, &[u8])]) -> Vec<u8> {
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let o = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in entries {
        z.start_file(*name, o).unwrap();
        z.write_all(bytes).unwrap();
    }
    z.finish().unwrap().into_inner()
}

/// The JSON and BIN chunks of a GLB.
fn chunks(glb: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let u32_at = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    let n = u32_at(12);
    let json = serde_json::from_slice(&glb[20..20 + n]).unwrap();
    let at = 20 + n;
    (json, glb[at + 8..at + 8 + u32_at(at)].to_vec())
}

fn shared_files() -> Vec<InputFile> {
    vec![file(MODEL, model_bytes(MODEL)), file(PNG, model_bytes(PNG))]
}

#[test]
fn sketchfab_zips_give_the_card_of_the_glb() {
    let reference = card(&shared_files());
    assert!(reference.colours.is_some(), "the model is textured");
    // scene.gltf + scene.bin + textures/, as Sketchfab's glTF download.
    let (mut json, bin) = chunks(&model_bytes(MODEL));
    json["buffers"][0]["uri"] = "scene.bin".into();
    json["images"][0]["uri"] = "textures/colormap.png".into();
    let gltf = serde_json::to_vec_pretty(&json).unwrap();
    let png = model_bytes(PNG);
    let entries: [(&str, &[u8]); 4] = [
        ("scene.gltf", &gltf),
        ("scene.bin", &bin),
        ("textures/colormap.png", &png),
        ("license.txt", b"CC0"),
    ];
    let zip = file("house.zip", zip_of(&entries));
    let c = card(&[zip]);
    assert_same(&reference, &c, "scene.gltf in a zip");
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    // A .glb inside, with the texture beside it.
    let glb = model_bytes(MODEL);
    let zip = file(
        "model.zip",
        zip_of(&[("source/house.glb", &glb), ("source/Textures/colormap.png", &png)]),
    );
    assert_same(&reference, &card(&[zip]), "a .glb in a zip");

    // A missing buffer: an error naming the archive, the model and the buffer.
    let zip = file("house.zip", zip_of(&[entries[0], entries[2]]));
    let e = generate(&[zip], &opts(N)).unwrap_err();
    assert!(
        e.message.contains("'scene.bin'") && e.message.contains("'house.zip/scene.gltf'"),
        "{e}"
    );
}

/// A GLB of a textured mesh (one image, `png`): a primitive per material in the order the
/// materials first appear, three vertices per triangle with their texture coordinates.
fn textured_glb(m: &Mesh, png: &[u8]) -> Vec<u8> {
    let mut bin = Vec::new();
    let (mut views, mut accessors, mut prims) = (Vec::new(), Vec::new(), Vec::new());
    let mut view = |bin: &mut Vec<u8>, data: Vec<u8>| {
        views.push(
            serde_json::json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": data.len()}),
        );
        bin.extend(data);
        views.len() - 1
    };
    for (mat, tris) in groups(m) {
        let pos: Vec<u8> = tris
            .iter()
            .flat_map(|&t| m.triangles[t].into_iter().flatten())
            .flat_map(f32::to_le_bytes)
            .collect();
        let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in tris.iter().flat_map(|&t| m.triangles[t]) {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let v = view(&mut bin, pos);
        accessors.push(serde_json::json!({"bufferView": v, "componentType": 5126, "type": "VEC3", "count": 3 * tris.len(), "min": lo, "max": hi}));
        let mut prim =
            serde_json::json!({"attributes": {"POSITION": accessors.len() - 1}, "material": mat});
        let uv: Vec<u8> = tris
            .iter()
            .flat_map(|&t| m.surface.uv[t].into_iter().flatten())
            .flat_map(f32::to_le_bytes)
            .collect();
        let v = view(&mut bin, uv);
        accessors.push(serde_json::json!({"bufferView": v, "componentType": 5126, "type": "VEC2", "count": 3 * tris.len()}));
        prim["attributes"]["TEXCOORD_0"] = (accessors.len() - 1).into();
        prims.push(prim);
    }
    let image = view(&mut bin, png.to_vec());
    let materials: Vec<serde_json::Value> = m
        .surface
        .materials
        .iter()
        .map(|mat| {
            let mut pbr = serde_json::json!({"baseColorFactor": mat.factor});
            if mat.texture.is_some() {
                pbr["baseColorTexture"] = serde_json::json!({"index": 0});
            }
            serde_json::json!({"pbrMetallicRoughness": pbr})
        })
        .collect();
    let json = serde_json::json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": prims}], "materials": materials,
        "textures": [{"source": 0, "sampler": 0}], "samplers": [{}],
        "images": [{"bufferView": image, "mimeType": "image/png"}],
        "buffers": [{"byteLength": bin.len()}], "bufferViews": views, "accessors": accessors,
    });
    popup::sample::glb_container(&serde_json::to_vec(&json).unwrap(), &bin)
}

/// The triangles of each material, the materials in the order they first appear.
fn groups(m: &Mesh) -> Vec<(u32, Vec<usize>)> {
    let mut g: Vec<(u32, Vec<usize>)> = Vec::new();
    for (t, &mat) in m.surface.material.iter().enumerate() {
        match g.iter_mut().find(|x| x.0 == mat) {
            Some(x) => x.1.push(t),
            None => g.push((mat, vec![t])),
        }
    }
    g
}

/// The mesh as OBJ (a vertex and a texture vertex per triangle corner, `usemtl` per group)
/// and its MTL, the texture named `textures/colormap.png`.
fn obj_and_mtl(m: &Mesh) -> (String, String) {
    let (mut obj, mut mtl) =
        ("# written by the test\nmtllib house.mtl\no house\n".to_string(), String::new());
    for (mat, tris) in groups(m) {
        for &t in &tris {
            for (p, uv) in m.triangles[t].iter().zip(m.surface.uv[t]) {
                writeln!(obj, "v {} {} {}\nvt {} {}", p[0], p[1], p[2], uv[0], 1.0 - uv[1])
                    .unwrap();
            }
        }
        writeln!(obj, "usemtl m{mat}").unwrap();
        let mut k = obj.matches("\nv ").count() - 3 * tris.len();
        for _ in &tris {
            writeln!(obj, "f {a}/{a} {b}/{b} {c}/{c}", a = k + 1, b = k + 2, c = k + 3).unwrap();
            k += 3;
        }
    }
    for (i, mat) in m.surface.materials.iter().enumerate() {
        let f = mat.factor;
        writeln!(mtl, "newmtl m{i}\nKd {} {} {}\nd {}", f[0], f[1], f[2], f[3]).unwrap();
        if mat.texture.is_some() {
            writeln!(mtl, "map_Kd textures/colormap.png").unwrap();
        }
    }
    (obj, mtl)
}

#[test]
fn an_obj_with_its_mtl_and_png_gives_the_card_of_the_glb() {
    let mut m = import::load(&shared_files(), &Default::default()).unwrap();
    // What both files hold exactly: texture coordinates on a 1/4096 grid (so 1 − (1 − v) is
    // v), the textured materials' factor white (an OBJ texture is the colour by itself).
    for uv in m.surface.uv.iter_mut().flatten() {
        *uv = uv.map(|x| (x * 4096.0).round() / 4096.0);
    }
    assert!(
        !m.surface.materials.is_empty() && m.surface.material.iter().all(|&k| k != NO_MATERIAL)
    );
    assert!(m.surface.materials.iter().all(|x| x.texture.as_ref().is_some_and(|t| t.image == 0)));
    for mat in &mut m.surface.materials {
        mat.factor = [1.0, 1.0, 1.0, mat.factor[3]];
    }
    let png = model_bytes(PNG);
    let reference = card(&[file("house.glb", textured_glb(&m, &png))]);
    assert!(reference.colours.is_some());
    let (obj, mtl) = obj_and_mtl(&m);
    let files = [
        file("house.obj", obj.clone().into_bytes()),
        file("house.mtl", mtl.clone().into_bytes()),
        file("textures/colormap.png", png.clone()),
    ];
    let c = card(&files);
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    assert_same(&reference, &c, "OBJ + MTL + PNG");
    let z = zip_of(&[
        ("house/house.obj", obj.as_bytes()),
        ("house/house.mtl", mtl.as_bytes()),
        ("house/textures/colormap.png", &png),
    ]);
    assert_same(&reference, &card(&[file("house-obj.zip", z)]), "OBJ + MTL + PNG in a zip");
    // The texture missing: a warning naming it, the card made without its colour.
    let c = card(&files[..2]);
    assert!(c.warnings.iter().any(|w| w.contains("'textures/colormap.png'")), "{:?}", c.warnings);
    let e = generate(&[file("bad.obj", b"v 0 0 0\nf 1 2 3\n".to_vec())], &opts(N)).unwrap_err();
    assert!(e.message.contains("'bad.obj'"), "{e}");
}

fn binary_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    // The header starts with "solid", as many exporters write it.
    let mut b = format!("{:<80}", "solid house, binary").into_bytes();
    b.extend((tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend([0u8; 12]);
        t.iter().flatten().for_each(|x| b.extend(x.to_le_bytes()));
        b.extend([0u8; 2]);
    }
    b
}

fn ascii_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut s = "solid house\n".to_string();
    for t in tris {
        s += "  facet normal 0 0 0\n    outer loop\n";
        for p in t {
            writeln!(s, "      vertex {} {} {}", p[0], p[1], p[2]).unwrap();
        }
        s += "    endloop\n  endfacet\n";
    }
    s += "endsolid house\n";
    s.into_bytes()
}

#[test]
fn binary_and_ascii_stl_give_the_card_of_the_glb() {
    let m = import::load(&shared_files(), &Default::default()).unwrap();
    // The STL in millimetres; the GLB in metres as the reader turns them.
    let mm: Vec<[[f32; 3]; 3]> =
        m.triangles.iter().map(|t| t.map(|p| p.map(|x| (x as f64 * 1000.0) as f32))).collect();
    let metres = mm.iter().map(|t| t.map(|p| p.map(|x| (x as f64 * 1e-3) as f32))).collect();
    let reference = card(&[file("house.glb", popup::sample::glb(&Mesh::plain(metres)))]);
    for (name, bytes) in [("house.stl", binary_stl(&mm)), ("house-ascii.STL", ascii_stl(&mm))] {
        let c = card(&[file(name, bytes)]);
        assert_same(&reference, &c, name);
        assert!(c.colours.is_none());
        assert!(
            c.warnings
                .iter()
                .any(|w| w.contains(name) && w.contains("millimetres") && w.contains("--sheet")),
            "{:?}",
            c.warnings
        );
    }
    let z = zip_of(&[("house.stl", &binary_stl(&mm))]);
    assert_same(&reference, &card(&[file("stl.zip", z)]), "STL in a zip");
    let e = generate(&[file("x.stl", b"not an stl".to_vec())], &opts(N)).unwrap_err();
    assert!(e.message.contains("'x.stl' is not an STL file"), "{e}");
    let mut cut = binary_stl(&mm[..10]);
    cut[80..84].copy_from_slice(&11u32.to_le_bytes());
    cut.truncate(84 + 50 * 10 + 7);
    let e = generate(&[file("cut.stl", cut)], &opts(N)).unwrap_err();
    assert!(e.message.contains("'cut.stl'"), "{e}");
}

#[test]
fn hostile_archives_get_an_error_naming_the_file() {
    let zeros = vec![0u8; 64 << 20];
    let e = generate(&[file("bomb.zip", zip_of(&[("scene.bin", &zeros)]))], &opts(N)).unwrap_err();
    assert!(e.message.contains("'bomb.zip/scene.bin'") && e.message.contains("zip bomb"), "{e}");
    let names: Vec<String> = (0..10_000).map(|i| format!("t/{i}.png")).collect();
    let entries: Vec<(&str, &[u8])> = names.iter().map(|n| (n.as_str(), &b""[..])).collect();
    let e = generate(&[file("many.zip", zip_of(&entries))], &opts(N)).unwrap_err();
    assert!(e.message.contains("'many.zip' holds 10000 entries"), "{e}");
}
