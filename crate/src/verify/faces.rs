//! Checks 1 and 2: every face planar, axis-aligned and projecting onto its layout corners,
//! its corners in their safe zones; every base face covered exactly once.

use super::sheet::{fmt_pt, Plane, Sheet, K_H, K_NONE, K_V};
use super::{Cat, Problems, CORNER_NAMES, CORNER_OFFSETS, MAX_PLANE, NONE, TOL};
use crate::card::{plane, Depths, Orientation, HOLE, UNSET};
use crate::layout::Layout;

/// What the faces say, per base face (cell) and per lattice vertex.
pub(super) struct Cells {
    /// Index of the first face covering the cell, or NONE.
    face: Vec<u32>,
    /// How many faces cover the cell (saturating).
    pub(super) count: Vec<u8>,
    /// Orientation code and plane offset of the cell's face, K_NONE if unusable.
    pub(super) kind: Vec<u8>,
    pub(super) c: Vec<i32>,
    /// Refined position of each lattice vertex (NaN if no face gives it).
    pub(super) vpos: Vec<[f64; 2]>,
    /// The cell is claimed cut out (an edit, paper §6): a face with no 3D corners at all.
    pub(super) hole: Vec<bool>,
}

impl Cells {
    #[inline]
    pub(super) fn plane(&self, cell: usize) -> Option<Plane> {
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
    let c = crate::num::round(v);
    if (v - c).abs() > TOL {
        let name = if kind == K_H { "z" } else { "y" };
        return Err(format!("the face lies in the plane {name} = {v}, not at an integer offset"));
    }
    if c.abs() > MAX_PLANE {
        return Err(format!("the face's plane offset {c} is out of range"));
    }
    Ok(Plane { kind, c: c as i64 })
}

pub(super) fn check_faces(layout: &Layout, sh: &Sheet, pr: &mut Problems) -> Cells {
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
        let (fx, fs) = (crate::num::floor(cx), crate::num::floor(cs));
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

/// What the lattice layout of card `s` (every vertex at its lattice point, as
/// `layout::build` lays it out with `Vertices::lattice`) would give [`check_faces`], read from
/// the depths: each base face's plane from `card::plane`, the lattice vertices, the holes; and
/// check 2's candidate rule (Prop. 1) on each plane. Check 1's other rules hold on such a
/// layout by construction (its faces are its cells, lifted).
pub(super) fn cells_of_depths(s: &Depths, sh: &Sheet, pr: &mut Problems) -> Cells {
    let n = sh.cells();
    let mut cells = Cells {
        face: (0..n as u32).collect(),
        count: vec![1; n],
        kind: vec![K_NONE; n],
        c: vec![0; n],
        vpos: Vec::with_capacity(sh.vertices()),
        hole: vec![false; n],
    };
    for i in 0..=sh.nx as i64 {
        for m in sh.m_min..=sh.m_end {
            cells.vpos.push([i as f64, m as f64]);
        }
    }
    for cell in 0..n {
        let (i, m) = sh.cell_coords(cell);
        let q = s.get(i as usize, m as i32);
        if q == HOLE {
            cells.hole[cell] = true;
            continue;
        }
        if q == UNSET {
            pr.add(Cat::Face, || format!("base face col {i}, row {m} has no face"));
            continue;
        }
        let pl = match plane(m as i32, q) {
            (Orientation::Horizontal, z) => Plane { kind: K_H, c: z as i64 },
            (Orientation::Vertical, y) => Plane { kind: K_V, c: y as i64 },
        };
        let ((yb, zb), (yf, zf)) = (pl.yz(m), pl.yz(m + 1));
        if yb.min(yf) < 0 || zb.min(zf) < 0 {
            pr.add(Cat::Face, || {
                format!(
                    "the face of base face col {i}, row {m} on the {} is not a candidate of its \
                     base face: it reaches behind the backdrop or below the ground (Prop. 1)",
                    pl.describe()
                )
            });
        }
        cells.kind[cell] = pl.kind;
        cells.c[cell] = pl.c as i32;
    }
    cells
}
