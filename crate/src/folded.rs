//! The card folded: the pop-up transform (paper Eq. 2, DESIGN §3.7) and the folded card as a
//! render mesh. ("Folded" is the card's state; the FOLD file format is `export::fold_file`,
//! and mountain and valley creases are `card::CreaseKind`.)
//!
//! With the ground fixed, the point at (x, y, z) on the card opened to 90° sits at
//! (x, y + z·cos θ, z·sin θ) when the card is opened to θ (180° flat, 90° standing, 0° closed).
//! Every patch moves rigidly and every state is free of self-intersection (Prop. 1).

use crate::card::{column_edge, row_edge, CreaseKind, EdgeKind, Orientation, HOLE};
use crate::layout::Layout;
use serde::Serialize;

/// Eq. 2 in the card frame: the position at opening angle `theta_deg` of the point `p`
/// given at 90°.
#[inline]
pub fn pose(p: [f64; 3], theta_deg: f64) -> [f64; 3] {
    let t = theta_deg.to_radians();
    [p[0], p[1] + p[2] * t.cos(), p[2] * t.sin()]
}

/// Line kinds in [`FoldedMesh::line_kind`].
pub const LINE_CUT: u8 = 0;
pub const LINE_MOUNTAIN: u8 = 1;
pub const LINE_VALLEY: u8 = 2;

/// The folded card at 90°, in millimetres of the sheet, ready for a renderer that applies
/// [`pose`] per vertex (e.g. in a vertex shader). Each layout face is two triangles; the
/// faces of one patch share their vertices at each lattice vertex.
#[derive(Debug, Clone, Default, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FoldedMesh {
    /// Vertex positions at 90° (x, y, z), mm; flattened xyz.
    pub positions: Vec<f32>,
    /// Per vertex: 0 for a horizontal (ground-parallel) face, 1 for a vertical one.
    pub orientation: Vec<u8>,
    /// Per vertex: the patch index in the layout.
    pub patch: Vec<u32>,
    /// Triangle list.
    pub indices: Vec<u32>,
    /// Cut and fold edges as segments at 90°: flattened pairs of xyz, mm.
    pub lines: Vec<f32>,
    /// Per segment: [`LINE_CUT`], [`LINE_MOUNTAIN`] or [`LINE_VALLEY`].
    pub line_kind: Vec<u8>,
    /// Bounding box of the card at 90°, mm: min xyz then max xyz.
    pub bounds: [f32; 6],
    /// Per vertex: sRGB RGBA of its face (DESIGN §3.10), alpha 0 for the paper; empty for a
    /// card without colours or message. A coloured mesh gives each face its own four
    /// vertices, so colours do not blend. A message's triangles come after the faces'.
    pub colour: Vec<u8>,
}

/// Builds the render mesh of a finished layout, in its colours when given.
pub fn folded_mesh(layout: &Layout, colours: Option<&crate::colour::Colours>) -> FoldedMesh {
    let d = layout.dims;
    let k = layout.sheet.mm_per_cell;
    let mut out = FoldedMesh::default();
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    let mm = |p: [f64; 3]| [(p[0] * k) as f32, (p[1] * k) as f32, (p[2] * k) as f32];
    // A patch is one plane, so its faces meet at a lattice vertex in one 3D point: one render
    // vertex per (lattice vertex, patch). The first patch at each lattice vertex is kept in
    // a table, the rare others (where patches meet) in a map.
    let lrows = d.rows() + 1;
    let mut first = vec![(u32::MAX, 0u32); (d.nx + 1) * lrows];
    let mut others: std::collections::HashMap<(usize, u32), u32> = std::collections::HashMap::new();
    for (k, face) in layout.faces.iter().enumerate().filter(|(_, f)| f.q != HOLE) {
        let rgba = colours.map(|c| {
            let [r, g, b] = c.faces.get(k).copied().unwrap_or(c.paper);
            [r, g, b, 255]
        });
        let o = match crate::card::orientation(face.q) {
            Orientation::Horizontal => 0,
            Orientation::Vertical => 1,
        };
        let (i, m) = (face.col as usize, face.row);
        let mut ids = [0u32; 4];
        for (c, (di, dm)) in [(0, 0), (1, 0), (1, 1), (0, 1)].into_iter().enumerate() {
            let lv = (i + di) * lrows + (m + dm - d.m_min()) as usize;
            let next = (out.positions.len() / 3) as u32;
            let id = match first[lv] {
                _ if rgba.is_some() => next,
                (p, id) if p == face.patch => id,
                (u32::MAX, _) => {
                    first[lv] = (face.patch, next);
                    next
                }
                _ => *others.entry((lv, face.patch)).or_insert(next),
            };
            if id == next {
                let p = mm(face.corners3d[c]);
                for a in 0..3 {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                }
                out.positions.extend_from_slice(&p);
                out.orientation.push(o);
                out.patch.push(face.patch);
                if let Some(c) = rgba {
                    out.colour.extend_from_slice(&c);
                }
            }
            ids[c] = id;
        }
        out.indices.extend_from_slice(&[ids[0], ids[1], ids[2], ids[0], ids[2], ids[3]]);
        let mut line = |a: usize, b: usize, kind: u8| {
            out.lines.extend_from_slice(&mm(face.corners3d[a]));
            out.lines.extend_from_slice(&mm(face.corners3d[b]));
            out.line_kind.push(kind);
        };
        // Front edge (corners 2–3): against the face in row m + 1.
        if m + 1 < d.m_end() {
            match row_edge(face.q, layout.face(i, m + 1).q) {
                EdgeKind::Cut => line(2, 3, LINE_CUT),
                EdgeKind::Crease(CreaseKind::Mountain) => line(2, 3, LINE_MOUNTAIN),
                EdgeKind::Crease(CreaseKind::Valley) => line(2, 3, LINE_VALLEY),
                EdgeKind::Flat => {}
            }
        }
        // Back edge (corners 0–1): a cut shows on both sides.
        if m > d.m_min() && row_edge(layout.face(i, m - 1).q, face.q) == EdgeKind::Cut {
            line(0, 1, LINE_CUT);
        }
        if i + 1 < d.nx && column_edge(face.q, layout.face(i + 1, m).q) == EdgeKind::Cut {
            line(1, 2, LINE_CUT);
        }
        if i > 0 && column_edge(layout.face(i - 1, m).q, face.q) == EdgeKind::Cut {
            line(3, 0, LINE_CUT);
        }
    }
    out.bounds = [lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]];
    crate::message::mesh::add_to_mesh(layout, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_face_is_two_triangles_on_its_corners_and_patches_share_vertices() {
        let opts = crate::Options { resolution: 40, ..Default::default() };
        let card = crate::pipeline::generate_mesh(&crate::sample::temple(), &opts, &mut |_, _| {})
            .unwrap();
        let l = &card.layout;
        let m = folded_mesh(l, None);
        let k = l.sheet.mm_per_cell;
        let faces: Vec<_> = l.faces.iter().filter(|f| f.q != HOLE).collect();
        assert_eq!(m.indices.len(), 6 * faces.len());
        let at = |v: u32| {
            [
                m.positions[3 * v as usize],
                m.positions[3 * v as usize + 1],
                m.positions[3 * v as usize + 2],
            ]
        };
        for (f, tri) in faces.iter().zip(m.indices.chunks(6)) {
            let want: Vec<[f32; 3]> = f
                .corners3d
                .iter()
                .map(|p| [(p[0] * k) as f32, (p[1] * k) as f32, (p[2] * k) as f32])
                .collect();
            for (&v, c) in tri.iter().zip([0, 1, 2, 0, 2, 3]) {
                assert_eq!(at(v), want[c]);
                assert_eq!(m.patch[v as usize], f.patch);
                assert_eq!(
                    m.orientation[v as usize],
                    (crate::card::orientation(f.q) == Orientation::Vertical) as u8
                );
            }
        }
        // Shared: far fewer vertices than four per face, and none twice in one patch.
        let n = m.positions.len() / 3;
        assert!(n < 2 * faces.len(), "{n} vertices for {} faces", faces.len());
        let mut seen = std::collections::HashSet::new();
        for v in 0..n as u32 {
            let p = at(v);
            assert!(
                seen.insert((m.patch[v as usize], p.map(f32::to_bits))),
                "vertex {v} repeated in its patch"
            );
        }
    }

    #[test]
    fn pose_is_eq2() {
        let p = [1.0, 2.0, 3.0];
        assert_eq!(pose(p, 90.0).map(|v| (v * 1e9).round() / 1e9), [1.0, 2.0, 3.0]);
        // Flat: the layout coordinate s = y − z.
        let f = pose(p, 180.0);
        assert!((f[1] - (2.0 - 3.0)).abs() < 1e-12 && f[2].abs() < 1e-12);
        // Closed: everything folded onto the ground.
        let c = pose(p, 0.0);
        assert!((c[1] - 5.0).abs() < 1e-12 && c[2].abs() < 1e-12);
    }

    #[test]
    fn pose_keeps_patches_rigid() {
        // Two points of one vertical patch (y = 4) keep their distance at every angle.
        let (a, b) = ([0.0, 4.0, 1.0], [2.0, 4.0, 3.5]);
        let d = |p: [f64; 3], q: [f64; 3]| {
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        };
        for t in [180.0, 135.0, 90.0, 45.0, 1.0] {
            assert!((d(pose(a, t), pose(b, t)) - d(a, b)).abs() < 1e-9);
        }
    }
}
