//! The verifier (DESIGN §4): checks a finished card from its geometry alone.
//!
//! It reads only the sheet size (`layout.dims`), each face's layout corners and 3D corners, and
//! the claimed cut, mountain and valley lines. Which base face a face covers, its depth, the
//! patches, the ground and the backdrop are all recomputed here from coordinates, so a slip in
//! the generator's bookkeeping cannot hide a bad card. The checks, in order:
//!
//! 1. every face is planar and axis-aligned at an integer offset, its 3D corners project onto
//!    its layout corners along (0, 1, 1), its corners stay in their safe zones (paper §5.3) and
//!    faces meeting at a lattice vertex agree on its position;
//! 2. every base face is covered exactly once, by one of its candidates (Prop. 1);
//! 3. joins come from the snapped 3D geometry; patches, ground and backdrop are rebuilt and the
//!    outer ring of the sheet must be plain ground and backdrop (Def. 2);
//! 4. folds (with their kind) and cuts follow from the joins and must match the claimed lines;
//! 5. a patch ordering of Prop. 2 exists (a monotone fixpoint; rule 2 read per index, as the
//!    proposition states it, see `prop2_order`);
//! 6. the planar linkage in the YZ plane has no degree of freedom with ground and backdrop fixed
//!    (DESIGN §4, beyond the paper's sufficient condition).
//!
//! Lengths are in cells. The verifier never panics on a malformed layout: it reports.

use crate::layout::Layout;
use serde::Serialize;
use std::collections::VecDeque;

/// The verifier's findings. `ok` holds exactly when `problems` is empty.
#[derive(Debug, Clone, Serialize, Default)]
#[serde(rename_all = "camelCase")]
pub struct Report {
    /// No problem found.
    pub ok: bool,
    /// One line per problem, at most [`PER_CATEGORY`] of each kind, then a line saying how
    /// many more there were.
    pub problems: Vec<String>,
    /// All problems found, including those only counted.
    pub problem_count: usize,
    /// Faces in the layout.
    pub faces: usize,
    /// Base faces of the sheet rectangle: nx · (ny + nz).
    pub base_faces: usize,
    /// Base faces cut out of the sheet (edits).
    pub holes: usize,
    /// Patches recomputed from the geometry (ground and backdrop included).
    pub patches: usize,
    pub horizontal_patches: usize,
    pub vertical_patches: usize,
    /// Unit lattice edges that are folds (mountains + valleys).
    pub folds: usize,
    pub mountains: usize,
    pub valleys: usize,
    /// Unit lattice edges that are cuts.
    pub cuts: usize,
    /// Distinct hinges: a pair of patches and a hinge line (y, z) between them.
    pub hinges: usize,
    /// Infinitesimal degrees of freedom of the card with ground and backdrop fixed (check 6).
    pub degrees_of_freedom: usize,
    /// Patches that move in that case (at most [`NAME_CAP`] named).
    pub loose_patches: Vec<String>,
    /// Patches that no ordering of Prop. 2 places (at most [`NAME_CAP`] named).
    pub order_failures: Vec<String>,
}

/// Problem lines kept per category; the rest are counted.
pub const PER_CATEGORY: usize = 20;
/// Patch names kept in `loose_patches` and `order_failures`.
pub const NAME_CAP: usize = 100;

/// Geometric tolerance for coordinates (cells).
const TOL: f64 = 1e-9;
/// Tolerance between a claimed line's vertex and the faces' position of that vertex.
const CLAIM_TOL: f64 = 1e-6;
/// Largest sheet (in base faces) the verifier allocates for.
const MAX_CELLS: usize = 1 << 27;
/// Largest |plane offset| accepted, so that integer arithmetic cannot overflow.
const MAX_PLANE: f64 = (1u64 << 24) as f64;
const NONE: u32 = u32::MAX;

const CORNER_NAMES: [&str; 4] = ["back-left", "back-right", "front-right", "front-left"];
const CORNER_OFFSETS: [(i64, i64); 4] = [(0, 0), (1, 0), (1, 1), (0, 1)];

// ---------------------------------------------------------------------------------------------
// Problems

#[derive(Clone, Copy)]
enum Cat {
    Sheet,
    Face,
    Vertex,
    Coverage,
    Ring,
    Claim,
    Unclaimed,
    Order,
    Dof,
}

const CAT_NAMES: [&str; 9] = [
    "sheet",
    "face",
    "vertex",
    "coverage",
    "outer-ring",
    "claimed-line",
    "undrawn-line",
    "ordering",
    "degree-of-freedom",
];

#[derive(Default)]
struct Problems {
    lines: Vec<String>,
    counts: [usize; 9],
}

impl Problems {
    fn add(&mut self, cat: Cat, msg: impl FnOnce() -> String) {
        let n = &mut self.counts[cat as usize];
        *n += 1;
        if *n <= PER_CATEGORY {
            self.lines.push(msg());
        }
    }
    fn finish(mut self, report: &mut Report) {
        for (k, &n) in self.counts.iter().enumerate() {
            if n > PER_CATEGORY {
                self.lines.push(format!(
                    "... and {} more {} problems",
                    n - PER_CATEGORY,
                    CAT_NAMES[k]
                ));
            }
        }
        report.problem_count = self.counts.iter().sum();
        report.ok = report.problem_count == 0;
        report.problems = self.lines;
    }
}

// ---------------------------------------------------------------------------------------------
// Planes and the sheet lattice

/// Orientation codes per cell: no usable face, horizontal (z = c), vertical (y = c).
const K_NONE: u8 = 0;
const K_H: u8 = 1;
const K_V: u8 = 2;

/// The plane of a snapped face.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Plane {
    kind: u8,
    c: i64,
}

impl Plane {
    /// The (y, z) of the lattice line at layout coordinate s, lifted onto this plane.
    #[inline]
    fn yz(self, s: i64) -> (i64, i64) {
        if self.kind == K_H {
            (s + self.c, self.c)
        } else {
            (self.c, self.c - s)
        }
    }
    /// Twice the (y, z) of the line at layout coordinate s2 / 2.
    #[inline]
    fn yz2(self, s2: i64) -> (i64, i64) {
        if self.kind == K_H {
            (s2 + 2 * self.c, 2 * self.c)
        } else {
            (2 * self.c, 2 * self.c - s2)
        }
    }
    fn describe(self) -> String {
        if self.kind == K_H {
            format!("horizontal plane z = {}", self.c)
        } else {
            format!("vertical plane y = {}", self.c)
        }
    }
}

/// Edge classes on the lattice.
const E_BORDER: u8 = 0;
const E_MISSING: u8 = 1;
const E_FLAT: u8 = 2;
const E_MOUNTAIN: u8 = 3;
const E_VALLEY: u8 = 4;
const E_CUT: u8 = 5;
/// Claim bits on the lattice.
const C_CUT: u8 = 1;
const C_MOUNTAIN: u8 = 2;
const C_VALLEY: u8 = 4;

/// The sheet rectangle: columns 0..nx, rows m_min..m_end, and its lattice of vertices and edges.
struct Sheet {
    nx: usize,
    rows: usize,
    m_min: i64,
    m_end: i64,
}

impl Sheet {
    fn new(layout: &Layout, pr: &mut Problems) -> Option<Sheet> {
        let d = layout.dims;
        if d.nx == 0 || d.ny == 0 || d.nz == 0 {
            pr.add(Cat::Sheet, || {
                format!(
                    "the sheet is empty (nx = {}, ny = {}, nz = {}): a card needs columns, a ground \
                     half and a backdrop half",
                    d.nx, d.ny, d.nz
                )
            });
            return None;
        }
        let cells = d.ny.checked_add(d.nz).and_then(|r| r.checked_mul(d.nx));
        match cells {
            Some(c) if c <= MAX_CELLS => Some(Sheet {
                nx: d.nx,
                rows: d.ny + d.nz,
                m_min: -(d.nz as i64),
                m_end: d.ny as i64,
            }),
            _ => {
                pr.add(Cat::Sheet, || {
                    format!(
                        "the sheet ({} × ({} + {}) base faces) is too large to verify",
                        d.nx, d.ny, d.nz
                    )
                });
                None
            }
        }
    }
    #[inline]
    fn cells(&self) -> usize {
        self.nx * self.rows
    }
    #[inline]
    fn cell(&self, i: i64, m: i64) -> usize {
        i as usize * self.rows + (m - self.m_min) as usize
    }
    #[inline]
    fn cell_coords(&self, c: usize) -> (i64, i64) {
        ((c / self.rows) as i64, (c % self.rows) as i64 + self.m_min)
    }
    #[inline]
    fn vertices(&self) -> usize {
        (self.nx + 1) * (self.rows + 1)
    }
    #[inline]
    fn vertex(&self, i: i64, m: i64) -> usize {
        i as usize * (self.rows + 1) + (m - self.m_min) as usize
    }
    /// Index of the row-line edge from vertex (i, m) to (i + 1, m).
    #[inline]
    fn hedge(&self, i: i64, m: i64) -> usize {
        self.vertex(i, m)
    }
    fn hedges(&self) -> usize {
        self.nx * (self.rows + 1)
    }
    /// Index of the column-line edge from vertex (i, m) to (i, m + 1).
    #[inline]
    fn vedge(&self, i: i64, m: i64) -> usize {
        self.cell(i, m)
    }
    fn vedges(&self) -> usize {
        (self.nx + 1) * self.rows
    }
    /// The lattice vertex nearest to a layout point, if the point is finite and on the sheet.
    fn snap(&self, p: [f64; 2]) -> Option<(i64, i64)> {
        if !p[0].is_finite() || !p[1].is_finite() {
            return None;
        }
        let (i, m) = (p[0].round(), p[1].round());
        if i < 0.0 || i > self.nx as f64 || m < self.m_min as f64 || m > self.m_end as f64 {
            return None;
        }
        Some((i as i64, m as i64))
    }
}

fn hedge_name(i: i64, m: i64) -> String {
    format!(
        "row line s = {m}, x ∈ [{i}, {}] (between base faces col {i}, rows {} and {m})",
        i + 1,
        m - 1
    )
}

fn vedge_name(i: i64, m: i64) -> String {
    format!(
        "column line x = {i}, s ∈ [{m}, {}] (between base faces cols {} and {i}, row {m})",
        m + 1,
        i - 1
    )
}

fn fmt_pt(p: [f64; 2]) -> String {
    format!("({}, {})", p[0], p[1])
}

// ---------------------------------------------------------------------------------------------
// Check 1 and 2: faces, vertices, coverage

/// What the faces say, per base face (cell) and per lattice vertex.
struct Cells {
    /// Index of the first face covering the cell, or NONE.
    face: Vec<u32>,
    /// How many faces cover the cell (saturating).
    count: Vec<u8>,
    /// Orientation code and plane offset of the cell's face, K_NONE if unusable.
    kind: Vec<u8>,
    c: Vec<i32>,
    /// Refined position of each lattice vertex (NaN if no face gives it).
    vpos: Vec<[f64; 2]>,
    /// The cell is claimed cut out (an edit, paper §6): a face with no 3D corners at all.
    hole: Vec<bool>,
}

impl Cells {
    #[inline]
    fn plane(&self, cell: usize) -> Option<Plane> {
        match self.kind[cell] {
            K_NONE => None,
            k => Some(Plane { kind: k, c: self.c[cell] as i64 }),
        }
    }
}

/// The plane z = c or y = c holding four 3D corners, at an integer c.
fn face_plane(c3: &[[f64; 3]; 4]) -> Result<Plane, String> {
    if c3.iter().flatten().any(|v| !v.is_finite()) {
        return Err("a 3D corner is not finite".into());
    }
    let same = |k: usize| c3.iter().all(|p| (p[k] - c3[0][k]).abs() <= TOL);
    let (kind, v) = match (same(2), same(1)) {
        (true, false) => (K_H, c3[0][2]),
        (false, true) => (K_V, c3[0][1]),
        (true, true) => {
            return Err("the 3D corners are degenerate (all on one line along X)".into())
        }
        (false, false) => {
            return Err(format!(
                "the 3D corners {:?} do not lie in one plane z = const or y = const",
                c3
            ))
        }
    };
    let c = v.round();
    if (v - c).abs() > TOL {
        let name = if kind == K_H { "z" } else { "y" };
        return Err(format!("the face lies in the plane {name} = {v}, not at an integer offset"));
    }
    if c.abs() > MAX_PLANE {
        return Err(format!("the face's plane offset {c} is out of range"));
    }
    Ok(Plane { kind, c: c as i64 })
}

fn check_faces(layout: &Layout, sh: &Sheet, pr: &mut Problems) -> Cells {
    let n = sh.cells();
    let mut cells = Cells {
        face: vec![NONE; n],
        count: vec![0; n],
        kind: vec![K_NONE; n],
        c: vec![0; n],
        vpos: vec![[f64::NAN; 2]; sh.vertices()],
        hole: vec![false; n],
    };
    for (fi, f) in layout.faces.iter().enumerate() {
        let c2 = &f.corners;
        if c2.iter().flatten().any(|v| !v.is_finite()) {
            pr.add(Cat::Face, || format!("face #{fi}: a layout corner is not finite: {c2:?}"));
            continue;
        }
        let cx = c2.iter().map(|p| p[0]).sum::<f64>() / 4.0;
        let cs = c2.iter().map(|p| p[1]).sum::<f64>() / 4.0;
        let (fx, fs) = (cx.floor(), cs.floor());
        if fx < 0.0 || fx >= sh.nx as f64 || fs < sh.m_min as f64 || fs >= sh.m_end as f64 {
            pr.add(Cat::Face, || {
                format!("face #{fi} lies outside the sheet (its centre is at ({cx}, {cs}))")
            });
            continue;
        }
        let (i, m) = (fx as i64, fs as i64);
        let cell = sh.cell(i, m);
        // Safe zones (paper §5.3): each corner strictly within half a cell of its lattice vertex.
        for (k, p) in c2.iter().enumerate() {
            let (li, lm) = (i + CORNER_OFFSETS[k].0, m + CORNER_OFFSETS[k].1);
            if (p[0] - li as f64).abs() >= 0.5 || (p[1] - lm as f64).abs() >= 0.5 {
                pr.add(Cat::Face, || {
                    format!(
                        "face #{fi} (base face col {i}, row {m}): its {} corner {} is outside the \
                         safe zone of lattice vertex ({li}, {lm})",
                        CORNER_NAMES[k],
                        fmt_pt(*p)
                    )
                });
            }
            let v = sh.vertex(li, lm);
            let q = cells.vpos[v];
            if q[0].is_nan() {
                cells.vpos[v] = *p;
            } else if (q[0] - p[0]).abs() > TOL || (q[1] - p[1]).abs() > TOL {
                pr.add(Cat::Vertex, || {
                    format!(
                        "faces disagree on lattice vertex ({li}, {lm}): {} and {} (face #{fi}, base \
                         face col {i}, row {m})",
                        fmt_pt(q),
                        fmt_pt(*p)
                    )
                });
            }
        }
        // A face without any 3D corner claims a hole: no paper on this base face. It still
        // covers its base face once and shares its vertices; its edges to paper must be cuts.
        if f.corners3d.iter().flatten().all(|v| v.is_nan()) {
            cells.hole[cell] = true;
            cells.count[cell] = cells.count[cell].saturating_add(1);
            if cells.count[cell] == 1 {
                cells.face[cell] = fi as u32;
            }
            continue;
        }
        // The 3D corners: one axis-aligned plane at an integer offset, projecting onto the layout.
        let plane = match face_plane(&f.corners3d) {
            Ok(p) => Some(p),
            Err(e) => {
                pr.add(Cat::Face, || format!("face #{fi} (base face col {i}, row {m}): {e}"));
                None
            }
        };
        if let Some(pl) = plane {
            for (k, (p3, p2)) in f.corners3d.iter().zip(c2).enumerate() {
                if (p3[0] - p2[0]).abs() > TOL || ((p3[1] - p3[2]) - p2[1]).abs() > TOL {
                    pr.add(Cat::Face, || {
                        format!(
                            "face #{fi} (base face col {i}, row {m}): its {} 3D corner {p3:?} does \
                             not project onto its layout corner {} along (0, 1, 1)",
                            CORNER_NAMES[k],
                            fmt_pt(*p2)
                        )
                    });
                }
            }
            // A candidate of its base face (Prop. 1, DESIGN §2): the unrefined lift of the cell's
            // lattice corners lies in y ≥ 0, z ≥ 0 (the bottom or front face of a diagonal cell).
            let (yb, zb) = pl.yz(m);
            let (yf, zf) = pl.yz(m + 1);
            if yb.min(yf) < 0 || zb.min(zf) < 0 {
                pr.add(Cat::Face, || {
                    format!(
                        "face #{fi} (base face col {i}, row {m}) on the {} is not a candidate of \
                         its base face: it reaches behind the backdrop or below the ground (Prop. 1)",
                        pl.describe()
                    )
                });
            }
        }
        cells.count[cell] = cells.count[cell].saturating_add(1);
        if cells.count[cell] == 1 {
            cells.face[cell] = fi as u32;
            if let Some(pl) = plane {
                cells.kind[cell] = pl.kind;
                cells.c[cell] = pl.c as i32;
            }
        }
    }
    // Prop. 1: one face per base face.
    for (cell, &k) in cells.count.iter().enumerate() {
        if k != 1 {
            let (i, m) = sh.cell_coords(cell);
            pr.add(Cat::Coverage, || {
                if k == 0 {
                    format!("base face col {i}, row {m} is not covered by any face (Prop. 1)")
                } else {
                    format!(
                        "base face col {i}, row {m} is covered {}{k} times (Prop. 1: exactly once)",
                        if k == u8::MAX { "at least " } else { "" }
                    )
                }
            });
        }
    }
    cells
}

// ---------------------------------------------------------------------------------------------
// Check 3: joins and patches

fn find(uf: &mut [u32], mut x: u32) -> u32 {
    while uf[x as usize] != x {
        let g = uf[uf[x as usize] as usize];
        uf[x as usize] = g;
        x = g;
    }
    x
}

fn union(uf: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(uf, a), find(uf, b));
    if ra != rb {
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        uf[hi as usize] = lo;
    }
}

/// The class of the row-line edge at s between face a (behind) and face b (in front), from the
/// snapped 3D geometry: joined when they share the whole 3D edge; a joined pair in different
/// planes is a fold, a valley when the faces' mid-point lies towards the viewer from the edge
/// (((a + b) / 2 − e) · (0, 1, 1) > 0, like the central fold), else a mountain.
fn classify_row(pa: Option<Plane>, pb: Option<Plane>, s: i64) -> u8 {
    let (Some(a), Some(b)) = (pa, pb) else { return E_MISSING };
    let e = a.yz(s);
    if e != b.yz(s) {
        return E_CUT;
    }
    if a == b {
        return E_FLAT;
    }
    let ca = a.yz2(2 * s - 1);
    let cb = b.yz2(2 * s + 1);
    let d = (ca.0 + cb.0 - 4 * e.0) + (ca.1 + cb.1 - 4 * e.1);
    if d > 0 {
        E_VALLEY
    } else {
        E_MOUNTAIN
    }
}

/// The class of the column-line edge between faces a (left) and b (right) of row m.
fn classify_column(pa: Option<Plane>, pb: Option<Plane>, m: i64) -> u8 {
    let (Some(a), Some(b)) = (pa, pb) else { return E_MISSING };
    let joined = a.yz(m) == b.yz(m) && a.yz(m + 1) == b.yz(m + 1);
    // Two distinct lines in the YZ plane cannot share two points: joined implies coplanar.
    if joined && a == b {
        E_FLAT
    } else {
        E_CUT
    }
}

struct Patch {
    plane: Plane,
    /// The first base face (column-major) of the patch, used to name it.
    rep: u32,
    faces: u32,
}

struct Topology {
    /// Class of each row-line / column-line edge.
    h: Vec<u8>,
    v: Vec<u8>,
    /// Patch of each cell (NONE if the cell has no usable face).
    patch_of: Vec<u32>,
    patches: Vec<Patch>,
}

/// An edge at a hole: paper beside a hole is cut free of it; inside a hole nothing is drawn.
fn hole_edge(cells: &Cells, a: usize, b: usize) -> Option<u8> {
    match (cells.hole[a], cells.hole[b]) {
        (false, false) => None,
        (true, true) => Some(E_FLAT),
        _ => Some(E_CUT),
    }
}

fn build_topology(sh: &Sheet, cells: &Cells) -> Topology {
    let n = sh.cells();
    let mut uf: Vec<u32> = (0..n as u32).collect();
    let mut h = vec![E_BORDER; sh.hedges()];
    let mut v = vec![E_BORDER; sh.vedges()];
    for i in 0..sh.nx as i64 {
        for r in 0..sh.rows {
            let m = sh.m_min + r as i64;
            let a = sh.cell(i, m);
            let pa = cells.plane(a);
            if r + 1 < sh.rows {
                let b = a + 1;
                let k = hole_edge(cells, a, b)
                    .unwrap_or_else(|| classify_row(pa, cells.plane(b), m + 1));
                h[sh.hedge(i, m + 1)] = k;
                if k == E_FLAT {
                    union(&mut uf, a as u32, b as u32);
                }
            }
            if (i as usize) + 1 < sh.nx {
                let b = a + sh.rows;
                let k = hole_edge(cells, a, b)
                    .unwrap_or_else(|| classify_column(pa, cells.plane(b), m));
                v[sh.vedge(i + 1, m)] = k;
                if k == E_FLAT {
                    union(&mut uf, a as u32, b as u32);
                }
            }
        }
    }
    let mut patch_of = vec![NONE; n];
    let mut patches: Vec<Patch> = Vec::new();
    for cell in 0..n {
        let Some(pl) = cells.plane(cell) else { continue };
        let r = find(&mut uf, cell as u32) as usize;
        // Roots are the smallest cell of their set, so a root is seen before its members.
        if patch_of[r] == NONE {
            patch_of[r] = patches.len() as u32;
            patches.push(Patch { plane: pl, rep: cell as u32, faces: 0 });
        }
        let p = patch_of[r];
        patch_of[cell] = p;
        patches[p as usize].faces += 1;
    }
    Topology { h, v, patch_of, patches }
}

fn patch_name(sh: &Sheet, p: &Patch) -> String {
    let (i, m) = sh.cell_coords(p.rep as usize);
    let (o, a) = if p.plane.kind == K_H { ("horizontal", "z") } else { ("vertical", "y") };
    format!("{o} patch {a} = {} (base face col {i}, row {m})", p.plane.c)
}

// ---------------------------------------------------------------------------------------------
// The verifier

/// Checks a finished card from its geometry alone (DESIGN §4); see the module documentation.
pub fn verify(layout: &Layout) -> Report {
    let mut pr = Problems::default();
    let mut report = Report { faces: layout.faces.len(), ..Default::default() };
    let Some(sh) = Sheet::new(layout, &mut pr) else {
        pr.finish(&mut report);
        return report;
    };
    report.base_faces = sh.cells();
    let cells = check_faces(layout, &sh, &mut pr);
    report.holes = cells.hole.iter().filter(|&&h| h).count();
    let topo = build_topology(&sh, &cells);
    report.patches = topo.patches.len();
    report.horizontal_patches = topo.patches.iter().filter(|p| p.plane.kind == K_H).count();
    report.vertical_patches = report.patches - report.horizontal_patches;
    let name = |p: u32| patch_name(&sh, &topo.patches[p as usize]);
    let cell_desc = |cell: usize| match topo.patch_of[cell] {
        NONE => "no usable face".to_string(),
        p => name(p),
    };

    // Ground and backdrop (Def. 2): the ground is the z = 0 patch at the sheet's front-left
    // corner, the backdrop the y = 0 patch at its back-left corner; the outer ring is theirs.
    let find_fixed = |cell: usize, kind: u8, what: &str, pr: &mut Problems| -> Option<u32> {
        match cells.plane(cell) {
            Some(pl) if pl.kind == kind && pl.c == 0 => Some(topo.patch_of[cell]),
            _ => {
                let (i, m) = sh.cell_coords(cell);
                let plane = if kind == K_H { "ground plane z = 0" } else { "backdrop plane y = 0" };
                pr.add(Cat::Ring, || {
                    format!(
                        "the {what} corner base face (col {i}, row {m}) is not on the {plane} (it \
                         has {})",
                        cell_desc(cell)
                    )
                });
                None
            }
        }
    };
    let ground = find_fixed(sh.cell(0, sh.m_end - 1), K_H, "front-left", &mut pr);
    let backdrop = find_fixed(sh.cell(0, sh.m_min), K_V, "back-left", &mut pr);
    for cell in 0..sh.cells() {
        let (i, m) = sh.cell_coords(cell);
        let ring = i == 0 || i as usize == sh.nx - 1 || m == sh.m_min || m == sh.m_end - 1;
        if !ring {
            continue;
        }
        let (want, what) = if m >= 0 { (ground, "ground") } else { (backdrop, "backdrop") };
        if let Some(w) = want {
            if topo.patch_of[cell] != w {
                pr.add(Cat::Ring, || {
                    format!(
                        "outer-ring base face col {i}, row {m} is not part of the {what} patch (it has \
                         {})",
                        cell_desc(cell)
                    )
                });
            }
        }
    }

    // Check 4: folds and cuts against the claims.
    check_lines(layout, &sh, &cells, &topo, &mut pr, &mut report, &name);

    let (hinges, adj) = patch_graph(&sh, &cells, &topo);
    report.hinges = hinges.len();
    let np = topo.patches.len();

    let (Some(g), Some(b)) = (ground, backdrop) else {
        pr.add(Cat::Order, || {
            "the patch ordering (Prop. 2) and the degrees of freedom are not checked without a \
             ground and a backdrop"
                .to_string()
        });
        pr.finish(&mut report);
        return report;
    };
    let planes: Vec<Plane> = topo.patches.iter().map(|p| p.plane).collect();

    // Check 5: Prop. 2.
    let placed = prop2_order(&planes, &adj, &[g, b]);
    let unplaced: Vec<u32> = (0..np as u32).filter(|&p| !placed[p as usize]).collect();
    if !unplaced.is_empty() {
        report.order_failures = unplaced.iter().take(NAME_CAP).map(|&p| name(p)).collect();
        pr.add(Cat::Order, || {
            format!(
                "Prop. 2: no patch ordering places these {} of the {np} patches: {}{}",
                unplaced.len(),
                report.order_failures.iter().take(10).cloned().collect::<Vec<_>>().join("; "),
                if unplaced.len() > 10 { "; ..." } else { "" }
            )
        });
    }

    // Check 6: degrees of freedom of the planar linkage.
    let (dof, loose) = degrees_of_freedom(np, &adj, &hinges, &[g, b]);
    report.degrees_of_freedom = dof;
    if dof > 0 {
        report.loose_patches = loose.iter().take(NAME_CAP).map(|&p| name(p)).collect();
        pr.add(Cat::Dof, || {
            format!(
                "the card moves with ground and backdrop fixed: {dof} degree{} of freedom; {} loose \
                 patch{}: {}{}",
                if dof == 1 { "" } else { "s" },
                loose.len(),
                if loose.len() == 1 { "" } else { "es" },
                report.loose_patches.iter().take(10).cloned().collect::<Vec<_>>().join("; "),
                if loose.len() > 10 { "; ..." } else { "" }
            )
        });
    }
    pr.finish(&mut report);
    report
}

// ---------------------------------------------------------------------------------------------
// Check 4: folds, cuts and the claimed lines

fn check_lines(
    layout: &Layout,
    sh: &Sheet,
    cells: &Cells,
    topo: &Topology,
    pr: &mut Problems,
    report: &mut Report,
    name: &dyn Fn(u32) -> String,
) {
    let mut hclaim = vec![0u8; sh.hedges()];
    let mut vclaim = vec![0u8; sh.vedges()];
    let pair_of_h = |i: i64, m: i64| -> String {
        let (a, b) = (topo.patch_of[sh.cell(i, m - 1)], topo.patch_of[sh.cell(i, m)]);
        if a == b {
            format!("inside {}", name(a))
        } else {
            format!("between {} and {}", name(a), name(b))
        }
    };
    let pair_of_v = |i: i64, m: i64| -> String {
        let (a, b) = (topo.patch_of[sh.cell(i - 1, m)], topo.patch_of[sh.cell(i, m)]);
        if a == b {
            format!("inside {}", name(a))
        } else {
            format!("between {} and {}", name(a), name(b))
        }
    };
    // A vertex on a fold line moves only along X (paper §5.3): its image lies on both planes.
    let mut on_fold = vec![false; sh.vertices()];
    for i in 0..sh.nx as i64 {
        for m in sh.m_min..=sh.m_end {
            match topo.h[sh.hedge(i, m)] {
                E_MOUNTAIN => report.mountains += 1,
                E_VALLEY => report.valleys += 1,
                E_CUT => report.cuts += 1,
                _ => continue,
            }
            if topo.h[sh.hedge(i, m)] != E_CUT {
                on_fold[sh.vertex(i, m)] = true;
                on_fold[sh.vertex(i + 1, m)] = true;
            }
        }
    }
    report.cuts += topo.v.iter().filter(|&&k| k == E_CUT).count();
    report.folds = report.mountains + report.valleys;
    for i in 0..=sh.nx as i64 {
        for m in sh.m_min..=sh.m_end {
            let p = cells.vpos[sh.vertex(i, m)];
            if p[0].is_nan() {
                continue;
            }
            if on_fold[sh.vertex(i, m)] && (p[1] - m as f64).abs() > TOL {
                pr.add(Cat::Vertex, || {
                    format!(
                        "lattice vertex ({i}, {m}) lies on a fold line but moved off it, to {} (it \
                         may move only along X)",
                        fmt_pt(p)
                    )
                });
            }
            let off_x = (i == 0 || i as usize == sh.nx) && (p[0] - i as f64).abs() > TOL;
            let off_s = (m == sh.m_min || m == sh.m_end) && (p[1] - m as f64).abs() > TOL;
            if off_x || off_s {
                pr.add(Cat::Vertex, || {
                    format!(
                        "lattice vertex ({i}, {m}) on the sheet's border moved off it, to {}",
                        fmt_pt(p)
                    )
                });
            }
        }
    }

    // Claimed points sit where the faces put their lattice vertex.
    let check_point = |p: [f64; 2],
                       what: &dyn Fn() -> String,
                       pr: &mut Problems|
     -> Option<(i64, i64)> {
        let Some((i, m)) = sh.snap(p) else {
            pr.add(Cat::Claim, || format!("{}: point {} is not on the sheet", what(), fmt_pt(p)));
            return None;
        };
        let q = cells.vpos[sh.vertex(i, m)];
        if !q[0].is_nan() && ((q[0] - p[0]).abs() > CLAIM_TOL || (q[1] - p[1]).abs() > CLAIM_TOL) {
            pr.add(Cat::Claim, || {
                format!(
                    "{}: point {} is not where the faces put lattice vertex ({i}, {m}), {}",
                    what(),
                    fmt_pt(p),
                    fmt_pt(q)
                )
            });
        }
        Some((i, m))
    };

    // Claimed folds: merged straight runs along a row line.
    for (kind, bit, segs) in
        [(E_MOUNTAIN, C_MOUNTAIN, &layout.mountains), (E_VALLEY, C_VALLEY, &layout.valleys)]
    {
        let kname = if kind == E_MOUNTAIN { "mountain" } else { "valley" };
        for (si, seg) in segs.iter().enumerate() {
            let what = || format!("{kname} segment #{si}");
            let a = check_point(seg[0], &what, pr);
            let b = check_point(seg[1], &what, pr);
            let (Some(a), Some(b)) = (a, b) else { continue };
            if a.1 != b.1 || a.0 == b.0 {
                pr.add(Cat::Claim, || {
                    if a == b {
                        format!("{}: it has zero length (lattice vertex {a:?})", what())
                    } else if a.0 == b.0 {
                        format!(
                            "{}: it runs along the column line x = {}, but every hinge is parallel to X",
                            what(),
                            a.0
                        )
                    } else {
                        format!("{}: from {a:?} to {b:?} it does not follow one layout line", what())
                    }
                });
                continue;
            }
            let m = a.1;
            for i in a.0.min(b.0)..a.0.max(b.0) {
                let e = sh.hedge(i, m);
                hclaim[e] |= bit;
                let k = topo.h[e];
                if k == kind || k == E_MISSING {
                    continue;
                }
                pr.add(Cat::Claim, || {
                    let why = match k {
                        E_BORDER => "it is the sheet's border".to_string(),
                        E_FLAT => {
                            format!("the faces there are coplanar and joined, {}", pair_of_h(i, m))
                        }
                        E_CUT => {
                            format!("the faces there are not joined (a cut), {}", pair_of_h(i, m))
                        }
                        _ => format!(
                            "the geometry makes a {} there, {}",
                            if k == E_MOUNTAIN { "mountain" } else { "valley" },
                            pair_of_h(i, m)
                        ),
                    };
                    format!("{} claims a {kname} fold on {}, but {why}", what(), hedge_name(i, m))
                });
            }
        }
    }

    // Claimed cuts: polylines through consecutive lattice vertices.
    for (ci, poly) in layout.cuts.iter().enumerate() {
        let what = || format!("cut polyline #{ci}");
        if poly.len() < 2 {
            pr.add(Cat::Claim, || format!("{}: it has {} point(s)", what(), poly.len()));
            continue;
        }
        let mut prev: Option<(i64, i64)> = None;
        for p in poly {
            let cur = check_point(*p, &what, pr);
            if let (Some(a), Some(b)) = (prev, cur) {
                let (di, dm) = (b.0 - a.0, b.1 - a.1);
                if di.abs() + dm.abs() != 1 {
                    pr.add(Cat::Claim, || {
                        format!(
                            "{}: the step from lattice vertex {a:?} to {b:?} does not join \
                             neighbouring lattice vertices",
                            what()
                        )
                    });
                } else {
                    let row_line = dm == 0;
                    let (i, m) = if row_line { (a.0.min(b.0), a.1) } else { (a.0, a.1.min(b.1)) };
                    let k = if row_line {
                        let e = sh.hedge(i, m);
                        hclaim[e] |= C_CUT;
                        topo.h[e]
                    } else {
                        let e = sh.vedge(i, m);
                        vclaim[e] |= C_CUT;
                        topo.v[e]
                    };
                    if k != E_CUT && k != E_MISSING {
                        pr.add(Cat::Claim, || {
                            let label = if row_line { hedge_name(i, m) } else { vedge_name(i, m) };
                            // Border edges have a face on one side only.
                            let pair = match (k, row_line) {
                                (E_BORDER, _) => String::new(),
                                (_, true) => pair_of_h(i, m),
                                (_, false) => pair_of_v(i, m),
                            };
                            let why = match k {
                                E_BORDER => "it is the sheet's border".to_string(),
                                E_FLAT => {
                                    format!("the faces there are coplanar and joined, {pair}")
                                }
                                _ => format!(
                                    "the faces there are joined by a {} fold, {pair}",
                                    if k == E_MOUNTAIN { "mountain" } else { "valley" }
                                ),
                            };
                            format!("{} claims a cut on {label}, but {why}", what())
                        });
                    }
                }
            }
            prev = cur;
        }
    }

    // Every fold and every cut is drawn, with the right kind.
    for i in 0..sh.nx as i64 {
        for m in sh.m_min + 1..sh.m_end {
            let e = sh.hedge(i, m);
            let (k, c) = (topo.h[e], hclaim[e]);
            let missing = match k {
                E_MOUNTAIN => c & C_MOUNTAIN == 0,
                E_VALLEY => c & C_VALLEY == 0,
                E_CUT => c & C_CUT == 0,
                _ => false,
            };
            if missing {
                pr.add(Cat::Unclaimed, || {
                    let kn = match k {
                        E_MOUNTAIN => "mountain fold",
                        E_VALLEY => "valley fold",
                        _ => "cut",
                    };
                    format!("the {kn} on {} {} is not drawn", hedge_name(i, m), pair_of_h(i, m))
                });
            }
        }
    }
    for i in 1..sh.nx as i64 {
        for m in sh.m_min..sh.m_end {
            let e = sh.vedge(i, m);
            if topo.v[e] == E_CUT && vclaim[e] & C_CUT == 0 {
                pr.add(Cat::Unclaimed, || {
                    format!("the cut on {} {} is not drawn", vedge_name(i, m), pair_of_v(i, m))
                });
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Check 5: Proposition 2

/// Patch adjacency (patches joined by a fold) in compressed rows.
struct Adjacency {
    start: Vec<u32>,
    list: Vec<u32>,
}

impl Adjacency {
    fn new(n: usize, pairs: &[(u32, u32)]) -> Self {
        let mut deg = vec![0u32; n + 1];
        for &(a, b) in pairs {
            deg[a as usize] += 1;
            deg[b as usize] += 1;
        }
        let mut start = vec![0u32; n + 1];
        for p in 0..n {
            start[p + 1] = start[p] + deg[p];
        }
        let mut fill = start.clone();
        let mut list = vec![0u32; start[n] as usize];
        for &(a, b) in pairs {
            list[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            list[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        Adjacency { start, list }
    }
    #[inline]
    fn of(&self, p: u32) -> &[u32] {
        &self.list[self.start[p as usize] as usize..self.start[p as usize + 1] as usize]
    }
}

/// Hinges between patches — every fold edge, by its pair of patches (smaller first) and its
/// (y, z) line, without repeats — and the patch adjacency they make.
fn patch_graph(
    sh: &Sheet,
    cells: &Cells,
    topo: &Topology,
) -> (Vec<(u32, u32, i64, i64)>, Adjacency) {
    let mut hinges: Vec<(u32, u32, i64, i64)> = Vec::new();
    for i in 0..sh.nx as i64 {
        for m in sh.m_min + 1..sh.m_end {
            let k = topo.h[sh.hedge(i, m)];
            if k != E_MOUNTAIN && k != E_VALLEY {
                continue;
            }
            let (a, b) = (sh.cell(i, m - 1), sh.cell(i, m));
            let (pa, pb) = (topo.patch_of[a], topo.patch_of[b]);
            let Some(pl) = cells.plane(a) else { continue };
            let (y, z) = pl.yz(m);
            hinges.push((pa.min(pb), pa.max(pb), y, z));
        }
    }
    hinges.sort_unstable();
    hinges.dedup();
    let mut pairs: Vec<(u32, u32)> = hinges.iter().map(|&(a, b, _, _)| (a, b)).collect();
    pairs.dedup();
    let adj = Adjacency::new(topo.patches.len(), &pairs);
    (hinges, adj)
}

/// Proposition 2 as a fixpoint: which patches some ordering p1 = backdrop, p2 = ground, p3, ...
/// places, where each pk is
/// 1. connected to two placed patches that are parallel and not coplanar, or
/// 2. connected to a placed pi and to a not yet placed pk+1 that is itself connected to a
///    placed pj, with pi and pk+1 not coplanar.
///
/// Rule 2 fixes pk alone (the second observation of the paper's proof); pk+1 must earn its own
/// place at index k + 1, as the proposition asks of every index. Read as "place the pair
/// (pk, pk+1) at once" it would accept a patch held only on one line: for example a slab whose
/// only hinges are to two coplanar walls along one line (see the tests). Both rules only get
/// easier as patches are placed, so the placed set is the unique fixpoint; a worklist reaches it
/// in time linear in the adjacency.
fn prop2_order(planes: &[Plane], adj: &Adjacency, fixed: &[u32]) -> Vec<bool> {
    let n = planes.len();
    let mut placed = vec![false; n];
    let mut queued = vec![false; n];
    // The plane offset of the first placed neighbour (all neighbours of a patch are orthogonal to
    // it, hence parallel to each other) and whether a second, different one was seen.
    let mut first: Vec<Option<i64>> = vec![None; n];
    let mut two = vec![false; n];
    let mut queue: VecDeque<u32> = VecDeque::new();
    for &f in fixed {
        queued[f as usize] = true;
        queue.push_back(f);
    }
    while let Some(x) = queue.pop_front() {
        if placed[x as usize] {
            continue;
        }
        placed[x as usize] = true;
        let cx = planes[x as usize].c;
        for &nb in adj.of(x) {
            let nu = nb as usize;
            if placed[nu] || queued[nu] {
                continue;
            }
            match first[nu] {
                None => {
                    first[nu] = Some(cx);
                    // Rule 2 for nb itself: a not yet placed neighbour q that has a placed
                    // neighbour, with q off nb's placed neighbour's plane.
                    if adj.of(nb).iter().any(|&q| {
                        !placed[q as usize]
                            && first[q as usize].is_some()
                            && planes[q as usize].c != cx
                    }) {
                        queued[nu] = true;
                        queue.push_back(nb);
                        continue;
                    }
                    // nb now has a placed neighbour: rule 2 for its unplaced neighbours m, with
                    // pk+1 = nb.
                    let cn = planes[nu].c;
                    for &mm in adj.of(nb) {
                        let mu = mm as usize;
                        if !placed[mu] && !queued[mu] && first[mu].is_some_and(|v| v != cn) {
                            queued[mu] = true;
                            queue.push_back(mm);
                        }
                    }
                }
                Some(v) if v != cx && !two[nu] => {
                    // Rule 1: two parallel, non-coplanar placed neighbours.
                    two[nu] = true;
                    queued[nu] = true;
                    queue.push_back(nb);
                }
                _ => {}
            }
        }
    }
    placed
}

// ---------------------------------------------------------------------------------------------
// Check 6: degrees of freedom

/// Arithmetic modulo the Mersenne prime 2^61 − 1.
const P61: u64 = (1 << 61) - 1;

#[inline]
fn mulm(a: u64, b: u64) -> u64 {
    let r = (a as u128) * (b as u128);
    let mut s = ((r as u64) & P61) + ((r >> 61) as u64);
    if s >= P61 {
        s -= P61;
    }
    if s >= P61 {
        s -= P61;
    }
    s
}

#[inline]
fn subm(a: u64, b: u64) -> u64 {
    if a >= b {
        a - b
    } else {
        a + P61 - b
    }
}

#[inline]
fn from_i64(v: i64) -> u64 {
    v.rem_euclid(P61 as i64) as u64
}

fn powm(mut a: u64, mut e: u64) -> u64 {
    let mut r = 1;
    while e > 0 {
        if e & 1 == 1 {
            r = mulm(r, a);
        }
        a = mulm(a, a);
        e >>= 1;
    }
    r
}

/// Sparse rows in echelon form over GF(2^61 − 1): each stored row starts with a 1 in its pivot
/// column, and its other entries lie in later columns.
struct Echelon {
    pivot: Vec<u32>,
    rows: Vec<Vec<(u32, u64)>>,
    buf: Vec<(u32, u64)>,
}

impl Echelon {
    fn new(cols: usize) -> Self {
        Echelon { pivot: vec![NONE; cols], rows: Vec::new(), buf: Vec::new() }
    }
    /// Reduces a row (sorted by column, no zeros) against the pivots; keeps it if independent.
    fn insert(&mut self, mut row: Vec<(u32, u64)>) {
        loop {
            let Some(&(c, v)) = row.first() else { return };
            let pr = self.pivot[c as usize];
            if pr == NONE {
                let inv = powm(v, P61 - 2);
                for e in row.iter_mut() {
                    e.1 = mulm(e.1, inv);
                }
                self.pivot[c as usize] = self.rows.len() as u32;
                self.rows.push(row);
                return;
            }
            // row −= v · pivot row (whose leading entry is 1: the leading entry cancels).
            let prow = &self.rows[pr as usize];
            let buf = &mut self.buf;
            buf.clear();
            let (mut x, mut y) = (1, 1);
            while x < row.len() || y < prow.len() {
                let cx = row.get(x).map_or(u32::MAX, |e| e.0);
                let cy = prow.get(y).map_or(u32::MAX, |e| e.0);
                if cx < cy {
                    buf.push(row[x]);
                    x += 1;
                } else if cy < cx {
                    buf.push((cy, subm(0, mulm(v, prow[y].1))));
                    y += 1;
                } else {
                    let s = subm(row[x].1, mulm(v, prow[y].1));
                    if s != 0 {
                        buf.push((cx, s));
                    }
                    x += 1;
                    y += 1;
                }
            }
            std::mem::swap(&mut row, buf);
        }
    }
}

/// The infinitesimal degrees of freedom of the card as a planar linkage in the YZ plane
/// (DESIGN §4): every hinge is parallel to X; each patch other than ground and backdrop is a
/// rigid body with velocity (vy, vz, ω); a hinge point p = (y, z) between patches a and b asks
/// va(p) = vb(p), with v(p) = (vy − ω·z, vz + ω·y). The rank is taken modulo a large prime: that
/// rank never exceeds the rational one, so a zero here proves zero over Q. Returns the degrees of
/// freedom and the patches that move in a random null-space vector (those that move in some
/// motion, with overwhelming probability).
fn degrees_of_freedom(
    np: usize,
    adj: &Adjacency,
    hinges: &[(u32, u32, i64, i64)],
    fixed: &[u32],
) -> (usize, Vec<u32>) {
    // Variables in breadth-first order from the fixed patches keep the elimination banded.
    let mut var = vec![NONE; np];
    let mut order: Vec<u32> = Vec::with_capacity(np);
    let mut seen = vec![false; np];
    let mut queue: VecDeque<u32> = VecDeque::new();
    for &f in fixed {
        seen[f as usize] = true;
        queue.push_back(f);
    }
    let mut next_root = 0usize;
    loop {
        while let Some(x) = queue.pop_front() {
            if !fixed.contains(&x) {
                var[x as usize] = order.len() as u32;
                order.push(x);
            }
            for &nb in adj.of(x) {
                if !seen[nb as usize] {
                    seen[nb as usize] = true;
                    queue.push_back(nb);
                }
            }
        }
        while next_root < np && seen[next_root] {
            next_root += 1;
        }
        if next_root == np {
            break;
        }
        seen[next_root] = true;
        queue.push_back(next_root as u32);
    }
    let nvars = 3 * order.len();
    let mut rows: Vec<(u32, Vec<(u32, u64)>)> = Vec::with_capacity(2 * hinges.len());
    for &(a, b, y, z) in hinges {
        let mut ry: Vec<(u32, u64)> = Vec::with_capacity(4);
        let mut rz: Vec<(u32, u64)> = Vec::with_capacity(4);
        for (p, sign) in [(a, 1i64), (b, -1i64)] {
            let v = var[p as usize];
            if v == NONE {
                continue;
            }
            let base = 3 * v;
            ry.push((base, from_i64(sign)));
            ry.push((base + 2, from_i64(-sign * z)));
            rz.push((base + 1, from_i64(sign)));
            rz.push((base + 2, from_i64(sign * y)));
        }
        for mut r in [ry, rz] {
            r.retain(|e| e.1 != 0);
            r.sort_unstable_by_key(|e| e.0);
            if let Some(&(c, _)) = r.first() {
                rows.push((c, r));
            }
        }
    }
    rows.sort_by_key(|r| r.0);
    let mut ech = Echelon::new(nvars);
    for (_, r) in rows {
        ech.insert(r);
    }
    let dof = nvars - ech.rows.len();
    if dof == 0 {
        return (0, Vec::new());
    }
    // A random null-space vector: random free variables, pivots solved from the back.
    let mut x = vec![0u64; nvars];
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    for (c, xc) in x.iter_mut().enumerate() {
        if ech.pivot[c] == NONE {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            *xc = seed % P61;
        }
    }
    for c in (0..nvars).rev() {
        let pr = ech.pivot[c];
        if pr == NONE {
            continue;
        }
        let row = &ech.rows[pr as usize];
        let mut s = 0u64;
        for &(cc, v) in &row[1..] {
            s = (s + mulm(v, x[cc as usize])) % P61;
        }
        x[c] = subm(0, s);
    }
    let mut loose: Vec<u32> = order
        .iter()
        .enumerate()
        .filter(|(k, _)| x[3 * k..3 * k + 3].iter().any(|&v| v != 0))
        .map(|(_, &p)| p)
        .collect();
    loose.sort_unstable();
    (dof, loose)
}

// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use crate::card::{self, Depths, EdgeKind, FoldKind, GridDims};
    use crate::layout::{Face, SheetFrame};

    /// Builds a layout from depths the way a faithful generator would: faces with their corners
    /// at `pos` (the lattice, or refined positions), 3D corners lifted onto their planes, fold
    /// runs merged along each row line, and unit cut segments.
    fn layout_with(d: &Depths, pos: &dyn Fn(usize, i32) -> [f64; 2]) -> Layout {
        let dims = d.dims;
        let mut faces = Vec::new();
        for i in 0..dims.nx {
            for m in d.rows() {
                let q = d.get(i, m);
                let corners = [pos(i, m), pos(i + 1, m), pos(i + 1, m + 1), pos(i, m + 1)];
                let corners3d = corners.map(|p| card::lift(m, q, p[0], p[1]));
                faces.push(Face { col: i as u32, row: m, q, patch: 0, corners, corners3d });
            }
        }
        let (mut mountains, mut valleys, mut cuts) = (Vec::new(), Vec::new(), Vec::new());
        for m in d.rows().skip(1) {
            // The line s = m between rows m − 1 and m.
            let mut run: Option<(FoldKind, usize)> = None;
            for i in 0..=dims.nx {
                let k = if i < dims.nx {
                    card::row_edge(d.get(i, m - 1), d.get(i, m))
                } else {
                    EdgeKind::Flat
                };
                if i < dims.nx && k == EdgeKind::Cut {
                    cuts.push(vec![pos(i, m), pos(i + 1, m)]);
                }
                let kind = match k {
                    EdgeKind::Fold(f) => Some(f),
                    _ => None,
                };
                if let Some((f, start)) = run {
                    if kind != Some(f) {
                        let seg = [pos(start, m), pos(i, m)];
                        match f {
                            FoldKind::Mountain => mountains.push(seg),
                            FoldKind::Valley => valleys.push(seg),
                        }
                        run = None;
                    }
                }
                if run.is_none() {
                    run = kind.map(|f| (f, i));
                }
            }
        }
        for i in 1..dims.nx {
            for m in d.rows() {
                if card::column_edge(d.get(i - 1, m), d.get(i, m)) == EdgeKind::Cut {
                    cuts.push(vec![pos(i, m), pos(i, m + 1)]);
                }
            }
        }
        Layout {
            dims,
            faces,
            patches: Vec::new(),
            ground: 0,
            backdrop: 0,
            cuts,
            mountains,
            valleys,
            sheet: SheetFrame {
                width_mm: 1.0,
                height_mm: 1.0,
                mm_per_cell: 1.0,
                origin_mm: [0.0, 0.0],
            },
        }
    }

    fn layout_of(d: &Depths) -> Layout {
        layout_with(d, &|i, m| [i as f64, m as f64])
    }

    /// A layout refined by pseudo-random moves inside the safe zones: vertices on a fold line
    /// move along X only, vertices on the border stay.
    fn refined_layout(d: &Depths, seed: u64) -> Layout {
        let dims = d.dims;
        let on_fold = |i: usize, m: i32| -> bool {
            if m <= dims.m_min() || m >= dims.m_end() {
                return false;
            }
            [i.wrapping_sub(1), i].iter().any(|&c| {
                c < dims.nx
                    && matches!(card::row_edge(d.get(c, m - 1), d.get(c, m)), EdgeKind::Fold(_))
            })
        };
        let rnd = move |i: usize, m: i32, k: u64| -> f64 {
            let mut h = seed
                ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
                ^ ((m as i64 as u64) << 32)
                ^ k;
            h ^= h >> 33;
            h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
            h ^= h >> 33;
            (h % 1_000_000) as f64 / 1_000_000.0 * 0.9 - 0.45
        };
        layout_with(d, &move |i, m| {
            let (x, s) = (i as f64, m as f64);
            let border_x = i == 0 || i == dims.nx;
            let border_s = m == dims.m_min() || m == dims.m_end();
            let dx = if border_x { 0.0 } else { rnd(i, m, 1) };
            let ds = if border_s || on_fold(i, m) { 0.0 } else { rnd(i, m, 2) };
            [x + dx, s + ds]
        })
    }

    /// The visible surface (largest candidate on the solid's boundary) of a height field:
    /// cells (i, j, k) with k < h(i, j) are solid; ground and backdrop are model faces.
    fn from_heights(dims: GridDims, h: &dyn Fn(usize, i32) -> i32) -> Depths {
        let solid =
            |i: usize, j: i32, k: i32| j >= 0 && k >= 0 && j < dims.ny as i32 && k < h(i, j);
        let mut d = Depths::new(dims, 0);
        for i in 0..dims.nx {
            for m in d.rows() {
                let mut best = card::q_min(m);
                for q in card::q_min(m)..=2 * dims.nz as i32 + 1 {
                    let k = q.div_euclid(2);
                    let surface = if q % 2 == 0 {
                        (k == 0 && m >= 0) || solid(i, m + k, k - 1)
                    } else {
                        m + k + 1 == 0 || solid(i, m + k, k)
                    };
                    if surface {
                        best = q;
                    }
                }
                d.set(i, m, best);
            }
        }
        d
    }

    fn flat(dims: GridDims) -> Depths {
        from_heights(dims, &|_, _| 0)
    }

    const DIMS: GridDims = GridDims { nx: 8, ny: 8, nz: 6 };

    /// A box x ∈ [x0, x1), y ∈ [y0, y1), z ∈ [0, h).
    fn boxed(x0: usize, x1: usize, y0: i32, y1: i32, h: i32) -> impl Fn(usize, i32) -> i32 {
        move |i, j| if i >= x0 && i < x1 && j >= y0 && j < y1 { h } else { 0 }
    }

    fn box_against_backdrop() -> Depths {
        from_heights(DIMS, &boxed(2, 5, 0, 3, 2))
    }

    fn has(r: &Report, parts: &[&str]) -> bool {
        r.problems.iter().any(|p| parts.iter().all(|s| p.contains(s)))
    }

    fn assert_ok(r: &Report) {
        assert!(r.ok, "{:#?}", r.problems);
        assert_eq!(r.problem_count, 0);
        assert_eq!(r.degrees_of_freedom, 0);
    }

    #[test]
    fn flat_card_passes() {
        let r = verify(&layout_of(&flat(DIMS)));
        assert_ok(&r);
        assert_eq!((r.patches, r.folds, r.valleys, r.cuts, r.hinges), (2, 8, 8, 0, 1));
        assert_eq!(r.base_faces, 8 * 14);
    }

    #[test]
    fn box_against_the_backdrop_passes() {
        let d = box_against_backdrop();
        let r = verify(&layout_of(&d));
        assert_ok(&r);
        // Ground, backdrop, top, front.
        assert_eq!((r.patches, r.horizontal_patches, r.vertical_patches), (4, 2, 2));
        // Central fold outside the box (5 columns), and across the box's 3 columns: backdrop–top
        // valley, top–front mountain, front–ground valley.
        assert_eq!((r.mountains, r.valleys), (3, 5 + 3 + 3));
        // Cuts: the backdrop and ground below/behind the box are hidden; its sides are cut.
        assert!(r.cuts > 0);
        assert_eq!(r.hinges, 4);
    }

    #[test]
    fn refined_box_passes() {
        let d = box_against_backdrop();
        for seed in 0..5 {
            let l = refined_layout(&d, seed);
            // The refinement really moved the cut vertices.
            assert!(l.cuts.iter().flatten().any(|p| p[0].fract() != 0.0 && p[1].fract() != 0.0));
            assert_ok(&verify(&l));
        }
    }

    /// A box standing on the ground away from the backdrop. Its back face faces the backdrop
    /// (normal −Y) and is no candidate of any base face (and its projection would overlap the
    /// top's), so the card holds only top and front: the top is joined only to the front, the
    /// front to the ground, and the ground behind the box is cut from the top. That is a
    /// two-link chain pinned at the front's foot: no ordering of Prop. 2 places top or front,
    /// and the card has 2 degrees of freedom (the box falls over). Such a box must be held,
    /// e.g. by a bridge to the backdrop (next test), or pushed against it (paper Fig. 14 a).
    #[test]
    fn box_away_from_the_backdrop_falls_over() {
        let d = from_heights(DIMS, &boxed(2, 5, 3, 5, 2));
        let r = verify(&layout_of(&d));
        assert!(!r.ok);
        assert_eq!(r.patches, 4);
        assert_eq!(r.degrees_of_freedom, 2);
        let top = "horizontal patch z = 2 (base face col 2, row 1)";
        let front = "vertical patch y = 5 (base face col 2, row 3)";
        assert_eq!(r.loose_patches, vec![top.to_string(), front.to_string()]);
        assert_eq!(r.order_failures.len(), 2);
        assert!(has(&r, &["Prop. 2", top, front]), "{:#?}", r.problems);
        assert!(has(&r, &["2 degrees of freedom", top]), "{:#?}", r.problems);
        // Nothing else is wrong with it.
        assert_eq!(r.problem_count, 2, "{:#?}", r.problems);
    }

    #[test]
    fn box_away_from_the_backdrop_held_by_a_bridge_passes() {
        let bx = boxed(2, 5, 3, 5, 2);
        let d = from_heights(DIMS, &|i, j| if i == 3 && j < 5 { 2 } else { bx(i, j) });
        assert_ok(&verify(&layout_of(&d)));
    }

    /// Two steps: a wide low one (z = 1) against the backdrop, a narrow high one (z = 3) on it.
    /// In the middle columns the staircase backdrop → top 1 → front 1 → top 2 → front 2 → ground
    /// alone would move (Fig. 4 b), but the low step is held by the side columns.
    fn stairs() -> Depths {
        from_heights(DIMS, &|i, j| {
            if (3..5).contains(&i) && j < 2 {
                3
            } else if (2..6).contains(&i) && j < 4 {
                1
            } else {
                0
            }
        })
    }

    #[test]
    fn stairs_pass() {
        let r = verify(&layout_of(&stairs()));
        assert_ok(&r);
        assert_eq!(r.patches, 6);
        assert_ok(&verify(&refined_layout(&stairs(), 7)));
    }

    #[test]
    fn a_flap_hinged_on_one_edge_is_loose() {
        // A shelf z = 3 hanging from the backdrop by one valley fold, cut from all else.
        let mut d = flat(DIMS);
        for i in 2..5 {
            d.set(i, -3, 6);
            d.set(i, -2, 6);
        }
        let r = verify(&layout_of(&d));
        assert!(!r.ok);
        let flap = "horizontal patch z = 3 (base face col 2, row -3)";
        assert_eq!(r.degrees_of_freedom, 1);
        assert_eq!(r.loose_patches, vec![flap.to_string()]);
        assert_eq!(r.order_failures, vec![flap.to_string()]);
        assert!(has(&r, &["1 degree of freedom", "1 loose patch:", flap]), "{:#?}", r.problems);
        assert!(has(&r, &["Prop. 2", flap]));
        assert_eq!(r.problem_count, 2, "{:#?}", r.problems);
    }

    #[test]
    fn a_wrong_fold_assignment_is_reported() {
        let mut l = layout_of(&box_against_backdrop());
        let seg = l.mountains.pop().unwrap();
        l.valleys.push(seg);
        let r = verify(&l);
        assert!(!r.ok);
        assert!(
            has(
                &r,
                &[
                    "claims a valley fold",
                    "the geometry makes a mountain",
                    "horizontal patch z = 2 (base face col 2, row -2)",
                    "vertical patch y = 3"
                ]
            ),
            "{:#?}",
            r.problems
        );
        assert!(
            has(&r, &["the mountain fold on row line s = 1", "is not drawn"]),
            "{:#?}",
            r.problems
        );
        assert_eq!(r.degrees_of_freedom, 0);
    }

    #[test]
    fn a_missing_cut_is_reported() {
        let mut l = layout_of(&box_against_backdrop());
        let k = l.cuts.iter().position(|c| *c == vec![[5.0, 1.0], [5.0, 2.0]]).unwrap();
        l.cuts.remove(k);
        let r = verify(&l);
        assert!(!r.ok);
        assert_eq!(r.problem_count, 1, "{:#?}", r.problems);
        let want = "the cut on column line x = 5, s ∈ [1, 2] (between base faces cols 4 and 5, row 1) \
                    between vertical patch y = 3 (base face col 2, row 1) and horizontal patch z = 0 \
                    (base face col 0, row 0) is not drawn";
        assert_eq!(r.problems, vec![want.to_string()]);
    }

    #[test]
    fn a_cut_on_a_flat_edge_or_fold_is_reported() {
        let mut l = layout_of(&box_against_backdrop());
        l.cuts.push(vec![[0.0, 2.0], [1.0, 2.0], [1.0, 3.0]]); // inside the ground
        l.cuts.push(vec![[6.0, 0.0], [7.0, 0.0]]); // the central fold
        l.cuts.push(vec![[0.0, 0.0], [0.0, 1.0]]); // the border
        let r = verify(&l);
        assert!(
            has(
                &r,
                &[
                    "claims a cut on row line s = 2",
                    "coplanar and joined",
                    "inside horizontal patch z = 0"
                ]
            ),
            "{:#?}",
            r.problems
        );
        assert!(has(&r, &["claims a cut on column line x = 1", "coplanar"]), "{:#?}", r.problems);
        assert!(
            has(&r, &["claims a cut on row line s = 0, x ∈ [6, 7]", "valley fold"]),
            "{:#?}",
            r.problems
        );
        assert!(has(&r, &["claims a cut on column line x = 0", "border"]), "{:#?}", r.problems);
        assert_eq!(r.problem_count, 4, "{:#?}", r.problems);
    }

    #[test]
    fn a_doubly_covered_base_face_is_reported() {
        let mut l = layout_of(&flat(DIMS));
        let f = l.faces[20].clone();
        l.faces.push(f);
        let r = verify(&l);
        assert!(has(&r, &["base face col 1, row 0 is covered 2 times"]), "{:#?}", r.problems);
        assert_eq!(r.problem_count, 1, "{:#?}", r.problems);
    }

    #[test]
    fn a_face_moved_onto_another_cell_is_reported() {
        let d = flat(DIMS);
        let mut l = layout_of(&d);
        // Face (3, 2) moved onto (3, 3), keeping its plane z = 0.
        let k = l.faces.iter().position(|f| f.col == 3 && f.row == 2).unwrap();
        let f = &mut l.faces[k];
        for (p, p3) in f.corners.iter_mut().zip(f.corners3d.iter_mut()) {
            p[1] += 1.0;
            *p3 = card::lift(3, 0, p[0], p[1]);
        }
        let r = verify(&l);
        assert!(has(&r, &["base face col 3, row 2 is not covered"]), "{:#?}", r.problems);
        assert!(has(&r, &["base face col 3, row 3 is covered 2 times"]), "{:#?}", r.problems);
        assert!(!r.ok);
    }

    #[test]
    fn a_missing_face_is_reported() {
        let mut l = layout_of(&box_against_backdrop());
        l.faces.remove(30);
        let r = verify(&l);
        assert!(
            has(&r, &["base face col 2, row -4 is not covered by any face"]),
            "{:#?}",
            r.problems
        );
        assert!(!r.ok);
    }

    #[test]
    fn a_3d_corner_off_its_plane_is_reported() {
        let mut l = layout_of(&box_against_backdrop());
        let k = l.faces.iter().position(|f| f.col == 3 && f.row == -1).unwrap();
        l.faces[k].corners3d[2][2] += 0.25;
        let r = verify(&l);
        assert!(
            has(&r, &[&format!("face #{k} (base face col 3, row -1)"), "do not lie in one plane"]),
            "{:#?}",
            r.problems
        );
        // A corner moved within the plane no longer projects onto its layout corner.
        let mut l = layout_of(&box_against_backdrop());
        l.faces[k].corners3d[1][1] += 0.25;
        let r = verify(&l);
        assert!(has(&r, &["back-right 3D corner", "does not project"]), "{:#?}", r.problems);
        // A face in a plane at a non-integer offset.
        let mut l = layout_of(&flat(DIMS));
        for p in l.faces[20].corners3d.iter_mut() {
            p[2] += 0.5;
            p[1] += 0.5;
        }
        let r = verify(&l);
        assert!(has(&r, &["not at an integer offset"]), "{:#?}", r.problems);
        // A face behind the backdrop (y = -1) is no candidate of its base face.
        let mut d = flat(DIMS);
        d.set(3, -3, 3);
        let r = verify(&layout_of(&d));
        assert!(
            has(&r, &["base face col 3, row -3) on the vertical plane y = -1 is not a candidate"]),
            "{:#?}",
            r.problems
        );
    }

    #[test]
    fn the_outer_ring_must_be_ground_and_backdrop() {
        let d = from_heights(DIMS, &boxed(5, 8, 0, 2, 2));
        let r = verify(&layout_of(&d));
        assert!(
            has(
                &r,
                &[
                    "outer-ring base face col 7, row -2 is not part of the backdrop patch",
                    "horizontal patch z = 2"
                ]
            ),
            "{:#?}",
            r.problems
        );
        assert!(has(&r, &["outer-ring base face col 7, row 0 is not part of the ground patch"]));
        let mut d = flat(DIMS);
        d.set(0, 7, 1);
        let r = verify(&layout_of(&d));
        assert!(has(&r, &["the front-left corner base face (col 0, row 7) is not on the ground plane z = 0"]), "{:#?}", r.problems);
        assert!(has(&r, &["not checked without a ground"]));
    }

    /// Moves lattice vertex (vi, vm) by (dx, ds) in every face that has it, lifting consistently.
    fn move_vertex(l: &mut Layout, vi: usize, vm: i32, dx: f64, ds: f64) {
        let mut old = None;
        for f in l.faces.iter_mut() {
            for (k, &(oi, om)) in CORNER_OFFSETS.iter().enumerate() {
                if f.col as usize + oi as usize == vi && f.row + om as i32 == vm {
                    old = Some(f.corners[k]);
                    f.corners[k][0] += dx;
                    f.corners[k][1] += ds;
                    f.corners3d[k] = card::lift(f.row, f.q, f.corners[k][0], f.corners[k][1]);
                }
            }
        }
        for p in l
            .cuts
            .iter_mut()
            .flatten()
            .chain(l.mountains.iter_mut().flatten())
            .chain(l.valleys.iter_mut().flatten())
        {
            if Some(*p) == old {
                *p = [p[0] + dx, p[1] + ds];
            }
        }
    }

    #[test]
    fn a_corner_outside_its_safe_zone_is_reported() {
        // Vertex (2, -1) lies on the cut along the box's left side, on no fold.
        let mut l = layout_of(&box_against_backdrop());
        move_vertex(&mut l, 2, -1, 0.3, 0.3);
        assert_ok(&verify(&l));
        move_vertex(&mut l, 2, -1, 0.3, 0.0);
        let r = verify(&l);
        assert!(
            has(
                &r,
                &[
                    "outside the safe zone of lattice vertex (2, -1)",
                    "base face col 2, row -1",
                    "back-left"
                ]
            ),
            "{:#?}",
            r.problems
        );
        // All four faces at the vertex; the cut through it now snaps to another vertex, too.
        assert_eq!(r.problems.iter().filter(|p| p.contains("outside the safe zone")).count(), 4);
        assert!(
            has(&r, &["cut polyline", "does not join neighbouring lattice vertices"]),
            "{:#?}",
            r.problems
        );
    }

    #[test]
    fn a_fold_vertex_may_move_only_along_x() {
        // Vertex (3, 1) lies on the mountain fold between the box's top and front.
        let mut l = layout_of(&box_against_backdrop());
        move_vertex(&mut l, 3, 1, 0.3, 0.0);
        assert_ok(&verify(&l));
        move_vertex(&mut l, 3, 1, 0.0, 0.2);
        let r = verify(&l);
        assert!(
            has(&r, &["lattice vertex (3, 1) lies on a fold line but moved off it"]),
            "{:#?}",
            r.problems
        );
        assert_eq!(r.problem_count, 1, "{:#?}", r.problems);
        // Faces that disagree on a vertex, and a claim that is not where the faces are.
        let mut l = layout_of(&box_against_backdrop());
        l.faces[30].corners[0][0] += 0.1;
        l.faces[30].corners3d[0][0] += 0.1;
        l.mountains[0][0][0] += 0.1;
        let r = verify(&l);
        assert!(has(&r, &["faces disagree on lattice vertex (2, -4)"]), "{:#?}", r.problems);
        assert!(
            has(&r, &["mountain segment #0", "is not where the faces put lattice vertex (2, 1)"]),
            "{:#?}",
            r.problems
        );
    }

    #[test]
    fn a_one_column_staircase_moves_fig_4b() {
        // backdrop → top z = 3 → front y = 2 → top z = 1 → front y = 4 → ground, in the same
        // columns: four links between two fixed pins.
        let d = from_heights(DIMS, &|i, j| {
            if !(2..5).contains(&i) {
                0
            } else if j < 2 {
                3
            } else if j < 4 {
                1
            } else {
                0
            }
        });
        let r = verify(&layout_of(&d));
        assert!(!r.ok);
        assert_eq!(r.patches, 6);
        assert_eq!(r.degrees_of_freedom, 2);
        assert_eq!(r.order_failures.len(), 4);
        assert_eq!(r.loose_patches.len(), 4);
        assert!(
            has(
                &r,
                &[
                    "Prop. 2",
                    "these 4 of the 6 patches",
                    "horizontal patch z = 3 (base face col 2, row -3)"
                ]
            ),
            "{:#?}",
            r.problems
        );
        assert!(has(&r, &["2 degrees of freedom", "vertical patch y = 4"]), "{:#?}", r.problems);
    }

    #[test]
    fn three_links_between_parallel_fixed_patches_move() {
        // A box against the backdrop (top z = 4, front y = 2, columns 2..5) whose top runs deeper
        // (to y = 3) in columns 4..6, where it steps down: y = 3, z = 2, y = 5: a four-bar
        // linkage between the fixed top and the ground.
        let d = from_heights(DIMS, &|i, j| match i {
            2 | 3 if j < 2 => 4,
            4 | 5 if j < 3 => 4,
            4 | 5 if j < 5 => 2,
            _ => 0,
        });
        let r = verify(&layout_of(&d));
        assert!(!r.ok);
        assert_eq!(r.degrees_of_freedom, 1);
        let links = [
            "vertical patch y = 3 (base face col 4, row -1)",
            "horizontal patch z = 2 (base face col 4, row 1)",
            "vertical patch y = 5 (base face col 4, row 3)",
        ];
        assert_eq!(r.loose_patches, links.map(String::from).to_vec());
        assert_eq!(r.order_failures, links.map(String::from).to_vec());
    }

    /// A slab T (z = 2) whose only hinges are to two coplanar walls along one line (y = 5,
    /// z = 2): the wall F of a box against the backdrop (columns 1–2) and a small wall F′
    /// (column 4, between T and the ground). Read as "place the pair (F′, T)", Prop. 2's second
    /// rule accepts it (F′ touches the ground, T touches F, ground and T are not coplanar), but T
    /// turns about its one hinge line. The per-index reading rejects T, and so does the DOF.
    #[test]
    fn a_slab_hinged_on_one_line_is_caught() {
        let mut d = from_heights(DIMS, &|i, j| match i {
            1 if j < 5 => 4,
            2..=4 if (3..5).contains(&j) => 2,
            _ => 0,
        });
        // Column 3: the slab overhangs, ground below it.
        d.set(3, 3, 0);
        d.set(3, 4, 0);
        let r = verify(&layout_of(&d));
        assert!(!r.ok);
        let slab = "horizontal patch z = 2 (base face col 2, row 1)";
        assert_eq!(r.degrees_of_freedom, 1);
        assert_eq!(r.loose_patches, vec![slab.to_string()]);
        assert_eq!(r.order_failures, vec![slab.to_string()]);
        assert_eq!(r.patches, 6);
        // The "place a connected pair" reading would have placed every patch.
        let l = layout_of(&d);
        let mut pr = Problems::default();
        let sh = Sheet::new(&l, &mut pr).unwrap();
        let cells = check_faces(&l, &sh, &mut pr);
        let topo = build_topology(&sh, &cells);
        let (_, adj) = patch_graph(&sh, &cells, &topo);
        let planes: Vec<Plane> = topo.patches.iter().map(|p| p.plane).collect();
        let fixed = [topo.patch_of[sh.cell(0, 7)], topo.patch_of[sh.cell(0, -6)]];
        assert!(pair_rule_order(&planes, &adj, &fixed).iter().all(|&p| p));
        assert!(!prop2_order(&planes, &adj, &fixed).iter().all(|&p| p));
    }

    /// Prop. 2 read as DESIGN §4 words it, by brute force: place a patch by rule 1, or a
    /// connected pair (pk, pk+1) at once by rule 2.
    fn pair_rule_order(planes: &[Plane], adj: &Adjacency, fixed: &[u32]) -> Vec<bool> {
        let n = planes.len();
        let mut placed = vec![false; n];
        for &f in fixed {
            placed[f as usize] = true;
        }
        let placed_nbrs = |p: u32, placed: &[bool]| -> Vec<u32> {
            adj.of(p).iter().copied().filter(|&q| placed[q as usize]).collect()
        };
        loop {
            let mut changed = false;
            for k in 0..n as u32 {
                if placed[k as usize] {
                    continue;
                }
                let pk = placed_nbrs(k, &placed);
                let rule1 = pk
                    .iter()
                    .any(|&a| pk.iter().any(|&b| planes[a as usize] != planes[b as usize]));
                if rule1 {
                    placed[k as usize] = true;
                    changed = true;
                    continue;
                }
                for &k1 in adj.of(k) {
                    if placed[k1 as usize] || placed_nbrs(k1, &placed).is_empty() {
                        continue;
                    }
                    if pk.iter().any(|&i| planes[i as usize] != planes[k1 as usize]) {
                        placed[k as usize] = true;
                        placed[k1 as usize] = true;
                        changed = true;
                        break;
                    }
                }
            }
            if !changed {
                return placed;
            }
        }
    }

    #[test]
    fn garbage_does_not_panic() {
        let good = layout_of(&box_against_backdrop());
        let mut l = good.clone();
        l.faces[3].corners[1] = [f64::NAN, 0.0];
        l.faces[4].corners3d[1] = [f64::INFINITY, 0.0, 0.0];
        l.faces[5].corners = [[1e300, 1e300]; 4];
        l.faces[6].corners = [[-5.0, -50.0]; 4];
        for p in l.faces[7].corners3d.iter_mut() {
            p[2] = 1e200;
        }
        l.faces[8].corners3d = [[0.0; 3]; 4];
        l.cuts.push(vec![]);
        l.cuts.push(vec![[f64::NAN, 1.0], [1e30, -1e30], [3.0, 3.0], [5.0, 5.0]]);
        l.mountains.push([[2.0, 2.0], [2.0, 2.0]]);
        l.mountains.push([[2.0, 2.0], [2.0, 5.0]]);
        l.valleys.push([[2.0, 2.0], [4.0, 5.0]]);
        l.valleys.push([[-1.0, 0.0], [100.0, 0.0]]);
        let r = verify(&l);
        assert!(!r.ok);
        assert!(r.problems.len() <= 9 * (PER_CATEGORY + 1));
        // Degenerate sheets.
        for dims in [
            GridDims { nx: 0, ny: 3, nz: 3 },
            GridDims { nx: 3, ny: 0, nz: 3 },
            GridDims { nx: usize::MAX, ny: usize::MAX, nz: 2 },
        ] {
            let mut l = good.clone();
            l.dims = dims;
            assert!(!verify(&l).ok);
        }
        // Faces of another sheet, and no faces at all.
        let mut l = good.clone();
        l.dims = GridDims { nx: 3, ny: 2, nz: 2 };
        assert!(!verify(&l).ok);
        let mut l = good.clone();
        l.dims = GridDims { nx: 20, ny: 20, nz: 20 };
        assert!(!verify(&l).ok);
        let mut l = good;
        l.faces.clear();
        let r = verify(&l);
        assert!(!r.ok && r.problem_count > 100);
        // Every face in a random wrong cell or plane.
        let mut l = layout_of(&stairs());
        for (k, f) in l.faces.iter_mut().enumerate() {
            let s = (k * 7919 % 13) as f64 - 6.0;
            for (p, p3) in f.corners.iter_mut().zip(f.corners3d.iter_mut()) {
                p[1] += s * 0.37;
                p3[2] += s;
            }
        }
        assert!(!verify(&l).ok);
    }

    #[test]
    fn report_serializes_in_camel_case() {
        let r = verify(&layout_of(&flat(DIMS)));
        let j = serde_json::to_value(&r).unwrap();
        assert_eq!(j["ok"], true);
        assert_eq!(j["degreesOfFreedom"], 0);
        assert!(j["loosePatches"].is_array() && j["orderFailures"].is_array());
    }

    /// Random boxes standing on the ground against the backdrop, one per column, of any width,
    /// depth and height (neighbouring equal boxes merge into wider ones).
    fn random_boxes(dims: GridDims, boxes: &[(i32, i32)]) -> Depths {
        from_heights(dims, &|i, j| {
            if i == 0 || i + 1 >= dims.nx {
                return 0;
            }
            let (h, dp) = boxes[i % boxes.len()];
            let (h, dp) = (h.rem_euclid(dims.nz as i32), dp.rem_euclid(dims.ny as i32));
            if j < dp {
                h
            } else {
                0
            }
        })
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        #[test]
        fn random_boxes_against_the_backdrop_pass(
            nx in 3usize..12, ny in 2usize..9, nz in 2usize..9,
            boxes in proptest::collection::vec((0i32..9, 0i32..9), 1..12),
            seed in 0u64..1000,
        ) {
            let dims = GridDims { nx, ny, nz };
            let d = random_boxes(dims, &boxes);
            let r = verify(&layout_of(&d));
            proptest::prop_assert!(r.ok, "{:?}", r.problems);
            let mut l = refined_layout(&d, seed);
            let r = verify(&l);
            proptest::prop_assert!(r.ok, "{:?}", r.problems);
            // Any line left undrawn is noticed.
            let n = l.cuts.len() + l.mountains.len() + l.valleys.len();
            let k = seed as usize % n;
            if k < l.cuts.len() {
                l.cuts.remove(k);
            } else if k < l.cuts.len() + l.mountains.len() {
                l.mountains.remove(k - l.cuts.len());
            } else {
                l.valleys.remove(k - l.cuts.len() - l.mountains.len());
            }
            let r = verify(&l);
            proptest::prop_assert!(!r.ok && has(&r, &["is not drawn"]), "{:?}", r.problems);
        }
    }

    /// Large synthetic cards: a refined one with many boxes passes; one with a loose two-step
    /// staircase in many columns (Fig. 4 b) does not. (Speed is measured by popup-bench.)
    #[test]
    fn large_cards() {
        let dims = GridDims { nx: 160, ny: 160, nz: 160 };
        let boxes: Vec<(i32, i32)> = (0..31).map(|k| (k * 37 % 120, k * 53 % 140)).collect();
        let d = random_boxes(dims, &boxes);
        let l = refined_layout(&d, 3);
        let r = verify(&l);
        assert!(r.ok, "{:?}", r.problems);
        let d = from_heights(dims, &|i, j| {
            let (a, b) = (2 + (i * 7 % 60) as i32, 1 + (i * 11 % 45) as i32);
            if i == 0 || i + 1 >= dims.nx {
                0
            } else if j < a {
                b + 2 + (i % 29) as i32
            } else if j < a + 20 {
                b
            } else {
                0
            }
        });
        let r = verify(&layout_of(&d));
        assert!(r.degrees_of_freedom > 0);
    }
}
