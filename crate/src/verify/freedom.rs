//! Check 6: the planar linkage in the YZ plane has no degree of freedom with ground and
//! backdrop fixed.

use super::order::Adjacency;
use super::NONE;
use std::collections::VecDeque;

/// Arithmetic modulo the Mersenne prime 2^61 − 1.
const P61: u64 = (1 << 61) - 1;

#[inline]
fn mulm(a: u64, b: u64) -> u64 {
    let r = (a as u128) * (b as u128);
    let mut s = ((r as u64) & P61) + ((r >> 61) as u64);
    if s >= P61 {
        s -= P61;
    }
    if s >= P61 {
        s -= P61;
    }
    s
}

#[inline]
fn subm(a: u64, b: u64) -> u64 {
    if a >= b {
        a - b
    } else {
        a + P61 - b
    }
}

#[inline]
fn from_i64(v: i64) -> u64 {
    v.rem_euclid(P61 as i64) as u64
}

fn powm(mut a: u64, mut e: u64) -> u64 {
    let mut r = 1;
    while e > 0 {
        if e & 1 == 1 {
            r = mulm(r, a);
        }
        a = mulm(a, a);
        e >>= 1;
    }
    r
}

/// Sparse rows in echelon form over GF(2^61 − 1): each stored row starts with a 1 in its pivot
/// column, and its other entries lie in later columns.
struct Echelon {
    pivot: Vec<u32>,
    pub(super) rows: Vec<Vec<(u32, u64)>>,
    buf: Vec<(u32, u64)>,
}

impl Echelon {
    pub(super) fn new(cols: usize) -> Self {
        Echelon { pivot: vec![NONE; cols], rows: Vec::new(), buf: Vec::new() }
    }
    /// Reduces a row (sorted by column, no zeros) against the pivots; keeps it if independent.
    fn insert(&mut self, mut row: Vec<(u32, u64)>) {
        loop {
            let Some(&(c, v)) = row.first() else { return };
            let pr = self.pivot[c as usize];
            if pr == NONE {
                let inv = powm(v, P61 - 2);
                for e in row.iter_mut() {
                    e.1 = mulm(e.1, inv);
                }
                self.pivot[c as usize] = self.rows.len() as u32;
                self.rows.push(row);
                return;
            }
            // row −= v · pivot row (whose leading entry is 1: the leading entry cancels).
            let prow = &self.rows[pr as usize];
            let buf = &mut self.buf;
            buf.clear();
            let (mut x, mut y) = (1, 1);
            while x < row.len() || y < prow.len() {
                let cx = row.get(x).map_or(u32::MAX, |e| e.0);
                let cy = prow.get(y).map_or(u32::MAX, |e| e.0);
                if cx < cy {
                    buf.push(row[x]);
                    x += 1;
                } else if cy < cx {
                    buf.push((cy, subm(0, mulm(v, prow[y].1))));
                    y += 1;
                } else {
                    let s = subm(row[x].1, mulm(v, prow[y].1));
                    if s != 0 {
                        buf.push((cx, s));
                    }
                    x += 1;
                    y += 1;
                }
            }
            std::mem::swap(&mut row, buf);
        }
    }
}

/// The infinitesimal degrees of freedom of the card as a planar linkage in the YZ plane
/// (DESIGN §4): every hinge is parallel to X; each patch other than ground and backdrop is a
/// rigid body with velocity (vy, vz, ω); a hinge point p = (y, z) between patches a and b asks
/// va(p) = vb(p), with v(p) = (vy − ω·z, vz + ω·y). The rank is taken modulo a large prime: that
/// rank never exceeds the rational one, so a zero here proves zero over Q. Returns the degrees of
/// freedom and the patches that move in a random null-space vector (those that move in some
/// motion, with overwhelming probability).
pub(super) fn degrees_of_freedom(
    np: usize,
    adj: &Adjacency,
    hinges: &[(u32, u32, i64, i64)],
    fixed: &[u32],
) -> (usize, Vec<u32>) {
    // Variables in breadth-first order from the fixed patches keep the elimination banded.
    let mut var = vec![NONE; np];
    let mut order: Vec<u32> = Vec::with_capacity(np);
    let mut seen = vec![false; np];
    let mut queue: VecDeque<u32> = VecDeque::new();
    for &f in fixed {
        seen[f as usize] = true;
        queue.push_back(f);
    }
    let mut next_root = 0usize;
    loop {
        while let Some(x) = queue.pop_front() {
            if !fixed.contains(&x) {
                var[x as usize] = order.len() as u32;
                order.push(x);
            }
            for &nb in adj.of(x) {
                if !seen[nb as usize] {
                    seen[nb as usize] = true;
                    queue.push_back(nb);
                }
            }
        }
        while next_root < np && seen[next_root] {
            next_root += 1;
        }
        if next_root == np {
            break;
        }
        seen[next_root] = true;
        queue.push_back(next_root as u32);
    }
    let nvars = 3 * order.len();
    let mut rows: Vec<(u32, Vec<(u32, u64)>)> = Vec::with_capacity(2 * hinges.len());
    for &(a, b, y, z) in hinges {
        let mut ry: Vec<(u32, u64)> = Vec::with_capacity(4);
        let mut rz: Vec<(u32, u64)> = Vec::with_capacity(4);
        for (p, sign) in [(a, 1i64), (b, -1i64)] {
            let v = var[p as usize];
            if v == NONE {
                continue;
            }
            let base = 3 * v;
            ry.push((base, from_i64(sign)));
            ry.push((base + 2, from_i64(-sign * z)));
            rz.push((base + 1, from_i64(sign)));
            rz.push((base + 2, from_i64(sign * y)));
        }
        for mut r in [ry, rz] {
            r.retain(|e| e.1 != 0);
            r.sort_unstable_by_key(|e| e.0);
            if let Some(&(c, _)) = r.first() {
                rows.push((c, r));
            }
        }
    }
    rows.sort_by_key(|r| r.0);
    let mut ech = Echelon::new(nvars);
    for (_, r) in rows {
        ech.insert(r);
    }
    let dof = nvars - ech.rows.len();
    if dof == 0 {
        return (0, Vec::new());
    }
    // A random null-space vector: random free variables, pivots solved from the back.
    let mut x = vec![0u64; nvars];
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    for (c, xc) in x.iter_mut().enumerate() {
        if ech.pivot[c] == NONE {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            *xc = seed % P61;
        }
    }
    for c in (0..nvars).rev() {
        let pr = ech.pivot[c];
        if pr == NONE {
            continue;
        }
        let row = &ech.rows[pr as usize];
        let mut s = 0u64;
        for &(cc, v) in &row[1..] {
            s = (s + mulm(v, x[cc as usize])) % P61;
        }
        x[c] = subm(0, s);
    }
    let mut loose: Vec<u32> = order
        .iter()
        .enumerate()
        .filter(|(k, _)| x[3 * k..3 * k + 3].iter().any(|&v| v != 0))
        .map(|(_, &p)| p)
        .collect();
    loose.sort_unstable();
    (dof, loose)
}
