//! The FOLD 1.2 writer: the crease pattern and the card folded at 90°, upright (see the
//! frames in the `export` module documentation).

use super::round3;
use crate::card::{self, CreaseKind, EdgeKind};
use crate::layout::Layout;
use crate::voxelize::Placement;
use serde::Serialize;

/// The crease-pattern graph of a layout: one vertex per lattice vertex and side of the cuts
/// around it (those on a face's outline), one edge per outline segment and side, one face
/// per patch (or per layout face of a patch with holes); [`straighten`] then merges the
/// straight runs. Coordinates are upright: `coords` in the FOLD crease-pattern frame,
/// `coords3d` in the FOLD folded frame.
/// Kept compact (`u32` ids, one byte per assignment): at N = 512 it has a million edges.
#[derive(Debug, Default)]
pub(super) struct Graph {
    pub(super) coords: Vec<[f64; 2]>,
    pub(super) coords3d: Vec<[f64; 3]>,
    /// (u, v): the first face of `edges_faces` runs from u to v (it lies to the left).
    pub(super) edges: Vec<[u32; 2]>,
    /// The faces of each edge, the second `NO_FACE` for an edge with one face.
    pub(super) edges_faces: Vec<[u32; 2]>,
    /// FOLD's assignment letter of each edge: B, F, M or V.
    pub(super) assignment: Vec<u8>,
    /// Vertices of each face, counter-clockwise: a patch's outline, or a layout face's corners.
    pub(super) faces: Vec<Vec<u32>>,
}

const NO_FACE: u32 = u32::MAX;

pub(super) struct UnionFind(Vec<u32>);

impl UnionFind {
    pub(super) fn new(n: usize) -> Self {
        UnionFind((0..n as u32).collect())
    }
    pub(super) fn find(&mut self, a: usize) -> usize {
        let mut a = a as u32;
        while self.0[a as usize] != a {
            self.0[a as usize] = self.0[self.0[a as usize] as usize];
            a = self.0[a as usize];
        }
        a as usize
    }
    pub(super) fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb)] = ra.min(rb) as u32;
        }
    }
}

// Face corners, in the order of `Face::corners`.
const BL: usize = 0;
const BR: usize = 1;
const FR: usize = 2;
const FL: usize = 3;

/// The crease pattern of `layout`, straight runs merged.
pub(super) fn graph(layout: &Layout) -> Graph {
    let mut g = lattice_graph(layout);
    straighten(&mut g);
    g
}

/// The crease pattern of `layout` with a vertex at every lattice vertex on a face's outline.
pub(super) fn lattice_graph(layout: &Layout) -> Graph {
    lattice_graph_merged(layout, true)
}

/// [`lattice_graph`], patches written as one polygon when `merge`, else always one
/// quadrilateral per layout face (`F` joins between them).
fn lattice_graph_merged(layout: &Layout, merge: bool) -> Graph {
    let dims = layout.dims;
    let (nx, rows, m0, m1) = (dims.nx, dims.rows(), dims.m_min(), dims.m_end());
    let nf = nx * rows;
    let mut g = Graph::default();
    if nf == 0 || layout.faces.len() != nf {
        return g;
    }
    let fid = |i: usize, m: i32| i * rows + (m - m0) as usize;
    let q = |i: usize, m: i32| layout.faces[fid(i, m)].q;

    // Corner slots (4 per face) joined across every edge that is not a cut.
    let mut uf = UnionFind::new(4 * nf);
    for i in 0..nx {
        for m in m0..m1 - 1 {
            if card::row_edge(q(i, m), q(i, m + 1)) != EdgeKind::Cut {
                let (b, f) = (fid(i, m), fid(i, m + 1));
                uf.union(4 * b + FL, 4 * f + BL);
                uf.union(4 * b + FR, 4 * f + BR);
            }
        }
    }
    for m in m0..m1 {
        for i in 0..nx.saturating_sub(1) {
            if card::column_edge(q(i, m), q(i + 1, m)) != EdgeKind::Cut {
                let (l, r) = (fid(i, m), fid(i + 1, m));
                uf.union(4 * l + BR, 4 * r + BL);
                uf.union(4 * l + FR, 4 * r + FL);
            }
        }
    }

    // Faces cut out by an edit have no paper: no FOLD face, and their sides are boundary.
    let present = |f: usize| layout.faces[f].q != card::HOLE;
    // The face across side k of face f (sides in corner order: back, right, front, left).
    let across = |f: usize, k: usize| -> Option<usize> {
        let (i, m) = (f / rows, (f % rows) as i32 + m0);
        let (ni, nm) = match k {
            0 => (i, m - 1),
            1 => (i + 1, m),
            2 => (i, m + 1),
            _ => (i.wrapping_sub(1), m),
        };
        (ni < nx && nm >= m0 && nm < m1).then(|| fid(ni, nm)).filter(|&g| present(g))
    };
    // A side is on its patch's boundary unless a flat join (same plane) continues the patch.
    let boundary = |f: usize, k: usize| -> bool {
        let Some(g) = across(f, k) else { return true };
        let (a, b) = (layout.faces[f].q, layout.faces[g].q);
        let kind = match k {
            0 => card::row_edge(b, a),
            1 => card::column_edge(a, b),
            2 => card::row_edge(a, b),
            _ => card::column_edge(b, a),
        };
        kind != EdgeKind::Flat
    };
    // Each patch becomes one polygon, traced along its boundary sides (face on the left),
    // when that boundary is one loop through distinct vertices; a patch with holes (or one
    // touching itself at a corner) keeps one quadrilateral per layout face. Interior lattice
    // vertices and the flat joins between them are then not written: at N = 512 that is most
    // of the file.
    let np = layout.patches.len();
    let mut loops = vec![0u32; np];
    let mut seen = vec![false; 4 * nf];
    let mut traced: Vec<Vec<(u32, u8)>> = vec![Vec::new(); np];
    for f in (0..nf).filter(|&f| present(f)) {
        let p = layout.faces[f].patch as usize;
        for k in 0..4 {
            if !boundary(f, k) || seen[4 * f + k] || p >= np {
                continue;
            }
            loops[p] = loops[p].saturating_add(1);
            let mut side = (f, k);
            let mut cycle = Vec::new();
            let closed = loop {
                seen[4 * side.0 + side.1] = true;
                cycle.push((side.0 as u32, side.1 as u8));
                // The next boundary side: turn around the end corner through the patch.
                let (mut h, mut c) = (side.0, (side.1 + 1) % 4);
                let mut turns = 0;
                while !boundary(h, c) && turns < 4 {
                    let Some(g) = across(h, c) else { break };
                    (h, c) = (g, (c + 3) % 4);
                    turns += 1;
                }
                if turns == 4 || cycle.len() > 4 * nf {
                    break false;
                }
                side = (h, c);
                if side == (f, k) {
                    break true;
                }
                if seen[4 * side.0 + side.1] {
                    break false;
                }
            };
            if !closed {
                loops[p] = u32::MAX;
            }
            if loops[p] == 1 {
                traced[p] = cycle;
            }
        }
    }
    let class = |uf: &mut UnionFind, f: usize, c: usize| uf.find(4 * f + c) as u32;
    let mut polygon = vec![false; np];
    for p in 0..np {
        if loops[p] == 1 {
            let mut classes: Vec<u32> =
                traced[p].iter().map(|&(f, k)| class(&mut uf, f as usize, k as usize)).collect();
            let n = classes.len();
            classes.sort_unstable();
            classes.dedup();
            polygon[p] = merge && classes.len() == n && n >= 3;
        }
    }
    let merged = |f: usize| polygon.get(layout.faces[f].patch as usize).copied().unwrap_or(false);

    // FOLD faces (as corner-slot classes for now), in the order of their first layout face.
    let mut fold_face = vec![NO_FACE; nf];
    let mut poly_id = vec![NO_FACE; np];
    let mut faces: Vec<Vec<u32>> = Vec::new();
    for f in (0..nf).filter(|&f| present(f)) {
        let p = layout.faces[f].patch as usize;
        if merged(f) {
            if poly_id[p] == NO_FACE {
                poly_id[p] = faces.len() as u32;
                faces.push(
                    traced[p]
                        .iter()
                        .map(|&(h, k)| class(&mut uf, h as usize, k as usize))
                        .collect(),
                );
            }
            fold_face[f] = poly_id[p];
        } else {
            fold_face[f] = faces.len() as u32;
            faces.push((0..4).map(|c| class(&mut uf, f, c)).collect());
        }
    }
    let mut used = vec![false; 4 * nf];
    for &c in faces.iter().flatten() {
        used[c as usize] = true;
    }

    // One FOLD vertex per class that a face uses, numbered lattice vertex by lattice vertex.
    let sheet = &layout.sheet;
    let mut vid = vec![u32::MAX; 4 * nf];
    for i in 0..=nx {
        for m in m0..=m1 {
            let around = [
                (i.checked_sub(1), m - 1, FR),
                (Some(i), m - 1, FL),
                (i.checked_sub(1), m, BR),
                (Some(i), m, BL),
            ];
            for (fi, fm, corner) in around {
                let Some(fi) = fi else { continue };
                if fi >= nx || fm < m0 || fm >= m1 {
                    continue;
                }
                let f = fid(fi, fm);
                if !present(f) {
                    continue;
                }
                let r = uf.find(4 * f + corner);
                if used[r] && vid[r] == u32::MAX {
                    vid[r] = g.coords.len() as u32;
                    let face = &layout.faces[f];
                    let p = sheet.to_mm(face.corners[corner]);
                    g.coords.push([round3(p[0]), round3(sheet.height_mm - p[1])]);
                    let [x, y, z] = face.corners3d[corner].map(|c| c * sheet.mm_per_cell);
                    g.coords3d.push([round3(x), round3(z), round3(y)]);
                }
            }
        }
    }
    g.faces = faces.into_iter().map(|f| f.into_iter().map(|c| vid[c as usize]).collect()).collect();
    let mut v = |f: usize, c: usize| vid[uf.find(4 * f + c)];
    let present = |f: &usize| present(*f);

    // Edges. A face runs BL → BR → FR → FL, so for each side the face lies to the left of
    // (from, to) in that order in the layout's frame (s down the sheet); the upright frame
    // mirrors that, and the end of this function turns faces and edges round.
    let n_edges = 2 * nf + nx + rows;
    g.edges.reserve(n_edges);
    g.edges_faces.reserve(n_edges);
    g.assignment.reserve(n_edges);
    // Each side of a cut is the paper's edge: `B`, as Origami Simulator reads it (its
    // importer does not take `C` edges without `vertices_vertices`).
    let push = |g: &mut Graph, uv: [u32; 2], faces: &[usize], kind: Option<EdgeKind>| {
        let second = faces.get(1).map_or(NO_FACE, |&f| fold_face[f]);
        g.edges.push(uv);
        g.edges_faces.push([fold_face[faces[0]], second]);
        g.assignment.push(match kind {
            None | Some(EdgeKind::Cut) => b'B',
            Some(EdgeKind::Flat) => b'F',
            Some(EdgeKind::Crease(CreaseKind::Mountain)) => b'M',
            Some(EdgeKind::Crease(CreaseKind::Valley)) => b'V',
        });
    };
    // One lattice segment between face `a` (its side a0 → a1) and face `z` (side z0 → z1),
    // either of them missing at the paper's edge; `kind` classifies the edge from a to z.
    let mut segment = |g: &mut Graph,
                       a: Option<usize>,
                       z: Option<usize>,
                       kind: fn(i32, i32) -> EdgeKind,
                       (a0, a1): (usize, usize),
                       (z0, z1): (usize, usize)| match (a, z) {
        (None, Some(z)) => push(g, [v(z, z0), v(z, z1)], &[z], None),
        (Some(a), None) => push(g, [v(a, a0), v(a, a1)], &[a], None),
        (Some(a), Some(z)) => match kind(layout.faces[a].q, layout.faces[z].q) {
            // Inside a patch written as one polygon there is no edge.
            EdgeKind::Flat if merged(a) => {}
            EdgeKind::Cut => {
                push(g, [v(a, a0), v(a, a1)], &[a], Some(EdgeKind::Cut));
                push(g, [v(z, z0), v(z, z1)], &[z], Some(EdgeKind::Cut));
            }
            k => push(g, [v(a, a0), v(a, a1)], &[a, z], Some(k)),
        },
        (None, None) => {}
    };
    // Row lines s = m, between faces (i, m − 1) behind and (i, m) in front.
    for i in 0..nx {
        for m in m0..=m1 {
            let back = (m > m0).then(|| fid(i, m - 1)).filter(present);
            let front = (m < m1).then(|| fid(i, m)).filter(present);
            segment(&mut g, back, front, card::row_edge, (FR, FL), (BL, BR));
        }
    }
    // Column lines x = i, between faces (i − 1, m) on the left and (i, m) on the right.
    for m in m0..m1 {
        for i in 0..=nx {
            let left = (i > 0).then(|| fid(i - 1, m)).filter(present);
            let right = (i < nx).then(|| fid(i, m)).filter(present);
            segment(&mut g, left, right, card::column_edge, (BR, FR), (FL, BL));
        }
    }
    // Upright, the sheet is seen mirrored from the layout's frame: every face turns round to
    // stay counter-clockwise, and every edge to keep its first face on its left.
    g.faces.iter_mut().for_each(|f| f.reverse());
    g.edges.iter_mut().for_each(|e| e.swap(0, 1));
    g
}

/// Merges straight runs: a vertex joining exactly two edges that are collinear (and on either
/// side of it), of one assignment and between the same faces on the same sides, is dropped
/// and its two edges become one, so that the file has vertices only at corners and real
/// junctions (Origami Simulator's ear-cutting triangulation makes slivers of in-line
/// points). Faces then list only the remaining vertices. Collinear means exactly, in the
/// coordinates written (whole micrometres): so the order of the merges does not matter, and
/// a reader finds no in-line vertex left.
pub(super) fn straighten(g: &mut Graph) {
    let nv = g.coords.len();
    let ne = g.edges.len();
    // Up to two edges per vertex, and the degree.
    let mut deg = vec![0u32; nv];
    let mut inc = vec![[u32::MAX; 2]; nv];
    for (e, uv) in g.edges.iter().enumerate() {
        for &v in uv {
            let v = v as usize;
            if deg[v] < 2 {
                inc[v][deg[v] as usize] = e as u32;
            }
            deg[v] += 1;
        }
    }
    let mut uses = vec![0u32; nv];
    for &v in g.faces.iter().flatten() {
        uses[v as usize] += 1;
    }
    // The faces (left, right) of edge `e` walked from vertex `from`.
    let sides = |g: &Graph, e: usize, from: u32| {
        let [f, h] = g.edges_faces[e];
        if g.edges[e][0] == from {
            (f, h)
        } else {
            (h, f)
        }
    };
    let other = |g: &Graph, e: usize, v: u32| {
        let [a, b] = g.edges[e];
        if a == v {
            b
        } else {
            a
        }
    };
    let mut gone = vec![false; nv];
    let mut dead = vec![false; ne];
    for v in 0..nv {
        if deg[v] != 2 {
            continue;
        }
        let (e1, e2) = (inc[v][0] as usize, inc[v][1] as usize);
        let vv = v as u32;
        let (a, b) = (other(g, e1, vv), other(g, e2, vv));
        if a == b || g.assignment[e1] != g.assignment[e2] {
            continue;
        }
        // Walking a → v → b, the same faces on the same sides, and no other face at v.
        let (left, right) = sides(g, e1, a);
        if (left, right) != sides(g, e2, vv) {
            continue;
        }
        let faces = (left != NO_FACE) as u32 + (right != NO_FACE) as u32;
        if uses[v] != faces {
            continue;
        }
        let um = |v: u32| g.coords[v as usize].map(|c| (c * 1000.0).round() as i64);
        let (pa, pv, pb) = (um(a), um(vv), um(b));
        let (da, db) = ([pa[0] - pv[0], pa[1] - pv[1]], [pb[0] - pv[0], pb[1] - pv[1]]);
        let cross = da[0] as i128 * db[1] as i128 - da[1] as i128 * db[0] as i128;
        let dot = da[0] as i128 * db[0] as i128 + da[1] as i128 * db[1] as i128;
        if cross != 0 || dot >= 0 {
            continue;
        }
        // e1 becomes a → b (or b → a, keeping its direction), e2 goes; b now meets e1.
        g.edges[e1] = if g.edges[e1][0] == a { [a, b] } else { [b, a] };
        dead[e2] = true;
        gone[v] = true;
        let b = b as usize;
        if deg[b] == 2 {
            let k = (inc[b][1] as usize == e2) as usize;
            inc[b][k] = e1 as u32;
        }
    }
    // Renumber what is left.
    let mut id = vec![u32::MAX; nv];
    let mut n = 0u32;
    for v in 0..nv {
        if !gone[v] {
            id[v] = n;
            g.coords[n as usize] = g.coords[v];
            g.coords3d[n as usize] = g.coords3d[v];
            n += 1;
        }
    }
    let n = n as usize;
    g.coords.truncate(n);
    g.coords3d.truncate(n);
    let mut k = 0;
    for (e, _) in dead.iter().enumerate().filter(|(_, &d)| !d) {
        g.edges[k] = g.edges[e].map(|v| id[v as usize]);
        g.edges_faces[k] = g.edges_faces[e];
        g.assignment[k] = g.assignment[e];
        k += 1;
    }
    g.edges.truncate(k);
    g.edges_faces.truncate(k);
    g.assignment.truncate(k);
    for f in &mut g.faces {
        f.retain(|&v| !gone[v as usize]);
        f.iter_mut().for_each(|v| *v = id[*v as usize]);
    }
}

/// The crease pattern of `layout` for Origami Simulator: every face a triangle, made here
/// (DESIGN §6, "Origami Simulator"). Each layout face is a quadrilateral split along the
/// diagonal that gives the larger smallest angle, the diagonal an `F` edge; the simulator
/// then keeps the triangles as they are (its `triangulatePolys` ear-cuts only faces of more
/// than four vertices), so it makes no sliver of in-line or nearly in-line points, and every
/// vertex is a corner of some triangle.
pub(super) fn simulator_graph(layout: &Layout) -> Graph {
    let mut g = lattice_graph_merged(layout, false);
    let quads = std::mem::take(&mut g.faces);
    if quads.iter().any(|f| f.len() != 4) {
        g.faces = quads;
        return g;
    }
    let c = |v: u32| g.coords[v as usize];
    // The smallest angle of triangle (a, b, c), as its sine-free proxy: the smallest of
    // twice the area over the product of the two sides at each corner.
    let quality = |t: [u32; 3]| {
        let p = t.map(c);
        let d = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        let area2 = ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
            - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]))
            .abs();
        let (ab, bc, ca) = (d(p[0], p[1]), d(p[1], p[2]), d(p[2], p[0]));
        (area2 / (ab * ca)).min(area2 / (ab * bc)).min(area2 / (bc * ca))
    };
    let mut tris: Vec<Vec<u32>> = Vec::with_capacity(2 * quads.len());
    // The diagonal of each quadrilateral: corners 0 and 2 (`false`) or 1 and 3 (`true`).
    let mut other = Vec::with_capacity(quads.len());
    for q in &quads {
        let [a, b, cc, d] = [q[0], q[1], q[2], q[3]];
        let first = quality([a, b, cc]).min(quality([a, cc, d]));
        let second = quality([a, b, d]).min(quality([b, cc, d]));
        other.push(second > first);
    }
    for (f, q) in quads.iter().enumerate() {
        let [a, b, cc, d] = [q[0], q[1], q[2], q[3]];
        let (t0, t1) = (2 * f as u32, 2 * f as u32 + 1);
        if other[f] {
            tris.push(vec![a, b, d]);
            tris.push(vec![b, cc, d]);
            // b → d has [a, b, d] on its left.
            g.edges.push([b, d]);
            g.edges_faces.push([t0, t1]);
        } else {
            tris.push(vec![a, b, cc]);
            tris.push(vec![a, cc, d]);
            // a → c has [a, c, d] on its left.
            g.edges.push([a, cc]);
            g.edges_faces.push([t1, t0]);
        }
        g.assignment.push(b'F');
    }
    let n_old = g.edges.len() - quads.len();
    for e in 0..n_old {
        let [u, v] = g.edges[e];
        for s in 0..2 {
            let f = g.edges_faces[e][s];
            if f == NO_FACE {
                continue;
            }
            let t = 2 * f;
            let has = |t: u32| tris[t as usize].contains(&u) && tris[t as usize].contains(&v);
            g.edges_faces[e][s] = if has(t) { t } else { t + 1 };
        }
    }
    g.faces = tris;
    g
}

#[derive(Serialize)]
struct FoldFile<'a> {
    file_spec: f64,
    file_creator: &'a str,
    file_title: &'a str,
    file_classes: [&'a str; 1],
    frame_title: &'a str,
    frame_classes: [&'a str; 1],
    frame_attributes: [&'a str; 4],
    frame_unit: &'a str,
    vertices_coords: &'a [[f64; 2]],
    edges_vertices: &'a [[u32; 2]],
    edges_faces: EdgesFaces<'a>,
    edges_assignment: Assignments<'a>,
    #[serde(rename = "edges_foldAngle")]
    edges_fold_angle: FoldAngles<'a>,
    faces_vertices: &'a [Vec<u32>],
    file_frames: [FoldedFrame<'a>; 1],
    /// The placement: model coordinates (file units) to the folded frame (mm), 4 × 4.
    #[serde(rename = "popup:modelToFolded", skip_serializing_if = "Option::is_none")]
    model_to_folded: Option<[[f64; 4]; 4]>,
    #[serde(rename = "popup:modelToFoldedUnits", skip_serializing_if = "Option::is_none")]
    model_to_folded_units: Option<Units>,
    /// The card's message (DESIGN §6.2), in the crease pattern's frame.
    #[serde(rename = "popup:message", skip_serializing_if = "Option::is_none")]
    message: Option<FoldMessage>,
}

/// `popup:message`: the message's outlines (printed glyphs, or stencil pieces cut out), mm,
/// in frame 0 (y up). Not in the faces: a stencil's holes are not cut out of the patch.
#[derive(Serialize)]
pub(super) struct FoldMessage {
    mode: crate::options::MessageMode,
    on: crate::options::MessageOn,
    outlines: Vec<Vec<[f64; 2]>>,
}

/// The layout's message for [`write`].
pub(super) fn fold_message(layout: &Layout) -> Option<FoldMessage> {
    let m = layout.message.as_ref()?;
    let h = layout.sheet.height_mm;
    let outlines = m
        .outlines_mm(layout)
        .into_iter()
        .map(|c| c.into_iter().map(|p| [super::round3(p[0]), super::round3(h - p[1])]).collect())
        .collect();
    Some(FoldMessage { mode: m.mode, on: m.on, outlines })
}

#[derive(Serialize)]
struct Units {
    from: &'static str,
    to: &'static str,
    convention: &'static str,
}

#[derive(Serialize)]
struct FoldedFrame<'a> {
    frame_title: &'a str,
    frame_classes: [&'a str; 1],
    frame_attributes: [&'a str; 4],
    frame_parent: u32,
    frame_inherit: bool,
    vertices_coords: &'a [[f64; 3]],
}

/// `edges_faces` written from the compact pairs: `[f]` or `[f, g]`.
struct EdgesFaces<'a>(&'a [[u32; 2]]);
/// `edges_assignment` written from the letters.
struct Assignments<'a>(&'a [u8]);
/// `edges_foldAngle` from the letters: FOLD counts valleys positive.
struct FoldAngles<'a>(&'a [u8]);

impl Serialize for EdgesFaces<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for f in self.0 {
            if f[1] == NO_FACE {
                seq.serialize_element(&f[..1])?;
            } else {
                seq.serialize_element(f)?;
            }
        }
        seq.end()
    }
}

impl Serialize for Assignments<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|&a| match a {
            b'B' => "B",
            b'F' => "F",
            b'M' => "M",
            _ => "V",
        }))
    }
}

impl Serialize for FoldAngles<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|&a| match a {
            b'M' => -90.0,
            b'V' => 90.0,
            _ => 0.0f64,
        }))
    }
}

/// Length of a coordinate as serde_json writes it: coordinates are rounded to three
/// decimals, so `-123.4` or `7.0` (digits, a point, one to three decimals).
fn json_coord_len(v: f64) -> usize {
    let k = (v.abs() * 1000.0).round() as u64;
    let (int, frac) = (k / 1000, k % 1000);
    let decimals = match frac {
        0 => 1,
        f if f % 100 == 0 => 1,
        f if f % 10 == 0 => 2,
        _ => 3,
    };
    (v < 0.0) as usize + digits(int) + 1 + decimals
}

fn digits(mut n: u64) -> usize {
    let mut d = 1;
    while n >= 10 {
        n /= 10;
        d += 1;
    }
    d
}

/// The size of the FOLD text of `g` (exact up to the few header fields, which get slack),
/// so that it is written into one allocation instead of a buffer that doubles: at N = 512
/// the text is tens of MB.
fn fold_len(g: &Graph, title: &str) -> usize {
    let list = |n: usize| n.saturating_sub(1) + 2;
    let ids = |v: &[u32]| v.iter().map(|&x| digits(x as u64)).sum::<usize>();
    let v2: usize = g.coords.iter().map(|p| json_coord_len(p[0]) + json_coord_len(p[1]) + 3).sum();
    let v3: usize =
        g.coords3d.iter().map(|p| p.iter().map(|&c| json_coord_len(c)).sum::<usize>() + 4).sum();
    let ev: usize = g.edges.iter().map(|e| ids(e) + 3).sum();
    let ef: usize = g
        .edges_faces
        .iter()
        .map(|f| if f[1] == NO_FACE { ids(&f[..1]) + 2 } else { ids(f) + 3 })
        .sum();
    let ea = 3 * g.assignment.len();
    let angles: usize = g
        .assignment
        .iter()
        .map(|a| match a {
            b'M' => 5,
            b'V' => 4,
            _ => 3,
        })
        .sum();
    let fv: usize = g.faces.iter().map(|f| ids(f) + f.len() + 1).sum();
    let n = g.edges.len();
    1024 + 6 * title.len()
        + list(g.coords.len())
        + v2
        + list(g.coords3d.len())
        + v3
        + 4 * list(n)
        + ev
        + ef
        + ea
        + angles
        + list(g.faces.len())
        + fv
}

/// The layout as FOLD 1.2 JSON, upright: viewers show it as the page does.
///
/// Frame 0 is the crease pattern in sheet millimetres, y up (see the frames in the module
/// documentation of `export`). Vertices are split along cuts: around each lattice vertex,
/// the faces joined through non-cut edges share one vertex, so the sides of a cut can
/// separate. Each patch is one face, the polygon of its outline (so neighbouring faces share
/// their vertices and edges); a patch with a hole, or touching itself at a corner, is
/// written as one quadrilateral per layout face instead. Straight runs are one edge: there
/// are vertices only at corners and where edges of another kind, or other faces, meet
/// (lattice vertices inside a polygon or in line on its outline are not written). Faces run
/// counter-clockwise seen from the front of the sheet (positive signed area), so their
/// normals are on the pop-up side. Edges: `B` the paper's edge — the card's outline,
/// cut-outs, and each side of a cut (two edges, one per side, as Origami Simulator reads
/// cuts) —, `M`/`V` folds as seen from the pop-up side (`edges_foldAngle` −90/+90: FOLD
/// counts valleys positive), `F` joins between the quadrilaterals of one patch;
/// `edges_faces` lists the face on the left of `edges_vertices` first.
/// Frame 1 (`foldedForm`, inheriting the rest) has the 3D vertices of the card opened to 90°,
/// in mm: x along the central fold, y up, z towards the viewer; ground y = 0, backdrop z = 0.
pub fn fold_file(layout: &Layout, title: &str) -> String {
    write(&graph(layout), title, None, fold_message(layout))
}

/// [`fold_file`] with the model's placement recorded (key `popup:modelToFolded`): the 4 × 4
/// matrix, row-major, that takes a point of the model file (x, y, z, 1), in the file's units
/// (metres for glTF), to its place in the `foldedForm` frame, in mm — so that other tools can
/// measure the card against the model.
pub fn fold_file_placed(layout: &Layout, title: &str, placement: &Placement) -> String {
    let m = Some(model_to_folded(placement, layout.sheet.mm_per_cell));
    write(&graph(layout), title, m, fold_message(layout))
}

/// [`fold_file`] for Origami Simulator: every face a triangle made here, one quadrilateral
/// per layout face split along its better diagonal (an `F` edge), so that the simulator's
/// importer ear-cuts nothing (DESIGN §6, "Origami Simulator"); the placement recorded when
/// given. Larger than [`fold_file`]: interior lattice vertices are written.
pub fn fold_file_simulator(layout: &Layout, title: &str, placement: Option<&Placement>) -> String {
    let m = placement.map(|p| model_to_folded(p, layout.sheet.mm_per_cell));
    write(&simulator_graph(layout), title, m, fold_message(layout))
}

/// The matrix of [`fold_file_placed`]: the file's axes mapped into the card frame and turned
/// about the vertical (`Placement::to_card`, linear), shifted to the grid's origin, scaled to
/// mm on the sheet, then written (X, Z, Y) as the folded frame is.
pub fn model_to_folded(placement: &Placement, mm_per_cell: f64) -> [[f64; 4]; 4] {
    let s = mm_per_cell / placement.cell;
    let col = |e: [f32; 3]| placement.to_card(e);
    let a = [col([1.0, 0.0, 0.0]), col([0.0, 1.0, 0.0]), col([0.0, 0.0, 1.0])];
    let o = placement.origin;
    // Card-frame row r of the linear part: a[j][r] is the r-th coordinate of axis j's image.
    let row = |r: usize| [a[0][r] * s, a[1][r] * s, a[2][r] * s, -o[r] * s];
    [row(0), row(2), row(1), [0.0, 0.0, 0.0, 1.0]]
}

/// The FOLD text of a crease-pattern graph.
pub(super) fn write(
    g: &Graph,
    title: &str,
    model_to_folded: Option<[[f64; 4]; 4]>,
    message: Option<FoldMessage>,
) -> String {
    // Cuts are written as the paper's edge (`B`), so the frames have no `C` edge.
    let cuts = "noCuts";
    let file = FoldFile {
        file_spec: 1.2,
        file_creator: "popup",
        file_title: title,
        file_classes: ["singleModel"],
        frame_title: "crease pattern",
        frame_classes: ["creasePattern"],
        frame_attributes: ["2D", "manifold", "orientable", cuts],
        frame_unit: "mm",
        vertices_coords: &g.coords,
        edges_vertices: &g.edges,
        edges_faces: EdgesFaces(&g.edges_faces),
        edges_assignment: Assignments(&g.assignment),
        edges_fold_angle: FoldAngles(&g.assignment),
        faces_vertices: &g.faces,
        file_frames: [FoldedFrame {
            frame_title: "folded at 90°",
            frame_classes: ["foldedForm"],
            frame_attributes: ["3D", "manifold", "orientable", cuts],
            frame_parent: 0,
            frame_inherit: true,
            vertices_coords: &g.coords3d,
        }],
        model_to_folded,
        model_to_folded_units: model_to_folded.map(|_| Units {
            from: "model file coordinates (x, y, z, 1), in the file's units (metres for glTF)",
            to: "the foldedForm frame, mm",
            convention: "row-major; folded = M · model",
        }),
        message,
    };
    let mut out = Vec::with_capacity(fold_len(g, title) + 1);
    if serde_json::to_writer(&mut out, &file).is_err() {
        return String::from("{}\n");
    }
    out.push(b'\n');
    // serde_json writes UTF-8 only.
    String::from_utf8(out).unwrap_or_else(|_| String::from("{}\n"))
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests;
