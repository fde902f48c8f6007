//! The planar layout (DESIGN §3.6): one face per base face with its refined corners, patch
//! polygons, cut lines, mountain and valley folds, and the frame that places it on the sheet.

use crate::card::{
    lift, patch_ids, plane, row_edge, CreaseKind, Depths, EdgeKind, FastMap, GridDims, Orientation,
    HOLE,
};
pub use crate::lattice::Vertices;
use crate::lattice::{cut_graph, CutGraph};
use serde::Serialize;

/// One base face of the layout and the card face that covers it.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Face {
    /// Column i (x ∈ [i, i+1]).
    pub col: u32,
    /// Row m (s ∈ [m, m+1]); negative rows are on the backdrop.
    pub row: i32,
    /// Depth q of the chosen candidate (DESIGN §2).
    pub q: i32,
    /// Index into [`Layout::patches`]; `u32::MAX` for a base face cut out by an edit
    /// (`q == card::HOLE`: no paper, no 3D corners).
    pub patch: u32,
    /// Corners on the layout, in cells, after refinement: back-left (i, m), back-right (i+1, m),
    /// front-right (i+1, m+1), front-left (i, m+1), each moved within its safe zone.
    pub corners: [[f64; 2]; 4],
    /// The same corners on the card opened to 90°, in cells (x, y, z).
    pub corners3d: [[f64; 3]; 4],
}

/// A maximal set of coplanar faces joined through shared edges.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Patch {
    pub orientation: Orientation,
    /// z of a horizontal patch, y of a vertical one, in cells.
    pub plane: i32,
    /// Indices into [`Layout::faces`].
    pub faces: Vec<u32>,
}

/// Where the layout sits on the sheet: a layout point p (cells) lands at
/// `origin_mm + p · mm_per_cell` (x to the right, s downwards: backdrop above the central fold).
#[derive(Debug, Clone, Copy, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SheetFrame {
    pub width_mm: f64,
    pub height_mm: f64,
    pub mm_per_cell: f64,
    pub origin_mm: [f64; 2],
}

impl SheetFrame {
    #[inline]
    pub fn to_mm(&self, p: [f64; 2]) -> [f64; 2] {
        [self.origin_mm[0] + p[0] * self.mm_per_cell, self.origin_mm[1] + p[1] * self.mm_per_cell]
    }
    /// The layout point (cells) at sheet position `p` (mm).
    #[inline]
    pub fn to_cells(&self, p: [f64; 2]) -> [f64; 2] {
        [
            (p[0] - self.origin_mm[0]) / self.mm_per_cell,
            (p[1] - self.origin_mm[1]) / self.mm_per_cell,
        ]
    }
}

/// The finished layout of a card.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Layout {
    pub dims: GridDims,
    /// One face per base face, column-major: index `i * rows + (m − m_min)`.
    pub faces: Vec<Face>,
    pub patches: Vec<Patch>,
    /// Index of the ground and backdrop patches in `patches`.
    pub ground: u32,
    pub backdrop: u32,
    /// Cut lines as polylines (cells).
    pub cuts: Vec<Vec<[f64; 2]>>,
    /// Mountain folds as straight segments (cells), merged along each fold line.
    pub mountains: Vec<[[f64; 2]; 2]>,
    /// Valley folds, the central fold among them.
    pub valleys: Vec<[[f64; 2]; 2]>,
    pub sheet: SheetFrame,
    /// The message on the card (DESIGN §6.2), placed after the card is verified.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<crate::message::Message>,
}

impl Layout {
    /// The face covering base face (i, m).
    #[inline]
    pub fn face(&self, i: usize, m: i32) -> &Face {
        &self.faces[i * self.dims.rows() + (m - self.dims.m_min()) as usize]
    }
    /// Where the layout puts lattice vertex (i, m) (i ≤ nx, m_min ≤ m ≤ m_end): a corner of
    /// the face at (i, m), or of its neighbour where (i, m) is on the far border.
    #[inline]
    pub fn vertex(&self, i: usize, m: i32) -> [f64; 2] {
        let d = self.dims;
        let (fi, fm) = (i.min(d.nx - 1), m.min(d.m_end() - 1));
        let corner = match (i > fi, m > fm) {
            (false, false) => 0,
            (true, false) => 1,
            (true, true) => 2,
            (false, true) => 3,
        };
        self.face(fi, fm).corners[corner]
    }
    /// The boundary loops of patch `p` on the layout (outer boundary first, then holes), in
    /// cells, straight runs merged; empty for a patch that is not there.
    pub fn outline(&self, p: usize) -> Vec<Vec<[f64; 2]>> {
        match self.patches.get(p) {
            Some(patch) if !patch.faces.is_empty() => outline(self, &patch.faces),
            _ => Vec::new(),
        }
    }
    /// The layout rectangle, in cells: x ∈ [0, nx], s ∈ [m_min, m_end].
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        ([0.0, self.dims.m_min() as f64], [self.dims.nx as f64, self.dims.m_end() as f64])
    }
}

/// Builds the layout of card `s` with refined vertex positions `v`, on a sheet of the given
/// size and margin (the card is scaled to fit and centred). The patches' outlines, which only
/// a drawing of the card reads, are traced on demand ([`Layout::outline`]): they were 40 % of
/// a build (20 ms of 50 on the deep building at N = 512), and the pipeline builds a layout for
/// every card it checks.
pub fn build(s: &Depths, v: &Vertices, sheet_mm: [f64; 2], margin_mm: f64) -> Layout {
    build_on(s, v, &cut_graph(s, v), sheet_mm, margin_mm)
}

/// [`build`] with the cut graph of `s` made already (`refine::place_with_graph`).
pub(crate) fn build_on(
    s: &Depths,
    v: &Vertices,
    g: &CutGraph,
    sheet_mm: [f64; 2],
    margin_mm: f64,
) -> Layout {
    let d = s.dims;
    let rows = d.rows();
    // Patches: faces joined by flat edges, numbered in face order.
    let (ids, count) = patch_ids(s);
    let mut renumber = vec![u32::MAX; count];
    let mut patches: Vec<Patch> = Vec::with_capacity(count);
    // Faces, with their corners lifted onto their planes (Prop. 1), in one pass with their
    // patches (the faces are 176 bytes each: one pass over them, not two).
    let mut faces = Vec::with_capacity(d.nx * rows);
    for i in 0..d.nx {
        for m in s.rows() {
            let k = faces.len();
            let q = s.get(i, m);
            let corners = [v.get(i, m), v.get(i + 1, m), v.get(i + 1, m + 1), v.get(i, m + 1)];
            if q == HOLE {
                let corners3d = [[f64::NAN; 3]; 4];
                faces.push(Face { col: i as u32, row: m, q, patch: u32::MAX, corners, corners3d });
                continue;
            }
            let id = ids[k] as usize;
            if renumber[id] == u32::MAX {
                renumber[id] = patches.len() as u32;
                let (orientation, plane) = plane(m, q);
                patches.push(Patch { orientation, plane, faces: Vec::new() });
            }
            let patch = renumber[id];
            patches[patch as usize].faces.push(k as u32);
            let corners3d = corners.map(|c| lift(m, q, c[0], c[1]));
            faces.push(Face { col: i as u32, row: m, q, patch, corners, corners3d });
        }
    }
    let fi = |i: usize, m: i32| i * rows + (m - d.m_min()) as usize;
    let ground = faces[fi(0, d.m_end() - 1)].patch;
    let backdrop = faces[fi(0, d.m_min())].patch;
    // Cut lines: chains of cut edges, broken where cuts meet or end.
    let cuts = chain_cuts(g, v);
    // Folds: maximal runs of one kind along each layout line s = m.
    let (mut mountains, mut valleys) = (Vec::new(), Vec::new());
    fold_runs(s, |f, m, start, end| {
        let seg = [v.get(start, m), v.get(end, m)];
        match f {
            CreaseKind::Mountain => mountains.push(seg),
            CreaseKind::Valley => valleys.push(seg),
        }
    });
    let sheet = sheet_frame(d, sheet_mm, margin_mm);
    Layout {
        dims: d,
        faces,
        patches,
        ground,
        backdrop,
        cuts,
        mountains,
        valleys,
        sheet,
        message: None,
    }
}

/// Where a layout of these dimensions sits on the sheet: scaled to fit inside the margin,
/// centred.
pub fn sheet_frame(d: GridDims, sheet_mm: [f64; 2], margin_mm: f64) -> SheetFrame {
    let (w, h) = (d.nx as f64, d.rows() as f64);
    let mm_per_cell = mm_per_cell(d, sheet_mm, margin_mm);
    let origin_mm = [
        (sheet_mm[0] - w * mm_per_cell) / 2.0,
        (sheet_mm[1] - h * mm_per_cell) / 2.0 - d.m_min() as f64 * mm_per_cell,
    ];
    SheetFrame { width_mm: sheet_mm[0], height_mm: sheet_mm[1], mm_per_cell, origin_mm }
}

/// The scale that fits a layout of these dimensions into the sheet inside the margin.
pub fn mm_per_cell(d: GridDims, sheet_mm: [f64; 2], margin_mm: f64) -> f64 {
    ((sheet_mm[0] - 2.0 * margin_mm) / d.nx as f64)
        .min((sheet_mm[1] - 2.0 * margin_mm) / d.rows() as f64)
}

/// Boundary loops of a patch, outer first, as refined positions with straight runs merged.
fn outline(l: &Layout, members: &[u32]) -> Vec<Vec<[f64; 2]>> {
    let (faces, d) = (&l.faces, l.dims);
    let rows = d.rows();
    let patch = faces[members[0] as usize].patch;
    let in_patch = |i: i64, m: i64| {
        i >= 0
            && (i as usize) < d.nx
            && m >= d.m_min() as i64
            && m < d.m_end() as i64
            && faces[i as usize * rows + (m - d.m_min() as i64) as usize].patch == patch
    };
    // Directed boundary edges, counter-clockwise around each face in (x, s): from each
    // lattice vertex at most four (one per face around it), kept as a stack.
    #[derive(Default, Clone, Copy)]
    struct Out {
        n: u8,
        to: [(usize, i32); 4],
    }
    impl Out {
        fn pop(&mut self) -> Option<(usize, i32)> {
            self.n = self.n.checked_sub(1)?;
            Some(self.to[self.n as usize])
        }
    }
    let mut next: FastMap<(usize, i32), Out> = FastMap::default();
    for &k in members {
        let f = &faces[k as usize];
        let (i, m) = (f.col as usize, f.row);
        let (ii, mm) = (i as i64, m as i64);
        let c = [(i, m), (i + 1, m), (i + 1, m + 1), (i, m + 1)];
        let across = [(ii, mm - 1), (ii + 1, mm), (ii, mm + 1), (ii - 1, mm)];
        for e in 0..4 {
            if !in_patch(across[e].0, across[e].1) {
                let out = next.entry(c[e]).or_default();
                out.to[out.n as usize] = c[(e + 1) % 4];
                out.n += 1;
            }
        }
    }
    let mut starts: Vec<(usize, i32)> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut loops = Vec::new();
    for s0 in starts {
        while let Some(first) = next.get_mut(&s0).and_then(Out::pop) {
            let mut ring = vec![s0];
            let mut cur = first;
            while cur != s0 {
                ring.push(cur);
                match next.get_mut(&cur).and_then(Out::pop) {
                    Some(n) => cur = n,
                    None => break,
                }
            }
            let pts: Vec<[f64; 2]> = ring.iter().map(|&(i, m)| l.vertex(i, m)).collect();
            loops.push(simplify(pts));
        }
    }
    loops.sort_by(|a, b| area(b).abs().total_cmp(&area(a).abs()));
    loops
}

/// Drops vertices that lie on the straight line through their neighbours.
fn simplify(pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let n = pts.len();
    if n < 4 {
        return pts;
    }
    let keep: Vec<[f64; 2]> = (0..n)
        .filter(|&k| {
            let (a, b, c) = (pts[(k + n - 1) % n], pts[k], pts[(k + 1) % n]);
            ((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])).abs() > 1e-12
        })
        .map(|k| pts[k])
        .collect();
    if keep.len() >= 3 {
        keep
    } else {
        pts
    }
}

fn area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    (0..n).map(|k| p[k][0] * p[(k + 1) % n][1] - p[(k + 1) % n][0] * p[k][1]).sum::<f64>() / 2.0
}

/// Chains the cut graph into polylines: from every vertex where cuts end or meet, then the
/// closed loops that remain.
fn chain_cuts(g: &CutGraph, v: &Vertices) -> Vec<Vec<[f64; 2]>> {
    type Used = FastMap<(u32, u32), ()>;
    let mut used = Used::default();
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let mut lines = Vec::new();
    let walk = |start: usize, first: u32, used: &mut Used| {
        let mut line = vec![v.pos[start]];
        let (mut prev, mut cur) = (start as u32, first);
        used.insert(key(prev, cur), ());
        loop {
            line.push(v.pos[cur as usize]);
            if g.deg[cur as usize] != 2 {
                break;
            }
            let [a, b, ..] = g.nbr[cur as usize];
            let nxt = if a == prev { b } else { a };
            if used.insert(key(cur, nxt), ()).is_some() {
                break;
            }
            prev = cur;
            cur = nxt;
        }
        line
    };
    let order: Vec<usize> = (0..g.deg.len()).filter(|&k| g.deg[k] > 0).collect();
    for pass in 0..2 {
        for &k in &order {
            if pass == 0 && g.deg[k] == 2 {
                continue;
            }
            for e in 0..g.deg[k] as usize {
                let n = g.nbr[k][e];
                if !used.contains_key(&key(k as u32, n)) {
                    lines.push(walk(k, n, &mut used));
                }
            }
        }
    }
    lines
}

/// Each fold of card `s`: a maximal run of one crease kind along a layout line s = m, as
/// (kind, m, first column, one past the last).
fn fold_runs(s: &Depths, mut each: impl FnMut(CreaseKind, i32, usize, usize)) {
    let d = s.dims;
    for m in d.m_min() + 1..d.m_end() {
        let mut i = 0;
        while i < d.nx {
            let kind = row_edge(s.get(i, m - 1), s.get(i, m));
            if let EdgeKind::Crease(f) = kind {
                let start = i;
                while i < d.nx && row_edge(s.get(i, m - 1), s.get(i, m)) == kind {
                    i += 1;
                }
                each(f, m, start, i);
            } else {
                i += 1;
            }
        }
    }
}

/// The folds (mountains and valleys) the layout of card `s` has, counted on its depths alone
/// (the fold budget's measure, DESIGN §3.9).
pub fn fold_count(s: &Depths) -> usize {
    let mut n = 0;
    fold_runs(s, |_, _, _, _| n += 1);
    n
}

#[cfg(test)]
mod tests {

    #[test]
    fn folds_counted_on_the_depths_are_the_layouts() {
        for m in [crate::sample::temple(), crate::sample::stepped_pyramid(4)] {
            let o = crate::Options { resolution: 48, ..Default::default() };
            let c = crate::pipeline::generate_mesh(&m, &o, &mut |_, _| {}).unwrap();
            assert!(c.report.ok);
            let n = c.layout.mountains.len() + c.layout.valleys.len();
            assert!(n > 0);
            assert_eq!(fold_count(&c.realized), n);
        }
    }

    use super::*;
    use crate::card::q_min;

    fn box_card() -> Depths {
        let dims = GridDims { nx: 7, ny: 6, nz: 5 };
        let mut s = Depths::new(dims, 0);
        for i in 0..dims.nx {
            for m in s.rows() {
                s.set(i, m, q_min(m));
            }
        }
        // A box 3 high and 2 deep against the backdrop in columns 2..5.
        for i in 2..5 {
            for m in -3..-1 {
                s.set(i, m, 6);
            }
            for (m, q) in [(-1, 5), (0, 3), (1, 1)] {
                s.set(i, m, q);
            }
        }
        s
    }

    #[test]
    fn vertices_are_read_back_where_refinement_put_them() {
        let o = crate::Options { resolution: 40, ..Default::default() };
        let card = crate::pipeline::generate_mesh(&crate::sample::temple(), &o, &mut |_, _| {})
            .expect("the temple");
        let s = card.realized;
        let v = crate::refine::place(&s, o.cut_lines());
        let l = build(&s, &v, [210.0, 297.0], 10.0);
        let r = crate::verify::verify(&l);
        assert!(r.ok, "{:?}", r.problems);
        let moved = (0..=s.dims.nx)
            .flat_map(|i| (s.dims.m_min()..=s.dims.m_end()).map(move |m| (i, m)))
            .filter(|&(i, m)| {
                assert_eq!(l.vertex(i, m), v.get(i, m), "({i}, {m})");
                v.get(i, m) != [i as f64, m as f64]
            })
            .count();
        assert!(moved > 0);
        assert!(l.outline(l.patches.len()).is_empty());
    }

    #[test]
    fn a_box_card_has_its_patches_folds_and_cuts() {
        let s = box_card();
        let v = Vertices::lattice(s.dims);
        let l = build(&s, &v, [210.0, 297.0], 10.0);
        // Ground, backdrop, the box's top and front.
        assert_eq!(l.patches.len(), 4);
        assert_ne!(l.ground, l.backdrop);
        // Valleys: the central fold beside the box (two runs), the top's back edge, the
        // front's foot. Mountain: the top's front edge.
        assert_eq!(l.mountains.len(), 1);
        assert_eq!(l.valleys.len(), 4);
        // Two side cuts, one per side of the box.
        assert_eq!(l.cuts.len(), 2);
        for c in &l.cuts {
            assert_eq!(c.len(), 6, "{c:?}"); // from row −3 to row 2: five unit edges
        }
        // The ground has a notch where the box stands; its outline is one loop.
        let g = l.outline(l.ground as usize);
        assert_eq!(g.len(), 1);
        assert!((area(&g[0]).abs() - (7.0 * 6.0 - 3.0 * 2.0)).abs() < 1e-9);
        // Every 3D corner projects back onto its layout corner.
        for f in &l.faces {
            for (c, p) in f.corners.iter().zip(f.corners3d) {
                assert!((p[1] - p[2] - c[1]).abs() < 1e-12 && p[0] == c[0]);
            }
        }
        // The card fits the sheet inside the margin.
        let (lo, hi) = l.bounds();
        let (a, b) = (l.sheet.to_mm(lo), l.sheet.to_mm(hi));
        assert!(
            a[0] >= 10.0 - 1e-9
                && a[1] >= 10.0 - 1e-9
                && b[0] <= 200.0 + 1e-9
                && b[1] <= 287.0 + 1e-9
        );
    }
}
