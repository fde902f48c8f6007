//! The visible surface S0 (paper §5.1, DESIGN §3.3): for each base face, the model face of
//! largest depth q — the one seen first looking along (0, −1, −1). One face per base face, so
//! S0 pops up without self-intersection (Prop. 1).

use crate::card::{q_min, Depths};
use crate::voxelize::{for_bits, Voxels};

/// S0 of a voxel grid. A marked cell (i, j, k) on diagonal m = j − k offers its bottom and
/// front faces (q = 2k, 2k + 1) to row m and its back and top faces (q = 2k + 1, 2k + 2) to
/// row m − 1; ground and backdrop faces are always model faces.
pub fn visible(vox: &Voxels) -> Depths {
    let dims = vox.dims;
    let mut s0 = Depths::new(dims, 0);
    for i in 0..dims.nx {
        for m in s0.rows() {
            s0.set(i, m, q_min(m));
        }
    }
    // Column by column, a word at a time: a cell's front face (row m, q = 2k + 1) is beaten
    // by the cell above and behind it, (i, j + 1, k + 1), whose front face is in the same row
    // and nearer (2k + 3); its top face (row m − 1, q = 2k + 2) by the cell above it,
    // (i, j, k + 1), whose front face lies in that row at 2k + 3. Only the cells not beaten
    // are offered: the same maxima as offering every cell.
    let words = vox.column_words();
    let (mut col, mut behind, mut front, mut top) =
        (vec![0u64; words], vec![0u64; words], vec![0u64; words], vec![0u64; words]);
    // Bit k of the result is bit k + 1 of `x`.
    let shifted = |x: &[u64], k: usize| x[k] >> 1 | x.get(k + 1).map_or(0, |n| n << 63);
    for i in 0..dims.nx {
        vox.column(i, 0, &mut behind);
        for j in 0..dims.ny {
            std::mem::swap(&mut col, &mut behind);
            if j + 1 < dims.ny {
                vox.column(i, j + 1, &mut behind);
            } else {
                behind.fill(0);
            }
            for w in 0..words {
                front[w] = col[w] & !shifted(&behind, w);
                top[w] = col[w] & !shifted(&col, w);
            }
            for_bits(&front, |k| {
                let (m, k) = (j as i32 - k as i32, k as i32);
                if s0.get(i, m) < 2 * k + 1 {
                    s0.set(i, m, 2 * k + 1);
                }
            });
            for_bits(&top, |k| {
                let (m, k) = (j as i32 - k as i32, k as i32);
                if m > dims.m_min() && s0.get(i, m - 1) < 2 * k + 2 {
                    s0.set(i, m - 1, 2 * k + 2);
                }
            });
        }
    }
    s0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::card::GridDims;

    /// S0 offering every marked cell's faces, as the paper states it.
    fn every_cell(vox: &Voxels) -> Depths {
        let dims = vox.dims;
        let mut s0 = Depths::new(dims, 0);
        for i in 0..dims.nx {
            for m in s0.rows() {
                s0.set(i, m, q_min(m));
            }
        }
        vox.for_each(|i, j, k| {
            let (m, k) = (j as i32 - k as i32, k as i32);
            if s0.get(i, m) < 2 * k + 1 {
                s0.set(i, m, 2 * k + 1);
            }
            if m > dims.m_min() && s0.get(i, m - 1) < 2 * k + 2 {
                s0.set(i, m - 1, 2 * k + 2);
            }
        });
        s0
    }

    #[test]
    fn the_cells_not_beaten_give_the_surface_of_every_cell() {
        for (seed, dims) in
            [(3, GridDims { nx: 4, ny: 30, nz: 70 }), (4, GridDims { nx: 3, ny: 9, nz: 129 })]
        {
            let v = crate::voxelize::tests::random_grid(dims, seed);
            assert_eq!(visible(&v), every_cell(&v));
        }
        let mesh = crate::sample::deep_building();
        let o = crate::Options { resolution: 40, ..Default::default() };
        let v = crate::voxelize::voxelize(&mesh, &o).unwrap();
        assert_eq!(visible(&v), every_cell(&v));
    }

    #[test]
    fn empty_grid_is_ground_and_backdrop() {
        let v = Voxels::empty(GridDims { nx: 3, ny: 4, nz: 3 });
        let s0 = visible(&v);
        for m in s0.rows() {
            assert_eq!(s0.get(1, m), q_min(m));
        }
    }

    #[test]
    fn one_cell_shows_its_top_and_front() {
        let mut v = Voxels::empty(GridDims { nx: 3, ny: 4, nz: 3 });
        v.set(1, 1, 0); // on the ground, one cell from the backdrop
        let s0 = visible(&v);
        assert_eq!(s0.get(1, 1), 1); // its front face
        assert_eq!(s0.get(1, 0), 2); // its top face
        assert_eq!(s0.get(1, 2), 0); // ground in front
        assert_eq!(s0.get(1, -1), 1); // backdrop behind
        assert_eq!(s0.get(0, 0), 0);
    }
}
