//! The document: the parsed glTF JSON's extensions, materials, scene graph and the
//! primitives to draw.

use super::accessors::{Elements, Role};
use super::buffers::Buffers;
use super::json::{compressed_error, Doc};
use super::surface::{Material, Texture, Wrap, NO_MATERIAL};
use super::Mesh;
use crate::error::{Error, Result};
use gj::mesh::{Mode, Semantic};
use gj::validation::Checked;
use glam::{DMat3, DMat4, DQuat, DVec3};
use gltf::json as gj;
use serde_json::Value;

/// One primitive to draw under one node.
pub(super) struct Draw {
    pub(super) node: usize,
    mesh: usize,
    pub(super) prim: usize,
    world: DMat4,
    pub(super) triangles: u64,
}

fn is_compression(ext: &str) -> bool {
    matches!(
        ext,
        "KHR_draco_mesh_compression" | "EXT_meshopt_compression" | "KHR_meshopt_compression"
    )
}

/// Required extensions that change nothing in the geometry we read, or that we implement.
fn understood(ext: &str) -> bool {
    const PREFIXES: [&str; 3] = ["KHR_materials_", "KHR_texture_", "EXT_texture_"];
    const NAMES: [&str; 4] = [
        "KHR_mesh_quantization",
        "KHR_lights_punctual",
        "KHR_xmp_json_ld",
        "KHR_animation_pointer",
    ];
    PREFIXES.iter().any(|p| ext.starts_with(p)) || NAMES.contains(&ext)
}

fn with_name(kind: &str, i: usize, name: Option<&str>) -> String {
    match name {
        Some(n) if !n.is_empty() => format!("{kind} {i} ('{n}')"),
        _ => format!("{kind} {i}"),
    }
}

impl Doc {
    /// The base colour of every material (§3.9.2), read from the JSON; what cannot be read
    /// is left at glTF's default (white, no texture) with a warning.
    pub(super) fn materials(&self) -> Vec<Material> {
        let n = self.value.pointer("/materials").and_then(Value::as_array).map_or(0, Vec::len);
        (0..n).map(|m| self.material(m)).collect()
    }

    fn material(&self, m: usize) -> Material {
        let pbr = self.value.pointer(&format!("/materials/{m}/pbrMetallicRoughness"));
        let label = with_name(
            "material",
            m,
            self.value.pointer(&format!("/materials/{m}/name")).and_then(Value::as_str),
        );
        let mut factor = [1.0f32; 4];
        if let Some(f) = pbr.and_then(|p| p.get("baseColorFactor")) {
            let nums: Option<Vec<f64>> =
                f.as_array().map(|a| a.iter().filter_map(Value::as_f64).collect());
            match nums {
                Some(v) if v.len() == 4 && v.iter().all(|c| c.is_finite()) => {
                    for (o, c) in factor.iter_mut().zip(v) {
                        *o = c.clamp(0.0, 1.0) as f32;
                    }
                }
                _ => self.warn(format!(
                    "{label} has a baseColorFactor that is not four numbers; it is read as white"
                )),
            }
        }
        let texture = pbr.and_then(|p| p.get("baseColorTexture")).and_then(|t| {
            let t_index = t.get("index").and_then(Value::as_u64)? as usize;
            let tex = self.value.pointer(&format!("/textures/{t_index}"));
            let Some(source) = tex.and_then(|x| x.get("source")).and_then(Value::as_u64) else {
                self.warn(format!(
                    "{label}'s base colour texture {t_index} has no PNG or JPEG source; the \
                     card has no colour from it"
                ));
                return None;
            };
            let sampler = tex
                .and_then(|x| x.get("sampler"))
                .and_then(Value::as_u64)
                .and_then(|s| self.value.pointer(&format!("/samplers/{s}")));
            let code = |k: &str| sampler.and_then(|s| s.get(k)).and_then(Value::as_u64);
            let mut tex_coord = t.get("texCoord").and_then(Value::as_u64).unwrap_or(0);
            let mut transform = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
            if let Some(x) = t.pointer("/extensions/KHR_texture_transform") {
                let pair = |k: &str, d: f64| -> [f64; 2] {
                    let a = x.get(k).and_then(Value::as_array);
                    let g = |i: usize| {
                        a.and_then(|a| a.get(i)).and_then(Value::as_f64).filter(|v| v.is_finite())
                    };
                    [g(0).unwrap_or(d), g(1).unwrap_or(d)]
                };
                let [ox, oy] = pair("offset", 0.0);
                let [sx, sy] = pair("scale", 1.0);
                let r = x.get("rotation").and_then(Value::as_f64).filter(|v| v.is_finite());
                let (sin, cos) = r.unwrap_or(0.0).sin_cos();
                // T · R · S with R = [cos sin; −sin cos] (the extension's matrices).
                transform = [cos * sx, sin * sy, ox, -sin * sx, cos * sy, oy].map(|v| v as f32);
                if let Some(c) = x.get("texCoord").and_then(Value::as_u64) {
                    tex_coord = c;
                }
            }
            Some(Texture {
                image: source as usize,
                tex_coord: tex_coord.min(u32::MAX as u64) as u32,
                wrap: [Wrap::from_gl(code("wrapS")), Wrap::from_gl(code("wrapT"))],
                nearest: code("magFilter") == Some(9728),
                transform,
            })
        });
        Material { factor, texture }
    }

    /// §3.12: a client must refuse a model that requires an extension it does not implement.
    pub(super) fn check_required_extensions(&self) -> Result<()> {
        for ext in &self.root.extensions_required {
            if is_compression(ext) {
                return Err(compressed_error(ext));
            }
            if !understood(ext) {
                return Err(Error::unsupported(format!(
                    "the model requires the glTF extension {ext}, which Popup does not understand: \
                     export it again without {ext}"
                )));
            }
        }
        Ok(())
    }

    fn mesh_label(&self, m: usize) -> String {
        let name = self.root.meshes.get(m).and_then(|x| mesh_name(x));
        with_name("mesh", m, name)
    }

    fn node_label(&self, n: usize) -> String {
        let name = self.root.nodes.get(n).and_then(|x| node_name(x));
        with_name("node", n, name)
    }

    pub(super) fn ext(&self, pointer: String) -> bool {
        self.value.pointer(&pointer).is_some()
    }

    /// The scene's root nodes (§3.4): the default scene, else scene 0, else every node that is
    /// no node's child.
    fn scene_roots(&self) -> Result<Vec<usize>> {
        let root = &self.root;
        let scene = match root.scene {
            Some(s) => Some(root.scenes.get(s.value()).ok_or_else(|| {
                Error::input(format!(
                    "the default scene {} does not exist (the file has {} scenes)",
                    s.value(),
                    root.scenes.len()
                ))
            })?),
            None => root.scenes.first(),
        };
        if let Some(scene) = scene {
            return Ok(scene.nodes.iter().map(|n| n.value()).collect());
        }
        let mut is_child = vec![false; root.nodes.len()];
        for node in &root.nodes {
            for c in node.children.iter().flatten() {
                if let Some(flag) = is_child.get_mut(c.value()) {
                    *flag = true;
                }
            }
        }
        let roots: Vec<usize> = (0..root.nodes.len()).filter(|&n| !is_child[n]).collect();
        if roots.is_empty() && !root.nodes.is_empty() {
            return Err(Error::input(
                "the node hierarchy has a cycle: every node is some node's child",
            ));
        }
        Ok(roots)
    }

    /// Walks the scene graph iteratively (§3.5), composing transforms; a node met again while
    /// it is its own ancestor is a cycle.
    pub(super) fn plan_draws(&self) -> Result<Vec<Draw>> {
        enum Step {
            Enter(usize, DMat4, Option<usize>),
            Exit(usize),
        }
        const ON_PATH: u8 = 1;
        const DONE: u8 = 2;
        let nodes = &self.root.nodes;
        let mut state = vec![0u8; nodes.len()];
        let mut stack: Vec<Step> = self
            .scene_roots()?
            .into_iter()
            .rev()
            .map(|n| Step::Enter(n, DMat4::IDENTITY, None))
            .collect();
        let mut draws = Vec::new();
        while let Some(step) = stack.pop() {
            let (n, parent_world, parent) = match step {
                Step::Exit(n) => {
                    state[n] = DONE;
                    continue;
                }
                Step::Enter(n, w, p) => (n, w, p),
            };
            let Some(node) = nodes.get(n) else {
                let by = match parent {
                    Some(p) => format!("{} lists child node {n}", self.node_label(p)),
                    None => format!("the scene lists node {n}"),
                };
                return Err(Error::input(format!(
                    "{by}, which does not exist (the file has {} nodes)",
                    nodes.len()
                )));
            };
            match state[n] {
                ON_PATH => {
                    return Err(Error::input(format!(
                        "the node hierarchy has a cycle: {} is its own ancestor (glTF §3.5 \
                         requires the nodes to form trees)",
                        self.node_label(n)
                    )))
                }
                // A node with two parents breaks §3.5 too; draw it once.
                DONE => continue,
                _ => {}
            }
            state[n] = ON_PATH;
            let world = parent_world * self.local_matrix(n, node)?;
            if !world.is_finite() {
                return Err(Error::input(format!(
                    "the transforms of {} and its ancestors overflow to infinity",
                    self.node_label(n)
                )));
            }
            if let Some(m) = node.mesh {
                self.plan_mesh(n, m.value(), world, &mut draws)?;
            }
            stack.push(Step::Exit(n));
            for c in node.children.iter().flatten().rev() {
                stack.push(Step::Enter(c.value(), world, Some(n)));
            }
        }
        Ok(draws)
    }

    /// The node's local matrix (§3.5.2): `matrix` (column-major), else T·R·S.
    fn local_matrix(&self, n: usize, node: &gj::Node) -> Result<DMat4> {
        let bad =
            |what: &str| Error::input(format!("{} has a {what} transform", self.node_label(n)));
        if let Some(m) = node.matrix {
            let m = DMat4::from_cols_array(&m.map(f64::from));
            return if m.is_finite() { Ok(m) } else { Err(bad("non-finite")) };
        }
        let t = DVec3::from_array(node.translation.unwrap_or([0.0; 3]).map(f64::from));
        let s = DVec3::from_array(node.scale.unwrap_or([1.0; 3]).map(f64::from));
        let q = node.rotation.map(|q| q.0).unwrap_or([0.0, 0.0, 0.0, 1.0]).map(f64::from);
        let q = DQuat::from_array(q);
        if !(t.is_finite() && s.is_finite() && q.is_finite()) {
            return Err(bad("non-finite"));
        }
        let len = q.length();
        if !(len > 1e-12 && len.is_finite()) {
            return Err(bad("zero-length rotation quaternion in its"));
        }
        Ok(DMat4::from_scale_rotation_translation(s, q / len, t))
    }

    fn plan_mesh(&self, n: usize, m: usize, world: DMat4, draws: &mut Vec<Draw>) -> Result<()> {
        let root = &self.root;
        let mesh = root.meshes.get(m).ok_or_else(|| {
            Error::input(format!(
                "{} refers to mesh {m}, which does not exist (the file has {} meshes)",
                self.node_label(n),
                root.meshes.len()
            ))
        })?;
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let label = || format!("{} primitive {p}", self.mesh_label(m));
            let mode = match prim.mode {
                Checked::Valid(mode) => mode,
                Checked::Invalid => {
                    return Err(Error::input(format!("{} has an unknown mode", label())))
                }
            };
            if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
                continue; // Points and lines have no area.
            }
            // §3.7.2.1: a primitive without positions is not rendered.
            let Some(pos) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
                continue;
            };
            let accessor = |i: usize, what: &str| {
                root.accessors.get(i).ok_or_else(|| {
                    Error::input(format!(
                        "{}: its {what} accessor {i} does not exist (the file has {} accessors)",
                        label(),
                        root.accessors.len()
                    ))
                })
            };
            let pos_acc = accessor(pos.value(), "POSITION")?;
            let idx_acc = match prim.indices {
                Some(i) => Some(accessor(i.value(), "indices")?),
                None => None,
            };
            // Draco used, not required: the accessors hold an uncompressed fallback, if any.
            let draco = "KHR_draco_mesh_compression";
            if self.ext(format!("/meshes/{m}/primitives/{p}/extensions/{draco}"))
                && [Some(pos_acc), idx_acc]
                    .into_iter()
                    .flatten()
                    .any(|a| a.buffer_view.is_none() && a.sparse.is_none())
            {
                return Err(compressed_error(draco));
            }
            let count = idx_acc.unwrap_or(pos_acc).count.0;
            let triangles = match mode {
                Mode::Triangles => count / 3,
                _ => count.saturating_sub(2),
            };
            draws.push(Draw { node: n, mesh: m, prim: p, world, triangles });
        }
        Ok(())
    }

    /// The material a draw's primitive names, if any.
    pub(super) fn material_of(&self, draw: &Draw) -> Option<usize> {
        let prim = self.root.meshes.get(draw.mesh)?.primitives.get(draw.prim)?;
        prim.material.map(|m| m.value())
    }

    /// Appends the triangles of one primitive (§3.7.2.1 topology), flipping the winding under
    /// a mirroring transform, with their material, vertex colours and texture coordinates.
    pub(super) fn emit(
        &self,
        buffers: &Buffers<'_>,
        draw: &Draw,
        materials: &[super::surface::Material],
        out: &mut Mesh,
    ) -> Result<()> {
        let root = &self.root;
        let Some(mesh) = root.meshes.get(draw.mesh) else {
            return Ok(());
        };
        let Some(prim) = mesh.primitives.get(draw.prim) else {
            return Ok(());
        };
        let label = format!("{} primitive {}", self.mesh_label(draw.mesh), draw.prim);
        let Some(pos) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
            return Ok(());
        };
        let pos = Elements::new(self, buffers, pos.value(), Role::Position, &label)?;
        let indices = match prim.indices {
            Some(i) => Some(Elements::new(self, buffers, i.value(), Role::Indices, &label)?),
            None => None,
        };
        let n = indices.as_ref().map_or(pos.count, |e| e.count);
        let material = match prim.material.map(|m| m.value()) {
            Some(m) if m < materials.len() => m as u32,
            Some(m) => {
                self.warn(format!(
                    "{label} uses material {m}, which does not exist; it is drawn white"
                ));
                NO_MATERIAL
            }
            None => NO_MATERIAL,
        };
        // Colour attributes: a wrong one is left out with a warning, never an error.
        let attribute = |sem: Semantic, role: Role| -> Option<Elements<'_>> {
            let a = prim.attributes.get(&Checked::Valid(sem))?;
            match Elements::new(self, buffers, a.value(), role, &label) {
                Ok(e) if e.count >= pos.count => Some(e),
                Ok(e) => {
                    self.warn(format!(
                        "{}: {} elements for {} vertices; left out",
                        e.what, e.count, pos.count
                    ));
                    None
                }
                Err(e) => {
                    self.warn(format!("{}; left out", e.message));
                    None
                }
            }
        };
        let colours = attribute(Semantic::Colors(0), Role::Colour);
        let tex_coord =
            materials.get(material as usize).and_then(|m| m.texture.as_ref()).map(|t| t.tex_coord);
        let uvs = tex_coord.and_then(|c| attribute(Semantic::TexCoords(c), Role::TexCoord));
        // Reserved only now that the counts are checked against the bytes (or are zero-fill).
        let reserve = usize::try_from(draw.triangles).unwrap_or(0);
        out.triangles.reserve(reserve);
        let base = out.triangles.len();
        let surface = &mut out.surface;
        surface.material.resize(base, NO_MATERIAL);
        if colours.is_some() || !surface.vertex_colour.is_empty() {
            surface.vertex_colour.resize(base, [[1.0; 4]; 3]);
        }
        if uvs.is_some() || !surface.uv.is_empty() {
            surface.uv.resize(base, [[0.0; 2]; 3]);
        }
        let world = draw.world;
        let flip = DMat3::from_mat4(world).determinant() < 0.0;
        let vertex = |k: usize| -> Result<(usize, [f32; 3])> {
            let i = match &indices {
                Some(ix) => {
                    let i = ix.index(k)?;
                    if i >= pos.count {
                        return Err(Error::input(format!(
                            "{}: index {i} (element {k}) is out of range: the POSITION \
                             accessor {} has {} vertices",
                            ix.what, pos.index, pos.count
                        )));
                    }
                    i
                }
                None => k,
            };
            let p = pos.position(i)?;
            let w = world.transform_point3(DVec3::from_array(p.map(f64::from)));
            let w = [w.x as f32, w.y as f32, w.z as f32];
            if !w.iter().all(|c| c.is_finite()) {
                return Err(Error::input(format!(
                    "{}: vertex {i} transformed by {} leaves the range of 32-bit floats",
                    pos.what,
                    self.node_label(draw.node)
                )));
            }
            Ok((i, w))
        };
        let mut push = |a: usize, b: usize, c: usize| -> Result<()> {
            let (a, b, c) = (vertex(a)?, vertex(b)?, vertex(c)?);
            let v = if flip { [a, c, b] } else { [a, b, c] };
            out.triangles.push(v.map(|x| x.1));
            let surface = &mut out.surface;
            surface.material.push(material);
            if !surface.vertex_colour.is_empty() || colours.is_some() {
                let c = v.map(|(i, _)| {
                    let mut c = [1.0f32; 4];
                    if let Some(e) = &colours {
                        let _ = e.read(i, &mut c);
                    }
                    c.map(|x| if x.is_finite() { x.clamp(0.0, 1.0) } else { 1.0 })
                });
                surface.vertex_colour.push(c);
            }
            if !surface.uv.is_empty() || uvs.is_some() {
                let t = v.map(|(i, _)| {
                    let mut t = [0.0f32; 2];
                    if let Some(e) = &uvs {
                        let _ = e.read(i, &mut t);
                    }
                    t
                });
                surface.uv.push(t);
            }
            Ok(())
        };
        match prim.mode {
            Checked::Valid(Mode::Triangles) => {
                for t in 0..n / 3 {
                    push(3 * t, 3 * t + 1, 3 * t + 2)?;
                }
            }
            Checked::Valid(Mode::TriangleStrip) => {
                for i in 0..n.saturating_sub(2) {
                    push(i, i + 1 + i % 2, i + 2 - i % 2)?;
                }
            }
            Checked::Valid(Mode::TriangleFan) => {
                for i in 0..n.saturating_sub(2) {
                    push(i + 1, i + 2, 0)?;
                }
            }
            _ => {}
        }
        Ok(())
    }
}

fn mesh_name(m: &gj::Mesh) -> Option<&str> {
    m.name.as_deref()
}

fn node_name(n: &gj::Node) -> Option<&str> {
    n.name.as_deref()
}
