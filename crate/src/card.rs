//! The one representation (DESIGN §2): a depth q for every base face (i, m) of the layout.
//!
//! Column i covers x ∈ [i, i+1]; row m covers s = y − z ∈ [m, m+1]. Rows m ≥ 0 are ground rows,
//! rows m < 0 backdrop rows. The candidates H(i, m) of a base face (paper §5.2, Fig. 6) are the
//! bottom faces (q = 2k) and front faces (q = 2k + 1) of the diagonal cells (i, m + k, k).
//! All lengths here are in cells (h = 1).

/// A hash map for keys of a few small integers (grid positions, path keys): a multiplicative
/// hash, where the standard SipHash costs more than the lookup; nothing here needs resistance
/// to chosen keys.
pub type FastMap<K, V> = std::collections::HashMap<K, V, std::hash::BuildHasherDefault<KeyHasher>>;

/// The hasher of [`FastMap`].
#[derive(Debug, Default)]
pub struct KeyHasher(u64);

impl std::hash::Hasher for KeyHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u32(b as u32);
        }
    }
    #[inline]
    fn write_u32(&mut self, v: u32) {
        self.0 = (self.0.rotate_left(5) ^ v as u64).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    #[inline]
    fn write_i32(&mut self, v: i32) {
        self.write_u32(v as u32);
    }
    #[inline]
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    #[inline]
    fn write_usize(&mut self, v: usize) {
        self.write_u64(v as u64);
    }
    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
}

/// Orientation of a face or patch: parallel to the ground or to the backdrop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Orientation {
    /// Parallel to the ground (normal +Z): q even.
    Horizontal,
    /// Parallel to the backdrop (normal +Y): q odd.
    Vertical,
}

/// The kind of a crease (a fold line) between two joined faces of different orientation,
/// seen from the pop-up side of the sheet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "camelCase")]
pub enum CreaseKind {
    Mountain,
    Valley,
}

/// What separates two neighbouring base faces on the layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EdgeKind {
    /// Coplanar and joined: the same patch, nothing drawn.
    Flat,
    /// Joined at a crease: a mountain or valley fold.
    Crease(CreaseKind),
    /// Not joined in 3D: a cut line.
    Cut,
}

#[inline]
pub fn orientation(q: i32) -> Orientation {
    if q.rem_euclid(2) == 0 {
        Orientation::Horizontal
    } else {
        Orientation::Vertical
    }
}

/// Level of a face's back edge (at s = m): ⌈q/2⌉.
#[inline]
pub fn back_level(q: i32) -> i32 {
    q.div_euclid(2) + q.rem_euclid(2)
}

/// Level of a face's front edge (at s = m + 1): ⌊q/2⌋.
#[inline]
pub fn front_level(q: i32) -> i32 {
    q.div_euclid(2)
}

/// The smallest candidate depth of row m: the ground (0) or the backdrop face (−2m − 1).
#[inline]
pub fn q_min(m: i32) -> i32 {
    if m >= 0 {
        0
    } else {
        -2 * m - 1
    }
}

/// The plane a face lies in: (orientation, z for horizontal faces, y for vertical ones).
#[inline]
pub fn plane(m: i32, q: i32) -> (Orientation, i32) {
    match orientation(q) {
        Orientation::Horizontal => (Orientation::Horizontal, q / 2),
        Orientation::Vertical => (Orientation::Vertical, m + front_level(q) + 1),
    }
}

/// The edge between face q_back in row m and face q_front in row m + 1 of one column.
pub fn row_edge(q_back: i32, q_front: i32) -> EdgeKind {
    if q_back == HOLE || q_front == HOLE {
        return hole_edge(q_back, q_front);
    }
    if front_level(q_back) != back_level(q_front) {
        return EdgeKind::Cut;
    }
    match (orientation(q_back), orientation(q_front)) {
        (Orientation::Vertical, Orientation::Horizontal) => EdgeKind::Crease(CreaseKind::Valley),
        (Orientation::Horizontal, Orientation::Vertical) => EdgeKind::Crease(CreaseKind::Mountain),
        _ => EdgeKind::Flat,
    }
}

/// The edge between faces in neighbouring columns of one row.
#[inline]
pub fn column_edge(q_left: i32, q_right: i32) -> EdgeKind {
    if q_left == HOLE || q_right == HOLE {
        return hole_edge(q_left, q_right);
    }
    if q_left == q_right {
        EdgeKind::Flat
    } else {
        EdgeKind::Cut
    }
}

/// Lifts a layout point (x, s) onto the plane of face q in row m: its position on the card
/// opened to 90°, in cells (Prop. 1: the layout is the projection along (0, 1, 1)).
#[inline]
pub fn lift(m: i32, q: i32, x: f64, s: f64) -> [f64; 3] {
    match plane(m, q) {
        (Orientation::Horizontal, z) => [x, s + z as f64, z as f64],
        (Orientation::Vertical, y) => [x, y as f64, y as f64 - s],
    }
}

/// Size of the voxel grid: nx columns along X, ny cells deep (Y), nz cells high (Z).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct GridDims {
    pub nx: usize,
    pub ny: usize,
    pub nz: usize,
}

impl GridDims {
    /// Layout rows run from −nz (top of the backdrop) to ny − 1 (front of the ground).
    #[inline]
    pub fn m_min(&self) -> i32 {
        -(self.nz as i32)
    }
    #[inline]
    pub fn m_end(&self) -> i32 {
        self.ny as i32
    }
    #[inline]
    pub fn rows(&self) -> usize {
        self.ny + self.nz
    }
    /// The largest candidate depth of row m inside the grid.
    pub fn q_max(&self, m: i32) -> i32 {
        let k_lo = (-m).max(0);
        let k_hi = (self.nz as i32 - 1).min(self.ny as i32 - 1 - m);
        if k_hi < k_lo {
            q_min(m)
        } else {
            2 * k_hi + 1
        }
    }
}

/// A depth per base face: the whole state of a card (S0, S, or anything between).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Depths {
    pub dims: GridDims,
    q: Vec<i32>,
}

/// Marks a base face with no face chosen yet (during region growing).
pub const UNSET: i32 = i32::MIN;

/// Marks a base face cut out of the sheet by an edit (paper §6, Fig. 13): no paper there.
pub const HOLE: i32 = i32::MAX;

/// Paper next to a hole is cut free of it; inside a hole there is nothing to draw.
#[inline]
fn hole_edge(a: i32, b: i32) -> EdgeKind {
    if a == b {
        EdgeKind::Flat
    } else {
        EdgeKind::Cut
    }
}

impl Depths {
    pub fn new(dims: GridDims, fill: i32) -> Self {
        Depths { dims, q: vec![fill; dims.nx * dims.rows()] }
    }
    #[inline]
    pub fn cols(&self) -> usize {
        self.dims.nx
    }
    #[inline]
    fn idx(&self, i: usize, m: i32) -> usize {
        i * self.dims.rows() + (m - self.dims.m_min()) as usize
    }
    #[inline]
    pub fn get(&self, i: usize, m: i32) -> i32 {
        self.q[self.idx(i, m)]
    }
    #[inline]
    pub fn set(&mut self, i: usize, m: i32, q: i32) {
        let k = self.idx(i, m);
        self.q[k] = q;
    }
    /// All rows of the layout, back to front.
    pub fn rows(&self) -> std::ops::Range<i32> {
        self.dims.m_min()..self.dims.m_end()
    }
    /// The depths of one column, back to front.
    pub fn column(&self, i: usize) -> &[i32] {
        let r = self.dims.rows();
        &self.q[i * r..(i + 1) * r]
    }
}

/// Patch of every base face (index `i * rows + (m − m_min)`), numbered in that order: the
/// maximal sets of faces joined by flat edges (DESIGN §2). Returns the ids and their count.
///
/// Each column first falls into runs of faces joined by flat row edges (one comparison a
/// face); the runs, far fewer than the faces on a building, are then joined across columns
/// by union–find, once for each change of the pair of runs along the column edge.
pub fn patch_ids(s: &Depths) -> (Vec<u32>, usize) {
    let d = s.dims;
    let rows = d.rows();
    // ids[k]: the run of face k for now; starts[r]: run r's first face.
    let mut ids = vec![0u32; d.nx * rows];
    let mut starts: Vec<u32> = Vec::new();
    for i in 0..d.nx {
        let col = s.column(i);
        for t in 0..rows {
            if t == 0 || row_edge(col[t - 1], col[t]) != EdgeKind::Flat {
                starts.push((i * rows + t) as u32);
            }
            ids[i * rows + t] = (starts.len() - 1) as u32;
        }
    }
    let mut uf: Vec<u32> = (0..starts.len() as u32).collect();
    fn find(uf: &mut [u32], mut x: usize) -> usize {
        while uf[x] as usize != x {
            let p = uf[x] as usize;
            uf[x] = uf[p];
            x = p;
        }
        x
    }
    for i in 0..d.nx.saturating_sub(1) {
        let (a, b) = (s.column(i), s.column(i + 1));
        let mut last = (u32::MAX, u32::MAX);
        for t in 0..rows {
            if column_edge(a[t], b[t]) == EdgeKind::Flat {
                let pair = (ids[i * rows + t], ids[(i + 1) * rows + t]);
                if pair != last {
                    last = pair;
                    let (ra, rb) = (find(&mut uf, pair.0 as usize), find(&mut uf, pair.1 as usize));
                    if ra != rb {
                        uf[ra.max(rb)] = ra.min(rb) as u32;
                    }
                }
            }
        }
    }
    // Runs come in face order and hold consecutive faces, so numbering the roots as the runs
    // come numbers the patches in face order.
    let mut label = vec![u32::MAX; starts.len()];
    let mut count = 0;
    for r in 0..starts.len() {
        let root = find(&mut uf, r);
        if label[root] == u32::MAX {
            label[root] = count;
            count += 1;
        }
        let end = starts.get(r + 1).map_or(ids.len(), |&e| e as usize);
        ids[starts[r] as usize..end].fill(label[root]);
    }
    (ids, count as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_match_design_section_2() {
        // Bottom face of cell (i, m + k, k): back edge y = m + k, z = k.
        assert_eq!((back_level(4), front_level(4)), (2, 2));
        // Front face q = 2k + 1 spans z ∈ [k, k + 1]: back (top) edge at level k + 1.
        assert_eq!((back_level(5), front_level(5)), (3, 2));
        assert_eq!(q_min(3), 0);
        assert_eq!(q_min(-1), 1);
        assert_eq!(q_min(-4), 7);
    }

    #[test]
    fn central_fold_is_a_valley_and_box_top_front_a_mountain() {
        // Backdrop in row −1 (q = 1) then ground in row 0 (q = 0).
        assert_eq!(row_edge(1, 0), EdgeKind::Crease(CreaseKind::Valley));
        // Top of a box (q = 4, level 2) then its front face (q = 3, back level 2).
        assert_eq!(row_edge(4, 3), EdgeKind::Crease(CreaseKind::Mountain));
        assert_eq!(row_edge(4, 4), EdgeKind::Flat);
        assert_eq!(row_edge(5, 3), EdgeKind::Flat);
        assert_eq!(row_edge(4, 0), EdgeKind::Cut);
    }

    #[test]
    fn lift_projects_back_onto_the_layout() {
        for (m, q) in [(-3, 5), (-3, 8), (2, 0), (2, 7), (0, 3)] {
            let p = lift(m, q, 1.5, m as f64 + 0.25);
            assert!((p[1] - p[2] - (m as f64 + 0.25)).abs() < 1e-12);
            assert!(p[1] >= 0.0 && p[2] >= 0.0, "{m} {q} {p:?}");
        }
    }

    /// Patches by union–find over faces, one union per flat edge: what `patch_ids` computes.
    fn patch_ids_face_by_face(s: &Depths) -> (Vec<u32>, usize) {
        let d = s.dims;
        let rows = d.rows();
        let mut uf: Vec<usize> = (0..d.nx * rows).collect();
        fn find(uf: &mut [usize], x: usize) -> usize {
            if uf[x] != x {
                let r = find(uf, uf[x]);
                uf[x] = r;
            }
            uf[x]
        }
        for i in 0..d.nx {
            for t in 0..rows {
                let k = i * rows + t;
                let q = s.column(i)[t];
                let join = |uf: &mut Vec<usize>, o: usize| {
                    let (a, b) = (find(uf, k), find(uf, o));
                    uf[a.max(b)] = a.min(b);
                };
                if t + 1 < rows && row_edge(q, s.column(i)[t + 1]) == EdgeKind::Flat {
                    join(&mut uf, k + 1);
                }
                if i + 1 < d.nx && column_edge(q, s.column(i + 1)[t]) == EdgeKind::Flat {
                    join(&mut uf, k + rows);
                }
            }
        }
        let (mut label, mut count) = (vec![u32::MAX; uf.len()], 0);
        let ids = (0..uf.len())
            .map(|k| {
                let r = find(&mut uf, k);
                if label[r] == u32::MAX {
                    label[r] = count;
                    count += 1;
                }
                label[r]
            })
            .collect();
        (ids, count as usize)
    }

    #[test]
    fn patches_by_runs_are_the_patches_face_by_face() {
        let mut rng = crate::test_util::Lcg(3);
        let mut r = |n: u64| rng.below(n);
        for trial in 0..200 {
            let d =
                GridDims { nx: 1 + r(9) as usize, ny: 1 + r(7) as usize, nz: 1 + r(7) as usize };
            let mut s = Depths::new(d, 0);
            // Few depths, so that flat edges (and holes) are common.
            let choices = [0, 1, 2, 3, 4, HOLE];
            for i in 0..d.nx {
                for m in s.rows() {
                    let q = choices[r(choices.len() as u64) as usize];
                    s.set(i, m, if q == HOLE { q } else { q.min(d.q_max(m)).max(q_min(m)) });
                }
            }
            assert_eq!(patch_ids(&s), patch_ids_face_by_face(&s), "trial {trial}: {s:?}");
        }
        let o = crate::Options { resolution: 48, ..Default::default() };
        for mesh in [crate::sample::deep_building(), crate::sample::colonnade(6)] {
            let card = crate::pipeline::generate_mesh(&mesh, &o, &mut |_, _| {}).unwrap();
            assert!(crate::verify::verify(&card.layout).ok);
            let s = card.realized;
            let got = patch_ids(&s);
            assert!(got.1 > 3);
            assert_eq!(got, patch_ids_face_by_face(&s));
        }
    }

    #[test]
    fn q_max_stays_inside_the_grid() {
        let d = GridDims { nx: 4, ny: 5, nz: 3 };
        assert_eq!(d.q_max(0), 5); // cells (0,0),(1,1),(2,2): k ≤ 2
        assert_eq!(d.q_max(4), 1); // only cell (4, 0)
        assert_eq!(d.q_max(-3), 5); // backdrop face q=5 only
        assert_eq!(d.q_max(-2), 5); // cell (0, 2): q = 4, 5
    }
}
