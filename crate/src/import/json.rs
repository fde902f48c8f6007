//! The parsed glTF JSON ([`Doc`]), typed and as a value tree, with the warnings of reading
//! it. The lowest layer of the reader: the buffers, the accessors and the document read it,
//! and it reads none of them.

use super::HINT;
use crate::error::{Error, Result};
use gltf::json as gj;
use serde_json::Value;
use std::cell::RefCell;

/// The parsed JSON: typed, and as a value tree for the extension objects.
pub(super) struct Doc {
    pub(super) root: gj::Root,
    pub(super) value: Value,
    pub(super) quantized: bool,
    /// What was read liberally or left out (colour only), each said once.
    pub(super) warnings: RefCell<Vec<String>>,
}

/// The error for a mesh compressed with Draco or meshopt, which the reader cannot decode.
pub(super) fn compressed_error(ext: &str) -> Error {
    let kind = if ext.contains("draco") { "Draco" } else { "meshopt" };
    Error::unsupported(format!(
        "the mesh is {kind}-compressed ({ext}), which Popup cannot read: export the model again \
         uncompressed (turn off {kind} compression in the exporter)"
    ))
}

impl Doc {
    pub(super) fn parse(json: &[u8], name: &str) -> Result<Doc> {
        let value: Value = serde_json::from_slice(json)
            .map_err(|e| Error::input(format!("'{name}': the glTF JSON is malformed: {e}")))?;
        if !value.is_object() {
            return Err(Error::input(format!(
                "not a glTF model: '{name}' is JSON but not an object: {HINT}"
            )));
        }
        if let Some(v) = value.pointer("/asset/version").and_then(Value::as_str) {
            if v.split('.').next() != Some("2") {
                return Err(Error::unsupported(format!(
                    "'{name}' is glTF {v}: only glTF 2.0 is read; convert the model to glTF 2.0"
                )));
            }
        }
        // Read from the value tree, not from the text again: the JSON is parsed once, and the
        // generator module carries no second copy of the typed parser (57 KiB of wasm, issue
        // 16). The message then names no line and column, only what is wrong.
        let root = <gj::Root as serde::Deserialize<'_>>::deserialize(&value)
            .map_err(|e| Error::input(format!("'{name}' is not valid glTF 2.0 JSON: {e}")))?;
        let quantized = root
            .extensions_used
            .iter()
            .chain(&root.extensions_required)
            .any(|e| e == "KHR_mesh_quantization");
        Ok(Doc { root, value, quantized, warnings: RefCell::new(Vec::new()) })
    }

    /// Records a warning (once).
    pub(super) fn warn(&self, w: String) {
        let mut v = self.warnings.borrow_mut();
        if !v.contains(&w) {
            v.push(w);
        }
    }
}
