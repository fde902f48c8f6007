//! The images of base colour textures (glTF §3.8.2): from a buffer view of the GLB, a data
//! URI, or a dropped file matched by name; PNG or JPEG by their first bytes. The size limits
//! are checked on the encoded bytes and on the header's width × height before decoding. An
//! image that is missing, broken, refused or of another format is a warning: the card is made
//! without that colour.

use super::buffers::Buffers;
use super::surface::Image;
use crate::options::Limits;
use serde_json::Value;
use std::borrow::Cow;

/// Loads image `i`, or says in one sentence why not.
pub(super) fn load_image(
    buffers: &Buffers<'_>,
    i: usize,
    limits: &Limits,
) -> std::result::Result<Image, String> {
    let doc = buffers.doc;
    let entry = doc.value.pointer(&format!("/images/{i}"));
    let name = entry.and_then(|e| e.get("name")).and_then(Value::as_str).filter(|n| !n.is_empty());
    let uri = entry.and_then(|e| e.get("uri")).and_then(Value::as_str);
    let label = match (name, uri) {
        (Some(n), _) => format!("image {i} ('{n}')"),
        (None, Some(u)) if !u.starts_with("data:") => format!("image {i} ('{u}')"),
        _ => format!("image {i}"),
    };
    let fail = |why: String| format!("{label} was not used: {why}; the card has no colour from it");
    let bytes: Cow<'_, [u8]> = match (entry, uri) {
        (None, _) => return Err(fail("it does not exist".into())),
        (Some(_), Some(uri)) => {
            buffers.resolve_uri(&label, "image", uri).map_err(|e| fail(e.message))?.0
        }
        (Some(e), None) => {
            let Some(v) = e.get("bufferView").and_then(Value::as_u64) else {
                return Err(fail("it has neither a uri nor a bufferView".into()));
            };
            let v = usize::try_from(v).unwrap_or(usize::MAX);
            Cow::Borrowed(
                super::accessors::view_bytes(doc, buffers, v, &label)
                    .map_err(|e| fail(e.message))?
                    .0,
            )
        }
    };
    if bytes.len() as u64 > limits.max_image_bytes {
        return Err(fail(format!(
            "it is {} bytes, above the limit of {} bytes (raise limits.maxImageBytes to use it)",
            bytes.len(),
            limits.max_image_bytes
        )));
    }
    decode(&bytes, limits.max_image_pixels).map_err(fail)
}

/// Decodes a PNG or JPEG into sRGB RGBA8, refusing more than `max_pixels` pixels before
/// decoding them.
pub fn decode(bytes: &[u8], max_pixels: u64) -> std::result::Result<Image, String> {
    let too_big = |w: usize, h: usize| {
        let n = w as u64 * h as u64;
        (n > max_pixels).then(|| {
            format!(
                "it is {w} × {h} pixels, above the limit of {max_pixels} pixels (raise \
                 limits.maxImagePixels to use it)"
            )
        })
    };
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
        dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let bad = |e: png::DecodingError| format!("its PNG data is broken ({e})");
        let (w, h) = {
            let info = dec.read_header_info().map_err(bad)?;
            (info.width as usize, info.height as usize)
        };
        if let Some(why) = too_big(w, h) {
            return Err(why);
        }
        let mut reader = dec.read_info().map_err(bad)?;
        let size = reader.output_buffer_size().ok_or("its PNG is too large to decode")?;
        let mut buf = vec![0; size];
        let info = reader.next_frame(&mut buf).map_err(bad)?;
        let (w, h) = (info.width as usize, info.height as usize);
        let px = w * h;
        let rgba: Vec<u8> = match info.color_type {
            png::ColorType::Rgba => buf[..px * 4].to_vec(),
            png::ColorType::Rgb => {
                buf[..px * 3].chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect()
            }
            png::ColorType::GrayscaleAlpha => {
                buf[..px * 2].chunks_exact(2).flat_map(|p| [p[0], p[0], p[0], p[1]]).collect()
            }
            png::ColorType::Grayscale => buf[..px].iter().flat_map(|&g| [g, g, g, 255]).collect(),
            png::ColorType::Indexed => return Err("its PNG palette was not expanded".into()),
        };
        return Ok(Image { width: w, height: h, rgba });
    }
    if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        use zune_jpeg::zune_core::bytestream::ZCursor;
        use zune_jpeg::zune_core::colorspace::ColorSpace;
        use zune_jpeg::zune_core::options::DecoderOptions;
        let opts = DecoderOptions::default()
            .jpeg_set_out_colorspace(ColorSpace::RGBA)
            .set_max_width(1 << 16)
            .set_max_height(1 << 16);
        let mut dec = zune_jpeg::JpegDecoder::new_with_options(ZCursor::new(bytes), opts);
        let bad = |e: zune_jpeg::errors::DecodeErrors| format!("its JPEG data is broken ({e:?})");
        dec.decode_headers().map_err(bad)?;
        let info = dec.info().ok_or("its JPEG has no header")?;
        let (w, h) = (info.width as usize, info.height as usize);
        if let Some(why) = too_big(w, h) {
            return Err(why);
        }
        let rgba = dec.decode().map_err(bad)?;
        if rgba.len() < w * h * 4 {
            return Err("its JPEG decoded to fewer pixels than its header says".into());
        }
        return Ok(Image { width: w, height: h, rgba });
    }
    let head: String = bytes.iter().take(4).map(|b| format!("{b:02x}")).collect();
    Err(format!("it is neither PNG nor JPEG (it starts with bytes {head})"))
}
