//! The buffers (glTF §3.6.1): the GLB blob, base64 data URIs, and dropped files matched by the
//! URI's name.

use super::json::{compressed_error, Doc};
use super::{to_usize, InputFile};
use crate::error::{Error, Result};
use base64::Engine as _;
use std::borrow::Cow;
use std::cell::OnceCell;

/// The buffers' bytes (§3.6.1), resolved on first use: the GLB blob, a data URI, or a dropped
/// file matched by the URI's file name.
pub(super) struct Buffers<'a> {
    pub(super) doc: &'a Doc,
    pub(super) bin: Option<&'a [u8]>,
    pub(super) files: &'a [InputFile],
    model_name: &'a str,
    cells: Vec<OnceCell<Cow<'a, [u8]>>>,
}

const BASE64: base64::engine::GeneralPurpose = base64::engine::GeneralPurpose::new(
    &base64::alphabet::STANDARD,
    base64::engine::GeneralPurposeConfig::new()
        .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent),
);

fn percent_decode(s: &str) -> Vec<u8> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    out
}

/// True when `uri` starts with a URI scheme (RFC 3986 §3.1), like `http:` or `file:`.
fn has_scheme(uri: &str) -> bool {
    let Some(colon) = uri.find(':') else {
        return false;
    };
    let scheme = &uri[..colon];
    let mut chars = scheme.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
}

fn file_components(name: &str) -> Vec<&str> {
    name.split(['/', '\\']).filter(|c| !c.is_empty() && *c != ".").collect()
}

impl<'a> Buffers<'a> {
    pub(super) fn new(
        doc: &'a Doc,
        bin: Option<&'a [u8]>,
        files: &'a [InputFile],
        model_name: &'a str,
    ) -> Self {
        let cells = doc.root.buffers.iter().map(|_| OnceCell::new()).collect();
        Buffers { doc, bin, files, model_name, cells }
    }

    pub(super) fn get(&self, b: usize) -> Result<&[u8]> {
        let Some(cell) = self.cells.get(b) else {
            return Err(Error::input(format!(
                "buffer {b} does not exist (the file has {} buffers)",
                self.cells.len()
            )));
        };
        if let Some(d) = cell.get() {
            return Ok(d);
        }
        let data = self.resolve(b)?;
        Ok(cell.get_or_init(|| data))
    }

    fn resolve(&self, b: usize) -> Result<Cow<'a, [u8]>> {
        let doc = self.doc;
        let buffer = doc
            .root
            .buffers
            .get(b)
            .ok_or_else(|| Error::input(format!("buffer {b} does not exist")))?;
        let declared = to_usize(buffer.byte_length.0, || format!("buffer {b}'s byteLength"))?;
        let (data, source): (Cow<'a, [u8]>, String) = match &buffer.uri {
            None => match self.bin {
                // §3.6.1.2: the GLB-stored buffer is the first one, without a URI.
                Some(bin) if b == 0 => (Cow::Borrowed(bin), "the GLB's BIN chunk".into()),
                _ if doc.ext(format!("/buffers/{b}/extensions/EXT_meshopt_compression")) => {
                    return Err(compressed_error("EXT_meshopt_compression"))
                }
                _ => {
                    return Err(Error::input(format!(
                    "buffer {b} has no data: it has no uri and '{}' has no GLB BIN chunk for it",
                    self.model_name
                )))
                }
            },
            Some(uri) => self.resolve_uri(&format!("buffer {b}"), "buffer", uri)?,
        };
        if data.len() < declared {
            return Err(Error::input(format!(
                "buffer {b} ({source}) has {} bytes but declares byteLength {declared}: the file is truncated",
                data.len()
            )));
        }
        Ok(match data {
            Cow::Borrowed(d) => Cow::Borrowed(&d[..declared]),
            Cow::Owned(mut v) => {
                v.truncate(declared);
                Cow::Owned(v)
            }
        })
    }

    /// §2.8: a data URI, or a relative path matched against the dropped files by name; `what`
    /// names the buffer or image in messages, `kind` is "buffer" or "image".
    pub(super) fn resolve_uri(
        &self,
        what: &str,
        kind: &str,
        uri: &str,
    ) -> Result<(Cow<'a, [u8]>, String)> {
        let shown: String = uri.chars().take(80).collect();
        let shown = if shown.len() < uri.len() { format!("{shown}…") } else { shown };
        if uri.len() >= 5 && uri[..5].eq_ignore_ascii_case("data:") {
            let rest = &uri[5..];
            let Some((header, payload)) = rest.split_once(',') else {
                return Err(Error::input(format!("{what}'s data URI has no ',' before its data")));
            };
            let data = if header.to_ascii_lowercase().ends_with(";base64") {
                BASE64
                    .decode(payload.trim())
                    .map_err(|e| Error::input(format!("{what}'s data URI holds bad base64: {e}")))?
            } else {
                percent_decode(payload)
            };
            return Ok((Cow::Owned(data), format!("a data URI of {} characters", uri.len())));
        }
        let never =
            "Popup never fetches or reads files by itself: drop the file together with the .gltf";
        if uri.starts_with("//") || uri.starts_with("\\\\") || has_scheme(uri) {
            return Err(Error::input(format!(
                "{what}'s URI '{shown}' points to another host or scheme and is never fetched \
                 ({never}, and make the .gltf name it by a relative path)"
            )));
        }
        let path = uri.split(['?', '#']).next().unwrap_or("");
        let decoded = String::from_utf8_lossy(&percent_decode(path)).into_owned();
        let parts = file_components(&decoded);
        if decoded.starts_with('/') || decoded.starts_with('\\') || parts.contains(&"..") {
            return Err(Error::input(format!(
                "{what}'s URI '{shown}' points outside the model's folder and is never fetched: {never}"
            )));
        }
        let Some(&base) = parts.last() else {
            return Err(Error::input(format!("{what} has an empty URI")));
        };
        let matches = |f: &&InputFile| file_components(&f.name).last() == Some(&base);
        let exact = |f: &&InputFile| file_components(&f.name).ends_with(&parts);
        let candidates: Vec<&InputFile> = self.files.iter().filter(matches).collect();
        let found =
            candidates.iter().copied().find(exact).or(candidates.first().copied()).or_else(|| {
                self.files.iter().find(|f| {
                    file_components(&f.name).last().is_some_and(|n| n.eq_ignore_ascii_case(base))
                })
            });
        match found {
            Some(f) => Ok((Cow::Borrowed(&f.bytes[..]), format!("'{}'", f.name))),
            None => Err(Error::input(format!(
                "the model needs the external {kind} '{decoded}' ({what}), which was not given: \
                 drop it together with '{}' (it is never fetched)",
                self.model_name
            ))),
        }
    }
}
