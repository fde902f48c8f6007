//! The priority queue of region growing (DESIGN §3.4): the elements in order of cost, at equal
//! cost paths before faces, then by column and row.
//!
//! A face's cost is a small integer (its error |q − q0|), and most faces offered continue a
//! neighbour's plane exactly (cost 0: 60 % of the offers on building-small-c at N = 512).
//! Faces of cost below [`BUCKETS`] live in one bit set per cost, indexed by the face's key
//! (column-major, so index order is (column, row) order), instead of a heap, where every
//! push and pop would cost a dozen cache misses; dearer faces wait in a heap of one integer
//! each (cost and key), and paths (their mean costs are fractions) in a heap of their own.
//! The order of the elements that count — one live element per face and per run — is
//! exactly that of one heap over (cost, kind, column, row).

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

pub(super) const PATH: u8 = 0;
pub(super) const FACE: u8 = 1;

/// One queue element. The order is that of `order` alone: (cost, kind, column, row) packed so
/// that one comparison of two integers decides it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Entry {
    /// Bits of the non-negative f64 cost: ordered like the number.
    cost: u64,
    /// Kind (0 for a path, 1 for a face: at equal cost a path, many faces at once, goes
    /// first) in the top bit, the column in the next 31, the row (biased) in the low 32.
    order: u64,
    pub ver: u32,
    /// A face's depth, or a path's last row.
    pub q: i32,
    /// For a path whose cost is only a lower bound: 1.
    pub lazy: u8,
}

impl Entry {
    pub fn new(cost: f64, kind: u8, i: usize, m: i32, ver: u32, q: i32, lazy: u8) -> Entry {
        let order = (kind as u64) << 63 | (i as u64) << 32 | (m as u32 ^ 0x8000_0000) as u64;
        Entry { cost: cost.to_bits(), order, ver, q, lazy }
    }
    pub fn kind(&self) -> u8 {
        (self.order >> 63) as u8
    }
    pub fn i(&self) -> usize {
        ((self.order >> 32) & 0x7fff_ffff) as usize
    }
    pub fn m(&self) -> i32 {
        (self.order as u32 ^ 0x8000_0000) as i32
    }
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        (self.cost, self.order) == (other.cost, other.order)
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        (self.cost, self.order).cmp(&(other.cost, other.order))
    }
}

/// A set of indices below a fixed bound with the least member found in a few word scans: one
/// bit per index, and above it levels of one bit per non-zero word below.
#[derive(Debug, Default)]
pub(super) struct MinBits {
    /// levels[0]: one bit per index; levels[k + 1]: one bit per word of levels[k].
    levels: Vec<Vec<u64>>,
}

impl MinBits {
    pub fn new(len: usize) -> MinBits {
        let mut levels = vec![vec![0u64; len.div_ceil(64).max(1)]];
        while levels.last().is_some_and(|l| l.len() > 1) {
            let n = levels.last().map_or(1, |l| l.len().div_ceil(64));
            levels.push(vec![0; n]);
        }
        MinBits { levels }
    }

    #[cfg(test)]
    pub fn contains(&self, k: usize) -> bool {
        self.levels[0][k / 64] >> (k % 64) & 1 == 1
    }

    pub fn insert(&mut self, mut k: usize) {
        for level in &mut self.levels {
            let was = level[k / 64];
            level[k / 64] = was | 1 << (k % 64);
            if was != 0 {
                return;
            }
            k /= 64;
        }
    }

    pub fn remove(&mut self, mut k: usize) {
        for level in &mut self.levels {
            let w = &mut level[k / 64];
            *w &= !(1 << (k % 64));
            if *w != 0 {
                return;
            }
            k /= 64;
        }
    }

    pub fn is_empty(&self) -> bool {
        self.levels.last().is_none_or(|top| top[0] == 0)
    }

    /// The least member.
    pub fn min(&self) -> Option<usize> {
        let top = self.levels.last()?;
        if top[0] == 0 {
            return None;
        }
        let mut k = 0usize;
        for level in self.levels.iter().rev() {
            k = k * 64 + level[k].trailing_zeros() as usize;
        }
        Some(k)
    }
}

/// Faces of cost below this wait in bit sets, one per cost.
pub(super) const BUCKETS: usize = 16;
const _: () = assert!(BUCKETS <= 32, "Queue::filled has a bit per bucket");
const NO_BUCKET: u8 = u8::MAX;

/// A dear face in [`Queue::dear`]: its cost above the key's bits.
const KEY_BITS: u32 = 40;
const NOT_DEAR: u32 = u32::MAX;

/// The queue: a heap of paths, the cheap faces as bit sets of their keys, one per cost, and
/// the dear faces as a heap of (cost, key), with each face's depth, bucket and dear cost
/// beside them.
#[derive(Debug)]
pub(super) struct Queue {
    heap: BinaryHeap<Reverse<Entry>>,
    /// Faces of cost [`BUCKETS`] or more: cost << [`KEY_BITS`] | key. An element is live while
    /// its cost is the face's `dear_e`; an element equal to the live one is the same face at
    /// the same place in the order, so whichever comes out first stands for both.
    dear: BinaryHeap<Reverse<u64>>,
    dear_e: Vec<u32>,
    buckets: Vec<MinBits>,
    face_q: Vec<i32>,
    face_bucket: Vec<u8>,
    /// Bit b set when bucket b holds a face: the cheapest one in one instruction.
    filled: u32,
}

/// What [`Queue::pop`] gives: a heap entry, or a face from a bucket (its key, cost and depth).
pub(super) enum Popped {
    Entry(Entry),
    Face(usize, u32, i32),
}

impl Queue {
    /// A queue for faces with keys below `faces` (below 2⁴⁰).
    pub fn new(faces: usize) -> Queue {
        debug_assert!((faces as u64) < 1 << KEY_BITS);
        Queue {
            heap: BinaryHeap::new(),
            dear: BinaryHeap::new(),
            dear_e: vec![NOT_DEAR; faces],
            buckets: (0..BUCKETS).map(|_| MinBits::new(faces)).collect(),
            face_q: vec![0; faces],
            face_bucket: vec![NO_BUCKET; faces],
            filled: 0,
        }
    }

    /// Offers face `k` at error `e` with depth q, replacing any element the face had.
    pub fn offer_face(&mut self, k: usize, e: u32, q: i32) {
        self.drop_face(k);
        self.face_q[k] = q;
        if (e as usize) < BUCKETS {
            self.buckets[e as usize].insert(k);
            self.filled |= 1 << e;
            self.face_bucket[k] = e as u8;
        } else {
            self.dear.push(Reverse((e as u64) << KEY_BITS | k as u64));
            self.dear_e[k] = e;
        }
    }

    /// Forgets face `k`'s element, if any (one in the dear heap stays there, outdated).
    pub fn drop_face(&mut self, k: usize) {
        let b = self.face_bucket[k];
        if b != NO_BUCKET {
            self.remove_from(b as usize, k);
        }
        self.dear_e[k] = NOT_DEAR;
    }

    /// Takes face k out of bucket b, which holds it.
    fn remove_from(&mut self, b: usize, k: usize) {
        self.buckets[b].remove(k);
        if self.buckets[b].is_empty() {
            self.filled &= !(1 << b);
        }
        self.face_bucket[k] = NO_BUCKET;
    }

    /// Queues a path.
    pub fn push(&mut self, e: Entry) {
        debug_assert_eq!(e.kind(), PATH);
        self.heap.push(Reverse(e));
    }

    /// The least element: by cost, and at equal cost a path before a face, faces by key.
    pub fn pop(&mut self) -> Option<Popped> {
        loop {
            // The cheapest face: a bucket's (every bucket is cheaper than the dear heap).
            let cheapest = (self.filled != 0).then(|| self.filled.trailing_zeros() as usize);
            let face_cost = match cheapest {
                Some(b) => Some(b as u64),
                None => self.dear.peek().map(|Reverse(x)| x >> KEY_BITS),
            };
            let path_first = match (self.heap.peek(), face_cost) {
                (None, None) => return None,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (Some(Reverse(top)), Some(c)) => top.cost <= (c as f64).to_bits(),
            };
            if path_first {
                return self.heap.pop().map(|Reverse(e)| Popped::Entry(e));
            }
            if let Some(b) = cheapest {
                let k = self.buckets[b].min()?;
                self.remove_from(b, k);
                return Some(Popped::Face(k, b as u32, self.face_q[k]));
            }
            let Reverse(x) = self.dear.pop()?;
            let (e, k) = ((x >> KEY_BITS) as u32, (x & ((1 << KEY_BITS) - 1)) as usize);
            if self.dear_e[k] == e {
                self.dear_e[k] = NOT_DEAR;
                return Some(Popped::Face(k, e, self.face_q[k]));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_bits_keeps_the_least_member_across_levels() {
        let mut seed = 11u64;
        for len in [1usize, 63, 64, 65, 4096, 4097, 300_000] {
            let mut set = MinBits::new(len);
            let mut model = std::collections::BTreeSet::new();
            for _ in 0..2000 {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let k = (seed >> 33) as usize % len;
                if seed & 1 == 0 {
                    set.insert(k);
                    model.insert(k);
                } else {
                    set.remove(k);
                    model.remove(&k);
                }
                assert_eq!(set.min(), model.first().copied(), "len {len}");
                assert_eq!(set.contains(k), model.contains(&k));
            }
        }
    }

    #[test]
    fn entries_order_by_cost_then_paths_then_column_and_row() {
        let e = |c: f64, kind, i, m| Entry::new(c, kind, i, m, 0, 0, 0);
        let mut v = [
            e(1.0, FACE, 0, -3),
            e(0.5, FACE, 2, 7),
            e(0.5, PATH, 3, -9),
            e(0.5, FACE, 2, -7),
            e(0.0, FACE, 9, 0),
        ];
        v.sort();
        let got: Vec<_> = v.iter().map(|e| (e.kind(), e.i(), e.m())).collect();
        assert_eq!(got, [(FACE, 9, 0), (PATH, 3, -9), (FACE, 2, -7), (FACE, 2, 7), (FACE, 0, -3)]);
    }

    #[test]
    fn the_queue_gives_the_order_of_one_heap() {
        let mut q = Queue::new(100);
        q.offer_face(40, 0, 6);
        q.offer_face(10, 2, 4);
        q.offer_face(20, 0, 8);
        q.offer_face(70, 40, 9);
        q.offer_face(30, 40, 8);
        q.offer_face(50, 2, 7);
        q.push(Entry::new(0.0, PATH, 3, 1, 1, 5, 0));
        q.push(Entry::new(0.25, PATH, 0, 1, 1, 5, 0));
        q.push(Entry::new(2.0, PATH, 5, 1, 1, 5, 0));
        q.push(Entry::new(40.0, PATH, 9, 1, 1, 5, 0));
        // Face 20 offered again at another cost: its first element goes. Face 60, dear, is
        // offered at 40, then 50, then 40 again with another depth: one element, the last.
        q.offer_face(20, 3, 8);
        q.offer_face(60, 40, 1);
        q.offer_face(60, 50, 2);
        q.offer_face(60, 40, 3);
        // Face 80 offered dear, then dropped.
        q.offer_face(80, 20, 1);
        q.drop_face(80);
        let mut got = Vec::new();
        while let Some(p) = q.pop() {
            got.push(match p {
                Popped::Entry(e) => (e.kind(), e.i() as i32, e.m()),
                Popped::Face(k, e, d) => (9, k as i32, (e * 100) as i32 + d),
            });
        }
        let want = [
            (PATH, 3, 1),
            (9, 40, 6),
            (PATH, 0, 1),
            (PATH, 5, 1),
            (9, 10, 204),
            (9, 50, 207),
            (9, 20, 308),
            (PATH, 9, 1),
            (9, 30, 4008),
            (9, 60, 4003),
            (9, 70, 4009),
        ];
        assert_eq!(got, want);
    }

    /// Random offers, drops, paths and pops against one ordered set of the live elements.
    #[test]
    fn the_queue_pops_what_one_ordered_set_of_live_elements_would() {
        use std::collections::BTreeSet;
        let mut rng = crate::test_util::Lcg(5);
        let mut r = |n: u64| rng.below(n);
        const FACES: usize = 300;
        let mut q = Queue::new(FACES);
        // (cost bits, kind, key) of the live elements; each face's live offer (cost, depth).
        let mut live: BTreeSet<(u64, u8, usize)> = BTreeSet::new();
        let mut offer: Vec<Option<(u32, i32)>> = vec![None; FACES];
        let mut paths = 0;
        for step in 0..20_000 {
            match r(10) {
                0..=4 => {
                    let k = r(FACES as u64) as usize;
                    let e =
                        if r(2) == 0 { r(BUCKETS as u64) } else { r(4 * BUCKETS as u64) } as u32;
                    let d = r(1000) as i32;
                    if let Some((old, _)) = offer[k] {
                        live.remove(&((old as f64).to_bits(), FACE, k));
                    }
                    q.offer_face(k, e, d);
                    offer[k] = Some((e, d));
                    live.insert(((e as f64).to_bits(), FACE, k));
                }
                5 => {
                    let k = r(FACES as u64) as usize;
                    if let Some((old, _)) = offer[k].take() {
                        live.remove(&((old as f64).to_bits(), FACE, k));
                    }
                    q.drop_face(k);
                }
                6 => {
                    // Paths have distinct keys here (a run's versions tell the grower which
                    // one counts); costs are fractions, sometimes equal to a face's.
                    let c = r(8 * BUCKETS as u64) as f64 / 2.0;
                    paths += 1;
                    q.push(Entry::new(c, PATH, paths, 0, 0, 0, 0));
                    live.insert((c.to_bits(), PATH, paths));
                }
                _ => {
                    let want = live.pop_first();
                    let got = q.pop().map(|p| match p {
                        Popped::Entry(e) => (e.cost, PATH, e.i()),
                        Popped::Face(k, e, d) => {
                            assert_eq!(offer[k], Some((e, d)), "step {step}: face {k}");
                            offer[k] = None;
                            ((e as f64).to_bits(), FACE, k)
                        }
                    });
                    assert_eq!(got, want, "step {step}");
                }
            }
        }
    }
}
