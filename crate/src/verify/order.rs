//! Check 5: a patch ordering of Proposition 2 exists.

use super::faces::Cells;
use super::patches::Topology;
use super::sheet::{Plane, Sheet, E_MOUNTAIN, E_VALLEY};
use std::collections::VecDeque;

/// Patch adjacency (patches joined by a fold) in compressed rows.
pub(super) struct Adjacency {
    pub(super) start: Vec<u32>,
    list: Vec<u32>,
}

impl Adjacency {
    pub(super) fn new(n: usize, pairs: &[(u32, u32)]) -> Self {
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
    pub(super) fn of(&self, p: u32) -> &[u32] {
        &self.list[self.start[p as usize] as usize..self.start[p as usize + 1] as usize]
    }
}

/// Hinges between patches — every fold edge, by its pair of patches (smaller first) and its
/// (y, z) line, without repeats — and the patch adjacency they make.
pub(super) fn patch_graph(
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
pub(super) fn prop2_order(planes: &[Plane], adj: &Adjacency, fixed: &[u32]) -> Vec<bool> {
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
