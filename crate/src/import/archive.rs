//! Archives (DESIGN §3.1.1): a dropped `.zip` — a Sketchfab download (`scene.gltf`,
//! `scene.bin`, `textures/…`, or a `.glb` inside), an OBJ with its MTL and textures, an STL —
//! opened into its files before a reader chooses the model among them. Read with the `zip`
//! crate, within limits checked before anything is inflated: at most [`MAX_ENTRIES`] entries,
//! the files' declared sizes together within `limits.maxInputBytes`, no entry larger than
//! [`MAX_RATIO`] times its compressed size (past [`RATIO_FREE`] bytes) — and while inflating,
//! no entry yields more than it declared. No zip bomb gets past the first entry it inflates.
//!
//! An entry's name is the archive's name, `/`, and its path inside (`house.zip/scene.gltf`),
//! so every message names the archive and the file in it. Folders, macOS resource forks
//! (`__MACOSX/`, `._*`) and archives inside the archive are left out.

use super::InputFile;
use crate::error::{Error, Result};
use crate::options::Limits;
use std::borrow::Cow;
use std::io::Read;

/// Most entries an archive may hold (a Sketchfab download holds tens).
pub const MAX_ENTRIES: usize = 1000;
/// Largest ratio of an entry's size to its compressed size (deflated glTF JSON and meshes come
/// to 2-20; a zip bomb to a thousand and more).
pub const MAX_RATIO: u64 = 100;
/// Entries up to this size (bytes) may have any ratio: a small file of zeros is no bomb.
pub const RATIO_FREE: u64 = 1 << 20;

/// True when the file is a zip archive: by its first bytes (a local file header or an empty
/// archive's end record), or by its name.
pub fn is_zip(f: &InputFile) -> bool {
    f.bytes.starts_with(b"PK\x03\x04")
        || f.bytes.starts_with(b"PK\x05\x06")
        || f.name.to_ascii_lowercase().ends_with(".zip")
}

/// The files with every zip archive among them replaced by the files it holds (borrowed as
/// they are when there is none). The total size counts each archive's contents instead of
/// the archive.
pub fn expand<'a>(files: &'a [InputFile], limits: &Limits) -> Result<Cow<'a, [InputFile]>> {
    if !files.iter().any(is_zip) {
        return Ok(Cow::Borrowed(files));
    }
    let mut out = Vec::new();
    let mut total: u64 = files.iter().filter(|f| !is_zip(f)).map(|f| f.bytes.len() as u64).sum();
    for f in files {
        if is_zip(f) {
            open(f, limits, &mut total, &mut out)?;
        } else {
            out.push(f.clone());
        }
    }
    Ok(Cow::Owned(out))
}

fn open(f: &InputFile, limits: &Limits, total: &mut u64, out: &mut Vec<InputFile>) -> Result<()> {
    let name = &f.name;
    let bad = |why: String| Error::input(format!("the archive '{name}' {why}"));
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(&f.bytes[..]))
        .map_err(|e| bad(format!("cannot be read as a zip archive: {e}")))?;
    if zip.len() > MAX_ENTRIES {
        return Err(Error::limit(format!(
            "the archive '{name}' holds {} entries, above the limit of {MAX_ENTRIES}: unpack it \
             and drop the model's own files",
            zip.len()
        )));
    }
    let mut found = 0;
    for i in 0..zip.len() {
        let mut entry = zip
            .by_index(i)
            .map_err(|e| bad(format!("has an entry ({}) that cannot be read: {e}", i + 1)))?;
        let path = entry
            .name()
            .map_err(|e| bad(format!("has an entry ({}) whose name cannot be read: {e}", i + 1)))?
            .replace('\\', "/");
        let base = path.rsplit('/').next().unwrap_or("");
        if entry.is_dir()
            || base.is_empty()
            || base.starts_with("._")
            || path.starts_with("__MACOSX/")
            || base.to_ascii_lowercase().ends_with(".zip")
        {
            continue;
        }
        let full = format!("{name}/{path}");
        if entry.encrypted() {
            return Err(Error::unsupported(format!(
                "'{full}' is encrypted: unpack the archive with its password first"
            )));
        }
        let (size, packed) = (entry.size(), entry.compressed_size());
        if size > RATIO_FREE && size > packed.saturating_mul(MAX_RATIO) {
            return Err(Error::limit(format!(
                "'{full}' inflates from {packed} to {size} bytes, more than {MAX_RATIO} times: \
                 the archive is refused as a zip bomb"
            )));
        }
        *total = total.saturating_add(size);
        if *total > limits.max_input_bytes {
            return Err(Error::limit(format!(
                "the archive '{name}' unpacks to more than {} bytes (at '{full}'), above the \
                 limit: raise limits.maxInputBytes to load it",
                limits.max_input_bytes
            )));
        }
        // The declared size bounds what is read: an entry that yields more is refused.
        let mut bytes = Vec::with_capacity(size.min(64 << 20) as usize);
        (&mut entry)
            .take(size.saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(|e| Error::input(format!("'{full}' cannot be unpacked: {e}")))?;
        if bytes.len() as u64 != size {
            return Err(Error::input(format!(
                "'{full}' unpacks to {}{} bytes, not the {size} its archive declares: the \
                 archive is damaged or forged",
                bytes.len(),
                if bytes.len() as u64 > size { " or more" } else { "" }
            )));
        }
        out.push(InputFile { name: full, bytes });
        found += 1;
    }
    if found == 0 {
        return Err(bad("holds no files".into()));
    }
    Ok(())
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests;
