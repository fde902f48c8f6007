//! Planes and the sheet lattice: the planes faces lie in, and the lattice of base faces,
//! vertices and edges the checks index.

use super::{Cat, Problems, MAX_CELLS};

/// Orientation codes per cell: no usable face, horizontal (z = c), vertical (y = c).
pub(super) const K_NONE: u8 = 0;
pub(super) const K_H: u8 = 1;
pub(super) const K_V: u8 = 2;

/// The plane of a snapped face.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) struct Plane {
    pub(super) kind: u8,
    pub(super) c: i64,
}

impl Plane {
    /// The (y, z) of the lattice line at layout coordinate s, lifted onto this plane.
    #[inline]
    pub(super) fn yz(self, s: i64) -> (i64, i64) {
        if self.kind == K_H {
            (s + self.c, self.c)
        } else {
            (self.c, self.c - s)
        }
    }
    /// Twice the (y, z) of the line at layout coordinate s2 / 2.
    #[inline]
    pub(super) fn yz2(self, s2: i64) -> (i64, i64) {
        if self.kind == K_H {
            (s2 + 2 * self.c, 2 * self.c)
        } else {
            (2 * self.c, 2 * self.c - s2)
        }
    }
    pub(super) fn describe(self) -> String {
        if self.kind == K_H {
            format!("horizontal plane z = {}", self.c)
        } else {
            format!("vertical plane y = {}", self.c)
        }
    }
}

/// Edge classes on the lattice.
pub(super) const E_BORDER: u8 = 0;
pub(super) const E_MISSING: u8 = 1;
pub(super) const E_FLAT: u8 = 2;
pub(super) const E_MOUNTAIN: u8 = 3;
pub(super) const E_VALLEY: u8 = 4;
pub(super) const E_CUT: u8 = 5;
/// Claim bits on the lattice.
pub(super) const C_CUT: u8 = 1;
pub(super) const C_MOUNTAIN: u8 = 2;
pub(super) const C_VALLEY: u8 = 4;

/// The sheet rectangle: columns 0..nx, rows m_min..m_end, and its lattice of vertices and edges.
pub(super) struct Sheet {
    pub(super) nx: usize,
    pub(super) rows: usize,
    pub(super) m_min: i64,
    pub(super) m_end: i64,
}

impl Sheet {
    pub(super) fn new(d: crate::card::GridDims, pr: &mut Problems) -> Option<Sheet> {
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
    pub(super) fn cells(&self) -> usize {
        self.nx * self.rows
    }
    #[inline]
    pub(super) fn cell(&self, i: i64, m: i64) -> usize {
        i as usize * self.rows + (m - self.m_min) as usize
    }
    #[inline]
    pub(super) fn cell_coords(&self, c: usize) -> (i64, i64) {
        ((c / self.rows) as i64, (c % self.rows) as i64 + self.m_min)
    }
    #[inline]
    pub(super) fn vertices(&self) -> usize {
        (self.nx + 1) * (self.rows + 1)
    }
    #[inline]
    pub(super) fn vertex(&self, i: i64, m: i64) -> usize {
        i as usize * (self.rows + 1) + (m - self.m_min) as usize
    }
    /// Index of the row-line edge from vertex (i, m) to (i + 1, m).
    #[inline]
    pub(super) fn hedge(&self, i: i64, m: i64) -> usize {
        self.vertex(i, m)
    }
    pub(super) fn hedges(&self) -> usize {
        self.nx * (self.rows + 1)
    }
    /// Index of the column-line edge from vertex (i, m) to (i, m + 1).
    #[inline]
    pub(super) fn vedge(&self, i: i64, m: i64) -> usize {
        self.cell(i, m)
    }
    pub(super) fn vedges(&self) -> usize {
        (self.nx + 1) * self.rows
    }
    /// The lattice vertex nearest to a layout point, if the point is finite and on the sheet.
    pub(super) fn snap(&self, p: [f64; 2]) -> Option<(i64, i64)> {
        if !p[0].is_finite() || !p[1].is_finite() {
            return None;
        }
        let (i, m) = (crate::num::round(p[0]), crate::num::round(p[1]));
        if i < 0.0 || i > self.nx as f64 || m < self.m_min as f64 || m > self.m_end as f64 {
            return None;
        }
        Some((i as i64, m as i64))
    }
}

pub(super) fn hedge_name(i: i64, m: i64) -> String {
    format!(
        "row line s = {m}, x ∈ [{i}, {}] (between base faces col {i}, rows {} and {m})",
        i + 1,
        m - 1
    )
}

pub(super) fn vedge_name(i: i64, m: i64) -> String {
    format!(
        "column line x = {i}, s ∈ [{m}, {}] (between base faces cols {} and {i}, row {m})",
        m + 1,
        i - 1
    )
}

pub(super) fn fmt_pt(p: [f64; 2]) -> String {
    format!("({}, {})", p[0], p[1])
}
