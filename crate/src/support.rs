//! Steps held by supports (DESIGN §3.5.1, issue #12). A column of S holds at most two new
//! patches between held ones: more would be a moving linkage (paper Fig. 4b). So a stair or a
//! stepped roof across the whole width — every column the same staircase of K treads and K
//! risers between the backdrop and the ground — grows into one or two steps (§3.4).
//!
//! Held instead by **coarser copies of itself** at one end. A column may keep any subset of
//! the steps (the union of the boxes from the backdrop to the risers kept): its treads and
//! risers lie in the planes of the stair's, so across the columns they are one patch each.
//! The coarsest support keeps one step: a box, held by the backdrop and the ground (Prop. 2,
//! rule 2). Each finer one keeps every second step of the next finer one, so every step it
//! adds lies between two held ones: its tread is joined to a held riser (or the backdrop) and
//! its riser to a held tread (or the ground) — rule 2 again, then rule 1 for the riser. The
//! stair itself comes last. ⌈log₂ K⌉ supports hold K steps, and each looks like the stair.
//!
//! Every card made so is kept only if the caller's `accept` (the verifier) passes it and the
//! error Σ|q − q0| (Eq. 3) falls: the verifier decides, as everywhere.

use serde::Serialize;

use crate::card::{plane, row_edge, Depths, EdgeKind, Orientation};

/// Most ranges tried per card (largest error first): each try costs a lattice layout and a
/// verification.
pub const MAX_TRIED: usize = 6;

/// Steps held across a range of columns.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Held {
    /// The columns of the range, first and one past the last.
    pub columns: (usize, usize),
    /// Treads of the staircase kept whole.
    pub steps: usize,
    /// Supports (coarser copies of the stair), the columns of each, and the end they stand at.
    pub supports: usize,
    pub support_cols: usize,
    pub at_left: bool,
}

/// The steps of one column of S0 if it is one staircase from the backdrop to the ground (no
/// cut in it): for each tread, its height z and the y of the riser in front of it, back to
/// front. `None` where a cut interrupts the column.
fn steps(col: &[i32], m_min: i32) -> Option<Vec<(i32, i32)>> {
    let mut planes: Vec<(Orientation, i32)> = Vec::new();
    for (t, &q) in col.iter().enumerate() {
        if t > 0 && row_edge(col[t - 1], q) == EdgeKind::Cut {
            return None;
        }
        let p = plane(m_min + t as i32, q);
        if planes.last() != Some(&p) {
            planes.push(p);
        }
    }
    // The backdrop (y = 0), then tread and riser by turns, then the ground (z = 0).
    let inner = planes.get(1..planes.len().checked_sub(1)?)?;
    let pairs: Vec<(i32, i32)> = inner.chunks_exact(2).map(|c| (c[0].1, c[1].1)).collect();
    (inner.len() % 2 == 0).then_some(pairs)
}

/// The column of the staircase made of the given steps (height, riser y; back to front):
/// the union of the boxes from the backdrop to each riser, each as high as its tread.
/// Each lattice row lies on one of its segments, the backdrop's and the ground's included.
fn column_of(steps: &[(i32, i32)], m_min: i32, rows: usize) -> Vec<i32> {
    // Segments as (vertical, plane offset, the row line s where the segment ends).
    let mut segments = Vec::with_capacity(2 * steps.len() + 2);
    let mut y = 0;
    for &(h, ry) in steps {
        segments.push((true, y, y - h));
        segments.push((false, h, ry - h));
        y = ry;
    }
    segments.push((true, y, y));
    segments.push((false, 0, i32::MAX));
    let mut k = 0;
    (0..rows as i32)
        .map(|t| {
            let m = m_min + t;
            while m >= segments[k].2 {
                k += 1;
            }
            let (vertical, c, _) = segments[k];
            if vertical {
                2 * (c - m - 1) + 1
            } else {
                2 * c
            }
        })
        .collect()
}

/// The supports of a staircase of `k` steps, coarsest first, as the steps each keeps
/// (indices): every second step of the next finer one, starting from the second, down to a
/// single step (a box, standing by itself).
fn coarser(k: usize) -> Vec<Vec<usize>> {
    let mut levels = vec![(0..k).collect::<Vec<usize>>()];
    while levels.last().expect("a level").len() > 1 {
        let next: Vec<usize> =
            levels.last().expect("a level").iter().skip(1).step_by(2).copied().collect();
        levels.push(next);
    }
    levels.remove(0);
    levels.reverse();
    levels
}

/// `s` with the staircase `stair` across columns a..b, held by its supports (coarsest
/// outermost), each `width` columns wide, at the left end or the right.
fn supported(
    s: &Depths,
    stair: &[(i32, i32)],
    (a, b): (usize, usize),
    width: usize,
    at_left: bool,
) -> Depths {
    let (m_min, rows) = (s.dims.m_min(), s.dims.rows());
    let mut columns: Vec<Vec<i32>> = coarser(stair.len())
        .iter()
        .map(|keep| {
            let kept: Vec<(i32, i32)> = keep.iter().map(|&j| stair[j]).collect();
            column_of(&kept, m_min, rows)
        })
        .collect();
    columns.push(column_of(stair, m_min, rows));
    let mut t = s.clone();
    for i in a..b {
        let j = if at_left { (i - a) / width } else { (b - 1 - i) / width };
        for (r, &q) in columns[j.min(columns.len() - 1)].iter().enumerate() {
            t.set(i, m_min + r as i32, q);
        }
    }
    t
}

fn error(s: &Depths, s0: &Depths, cols: std::ops::Range<usize>) -> u64 {
    cols.map(|i| {
        s.column(i)
            .iter()
            .zip(s0.column(i))
            .map(|(a, b)| (a - b).unsigned_abs() as u64)
            .sum::<u64>()
    })
    .sum()
}

/// Holds the steps of S0 where S lost them: over each maximal range of columns with one and
/// the same staircase in S0 (largest error of S first, at most [`MAX_TRIED`]), S becomes that
/// staircase with supports `width` columns wide at the left end, else at the right end, if
/// `accept` passes the card and its error falls. Returns the new S and the ranges held.
pub fn hold_steps(
    s0: &Depths,
    mut s: Depths,
    width: usize,
    accept: impl Fn(&Depths) -> bool,
) -> (Depths, Vec<Held>) {
    let width = width.max(1);
    let nx = s.cols();
    let m_min = s.dims.m_min();
    let mut ranges = Vec::new();
    let mut a = 0;
    while a < nx {
        let mut b = a + 1;
        while b < nx && s0.column(b) == s0.column(a) {
            b += 1;
        }
        let e = error(&s, s0, a..b);
        if e > 0 {
            ranges.push((e, a, b));
        }
        a = b;
    }
    ranges.sort_by(|x, y| y.0.cmp(&x.0).then(x.1.cmp(&y.1)));
    let mut held = Vec::new();
    let mut tried = 0;
    for &(_, a, b) in &ranges {
        let Some(stair) = steps(s0.column(a), m_min) else { continue };
        let levels = coarser(stair.len());
        if stair.is_empty() || b - a < (levels.len() + 1) * width {
            continue;
        }
        if tried == MAX_TRIED {
            break;
        }
        let before = error(&s, s0, 0..nx);
        for at_left in [true, false] {
            tried += 1;
            let t = supported(&s, &stair, (a, b), width, at_left);
            if error(&t, s0, 0..nx) < before && accept(&t) {
                s = t;
                let (steps, supports) = (stair.len(), levels.len());
                held.push(Held { columns: (a, b), steps, supports, support_cols: width, at_left });
                break;
            }
        }
    }
    (s, held)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::Vertices;
    use crate::layout;
    use crate::verify;

    /// S0 of a stair of `k` steps, `w` wide for a depth of 1, rising to the backdrop, at
    /// resolution 32.
    fn stair(k: usize, w: f32) -> Depths {
        let mut mesh = crate::import::Mesh::default();
        for s in 0..k {
            let y = 0.8 * (s + 1) as f32 / k as f32;
            let z = (k - s) as f32 / k as f32;
            crate::sample::push_box(&mut mesh, [0.0, 0.0, 0.0], [w, y, z]);
        }
        let o = crate::options::Options { resolution: 32, ..Default::default() };
        crate::visible::visible(&crate::voxelize::voxelize(&mesh, &o).expect("a grid"))
    }

    fn ok(t: &Depths) -> bool {
        verify::verify(&layout::build(t, &Vertices::lattice(t.dims), [210.0, 297.0], 10.0)).ok
    }

    #[test]
    fn the_steps_of_a_stair_rebuild_its_column() {
        let s0 = stair(4, 1.0);
        let i = s0.cols() / 2;
        let p = s0.column(i);
        let st = steps(p, s0.dims.m_min()).expect("one staircase");
        assert_eq!(st.len(), 4, "{st:?}");
        assert!(st.windows(2).all(|w| w[0].0 > w[1].0 && w[0].1 < w[1].1), "{st:?}");
        assert_eq!(column_of(&st, s0.dims.m_min(), p.len()), p);
        // The margin column is the backdrop and the ground alone.
        assert_eq!(steps(s0.column(0), s0.dims.m_min()), Some(vec![]));
    }

    #[test]
    fn supports_halve_the_steps_down_to_one() {
        assert_eq!(coarser(1), Vec::<Vec<usize>>::new());
        assert_eq!(coarser(2), vec![vec![1]]);
        assert_eq!(coarser(6), vec![vec![3], vec![1, 3, 5]]);
        assert_eq!(coarser(12), vec![vec![7], vec![3, 7, 11], vec![1, 3, 5, 7, 9, 11]]);
    }

    #[test]
    fn a_full_width_stair_is_held_by_supports_at_one_end() {
        let s0 = stair(6, 1.0);
        assert!(!ok(&s0), "the bare stair must not stand (it is a moving linkage)");
        let (s, _) = crate::realize::realize(&s0);
        let (held, h) = hold_steps(&s0, s.clone(), 3, ok);
        assert_eq!(h.len(), 1, "{h:?}");
        assert_eq!(h[0].steps, 6);
        assert!(ok(&held));
        // Every column past the two supports is the stair itself.
        let (a, b) = h[0].columns;
        for i in a + 6..b {
            assert_eq!(held.column(i), s0.column(i), "column {i}");
        }
        let nx = s0.cols();
        assert!(error(&held, &s0, 0..nx) < error(&s, &s0, 0..nx));
    }

    #[test]
    fn nothing_changes_when_the_verifier_refuses() {
        let s0 = stair(4, 1.0);
        let (s, _) = crate::realize::realize(&s0);
        let (t, h) = hold_steps(&s0, s.clone(), 3, |_| false);
        assert!(h.is_empty());
        assert_eq!(t, s);
    }

    #[test]
    fn a_range_too_narrow_for_its_supports_is_left() {
        let s0 = stair(4, 0.2);
        let (s, _) = crate::realize::realize(&s0);
        assert!(error(&s, &s0, 0..s0.cols()) > 0, "the narrow stair collapses too");
        let (t, h) = hold_steps(&s0, s.clone(), 3, ok);
        assert!(h.is_empty(), "{h:?}");
        assert_eq!(t, s);
    }

    // proptest is a native dev-dependency only.
    #[cfg(not(target_arch = "wasm32"))]
    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
        /// Any stair of 1 to 12 steps of random heights and depths, across a range of columns
        /// wide enough, stands held by its supports at either end, the stair whole.
        #[test]
        fn any_stair_wide_enough_is_held(
            rises in proptest::collection::vec((1i32..5, 1i32..5), 1..12),
            width in 1usize..4,
            extra in 0usize..6,
        ) {
            let k = rises.len();
            let h: i32 = rises.iter().map(|r| r.0).sum();
            let mut st = Vec::new();
            let (mut z, mut y) = (h, 0);
            for &(dz, dy) in &rises {
                y += dy;
                st.push((z, y));
                z -= dz;
            }
            let levels = coarser(k).len();
            let nx = (levels + 1) * width + extra + 2;
            let dims = crate::card::GridDims { nx, ny: y as usize + 2, nz: h as usize + 2 };
            let mut s0 = Depths::new(dims, 0);
            let rows = dims.rows();
            for i in 0..nx {
                let col = if i == 0 || i == nx - 1 { column_of(&[], dims.m_min(), rows) } else { column_of(&st, dims.m_min(), rows) };
                for (t, q) in col.into_iter().enumerate() {
                    s0.set(i, dims.m_min() + t as i32, q);
                }
            }
            proptest::prop_assert_eq!(steps(s0.column(1), dims.m_min()), Some(st.clone()));
            // The construction stands at either end, whatever S was (here the bare S0).
            for at_left in [true, false] {
                let t = supported(&s0, &st, (1, nx - 1), width, at_left);
                proptest::prop_assert!(ok(&t), "steps {:?} at_left {}", st, at_left);
                let inner = if at_left { nx - 2 } else { 1 };
                proptest::prop_assert_eq!(t.column(inner), s0.column(inner));
            }
            // And whatever it returns verifies.
            let (s, _) = crate::realize::realize(&s0);
            let (held, h) = hold_steps(&s0, s, width, ok);
            proptest::prop_assert!(ok(&held));
            proptest::prop_assert!(h.len() <= 1);
        }
    }
}
