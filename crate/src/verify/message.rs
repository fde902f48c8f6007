//! Check 7 (DESIGN §4, §6.2): a message lies on flat ground or backdrop paper, clear of every
//! line, and a stencil's pieces are simple polygons apart from each other, so that nothing but
//! the pieces comes loose.

use super::faces::Cells;
use super::patches::Topology;
use super::sheet::Sheet;
use super::{Cat, Problems, NONE};
use crate::layout::Layout;

/// Do the closed segments a–b and c–d meet?
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        let v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
        (v > 0.0) as i8 - (v < 0.0) as i8
    };
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    let (o1, o2, o3, o4) = (orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b));
    (o1 != o2 && o3 != o4)
        || (o1 == 0 && on(a, b, c))
        || (o2 == 0 && on(a, b, d))
        || (o3 == 0 && on(c, d, a))
        || (o4 == 0 && on(c, d, b))
}

fn inside(p: [f64; 2], poly: &[[f64; 2]]) -> bool {
    let mut k = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
        {
            k = !k;
        }
    }
    k
}

fn bbox(c: &[[f64; 2]]) -> [f64; 4] {
    c.iter().fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, p| {
        [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])]
    })
}

fn edges(c: &[[f64; 2]]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    (0..c.len()).map(move |k| (c[k], c[(k + 1) % c.len()]))
}

/// Why stencil pieces could let paper come loose, if they could: a piece with under three
/// points, not finite, of no area, crossing itself, or meeting or holding another piece. Pieces
/// that are simple and apart leave the paper round them in one piece (the complement of
/// disjoint discs is connected), so each counter stays held.
pub fn stencil_problem(pieces: &[Vec<[f64; 2]>]) -> Option<String> {
    for (k, c) in pieces.iter().enumerate() {
        if c.len() < 3 || c.iter().flatten().any(|v| !v.is_finite()) {
            return Some(format!("stencil piece {k} has under three finite points"));
        }
        let n = c.len();
        for i in 0..n {
            for j in i + 1..n {
                if j == i + 1 || (i == 0 && j == n - 1) {
                    continue;
                }
                let (a, b) = (c[i], c[(i + 1) % n]);
                let (p, q) = (c[j], c[(j + 1) % n]);
                if segments_meet(a, b, p, q) {
                    return Some(format!("stencil piece {k} crosses or touches itself"));
                }
            }
        }
    }
    let boxes: Vec<[f64; 4]> = pieces.iter().map(|c| bbox(c)).collect();
    for a in 0..pieces.len() {
        for b in a + 1..pieces.len() {
            let (p, q) = (boxes[a], boxes[b]);
            if p[2] < q[0] || q[2] < p[0] || p[3] < q[1] || q[3] < p[1] {
                continue;
            }
            let meet = edges(&pieces[a])
                .any(|(u, v)| edges(&pieces[b]).any(|(s, t)| segments_meet(u, v, s, t)));
            if meet || inside(pieces[a][0], &pieces[b]) || inside(pieces[b][0], &pieces[a]) {
                return Some(format!(
                    "stencil pieces {a} and {b} meet: the paper between them would come loose"
                ));
            }
        }
    }
    None
}

/// Check 7 on `layout.message`: every base face near each outline (its box grown by a cell) in
/// the ground patch, or every one in the backdrop patch; a stencil's pieces as above.
pub(super) fn check_message(
    layout: &Layout,
    sh: &Sheet,
    cells: &Cells,
    topo: &Topology,
    fixed: [Option<u32>; 2],
    pr: &mut Problems,
) {
    let Some(msg) = &layout.message else { return };
    let outlines = msg.glyphs.iter().flat_map(|g| g.contours.iter()).chain(msg.pieces.iter());
    let mut role = None;
    for c in outlines {
        let b = bbox(c);
        if c.len() < 3 || !b.iter().all(|v| v.is_finite()) {
            pr.add(Cat::Message, || "a message outline has under three finite points".into());
            continue;
        }
        let (lo, hi) = layout.bounds();
        if b[0] < lo[0] || b[1] < lo[1] || b[2] > hi[0] || b[3] > hi[1] {
            pr.add(Cat::Message, || {
                format!("a message outline reaches off the sheet ({b:?} cells)")
            });
            continue;
        }
        for (i, m) in crate::message::cells_near(layout, b) {
            let cell = sh.cell(i as i64, m as i64);
            let want = if m >= 0 { fixed[0] } else { fixed[1] };
            let p = topo.patch_of[cell];
            let ok = p != NONE
                && !cells.hole[cell]
                && want == Some(p)
                && *role.get_or_insert(m >= 0) == (m >= 0);
            if !ok {
                pr.add(Cat::Message, || {
                    format!(
                        "the message lies on or within a cell of base face (col {i}, row {m}), \
                         which is not flat {} paper",
                        if m >= 0 { "ground" } else { "backdrop" }
                    )
                });
                return;
            }
        }
    }
    if let Some(why) = stencil_problem(&msg.pieces) {
        pr.add(Cat::Message, || why);
    }
}
