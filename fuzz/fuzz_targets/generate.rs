//! Import plus generation on arbitrary bytes: `popup::generate`, the path the page and the
//! command line use, with small options so that one execution stays fast.
//!
//! Input layout:
//! - starts with `glTF`: the whole input is one GLB file (`model.glb`), options from defaults
//!   below (the raw shared models are seeds as they are);
//! - otherwise byte 0 is a tag: bit 0 set = a `.gltf` JSON plus a `.bin`, clear = one GLB;
//!   bytes 1..5 choose the options (resolution 16–48, rotation, ground and backdrop
//!   fractions, smoothing, up axis, the detail control — strict 2 mm feature, relief,
//!   islands, straight cut lines (the rotation byte's low bit) — and the supports); for a `.gltf`, bytes 5..7 (u16 LE) are the JSON's length, the JSON
//!   follows (`model.gltf`) and the rest is `model.bin`.
//!
//! With byte 1's top bit set, the texture images take the page's path instead: listed by
//! `import::encoded_images` and handed to `pipeline::generate_decoded` as the browser would
//! decode them — pixels made of the input's bytes, a decoding error, or pixels of the wrong
//! size or length (what a hostile embedder could pass).
//!
//! Automatic openings, supports, colour (textures in the GLB are decoded) and the view
//! deviation run inside `generate`; the up-axis detection of
//! the placement search runs on every mesh the importer accepts. Any card must pass the verifier; an error must never be `Internal` (that is the pipeline
//! saying its own card failed verification).
#![no_main]

use libfuzzer_sys::fuzz_target;
use popup::import::surface::Image;
use popup::import::DecodedImages;
use popup::options::Limits;
use popup::{verify, ErrorKind, InputFile, Options};

/// The images of `files` as a browser might hand them over, chosen by the bytes of `data`.
fn decoded(files: &[InputFile], o: &Options, data: &[u8]) -> DecodedImages {
    let mut out = DecodedImages::new();
    let Ok(list) = popup::import::encoded_images(files, &o.limits) else {
        return out;
    };
    for (k, e) in list.iter().enumerate() {
        let pick = data.get(k % data.len().max(1)).copied().unwrap_or(0);
        let (w, h) = (e.width as usize, e.height as usize);
        let pixels = |len: usize| -> Vec<u8> {
            (0..len).map(|t| data.get(t % data.len().max(1)).copied().unwrap_or(0)).collect()
        };
        let image = match pick % 4 {
            _ if w * h > 1 << 18 => Err("the browser could not decode it".to_string()),
            0 => Ok(Image { width: w, height: h, rgba: pixels(w * h * 4) }),
            1 => Err("the browser could not decode it".to_string()),
            2 => Ok(Image { width: w + 1, height: h, rgba: pixels((w + 1) * h * 4) }),
            _ => Ok(Image { width: w, height: h, rgba: pixels(w * h * 4 + 1) }),
        };
        out.insert(e.index, image);
    }
    out
}

fn options(b: [u8; 4]) -> Options {
    Options {
        resolution: 16 + u32::from(b[0]) % 33,
        rotate_deg: f64::from(b[1]) * (360.0 / 256.0) - 180.0,
        ground: f64::from(b[2] & 0x0f) / 20.0,
        backdrop: f64::from(b[2] >> 4) / 20.0,
        smoothing: u32::from(b[3] % 8),
        up_axis: if b[3] & 0x80 != 0 {
            popup::options::UpAxis::Z
        } else {
            popup::options::UpAxis::Y
        },
        // The detail control and the supports (DESIGN §3.5, §3.5.1).
        strict_feature: b[3] & 0x08 != 0,
        relief_mm: if b[3] & 0x10 != 0 { 2.5 } else { 0.0 },
        min_island_mm2: if b[3] & 0x20 != 0 { 16.0 } else { 0.0 },
        min_feature_mm: if b[3] & 0x08 != 0 { 2.0 } else { 1.0 },
        supports: b[3] & 0x40 == 0,
        straight_cuts: b[1] & 1 == 1,
        limits: Limits {
            max_input_bytes: 4 << 20,
            max_triangles: 200_000,
            max_resolution: 64,
            max_grid_cells: 2_000_000,
            ..Limits::default()
        },
        ..Options::default()
    }
}

fn file(name: &str, bytes: &[u8]) -> InputFile {
    InputFile { name: name.into(), bytes: bytes.to_vec() }
}

fuzz_target!(|data: &[u8]| {
    let (files, o) = if data.starts_with(b"glTF") {
        (vec![file("model.glb", data)], options([16, 128, 0, 4]))
    } else {
        if data.len() < 5 {
            return;
        }
        let o = options([data[1], data[2], data[3], data[4]]);
        let rest = &data[5..];
        if data[0] & 1 == 0 {
            (vec![file("model.glb", rest)], o)
        } else {
            let n = rest.get(..2).map_or(0, |l| usize::from(u16::from_le_bytes([l[0], l[1]])));
            let rest = rest.get(2..).unwrap_or(&[]);
            let (json, bin) = rest.split_at(n.min(rest.len()));
            (vec![file("model.gltf", json), file("model.bin", bin)], o)
        }
    };
    // Up-axis detection on whatever the importer accepts (it voxelizes coarsely on its own).
    if let Ok(mesh) = popup::import::load(&files, &o.limits) {
        let _ = popup::placement::detect_up(&mesh);
    }
    let browser = !data.starts_with(b"glTF") && data.get(1).is_some_and(|b| b & 0x80 != 0);
    let made = if browser {
        let images = decoded(&files, &o, data);
        popup::pipeline::generate_decoded(&files, images, &o, &mut |_, _| {})
    } else {
        popup::generate(&files, &o)
    };
    match made {
        Ok(card) => {
            let r = verify::verify(&card.layout);
            assert!(r.ok, "a card that fails the verifier: {:?}", r.problems);
        }
        Err(e) => {
            assert!(e.kind != ErrorKind::Internal, "internal error: {e}");
            assert!(!e.message.is_empty(), "an error without a message ({:?})", e.kind);
        }
    }
});
