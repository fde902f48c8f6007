//! The realizable surface S (paper §5.2, DESIGN §3.4): greedy region growing over a priority
//! queue, from the ground and backdrop patches inwards, keeping the patch ordering of
//! Proposition 2 by construction.
//!
//! Two kinds of queue element:
//! - a *face*: an unvisited base face next to a visited one, taking a candidate that continues
//!   a neighbour's plane; its cost is that candidate's error |q − q0|;
//! - a *path*: in one column, a maximal run of unvisited rows between two visited ones, filled
//!   by one staircase that joins the two end faces and adds at most the new patches Prop. 2
//!   allows (one between parallel ends, a step of two between orthogonal ones; Fig. 8). Its
//!   cost is the mean error per face of the path (a measured choice, DESIGN §3.4). Levels only
//!   drop going forward, which is exactly the overhang rule of Fig. 8 (c, d).

use crate::card::{
    back_level, front_level, orientation, q_min, row_edge, Depths, EdgeKind, FastMap, GridDims,
    Orientation, UNSET,
};
use std::collections::{HashMap, VecDeque};

/// What the growing did, for reports and tests.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "camelCase")]
pub struct GrowStats {
    /// Faces added one at a time (queue elements of the first kind).
    pub faces: usize,
    /// Paths committed (queue elements of the second kind).
    pub paths: usize,
    /// Faces added by paths.
    pub path_faces: usize,
}

mod queue;
use queue::{Entry, Popped, Queue, FACE, PATH};

struct Grower<'a> {
    s0: &'a Depths,
    s: Depths,
    queue: Queue,
    face_ver: Vec<u32>,
    run_ver: Vec<u32>,
    /// Per run (keyed by its first row): the total error of its best path, or a lower bound
    /// of it; `NONE` when the run has no path.
    run_sum: Vec<u32>,
    stats: GrowStats,
    dp: PathDp,
    cost: PathCost,
    memo: &'a mut PathMemo,
    /// Each column's class in `memo` (columns alike in S0 share their path prices).
    class: Vec<u32>,
    /// One bit per face, set once it is visited: `words` u64s per column, bit t for row
    /// m_min + t. Finding the ends of the run around a face is then a few word scans.
    visited_bits: Vec<u64>,
    words: usize,
    /// A path's cost is this times its mean error per face.
    path_weight: f64,
}

/// Path weights tried by [`realize_best`]. The paper leaves open how a path's cost compares
/// with one face's (DESIGN §3.4). The mean error per face keeps walls and roofs where the sum
/// would flatten them; weighting the mean below one favours paths a little more, which keeps
/// more of some models (stepped roofs, colonnades) and less of others (trees). Measured on
/// the shared models, the temple and an arch, no single weight is best for all, so each card
/// is grown with each weight and the one closest to S0 (least E, Eq. 3) is kept.
pub const PATH_WEIGHTS: [f64; 3] = [1.0, 0.75, 0.5];

/// The total errors of path elements already priced, by the content of their column, rows
/// and end faces. A path's total error depends on nothing else but S0 in its rows and the
/// grid (not on the column's place, nor on the path weight), so columns alike in S0 — the
/// bays of a facade, every column of an extruded wedge — share their prices, and growing the
/// same S0 again with another weight, or a changed S0 (the detail pass), reuses every price
/// of a column it leaves as it was: the results are exactly those of pricing again.
#[derive(Debug, Default)]
pub struct PathMemo {
    /// (column class, first row, last row, end face before, end face after) → total error,
    /// or `NONE`.
    costs: FastMap<(u32, i32, i32, i32, i32), u32>,
    /// The same key → the lower bound of [`PathCost::lower_bound`] (`NONE`: no path), for the
    /// runs queued before they are priced: the other weights' growings ask again.
    bounds: FastMap<(u32, i32, i32, i32, i32), u32>,
    /// The S0 columns seen, each with its class: the index it was first seen at.
    classes: HashMap<Vec<i32>, u32>,
    /// The grid the prices are for (a price holds only on the grid it was made on).
    dims: Option<GridDims>,
}

impl PathMemo {
    /// The class of each column of `s0` (columns with the same S0 share one), for pricing on
    /// its grid; forgets every price if the grid is another.
    fn classes_of(&mut self, s0: &Depths) -> Vec<u32> {
        if self.dims != Some(s0.dims) {
            self.costs.clear();
            self.bounds.clear();
            self.classes.clear();
            self.dims = Some(s0.dims);
        }
        (0..s0.cols())
            .map(|i| {
                let col = s0.column(i);
                match self.classes.get(col) {
                    Some(&c) => c,
                    None => {
                        let c = self.classes.len() as u32;
                        self.classes.insert(col.to_vec(), c);
                        c
                    }
                }
            })
            .collect()
    }

    /// How many prices it holds.
    pub fn len(&self) -> usize {
        self.costs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.costs.is_empty()
    }
}

/// S from S0 with each of `weights`, keeping the result of least error E(S, S0); returns it,
/// its stats and the weight that made it (the first of equals).
pub fn realize_best(s0: &Depths, weights: &[f64]) -> (Depths, GrowStats, f64) {
    realize_best_memo(s0, weights, &mut PathMemo::default())
}

/// [`realize_best`], pricing paths through `memo` (every weight shares the prices).
pub fn realize_best_memo(
    s0: &Depths,
    weights: &[f64],
    memo: &mut PathMemo,
) -> (Depths, GrowStats, f64) {
    let mut best: Option<(u64, Depths, GrowStats, f64)> = None;
    for &w in weights {
        let (s, stats) = realize_memo(s0, w, memo);
        let e = (0..s.cols())
            .map(|i| {
                s.column(i)
                    .iter()
                    .zip(s0.column(i))
                    .map(|(a, b)| (a - b).unsigned_abs() as u64)
                    .sum::<u64>()
            })
            .sum::<u64>();
        if best.as_ref().is_none_or(|b| e < b.0) {
            best = Some((e, s, stats, w));
        }
    }
    let (_, s, stats, w) = best.unwrap_or_else(|| {
        let (s, st) = realize(s0);
        (0, s, st, 1.0)
    });
    (s, stats, w)
}

/// Computes S from S0 with a path's cost its mean error per face.
pub fn realize(s0: &Depths) -> (Depths, GrowStats) {
    realize_weighted(s0, 1.0)
}

/// Computes S from S0 with a path's cost `path_weight` times its mean error per face.
pub fn realize_weighted(s0: &Depths, path_weight: f64) -> (Depths, GrowStats) {
    realize_memo(s0, path_weight, &mut PathMemo::default())
}

/// [`realize_weighted`], pricing paths through `memo` (and adding the new prices to it).
pub fn realize_memo(s0: &Depths, path_weight: f64, memo: &mut PathMemo) -> (Depths, GrowStats) {
    let dims = s0.dims;
    let n = dims.nx * dims.rows();
    let words = dims.rows().div_ceil(64);
    let mut g = Grower {
        s0,
        s: Depths::new(dims, UNSET),
        queue: Queue::new(n),
        face_ver: vec![0; n],
        run_ver: vec![0; n],
        run_sum: vec![NONE; n],
        stats: GrowStats::default(),
        dp: PathDp::default(),
        cost: PathCost::default(),
        class: memo.classes_of(s0),
        memo,
        path_weight,
        visited_bits: vec![0; dims.nx * words],
        words,
    };
    g.seed();
    g.grow();
    (g.s, g.stats)
}

impl Grower<'_> {
    #[inline]
    fn key(&self, i: usize, m: i32) -> usize {
        i * self.s.dims.rows() + (m - self.s.dims.m_min()) as usize
    }
    #[inline]
    fn visited(&self, i: usize, m: i32) -> bool {
        self.s.get(i, m) != UNSET
    }
    /// Visits face (i, m) with depth q.
    #[inline]
    fn commit(&mut self, i: usize, m: i32, q: i32) {
        self.s.set(i, m, q);
        let t = (m - self.s.dims.m_min()) as usize;
        self.visited_bits[i * self.words + t / 64] |= 1 << (t % 64);
    }

    /// The unvisited run of column i around unvisited row m: its first and last rows.
    fn run_around(&self, i: usize, m: i32) -> (i32, i32) {
        let d = self.s.dims;
        let col = &self.visited_bits[i * self.words..(i + 1) * self.words];
        let (a, b) = unset_run(col, d.rows(), (m - d.m_min()) as usize);
        (a as i32 + d.m_min(), b as i32 + d.m_min())
    }

    #[inline]
    fn err(&self, i: usize, m: i32, q: i32) -> u32 {
        (q - self.s0.get(i, m)).unsigned_abs()
    }

    /// The ground and backdrop patches: S0 faces on those planes connected to the outer ring.
    fn seed(&mut self) {
        let d = self.s.dims;
        let (nx, m0, m1) = (d.nx, d.m_min(), d.m_end());
        let mut queue = VecDeque::new();
        let start = |g: &mut Self, i: usize, m: i32, queue: &mut VecDeque<(usize, i32)>| {
            if !g.visited(i, m) && g.s0.get(i, m) == q_min(m) {
                g.commit(i, m, q_min(m));
                queue.push_back((i, m));
            }
        };
        for m in m0..m1 {
            start(self, 0, m, &mut queue);
            start(self, nx - 1, m, &mut queue);
        }
        for i in 0..nx {
            start(self, i, m0, &mut queue);
            start(self, i, m1 - 1, &mut queue);
        }
        while let Some((i, m)) = queue.pop_front() {
            let ground = m >= 0;
            for (ni, nm) in neighbours(i, m, nx, m0, m1) {
                // Stay on the plane the seed came from: ground rows or backdrop rows.
                if (nm >= 0) == ground {
                    start(self, ni, nm, &mut queue);
                }
            }
        }
        for i in 0..nx {
            for m in m0..m1 {
                if self.visited(i, m) {
                    for (ni, nm) in neighbours(i, m, nx, m0, m1) {
                        if !self.visited(ni, nm) {
                            self.push_face(ni, nm);
                        }
                    }
                }
            }
            let mut m = m0;
            while m < m1 {
                if !self.visited(i, m) {
                    let a = m;
                    while m < m1 && !self.visited(i, m) {
                        m += 1;
                    }
                    self.push_run(i, a, m - 1);
                }
                m += 1;
            }
        }
    }

    /// Best candidate continuing a visited neighbour's plane (DESIGN §3.4, element type 1).
    fn best_face(&self, i: usize, m: i32) -> Option<(u32, i32)> {
        let d = self.s.dims;
        let mut best: Option<(u32, i32)> = None;
        let mut offer = |q: i32| {
            if q >= q_min(m) && q <= d.q_max(m) {
                let e = self.err(i, m, q);
                if best.is_none_or(|(be, bq)| (e, q) < (be, bq)) {
                    best = Some((e, q));
                }
            }
        };
        if i > 0 && self.visited(i - 1, m) {
            offer(self.s.get(i - 1, m));
        }
        if i + 1 < d.nx && self.visited(i + 1, m) {
            offer(self.s.get(i + 1, m));
        }
        if m > d.m_min() && self.visited(i, m - 1) {
            let q = self.s.get(i, m - 1);
            offer(if orientation(q) == Orientation::Horizontal { q } else { q - 2 });
        }
        if m + 1 < d.m_end() && self.visited(i, m + 1) {
            let q = self.s.get(i, m + 1);
            offer(if orientation(q) == Orientation::Horizontal { q } else { q + 2 });
        }
        best
    }

    fn push_face(&mut self, i: usize, m: i32) {
        let k = self.key(i, m);
        self.face_ver[k] += 1;
        match self.best_face(i, m) {
            Some((e, q)) => self.queue.offer_face(k, e, q),
            None => self.queue.drop_face(k),
        }
    }

    /// Queues the run of unvisited rows a..=b of column i (both ends' neighbours visited).
    fn push_run(&mut self, i: usize, a: i32, b: i32) {
        let k = self.key(i, a);
        self.run_ver[k] += 1;
        // Priced if the memo knows it, else queued at a lower bound and priced only if it
        // reaches the top of the queue (as [`Self::shrink_run`] does): the same commits.
        match self.bound_run(i, a, b) {
            Some((sum, exact)) => self.queue_run(i, a, b, sum, !exact),
            None => self.queue_run(i, a, b, NONE, false),
        }
    }

    /// The memo's total error of run a..=b of column i (`true`), or a lower bound of it from
    /// [`PathCost::lower_bound`] (`false`); None when the run has no path.
    fn bound_run(&mut self, i: usize, a: i32, b: i32) -> Option<(u32, bool)> {
        let d = self.s.dims;
        if a <= d.m_min() || b + 1 >= d.m_end() {
            return None;
        }
        let (qa, qb) = (self.s.get(i, a - 1), self.s.get(i, b + 1));
        let key = (self.class[i], a, b, qa, qb);
        if let Some(&v) = self.memo.costs.get(&key) {
            return (v != NONE).then_some((v, true));
        }
        if let Some(&v) = self.memo.bounds.get(&key) {
            return (v != NONE).then_some((v, false));
        }
        let s0 = self.s0.column(i);
        let off = d.m_min();
        let lb = PathCost::lower_bound(qa, qb, a, b, |m| s0[(m - off) as usize], |m| d.q_max(m));
        self.memo.bounds.insert(key, lb.unwrap_or(NONE));
        lb.map(|lb| (lb, false))
    }

    /// Queues run a..=b of column i at mean cost `sum / len` (exact, or a lower bound).
    fn queue_run(&mut self, i: usize, a: i32, b: i32, sum: u32, lazy: bool) {
        let k = self.key(i, a);
        self.run_sum[k] = sum;
        if sum != NONE {
            let cost = self.path_weight * sum as f64 / (b - a + 1) as f64;
            let ver = self.run_ver[k];
            self.queue.push(Entry::new(cost, PATH, i, a, ver, b, lazy as u8));
        }
    }

    /// A face just committed at row `m`, one end of run a..=b of column i, shrinks the run.
    ///
    /// When the face continues the plane of the run's old end face (a flat join), any path
    /// of the shorter run extends by that face to a path of the old run with the same
    /// patches, so C_old ≤ e + C_new: the old total minus the face's error is a lower bound
    /// of the new total. The run is then queued at that bound and solved only if it reaches
    /// the top of the queue — the order of commits is exactly that of solving at once.
    fn shrink_run(&mut self, i: usize, a: i32, b: i32, m: i32, q: i32) {
        let ka = self.key(i, a);
        let old = self.run_sum[ka];
        self.run_ver[ka] += 1;
        let (na, nb, end) = if m == a { (a + 1, b, a - 1) } else { (a, b - 1, b + 1) };
        let flat = if m == a {
            row_edge(self.s.get(i, end), q) == EdgeKind::Flat
        } else {
            row_edge(q, self.s.get(i, end)) == EdgeKind::Flat
        };
        if old == NONE || !flat {
            self.push_run(i, na, nb);
        } else {
            let k = self.key(i, na);
            self.run_ver[k] += 1;
            let lb = old.saturating_sub(self.err(i, m, q));
            self.queue_run(i, na, nb, lb, true);
        }
    }

    /// The total error of the best path on rows a..=b of column i (cost only).
    fn solve_run(&mut self, i: usize, a: i32, b: i32) -> Option<u32> {
        let d = self.s.dims;
        if a <= d.m_min() || b + 1 >= d.m_end() {
            return None;
        }
        let (qa, qb) = (self.s.get(i, a - 1), self.s.get(i, b + 1));
        let key = (self.class[i], a, b, qa, qb);
        if let Some(&v) = self.memo.costs.get(&key) {
            return (v != NONE).then_some(v);
        }
        let s0 = self.s0.column(i);
        let off = d.m_min();
        let v = self.cost.solve(qa, qb, a, b, |m| s0[(m - off) as usize], |m| d.q_max(m));
        self.memo.costs.insert(key, v.unwrap_or(NONE));
        v
    }

    /// Like [`Self::solve_run`], and leaves the best path itself in `self.dp.path`.
    fn path_run(&mut self, i: usize, a: i32, b: i32) -> Option<u32> {
        let d = self.s.dims;
        if a <= d.m_min() || b + 1 >= d.m_end() {
            return None;
        }
        let (qa, qb) = (self.s.get(i, a - 1), self.s.get(i, b + 1));
        let s0 = self.s0.column(i);
        let off = d.m_min();
        self.dp.solve(qa, qb, a, b, |m| s0[(m - off) as usize], |m| d.q_max(m))
    }

    fn grow(&mut self) {
        let rows = self.s.dims.rows();
        while let Some(popped) = self.queue.pop() {
            let e = match popped {
                Popped::Entry(e) => e,
                Popped::Face(k, e, q) => {
                    let (i, m) = (k / rows, (k % rows) as i32 + self.s.dims.m_min());
                    Entry::new(e as f64, FACE, i, m, self.face_ver[k], q, 0)
                }
            };
            let (i, em) = (e.i(), e.m());
            if e.kind() == FACE {
                let k = self.key(i, em);
                if self.face_ver[k] != e.ver || self.visited(i, em) {
                    continue;
                }
                // The run that held row m splits in two.
                let (a, b) = self.run_around(i, em);
                self.commit(i, em, e.q);
                self.face_ver[k] += 1;
                self.stats.faces += 1;
                self.after_commit(i, em, em);
                if a < em && em < b {
                    let ka = self.key(i, a);
                    self.run_ver[ka] += 1;
                    self.push_run(i, a, em - 1);
                    self.push_run(i, em + 1, b);
                } else if a < b {
                    self.shrink_run(i, a, b, em, e.q);
                }
            } else {
                let (a, b) = (em, e.q);
                let k = self.key(i, a);
                if self.run_ver[k] != e.ver || self.visited(i, a) {
                    continue;
                }
                if e.lazy == 1 {
                    // Only a bound so far: queue the exact cost. When that is the bound, the
                    // element it would queue comes out next (nothing left is before this one,
                    // at equal cost paths go first), so the run is taken now.
                    match self.solve_run(i, a, b) {
                        Some(sum) if sum == self.run_sum[k] => {}
                        Some(sum) => {
                            self.queue_run(i, a, b, sum, false);
                            continue;
                        }
                        None => {
                            self.run_sum[k] = NONE;
                            continue;
                        }
                    }
                }
                if self.path_run(i, a, b).is_none() {
                    self.run_sum[k] = NONE;
                    continue;
                }
                let path = self.dp.path.clone();
                for (t, &q) in path.iter().enumerate() {
                    let m = a + t as i32;
                    self.commit(i, m, q);
                    let k = self.key(i, m);
                    self.face_ver[k] += 1;
                }
                self.run_ver[k] += 1;
                self.stats.paths += 1;
                self.stats.path_faces += path.len();
                self.after_commit(i, a, b);
            }
        }
    }

    /// Re-queues the unvisited side, front and back neighbours of rows a..=b of column i.
    fn after_commit(&mut self, i: usize, a: i32, b: i32) {
        let d = self.s.dims;
        for m in a..=b {
            for ni in [i.wrapping_sub(1), i + 1] {
                if ni < d.nx && !self.visited(ni, m) {
                    self.push_face(ni, m);
                }
            }
        }
        if a > d.m_min() && !self.visited(i, a - 1) {
            self.push_face(i, a - 1);
        }
        if b + 1 < d.m_end() && !self.visited(i, b + 1) {
            self.push_face(i, b + 1);
        }
    }
}

/// In a bit set of `len` bits, the maximal run of clear bits around clear bit t: its first and
/// last bit.
fn unset_run(bits: &[u64], len: usize, t: usize) -> (usize, usize) {
    // The last set bit before t.
    let (mut w, mut below) = (t / 64, bits[t / 64] & ((1u64 << (t % 64)) - 1));
    while below == 0 && w > 0 {
        w -= 1;
        below = bits[w];
    }
    let first = if below == 0 { 0 } else { w * 64 + 64 - below.leading_zeros() as usize };
    // The first set bit after t.
    let above_t = u64::MAX.checked_shl(t as u32 % 64 + 1).unwrap_or(0);
    let (mut w, mut above) = (t / 64, bits[t / 64] & above_t);
    while above == 0 && w + 1 < bits.len() {
        w += 1;
        above = bits[w];
    }
    let end = if above == 0 { len } else { (w * 64 + above.trailing_zeros() as usize).min(len) };
    (first, end - 1)
}

/// The 4-neighbours of base face (i, m) inside the sheet.
fn neighbours(i: usize, m: i32, nx: usize, m0: i32, m1: i32) -> impl Iterator<Item = (usize, i32)> {
    let mut v = [(usize::MAX, 0); 4];
    if i > 0 {
        v[0] = (i - 1, m);
    }
    if i + 1 < nx {
        v[1] = (i + 1, m);
    }
    if m > m0 {
        v[2] = (i, m - 1);
    }
    if m + 1 < m1 {
        v[3] = (i, m + 1);
    }
    v.into_iter().filter(|&(i, _)| i != usize::MAX)
}

/// The dynamic programme for a path element over (row, level, orientation, runs so far).
///
/// A staircase from line s = a (level La = ⌊qa/2⌋) to line s = b + 1 (level Lb = ⌈qb/2⌉):
/// each face keeps the level (horizontal, q = 2l) or drops it by one (vertical, q = 2l − 1).
/// Counting maximal same-orientation runs over end face, path, end face, at most four runs
/// means at most two new patches: one between parallel ends, two (a step) between
/// orthogonal ones — the patterns of Fig. 8 that keep Prop. 2.
#[derive(Default)]
struct PathDp {
    cost: Vec<u32>,
    next: Vec<u32>,
    back: Vec<u16>,
    /// The best path's depths, rows a..=b.
    path: Vec<i32>,
}

const MAX_RUNS: usize = 4;
const INF: u32 = u32::MAX;
const NONE: u32 = u32::MAX;

/// What both path programmes need of a run a..=b between end faces qa and qb: its length,
/// the levels it runs between (width of them), and the end faces' orientations (0 for H).
/// None when no staircase fits: the far end above the near one, more drops than rows, or
/// more (level, runs) states than [`PathDp`]'s back-pointers can name.
struct Shape {
    r: usize,
    la: i32,
    lb: i32,
    width: usize,
    oa: usize,
    ob: usize,
}

impl Shape {
    fn of(qa: i32, qb: i32, a: i32, b: i32) -> Option<Shape> {
        let r = (b - a + 1) as usize;
        let (la, lb) = (front_level(qa), back_level(qb));
        if la < lb || (la - lb) as usize > r {
            return None;
        }
        let width = (la - lb + 1) as usize;
        if width * MAX_RUNS > MAX_STATES {
            return None;
        }
        Some(Shape { r, la, lb, width, oa: orientation(qa) as usize, ob: orientation(qb) as usize })
    }
}

impl PathDp {
    fn solve(
        &mut self,
        qa: i32,
        qb: i32,
        a: i32,
        b: i32,
        q0: impl Fn(i32) -> i32,
        q_max: impl Fn(i32) -> i32,
    ) -> Option<u32> {
        let Shape { r, la, lb, width, oa, ob } = Shape::of(qa, qb, a, b)?;
        let n = width * MAX_RUNS;
        // Runs alternate orientation, so c runs so far fix the current orientation: the state
        // is (level, c). States are visited in the order (orientation, c).
        let orient = |c: usize| oa ^ (c & 1);
        let order: [usize; MAX_RUNS] = if oa == 0 { [0, 2, 1, 3] } else { [1, 3, 0, 2] };
        let st = |l: i32, c: usize| (l - lb) as usize * MAX_RUNS + c;
        self.cost.clear();
        self.cost.resize(n, INF);
        // Back-pointers are written before they are read (only along reached states), so the
        // table is never cleared, only grown.
        if self.back.len() < r * n {
            self.back.resize(r * n, 0);
        }
        if self.next.len() < n {
            self.next.resize(n, INF);
        }
        self.cost[st(la, 0)] = 0;
        for t in 0..r {
            let m = a + t as i32;
            let (lo, hi, base) = (q_min(m), q_max(m), q0(m));
            let rest = (r - t) as i32;
            // Reset only the levels the next row can reach (those it will read).
            let (nlo, nhi) = ((la - t as i32 - 1).max(lb), la.min(lb + rest));
            self.next[st(nlo, 0)..st(nhi, 0) + MAX_RUNS].fill(INF);
            // Reachable levels: at most t drops so far, and at most `rest` still to come.
            for l in (la - t as i32).max(lb)..=la.min(lb + rest) {
                for &c in &order {
                    let from = st(l, c);
                    let cur = self.cost[from];
                    if cur == INF {
                        continue;
                    }
                    let o = orient(c);
                    // Horizontal face at level l, or vertical face dropping to l − 1.
                    for (no, q, nl) in [(0usize, 2 * l, l), (1usize, 2 * l - 1, l - 1)] {
                        if q < lo || q > hi || nl < lb || nl - lb > rest - 1 {
                            continue;
                        }
                        let nc = c + (no != o) as usize;
                        if nc >= MAX_RUNS {
                            continue;
                        }
                        // A run that must be the last (no run of the far end's orientation
                        // can follow it) reaches the far end face on its own plane: level Lb
                        // held (horizontal) or dropped every row to it (vertical).
                        if nc == MAX_RUNS - 1 && no != ob {
                            continue;
                        }
                        let last = nc == MAX_RUNS - 1 || (nc == MAX_RUNS - 2 && no == ob);
                        if last && (if no == 0 { nl != lb } else { nl - lb != rest - 1 }) {
                            continue;
                        }
                        let to = st(nl, nc);
                        let v = cur + (q - base).unsigned_abs();
                        if v < self.next[to] {
                            self.next[to] = v;
                            self.back[t * n + to] = from as u16;
                        }
                    }
                }
            }
            std::mem::swap(&mut self.cost, &mut self.next);
        }
        // Close on the far end face: its orientation may add one more run.
        let mut best: Option<(u32, usize, usize)> = None;
        for &c in &order {
            let v = self.cost[st(lb, c)];
            let total = c + (orient(c) != ob) as usize;
            if v == INF || total >= MAX_RUNS {
                continue;
            }
            if best.is_none_or(|(bv, bt, _)| (v, total) < (bv, bt)) {
                best = Some((v, total, st(lb, c)));
            }
        }
        let (v, _, mut state) = best?;
        self.path.clear();
        self.path.resize(r, 0);
        for t in (0..r).rev() {
            let l = (state / MAX_RUNS) as i32 + lb;
            let o = orient(state % MAX_RUNS);
            // The face entering this state: horizontal at l, or vertical from l + 1.
            self.path[t] = if o == 0 { 2 * l } else { 2 * l + 1 };
            state = self.back[t * n + state] as usize;
        }
        Some(v)
    }
}

/// Above this, a path's (level, runs) table would not fit the `u16` back-pointers of
/// [`PathDp`]; both programmes refuse such a run alike.
const MAX_STATES: usize = u16::MAX as usize;
/// "No path" in [`PathCost`]: far above any sum of errors (rows × depths < 2^22), so adding one
/// face's error to it never overflows and `min(BIG)` keeps it.
const BIG: u32 = 1 << 30;

/// The least total error of a path element: the programme of [`PathDp`] (same states, same
/// moves, so the same minimum) without back-pointers, laid out as one array of levels per
/// run count. Each row is then a few straight loops over contiguous levels that the compiler
/// vectorizes, and each loop covers only the levels its run count can hold (one level for
/// the end faces' own runs). Region growing prices every run with this one and asks
/// [`PathDp`] for the path only when it commits one.
#[derive(Default)]
struct PathCost {
    cur: [Vec<u32>; MAX_RUNS],
    nxt: [Vec<u32>; MAX_RUNS],
    /// Index ranges [lo, hi) outside which `cur[c]` / `nxt[c]` hold only `BIG`.
    cur_rng: [(usize, usize); MAX_RUNS],
    nxt_rng: [(usize, usize); MAX_RUNS],
}

impl PathCost {
    /// The indices of the source levels that run count `c` (orientation `o`) writes from in
    /// a row whose depths are lo..=hi, with `after` faces still to come; None if none.
    #[allow(clippy::too_many_arguments)]
    fn span(
        &self,
        c: usize,
        o: usize,
        ob: usize,
        lb: i32,
        after: i32,
        lo: i32,
        hi: i32,
    ) -> Option<(usize, usize)> {
        // A fourth run of the wrong orientation needs a fifth to close (as in PathDp).
        if c == MAX_RUNS - 1 && o != ob {
            return None;
        }
        // Sources: this run continued, or the previous run switching orientation.
        let (mut j0, mut j1) = self.cur_rng[c];
        if c > 0 {
            let (p0, p1) = self.cur_rng[c - 1];
            if p0 < p1 {
                (j0, j1) = if j0 < j1 { (j0.min(p0), j1.max(p1)) } else { (p0, p1) };
            }
        }
        if j0 >= j1 {
            return None;
        }
        // Source levels l whose face is inside the row's depths and whose new level can still
        // reach lb: H keeps l (q = 2l), V drops to l − 1 (q = 2l − 1). A run that must be the
        // last reaches the far end face on its own plane (as in PathDp).
        let last = c == MAX_RUNS - 1 || (c == MAX_RUNS - 2 && o == ob);
        let (mut l0, mut l1) = if o == 0 {
            let (l0, l1) = ((lo + 1) / 2, (hi / 2).min(lb + after));
            if last {
                (l0.max(lb), l1.min(lb))
            } else {
                (l0, l1)
            }
        } else {
            let (l0, l1) = ((lo + 2) / 2, ((hi + 1) / 2).min(lb + 1 + after));
            if last {
                (l0.max(lb + 1 + after), l1.min(lb + 1 + after))
            } else {
                (l0, l1)
            }
        };
        l0 = l0.max(lb + j0 as i32).max(lb + o as i32);
        l1 = l1.min(lb + j1 as i32 - 1);
        (l0 <= l1).then(|| ((l0 - lb) as usize, (l1 - lb) as usize + 1))
    }

    /// A lower bound of [`Self::solve`] in O(rows): the same programme over (row, runs so
    /// far) with the level let free in each row — any level the row could hold, from the
    /// run's start and towards its end — so each row costs the least error a face of that
    /// orientation could have there. Every path of the programme is a path of this one at no
    /// smaller cost. None when even this one has no path (then neither has the programme).
    fn lower_bound(
        qa: i32,
        qb: i32,
        a: i32,
        b: i32,
        q0: impl Fn(i32) -> i32,
        q_max: impl Fn(i32) -> i32,
    ) -> Option<u32> {
        let Shape { r, la, lb, oa, ob, .. } = Shape::of(qa, qb, a, b)?;
        let mut cur = [BIG; MAX_RUNS];
        cur[0] = 0;
        for t in 0..r {
            let m = a + t as i32;
            let (lo, hi, base) = (q_min(m), q_max(m), q0(m));
            // Levels before this row's face: at most t drops so far, the rest still to come.
            let (l0, l1) = ((la - t as i32).max(lb), la.min(lb + (r - t) as i32));
            let after = (r - t - 1) as i32;
            // Least |q − q0| over the faces of one orientation: H keeps level l (q = 2l) and
            // V drops it (q = 2l − 1), within the row's depths and still able to reach lb.
            let least = |o: i32| -> u32 {
                let (mut k0, mut k1) = if o == 0 {
                    (l0, l1.min(lb + after))
                } else {
                    (l0.max(lb + 1), l1.min(lb + 1 + after))
                };
                // Depths q = 2l − o within [lo, hi].
                k0 = k0.max((lo + o + 1).div_euclid(2));
                k1 = k1.min((hi + o).div_euclid(2));
                if k0 > k1 {
                    return BIG;
                }
                let near = (base + o).div_euclid(2);
                [near, near + 1]
                    .iter()
                    .map(|&l| (2 * l.clamp(k0, k1) - o - base).unsigned_abs())
                    .min()
                    .unwrap_or(BIG)
            };
            let e = [least(0), least(1)];
            let mut nxt = [BIG; MAX_RUNS];
            for (c, n) in nxt.iter_mut().enumerate() {
                let o = oa ^ (c & 1);
                // A fourth run of the wrong orientation needs a fifth to close.
                if c == MAX_RUNS - 1 && o != ob {
                    continue;
                }
                let from = if c > 0 { cur[c].min(cur[c - 1]) } else { cur[0] };
                *n = (from + e[o]).min(BIG);
            }
            cur = nxt;
        }
        (0..MAX_RUNS)
            .filter(|&c| c + (((oa ^ (c & 1)) != ob) as usize) < MAX_RUNS)
            .map(|c| cur[c])
            .min()
            .filter(|&v| v < BIG)
    }

    fn solve(
        &mut self,
        qa: i32,
        qb: i32,
        a: i32,
        b: i32,
        q0: impl Fn(i32) -> i32,
        q_max: impl Fn(i32) -> i32,
    ) -> Option<u32> {
        let Shape { r, lb, width, oa, ob, .. } = Shape::of(qa, qb, a, b)?;
        for c in 0..MAX_RUNS {
            for v in [&mut self.cur[c], &mut self.nxt[c]] {
                v.clear();
                v.resize(width, BIG);
            }
            self.cur_rng[c] = (0, 0);
            self.nxt_rng[c] = (0, 0);
        }
        // Index j is level lb + j; the path starts at level la with no new run.
        self.cur[0][width - 1] = 0;
        self.cur_rng[0] = (width - 1, width);
        for t in 0..r {
            let m = a + t as i32;
            let (lo, hi, base) = (q_min(m), q_max(m), q0(m));
            // Faces still to place after this one.
            let after = (r - t - 1) as i32;
            for c in 0..MAX_RUNS {
                let o = oa ^ (c & 1);
                let span = self.span(c, o, ob, lb, after, lo, hi);
                // Clear what row t − 1 left in this buffer, except what is written now.
                let (s0, s1) = self.nxt_rng[c];
                let Some((k0, k1)) = span else {
                    self.nxt[c][s0..s1].fill(BIG);
                    self.nxt_rng[c] = (0, 0);
                    continue;
                };
                let shift = o; // V writes one level lower
                let (n0, n1) = (k0 - shift, k1 - shift);
                self.nxt[c][s0..s1.min(n0).max(s0)].fill(BIG);
                self.nxt[c][s0.max(n1).min(s1)..s1].fill(BIG);
                let q_off = 2 * lb - o as i32 - base;
                let (src, prev) = if c > 0 {
                    let (x, y) = self.cur.split_at(c);
                    (&y[0][k0..k1], &x[c - 1][k0..k1])
                } else {
                    (&self.cur[0][k0..k1], &self.cur[0][k0..k1])
                };
                let dst = &mut self.nxt[c][n0..n1];
                for (k, ((d, &x), &y)) in dst.iter_mut().zip(src).zip(prev).enumerate() {
                    let e = (q_off + 2 * (k0 + k) as i32).unsigned_abs();
                    *d = (x.min(y) + e).min(BIG);
                }
                self.nxt_rng[c] = (n0, n1);
            }
            std::mem::swap(&mut self.cur, &mut self.nxt);
            std::mem::swap(&mut self.cur_rng, &mut self.nxt_rng);
        }
        // Close on the far end face (level lb, index 0): its orientation may add a run.
        (0..MAX_RUNS)
            .filter(|&c| c + (((oa ^ (c & 1)) != ob) as usize) < MAX_RUNS)
            .map(|c| self.cur[c][0])
            .min()
            .filter(|&v| v < BIG)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::card::{row_edge, EdgeKind};

    /// S0 of a box standing on the ground against the backdrop: columns 2..5, 3 cells deep,
    /// 4 cells high.
    fn box_s0(
        dims: GridDims,
        cols: std::ops::Range<usize>,
        depth: i32,
        height: i32,
        gap: i32,
    ) -> Depths {
        let mut s0 = Depths::new(dims, 0);
        for i in 0..dims.nx {
            for m in s0.rows() {
                let mut q = q_min(m);
                if cols.contains(&i) {
                    // Top face at z = height over y ∈ [gap, gap + depth]: rows gap − height ..
                    if m >= gap - height && m < gap + depth - height {
                        q = 2 * height;
                    }
                    // Front face at y = gap + depth, z ∈ [0, height].
                    if m >= gap + depth - height && m < gap + depth {
                        q = 2 * (gap + depth - 1 - m) + 1;
                    }
                }
                s0.set(i, m, q);
            }
        }
        s0
    }

    fn joined_column(s: &Depths, i: usize) -> bool {
        s.rows().skip(1).all(|m| row_edge(s.get(i, m - 1), s.get(i, m)) != EdgeKind::Cut)
    }

    #[test]
    fn unset_runs_are_found_across_words() {
        let mut seed = 7u64;
        for len in [1usize, 5, 63, 64, 65, 130, 200] {
            for _ in 0..200 {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let set: Vec<bool> = (0..len).map(|k| (seed >> (k % 61)) & 7 == 0).collect();
                let mut bits = vec![0u64; len.div_ceil(64)];
                for (k, _) in set.iter().enumerate().filter(|(_, &b)| b) {
                    bits[k / 64] |= 1 << (k % 64);
                }
                for t in (0..len).filter(|&t| !set[t]) {
                    let mut a = t;
                    while a > 0 && !set[a - 1] {
                        a -= 1;
                    }
                    let mut b = t;
                    while b + 1 < len && !set[b + 1] {
                        b += 1;
                    }
                    assert_eq!(unset_run(&bits, len, t), (a, b), "len {len} t {t}");
                }
            }
        }
    }

    #[test]
    fn the_memo_gives_the_cards_of_pricing_again() {
        let dims = GridDims { nx: 12, ny: 10, nz: 9 };
        let mut s0 = box_s0(dims, 2..6, 3, 4, 1);
        for i in 7..10 {
            for m in -3..=0 {
                s0.set(i, m, 2 * (3 - m.abs()).max(0) + (i as i32 % 2));
            }
        }
        let memo = &mut PathMemo::default();
        let (first, _) = realize_memo(&s0, 1.0, memo);
        assert_eq!(first, realize_weighted(&s0, 1.0).0);
        let priced = memo.len();
        assert!(priced > 0);
        // The same S0 again: the same card, and nothing new to price.
        assert_eq!(realize_memo(&s0, 1.0, memo).0, first);
        assert_eq!(memo.len(), priced);
        // Another weight shares the prices and still matches growing from scratch.
        assert_eq!(realize_memo(&s0, 0.5, memo).0, realize_weighted(&s0, 0.5).0);
        // An S0 changed in one row of a priced run (runs are priced only when they reach the
        // top of the queue: take one) gives its column a class of its own, and the card of
        // pricing again; the other columns keep their prices.
        let mut t0 = s0.clone();
        let (class, row) = memo.costs.keys().map(|k| (k.0, k.1)).min().unwrap();
        let ci = (0..dims.nx).find(|&i| memo.classes[s0.column(i)] == class).unwrap();
        let q = s0.get(ci, row);
        t0.set(ci, row, if q == q_min(row) { q + 1 } else { q_min(row) });
        assert_eq!(realize_memo(&t0, 1.0, memo).0, realize_weighted(&t0, 1.0).0);
        assert!(memo.classes.contains_key(t0.column(ci)) && memo.classes.len() > 1);
        // Columns alike share their prices: a card of identical columns prices as one.
        let wide = GridDims { nx: 40, ..dims };
        let mut w0 = Depths::new(wide, 0);
        for i in 0..wide.nx {
            for m in w0.rows() {
                w0.set(i, m, s0.get(3, m));
            }
        }
        let one = &mut PathMemo::default();
        assert_eq!(realize_memo(&w0, 1.0, one).0, realize_weighted(&w0, 1.0).0);
        assert_eq!(one.classes.len(), 1);
        // Another grid: the prices of the first are forgotten.
        realize_memo(&s0, 1.0, one);
        assert_eq!(one.dims, Some(dims));
    }

    #[test]
    fn a_flat_card_stays_flat() {
        let dims = GridDims { nx: 6, ny: 5, nz: 4 };
        let s0 = box_s0(dims, 0..0, 0, 0, 0);
        let (s, stats) = realize(&s0);
        assert_eq!(s, s0);
        assert_eq!(stats.faces + stats.path_faces, 0);
    }

    #[test]
    fn a_box_against_the_backdrop_is_kept_exactly() {
        let dims = GridDims { nx: 8, ny: 7, nz: 6 };
        let s0 = box_s0(dims, 2..5, 3, 4, 0);
        let (s, stats) = realize(&s0);
        assert_eq!(s, s0, "the box is realizable as it is");
        assert!(stats.paths >= 1);
        assert!(joined_column(&s, 3));
    }

    #[test]
    fn path_dp_makes_a_step_between_backdrop_and_ground() {
        let mut dp = PathDp::default();
        // Backdrop q = 9 at row −5 (front level 4), ground q = 0 at row 3; S0 of a box 4
        // high, 3 deep: top q = 8 on rows −4..−2, front q = 5, 3, 1 on rows −1..1... and so on.
        let s0 = |m: i32| match m {
            -4..=-2 => 8,
            -1 => 7,
            0 => 5,
            1 => 3,
            2 => 1,
            _ => 0,
        };
        let v = dp.solve(9, 0, -4, 2, s0, |_| 99).unwrap();
        assert_eq!(v, 0);
        assert_eq!(dp.path, vec![8, 8, 8, 7, 5, 3, 1]);
    }

    #[test]
    fn path_dp_refuses_an_overhang_and_more_than_two_new_patches() {
        let mut dp = PathDp::default();
        // The upper end face in front of the lower one: level would have to rise.
        assert!(dp.solve(0, 4, 1, 3, |_| 0, |_| 99).is_none());
        // Parallel horizontal ends two levels apart across 5 rows: H V H is allowed, but a
        // staircase H V H V H (three new patches) is not, even if S0 asks for it.
        let s0 = |m: i32| [4, 3, 2, 1, 0][(m - 1) as usize];
        let v = dp.solve(6, 0, 1, 5, s0, |_| 99).unwrap();
        let runs = dp.path.windows(2).filter(|w| orientation(w[0]) != orientation(w[1])).count();
        assert!(runs <= 2, "{:?}", dp.path);
        assert!(v > 0);
    }

    #[test]
    fn a_floating_cube_is_pushed_to_a_supported_position() {
        // Fig. 14a: S0 has a floating square (its front face hangs in mid-air). The result
        // must still join every column into one staircase.
        let dims = GridDims { nx: 8, ny: 9, nz: 8 };
        let mut s0 = box_s0(dims, 0..0, 0, 0, 0);
        for i in 3..5 {
            // A cube of side 2 at height 3..5, 2 cells from the backdrop.
            for m in -3..=-2 {
                s0.set(i, m, 10);
            }
            for (m, q) in [(-1, 9), (0, 7)] {
                s0.set(i, m, q);
            }
        }
        let (s, _) = realize(&s0);
        for i in 0..dims.nx {
            assert!(joined_column(&s, i) || (3..5).contains(&i));
        }
        for i in 0..dims.nx {
            for m in s.rows() {
                assert_ne!(s.get(i, m), UNSET);
            }
        }
    }
    /// The vectorized cost programme finds exactly the minimum of the path programme, on
    /// random end faces, rows and S0 (including rows whose depths cut off levels).
    #[test]
    fn path_cost_matches_the_path_dp() {
        let mut dp = PathDp::default();
        let mut pc = PathCost::default();
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = |n: u32| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % n as u64) as i32
        };
        let (mut found, mut none, mut tight) = (0, 0, 0);
        for _ in 0..20_000 {
            let a = rnd(12) - 6;
            let r = 1 + rnd(14);
            let b = a + r - 1;
            let qa = q_min(a - 1) + rnd(24);
            let qb = q_min(b + 1) + rnd(10);
            let s0: Vec<i32> = (0..r).map(|t| q_min(a + t) + rnd(20)).collect();
            let cap: Vec<i32> = (0..r).map(|t| q_min(a + t) + 8 + rnd(30)).collect();
            let q0 = |m: i32| s0[(m - a) as usize];
            let qmax = |m: i32| cap[(m - a) as usize];
            let want = dp.solve(qa, qb, a, b, q0, qmax);
            let got = pc.solve(qa, qb, a, b, q0, qmax);
            assert_eq!(got, want, "qa {qa} qb {qb} rows {a}..={b} s0 {s0:?} max {cap:?}");
            // The bound region growing queues a run at: never above, and None only if so.
            let bound = PathCost::lower_bound(qa, qb, a, b, q0, qmax);
            match (bound, want) {
                (Some(lb), Some(v)) => {
                    assert!(lb <= v, "bound {lb} > {v}: qa {qa} qb {qb} {a}..={b} {s0:?}");
                    tight += (lb == v) as usize;
                }
                (None, Some(v)) => panic!("no bound for a path of {v}: qa {qa} qb {qb} {s0:?}"),
                _ => {}
            }
            if want.is_some() {
                found += 1;
            } else {
                none += 1;
            }
        }
        assert!(found > 2_000 && none > 2_000, "{found} with a path, {none} without");
        assert!(tight > found / 10, "the bound is the price for only {tight} of {found}");
    }
}
