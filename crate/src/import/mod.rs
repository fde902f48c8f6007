//! Import (DESIGN §3.1): every triangle of a glTF 2.0 scene in world space, or of an OBJ or
//! STL file, as one [`Mesh`].
//!
//! Zip archives among the files are opened first ([`archive`]); then the model among the
//! files is chosen by its kind: glTF (a `.glb`, or a `.gltf` with its buffers), else OBJ
//! ([`obj`], with its MTL files and textures), else STL ([`stl`]). For glTF the JSON is parsed
//! by `gltf::json`; the GLB container, the buffers (GLB blob, base64 data URIs, dropped files
//! matched by name) and the accessors are resolved here, and every offset or length read from
//! the file is bounds-checked before use. Section numbers (§) refer to the glTF 2.0
//! specification.

use crate::error::{Error, Result};
use crate::options::Limits;

mod accessors;
pub mod archive;
mod buffers;
mod container;
mod document;
mod images;
mod json;
pub mod obj;
pub mod stl;
pub mod surface;

use buffers::Buffers;
use container::{choose_model, split_container};
use document::Draw;
#[cfg(feature = "decoders")]
pub use images::decode as decode_image;
pub use images::{header as image_header, DecodedImages, EncodedImage};
use json::Doc;
pub use surface::Surface;

/// One input file: its name (used to match external buffers of a `.gltf`) and its bytes.
#[derive(Debug, Clone)]
pub struct InputFile {
    pub name: String,
    pub bytes: Vec<u8>,
}

/// Triangles in the file's own world space (glTF: Y up, metres), node transforms applied,
/// wound counter-clockwise seen from the front (mirroring transforms flipped back), with what
/// colours them.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    pub triangles: Vec<[[f32; 3]; 3]>,
    /// Per triangle, what colours it (empty: the model is uncoloured).
    pub surface: Surface,
    /// What the reader read liberally or left out, each a sentence naming it (the card is
    /// made anyway).
    pub warnings: Vec<String>,
}

impl Mesh {
    /// A mesh of these triangles, without colour.
    pub fn plain(triangles: Vec<[[f32; 3]; 3]>) -> Mesh {
        Mesh { triangles, ..Mesh::default() }
    }
}

/// Loads the model among `files`: one `.glb`, or one `.gltf` with its external `.bin` files
/// (and texture images) matched by name, or one `.obj` with its `.mtl` files and textures, or
/// one `.stl`; any of them in a `.zip` (a Sketchfab download). Never touches the file system
/// or the network.
pub fn load(files: &[InputFile], limits: &Limits) -> Result<Mesh> {
    load_with(files, limits, true, DecodedImages::new())
}

/// [`load`]; without `decode` no texture is read (the card will not be coloured). The images
/// in `decoded` (by glTF image index) are taken as they are; the others are decoded here
/// (cargo feature `decoders`) or, without it, left out with a warning.
pub fn load_with(
    files: &[InputFile],
    limits: &Limits,
    decode: bool,
    decoded: DecodedImages,
) -> Result<Mesh> {
    check_size(files, limits)?;
    let files = archive::expand(files, limits)?;
    match kind(&files)? {
        Kind::Gltf => load_gltf(&files, limits, decode, decoded),
        Kind::Obj(model) => load_obj(&files, model, limits, decode, decoded),
        Kind::Stl(model) => stl::load(model, limits),
    }
}

/// What the files hold: a glTF model, an OBJ or an STL (the file).
enum Kind<'a> {
    Gltf,
    Obj(&'a InputFile),
    Stl(&'a InputFile),
}

/// glTF where a `.glb` or `.gltf` is among the files (or none is named `.obj` or `.stl`: the
/// glTF reader then looks at the contents and says what is wrong), else the one `.obj`, else
/// the one `.stl`.
fn kind(files: &[InputFile]) -> Result<Kind<'_>> {
    let named = |ext: &str| files.iter().any(|f| f.name.to_ascii_lowercase().ends_with(ext));
    if named(".glb") || named(".gltf") {
        return Ok(Kind::Gltf);
    }
    for (pick, what) in [(obj::is_obj as fn(&InputFile) -> bool, "OBJ"), (stl::is_stl, "STL")] {
        let found: Vec<&InputFile> = files.iter().filter(|f| pick(f)).collect();
        match found[..] {
            [] => {}
            [one] => return Ok(if what == "OBJ" { Kind::Obj(one) } else { Kind::Stl(one) }),
            _ => {
                let names: Vec<String> =
                    found.iter().take(5).map(|f| format!("'{}'", f.name)).collect();
                return Err(Error::input(format!(
                    "several {what} models were given ({}): drop one",
                    names.join(", ")
                )));
            }
        }
    }
    Ok(Kind::Gltf)
}

fn check_size(files: &[InputFile], limits: &Limits) -> Result<()> {
    let total: u64 = files.iter().map(|f| f.bytes.len() as u64).fold(0, u64::saturating_add);
    if total > limits.max_input_bytes {
        return Err(Error::limit(format!(
            "the input is {total} bytes, above the limit of {} bytes: raise limits.maxInputBytes to load it",
            limits.max_input_bytes
        )));
    }
    Ok(())
}

fn load_obj(
    files: &[InputFile],
    model: &InputFile,
    limits: &Limits,
    decode: bool,
    mut decoded: DecodedImages,
) -> Result<Mesh> {
    let (mut mesh, textures) = obj::read(files, model, limits)?;
    let mut used = vec![false; textures.len()];
    for &m in &mesh.surface.material {
        if let Some(t) = mesh.surface.materials.get(m as usize).and_then(|m| m.texture.as_ref()) {
            used[t.image] = true;
        }
    }
    let mut images = vec![None; textures.len()];
    for (i, t) in textures.iter().enumerate().filter(|&(i, _)| used[i] && decode) {
        let src = images::check(t.label.clone(), t.file.bytes[..].into(), limits);
        match src.and_then(|s| images::finish(s, i, limits, &mut decoded)) {
            Ok(img) => images[i] = Some(img),
            Err(w) => mesh.warnings.push(w),
        }
    }
    mesh.surface.images = images;
    Ok(mesh)
}

fn load_gltf(
    files: &[InputFile],
    limits: &Limits,
    decode: bool,
    mut decoded: DecodedImages,
) -> Result<Mesh> {
    let model = open(files, limits)?;
    let (doc, draws) = (&model.doc, &model.draws);
    let buffers = Buffers::new(doc, model.bin, files, model.name);
    let materials = doc.materials();
    let mut mesh = Mesh::default();
    for draw in draws {
        doc.emit(&buffers, draw, &materials, &mut mesh)?;
    }
    if mesh.triangles.is_empty() {
        return Err(Error::input("the model has no triangles"));
    }
    // The images of the materials drawn, each decoded once; one that fails is a warning.
    let n_images = doc.value.pointer("/images").and_then(|v| v.as_array()).map_or(0, Vec::len);
    let mut used = vec![false; materials.len()];
    for &m in &mesh.surface.material {
        if let Some(u) = used.get_mut(m as usize) {
            *u = true;
        }
    }
    let mut images: Vec<Option<surface::Image>> = vec![None; n_images];
    let mut tried = vec![false; n_images];
    for (m, mat) in materials.iter().enumerate() {
        let Some(t) = mat.texture.as_ref().filter(|_| used[m] && decode) else { continue };
        match tried.get_mut(t.image) {
            Some(true) => continue,
            Some(flag) => *flag = true,
            None => {
                doc.warn(format!(
                    "material {m}'s texture uses image {}, which does not exist; the card has \
                     no colour from it",
                    t.image
                ));
                continue;
            }
        }
        match images::load_image(&buffers, t.image, limits, &mut decoded) {
            Ok(img) => images[t.image] = Some(img),
            Err(w) => doc.warn(w),
        }
    }
    mesh.surface.materials = materials;
    mesh.surface.images = images;
    mesh.warnings = doc.warnings.take();
    Ok(mesh)
}

/// The texture images the model's drawn primitives may use, as the files hold them, each
/// once, for a decoder outside the library: those of the base colour textures of the
/// materials the drawn primitives name. Images that cannot be used (missing, over a limit,
/// neither PNG nor JPEG) are left out: [`load_with`] says why in a warning. Fails as
/// [`load`] does on a model it cannot read.
pub fn encoded_images(files: &[InputFile], limits: &Limits) -> Result<Vec<EncodedImage>> {
    check_size(files, limits)?;
    let files = archive::expand(files, limits)?;
    let model = match kind(&files)? {
        Kind::Gltf => open(&files, limits)?,
        Kind::Obj(model) => {
            let (mesh, textures) = obj::read(&files, model, limits)?;
            let mut out = Vec::new();
            for m in &mesh.surface.materials {
                let Some(t) = &m.texture else { continue };
                if out.iter().any(|e: &EncodedImage| e.index == t.image) {
                    continue;
                }
                let file = &textures[t.image];
                if let Ok(src) =
                    images::check(file.label.clone(), file.file.bytes[..].into(), limits)
                {
                    out.push(EncodedImage {
                        index: t.image,
                        label: src.label,
                        mime: src.mime,
                        width: src.width,
                        height: src.height,
                        bytes: src.bytes.into_owned(),
                    });
                }
            }
            return Ok(out);
        }
        Kind::Stl(_) => return Ok(Vec::new()),
    };
    let doc = &model.doc;
    let buffers = Buffers::new(doc, model.bin, &files, model.name);
    let materials = doc.materials();
    let mut seen = Vec::new();
    let mut out = Vec::new();
    for draw in &model.draws {
        let Some(t) = doc.material_of(draw).and_then(|m| materials.get(m)?.texture.as_ref()) else {
            continue;
        };
        if seen.contains(&t.image) {
            continue;
        }
        seen.push(t.image);
        if let Ok(src) = images::source(&buffers, t.image, limits) {
            out.push(EncodedImage {
                index: t.image,
                label: src.label,
                mime: src.mime,
                width: src.width,
                height: src.height,
                bytes: src.bytes.into_owned(),
            });
        }
    }
    Ok(out)
}

/// The model among the files, parsed, with the primitives to draw, within the limits.
struct Model<'a> {
    name: &'a str,
    bin: Option<&'a [u8]>,
    doc: Doc,
    draws: Vec<Draw>,
}

fn open<'a>(files: &'a [InputFile], limits: &Limits) -> Result<Model<'a>> {
    let model = choose_model(files)?;
    let (json, bin) = split_container(model)?;
    let doc = Doc::parse(json, &model.name)?;
    doc.check_required_extensions()?;
    let draws = doc.plan_draws()?;
    let count = draws.iter().map(|d| d.triangles).fold(0, u64::saturating_add);
    if count > limits.max_triangles {
        return Err(Error::limit(format!(
            "the model has {count} triangles, above the limit of {}: raise limits.maxTriangles \
             to load it, or simplify the model",
            limits.max_triangles
        )));
    }
    if count == 0 {
        return Err(Error::input("the model has no triangles: its scene holds no triangle mesh"));
    }
    Ok(Model { name: &model.name, bin, doc, draws })
}

pub(super) const HINT: &str =
    "drop a .glb, a .gltf with its .bin files, an .obj with its .mtl files, an .stl, or a .zip of one";

pub(super) fn to_usize(v: u64, what: impl FnOnce() -> String) -> Result<usize> {
    usize::try_from(v).map_err(|_| Error::input(format!("{} ({v}) is too large", what())))
}

#[cfg(test)]
mod tests;
