//! Geometric refinement (paper §5.3, DESIGN §3.5): Laplacian smoothing of the cut lines on the
//! layout, one vertex at a time, each vertex kept in its safe zone — a square of half-width
//! [`SAFE`] around its lattice point, or a segment along X for a vertex on a fold line. The
//! 3D patch boundaries follow by lifting each moved vertex onto its faces' planes
//! (`card::lift`), which moves a point of a horizontal patch by (Δx, Δs, 0) and of a vertical
//! one by (Δx, 0, −Δs), as the paper describes.

use crate::card::{patch_ids, plane, q_min, Depths, Orientation};
use crate::lattice::{cut_graph, CutGraph, Vertices};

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
    smooth(&mut v, &g, passes, SAFE);
    v
}

/// The Gauss–Seidel sweeps of [`refine`] (and of [`straighten`], in its wider zones): each
/// vertex of degree 2, in index order, to the middle of its two cut neighbours, clamped to
/// |Δx|, |Δs| ≤ `safe` about its lattice point, and Δs = 0 on a fold line.
fn smooth(v: &mut Vertices, g: &CutGraph, passes: u32, safe: f64) {
    let movable: Vec<usize> = (0..v.pos.len()).filter(|&k| g.deg[k] == 2).collect();
    smooth_some(v, g, passes, safe, &movable);
}

/// [`smooth`] of the vertices `some` (movable, in index order) only. Each moves between its
/// two cut neighbours, which lie on its chain (movable, or fixed at their lattice points): a
/// chain smoothed alone ends where [`smooth`] of the whole card puts it, bit for bit.
fn smooth_some(v: &mut Vertices, g: &CutGraph, passes: u32, safe: f64, some: &[usize]) {
    // The movable vertices with their lattice points (a few of all the vertices).
    let movable: Vec<(usize, [f64; 2])> = some.iter().map(|&k| (k, v.pos[k])).collect();
    // Each pass moves every vertex from its neighbours' places before the pass (Jacobi), so
    // the result does not depend on the vertices' order: a cut and its mirror image are
    // smoothed alike (DESIGN §3.5, symmetry).
    let mut next = vec![[0.0; 2]; movable.len()];
    for _ in 0..passes {
        for (n, &(k, h)) in next.iter_mut().zip(&movable) {
            let [a, b, ..] = g.nbr[k];
            let (pa, pb) = (v.pos[a as usize], v.pos[b as usize]);
            let target = [(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0];
            let x = target[0].clamp(h[0] - safe, h[0] + safe);
            let y = if g.on_fold[k] { h[1] } else { target[1].clamp(h[1] - safe, h[1] + safe) };
            *n = [x, y];
        }
        for (&(k, _), &p) in movable.iter().zip(&next) {
            v.pos[k] = p;
        }
    }
}

/// Half-width of a safe zone for straightened cut lines (`straighten`), in cells: beyond
/// [`SAFE`], still under the half cell the verifier allows (DESIGN §4, check 1), so faces stay
/// simple and disjoint and every face keeps at least a tenth of a cell each way.
pub const STRAIGHT_SAFE: f64 = 0.45;

/// Where a card's cut-line vertices go: Laplacian smoothing with `smoothing` passes
/// ([`refine`]), or, with `straight`, straight runs ([`straighten`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CutLines {
    pub smoothing: u32,
    pub straight: bool,
}

/// The vertices of card `s` with its cut lines drawn as `c` asks.
pub fn place(s: &Depths, c: CutLines) -> Vertices {
    place_with_graph(s, c).0
}

/// [`place`], and the cut graph it moved the vertices along (the graph depends on `s` alone:
/// `layout::build_on` takes it instead of making it again).
pub(crate) fn place_with_graph(s: &Depths, c: CutLines) -> (Vertices, CutGraph) {
    let mut v = Vertices::lattice(s.dims);
    let g = cut_graph(s, &v);
    if c.straight {
        straighten_on(&mut v, &g, c.smoothing);
    } else if c.smoothing > 0 {
        smooth(&mut v, &g, c.smoothing, SAFE);
    }
    (v, g)
}

/// [`place_with_graph`] with the model's outlines ([`crate::outline`]): the vertices whose
/// place the model defines (but those marked `off`, which may be empty) go there first and
/// stay; smoothing and straightening place the others between them. Straightening keeps a
/// placed vertex within [`OUTLINE_SLACK`] of its target, so a straight edge of the model,
/// read a pixel this way or that, is one segment.
pub(crate) fn place_on_model(
    s: &Depths,
    c: CutLines,
    model: Option<(&crate::outline::Outlines, &[bool])>,
) -> (Vertices, CutGraph) {
    let Some((o, off)) = model else { return place_with_graph(s, c) };
    let mut v = Vertices::lattice(s.dims);
    let g = cut_graph(s, &v);
    let safe = if c.straight { STRAIGHT_SAFE } else { SAFE };
    let mut t = crate::outline::targets(s, &g, &v, o, safe);
    for (k, _) in off.iter().enumerate().filter(|(_, &b)| b) {
        t[k] = [f64::NAN; 2];
    }
    let mut pinned = vec![false; v.pos.len()];
    for (k, t) in t.iter().enumerate() {
        if t[0].is_finite() || t[1].is_finite() {
            let h = v.pos[k];
            v.pos[k] = [
                if t[0].is_finite() { t[0] } else { h[0] },
                if t[1].is_finite() { t[1] } else { h[1] },
            ];
            pinned[k] = true;
        }
    }
    let free: Vec<usize> = (0..v.pos.len()).filter(|&k| g.deg[k] == 2 && !pinned[k]).collect();
    smooth_some(&mut v, &g, c.smoothing, safe, &free);
    if c.straight {
        let (rows, m_min) = (v.dims.rows() + 1, v.dims.m_min() as f64);
        let home = |k: usize| [(k / rows) as f64, (k % rows) as f64 + m_min];
        let placed = v.pos.clone();
        let zone = |k: usize| {
            let h = home(k);
            let half = [STRAIGHT_SAFE, if g.on_fold[k] { 0.0 } else { STRAIGHT_SAFE }];
            if !pinned[k] {
                return (h, half);
            }
            // The target's slack, inside the safe zone (an axis without a target: the zone;
            // the vertex is at its lattice point along it).
            let p = placed[k];
            let mut c = [0.0; 2];
            let mut w = [0.0; 2];
            for ax in 0..2 {
                let slack = if t[k][ax].is_finite() { OUTLINE_SLACK } else { half[ax] };
                let lo = (p[ax] - slack).max(h[ax] - half[ax]);
                let hi = (p[ax] + slack).min(h[ax] + half[ax]);
                c[ax] = (lo + hi) / 2.0;
                w[ax] = ((hi - lo) / 2.0).max(0.0);
            }
            (c, w)
        };
        simplify_chains_in(&mut v, &chains(&g), zone);
    }
    (v, g)
}

/// How far straightening may move a vertex from the model's edge, cells: about the depth
/// maps' pixel ([`crate::outline`]).
pub const OUTLINE_SLACK: f64 = 0.1;

/// A card's cut-line vertices as [`place_with_graph`] places them, with the graph they were
/// placed along: what [`place_again`] starts from for a change of that card.
pub(crate) struct Placed {
    pub v: Vertices,
    pub g: CutGraph,
}

/// [`place_with_graph`] of card `t`, a change of the card `before` was placed for (the same
/// grid): only the chains of cut lines the change touches are placed again, the others keep
/// their vertices. Each chain is smoothed and straightened on its own ([`smooth_some`],
/// [`simplify_chains`]), so the vertices are the same, bit for bit, as placing `t` whole.
pub(crate) fn place_again(t: &Depths, c: CutLines, before: &Placed) -> Placed {
    let lattice = Vertices::lattice(t.dims);
    let g = cut_graph(t, &lattice);
    if (!c.straight && c.smoothing == 0) || before.v.dims != t.dims {
        let (v, g) = place_with_graph(t, c);
        return Placed { v, g };
    }
    let b = &before.g;
    let changed =
        |k: usize| g.deg[k] != b.deg[k] || g.nbr[k] != b.nbr[k] || g.on_fold[k] != b.on_fold[k];
    let mut v = before.v.clone();
    for k in 0..g.deg.len() {
        if g.deg[k] != 2 {
            v.pos[k] = lattice.pos[k];
        }
    }
    let redo: Vec<Chain> = chains(&g)
        .into_iter()
        .filter(|(a, ch, z)| changed(*a) || changed(*z) || ch.iter().any(|&k| changed(k)))
        .collect();
    // A closed loop's first vertex is movable too.
    let loop_start = |ch: &Chain| (ch.0 == ch.2 && g.deg[ch.0] == 2).then_some(ch.0);
    let mut some: Vec<usize> =
        redo.iter().flat_map(|ch| ch.1.iter().copied().chain(loop_start(ch))).collect();
    some.sort_unstable();
    for &k in &some {
        v.pos[k] = lattice.pos[k];
    }
    if c.straight {
        smooth_some(&mut v, &g, c.smoothing, STRAIGHT_SAFE, &some);
        simplify_chains(&mut v, &g, &redo);
    } else {
        smooth_some(&mut v, &g, c.smoothing, SAFE, &some);
    }
    debug_assert!(
        v.pos
            .iter()
            .zip(&place(t, c).pos)
            .all(|(a, b)| a[0].to_bits() == b[0].to_bits() && a[1].to_bits() == b[1].to_bits()),
        "place_again differs from place"
    );
    Placed { v, g }
}

/// Straightens the cut lines of card `s`: the cut lines are first smoothed as [`refine`]
/// does, with `passes` sweeps and safe zones of half-width [`STRAIGHT_SAFE`] (a segment along
/// X on a fold line); then each chain of movable vertices (degree 2 in the cut graph) between
/// two fixed ones (junctions and ends, at their lattice points) is simplified, Douglas–Peucker
/// fashion, into as few straight segments as the zones allow: a segment stands for a stretch
/// of the chain when it passes through every vertex's zone in turn (the vertices then move
/// onto it), else the stretch is split at the vertex farthest from it, which keeps its smoothed
/// place. A staircase becomes one straight cut wherever its zones admit one; a curve, a few
/// segments. A closed loop of movable vertices starts and ends at its first vertex.
pub fn straighten(s: &Depths, passes: u32) -> Vertices {
    let mut v = Vertices::lattice(s.dims);
    let g = cut_graph(s, &v);
    straighten_on(&mut v, &g, passes);
    v
}

/// [`straighten`] of the lattice vertices `v` along their cut graph `g`.
fn straighten_on(v: &mut Vertices, g: &CutGraph, passes: u32) {
    smooth(v, g, passes, STRAIGHT_SAFE);
    simplify_chains(v, g, &chains(g));
}

/// A chain of the cut graph: a fixed vertex (a junction or an end), the movable vertices
/// (degree 2) from it along one of its cut edges, and the fixed vertex that ends them; a
/// closed loop of movable vertices starts and ends at its first vertex.
type Chain = (usize, Vec<usize>, usize);

/// Every chain of `g`, each once: walked from its fixed vertex of the lower index along its
/// cut edges in `g`'s order, then the closed loops from their first vertex.
fn chains(g: &CutGraph) -> Vec<Chain> {
    let n = g.deg.len();
    let mut done = vec![false; n];
    // Walks from fixed vertex `from` along its neighbour `first` to the next fixed vertex (or
    // back to `from` around a loop): the vertices in between.
    let walk = |from: usize, first: usize, done: &mut Vec<bool>| -> (Vec<usize>, usize) {
        let (mut prev, mut cur) = (from, first);
        let mut chain = Vec::new();
        while g.deg[cur] == 2 && cur != from && !done[cur] {
            done[cur] = true;
            chain.push(cur);
            let [a, b, ..] = g.nbr[cur];
            let next = if a as usize == prev { b as usize } else { a as usize };
            (prev, cur) = (cur, next);
        }
        (chain, cur)
    };
    let mut chains: Vec<(usize, Vec<usize>, usize)> = Vec::new();
    for k in 0..n {
        if g.deg[k] == 0 || g.deg[k] == 2 {
            continue;
        }
        for e in 0..(g.deg[k] as usize).min(4) {
            let first = g.nbr[k][e] as usize;
            if g.deg[first] == 2 && !done[first] {
                let (chain, end) = walk(k, first, &mut done);
                chains.push((k, chain, end));
            }
        }
    }
    // Closed loops: every vertex movable; the first one seen stays where smoothing put it.
    for k in 0..n {
        if g.deg[k] == 2 && !done[k] {
            done[k] = true;
            let (chain, _) = walk(k, g.nbr[k][0] as usize, &mut done);
            chains.push((k, chain, k));
        }
    }
    chains
}

/// The Douglas–Peucker part of [`straighten`] on `chains` of `g`, smoothed already: each
/// chain on its own, from its start.
fn simplify_chains(v: &mut Vertices, g: &CutGraph, chains: &[Chain]) {
    let half = |k: usize| [STRAIGHT_SAFE, if g.on_fold[k] { 0.0 } else { STRAIGHT_SAFE }];
    let (rows, m_min) = (v.dims.rows() + 1, v.dims.m_min() as f64);
    let home = |k: usize| [(k / rows) as f64, (k % rows) as f64 + m_min];
    simplify_chains_in(v, chains, |k| (home(k), half(k)));
}

/// [`simplify_chains`] with each movable vertex's zone (centre, half-widths) given.
fn simplify_chains_in(
    v: &mut Vertices,
    chains: &[Chain],
    zone: impl Fn(usize) -> ([f64; 2], [f64; 2]),
) {
    let mut pts = Vec::new();
    for (start, chain, end) in chains {
        let (start, end) = (*start, *end);
        pts.clear();
        pts.push(v.pos[start]);
        pts.extend(chain.iter().map(|&k| v.pos[k]));
        pts.push(v.pos[end]);
        let zones: Vec<([f64; 2], [f64; 2])> = std::iter::once((v.pos[start], [0.0; 2]))
            .chain(chain.iter().map(|&k| zone(k)))
            .chain(std::iter::once((v.pos[end], [0.0; 2])))
            .collect();
        simplify_chain(&mut pts, &zones, 0, zones.len() - 1);
        for (&k, p) in chain.iter().zip(&pts[1..]) {
            v.pos[k] = *p;
        }
    }
}

/// Douglas–Peucker within the zones ([`straighten`]): points `a + 1 .. b` of `pts` onto the
/// segment from `pts[a]` to `pts[b]` if it passes through each one's zone (centre, half-widths)
/// in turn, else the stretch split at the point farthest from the segment. The stretches are
/// worked through from a list, not by recursion (a long cut could split many times).
fn simplify_chain(pts: &mut [[f64; 2]], zones: &[([f64; 2], [f64; 2])], a: usize, b: usize) {
    let mut work = vec![(a, b)];
    while let Some((a, b)) = work.pop() {
        if b > a + 1 {
            simplify_stretch(pts, zones, a, b, &mut work);
        }
    }
}

/// One stretch of [`simplify_chain`]: straightened, or split into two stretches for `work`.
fn simplify_stretch(
    pts: &mut [[f64; 2]],
    zones: &[([f64; 2], [f64; 2])],
    a: usize,
    b: usize,
    work: &mut Vec<(usize, usize)>,
) {
    let (p, q) = (pts[a], pts[b]);
    let d = [q[0] - p[0], q[1] - p[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    // The segment's parameter interval inside each zone, in order (non-decreasing picks).
    let mut on = Vec::with_capacity(b - a - 1);
    let mut prev = 0.0f64;
    let mut fits = len2 > 1e-18;
    for &(c, h) in &zones[a + 1..b] {
        if !fits {
            break;
        }
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for ax in 0..2 {
            let (lo, hi) = (c[ax] - h[ax] - p[ax], c[ax] + h[ax] - p[ax]);
            if d[ax].abs() > 1e-12 {
                let (u, w) = (lo / d[ax], hi / d[ax]);
                t0 = t0.max(u.min(w));
                t1 = t1.min(u.max(w));
            } else if lo > 1e-12 || hi < -1e-12 {
                t1 = -1.0; // parallel to this side of the zone, outside it
            }
        }
        // Nearest the zone's centre, never behind the point before.
        let want = ((c[0] - p[0]) * d[0] + (c[1] - p[1]) * d[1]) / len2.max(1e-18);
        let lo = t0.max(prev);
        if lo > t1 + 1e-12 {
            fits = false;
        } else {
            let t = want.max(lo).min(t1.max(lo));
            prev = t;
            on.push(t);
        }
    }
    if fits {
        for (k, t) in (a + 1..b).zip(on) {
            let (c, h) = zones[k];
            let x = [p[0] + t * d[0], p[1] + t * d[1]];
            pts[k] = [x[0].clamp(c[0] - h[0], c[0] + h[0]), x[1].clamp(c[1] - h[1], c[1] + h[1])];
        }
        return;
    }
    // Split at the point farthest from the segment (from p, for a closed loop's zero segment).
    // Of points as far, the one nearest the stretch's middle, and both when two are as near:
    // the split does not depend on which end the chain starts from, so a cut and its mirror
    // image are straightened alike (DESIGN §3.5, symmetry).
    let dist = |k: usize| {
        let w = [pts[k][0] - p[0], pts[k][1] - p[1]];
        if len2 > 1e-18 {
            (w[0] * d[1] - w[1] * d[0]).abs()
        } else {
            w[0] * w[0] + w[1] * w[1]
        }
    };
    let top = (a + 1..b).map(dist).fold(f64::NEG_INFINITY, f64::max);
    let tol = 1e-9 * top.abs().max(1e-9);
    let off_middle = |k: usize| (2 * k).abs_diff(a + b);
    let near = (a + 1..b).filter(|&k| dist(k) >= top - tol).map(off_middle).min().unwrap_or(0);
    let mut cuts = [a + b - (a + b + near) / 2, (a + b + near) / 2];
    if cuts[0] == cuts[1] || dist(cuts[0]) < top - tol || dist(cuts[1]) < top - tol {
        // One split: the middle point, or the one of the two that is as far.
        let k = if dist(cuts[1]) >= top - tol { cuts[1] } else { cuts[0] };
        cuts = [k, k];
    }
    let (k0, k1) = (cuts[0].clamp(a + 1, b - 1), cuts[1].clamp(a + 1, b - 1));
    work.push((k1, b));
    if k1 > k0 {
        work.push((k0, k1));
    }
    work.push((a, k0));
}

/// What the detail pass merges (DESIGN §3.5, paper §5.3's minimum feature and more): a patch
/// is merged into the neighbouring plane it borders most when it is
/// - a **sliver**: its longest run of faces in a row, or in a column, is under `min_cells`;
/// - **narrow**: the shorter side of its bounding box, measured on the layout smoothed with
///   `cuts` (smoothing moves cut vertices up to [`SAFE`] either way, straightening up to
///   [`STRAIGHT_SAFE`]), is under
///   `min_width` cells;
/// - a **relief**: that neighbour plane is parallel to it and at most `relief_cells` away;
/// - an **island**: it has fewer than `island_cells` faces.
///
/// `strict` (the minimum feature kept on the cut sheet) runs up to [`DETAIL_ROUNDS`] rounds
/// and then tries what is left one patch at a time; otherwise one round.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Detail {
    pub min_cells: usize,
    pub min_width: f64,
    pub cuts: CutLines,
    pub relief_cells: i32,
    pub island_cells: usize,
    pub strict: bool,
    /// The grid lies on the model's planes (DESIGN §3.2.1): a relief one cell deep is a real
    /// step, so a round the verifier refuses is done again without reliefs rather than
    /// growing S again around them (grown again, a flattened roof can take the front wall
    /// with it while E(S, S0) hardly changes: a vertical face turned horizontal costs 1).
    pub exact_planes: bool,
}

impl Detail {
    fn is_none(&self) -> bool {
        self.min_cells <= 1
            && self.min_width <= 0.0
            && self.relief_cells <= 0
            && self.island_cells <= 1
    }
}

/// How many times the minimum feature a sliver must be long to be spared by the rounds on a
/// fitted grid ([`to_merge`]).
const LONG: usize = 4;

/// Rounds of the detail pass: merging or growing again may leave new patches to merge.
pub const DETAIL_ROUNDS: usize = 3;

/// The detail pass: up to [`DETAIL_ROUNDS`] rounds, each merging every patch that [`Detail`]
/// names into the plane of the neighbour it borders most. If `accept` (the verifier, from the
/// caller) passes the card changed that way, it is kept; otherwise S is grown again (with
/// `path_weight`) from a copy of S0 that asks the same of those faces, which keeps every
/// guarantee of region growing (Prop. 2). That growing reuses the path prices in `memo`
/// (from growing `s0`) of the columns the change leaves alone. Returns the new S and how many
/// patches were merged.
pub fn merge_slivers(
    s0: &Depths,
    s: Depths,
    detail: &Detail,
    path_weight: f64,
    memo: &mut crate::realize::PathMemo,
    accept: impl Fn(&Depths) -> bool,
) -> (Depths, usize) {
    let (s, merged) = detail_rounds(s0, s, detail, path_weight, memo, &accept);
    if detail.strict && !detail.is_none() {
        let (t, n) = one_by_one(s, detail, accept);
        return (t, merged + n);
    }
    (s, merged)
}

/// The rounds of [`merge_slivers`] without its one-at-a-time part (with `detail.strict`,
/// [`one_by_one_after`] does that): what the fold budget looks at before paying for it.
pub(crate) fn detail_rounds(
    s0: &Depths,
    mut s: Depths,
    detail: &Detail,
    path_weight: f64,
    memo: &mut crate::realize::PathMemo,
    accept: impl Fn(&Depths) -> bool,
) -> (Depths, usize) {
    if detail.is_none() {
        return (s, 0);
    }
    let mut merged = 0;
    let mut target = s0.clone();
    let hard = Detail { relief_cells: 0, ..*detail };
    let mut reliefs = true;
    for _ in 0..if detail.strict { DETAIL_ROUNDS } else { 1 } {
        let merge = |s: &Depths, detail: &Detail, target: &mut Depths| {
            let mut direct = s.clone();
            let mut n = 0;
            for faces in &to_merge(s, detail, detail.exact_planes) {
                if let Some(q_of) = widest_neighbour(s, faces) {
                    n += 1;
                    for &(i, m) in faces {
                        let q = q_of(i, m);
                        direct.set(i, m, q);
                        target.set(i, m, q);
                    }
                }
            }
            (direct, n)
        };
        let before = target.clone();
        let (mut direct, mut n) = merge(&s, if reliefs { detail } else { &hard }, &mut target);
        let mut ok = direct != s && accept(&direct);
        if !ok && reliefs && detail.exact_planes && detail.relief_cells > 0 {
            reliefs = false;
            target = before;
            (direct, n) = merge(&s, &hard, &mut target);
            ok = direct != s && accept(&direct);
        }
        if direct == s {
            break;
        }
        merged += n;
        s = if ok { direct } else { crate::realize::realize_memo(&target, path_weight, memo).0 };
    }
    (s, merged)
}

/// The one-at-a-time part of [`merge_slivers`] after [`detail_rounds`] (only with
/// `detail.strict`); returns the card and the patches merged.
pub(crate) fn one_by_one_after(
    s: Depths,
    detail: &Detail,
    accept: impl Fn(&Depths) -> bool,
) -> (Depths, usize) {
    if detail.strict && !detail.is_none() {
        one_by_one(s, detail, accept)
    } else {
        (s, 0)
    }
}

/// What the rounds leave (a patch that holds others up, grown again each round), one patch
/// at a time, smallest first: the [`candidates`] changes, each kept if it leaves fewer
/// patches to merge (so the pass ends) and the verifier accepts it; after each change the
/// patches are named again. Only narrow patches, slivers and islands: a relief the rounds left
/// is wide enough to cut. At most [`one_by_one_budget`] verifications, and twice as many
/// changes looked at. Returns the card and the number of changes kept.
fn one_by_one(mut s: Depths, detail: &Detail, accept: impl Fn(&Depths) -> bool) -> (Depths, usize) {
    let budget = one_by_one_budget(s.dims);
    let hard = Detail { relief_cells: 0, ..*detail };
    // The card's cut lines, placed again for each change where it changes them.
    let place = |t: &Depths, before: Option<&Placed>| match before {
        Some(b) => Some(place_again(t, detail.cuts, b)),
        None if measures_on_sheet(&hard) => {
            let (v, g) = place_with_graph(t, detail.cuts);
            Some(Placed { v, g })
        }
        None => None,
    };
    let mut placed = place(&s, None);
    let mut left = to_merge_on(&s, &hard, false, placed.as_ref().map(|p| &p.v));
    let mut failed: std::collections::HashSet<Vec<(usize, i32)>> = Default::default();
    let (mut kept, mut looked, mut verified) = (0, 0, 0);
    'named: loop {
        left.sort_by_key(|f| f.len());
        for faces in &left {
            if failed.contains(faces) {
                continue;
            }
            for t in candidates(&s, faces, detail) {
                if t == s {
                    continue;
                }
                looked += 1;
                if looked > 2 * budget || verified >= budget {
                    break 'named;
                }
                let placed_t = place(&t, placed.as_ref());
                let after = to_merge_on(&t, &hard, false, placed_t.as_ref().map(|p| &p.v));
                if after.len() >= left.len() {
                    continue;
                }
                verified += 1;
                if accept(&t) {
                    s = t;
                    left = after;
                    placed = placed_t;
                    kept += 1;
                    continue 'named;
                }
            }
            failed.insert(faces.clone());
        }
        break;
    }
    (s, kept)
}

/// A narrow step removed: the patch made of `faces` lies between two parallel patches (a ledge
/// between two walls, a riser between two treads); the one in front moves onto the plane of
/// the one behind (`onto_back`), or the one behind onto the plane of the one in front, and the
/// step with it.
fn flattened_step(s: &Depths, faces: &[(usize, i32)], onto_back: bool) -> Option<Depths> {
    let d = s.dims;
    let &(i, m) = faces.iter().max_by_key(|f| (f.1, std::cmp::Reverse(f.0)))?;
    let own = plane(m, s.get(i, m));
    let m0 = faces.iter().filter(|f| f.0 == i).map(|f| f.1).min()?;
    if m0 <= d.m_min() || m + 1 >= d.m_end() {
        return None;
    }
    let (front, back) = (plane(m + 1, s.get(i, m + 1)), plane(m0 - 1, s.get(i, m0 - 1)));
    if front.0 != back.0 || front.0 == own.0 {
        return None;
    }
    let (ids, _) = patch_ids(s);
    let rows = d.rows();
    let id_at = |m: i32| ids[i * rows + (m - d.m_min()) as usize];
    // The patch that moves, and the plane it moves onto.
    let (moving, onto) = if onto_back { (id_at(m + 1), back) } else { (id_at(m0 - 1), front) };
    let (ground, backdrop) = (ids[rows - 1], ids[0]);
    if moving == ground || moving == backdrop {
        return None;
    }
    let q_at = |m: i32| in_plane(onto, m, d);
    let mut t = s.clone();
    for &(fi, fm) in faces {
        t.set(fi, fm, q_at(fm));
    }
    for ci in 0..d.nx {
        for r in 0..rows {
            if ids[ci * rows + r] == moving {
                let fm = d.m_min() + r as i32;
                t.set(ci, fm, q_at(fm));
            }
        }
    }
    Some(t)
}

/// Verifications the one-at-a-time part of the detail pass may spend on a small grid (each
/// costs about a layout and a verification: 2–10 ms at N = 128).
pub const ONE_BY_ONE: usize = 200;
/// Grids of up to this many base faces (the presets' N = 128 and 160) get [`ONE_BY_ONE`]
/// verifications; larger ones fewer, by the square of the ratio (a verification costs in
/// proportion to the faces, about 0.3 s at N = 512), and never fewer than [`ONE_BY_ONE_MIN`].
pub const ONE_BY_ONE_FACES: usize = 45_000;
/// The fewest verifications the one-at-a-time pass may spend, however large the grid.
pub const ONE_BY_ONE_MIN: usize = 12;

/// How many verifications the one-at-a-time pass may spend on a grid of `d` (on the organic
/// blob: 200 at N = 160, 35 at N = 256, 12 at N = 512).
pub fn one_by_one_budget(d: crate::card::GridDims) -> usize {
    let ratio = ONE_BY_ONE_FACES as f64 / (d.nx * d.rows()).max(1) as f64;
    ((ONE_BY_ONE as f64 * ratio * ratio) as usize).clamp(ONE_BY_ONE_MIN, ONE_BY_ONE)
}

/// The changes tried, in this order, for one patch left by the rounds of the detail pass:
/// merged alone into each plane it borders (the one it borders most first); widened to the
/// minimum, forward and backward; the step it makes flattened, the front onto the back, then
/// the back onto the front.
fn candidates(s: &Depths, faces: &[(usize, i32)], detail: &Detail) -> Vec<Depths> {
    let d = s.dims;
    // On a grid laid on the model's planes a thin part is as thin as the model's: widening
    // it keeps it (an eave), merging it loses it.
    let wide: Vec<Depths> = if detail.exact_planes {
        [true, false].into_iter().filter_map(|forward| widened(s, faces, detail, forward)).collect()
    } else {
        Vec::new()
    };
    let mut out: Vec<Depths> = wide;
    out.extend(neighbour_planes(s, faces).into_iter().map(|p| {
        let mut t = s.clone();
        for &(i, m) in faces {
            t.set(i, m, in_plane(p, m, d));
        }
        t
    }));
    if !detail.exact_planes {
        out.extend(
            [true, false].into_iter().filter_map(|forward| widened(s, faces, detail, forward)),
        );
    }
    out.extend(
        [true, false].into_iter().filter_map(|onto_back| flattened_step(s, faces, onto_back)),
    );
    out
}

/// The patch made of `faces` widened to the minimum feature: its plane continued into the
/// columns to its right or left (narrow across X), or the rows in front of it or behind
/// (narrow along s), as `forward` says.
fn widened(s: &Depths, faces: &[(usize, i32)], detail: &Detail, forward: bool) -> Option<Depths> {
    let d = s.dims;
    let &(i, m) = faces.first()?;
    let own = plane(m, s.get(i, m));
    let q_at = |m: i32| in_plane(own, m, d);
    let (x0, x1) = faces.iter().fold((usize::MAX, 0), |(a, b), f| (a.min(f.0), b.max(f.0)));
    let (m0, m1) = faces.iter().fold((i32::MAX, i32::MIN), |(a, b), f| (a.min(f.1), b.max(f.1)));
    let need = detail.min_cells.max(detail.min_width.ceil() as usize + 1);
    let mut t = s.clone();
    if x1 - x0 + 1 < need {
        let extra = need - (x1 - x0 + 1);
        for &(fi, fm) in faces {
            for k in 1..=extra {
                let ni = if forward { fi + k } else { fi.wrapping_sub(k) };
                if (1..d.nx - 1).contains(&ni) {
                    t.set(ni, fm, q_at(fm));
                }
            }
        }
    } else if ((m1 - m0 + 1) as usize) < need {
        let extra = need as i32 - (m1 - m0 + 1);
        for &(fi, fm) in faces {
            for k in 1..=extra {
                let nm = if forward { fm + k } else { fm - k };
                if nm > d.m_min() && nm < d.m_end() - 1 {
                    t.set(fi, nm, q_at(nm));
                }
            }
        }
    } else {
        return None;
    }
    Some(t)
}

/// The faces of every patch (other than ground and backdrop) that `detail` merges. With
/// `spare_long`, a sliver at least [`LONG`] times the minimum long (an eave, a sill, a
/// cornice) is left for the one-at-a-time part, which tries widening it first.
fn to_merge(s: &Depths, detail: &Detail, spare_long: bool) -> Vec<Vec<(usize, i32)>> {
    to_merge_on(s, detail, spare_long, None)
}

/// Does [`to_merge`] measure patches on the laid-out sheet (and so need the cut lines placed)?
fn measures_on_sheet(detail: &Detail) -> bool {
    detail.strict && detail.min_width > 0.0
}

/// [`to_merge`], with the card's cut lines placed as `detail.cuts` asks already (`placed`),
/// or placed here when it needs them ([`measures_on_sheet`]).
fn to_merge_on(
    s: &Depths,
    detail: &Detail,
    spare_long: bool,
    placed: Option<&Vertices>,
) -> Vec<Vec<(usize, i32)>> {
    let d = s.dims;
    let rows = d.rows();
    let (ids, count) = patch_ids(s);
    let at = |i: usize, t: usize| ids[i * rows + t] as usize;
    let mut run_x = vec![0usize; count];
    let mut run_s = vec![0usize; count];
    let mut faces = vec![0usize; count];
    for t in 0..rows {
        let mut len = 0;
        for i in 0..d.nx {
            len = if i > 0 && at(i - 1, t) == at(i, t) { len + 1 } else { 1 };
            let p = at(i, t);
            run_x[p] = run_x[p].max(len);
            faces[p] += 1;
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
    let mut merge: Vec<bool> = (0..count)
        .map(|p| {
            let sliver = run_x[p] < detail.min_cells || run_s[p] < detail.min_cells;
            let long = run_x[p].max(run_s[p]) >= LONG * detail.min_cells.max(1);
            (sliver && !(spare_long && long)) || faces[p] < detail.island_cells
        })
        .collect();
    if measures_on_sheet(detail) {
        // Bounding boxes on the smoothed layout.
        let own;
        let v = match placed {
            Some(v) => v,
            None => {
                own = place(s, detail.cuts);
                &own
            }
        };
        let mut lo = vec![[f64::INFINITY; 2]; count];
        let mut hi = vec![[f64::NEG_INFINITY; 2]; count];
        for i in 0..d.nx {
            for t in 0..rows {
                let (p, m) = (at(i, t), d.m_min() + t as i32);
                for (ci, cm) in [(i, m), (i + 1, m), (i, m + 1), (i + 1, m + 1)] {
                    let c = v.get(ci, cm);
                    for a in 0..2 {
                        lo[p][a] = lo[p][a].min(c[a]);
                        hi[p][a] = hi[p][a].max(c[a]);
                    }
                }
            }
        }
        for p in 0..count {
            let (a, b) = (hi[p][0] - lo[p][0], hi[p][1] - lo[p][1]);
            let long = a.max(b) >= LONG as f64 * detail.min_width;
            merge[p] |= a.min(b) < detail.min_width && !(spare_long && long);
        }
    }
    let (ground, backdrop) = (at(0, rows - 1), at(0, 0));
    merge[ground] = false;
    merge[backdrop] = false;
    let mut out: Vec<Vec<(usize, i32)>> = vec![Vec::new(); count];
    for i in 0..d.nx {
        for t in 0..rows {
            let p = at(i, t);
            if merge[p] || detail.relief_cells > 0 {
                out[p].push((i, t as i32 + d.m_min()));
            }
        }
    }
    if detail.relief_cells > 0 {
        // A relief: the plane it borders most is parallel and near. Patches merged for
        // another reason are kept whatever their neighbour.
        for p in 0..count {
            if merge[p] || out[p].is_empty() || p == ground || p == backdrop {
                continue;
            }
            let (i, m) = out[p][0];
            let own = plane(m, s.get(i, m));
            let near = neighbour_plane(s, &out[p])
                .is_some_and(|(o, c)| o == own.0 && (c - own.1).abs() <= detail.relief_cells);
            if !near {
                out[p].clear();
            }
        }
        out[ground].clear();
        out[backdrop].clear();
    }
    out.into_iter().filter(|f| !f.is_empty()).collect()
}

/// The planes (orientation, offset) that the patch made of `faces` shares edges with, the one
/// it shares most first (ties: the smaller offset, then horizontal).
fn neighbour_planes(s: &Depths, faces: &[(usize, i32)]) -> Vec<(Orientation, i32)> {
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
    let mut ranked: Vec<_> = votes.into_iter().collect();
    ranked.sort_by_key(|&(k, v)| {
        std::cmp::Reverse((v, std::cmp::Reverse(k.1), k.0 == Orientation::Horizontal))
    });
    ranked.into_iter().map(|(k, _)| k).collect()
}

/// The plane that the patch made of `faces` shares most edges with.
fn neighbour_plane(s: &Depths, faces: &[(usize, i32)]) -> Option<(Orientation, i32)> {
    neighbour_planes(s, faces).first().copied()
}

/// How a patch's faces continue the plane of the neighbour it borders most: the same depth
/// across columns, the plane continued across rows.
fn widest_neighbour(s: &Depths, faces: &[(usize, i32)]) -> Option<impl Fn(usize, i32) -> i32> {
    let d = s.dims;
    let p = neighbour_plane(s, faces)?;
    Some(move |_i: usize, m: i32| in_plane(p, m, d))
}

/// The face of row `m` in plane `(o, c)`, clamped to the row's candidates.
fn in_plane((o, c): (Orientation, i32), m: i32, d: crate::card::GridDims) -> i32 {
    let q = match o {
        Orientation::Horizontal => 2 * c,
        // Vertical plane y = c holds, in row m, the face with ⌊q/2⌋ = c − m − 1.
        Orientation::Vertical => 2 * (c - m - 1) + 1,
    };
    q.clamp(q_min(m), d.q_max(m))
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

    /// Turns over `deg` degrees along the cut lines of `v` (each chain of the cut graph).
    fn bends(s: &Depths, v: &Vertices, deg: f64) -> usize {
        let l = crate::layout::build(s, v, [210.0, 297.0], 10.0);
        let cos = deg.to_radians().cos();
        let mut n = 0;
        for c in &l.cuts {
            for w in c.windows(3) {
                let u = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
                let t = [w[2][0] - w[1][0], w[2][1] - w[1][1]];
                let (lu, lt) = (u[0].hypot(u[1]), t[0].hypot(t[1]));
                if lu > 1e-9 && lt > 1e-9 && (u[0] * t[0] + u[1] * t[1]) / (lu * lt) < cos {
                    n += 1;
                }
            }
        }
        n
    }

    #[test]
    fn straightened_vertices_stay_in_their_wider_zones_and_the_card_verifies() {
        let mesh = crate::sample::organic(20_000);
        let o = crate::Options { resolution: 96, ..Default::default() };
        let card = crate::pipeline::generate_mesh(&mesh, &o, &mut |_, _| {}).unwrap();
        assert!(crate::verify::verify(&card.layout).ok);
        let s = card.realized;
        let lattice = Vertices::lattice(s.dims);
        let g = cut_graph(&s, &lattice);
        let v = straighten(&s, 20);
        let mut beyond = 0;
        for k in 0..v.pos.len() {
            let (p, h) = (v.pos[k], lattice.pos[k]);
            let (dx, dy) = ((p[0] - h[0]).abs(), (p[1] - h[1]).abs());
            assert!(dx <= STRAIGHT_SAFE + 1e-12 && dy <= STRAIGHT_SAFE + 1e-12, "{k}: {p:?}");
            beyond += (dx.max(dy) > SAFE + 1e-9) as usize;
            if g.on_fold[k] {
                assert_eq!(p[1], h[1]);
            }
            if g.deg[k] != 2 {
                assert_eq!(p, h, "junctions and ends stay put");
            }
        }
        assert!(beyond > 0, "some vertices use the wider zone");
        let l = crate::layout::build(&s, &v, [210.0, 297.0], 10.0);
        let r = crate::verify::verify(&l);
        assert!(r.ok, "{:?}", r.problems);
        // Straighter than smoothing: fewer turns, at 2° and at the cost model's 30°.
        let smooth = refine(&s, 20);
        for deg in [2.0, crate::cost::CORNER_DEG] {
            let (a, b) = (bends(&s, &v, deg), bends(&s, &smooth, deg));
            assert!(a < b, "{a} turns over {deg}° straightened, {b} smoothed");
        }
    }

    #[test]
    fn a_staircase_between_two_fixed_ends_becomes_one_straight_line_and_its_two_ends() {
        // A cut from (0, 0) to (24, 3) stepping one row every eight columns (too shallow a
        // slope for zones of 0.4 to hold a straight line): the lattice vertices of the
        // stairs, each with its zone; the ends stay.
        let mut zones = Vec::new();
        let (mut x, mut y) = (0, 0);
        for step in 0..3 {
            for _ in 0..8 {
                x += 1;
                zones.push([x as f64, y as f64]);
            }
            y += 1;
            if step < 2 {
                zones.push([x as f64, y as f64]);
            }
        }
        let end = [x as f64, y as f64];
        let zones: Vec<_> = zones.into_iter().map(|c| (c, [STRAIGHT_SAFE; 2])).collect();
        let mut pts = vec![[0.0, 0.0]];
        pts.extend(zones.iter().map(|z| z.0));
        pts.push(end);
        let all: Vec<_> = std::iter::once(([0.0, 0.0], [0.0; 2]))
            .chain(zones.iter().copied())
            .chain(std::iter::once((end, [0.0; 2])))
            .collect();
        // Smoothed first, as `straighten` does.
        for _ in 0..20 {
            for k in 1..pts.len() - 1 {
                let (c, h) = all[k];
                pts[k] = [
                    ((pts[k - 1][0] + pts[k + 1][0]) / 2.0).clamp(c[0] - h[0], c[0] + h[0]),
                    ((pts[k - 1][1] + pts[k + 1][1]) / 2.0).clamp(c[1] - h[1], c[1] + h[1]),
                ];
            }
        }
        simplify_chain(&mut pts, &all, 0, all.len() - 1);
        for (p, (c, h)) in pts.iter().zip(&all) {
            assert!((p[0] - c[0]).abs() <= h[0] + 1e-12 && (p[1] - c[1]).abs() <= h[1] + 1e-12);
        }
        let turns = |pts: &[[f64; 2]]| {
            pts.windows(3)
                .filter(|w| {
                    let u = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
                    let t = [w[2][0] - w[1][0], w[2][1] - w[1][1]];
                    let cos = (u[0] * t[0] + u[1] * t[1]) / (u[0].hypot(u[1]) * t[0].hypot(t[1]));
                    cos < 2f64.to_radians().cos()
                })
                .count()
        };
        // Turns over 2°: into the stairs' line and out of it at the two ends.
        assert!(turns(&pts) <= 2, "{} turns: {pts:?}", turns(&pts));
        // Smoothed alone, in zones of 0.4, the stairs keep their waves.
        let mut smooth: Vec<[f64; 2]> = all.iter().map(|z| z.0).collect();
        for _ in 0..20 {
            for k in 1..smooth.len() - 1 {
                let c = all[k].0;
                smooth[k] = [
                    ((smooth[k - 1][0] + smooth[k + 1][0]) / 2.0).clamp(c[0] - SAFE, c[0] + SAFE),
                    ((smooth[k - 1][1] + smooth[k + 1][1]) / 2.0).clamp(c[1] - SAFE, c[1] + SAFE),
                ];
            }
        }
        assert!(turns(&smooth) > 4, "{} turns smoothed: {smooth:?}", turns(&smooth));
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
            ([0.49, 0.0, 0.4], [0.51, 0.5, 0.6]),
        ]);
        let opts = crate::Options { resolution: 32, ..Default::default() };
        let vox = crate::voxelize::voxelize(&mesh, &opts).unwrap();
        let s0 = crate::visible::visible(&vox);
        let (s, _) = crate::realize::realize(&s0);
        let three = Detail { min_cells: 3, ..Detail::default() };
        let slivers = |s: &Depths, d: &Detail| to_merge(s, d, false).len();
        assert!(slivers(&s, &three) > 0, "the pillar is a sliver at 3 cells");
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
        let (t, merged) = merge_slivers(&s0, s.clone(), &three, 1.0, memo, ok);
        assert!(merged > 0);
        assert!(slivers(&t, &three) < slivers(&s, &three));
        let layout = crate::layout::build(&t, &Vertices::lattice(t.dims), [210.0, 297.0], 10.0);
        let r = crate::verify::verify(&layout);
        assert!(r.ok, "{:?}", r.problems);
        // Nothing to do at one cell.
        let one = Detail { min_cells: 1, ..Detail::default() };
        assert_eq!(merge_slivers(&s0, s.clone(), &one, 1.0, memo, ok), (s.clone(), 0));
        // Refusing the direct merge still merges, by growing again.
        let (u, n) = merge_slivers(&s0, s.clone(), &three, 1.0, memo, |_| false);
        assert!(n > 0 && ok(&u));
        assert!(slivers(&u, &three) < slivers(&s, &three));
    }

    /// S0 and the grown S of `boxes` at resolution 32, and the verifier on a lattice layout.
    fn grown(boxes: &[([f32; 3], [f32; 3])]) -> (Depths, Depths) {
        let mesh = crate::sample::boxes(boxes);
        let opts = crate::Options { resolution: 32, ..Default::default() };
        let s0 = crate::visible::visible(&crate::voxelize::voxelize(&mesh, &opts).unwrap());
        let s = crate::realize::realize(&s0).0;
        (s0, s)
    }

    fn verified(t: &Depths) -> bool {
        let l = crate::layout::build(t, &Vertices::lattice(t.dims), [210.0, 297.0], 10.0);
        crate::verify::verify(&l).ok
    }

    /// The planes of the patches of `s` (orientation and offset), sorted.
    fn planes(s: &Depths) -> Vec<(Orientation, i32)> {
        let mut p: Vec<(Orientation, i32)> = s
            .rows()
            .flat_map(|m| (0..s.cols()).map(move |i| (i, m)))
            .map(|(i, m)| plane(m, s.get(i, m)))
            .collect();
        p.sort_by_key(|k| (k.0 == Orientation::Horizontal, k.1));
        p.dedup();
        p
    }

    #[test]
    fn shallow_relief_is_flattened_into_the_wall_behind() {
        // A wall against the backdrop with a pilaster one cell proud of it.
        let (s0, s) =
            grown(&[([0.0, 0.0, 0.0], [1.0, 0.8, 0.3]), ([0.3, 0.0, 0.3], [0.7, 0.6, 0.34])]);
        let wall = (Orientation::Vertical, 10);
        let panel = (Orientation::Vertical, 11);
        assert!(planes(&s).contains(&panel) && planes(&s).contains(&wall), "{:?}", planes(&s));
        let memo = &mut crate::realize::PathMemo::default();
        let flat = Detail { relief_cells: 1, ..Detail::default() };
        let (t, n) = merge_slivers(&s0, s.clone(), &flat, 1.0, memo, verified);
        assert!(n > 0 && verified(&t));
        assert!(!planes(&t).contains(&panel), "the panel is gone: {:?}", planes(&t));
        assert!(planes(&t).contains(&wall));
        // A relief deeper than the threshold stays.
        let deep = grown(&[([0.0, 0.0, 0.0], [1.0, 0.8, 0.3]), ([0.3, 0.0, 0.3], [0.7, 0.6, 0.4])]);
        let (u, _) = merge_slivers(&deep.0, deep.1.clone(), &flat, 1.0, memo, verified);
        assert_eq!(planes(&u), planes(&deep.1));
    }

    #[test]
    fn small_islands_are_merged_and_large_ones_kept() {
        // A wall, and a small block at its foot (2 × 2 × 2 cells).
        let (s0, s) =
            grown(&[([0.0, 0.0, 0.0], [1.0, 0.8, 0.3]), ([0.45, 0.0, 0.3], [0.51, 0.06, 0.36])]);
        let patches = |s: &Depths| patch_ids(s).1;
        let memo = &mut crate::realize::PathMemo::default();
        let island = Detail { island_cells: 12, ..Detail::default() };
        let (t, n) = merge_slivers(&s0, s.clone(), &island, 1.0, memo, verified);
        assert!(n > 0 && verified(&t));
        assert!(patches(&t) < patches(&s), "{} → {}", patches(&s), patches(&t));
        // The wall is no island.
        assert!(planes(&t).contains(&(Orientation::Vertical, 10)), "{:?}", planes(&t));
    }

    #[test]
    fn one_at_a_time_leaves_fewer_narrow_patches_each_change_verified() {
        let mesh = crate::sample::organic(20_000);
        let opts = crate::Options { resolution: 64, ..Default::default() };
        let s0 = crate::visible::visible(&crate::voxelize::voxelize(&mesh, &opts).unwrap());
        let s = crate::realize::realize(&s0).0;
        let detail = Detail {
            min_cells: 2,
            min_width: 2.0,
            cuts: CutLines { smoothing: 20, straight: false },
            strict: true,
            ..Detail::default()
        };
        let before = to_merge(&s, &detail, false).len();
        let calls = std::cell::Cell::new(0);
        let (t, kept) = one_by_one(s.clone(), &detail, |t| {
            calls.set(calls.get() + 1);
            verified(t)
        });
        assert!(kept > 0 && verified(&t));
        // Each change kept names at least one patch fewer.
        assert!(
            to_merge(&t, &detail, false).len() + kept <= before,
            "{before} → {}",
            to_merge(&t, &detail, false).len()
        );
        assert!(calls.get() <= one_by_one_budget(s.dims));
        // Nothing is kept that the verifier refuses.
        assert_eq!(one_by_one(s.clone(), &detail, |_| false), (s, 0));
    }

    #[test]
    fn the_one_at_a_time_budget_falls_with_the_grid() {
        use crate::card::GridDims;
        let b = |nx, ny, nz| one_by_one_budget(GridDims { nx, ny, nz });
        // The organic blob's grids at N = 128, 160, 256, 512.
        assert_eq!(b(127, 130, 82), ONE_BY_ONE);
        assert_eq!(b(158, 162, 103), ONE_BY_ONE);
        assert_eq!(b(250, 258, 163), 36);
        assert_eq!(b(496, 514, 325), ONE_BY_ONE_MIN);
        assert_eq!(b(0, 0, 0), ONE_BY_ONE);
    }

    #[test]
    fn placing_a_change_again_gives_the_whole_placement_bit_for_bit() {
        let mesh = crate::sample::organic(20_000);
        let o = crate::Options { resolution: 96, ..Default::default() };
        let s = crate::pipeline::generate_mesh(&mesh, &o, &mut |_, _| {}).unwrap().realized;
        let d = s.dims;
        let bits = |v: &Vertices| v.pos.iter().map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut below = |n: usize| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % n as u64) as usize
        };
        for cuts in [
            CutLines { smoothing: 20, straight: true },
            CutLines { smoothing: 20, straight: false },
        ] {
            let (v, g) = place_with_graph(&s, cuts);
            let before = Placed { v, g };
            let (mut redone, mut moved) = (0, 0);
            for _ in 0..400 {
                // A run of one column set to the depths beside it (a patch grown or cut back).
                let mut t = s.clone();
                let i = 1 + below(d.nx - 2);
                let m0 = d.m_min() + 1 + below(d.rows() - 2) as i32;
                for m in m0..(m0 + 1 + below(10) as i32).min(d.m_end() - 1) {
                    t.set(i, m, s.get(i + 1, m));
                }
                if t == s {
                    continue;
                }
                let again = place_again(&t, cuts, &before);
                let whole = place(&t, cuts);
                assert_eq!(bits(&again.v), bits(&whole), "{cuts:?}");
                redone += 1;
                moved += (bits(&whole) != bits(&before.v)) as usize;
            }
            assert!(redone > 30 && moved > 30, "{redone} changes, {moved} moved vertices");
        }
    }

    #[test]
    fn zero_passes_is_the_lattice() {
        let s = staircase();
        assert_eq!(refine(&s, 0).pos, Vertices::lattice(s.dims).pos);
    }
}
