//! The accessors (glTF §3.6.2, §3.7.2.1): typed, strided, sparse and normalized elements,
//! bounds-checked against their buffer views.

use super::buffers::Buffers;
use super::container::u32_at;
use super::json::Doc;
use super::to_usize;
use crate::error::{Error, Result};
use gj::accessor::{ComponentType, Type};
use gj::validation::Checked;
use gltf::json as gj;

/// An accessor's elements (§3.6.2), bounds-checked against its buffer view: `base` from the
/// first element (None: all zeros), then sparse substitutions (§3.6.2.3).
pub(super) struct Elements<'a> {
    pub(super) what: String,
    pub(super) index: usize,
    pub(super) base: Option<&'a [u8]>,
    pub(super) stride: usize,
    pub(super) count: usize,
    pub(super) comp: ComponentType,
    ty: Type,
    normalized: bool,
    /// Sorted (element index, byte offset in `sparse_values`).
    pub(super) sparse: Vec<(usize, usize)>,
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
    pub(super) fn new(
        doc: &Doc,
        buffers: &'a Buffers<'_>,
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
        let mut normalized = acc.normalized;
        match role {
            Role::Position => {
                check_position_type(&what, ty, comp)?;
                if comp != ComponentType::F32 && !doc.quantized {
                    doc.warn(format!(
                        "POSITION is read from {} components (as KHR_mesh_quantization defines \
                         them) though the model does not declare that extension",
                        comp_name(comp)
                    ));
                }
            }
            Role::Indices => check_index_type(&what, ty, comp)?,
            Role::Colour => normalized |= check_colour_type(doc, &what, ty, comp, normalized)?,
            Role::TexCoord => check_texcoord_type(doc, &what, ty, comp, normalized)?,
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
            normalized,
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
        buffers: &'a Buffers<'_>,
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
    pub(super) fn element(&self, i: usize) -> Result<Option<&'a [u8]>> {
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

    pub(super) fn index(&self, k: usize) -> Result<usize> {
        match self.element(k)? {
            None => Ok(0),
            Some(b) => read_uint(b, 0, self.comp)
                .map(|v| v as usize)
                .ok_or_else(|| Error::input(format!("{}: unreadable index {k}", self.what))),
        }
    }

    /// Vertex `i`, dequantized when normalized (§3.11 of the spec, KHR_mesh_quantization).
    pub(super) fn position(&self, i: usize) -> Result<[f32; 3]> {
        let mut p = [0f32; 3];
        self.read(i, &mut p)?;
        if let Some(c) = p.iter().find(|c| !c.is_finite()) {
            return Err(Error::input(format!(
                "{} has a non-finite coordinate ({c}) at vertex {i}: the file is damaged",
                self.what
            )));
        }
        Ok(p)
    }

    /// The components of element `i` (up to `out.len()`; the rest are left as they are),
    /// dequantized when normalized.
    pub(super) fn read(&self, i: usize, out: &mut [f32]) -> Result<()> {
        let Some(b) = self.element(i)? else {
            out.iter_mut().take(self.ty.multiplicity()).for_each(|o| *o = 0.0);
            return Ok(());
        };
        let s = self.comp.size();
        for (c, out) in out.iter_mut().enumerate().take(self.ty.multiplicity()) {
            let x = b.get(c * s..(c + 1) * s).ok_or_else(|| {
                Error::input(format!("{}: element {i} lies outside its data", self.what))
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
        }
        Ok(())
    }
}

/// What an accessor is read for, and so which types it may have (§3.7.2.1).
#[derive(Clone, Copy)]
pub(super) enum Role {
    Position,
    Indices,
    /// COLOR_n (read for the card's colours; a wrong one is a warning, not an error).
    Colour,
    /// TEXCOORD_n (likewise).
    TexCoord,
}

impl Role {
    pub(super) fn name(self) -> &'static str {
        match self {
            Role::Position => "POSITION",
            Role::Indices => "indices",
            Role::Colour => "COLOR_0",
            Role::TexCoord => "TEXCOORD",
        }
    }
}

/// POSITION is VEC3 of FLOAT, or (KHR_mesh_quantization) of BYTE, UNSIGNED_BYTE, SHORT or
/// UNSIGNED_SHORT, normalized or not. The integer forms are read whether or not the model
/// declares the extension (three.js's GLTFExporter writes them without it): their meaning is
/// the extension's either way. UNSIGNED_INT has no defined meaning and is refused.
fn check_position_type(what: &str, ty: Type, comp: ComponentType) -> Result<()> {
    if ty != Type::Vec3 {
        return Err(Error::input(format!(
            "{what} has type {}: POSITION must be VEC3",
            type_name(ty)
        )));
    }
    match comp {
        ComponentType::F32 => Ok(()),
        ComponentType::U32 => Err(Error::input(format!(
            "{what} has component type UNSIGNED_INT: POSITION must be FLOAT (or BYTE, \
             UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT under KHR_mesh_quantization)"
        ))),
        _ => Ok(()),
    }
}

/// COLOR_n (§3.7.2.1): VEC3 or VEC4 of FLOAT, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT.
/// An integer one not marked normalized can only mean the same (0..255 or 0..65535 is full
/// colour), so it is read normalized with a warning; returns whether to force that.
fn check_colour_type(
    doc: &Doc,
    what: &str,
    ty: Type,
    comp: ComponentType,
    normalized: bool,
) -> Result<bool> {
    if !matches!(ty, Type::Vec3 | Type::Vec4) {
        return Err(Error::input(format!(
            "{what} has type {}: COLOR_0 must be VEC3 or VEC4",
            type_name(ty)
        )));
    }
    match comp {
        ComponentType::F32 => Ok(false),
        ComponentType::U8 | ComponentType::U16 => {
            if !normalized {
                doc.warn(format!(
                    "COLOR_0 of {} is not marked normalized; it is read as normalized colour",
                    comp_name(comp)
                ));
            }
            Ok(!normalized)
        }
        c => Err(Error::input(format!(
            "{what} has component type {}: COLOR_0 must be FLOAT, UNSIGNED_BYTE or UNSIGNED_SHORT",
            comp_name(c)
        ))),
    }
}

/// TEXCOORD_n: VEC2 of FLOAT or normalized UNSIGNED_BYTE/SHORT, and under
/// KHR_mesh_quantization also BYTE/SHORT and the integer forms not normalized — read as the
/// extension defines them whether or not it is declared (with a warning when it is not).
fn check_texcoord_type(
    doc: &Doc,
    what: &str,
    ty: Type,
    comp: ComponentType,
    normalized: bool,
) -> Result<()> {
    if ty != Type::Vec2 {
        return Err(Error::input(format!(
            "{what} has type {}: TEXCOORD must be VEC2",
            type_name(ty)
        )));
    }
    match (comp, normalized) {
        (ComponentType::F32, _) | (ComponentType::U8 | ComponentType::U16, true) => Ok(()),
        (ComponentType::U32, _) => Err(Error::input(format!(
            "{what} has component type UNSIGNED_INT: TEXCOORD must be FLOAT or a normalized integer"
        ))),
        (c, _) => {
            if !doc.quantized {
                doc.warn(format!(
                    "TEXCOORD is read from {} components (as KHR_mesh_quantization defines them) \
                     though the model does not declare that extension",
                    comp_name(c)
                ));
            }
            Ok(())
        }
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
pub(super) fn view_bytes<'a>(
    doc: &Doc,
    buffers: &'a Buffers<'_>,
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
