//! The priority queue of region growing (DESIGN §3.4): the elements in order of cost, at equal
//! cost paths before faces, then by column and row.
//!
//! A face's cost is a small integer (its error |q − q0|), and most faces offered continue a
//! neighbour's plane exactly (cost 0: 60 % of the offers on building-small-c at N = 512).
//! Faces of cost below [`BUCKETS`] live in one bit set per cost, indexed by the face's key
//! (column-major, so index order is (column, row) order), instead of the heap, where every
//! push and pop would cost a dozen cache misses; the heap keeps paths (their mean costs are
//! fractions) and dearer faces. The order of the elements that count — one live element per
//! face and per run — is exactly that of one heap over (cost, kind, column, row).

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

/// The queue: a heap of entries, and the cheap faces as bit sets of their keys, one per cost,
/// with each face's depth and bucket beside them.
#[derive(Debug)]
pub(super) struct Queue {
    heap: BinaryHeap<Reverse<Entry>>,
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
    /// A queue for faces with keys below `faces`.
    pub fn new(faces: usize) -> Queue {
        Queue {
            heap: BinaryHeap::new(),
            buckets: (0..BUCKETS).map(|_| MinBits::new(faces)).collect(),
            face_q: vec![0; faces],
            face_bucket: vec![NO_BUCKET; faces],
            filled: 0,
        }
    }

    /// Offers face `k` (column i, row m) at error `e` with depth q, replacing any element
    /// the face had (whose version the caller has bumped).
    pub fn offer_face(&mut self, k: usize, i: usize, m: i32, e: u32, q: i32, ver: u32) {
        self.drop_face(k);
        if (e as usize) < BUCKETS {
            self.buckets[e as usize].insert(k);
            self.filled |= 1 << e;
            self.face_q[k] = q;
            self.face_bucket[k] = e as u8;
        } else {
            self.heap.push(Reverse(Entry::new(e as f64, FACE, i, m, ver, q, 0)));
        }
    }

    /// Forgets face `k`'s element in a bucket, if any (a heap element is outdated by its
    /// version instead).
    pub fn drop_face(&mut self, k: usize) {
        let b = self.face_bucket[k];
        if b != NO_BUCKET {
            self.remove_from(b as usize, k);
        }
    }

    /// Takes face k out of bucket b, which holds it.
    fn remove_from(&mut self, b: usize, k: usize) {
        self.buckets[b].remove(k);
        if self.buckets[b].is_empty() {
            self.filled &= !(1 << b);
        }
        self.face_bucket[k] = NO_BUCKET;
    }

    pub fn push(&mut self, e: Entry) {
        self.heap.push(Reverse(e));
    }

    /// The least element: by cost, and at equal cost a path before a face, faces by key.
    pub fn pop(&mut self) -> Option<Popped> {
        let cheapest = (self.filled != 0).then(|| self.filled.trailing_zeros() as usize);
        let heap_first = match (self.heap.peek(), cheapest) {
            (_, None) => true,
            (None, Some(_)) => false,
            (Some(Reverse(top)), Some(b)) => {
                let c = (b as f64).to_bits();
                top.cost < c || (top.cost == c && top.kind() == PATH)
            }
        };
        if heap_first {
            self.heap.pop().map(|Reverse(e)| Popped::Entry(e))
        } else {
            let b = cheapest?;
            let k = self.buckets[b].min()?;
            self.remove_from(b, k);
            Some(Popped::Face(k, b as u32, self.face_q[k]))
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
        q.offer_face(40, 1, 0, 0, 6, 1);
        q.offer_face(10, 0, 10, 2, 4, 1);
        q.offer_face(20, 0, 20, 0, 8, 1);
        q.offer_face(30, 0, 30, 40, 8, 1);
        q.offer_face(50, 1, 10, 2, 7, 1);
        q.push(Entry::new(0.0, PATH, 3, 1, 1, 5, 0));
        q.push(Entry::new(0.25, PATH, 0, 1, 1, 5, 0));
        q.push(Entry::new(2.0, PATH, 5, 1, 1, 5, 0));
        // Face 20 offered again at another cost: its first element goes.
        q.offer_face(20, 0, 20, 3, 8, 2);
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
            (FACE, 0, 30),
        ];
        assert_eq!(got, want);
    }
}
