//! The path element's programmes (paper §5.2, Fig. 8; DESIGN §3.4): [`PathDp`] finds the
//! best staircase over a run of rows between two end faces, [`PathCost`] only its price (the
//! same minimum, vectorized), and [`PathCost::lower_bound`] a bound of it in O(rows).

use crate::card::{back_level, front_level, orientation, q_min};

/// The dynamic programme for a path element over (row, level, orientation, runs so far).
///
/// A staircase from line s = a (level La = ⌊qa/2⌋) to line s = b + 1 (level Lb = ⌈qb/2⌉):
/// each face keeps the level (horizontal, q = 2l) or drops it by one (vertical, q = 2l − 1).
/// Counting maximal same-orientation runs over end face, path, end face, at most four runs
/// means at most two new patches: one between parallel ends, two (a step) between
/// orthogonal ones — the patterns of Fig. 8 that keep Prop. 2.
#[derive(Default)]
pub(super) struct PathDp {
    cost: Vec<u32>,
    next: Vec<u32>,
    back: Vec<u16>,
    /// The best path's depths, rows a..=b.
    pub(super) path: Vec<i32>,
}

const MAX_RUNS: usize = 4;
const INF: u32 = u32::MAX;
/// "No path": a run's price in the memo and in the growing's table when it has none.
pub(super) const NONE: u32 = u32::MAX;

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
    pub(super) fn solve(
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
pub(super) struct PathCost {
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
    pub(super) fn lower_bound(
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

    pub(super) fn solve(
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
