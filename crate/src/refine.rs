//! Geometric refinement (paper §5.3, DESIGN §3.5): Laplacian smoothing of the cut lines on the
//! layout, one vertex at a time, each vertex kept in its safe zone — a square of half-width
//! [`SAFE`] around its lattice point, or a segment along X for a vertex on a fold line. The
//! 3D patch boundaries follow by lifting each moved vertex onto its faces' planes
//! (`card::lift`), which moves a point of a horizontal patch by (Δx, Δs, 0) and of a vertical
//! one by (Δx, 0, −Δs), as the paper describes.

use crate::card::{patch_ids, plane, q_min, Depths, Orientation};
use crate::lattice::{cut_graph, Vertices};

/// Half-width of a safe zone, in cells: under half a cell, so faces stay simple and disjoint.
pub const SAFE: f64 = 0.4;

/// Smooths the cut lines of card `s` with `passes` Gauss–Seidel Laplacian sweeps.
/// Vertices where cuts meet or end stay fixed; the others move towards the middle of their
/// two neighbours along the cut, clamped to their safe zones.
pub fn refine(s: &Depths, passes: u32) -> Vertices {
    let mut v = Vertices::lattice(s.dims);
    if passes == 0 {
        return v;
    }
    let g = cut_graph(s, &v);
    let movable: Vec<usize> = (0..v.pos.len()).filter(|&k| g.deg[k] == 2).collect();
    let home = v.pos.clone();
    for _ in 0..passes {
        for &k in &movable {
            let [a, b, ..] = g.nbr[k];
            let (pa, pb) = (v.pos[a as usize], v.pos[b as usize]);
            let target = [(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0];
            let h = home[k];
            let x = target[0].clamp(h[0] - SAFE, h[0] + SAFE);
            let y = if g.on_fold[k] { h[1] } else { target[1].clamp(h[1] - SAFE, h[1] + SAFE) };
            v.pos[k] = [x, y];
        }
    }
    v
}

/// Removes slivers: patches narrower than `min_cells` cells across X or along s (too thin
/// to cut and fold). Each sliver's faces are set to continue the plane of the neighbour it
/// borders most. If `accept` (the verifier, from the caller) passes the card changed that
/// way, it is kept; otherwise S is grown again (with `path_weight`) from a copy of S0 that
/// asks the same of those faces, which keeps every guarantee of region growing (Prop. 2).
/// That growing reuses the path prices in `memo` (from growing `s0`) of the runs the
/// change leaves alone. Returns the new S and how many slivers were merged.
pub fn merge_slivers(
    s0: &Depths,
    s: Depths,
    min_cells: usize,
    path_weight: f64,
    memo: &mut crate::realize::PathMemo,
    accept: impl Fn(&Depths) -> bool,
) -> (Depths, usize) {
    if min_cells <= 1 {
        return (s, 0);
    }
    let mut direct = s.clone();
    let mut target = s0.clone();
    let mut merged = 0;
    for faces in &slivers(&s, min_cells) {
        if let Some(q_of) = widest_neighbour(&s, faces) {
            merged += 1;
            for &(i, m) in faces {
                let q = q_of(i, m);
                direct.set(i, m, q);
                target.set(i, m, q);
            }
        }
    }
    if direct == s {
        return (s, 0);
    }
    if accept(&direct) {
        return (direct, merged);
    }
    memo.keep_where_equal(s0, &target);
    (crate::realize::realize_memo(&target, path_weight, memo).0, merged)
}

/// The faces of every patch (other than ground and backdrop) whose longest run of faces in a
/// row, or in a column, is shorter than `min_cells`.
fn slivers(s: &Depths, min_cells: usize) -> Vec<Vec<(usize, i32)>> {
    let d = s.dims;
    let rows = d.rows();
    let (ids, count) = patch_ids(s);
    let at = |i: usize, t: usize| ids[i * rows + t] as usize;
    let mut run_x = vec![0usize; count];
    let mut run_s = vec![0usize; count];
    for t in 0..rows {
        let mut len = 0;
        for i in 0..d.nx {
            len = if i > 0 && at(i - 1, t) == at(i, t) { len + 1 } else { 1 };
            let p = at(i, t);
            run_x[p] = run_x[p].max(len);
        }
    }
    for i in 0..d.nx {
        let mut len = 0;
        for t in 0..rows {
            len = if t > 0 && at(i, t - 1) == at(i, t) { len + 1 } else { 1 };
            let p = at(i, t);
            run_s[p] = run_s[p].max(len);
        }
    }
    let (ground, backdrop) = (at(0, rows - 1), at(0, 0));
    let mut out: Vec<Vec<(usize, i32)>> = vec![Vec::new(); count];
    for i in 0..d.nx {
        for t in 0..rows {
            let p = at(i, t);
            if p != ground && p != backdrop && (run_x[p] < min_cells || run_s[p] < min_cells) {
                out[p].push((i, t as i32 + d.m_min()));
            }
        }
    }
    out.into_iter().filter(|f| !f.is_empty()).collect()
}

/// How a sliver's faces continue the plane of the neighbour patch it borders most: the same
/// depth across columns, the plane continued across rows.
fn widest_neighbour(s: &Depths, faces: &[(usize, i32)]) -> Option<impl Fn(usize, i32) -> i32> {
    use std::collections::HashMap;
    let d = s.dims;
    let inside: std::collections::HashSet<(usize, i32)> = faces.iter().copied().collect();
    // Count shared edges per neighbouring plane (orientation and offset).
    let mut votes: HashMap<(Orientation, i32), usize> = HashMap::new();
    for &(i, m) in faces {
        let mut vote = |ni: usize, nm: i32| {
            if ni < d.nx && nm >= d.m_min() && nm < d.m_end() && !inside.contains(&(ni, nm)) {
                *votes.entry(plane(nm, s.get(ni, nm))).or_default() += 1;
            }
        };
        vote(i.wrapping_sub(1), m);
        vote(i + 1, m);
        vote(i, m - 1);
        vote(i, m + 1);
    }
    let (&(o, c), _) = votes
        .iter()
        .max_by_key(|(&k, &v)| (v, std::cmp::Reverse(k.1), k.0 == Orientation::Horizontal))?;
    Some(move |_i: usize, m: i32| -> i32 {
        let q = match o {
            Orientation::Horizontal => 2 * c,
            // Vertical plane y = c holds, in row m, the face with ⌊q/2⌋ = c − m − 1.
            Orientation::Vertical => 2 * (c - m - 1) + 1,
        };
        q.clamp(q_min(m), d.q_max(m))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The realized card of a sphere: its outline gives cut lines with stair steps.
    fn staircase() -> Depths {
        let mesh = crate::sample::sphere([0.0, 0.5, 0.0], 0.5, 24);
        let opts = crate::Options { resolution: 24, ..Default::default() };
        let vox = crate::voxelize::voxelize(&mesh, &opts).unwrap();
        crate::realize::realize(&crate::visible::visible(&vox)).0
    }

    #[test]
    fn vertices_stay_in_their_safe_zones_and_fold_vertices_move_along_x() {
        let s = staircase();
        let v = refine(&s, 50);
        let lattice = Vertices::lattice(s.dims);
        let g = cut_graph(&s, &lattice);
        let mut moved = 0;
        for k in 0..v.pos.len() {
            let (p, h) = (v.pos[k], lattice.pos[k]);
            assert!((p[0] - h[0]).abs() <= SAFE + 1e-12 && (p[1] - h[1]).abs() <= SAFE + 1e-12);
            if g.on_fold[k] {
                assert_eq!(p[1], h[1]);
            }
            if g.deg[k] != 2 {
                assert_eq!(p, h, "junctions and ends stay put");
            }
            moved += (p != h) as usize;
        }
        assert!(moved > 0, "the staircase's corners are smoothed");
    }

    #[test]
    fn slivers_are_merged_and_the_card_stays_realizable() {
        // A box with a one-column-wide pillar in front of it.
        let mesh = crate::sample::boxes(&[
            ([0.0, 0.0, 0.0], [1.0, 0.6, 0.4]),
            ([0.48, 0.0, 0.4], [0.52, 0.5, 0.6]),
        ]);
        let opts = crate::Options { resolution: 32, ..Default::default() };
        let vox = crate::voxelize::voxelize(&mesh, &opts).unwrap();
        let s0 = crate::visible::visible(&vox);
        let (s, _) = crate::realize::realize(&s0);
        assert!(!slivers(&s, 3).is_empty(), "the pillar is a sliver at 3 cells");
        let ok = |t: &Depths| {
            crate::verify::verify(&crate::layout::build(
                t,
                &Vertices::lattice(t.dims),
                [210.0, 297.0],
                10.0,
            ))
            .ok
        };
        let memo = &mut crate::realize::PathMemo::default();
        let (t, merged) = merge_slivers(&s0, s.clone(), 3, 1.0, memo, ok);
        assert!(merged > 0);
        assert!(slivers(&t, 3).len() < slivers(&s, 3).len());
        let layout = crate::layout::build(&t, &Vertices::lattice(t.dims), [210.0, 297.0], 10.0);
        let r = crate::verify::verify(&layout);
        assert!(r.ok, "{:?}", r.problems);
        // Nothing to do at one cell.
        assert_eq!(merge_slivers(&s0, s.clone(), 1, 1.0, memo, ok), (s.clone(), 0));
        // Refusing the direct merge still merges, by growing again.
        let (u, n) = merge_slivers(&s0, s.clone(), 3, 1.0, memo, |_| false);
        assert!(n > 0 && ok(&u));
        assert!(slivers(&u, 3).len() < slivers(&s, 3).len());
    }

    #[test]
    fn zero_passes_is_the_lattice() {
        let s = staircase();
        assert_eq!(refine(&s, 0).pos, Vertices::lattice(s.dims).pos);
    }
}
