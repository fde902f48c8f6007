//! The container (glTF §4.4): which of the dropped files is the model, and its JSON text and
//! GLB binary chunk.

use super::{InputFile, HINT};
use crate::error::{Error, Result};

fn lower_name(f: &InputFile) -> String {
    f.name.to_ascii_lowercase()
}

fn is_glb_bytes(b: &[u8]) -> bool {
    b.starts_with(b"glTF")
}

fn strip_bom(b: &[u8]) -> &[u8] {
    b.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(b)
}

fn is_json_bytes(b: &[u8]) -> bool {
    strip_bom(b).iter().find(|c| !c.is_ascii_whitespace()) == Some(&b'{')
}

fn name_list(files: &[&InputFile]) -> String {
    let mut s: Vec<String> = files.iter().take(5).map(|f| format!("'{}'", f.name)).collect();
    if files.len() > 5 {
        s.push(format!("and {} more", files.len() - 5));
    }
    s.join(", ")
}

/// The model file among `files`: the one `.glb`, else the one `.gltf`, else by content.
pub(super) fn choose_model(files: &[InputFile]) -> Result<&InputFile> {
    if files.is_empty() {
        return Err(Error::input(format!("no file was given: {HINT}")));
    }
    let by_ext = |ext: &str| -> Vec<&InputFile> {
        files.iter().filter(|f| lower_name(f).ends_with(ext)).collect()
    };
    let (glb, gltf) = (by_ext(".glb"), by_ext(".gltf"));
    let named: Vec<&InputFile> = glb.iter().chain(gltf.iter()).copied().collect();
    match named.len() {
        1 => return Ok(named[0]),
        0 => {}
        _ => {
            return Err(Error::input(format!(
                "several models were given ({}): drop one .glb, or one .gltf with its .bin files",
                name_list(&named)
            )))
        }
    }
    let by_content: Vec<&InputFile> =
        files.iter().filter(|f| is_glb_bytes(&f.bytes) || is_json_bytes(&f.bytes)).collect();
    match by_content.len() {
        1 => Ok(by_content[0]),
        0 => {
            let all: Vec<&InputFile> = files.iter().collect();
            let what = if files.iter().all(|f| f.bytes.is_empty()) {
                format!("{} {} empty", name_list(&all), if all.len() == 1 { "is" } else { "are" })
            } else {
                format!("{} holds neither GLB nor glTF JSON", name_list(&all))
            };
            Err(Error::input(format!("not a glTF model: {what}: {HINT}")))
        }
        _ => Err(Error::input(format!(
            "several files look like models ({}): drop one .glb, or one .gltf with its .bin files",
            name_list(&by_content)
        ))),
    }
}

pub(super) fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// The JSON text and the GLB binary chunk, if any.
pub(super) fn split_container(model: &InputFile) -> Result<(&[u8], Option<&[u8]>)> {
    let (name, bytes) = (&model.name, &model.bytes[..]);
    if bytes.is_empty() {
        return Err(Error::input(format!("not a glTF model: '{name}' is empty (0 bytes): {HINT}")));
    }
    if is_glb_bytes(bytes) {
        return split_glb(bytes, name);
    }
    if lower_name(model).ends_with(".glb") {
        let head: String = bytes.iter().take(4).map(|b| format!("{b:02x}")).collect();
        return Err(Error::input(format!(
            "'{name}' is not a GLB file: it starts with bytes {head}, not the magic 'glTF' \
             (676c5446); the file is damaged or is another format"
        )));
    }
    Ok((strip_bom(bytes), None))
}

/// GLB container (§4.4): 12-byte header, a JSON chunk, an optional BIN chunk. Every length is
/// checked against the file before any slice is taken.
fn split_glb<'a>(bytes: &'a [u8], name: &str) -> Result<(&'a [u8], Option<&'a [u8]>)> {
    pub(super) const JSON: u32 = 0x4E4F_534A;
    pub(super) const BIN: u32 = 0x004E_4942;
    let len = bytes.len();
    let (Some(version), Some(declared)) = (u32_at(bytes, 4), u32_at(bytes, 8)) else {
        return Err(Error::input(format!(
            "'{name}' is truncated: {len} bytes, shorter than the 12-byte GLB header"
        )));
    };
    if version != 2 {
        let msg =
            format!("'{name}' is GLB version {version}: only glTF 2.0 (GLB version 2) is read");
        return Err(if version == 1 { Error::unsupported(msg) } else { Error::input(msg) });
    }
    let declared = declared as usize;
    if declared > len {
        return Err(Error::input(format!(
            "'{name}' is truncated: its GLB header declares {declared} bytes but the file has {len}"
        )));
    }
    let data = &bytes[..declared.max(12)];
    let (mut pos, mut chunk, mut json, mut bin) = (12usize, 0usize, None, None);
    while pos < data.len() {
        let (Some(clen), Some(ctype)) = (u32_at(data, pos), u32_at(data, pos + 4)) else {
            return Err(Error::input(format!(
                "'{name}' is truncated: GLB chunk {chunk} at byte {pos} has no complete 8-byte \
                 header (the file is {declared} bytes)"
            )));
        };
        let start = pos + 8;
        let end = match start.checked_add(clen as usize) {
            Some(e) if e <= data.len() => e,
            _ => {
                return Err(Error::input(format!(
                    "'{name}' is truncated or damaged: GLB chunk {chunk} declares {clen} bytes, \
                     but only {} remain of the file's {declared} bytes",
                    data.len() - start
                )))
            }
        };
        let body = &data[start..end];
        if chunk == 0 {
            if ctype != JSON {
                return Err(Error::input(format!(
                    "'{name}' is damaged: the first GLB chunk must be JSON (type {ctype:#010x})"
                )));
            }
            json = Some(body);
        } else if ctype == BIN && bin.is_none() {
            bin = Some(body);
        } // Chunks of other types are ignored (§4.4.3.1).
        pos = end;
        chunk += 1;
    }
    match json {
        Some(j) => Ok((j, bin)),
        None => Err(Error::input(format!("'{name}' is damaged: the GLB has no JSON chunk"))),
    }
}
