//! Import (DESIGN §3.1): every triangle of a glTF 2.0 scene in world space.
//!
//! The JSON is parsed by `gltf::json`; the GLB container, the buffers (GLB blob, base64 data
//! URIs, dropped files matched by name) and the accessors are resolved here, and every offset
//! or length read from the file is bounds-checked before use. Section numbers (§) refer to the
//! glTF 2.0 specification.

use crate::error::{Error, Result};
use crate::options::Limits;
use base64::Engine as _;
use gj::accessor::{ComponentType, Type};
use gj::mesh::{Mode, Semantic};
use gj::validation::Checked;
use glam::{DMat3, DMat4, DQuat, DVec3};
use gltf::json as gj;
use serde_json::Value;
use std::borrow::Cow;
use std::cell::OnceCell;

/// One input file: its name (used to match external buffers of a `.gltf`) and its bytes.
#[derive(Debug, Clone)]
pub struct InputFile {
    pub name: String,
    pub bytes: Vec<u8>,
}

/// Triangles in the file's own world space (glTF: Y up, metres), node transforms applied,
/// wound counter-clockwise seen from the front (mirroring transforms flipped back).
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    pub triangles: Vec<[[f32; 3]; 3]>,
}

/// Loads the model among `files`: one `.glb`, or one `.gltf` with its external `.bin` files
/// matched by name. Never touches the file system or the network.
pub fn load(files: &[InputFile], limits: &Limits) -> Result<Mesh> {
    let total: u64 = files.iter().map(|f| f.bytes.len() as u64).fold(0, u64::saturating_add);
    if total > limits.max_input_bytes {
        return Err(Error::limit(format!(
            "the input is {total} bytes, above the limit of {} bytes: raise limits.maxInputBytes to load it",
            limits.max_input_bytes
        )));
    }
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
    let buffers = Buffers::new(&doc, bin, files, &model.name);
    let mut triangles = Vec::new();
    for draw in &draws {
        doc.emit(&buffers, draw, &mut triangles)?;
    }
    if triangles.is_empty() {
        return Err(Error::input("the model has no triangles"));
    }
    Ok(Mesh { triangles })
}

const HINT: &str = "drop a .glb, or a .gltf with its .bin files";

fn to_usize(v: u64, what: impl FnOnce() -> String) -> Result<usize> {
    usize::try_from(v).map_err(|_| Error::input(format!("{} ({v}) is too large", what())))
}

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
fn choose_model(files: &[InputFile]) -> Result<&InputFile> {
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

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// The JSON text and the GLB binary chunk, if any.
fn split_container(model: &InputFile) -> Result<(&[u8], Option<&[u8]>)> {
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
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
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

/// The parsed JSON: typed, and as a value tree for the extension objects.
struct Doc {
    root: gj::Root,
    value: Value,
    quantized: bool,
}

/// One primitive to draw under one node.
struct Draw {
    node: usize,
    mesh: usize,
    prim: usize,
    world: DMat4,
    triangles: u64,
}

fn is_compression(ext: &str) -> bool {
    matches!(
        ext,
        "KHR_draco_mesh_compression" | "EXT_meshopt_compression" | "KHR_meshopt_compression"
    )
}

fn compressed_error(ext: &str) -> Error {
    let kind = if ext.contains("draco") { "Draco" } else { "meshopt" };
    Error::unsupported(format!(
        "the mesh is {kind}-compressed ({ext}), which Popup cannot read: export the model again \
         uncompressed (turn off {kind} compression in the exporter)"
    ))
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
    fn parse(json: &[u8], name: &str) -> Result<Doc> {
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
        let root: gj::Root = serde_json::from_slice(json)
            .map_err(|e| Error::input(format!("'{name}' is not valid glTF 2.0 JSON: {e}")))?;
        let quantized = root
            .extensions_used
            .iter()
            .chain(&root.extensions_required)
            .any(|e| e == "KHR_mesh_quantization");
        Ok(Doc { root, value, quantized })
    }

    /// §3.12: a client must refuse a model that requires an extension it does not implement.
    fn check_required_extensions(&self) -> Result<()> {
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

    fn ext(&self, pointer: String) -> bool {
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
    fn plan_draws(&self) -> Result<Vec<Draw>> {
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

    /// Appends the triangles of one primitive (§3.7.2.1 topology), flipping the winding under
    /// a mirroring transform.
    fn emit(&self, buffers: &Buffers, draw: &Draw, out: &mut Vec<[[f32; 3]; 3]>) -> Result<()> {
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
        // Reserved only now that the counts are checked against the bytes (or are zero-fill).
        out.reserve(usize::try_from(draw.triangles).unwrap_or(0));
        let world = draw.world;
        let flip = DMat3::from_mat4(world).determinant() < 0.0;
        let vertex = |k: usize| -> Result<[f32; 3]> {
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
            Ok(w)
        };
        let mut push = |a: usize, b: usize, c: usize| -> Result<()> {
            let (a, b, c) = (vertex(a)?, vertex(b)?, vertex(c)?);
            out.push(if flip { [a, c, b] } else { [a, b, c] });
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

/// The buffers' bytes (§3.6.1), resolved on first use: the GLB blob, a data URI, or a dropped
/// file matched by the URI's file name.
struct Buffers<'a> {
    doc: &'a Doc,
    bin: Option<&'a [u8]>,
    files: &'a [InputFile],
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
    fn new(
        doc: &'a Doc,
        bin: Option<&'a [u8]>,
        files: &'a [InputFile],
        model_name: &'a str,
    ) -> Self {
        let cells = doc.root.buffers.iter().map(|_| OnceCell::new()).collect();
        Buffers { doc, bin, files, model_name, cells }
    }

    fn get(&self, b: usize) -> Result<&[u8]> {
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
            Some(uri) => self.resolve_uri(b, uri)?,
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

    /// §2.8: a data URI, or a relative path matched against the dropped files by name.
    fn resolve_uri(&self, b: usize, uri: &str) -> Result<(Cow<'a, [u8]>, String)> {
        let shown: String = uri.chars().take(80).collect();
        let shown = if shown.len() < uri.len() { format!("{shown}…") } else { shown };
        if uri.len() >= 5 && uri[..5].eq_ignore_ascii_case("data:") {
            let rest = &uri[5..];
            let Some((header, payload)) = rest.split_once(',') else {
                return Err(Error::input(format!(
                    "buffer {b}'s data URI has no ',' before its data"
                )));
            };
            let data = if header.to_ascii_lowercase().ends_with(";base64") {
                BASE64.decode(payload.trim()).map_err(|e| {
                    Error::input(format!("buffer {b}'s data URI holds bad base64: {e}"))
                })?
            } else {
                percent_decode(payload)
            };
            return Ok((Cow::Owned(data), format!("a data URI of {} characters", uri.len())));
        }
        let never =
            "Popup never fetches or reads files by itself: drop the file together with the .gltf";
        if uri.starts_with("//") || uri.starts_with("\\\\") || has_scheme(uri) {
            return Err(Error::input(format!(
                "buffer {b}'s URI '{shown}' points to another host or scheme and is never fetched \
                 ({never}, and make the .gltf name it by a relative path)"
            )));
        }
        let path = uri.split(['?', '#']).next().unwrap_or("");
        let decoded = String::from_utf8_lossy(&percent_decode(path)).into_owned();
        let parts = file_components(&decoded);
        if decoded.starts_with('/') || decoded.starts_with('\\') || parts.contains(&"..") {
            return Err(Error::input(format!(
                "buffer {b}'s URI '{shown}' points outside the model's folder and is never fetched: {never}"
            )));
        }
        let Some(&base) = parts.last() else {
            return Err(Error::input(format!("buffer {b} has an empty URI")));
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
                "the model needs the external buffer '{decoded}' (buffer {b}), which was not given: \
                 drop it together with '{}' (it is never fetched)",
                self.model_name
            ))),
        }
    }
}

/// An accessor's elements (§3.6.2), bounds-checked against its buffer view: `base` from the
/// first element (None: all zeros), then sparse substitutions (§3.6.2.3).
struct Elements<'a> {
    what: String,
    index: usize,
    base: Option<&'a [u8]>,
    stride: usize,
    count: usize,
    comp: ComponentType,
    ty: Type,
    normalized: bool,
    /// Sorted (element index, byte offset in `sparse_values`).
    sparse: Vec<(usize, usize)>,
    sparse_values: &'a [u8],
}

fn comp_name(c: ComponentType) -> &'static str {
    match c {
        ComponentType::I8 => "BYTE",
        ComponentType::U8 => "UNSIGNED_BYTE",
        ComponentType::I16 => "SHORT",
        ComponentType::U16 => "UNSIGNED_SHORT",
        ComponentType::U32 => "UNSIGNED_INT",
        ComponentType::F32 => "FLOAT",
    }
}

fn type_name(t: Type) -> &'static str {
    match t {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

impl<'a> Elements<'a> {
    fn new(
        doc: &Doc,
        buffers: &'a Buffers,
        index: usize,
        role: Role,
        label: &str,
    ) -> Result<Elements<'a>> {
        let root = &doc.root;
        let what = format!("{label}: {} accessor {index}", role.name());
        let acc = root.accessors.get(index).ok_or_else(|| {
            Error::input(format!(
                "{what} does not exist (the file has {} accessors)",
                root.accessors.len()
            ))
        })?;
        let Checked::Valid(comp) = acc.component_type else {
            return Err(Error::input(format!("{what} has an unknown componentType")));
        };
        let comp = comp.0;
        let Checked::Valid(ty) = acc.type_ else {
            return Err(Error::input(format!("{what} has an unknown type")));
        };
        match role {
            Role::Position => check_position_type(&what, ty, comp, doc.quantized)?,
            Role::Indices => check_index_type(&what, ty, comp)?,
        }
        let count = to_usize(acc.count.0, || format!("{what}'s count"))?;
        let elem = comp.size() * ty.multiplicity();
        let (mut base, mut stride) = (None, elem);
        if let Some(v) = acc.buffer_view {
            let (view, view_stride) = view_bytes(doc, buffers, v.value(), &what)?;
            stride = view_stride.unwrap_or(elem);
            if stride < elem {
                return Err(Error::input(format!(
                    "{what}: buffer view {} has byteStride {stride}, smaller than one element \
                     ({} {}, {elem} bytes)",
                    v.value(),
                    type_name(ty),
                    comp_name(comp)
                )));
            }
            let offset =
                to_usize(acc.byte_offset.map_or(0, |o| o.0), || format!("{what}'s byteOffset"))?;
            let needed = match count.checked_sub(1) {
                None => Some(offset),
                Some(last) => last
                    .checked_mul(stride)
                    .and_then(|x| x.checked_add(offset))
                    .and_then(|x| x.checked_add(elem)),
            };
            match needed {
                Some(end) if end <= view.len() => base = Some(&view[offset.min(view.len())..end]),
                _ => {
                    return Err(Error::input(format!(
                    "{what} runs past the end of its buffer view {}: {count} elements of {elem} \
                         bytes, stride {stride}, from byte {offset}, but the view has {} bytes",
                    v.value(),
                    view.len()
                )))
                }
            }
        }
        let mut e = Elements {
            what,
            index,
            base,
            stride,
            count,
            comp,
            ty,
            normalized: acc.normalized,
            sparse: Vec::new(),
            sparse_values: &[],
        };
        if let Some(sp) = &acc.sparse {
            e.read_sparse(doc, buffers, sp)?;
        }
        Ok(e)
    }

    fn read_sparse(
        &mut self,
        doc: &Doc,
        buffers: &'a Buffers,
        sp: &gj::accessor::sparse::Sparse,
    ) -> Result<()> {
        let what = &self.what;
        let n = to_usize(sp.count.0, || format!("{what}'s sparse count"))?;
        if n > self.count {
            return Err(Error::input(format!(
                "{what} has {n} sparse substitutions but only {} elements",
                self.count
            )));
        }
        let Checked::Valid(icomp) = sp.indices.component_type else {
            return Err(Error::input(format!(
                "{what}'s sparse indices have an unknown componentType"
            )));
        };
        let icomp = icomp.0;
        if !matches!(icomp, ComponentType::U8 | ComponentType::U16 | ComponentType::U32) {
            return Err(Error::input(format!(
                "{what}'s sparse indices are {}: they must be unsigned integers",
                comp_name(icomp)
            )));
        }
        let elem = self.comp.size() * self.ty.multiplicity();
        let slice = |view: usize, offset: u64, size: usize, part: &str| -> Result<&'a [u8]> {
            let (bytes, _) = view_bytes(doc, buffers, view, what)?;
            let offset = to_usize(offset, || format!("{what}'s sparse {part} byteOffset"))?;
            match n.checked_mul(size).and_then(|x| x.checked_add(offset)) {
                Some(end) if end <= bytes.len() => Ok(&bytes[offset..end]),
                _ => Err(Error::input(format!(
                    "{what}'s sparse {part} run past the end of buffer view {view}: {n} × {size} \
                     bytes from byte {offset}, but the view has {} bytes",
                    bytes.len()
                ))),
            }
        };
        let ibytes = slice(
            sp.indices.buffer_view.value(),
            sp.indices.byte_offset.0,
            icomp.size(),
            "indices",
        )?;
        self.sparse_values =
            slice(sp.values.buffer_view.value(), sp.values.byte_offset.0, elem, "values")?;
        let mut sparse = Vec::with_capacity(n);
        for k in 0..n {
            let i = read_uint(ibytes, k * icomp.size(), icomp).unwrap_or(u32::MAX) as usize;
            if i >= self.count {
                return Err(Error::input(format!(
                    "{what}: sparse index {i} is out of range: the accessor has {} elements",
                    self.count
                )));
            }
            sparse.push((i, k * elem));
        }
        // §3.6.2.3 requires increasing indices; sort anyway, the last substitution wins.
        sparse.sort_by_key(|&(i, _)| i);
        sparse.reverse();
        sparse.dedup_by_key(|&mut (i, _)| i);
        sparse.reverse();
        self.sparse = sparse;
        Ok(())
    }

    /// The bytes of element `i`; None when it is zero (no buffer view, no substitution).
    fn element(&self, i: usize) -> Result<Option<&'a [u8]>> {
        let elem = self.comp.size() * self.ty.multiplicity();
        let oob = || Error::input(format!("{}: element {i} lies outside its data", self.what));
        if !self.sparse.is_empty() {
            if let Ok(k) = self.sparse.binary_search_by_key(&i, |&(j, _)| j) {
                let at = self.sparse[k].1;
                return self.sparse_values.get(at..at + elem).map(Some).ok_or_else(oob);
            }
        }
        match self.base {
            None => Ok(None),
            Some(b) => {
                let at = i.checked_mul(self.stride).ok_or_else(oob)?;
                b.get(at..at.checked_add(elem).ok_or_else(oob)?).map(Some).ok_or_else(oob)
            }
        }
    }

    fn index(&self, k: usize) -> Result<usize> {
        match self.element(k)? {
            None => Ok(0),
            Some(b) => read_uint(b, 0, self.comp)
                .map(|v| v as usize)
                .ok_or_else(|| Error::input(format!("{}: unreadable index {k}", self.what))),
        }
    }

    /// Vertex `i`, dequantized when normalized (§3.11 of the spec, KHR_mesh_quantization).
    fn position(&self, i: usize) -> Result<[f32; 3]> {
        let Some(b) = self.element(i)? else {
            return Ok([0.0; 3]);
        };
        let s = self.comp.size();
        let mut p = [0f32; 3];
        for (c, out) in p.iter_mut().enumerate() {
            let x = b.get(c * s..(c + 1) * s).ok_or_else(|| {
                Error::input(format!("{}: vertex {i} lies outside its data", self.what))
            })?;
            *out = match (self.comp, self.normalized) {
                (ComponentType::F32, _) => f32::from_le_bytes([x[0], x[1], x[2], x[3]]),
                (ComponentType::I8, true) => (x[0] as i8 as f32 / 127.0).max(-1.0),
                (ComponentType::I8, false) => x[0] as i8 as f32,
                (ComponentType::U8, true) => x[0] as f32 / 255.0,
                (ComponentType::U8, false) => x[0] as f32,
                (ComponentType::I16, true) => {
                    (i16::from_le_bytes([x[0], x[1]]) as f32 / 32767.0).max(-1.0)
                }
                (ComponentType::I16, false) => i16::from_le_bytes([x[0], x[1]]) as f32,
                (ComponentType::U16, true) => u16::from_le_bytes([x[0], x[1]]) as f32 / 65535.0,
                (ComponentType::U16, false) => u16::from_le_bytes([x[0], x[1]]) as f32,
                (ComponentType::U32, _) => u32::from_le_bytes([x[0], x[1], x[2], x[3]]) as f32,
            };
            if !out.is_finite() {
                return Err(Error::input(format!(
                    "{} has a non-finite coordinate ({out}) at vertex {i}: the file is damaged",
                    self.what
                )));
            }
        }
        Ok(p)
    }
}

/// What an accessor is read for, and so which types it may have (§3.7.2.1).
#[derive(Clone, Copy)]
enum Role {
    Position,
    Indices,
}

impl Role {
    fn name(self) -> &'static str {
        match self {
            Role::Position => "POSITION",
            Role::Indices => "indices",
        }
    }
}

fn check_position_type(what: &str, ty: Type, comp: ComponentType, quantized: bool) -> Result<()> {
    if ty != Type::Vec3 {
        return Err(Error::input(format!(
            "{what} has type {}: POSITION must be VEC3",
            type_name(ty)
        )));
    }
    match comp {
        ComponentType::F32 => Ok(()),
        ComponentType::U32 => Err(Error::input(format!(
            "{what} has component type UNSIGNED_INT: POSITION must be FLOAT"
        ))),
        _ if quantized => Ok(()),
        c => Err(Error::input(format!(
            "{what} has component type {}: POSITION must be FLOAT, unless the model declares \
             KHR_mesh_quantization",
            comp_name(c)
        ))),
    }
}

fn check_index_type(what: &str, ty: Type, comp: ComponentType) -> Result<()> {
    if ty != Type::Scalar {
        return Err(Error::input(format!(
            "{what} has type {}: indices must be SCALAR",
            type_name(ty)
        )));
    }
    if !matches!(comp, ComponentType::U8 | ComponentType::U16 | ComponentType::U32) {
        return Err(Error::input(format!(
            "{what} has component type {}: indices must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT",
            comp_name(comp)
        )));
    }
    Ok(())
}

fn read_uint(b: &[u8], at: usize, comp: ComponentType) -> Option<u32> {
    match comp {
        ComponentType::U8 => b.get(at).map(|&v| v as u32),
        ComponentType::U16 => {
            b.get(at..at.checked_add(2)?).map(|x| u16::from_le_bytes([x[0], x[1]]) as u32)
        }
        ComponentType::U32 => u32_at(b, at),
        _ => None,
    }
}

/// A buffer view's bytes, checked against its buffer, and its byteStride.
fn view_bytes<'a>(
    doc: &Doc,
    buffers: &'a Buffers,
    v: usize,
    what: &str,
) -> Result<(&'a [u8], Option<usize>)> {
    let view = doc.root.buffer_views.get(v).ok_or_else(|| {
        Error::input(format!(
            "{what} refers to buffer view {v}, which does not exist (the file has {} buffer views)",
            doc.root.buffer_views.len()
        ))
    })?;
    let b = view.buffer.value();
    let data = buffers.get(b)?;
    let offset =
        to_usize(view.byte_offset.map_or(0, |o| o.0), || format!("buffer view {v}'s byteOffset"))?;
    let len = to_usize(view.byte_length.0, || format!("buffer view {v}'s byteLength"))?;
    match offset.checked_add(len) {
        Some(end) if end <= data.len() => Ok((&data[offset..end], view.byte_stride.map(|s| s.0))),
        _ => Err(Error::input(format!(
            "buffer view {v} (used by {what}) runs past the end of buffer {b}: {len} bytes from \
             byte {offset}, but the buffer has {} bytes",
            data.len()
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::ErrorKind;
    use serde_json::json;

    type Tri = [[f32; 3]; 3];

    fn file(name: &str, bytes: Vec<u8>) -> InputFile {
        InputFile { name: name.into(), bytes }
    }

    /// A binary buffer with its buffer views and accessors, written as a test builds them.
    #[derive(Default)]
    struct Bin {
        bytes: Vec<u8>,
        views: Vec<Value>,
        accessors: Vec<Value>,
    }

    impl Bin {
        fn view(&mut self, data: &[u8], stride: Option<usize>) -> usize {
            while !self.bytes.len().is_multiple_of(4) {
                self.bytes.push(0);
            }
            let mut v =
                json!({"buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len()});
            if let Some(s) = stride {
                v["byteStride"] = json!(s);
            }
            self.bytes.extend_from_slice(data);
            self.views.push(v);
            self.views.len() - 1
        }
        fn accessor(&mut self, a: Value) -> usize {
            self.accessors.push(a);
            self.accessors.len() - 1
        }
        fn floats(p: &[[f32; 3]]) -> Vec<u8> {
            p.iter().flatten().flat_map(|x| x.to_le_bytes()).collect()
        }
        fn positions(&mut self, p: &[[f32; 3]]) -> usize {
            let view = self.view(&Self::floats(p), None);
            self.accessor(json!({"bufferView": view, "componentType": 5126, "type": "VEC3", "count": p.len()}))
        }
        fn indices(&mut self, ix: &[u32], comp: u32) -> usize {
            let bytes: Vec<u8> = match comp {
                5121 => ix.iter().map(|&i| i as u8).collect(),
                5123 => ix.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
                _ => ix.iter().flat_map(|&i| i.to_le_bytes()).collect(),
            };
            let view = self.view(&bytes, None);
            self.accessor(json!({"bufferView": view, "componentType": comp, "type": "SCALAR", "count": ix.len()}))
        }
        /// A document with one scene of `roots`.
        fn doc(&self, meshes: Value, nodes: Value, roots: Value) -> Value {
            json!({
                "asset": {"version": "2.0", "generator": "popup tests"},
                "scene": 0,
                "scenes": [{"nodes": roots}],
                "nodes": nodes,
                "meshes": meshes,
                "accessors": self.accessors,
                "bufferViews": self.views,
                "buffers": [{"byteLength": self.bytes.len()}],
                "images": [{"uri": "Textures/colormap.png"}],
            })
        }
    }

    fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
        let mut j = serde_json::to_vec(json).unwrap();
        while !j.len().is_multiple_of(4) {
            j.push(b' ');
        }
        let mut b = bin.to_vec();
        while !b.len().is_multiple_of(4) {
            b.push(0);
        }
        let total = 12 + 8 + j.len() + if b.is_empty() { 0 } else { 8 + b.len() };
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(j.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&j);
        if !b.is_empty() {
            out.extend_from_slice(&(b.len() as u32).to_le_bytes());
            out.extend_from_slice(b"BIN\0");
            out.extend_from_slice(&b);
        }
        out
    }

    fn with_uri(json: &Value, uri: &str) -> Vec<u8> {
        let mut j = json.clone();
        j["buffers"][0]["uri"] = json!(uri);
        serde_json::to_vec_pretty(&j).unwrap()
    }

    fn data_uri(bin: &[u8]) -> String {
        format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(bin)
        )
    }

    fn load_ok(files: Vec<InputFile>) -> Vec<Tri> {
        match load(&files, &Limits::default()) {
            Ok(m) => m.triangles,
            Err(e) => panic!("load failed: {e}"),
        }
    }

    fn load_err_with(files: Vec<InputFile>, limits: &Limits) -> Error {
        match load(&files, limits) {
            Ok(m) => panic!("expected an error, got {} triangles", m.triangles.len()),
            Err(e) => e,
        }
    }

    fn load_err(files: Vec<InputFile>) -> Error {
        load_err_with(files, &Limits::default())
    }

    fn assert_err(e: &Error, kind: ErrorKind, words: &[&str]) {
        assert_eq!(e.kind, kind, "wrong kind for: {}", e.message);
        for w in words {
            assert!(e.message.contains(w), "message {:?} should mention {w:?}", e.message);
        }
    }

    fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }
    fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    }
    fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    fn normal(t: &Tri) -> [f32; 3] {
        cross(sub(t[1], t[0]), sub(t[2], t[0]))
    }
    fn centroid(t: &Tri) -> [f32; 3] {
        [0, 1, 2].map(|c| (t[0][c] + t[1][c] + t[2][c]) / 3.0)
    }
    fn all_outward(tris: &[Tri], center: [f32; 3]) -> bool {
        tris.iter().all(|t| dot(normal(t), sub(centroid(t), center)) > 0.0)
    }
    fn bbox(tris: &[Tri]) -> ([f32; 3], [f32; 3]) {
        let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
        for v in tris.iter().flatten() {
            for c in 0..3 {
                lo[c] = lo[c].min(v[c]);
                hi[c] = hi[c].max(v[c]);
            }
        }
        (lo, hi)
    }
    fn close(a: [f32; 3], b: [f32; 3]) -> bool {
        (0..3).all(|c| (a[c] - b[c]).abs() < 1e-5)
    }

    /// The unit cube [0,1]³: 8 vertices, 12 triangles wound counter-clockwise seen from outside.
    fn cube() -> (Vec<[f32; 3]>, Vec<u32>) {
        let verts: Vec<[f32; 3]> = (0..8)
            .map(|v| [(v & 1) as f32, ((v >> 1) & 1) as f32, ((v >> 2) & 1) as f32])
            .collect();
        let quads =
            [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let mut idx = Vec::new();
        for [a, b, c, d] in quads {
            for mut t in [[a, b, c], [a, c, d]] {
                let tri = t.map(|i| verts[i as usize]);
                if dot(normal(&tri), sub(centroid(&tri), [0.5; 3])) < 0.0 {
                    t.swap(1, 2);
                }
                idx.extend_from_slice(&t);
            }
        }
        (verts, idx)
    }

    /// The cube as one mesh under one node with the given extra node properties.
    fn cube_doc_with(comp: u32, node: Value) -> (Value, Vec<u8>) {
        let (v, i) = cube();
        let mut b = Bin::default();
        let pos = b.positions(&v);
        let ix = b.indices(&i, comp);
        let mut n = node;
        n["mesh"] = json!(0);
        let doc = b.doc(
            json!([{"name": "Cube", "primitives": [{"attributes": {"POSITION": pos}, "indices": ix, "material": 0}]}]),
            json!([n]),
            json!([0]),
        );
        (doc, b.bytes)
    }

    fn cube_doc() -> (Value, Vec<u8>) {
        cube_doc_with(5123, json!({"name": "CubeNode"}))
    }

    fn check_cube(tris: &[Tri]) {
        assert_eq!(tris.len(), 12);
        assert_eq!(bbox(tris), ([0.0; 3], [1.0; 3]));
        assert!(all_outward(tris, [0.5; 3]));
    }

    #[test]
    fn cube_glb() {
        let (doc, bin) = cube_doc();
        check_cube(&load_ok(vec![file("cube.glb", glb(&doc, &bin))]));
    }

    #[test]
    fn cube_gltf_data_uri() {
        let (doc, bin) = cube_doc();
        check_cube(&load_ok(vec![file("cube.gltf", with_uri(&doc, &data_uri(&bin)))]));
    }

    #[test]
    fn cube_gltf_external_bin() {
        let (doc, bin) = cube_doc();
        let tris = load_ok(vec![
            file("cube.gltf", with_uri(&doc, "cube.bin")),
            file("cube.bin", bin.clone()),
            file("Textures/unrelated.png", vec![1, 2, 3]),
        ]);
        check_cube(&tris);
        // Percent-encoded URI, files dropped as a folder, relative subfolder.
        let tris = load_ok(vec![
            file("model/my cube.gltf", with_uri(&doc, "./data/my%20cube.bin")),
            file("model/data/my cube.bin", bin),
        ]);
        check_cube(&tris);
    }

    #[test]
    fn detects_format_by_content() {
        let (doc, bin) = cube_doc();
        check_cube(&load_ok(vec![file("upload", glb(&doc, &bin))]));
        check_cube(&load_ok(vec![file("blob", with_uri(&doc, &data_uri(&bin)))]));
    }

    #[test]
    fn index_component_types() {
        for comp in [5121, 5123, 5125] {
            let (doc, bin) = cube_doc_with(comp, json!({}));
            check_cube(&load_ok(vec![file("cube.glb", glb(&doc, &bin))]));
        }
    }

    #[test]
    fn non_indexed() {
        let (v, i) = cube();
        let soup: Vec<[f32; 3]> = i.iter().map(|&k| v[k as usize]).collect();
        let mut b = Bin::default();
        let pos = b.positions(&soup);
        let doc = b.doc(
            json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
            json!([{"mesh": 0}]),
            json!([0]),
        );
        check_cube(&load_ok(vec![file("soup.glb", glb(&doc, &b.bytes))]));
    }

    #[test]
    fn byte_stride_is_honoured() {
        let (v, i) = cube();
        let mut interleaved = Vec::new();
        for p in &v {
            interleaved.extend(Bin::floats(&[*p, [9.0, 9.0, 9.0]]));
        }
        let mut b = Bin::default();
        let view = b.view(&interleaved, Some(24));
        let pos = b.accessor(
            json!({"bufferView": view, "componentType": 5126, "type": "VEC3", "count": 8}),
        );
        let ix = b.indices(&i, 5125);
        let doc = b.doc(
            json!([{"primitives": [{"attributes": {"POSITION": pos}, "indices": ix}]}]),
            json!([{"mesh": 0}]),
            json!([0]),
        );
        check_cube(&load_ok(vec![file("strided.glb", glb(&doc, &b.bytes))]));
    }

    /// One triangle (0,0,0) (1,0,0) (0,1,0) as mesh 0; `nodes` and `roots` as given.
    fn triangle_scene(nodes: Value, roots: Value) -> Vec<Tri> {
        let mut b = Bin::default();
        let pos = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let doc = b.doc(json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]), nodes, roots);
        load_ok(vec![file("tri.glb", glb(&doc, &b.bytes))])
    }

    fn one_triangle(node: Value) -> Tri {
        let mut n = node;
        n["mesh"] = json!(0);
        let t = triangle_scene(json!([n]), json!([0]));
        assert_eq!(t.len(), 1);
        t[0]
    }

    #[test]
    fn node_transforms() {
        let t = one_triangle(json!({"translation": [1.0, 2.0, 3.0]}));
        assert!(
            close(t[0], [1.0, 2.0, 3.0])
                && close(t[1], [2.0, 2.0, 3.0])
                && close(t[2], [1.0, 3.0, 3.0]),
            "{t:?}"
        );
        let t = one_triangle(json!({"scale": [2.0, 3.0, 4.0]}));
        assert!(close(t[1], [2.0, 0.0, 0.0]) && close(t[2], [0.0, 3.0, 0.0]), "{t:?}");
        let s = std::f32::consts::FRAC_1_SQRT_2;
        let t = one_triangle(json!({"rotation": [0.0, 0.0, s, s]}));
        assert!(close(t[1], [0.0, 1.0, 0.0]) && close(t[2], [-1.0, 0.0, 0.0]), "{t:?}");
        // Column-major: uniform scale 2, then translation (5, 6, 7).
        let m = [2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 5.0, 6.0, 7.0, 1.0];
        let t = one_triangle(json!({"matrix": m}));
        assert!(
            close(t[0], [5.0, 6.0, 7.0])
                && close(t[1], [7.0, 6.0, 7.0])
                && close(t[2], [5.0, 8.0, 7.0]),
            "{t:?}"
        );
        // TRS order: scale, then rotate, then translate.
        let t = one_triangle(
            json!({"translation": [1.0, 0.0, 0.0], "rotation": [0.0, 0.0, s, s], "scale": [2.0, 2.0, 2.0]}),
        );
        assert!(close(t[1], [1.0, 2.0, 0.0]) && close(t[2], [-1.0, 0.0, 0.0]), "{t:?}");
    }

    #[test]
    fn parent_child_chain() {
        let s = std::f32::consts::FRAC_1_SQRT_2;
        let nodes = json!([
            {"name": "a", "translation": [10.0, 0.0, 0.0], "children": [1]},
            {"name": "b", "scale": [2.0, 2.0, 2.0], "children": [2]},
            {"name": "c", "rotation": [0.0, 0.0, s, s], "mesh": 0},
        ]);
        let t = triangle_scene(nodes, json!([0]));
        assert_eq!(t.len(), 1);
        // World = T(a) · S(b) · R(c): (1,0,0) → (0,1,0) → (0,2,0) → (10,2,0).
        assert!(
            close(t[0][0], [10.0, 0.0, 0.0])
                && close(t[0][1], [10.0, 2.0, 0.0])
                && close(t[0][2], [8.0, 0.0, 0.0]),
            "{t:?}"
        );
    }

    #[test]
    fn instanced_mesh_and_no_scene() {
        let mut b = Bin::default();
        let pos = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let mut doc = b.doc(
            json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
            json!([{"mesh": 0}, {"mesh": 0, "translation": [0.0, 0.0, 5.0]}, {"children": [1]}]),
            json!([0, 2]),
        );
        assert_eq!(load_ok(vec![file("a.glb", glb(&doc, &b.bytes))]).len(), 2);
        // Without scenes, every root node is drawn (nodes 0 and 2).
        let obj = doc.as_object_mut().unwrap();
        obj.remove("scene");
        obj.remove("scenes");
        let t = load_ok(vec![file("a.glb", glb(&doc, &b.bytes))]);
        assert_eq!(t.len(), 2);
        assert!(close(t[1][0], [0.0, 0.0, 5.0]));
    }

    #[test]
    fn mirroring_flips_winding() {
        for scale in [[-1.0, 1.0, 1.0], [1.0, 1.0, -1.0], [-1.0, -1.0, -1.0]] {
            let (doc, bin) = cube_doc_with(5123, json!({"scale": scale}));
            let tris = load_ok(vec![file("cube.glb", glb(&doc, &bin))]);
            let (lo, hi) = bbox(&tris);
            let center = [0, 1, 2].map(|c| (lo[c] + hi[c]) / 2.0);
            assert!(all_outward(&tris, center), "scale {scale:?}");
        }
        // A mirror in the parent, undone by a mirror in the child: no flip.
        let nodes = json!([{"scale": [-1.0, 1.0, 1.0], "children": [1]}, {"scale": [1.0, -1.0, 1.0], "mesh": 0}]);
        let t = triangle_scene(nodes, json!([0]));
        assert!(normal(&t[0])[2] > 0.0);
        let t = one_triangle(json!({"scale": [-1.0, 1.0, 1.0]}));
        assert!(normal(&t)[2] > 0.0, "a mirrored triangle keeps facing +z: {t:?}");
    }

    fn mode_result(points: &[[f32; 3]], mode: u32, indexed: bool) -> Result<Mesh> {
        let mut b = Bin::default();
        let pos = b.positions(points);
        let mut prim = json!({"attributes": {"POSITION": pos}, "mode": mode});
        if indexed {
            let ix: Vec<u32> = (0..points.len() as u32).collect();
            prim["indices"] = json!(b.indices(&ix, 5121));
        }
        let doc = b.doc(
            json!([{"primitives": [prim, {"attributes": {"POSITION": pos}, "mode": 1}]}]),
            json!([{"mesh": 0}]),
            json!([0]),
        );
        load(&[file("m.glb", glb(&doc, &b.bytes))], &Limits::default())
    }

    fn mode_test(points: &[[f32; 3]], mode: u32, indexed: bool) -> Vec<Tri> {
        mode_result(points, mode, indexed).unwrap_or_else(|e| panic!("{e}")).triangles
    }

    #[test]
    fn strips_and_fans() {
        let strip = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 2.0, 0.0],
            [1.0, 2.0, 0.0],
        ];
        let fan =
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 1.0, 0.0]];
        for indexed in [false, true] {
            let t = mode_test(&strip, 5, indexed);
            assert_eq!(t.len(), 4);
            let area: f32 = t.iter().map(|t| normal(t)[2] / 2.0).sum();
            assert!(t.iter().all(|t| normal(t)[2] > 0.0), "{t:?}");
            assert!((area - 2.0).abs() < 1e-6);
            let t = mode_test(&fan, 6, indexed);
            assert_eq!(t.len(), 3);
            assert!(t.iter().all(|t| normal(t)[2] > 0.0 && t.contains(&[0.0; 3])), "{t:?}");
            let area: f32 = t.iter().map(|t| normal(t)[2] / 2.0).sum();
            assert!((area - 1.5).abs() < 1e-6);
            // Lines (the second primitive, mode 1) were skipped; points and line loops too.
            for mode in [0, 2, 3] {
                let e = mode_result(&strip, mode, indexed).unwrap_err();
                assert_err(&e, ErrorKind::Input, &["no triangles"]);
            }
            assert_eq!(mode_test(&strip, 4, indexed).len(), 2);
        }
    }

    #[test]
    fn sparse_accessors() {
        let mut b = Bin::default();
        let base = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [7.0, 7.0, 7.0]]);
        let iv = b.view(&2u16.to_le_bytes(), None);
        let vv = b.view(&Bin::floats(&[[0.0, 5.0, 0.0]]), None);
        b.accessors[base]["sparse"] = json!({"count": 1, "indices": {"bufferView": iv, "componentType": 5123}, "values": {"bufferView": vv}});
        // No bufferView: zeros, then vertices 1 and 2 substituted.
        let iv = b.view(&[1, 2], None);
        let vv = b.view(&Bin::floats(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), None);
        let zeros = b.accessor(json!({"componentType": 5126, "type": "VEC3", "count": 3, "sparse":
            {"count": 2, "indices": {"bufferView": iv, "componentType": 5121}, "values": {"bufferView": vv}}}));
        let doc = b.doc(
            json!([{"primitives": [{"attributes": {"POSITION": base}}, {"attributes": {"POSITION": zeros}}]}]),
            json!([{"mesh": 0}]),
            json!([0]),
        );
        let t = load_ok(vec![file("s.glb", glb(&doc, &b.bytes))]);
        assert_eq!(
            t,
            vec![
                [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 5.0, 0.0]],
                [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
            ]
        );
    }

    #[test]
    fn quantized_positions() {
        let mut b = Bin::default();
        let q: Vec<u8> = [[0u16, 0, 0, 0], [65535, 0, 0, 0], [0, 65535, 0, 0]]
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let view = b.view(&q, Some(8));
        let pos = b.accessor(json!({"bufferView": view, "componentType": 5123, "normalized": true, "type": "VEC3", "count": 3}));
        let mut doc = b.doc(
            json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
            json!([{"mesh": 0, "scale": [2.0, 2.0, 2.0]}]),
            json!([0]),
        );
        let e = load_err(vec![file("q.glb", glb(&doc, &b.bytes))]);
        assert_err(
            &e,
            ErrorKind::Input,
            &["UNSIGNED_SHORT", "KHR_mesh_quantization", "accessor 0"],
        );
        doc["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
        doc["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
        let t = load_ok(vec![file("q.glb", glb(&doc, &b.bytes))]);
        assert_eq!(t, vec![[[0.0; 3], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]]);
    }

    #[test]
    fn huge_coordinates() {
        let mut b = Bin::default();
        let pos = b.positions(&[[0.0, 0.0, 0.0], [1e30, 0.0, 0.0], [0.0, 1e30, 0.0]]);
        let mut doc = b.doc(
            json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
            json!([{"mesh": 0}]),
            json!([0]),
        );
        let t = load_ok(vec![file("big.glb", glb(&doc, &b.bytes))]);
        assert_eq!(t[0][1][0], 1e30);
        doc["nodes"][0]["scale"] = json!([1e10, 1.0, 1.0]);
        let e = load_err(vec![file("big.glb", glb(&doc, &b.bytes))]);
        assert_err(&e, ErrorKind::Input, &["accessor 0", "node 0", "32-bit"]);
    }

    #[test]
    fn real_models() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/models");
        let models = [
            ("building-garage.glb", 196, [1.00, 0.55, 1.00]),
            ("building-small-b.glb", 600, [1.00, 1.63, 1.00]),
            ("building-small-c.glb", 834, [1.00, 1.75, 1.00]),
            ("grass-trees-tall.glb", 472, [1.07, 0.76, 1.01]),
        ];
        for (name, count, size) in models {
            let path = format!("{dir}/{name}");
            let bytes = std::fs::read(&path).unwrap_or_else(|e| {
                panic!("cannot read the shared test model {path}: {e} (the test models live in tests/models of the repository)")
            });
            let t = load_ok(vec![file(name, bytes)]);
            assert_eq!(t.len(), count, "{name}");
            let (lo, hi) = bbox(&t);
            for c in 0..3 {
                assert!(
                    (hi[c] - lo[c] - size[c]).abs() < 0.01,
                    "{name}: size {:?} vs {size:?}",
                    sub(hi, lo)
                );
            }
        }
    }

    // ---- errors ----

    #[test]
    fn not_gltf_and_empty() {
        let e = load_err(vec![file("model.obj", b"v 0 0 0\nf 1 1 1\n".to_vec())]);
        assert_err(&e, ErrorKind::Input, &["not a glTF model", "model.obj", ".glb"]);
        let e = load_err(vec![file("cube.glb", vec![])]);
        assert_err(&e, ErrorKind::Input, &["empty", "cube.glb"]);
        let e = load_err(vec![file("x", vec![])]);
        assert_err(&e, ErrorKind::Input, &["not a glTF model", "empty"]);
        let e = load_err(vec![]);
        assert_err(&e, ErrorKind::Input, &["no file"]);
        let (doc, bin) = cube_doc();
        let e = load_err(vec![file("a.glb", glb(&doc, &bin)), file("b.glb", glb(&doc, &bin))]);
        assert_err(&e, ErrorKind::Input, &["a.glb", "b.glb"]);
    }

    #[test]
    fn glb_header_errors() {
        let (doc, bin) = cube_doc();
        let good = glb(&doc, &bin);
        let e = load_err(vec![file("cube.glb", good[..good.len() / 2].to_vec())]);
        assert_err(
            &e,
            ErrorKind::Input,
            &["truncated", &good.len().to_string(), &(good.len() / 2).to_string()],
        );
        let e = load_err(vec![file("cube.glb", good[..7].to_vec())]);
        assert_err(&e, ErrorKind::Input, &["truncated", "12"]);
        let mut bad = good.clone();
        bad[..4].copy_from_slice(b"gLTX");
        let e = load_err(vec![file("cube.glb", bad)]);
        assert_err(&e, ErrorKind::Input, &["magic", "cube.glb"]);
        let mut bad = good.clone();
        bad[12..16].copy_from_slice(&0x7fff_fff0u32.to_le_bytes());
        let e = load_err(vec![file("cube.glb", bad)]);
        assert_err(&e, ErrorKind::Input, &["chunk 0", &0x7fff_fff0u32.to_string()]);
        let mut bad = good.clone();
        bad[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = load_err(vec![file("cube.glb", bad)]);
        assert_err(&e, ErrorKind::Input, &[&u32::MAX.to_string(), &good.len().to_string()]);
        let mut bad = good.clone();
        bad[4..8].copy_from_slice(&1u32.to_le_bytes());
        assert_err(&load_err(vec![file("cube.glb", bad)]), ErrorKind::Unsupported, &["version 1"]);
    }

    #[test]
    fn json_errors() {
        let e = load_err(vec![file(
            "cube.gltf",
            b"{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [".to_vec(),
        )]);
        assert_err(&e, ErrorKind::Input, &["malformed", "cube.gltf"]);
        let e = load_err(vec![file("cube.gltf", b"{\"meshes\": 3}".to_vec())]);
        assert_err(&e, ErrorKind::Input, &["not valid glTF 2.0"]);
        let e = load_err(vec![file("old.gltf", b"{\"asset\": {\"version\": \"1.0\"}}".to_vec())]);
        assert_err(&e, ErrorKind::Unsupported, &["1.0"]);
    }

    fn cube_err(edit: impl FnOnce(&mut Value)) -> Error {
        let (mut doc, bin) = cube_doc();
        edit(&mut doc);
        load_err(vec![file("cube.glb", glb(&doc, &bin))])
    }

    #[test]
    fn accessor_errors() {
        let e = cube_err(|d| d["accessors"][0]["type"] = json!("VEC2"));
        assert_err(&e, ErrorKind::Input, &["POSITION", "accessor 0", "VEC2", "mesh 0 ('Cube')"]);
        let e = cube_err(|d| d["accessors"][0]["componentType"] = json!(5125));
        assert_err(&e, ErrorKind::Input, &["POSITION", "accessor 0", "UNSIGNED_INT"]);
        let e = cube_err(|d| d["accessors"][0]["componentType"] = json!(1234));
        assert_err(&e, ErrorKind::Input, &["accessor 0", "componentType"]);
        let e = cube_err(|d| d["accessors"][1]["componentType"] = json!(5126));
        assert_err(&e, ErrorKind::Input, &["indices", "accessor 1", "FLOAT"]);
        let e = cube_err(|d| d["bufferViews"][0]["byteLength"] = json!(100_000));
        assert_err(&e, ErrorKind::Input, &["buffer view 0", "runs past", "100000"]);
        let e = cube_err(|d| d["bufferViews"][0]["byteOffset"] = json!(u64::MAX));
        assert_err(&e, ErrorKind::Input, &["buffer view 0"]);
        let e = cube_err(|d| d["accessors"][0]["count"] = json!(9));
        assert_err(&e, ErrorKind::Input, &["accessor 0", "runs past", "buffer view 0"]);
        let e = cube_err(|d| d["accessors"][0]["byteOffset"] = json!(u64::MAX / 2));
        assert_err(&e, ErrorKind::Input, &["accessor 0"]);
        let e = cube_err(|d| d["bufferViews"][0]["byteStride"] = json!(4));
        assert_err(&e, ErrorKind::Input, &["byteStride 4"]);
        let e = cube_err(|d| d["accessors"][0]["bufferView"] = json!(17));
        assert_err(&e, ErrorKind::Input, &["buffer view 17", "does not exist"]);
        let e = cube_err(|d| d["meshes"][0]["primitives"][0]["indices"] = json!(5));
        assert_err(&e, ErrorKind::Input, &["accessor 5", "does not exist"]);
        let e = cube_err(|d| d["buffers"][0]["byteLength"] = json!(1_000_000));
        assert_err(&e, ErrorKind::Input, &["buffer 0", "1000000"]);
    }

    #[test]
    fn index_out_of_range() {
        let mut b = Bin::default();
        let pos = b.positions(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let ix = b.indices(&[0, 1, 99], 5123);
        let doc = b.doc(json!([{"name": "M", "primitives": [{"attributes": {"POSITION": pos}, "indices": ix}]}]), json!([{"mesh": 0}]), json!([0]));
        let e = load_err(vec![file("i.glb", glb(&doc, &b.bytes))]);
        assert_err(
            &e,
            ErrorKind::Input,
            &["index 99", "out of range", "mesh 0 ('M')", "accessor 1"],
        );
    }

    #[test]
    fn nan_position() {
        let mut b = Bin::default();
        let pos = b.positions(&[[0.0; 3], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let doc = b.doc(
            json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
            json!([{"mesh": 0}]),
            json!([0]),
        );
        let e = load_err(vec![file("n.glb", glb(&doc, &b.bytes))]);
        assert_err(&e, ErrorKind::Input, &["POSITION accessor 0", "non-finite", "NaN"]);
        let mut b = Bin::default();
        let pos = b.positions(&[[0.0; 3], [f32::INFINITY, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let doc = b.doc(
            json!([{"primitives": [{"attributes": {"POSITION": pos}}]}]),
            json!([{"mesh": 0}]),
            json!([0]),
        );
        let e = load_err(vec![file("n.glb", glb(&doc, &b.bytes))]);
        assert_err(&e, ErrorKind::Input, &["accessor 0", "non-finite"]);
    }

    #[test]
    fn node_errors() {
        let e = cube_err(
            |d| d["nodes"] = json!([{"name": "top", "children": [1]}, {"children": [2]}, {"children": [0], "mesh": 0}]),
        );
        assert_err(&e, ErrorKind::Input, &["cycle", "node 0 ('top')"]);
        let e = cube_err(|d| d["nodes"] = json!([{"children": [0], "mesh": 0}]));
        assert_err(&e, ErrorKind::Input, &["cycle"]);
        let e = cube_err(|d| {
            d["nodes"] = json!([{"children": [1]}, {"children": [0], "mesh": 0}]);
            d.as_object_mut().unwrap().remove("scenes");
            d.as_object_mut().unwrap().remove("scene");
        });
        assert_err(&e, ErrorKind::Input, &["cycle"]);
        let e = cube_err(|d| d["nodes"][0]["children"] = json!([4]));
        assert_err(&e, ErrorKind::Input, &["node 4", "does not exist"]);
        let e = cube_err(|d| d["nodes"][0]["mesh"] = json!(3));
        assert_err(&e, ErrorKind::Input, &["mesh 3", "does not exist"]);
        let e = cube_err(|d| d["scene"] = json!(2));
        assert_err(&e, ErrorKind::Input, &["scene 2"]);
        let e = cube_err(|d| d["nodes"][0]["rotation"] = json!([0.0, 0.0, 0.0, 0.0]));
        assert_err(&e, ErrorKind::Input, &["node 0", "quaternion"]);
        // A long chain is walked without recursion.
        let (mut doc, bin) = cube_doc();
        let n = 100_000;
        let mut nodes: Vec<Value> = (1..n).map(|i| json!({"children": [i]})).collect();
        nodes.push(json!({"mesh": 0}));
        doc["nodes"] = json!(nodes);
        assert_eq!(load_ok(vec![file("deep.glb", glb(&doc, &bin))]).len(), 12);
    }

    #[test]
    fn uri_errors() {
        let (doc, bin) = cube_doc();
        let gltf =
            |uri: &str| vec![file("cube.gltf", with_uri(&doc, uri)), file("cube.bin", bin.clone())];
        let e = load_err(vec![file("cube.gltf", with_uri(&doc, "cube.bin"))]);
        assert_err(&e, ErrorKind::Input, &["cube.bin", "buffer 0", "never fetched"]);
        for uri in [
            "http://example.com/cube.bin",
            "https://example.com/cube.bin",
            "//example.com/cube.bin",
            "file:///tmp/cube.bin",
            "C:\\models\\cube.bin",
        ] {
            let e = load_err(gltf(uri));
            assert_err(&e, ErrorKind::Input, &[uri, "never fetched"]);
        }
        for uri in ["../cube.bin", "sub/../../cube.bin", "%2E%2E/cube.bin", "/tmp/cube.bin"] {
            let e = load_err(gltf(uri));
            assert_err(&e, ErrorKind::Input, &[uri, "outside the model's folder", "never fetched"]);
        }
        let e = load_err(gltf("data:application/octet-stream;base64,@@@not base64@@@"));
        assert_err(&e, ErrorKind::Input, &["base64", "buffer 0"]);
        // A GLB whose buffer names a file that was not given.
        let mut d = doc.clone();
        d["buffers"][0]["uri"] = json!("other.bin");
        let e = load_err(vec![file("cube.glb", glb(&d, &[]))]);
        assert_err(&e, ErrorKind::Input, &["other.bin"]);
        // A GLB without a BIN chunk, whose buffer has no uri.
        let e = load_err(vec![file("cube.glb", glb(&doc, &[]))]);
        assert_err(&e, ErrorKind::Input, &["buffer 0", "no data"]);
    }

    #[test]
    fn extension_errors() {
        let e = cube_err(|d| {
            d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
            d["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
        });
        assert_err(&e, ErrorKind::Unsupported, &["Draco", "uncompressed"]);
        let e = cube_err(|d| d["extensionsRequired"] = json!(["EXT_meshopt_compression"]));
        assert_err(&e, ErrorKind::Unsupported, &["meshopt", "uncompressed"]);
        let e = cube_err(|d| {
            d["extensionsRequired"] = json!(["KHR_materials_unlit", "EXT_unknown_thing"])
        });
        assert_err(&e, ErrorKind::Unsupported, &["EXT_unknown_thing"]);
        // Draco used but not required, with positions only in the compressed stream.
        let e = cube_err(|d| {
            d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
            d["accessors"][0].as_object_mut().unwrap().remove("bufferView");
            d["meshes"][0]["primitives"][0]["extensions"] = json!({"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}});
        });
        assert_err(&e, ErrorKind::Unsupported, &["Draco"]);
        // Material extensions required: harmless for geometry.
        let (mut doc, bin) = cube_doc();
        doc["extensionsRequired"] = json!(["KHR_materials_unlit", "KHR_texture_transform"]);
        check_cube(&load_ok(vec![file("cube.glb", glb(&doc, &bin))]));
    }

    #[test]
    fn limits() {
        let (doc, bin) = cube_doc();
        let bytes = glb(&doc, &bin);
        let n = bytes.len();
        let limits = Limits { max_input_bytes: 100, ..Limits::default() };
        let e = load_err_with(vec![file("cube.glb", bytes.clone())], &limits);
        assert_err(&e, ErrorKind::Limit, &["limits.maxInputBytes", &n.to_string(), "100"]);
        let limits = Limits { max_triangles: 11, ..Limits::default() };
        let e = load_err_with(vec![file("cube.glb", bytes.clone())], &limits);
        assert_err(&e, ErrorKind::Limit, &["limits.maxTriangles", "12", "11"]);
        // Counted before anything is read: a huge zero-filled accessor is refused by the limit.
        let mut d = doc.clone();
        d["accessors"]
            .as_array_mut()
            .unwrap()
            .push(json!({"componentType": 5126, "type": "VEC3", "count": 3_000_000_000u64}));
        d["meshes"][0]["primitives"] = json!([{"attributes": {"POSITION": 2}}]);
        let e = load_err(vec![file("cube.glb", glb(&d, &bin))]);
        assert_err(&e, ErrorKind::Limit, &["limits.maxTriangles", "1000000000"]);
        let limits = Limits { max_triangles: 12, ..Limits::default() };
        assert!(load(&[file("cube.glb", bytes)], &limits).is_ok());
    }

    #[test]
    fn no_mesh() {
        let e = cube_err(|d| d["nodes"] = json!([{"name": "empty"}]));
        assert_err(&e, ErrorKind::Input, &["no triangles"]);
        let e = load_err(vec![file("e.gltf", b"{\"asset\": {\"version\": \"2.0\"}}".to_vec())]);
        assert_err(&e, ErrorKind::Input, &["no triangles"]);
        let e = cube_err(|d| d["meshes"][0]["primitives"][0]["mode"] = json!(0));
        assert_err(&e, ErrorKind::Input, &["no triangles"]);
    }
}
