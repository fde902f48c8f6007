//! The visible surface S0 (paper §5.1, DESIGN §3.3): for each base face, the model face of
//! largest depth q — the one seen first looking along (0, −1, −1). One face per base face, so
//! S0 pops up without self-intersection (Prop. 1).

use crate::card::{q_min, Depths};
use crate::voxelize::Voxels;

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
    vox.for_each(|i, j, k| {
        let m = j as i32 - k as i32;
        let k = k as i32;
        if s0.get(i, m) < 2 * k + 1 {
            s0.set(i, m, 2 * k + 1);
        }
        if m > dims.m_min() && s0.get(i, m - 1) < 2 * k + 2 {
            s0.set(i, m - 1, 2 * k + 2);
        }
    });
    s0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::card::GridDims;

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
