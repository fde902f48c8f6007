//! Region growing itself (DESIGN §3.4): the ground and backdrop seeds, the queue's two kinds
//! of element (a face, a path over a run of unvisited rows), what a commit re-queues, and the
//! runs' prices, read from the memo or a lower bound until a run reaches the top.

use super::memo::PathMemo;
use super::path::{PathCost, PathDp, NONE};
use super::queue::{Entry, Popped, Queue, FACE, PATH};
use super::GrowStats;
use crate::card::{orientation, q_min, row_edge, Depths, EdgeKind, Orientation, UNSET};
use std::collections::VecDeque;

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
    /// When S0 is mirror-symmetric across the fold's direction: the sum k of mirror columns
    /// (column i's mirror is k − i) and the mirrored range of columns.
    mirror: Option<Mirror>,
}

/// Column i ↔ column `k − i`, for i in `lo..=hi` (DESIGN §3.4, symmetry).
#[derive(Debug, Clone, Copy)]
struct Mirror {
    k: usize,
    lo: usize,
    hi: usize,
}

impl Mirror {
    /// The mirror of S0, when it has one: the columns that are not flat (ground and backdrop
    /// only) read the same from both ends. None for a flat card.
    fn of(s0: &Depths) -> Option<Mirror> {
        let d = s0.dims;
        let flat = |i: usize| (d.m_min()..d.m_end()).all(|m| s0.get(i, m) == q_min(m));
        let lo = (0..d.nx).find(|&i| !flat(i))?;
        let hi = (0..d.nx).rev().find(|&i| !flat(i))?;
        let k = lo + hi;
        (lo..=hi).all(|i| s0.column(i) == s0.column(k - i)).then_some(Mirror { k, lo, hi })
    }

    /// Column i's mirror, when it is another column.
    fn of_column(&self, i: usize) -> Option<usize> {
        (self.lo..=self.hi).contains(&i).then(|| self.k - i).filter(|&j| j != i)
    }
}

/// Computes S from S0 with a path's cost `path_weight` times its mean error per face,
/// pricing paths through `memo` (and adding the new prices to it).
pub(super) fn grow(s0: &Depths, path_weight: f64, memo: &mut PathMemo) -> (Depths, GrowStats) {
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
        mirror: Mirror::of(s0),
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
                self.take_face(i, em, e.q);
                // On a mirror-symmetric S0 the mirror face is taken with it, so that S is as
                // symmetric as S0 whatever the queue's order between the two.
                if let Some(j) = self.mirror.and_then(|mi| mi.of_column(i)) {
                    if !self.visited(j, em) {
                        self.take_face(j, em, e.q);
                    }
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
                self.take_path(i, a, b, &path);
                // The mirror column's run is the same run with the same ends (the two columns
                // were alike before this commit), so it takes the same path.
                if let Some(j) = self.mirror.and_then(|mi| mi.of_column(i)) {
                    if !self.visited(j, a) {
                        debug_assert_eq!(self.run_around(j, a), (a, b));
                        self.take_path(j, a, b, &path);
                    }
                }
            }
        }
    }

    /// Visits face (i, m) at depth q alone, and re-queues what that changes: the split or
    /// shrunk run that held it and its neighbours.
    fn take_face(&mut self, i: usize, m: i32, q: i32) {
        let k = self.key(i, m);
        // The run that held row m splits in two.
        let (a, b) = self.run_around(i, m);
        self.commit(i, m, q);
        self.face_ver[k] += 1;
        self.stats.faces += 1;
        self.after_commit(i, m, m);
        if a < m && m < b {
            let ka = self.key(i, a);
            self.run_ver[ka] += 1;
            self.push_run(i, a, m - 1);
            self.push_run(i, m + 1, b);
        } else if a < b {
            self.shrink_run(i, a, b, m, q);
        }
    }

    /// Visits rows a..=b of column i with `path`, and re-queues their neighbours.
    fn take_path(&mut self, i: usize, a: i32, b: i32, path: &[i32]) {
        for (t, &q) in path.iter().enumerate() {
            let m = a + t as i32;
            self.commit(i, m, q);
            let k = self.key(i, m);
            self.face_ver[k] += 1;
        }
        let k = self.key(i, a);
        self.run_ver[k] += 1;
        self.stats.paths += 1;
        self.stats.path_faces += path.len();
        self.after_commit(i, a, b);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_symmetric_s0_grows_a_symmetric_s_and_a_lopsided_one_has_no_mirror() {
        let opts = crate::Options { resolution: 64, ..Default::default() };
        let vox = crate::voxelize::voxelize(&crate::sample::temple(), &opts).unwrap();
        let s0 = crate::visible::visible(&vox);
        let m = Mirror::of(&s0).expect("the temple's S0 is symmetric");
        let mirrored = |s: &Depths| (m.lo..=m.hi).all(|i| s.column(i) == s.column(m.k - i));
        assert!(mirrored(&s0));
        for w in crate::realize::PATH_WEIGHTS {
            let (s, _) = grow(&s0, w, &mut PathMemo::default());
            assert!(mirrored(&s), "path weight {w}: S is not symmetric");
            let lattice = crate::lattice::Vertices::lattice(s.dims);
            let layout = crate::layout::build(&s, &lattice, [210.0, 297.0], 10.0);
            assert!(crate::verify::verify(&layout).ok, "path weight {w}: the verifier refuses S");
        }
        // One face off its mirror: no mirror, and the growing is the one-sided one.
        let mut lopsided = s0.clone();
        let (i, mm) = (m.lo, s0.dims.m_min() + 1);
        lopsided.set(i, mm, if s0.get(i, mm) == q_min(mm) { q_min(mm) + 1 } else { q_min(mm) });
        assert!(Mirror::of(&lopsided).is_none());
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
}
