//! STL (DESIGN §3.1.2), binary and ASCII, read with the `stl_io` crate into the same
//! [`Mesh`] the glTF reader makes. STL has no units: the numbers are taken as millimetres
//! ([`UNITS`]) and turned into metres, glTF's unit, and a warning says so and how to set the
//! card's size (the sheet and margin: the card is scaled to the sheet); it has no colour.
//!
//! Binary or ASCII is told by the size, not by the first word: a binary file is 84 bytes plus
//! 50 per triangle its header counts (many binary files begin with `solid` too, which would
//! send `stl_io` to its ASCII reader, so such a header is blanked before it reads). The
//! triangle count is checked against the limit before a triangle is read.

use super::{InputFile, Mesh};
use crate::error::{Error, Result};
use crate::options::Limits;
use std::borrow::Cow;

/// The unit STL numbers are read in, and what the warning says.
pub const UNITS: &str = "millimetres";
const TO_METRES: f64 = 1e-3;

/// True when the file is named `.stl`.
pub fn is_stl(f: &InputFile) -> bool {
    f.name.to_ascii_lowercase().ends_with(".stl")
}

/// The triangle count of a binary STL, if the file's size is exactly that of one.
fn binary_count(b: &[u8]) -> Option<u64> {
    let n = u32::from_le_bytes(b.get(80..84)?.try_into().ok()?) as u64;
    (b.len() as u64 == 84 + 50 * n).then_some(n)
}

/// Reads the STL file `f`: its triangles in metres, in file order, wound as the file winds them.
pub fn load(f: &InputFile, limits: &Limits) -> Result<Mesh> {
    let name = &f.name;
    let bytes: Cow<'_, [u8]> = match binary_count(&f.bytes) {
        Some(n) => {
            check_count(n, name, limits)?;
            if f.bytes.starts_with(b"solid") {
                let mut b = f.bytes.clone();
                b[..5].copy_from_slice(b"STL  ");
                Cow::Owned(b)
            } else {
                Cow::Borrowed(&f.bytes[..])
            }
        }
        None => {
            let text = f.bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&f.bytes);
            let start = text.iter().position(|c| !c.is_ascii_whitespace()).unwrap_or(text.len());
            let text = &text[start..];
            if !text.starts_with(b"solid") {
                return Err(Error::input(format!(
                    "'{name}' is not an STL file: neither binary (84 bytes and 50 per triangle; \
                     it is {} bytes) nor ASCII (beginning with 'solid')",
                    f.bytes.len()
                )));
            }
            // stl_io wants "solid " with its space, which a nameless "solid\n" lacks.
            let mut b = b"solid ".to_vec();
            b.extend_from_slice(&text[5..]);
            Cow::Owned(b)
        }
    };
    let mut cursor = std::io::Cursor::new(&bytes[..]);
    let reader = stl_io::create_stl_reader(&mut cursor)
        .map_err(|e| Error::input(format!("'{name}' cannot be read as STL: {e}")))?;
    let mut triangles = Vec::new();
    for (k, t) in reader.enumerate() {
        let t = t.map_err(|e| {
            Error::input(format!("'{name}' cannot be read as STL at triangle {}: {e}", k + 1))
        })?;
        if triangles.len() as u64 >= limits.max_triangles {
            check_count(triangles.len() as u64 + 1, name, limits)?;
        }
        let mut tri = [[0f32; 3]; 3];
        for (c, v) in tri.iter_mut().zip(t.vertices.iter()) {
            for a in 0..3 {
                let x = v[a];
                if !x.is_finite() {
                    return Err(Error::input(format!(
                        "'{name}': triangle {} has a coordinate that is not a number ({x})",
                        k + 1
                    )));
                }
                c[a] = (x as f64 * TO_METRES) as f32;
            }
        }
        triangles.push(tri);
    }
    if triangles.is_empty() {
        return Err(Error::input(format!("'{name}' has no triangles")));
    }
    let mut mesh = Mesh::plain(triangles);
    mesh.warnings.push(format!(
        "'{name}' is STL, which has no units: its numbers were taken as {UNITS}. The card is \
         scaled to fit the sheet whatever the unit: to change its size, set the sheet and its \
         margin (--sheet, --margin; on the page, Sheet and Margin)"
    ));
    Ok(mesh)
}

fn check_count(n: u64, name: &str, limits: &Limits) -> Result<()> {
    if n > limits.max_triangles {
        return Err(Error::limit(format!(
            "'{name}' has {n} triangles or more, above the limit of {}: raise limits.maxTriangles \
             to load it, or simplify the model",
            limits.max_triangles
        )));
    }
    Ok(())
}
