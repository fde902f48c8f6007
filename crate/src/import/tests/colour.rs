//! The reader's colour: material colours, vertex colours, base colour textures and their
//! images (DESIGN §3.10). The helpers are the geometry tests' (`super`).

use super::*;

fn coloured_files(image: &str, png: Vec<u8>) -> Vec<InputFile> {
    let (mut json, bin) = crate::sample::coloured_gltf(Some(image));
    json["buffers"][0]["uri"] = json!("coloured.bin");
    vec![
        file("coloured.gltf", serde_json::to_vec(&json).unwrap()),
        file("coloured.bin", bin),
        file("Textures/checker.png", png),
    ]
}

fn warned(m: &Mesh, words: &[&str]) -> bool {
    m.warnings.iter().any(|w| words.iter().all(|x| w.contains(x)))
}

#[test]
fn colour_is_read() {
    use crate::sample::{CHECKER, COLOURED_VERTEX};
    use surface::linear_to_srgb;
    let m =
        load(&[file("coloured.glb", crate::sample::coloured_glb())], &Limits::default()).unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let s = &m.surface;
    assert!(s.has_colour());
    let n = m.triangles.len();
    assert_eq!((s.material.len(), s.vertex_colour.len(), s.uv.len()), (n, n, n));
    assert_eq!(s.materials.len(), 2);
    let img = s.images[0].as_ref().expect("the embedded PNG is decoded");
    assert_eq!((img.width, img.height), (8, 8));
    let srgb = |c: [f32; 4]| [0, 1, 2].map(|k| linear_to_srgb(c[k]));
    let centre = [1.0 / 3.0; 3];
    for (t, tri) in m.triangles.iter().enumerate() {
        let c = srgb(s.colour_at(t, centre));
        let p = [0, 1, 2].map(|k| tri.iter().map(|v| v[k]).sum::<f32>() / 3.0);
        if tri.iter().all(|v| v[2] == 1.0) {
            // The checker's quadrant under the triangle's centre (uv = (x / 2, 1 − y)).
            let (u, v) = (p[0] / 2.0, 1.0 - p[1]);
            let q = CHECKER[(v >= 0.5) as usize * 2 + (u >= 0.5) as usize];
            assert_eq!(c, q, "front triangle {t} at {p:?}");
        } else if p[0] < 2.5 {
            assert_eq!(c, crate::sample::COLOURED_FACTOR, "triangle {t}");
        } else {
            assert_eq!(c, COLOURED_VERTEX, "triangle {t}");
        }
    }
}

#[test]
fn texture_beside_a_gltf_is_found_by_name() {
    let m = load(
        &coloured_files("Textures/checker.png", crate::sample::checker_png()),
        &Limits::default(),
    )
    .unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert!(m.surface.images[0].is_some());
    // Not given: a warning naming it, the model still loads.
    let mut files = coloured_files("Textures/checker.png", vec![]);
    files.pop();
    let m = load(&files, &Limits::default()).unwrap();
    assert!(m.surface.images[0].is_none());
    assert!(
        warned(&m, &["image 0 ('checker')", "Textures/checker.png", "never fetched"]),
        "{:?}",
        m.warnings
    );
    // A data URI.
    let uri = format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(crate::sample::checker_png())
    );
    let m = load(&coloured_files(&uri, vec![]), &Limits::default()).unwrap();
    assert!(m.surface.images[0].is_some(), "{:?}", m.warnings);
    // The shared models name 'Textures/colormap.png' from a GLB.
    let name = crate::test_util::MODELS[0];
    let files = vec![
        file(name, crate::test_util::model_bytes(name)),
        file("Textures/colormap.png", crate::test_util::model_bytes("Textures/colormap.png")),
    ];
    let m = load(&files, &Limits::default()).unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert!(m.surface.has_colour() && m.surface.images[0].is_some());
}

#[test]
fn broken_or_oversized_images_are_warnings() {
    let mut png = crate::sample::checker_png();
    let l = png.len();
    png[40..l - 12].iter_mut().for_each(|b| *b = 0x5a);
    let m = load(&coloured_files("checker.png", png), &Limits::default()).unwrap();
    assert!(m.surface.images[0].is_none());
    assert!(!m.surface.has_colour() || m.surface.materials[1].factor != [1.0; 4]);
    assert!(warned(&m, &["image 0 ('checker')", "PNG", "broken"]), "{:?}", m.warnings);
    let m =
        load(&coloured_files("checker.png", b"GIF89a....".to_vec()), &Limits::default()).unwrap();
    assert!(warned(&m, &["image 0", "neither PNG nor JPEG"]), "{:?}", m.warnings);
    // Over the pixel limit: refused from the header, before decoding — the data after the
    // header is garbage, so a decoder would have said "broken".
    let mut huge = crate::sample::checker_png()[..33].to_vec();
    huge[16..24].copy_from_slice(&[0, 1, 0, 0, 0, 1, 0, 0]); // 65536 × 65536
    let crc = crc32(&huge[12..29]);
    huge[29..33].copy_from_slice(&crc.to_be_bytes());
    huge.extend_from_slice(&[0x5a; 64]);
    let m = load(&coloured_files("checker.png", huge), &Limits::default()).unwrap();
    assert!(warned(&m, &["65536 × 65536", "maxImagePixels"]), "{:?}", m.warnings);
    let limits = Limits { max_image_bytes: 10, ..Limits::default() };
    let m = load(&coloured_files("checker.png", crate::sample::checker_png()), &limits).unwrap();
    assert!(m.surface.images[0].is_none());
    assert!(warned(&m, &["maxImageBytes"]), "{:?}", m.warnings);
}

#[test]
fn image_headers_are_read_without_decoding() {
    assert_eq!(image_header(&crate::sample::checker_png()), Ok(("image/png", 8, 8)));
    // SOI, an APP0 segment, then a baseline frame header of 48 × 32 (no scan: never decoded).
    let mut jpeg = vec![0xFF, 0xD8, 0xFF, 0xE0, 0, 6, b'J', b'F', b'I', b'F'];
    jpeg.extend_from_slice(&[0xFF, 0xFF, 0xC0, 0, 11, 8, 0, 32, 0, 48, 1, 1, 0x11, 0]);
    assert_eq!(image_header(&jpeg), Ok(("image/jpeg", 48, 32)));
    let broken = image_header(&jpeg[..10]).unwrap_err();
    assert!(broken.contains("JPEG") && broken.contains("broken"), "{broken}");
    let broken = image_header(&crate::sample::checker_png()[..20]).unwrap_err();
    assert!(broken.contains("PNG") && broken.contains("broken"), "{broken}");
    assert!(image_header(b"GIF89a").unwrap_err().contains("neither PNG nor JPEG"));
}

#[test]
fn encoded_images_are_listed_for_a_decoder_outside() {
    let checker = crate::sample::checker_png();
    let files = coloured_files("Textures/checker.png", checker.clone());
    let list = encoded_images(&files, &Limits::default()).unwrap();
    let expected = EncodedImage {
        index: 0,
        label: "image 0 ('checker')".into(),
        mime: "image/png",
        width: 8,
        height: 8,
        bytes: checker.clone(),
    };
    assert_eq!(list, [expected]);
    // From the GLB's buffer view, and from a data URI.
    let glb = [file("coloured.glb", crate::sample::coloured_glb())];
    assert_eq!(encoded_images(&glb, &Limits::default()).unwrap()[0].bytes, checker);
    let uri = format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&checker)
    );
    let list = encoded_images(&coloured_files(&uri, vec![]), &Limits::default()).unwrap();
    assert_eq!(list[0].bytes, checker);
    // What cannot be used is left out (load names it in a warning): a missing file, one over
    // a limit, one of another format.
    let mut missing = files.clone();
    missing.pop();
    assert_eq!(encoded_images(&missing, &Limits::default()).unwrap(), []);
    let small = Limits { max_image_bytes: 10, ..Limits::default() };
    assert_eq!(encoded_images(&files, &small).unwrap(), []);
    let few = Limits { max_image_pixels: 63, ..Limits::default() };
    assert_eq!(encoded_images(&files, &few).unwrap(), []);
    let gif = coloured_files("Textures/checker.png", b"GIF89a....".to_vec());
    assert_eq!(encoded_images(&gif, &Limits::default()).unwrap(), []);
    // A model it cannot read fails as load does.
    let bad = [file("x.glb", b"glTF....".to_vec())];
    assert_eq!(
        encoded_images(&bad, &Limits::default()).unwrap_err().message,
        load(&bad, &Limits::default()).unwrap_err().message
    );
}

#[test]
fn images_decoded_outside_are_taken_as_given() {
    let checker = crate::sample::checker_png();
    let files = coloured_files("Textures/checker.png", checker.clone());
    let here = load(&files, &Limits::default()).unwrap();
    let pixels = decode_image(&checker, u64::MAX).unwrap();
    let given = |r: std::result::Result<surface::Image, String>| {
        load_with(&files, &Limits::default(), true, DecodedImages::from([(0, r)])).unwrap()
    };
    let m = given(Ok(pixels.clone()));
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert_eq!(m.surface.images, here.surface.images);
    // Other pixels than the file's are used as they are.
    let mut red = pixels.clone();
    red.rgba.chunks_exact_mut(4).for_each(|p| p.copy_from_slice(&[255, 0, 0, 255]));
    assert_eq!(given(Ok(red.clone())).surface.images[0], Some(red));
    // Why the decoder outside failed, a size other than the header's: warnings naming the image.
    let m = given(Err("its PNG data is broken (the browser could not decode it: no)".into()));
    assert!(m.surface.images[0].is_none());
    assert!(
        warned(&m, &["image 0 ('checker')", "the browser could not decode it"]),
        "{:?}",
        m.warnings
    );
    let two = surface::Image { width: 2, height: 1, rgba: vec![0; 8] };
    let m = given(Ok(two));
    assert!(warned(&m, &["image 0", "2 × 1", "header says 8 × 8"]), "{:?}", m.warnings);
    let short = surface::Image { width: 8, height: 8, rgba: vec![0; 10] };
    assert!(warned(&given(Ok(short)), &["image 0", "10 bytes"]));
    // The limits hold for them too: checked on the file, before any pixel is taken.
    let few = Limits { max_image_pixels: 63, ..Limits::default() };
    let m = load_with(&files, &few, true, DecodedImages::from([(0, Ok(pixels))])).unwrap();
    assert!(m.surface.images[0].is_none() && warned(&m, &["maxImagePixels"]));
}

#[test]
fn colour_attribute_rules() {
    let (mut json, bin) = crate::sample::coloured_gltf(None);
    // COLOR_0 not marked normalized: read as normalized, with a warning.
    json["accessors"][4]["normalized"] = json!(false);
    let m = load(&[file("c.glb", glb(&json, &bin))], &Limits::default()).unwrap();
    assert!(warned(&m, &["COLOR_0", "normalized"]), "{:?}", m.warnings);
    assert!(m.surface.vertex_colour.iter().flatten().all(|c| c[3] == 1.0));
    // A COLOR_0 of the wrong type is left out; the geometry is read.
    json["accessors"][4]["type"] = json!("VEC2");
    let m = load(&[file("c.glb", glb(&json, &bin))], &Limits::default()).unwrap();
    assert!(warned(&m, &["COLOR_0", "VEC2", "left out"]), "{:?}", m.warnings);
    assert!(m.surface.vertex_colour.is_empty());
    // A missing material is white, with a warning.
    json["meshes"][0]["primitives"][1]["material"] = json!(7);
    let m = load(&[file("c.glb", glb(&json, &bin))], &Limits::default()).unwrap();
    assert!(warned(&m, &["material 7"]), "{:?}", m.warnings);
}

/// CRC-32 of PNG chunks (ISO 3309), bit by bit.
fn crc32(b: &[u8]) -> u32 {
    let mut c = !0u32;
    for &x in b {
        c ^= x as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

#[test]
fn texture_transform_and_sampler_are_applied() {
    use crate::sample::CHECKER;
    use surface::linear_to_srgb;
    let (mut json, bin) = crate::sample::coloured_gltf(None);
    // Offset by half the image: with clamping, every point of the front face's top-left
    // quadrant samples the bottom-right one.
    json["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"]
        ["KHR_texture_transform"] = json!({"offset": [0.5, 0.5]});
    let m = load(&[file("t.glb", glb(&json, &bin))], &Limits::default()).unwrap();
    let t = &m.surface.materials[0].texture.as_ref().unwrap();
    assert_eq!(t.transform, [1.0, 0.0, 0.5, 0.0, 1.0, 0.5]);
    assert_eq!(t.wrap, [surface::Wrap::Clamp; 2]);
    assert!(t.nearest);
    let srgb = |c: [f32; 4]| [0, 1, 2].map(|k| linear_to_srgb(c[k]));
    for (k, tri) in m.triangles.iter().enumerate() {
        if !tri.iter().all(|v| v[2] == 1.0) {
            continue;
        }
        // The corner of the triangle at uv nearest (0, 0), nudged inside.
        let b = tri
            .iter()
            .map(|v| v[0] / 2.0 + (1.0 - v[1]))
            .enumerate()
            .fold((0, f32::MAX), |a, (i, d)| if d < a.1 { (i, d) } else { a })
            .0;
        let mut w = [0.05f32; 3];
        w[b] = 0.9;
        let uv = [0, 1].map(|c| (0..3).map(|i| w[i] * m.surface.uv[k][i][c]).sum::<f32>());
        let q = |u: f32, v: f32| CHECKER[(v >= 0.5) as usize * 2 + (u >= 0.5) as usize];
        let (u, v) = ((uv[0] + 0.5).min(0.99), (uv[1] + 0.5).min(0.99));
        assert_eq!(srgb(m.surface.colour_at(k, w)), q(u, v), "triangle {k} at uv {uv:?}");
    }
    // Repeat (the default) instead: the offset wraps around.
    json["samplers"][0] = json!({"magFilter": 9728});
    let m = load(&[file("t.glb", glb(&json, &bin))], &Limits::default()).unwrap();
    assert_eq!(m.surface.materials[0].texture.as_ref().unwrap().wrap, [surface::Wrap::Repeat; 2]);
}
