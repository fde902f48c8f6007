//! Wavefront OBJ with its MTL material libraries and texture images (DESIGN §3.1.2), read
//! with the `tobj` crate into the same [`Mesh`] the glTF reader makes: polygons fanned into
//! triangles, wound as the file winds them (counter-clockwise seen from the front, as glTF),
//! in the file's own units and axes (OBJ has neither; exporters write Y up, as glTF, and the
//! card's shape does not depend on the unit).
//!
//! The MTL files and images are matched among the dropped files by name, as a `.gltf`'s
//! buffers are: the path the OBJ or MTL gives, else its last part, else that part ignoring
//! case. A material's colour is its diffuse texture (`map_Kd`) where it has one, else its
//! diffuse colour (`Kd`, taken as linear RGB, as Blender writes it), with its dissolve (`d`)
//! as alpha. OBJ's texture coordinates start at the bottom-left; glTF's, which the surface
//! uses, at the top-left: v becomes 1 − v.

use super::surface::{Material, Texture, Wrap, NO_MATERIAL};
use super::{InputFile, Mesh};
use crate::error::{Error, Result};
use crate::options::Limits;
use std::io::BufReader;

/// True when the file is named `.obj`.
pub fn is_obj(f: &InputFile) -> bool {
    f.name.to_ascii_lowercase().ends_with(".obj")
}

/// A texture image the materials use: how messages name it and the file that holds it.
#[derive(Debug)]
pub struct TextureFile<'a> {
    pub label: String,
    pub file: &'a InputFile,
}

fn components(name: &str) -> Vec<&str> {
    name.split(['/', '\\']).filter(|c| !c.is_empty() && *c != ".").collect()
}

/// The dropped file a path in the OBJ or MTL names, if any.
fn find<'a>(files: &'a [InputFile], path: &str) -> Option<&'a InputFile> {
    let parts = components(path);
    let base = *parts.last()?;
    fn last(f: &InputFile) -> Option<&str> {
        components(&f.name).last().copied()
    }
    files
        .iter()
        .find(|f| components(&f.name).ends_with(&parts))
        .or_else(|| files.iter().find(|f| last(f) == Some(base)))
        .or_else(|| files.iter().find(|f| last(f).is_some_and(|n| n.eq_ignore_ascii_case(base))))
}

/// The file a `map_Kd` names: the whole rest of its line, else its last word (options such
/// as `-s 1 1 1` come before the name).
fn find_texture<'a>(files: &'a [InputFile], spec: &str) -> Option<&'a InputFile> {
    find(files, spec.trim()).or_else(|| find(files, spec.split_whitespace().last()?))
}

/// Reads the OBJ file `model` with the MTL files and images among `files`: the mesh (colours
/// without their images, which the caller loads) and the texture images by index.
pub fn read<'a>(
    files: &'a [InputFile],
    model: &InputFile,
    limits: &Limits,
) -> Result<(Mesh, Vec<TextureFile<'a>>)> {
    let name = &model.name;
    let warnings = std::cell::RefCell::new(Vec::new());
    let load_mtl = |p: &std::path::Path| -> tobj::MTLLoadResult {
        let shown = p.to_string_lossy();
        let Some(f) = find(files, &shown) else {
            warnings.borrow_mut().push(format!(
                "'{name}' uses the material library '{shown}', which was not given: drop it \
                 together with the .obj; the card has no colour from it"
            ));
            return Err(tobj::LoadError::OpenFileFailed);
        };
        tobj::load_mtl_buf(&mut BufReader::new(&f.bytes[..])).inspect_err(|e| {
            warnings.borrow_mut().push(format!(
                "the material library '{}' cannot be read ({e}); the card has no colour from it",
                f.name
            ));
        })
    };
    let opts = tobj::LoadOptions { triangulate: true, ..Default::default() };
    let (models, mats) = tobj::load_obj_buf(&mut BufReader::new(&model.bytes[..]), &opts, load_mtl)
        .map_err(|e| Error::input(format!("'{name}' cannot be read as OBJ: {e}")))?;
    let mut warnings = warnings.into_inner();
    let mats = mats.unwrap_or_default();

    let count: u64 = models.iter().map(|m| m.mesh.indices.len() as u64 / 3).sum();
    if count > limits.max_triangles {
        return Err(Error::limit(format!(
            "'{name}' has {count} triangles, above the limit of {}: raise limits.maxTriangles to \
             load it, or simplify the model",
            limits.max_triangles
        )));
    }
    let mut textures: Vec<TextureFile<'a>> = Vec::new();
    let mut materials = Vec::new();
    for m in &mats {
        let d = m.diffuse.unwrap_or([1.0; 3]);
        let alpha = m.dissolve.unwrap_or(1.0);
        let mut texture = None;
        if let Some(spec) = m.diffuse_texture.as_deref().filter(|s| !s.trim().is_empty()) {
            match find_texture(files, spec) {
                Some(file) => {
                    let image = match textures.iter().position(|t| std::ptr::eq(t.file, file)) {
                        Some(i) => i,
                        None => {
                            let label = format!("the texture '{}'", file.name);
                            textures.push(TextureFile { label, file });
                            textures.len() - 1
                        }
                    };
                    texture = Some(Texture {
                        image,
                        tex_coord: 0,
                        wrap: [Wrap::Repeat; 2],
                        nearest: false,
                        transform: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0],
                    });
                }
                None => warnings.push(format!(
                    "material '{}' uses the texture '{}', which was not given: drop it together \
                     with the .obj; the card has its diffuse colour instead",
                    m.name,
                    spec.trim()
                )),
            }
        }
        let factor =
            if texture.is_some() { [1.0, 1.0, 1.0, alpha] } else { [d[0], d[1], d[2], alpha] };
        materials.push(Material { factor, texture });
    }

    let mut mesh = Mesh::default();
    let textured = materials.iter().any(|m| m.texture.is_some());
    for model_part in &models {
        let m = &model_part.mesh;
        let material = match model_part.mesh.material_id {
            Some(i) if i < materials.len() => i as u32,
            _ => NO_MATERIAL,
        };
        let corner = |k: usize| -> Result<[f32; 3]> {
            let i = m.indices[k] as usize;
            match m.positions.get(3 * i..3 * i + 3) {
                Some(p) if p.iter().all(|x| x.is_finite()) => Ok([p[0], p[1], p[2]]),
                Some(_) => Err(Error::input(format!(
                    "'{name}': vertex {} has a coordinate that is not a number",
                    i + 1
                ))),
                None => Err(Error::input(format!(
                    "'{name}': a face of '{}' uses vertex {}, which does not exist",
                    model_part.name,
                    i + 1
                ))),
            }
        };
        let uv = |k: usize| -> [f32; 2] {
            let Some(&i) = m.texcoord_indices.get(k) else { return [0.0; 2] };
            match m.texcoords.get(2 * i as usize..2 * i as usize + 2) {
                Some(t) => [t[0], 1.0 - t[1]],
                None => [0.0; 2],
            }
        };
        for t in 0..m.indices.len() / 3 {
            let k = 3 * t;
            mesh.triangles.push([corner(k)?, corner(k + 1)?, corner(k + 2)?]);
            if !materials.is_empty() {
                mesh.surface.material.push(material);
            }
            if textured {
                mesh.surface.uv.push([uv(k), uv(k + 1), uv(k + 2)]);
            }
        }
    }
    if mesh.triangles.is_empty() {
        return Err(Error::input(format!("'{name}' has no faces: the OBJ holds no triangle mesh")));
    }
    mesh.surface.materials = materials;
    mesh.warnings = warnings;
    Ok((mesh, textures))
}
