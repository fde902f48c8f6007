//! The images of base colour textures (glTF §3.8.2): from a buffer view of the GLB, a data
//! URI, or a dropped file matched by name; PNG or JPEG by their first bytes. The size limits
//! are checked on the encoded bytes and on the header's width × height before decoding. An
//! image that is missing, broken, refused or of another format is a warning: the card is made
//! without that colour.
//!
//! The pixels come from the decoders here (`png`, `zune-jpeg`: cargo feature `decoders`, on by
//! default) or from outside: the page's generator module is built without them, and the
//! browser decodes the images that [`super::encoded_images`] lists (DESIGN §5).

use super::buffers::Buffers;
use super::surface::Image;
use crate::options::Limits;
use serde_json::Value;
use std::borrow::Cow;
use std::collections::BTreeMap;

/// Images decoded outside the library (by the browser), by glTF image index: the pixels, or
/// why there are none (a sentence such as "the browser could not decode it").
pub type DecodedImages = BTreeMap<usize, std::result::Result<Image, String>>;

/// A texture image as the model holds it, checked against the limits, for a decoder outside
/// the library.
#[derive(Debug, Clone, PartialEq)]
pub struct EncodedImage {
    /// The glTF image index.
    pub index: usize,
    /// "image 0 ('colormap')", as warnings name it.
    pub label: String,
    /// "image/png" or "image/jpeg".
    pub mime: &'static str,
    /// Width and height from the header.
    pub width: u32,
    pub height: u32,
    pub bytes: Vec<u8>,
}

/// Image `i` before decoding: its name in messages, its bytes and what its header says.
pub(super) struct Source<'a> {
    pub(super) label: String,
    pub(super) bytes: Cow<'a, [u8]>,
    pub(super) mime: &'static str,
    pub(super) width: u32,
    pub(super) height: u32,
}

impl Source<'_> {
    fn fail(&self, why: &str) -> String {
        fail(&self.label, why)
    }
}

fn fail(label: &str, why: &str) -> String {
    format!("{label} was not used: {why}; the card has no colour from it")
}

/// Finds image `i`'s bytes and reads its header, checking the limits; or says in one sentence
/// why it cannot be used.
pub(super) fn source<'a>(
    buffers: &'a Buffers<'_>,
    i: usize,
    limits: &Limits,
) -> std::result::Result<Source<'a>, String> {
    let doc = buffers.doc;
    let entry = doc.value.pointer(&format!("/images/{i}"));
    let name = entry.and_then(|e| e.get("name")).and_then(Value::as_str).filter(|n| !n.is_empty());
    let uri = entry.and_then(|e| e.get("uri")).and_then(Value::as_str);
    let label = match (name, uri) {
        (Some(n), _) => format!("image {i} ('{n}')"),
        (None, Some(u)) if !u.starts_with("data:") => format!("image {i} ('{u}')"),
        _ => format!("image {i}"),
    };
    let bytes: Cow<'a, [u8]> = match (entry, uri) {
        (None, _) => return Err(fail(&label, "it does not exist")),
        (Some(_), Some(uri)) => {
            buffers.resolve_uri(&label, "image", uri).map_err(|e| fail(&label, &e.message))?.0
        }
        (Some(e), None) => {
            let Some(v) = e.get("bufferView").and_then(Value::as_u64) else {
                return Err(fail(&label, "it has neither a uri nor a bufferView"));
            };
            let v = usize::try_from(v).unwrap_or(usize::MAX);
            Cow::Borrowed(
                super::accessors::view_bytes(doc, buffers, v, &label)
                    .map_err(|e| fail(&label, &e.message))?
                    .0,
            )
        }
    };
    check(label, bytes, limits)
}

/// An image's bytes checked against the limits and its header read; or why it cannot be used.
pub(super) fn check<'a>(
    label: String,
    bytes: Cow<'a, [u8]>,
    limits: &Limits,
) -> std::result::Result<Source<'a>, String> {
    if bytes.len() as u64 > limits.max_image_bytes {
        let why = format!(
            "it is {} bytes, above the limit of {} bytes (raise limits.maxImageBytes to use it)",
            bytes.len(),
            limits.max_image_bytes
        );
        return Err(fail(&label, &why));
    }
    let (mime, width, height) = header(&bytes).map_err(|why| fail(&label, &why))?;
    let n = width as u64 * height as u64;
    if n > limits.max_image_pixels {
        let why = format!(
            "it is {width} × {height} pixels, above the limit of {} pixels (raise \
             limits.maxImagePixels to use it)",
            limits.max_image_pixels
        );
        return Err(fail(&label, &why));
    }
    Ok(Source { label, bytes, mime, width, height })
}

/// Loads image `i`: its pixels from `decoded` where they are there, else decoded here; or says
/// in one sentence why not.
pub(super) fn load_image(
    buffers: &Buffers<'_>,
    i: usize,
    limits: &Limits,
    decoded: &mut DecodedImages,
) -> std::result::Result<Image, String> {
    finish(source(buffers, i, limits)?, i, limits, decoded)
}

/// Image `i` from its checked source: its pixels from `decoded` where they are there (checked
/// against the header), else decoded here.
pub(super) fn finish(
    src: Source<'_>,
    i: usize,
    limits: &Limits,
    decoded: &mut DecodedImages,
) -> std::result::Result<Image, String> {
    match decoded.remove(&i) {
        Some(Ok(img)) => {
            if (img.width, img.height) != (src.width as usize, src.height as usize) {
                let why = format!(
                    "it was decoded to {} × {} pixels, but its header says {} × {}",
                    img.width, img.height, src.width, src.height
                );
                return Err(src.fail(&why));
            }
            if img.rgba.len() != img.width * img.height * 4 {
                let why = format!(
                    "its decoded pixels are {} bytes, not 4 × {} × {}",
                    img.rgba.len(),
                    img.width,
                    img.height
                );
                return Err(src.fail(&why));
            }
            Ok(img)
        }
        Some(Err(why)) => Err(src.fail(&why)),
        None => decode_here(&src, limits.max_image_pixels),
    }
}

#[cfg(feature = "decoders")]
fn decode_here(src: &Source<'_>, max_pixels: u64) -> std::result::Result<Image, String> {
    decode(&src.bytes, max_pixels).map_err(|why| src.fail(&why))
}

#[cfg(not(feature = "decoders"))]
fn decode_here(src: &Source<'_>, _max_pixels: u64) -> std::result::Result<Image, String> {
    Err(src.fail(
        "this build decodes no images itself (the page's generator leaves them to the browser: \
         pass them to generate decoded, see modelImages and decodeImages)",
    ))
}

/// The format and size an image's header gives ("image/png" or "image/jpeg", width, height),
/// without decoding it.
pub fn header(bytes: &[u8]) -> std::result::Result<(&'static str, u32, u32), String> {
    let be32 = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        // The first chunk is IHDR (PNG §11.2.2): length, type, width, height.
        if bytes.len() < 24 || &bytes[12..16] != b"IHDR" {
            return Err("its PNG data is broken (it has no IHDR header)".into());
        }
        return Ok(("image/png", be32(&bytes[16..20]), be32(&bytes[20..24])));
    }
    if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        // Markers from after SOI, each FF xx then a big-endian length, up to the frame header
        // (SOFn, ITU T.81 §B.2.2): length, precision, height, width.
        let mut at = 2;
        while at + 4 <= bytes.len() {
            if bytes[at] != 0xFF {
                break;
            }
            let marker = bytes[at + 1];
            if marker == 0xFF {
                at += 1; // fill byte
                continue;
            }
            if matches!(marker, 0x01 | 0xD0..=0xD7) {
                at += 2; // no length
                continue;
            }
            let len = u16::from_be_bytes([bytes[at + 2], bytes[at + 3]]) as usize;
            let sof = matches!(marker, 0xC0..=0xCF) && !matches!(marker, 0xC4 | 0xC8 | 0xCC);
            if sof {
                if at + 9 > bytes.len() || len < 7 {
                    break;
                }
                let h = u16::from_be_bytes([bytes[at + 5], bytes[at + 6]]) as u32;
                let w = u16::from_be_bytes([bytes[at + 7], bytes[at + 8]]) as u32;
                return Ok(("image/jpeg", w, h));
            }
            if marker == 0xD9 || marker == 0xDA || len < 2 {
                break; // end of image, or scan data before any frame header
            }
            at += 2 + len;
        }
        return Err("its JPEG data is broken (no frame header)".into());
    }
    Err(neither(bytes))
}

fn neither(bytes: &[u8]) -> String {
    let head: String = bytes.iter().take(4).map(|b| format!("{b:02x}")).collect();
    format!("it is neither PNG nor JPEG (it starts with bytes {head})")
}

/// Decodes a PNG or JPEG into sRGB RGBA8, refusing more than `max_pixels` pixels before
/// decoding them.
#[cfg(feature = "decoders")]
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
    Err(neither(bytes))
}
