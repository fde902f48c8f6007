//! The stencil (DESIGN §6.2): each glyph less a vertical bridge strip through each of its
//! counters, so that every counter stays joined to the paper round it and each piece cut out
//! is a simple polygon. The glyph is cut into slabs between the strips by splitting its
//! contours along vertical lines (no general polygon boolean: the font's contours do not
//! overlap, which the pieces' check confirms).

use super::Glyph;
use crate::error::{Error, Result};

type P = [f64; 2];

/// Bridge width for letters of cap height `size` mm: 15 % of it, at least the minimum feature
/// (up to a quarter of the cap height) and 0.4 mm.
pub(super) fn bridge_mm(size: f64, min_feature_mm: f64) -> f64 {
    (0.15 * size).max(min_feature_mm.min(0.25 * size)).max(0.4)
}

/// Twice the signed area.
pub(super) fn area2(c: &[P]) -> f64 {
    (0..c.len())
        .map(|k| {
            let (a, b) = (c[k], c[(k + 1) % c.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

/// The region (even-odd) of closed `loops` on one side of the line x = a (`left`: x < a),
/// as closed loops that keep the input's orientation; `None` if the loops' orientations do
/// not pair up along the line (crossing or badly wound contours). No vertex may lie on the
/// line.
fn clip(loops: &[Vec<P>], a: f64, left: bool) -> Option<Vec<Vec<P>>> {
    let inside = |p: P| if left { p[0] < a } else { p[0] > a };
    let cross = |p: P, q: P| [a, p[1] + (a - p[0]) / (q[0] - p[0]) * (q[1] - p[1])];
    let mut out = Vec::new();
    // Chains inside the half-plane, each from an entry point on the line to an exit point.
    let mut chains: Vec<Vec<P>> = Vec::new();
    for l in loops {
        let n = l.len();
        let Some(first_out) = (0..n).find(|&k| !inside(l[k])) else {
            out.push(l.clone());
            continue;
        };
        let mut chain: Option<Vec<P>> = None;
        for step in 1..=n {
            let (p, q) = (l[(first_out + step - 1) % n], l[(first_out + step) % n]);
            match (inside(p), inside(q)) {
                (false, true) => chain = Some(vec![cross(p, q), q]),
                (true, true) => chain.as_mut()?.push(q),
                (true, false) => {
                    let mut c = chain.take()?;
                    c.push(cross(p, q));
                    chains.push(c);
                }
                (false, false) => {}
            }
        }
    }
    // Along the line the region lies between consecutive crossings (sorted by y): each such
    // interval joins an exit to an entry.
    let mut ends: Vec<(f64, usize, bool)> = Vec::new(); // (y, chain, is its entry)
    for (k, c) in chains.iter().enumerate() {
        ends.push((c[0][1], k, true));
        ends.push((c[c.len() - 1][1], k, false));
    }
    ends.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut next = vec![usize::MAX; chains.len()];
    for pair in ends.chunks(2) {
        let [(_, i, ei), (_, j, ej)] = pair else { return None };
        match (ei, ej) {
            (false, true) => next[*i] = *j,
            (true, false) => next[*j] = *i,
            _ => return None,
        }
    }
    let mut used = vec![false; chains.len()];
    for start in 0..chains.len() {
        if used[start] {
            continue;
        }
        let mut lp = Vec::new();
        let mut k = start;
        while !used[k] {
            used[k] = true;
            lp.extend_from_slice(&chains[k]);
            k = *next.get(k)?;
        }
        if k != start {
            return None;
        }
        out.push(lp);
    }
    Some(out)
}

/// `x` moved off every vertex's x (the splitting needs none on the line).
fn off_vertices(loops: &[Vec<P>], mut x: f64) -> f64 {
    while loops.iter().flatten().any(|p| (p[0] - x).abs() < 1e-7) {
        x += 3e-7;
    }
    x
}

/// One glyph's contours (sheet mm) less a vertical strip of width `bridge` through the
/// middle of each counter: simple loops without holes, or `None` when the contours do not
/// split cleanly.
fn glyph_pieces(contours: &[Vec<P>], bridge: f64) -> Option<Vec<Vec<P>>> {
    let outer = contours.iter().map(|c| area2(c)).max_by(|a, b| a.abs().total_cmp(&b.abs()))?;
    let is_hole = |c: &Vec<P>| area2(c).signum() != outer.signum();
    let mut strips: Vec<(f64, f64)> = contours
        .iter()
        .filter(|c| is_hole(c))
        .map(|h| {
            let (lo, hi) = h.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[0]), hi.max(p[0]))
            });
            let x = (lo + hi) / 2.0;
            (x - bridge / 2.0, x + bridge / 2.0)
        })
        .collect();
    strips.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for s in strips {
        match merged.last_mut() {
            Some(m) if s.0 <= m.1 => m.1 = m.1.max(s.1),
            _ => merged.push(s),
        }
    }
    // The slabs between the strips: x < a₁, b₁ < x < a₂, …, x > bₙ.
    let mut out = Vec::new();
    let mut rest: Vec<Vec<P>> = contours.to_vec();
    for &(a, b) in &merged {
        let a = off_vertices(&rest, a);
        out.extend(clip(&rest, a, true)?);
        let b = off_vertices(&rest, b);
        rest = clip(&rest, b, false)?;
    }
    out.extend(rest);
    // No counter may be left: every loop wound as the outer contour.
    if out.iter().any(|c| area2(c).signum() != outer.signum() && area2(c).abs() > 1e-9) {
        return None;
    }
    Some(out)
}

/// One glyph's pieces (sheet mm), or an `options` error naming the letter: contours that do
/// not split, or parts that touch (a composite glyph such as 'ç', whose cedilla meets the c).
pub(super) fn glyph(g: &Glyph, bridge: f64) -> Result<Vec<Vec<P>>> {
    let fail = |why: &str| {
        Error::options(format!(
            "the message cannot be cut as a stencil: the letter '{}' {why}; leave it out or use \
             messageMode print",
            g.ch
        ))
    };
    let ps: Vec<Vec<P>> = glyph_pieces(&g.contours, bridge)
        .ok_or_else(|| fail(&format!("does not split into pieces at its {bridge:.2} mm bridges")))?
        .into_iter()
        .filter(|c| c.len() >= 3 && area2(c).abs() / 2.0 > 1e-4)
        .collect();
    match crate::verify::stencil_problem(&ps) {
        Some(_) => Err(fail("has parts that touch, which a stencil cannot keep apart")),
        None => Ok(ps),
    }
}

/// The pieces cut out (sheet mm), each a simple polygon without holes, apart from each other.
pub(super) fn pieces(glyphs: &[Glyph], bridge: f64) -> Result<Vec<Vec<P>>> {
    let each: Vec<Vec<Vec<P>>> = glyphs.iter().map(|g| glyph(g, bridge)).collect::<Result<_>>()?;
    for (k, w) in each.windows(2).enumerate() {
        let two: Vec<Vec<P>> = w.concat();
        if crate::verify::stencil_problem(&two).is_some() {
            return Err(Error::options(format!(
                "the message cannot be cut as a stencil: the letters '{}' and '{}' touch; put a \
                 space between them or use messageMode print",
                glyphs[k].ch,
                glyphs[k + 1].ch
            )));
        }
    }
    let out: Vec<Vec<P>> = each.concat();
    if let Some(why) = crate::verify::stencil_problem(&out) {
        return Err(Error::options(format!(
            "the message cannot be cut as a stencil ({why}): use a larger messageSize, other \
             letters, or messageMode print"
        )));
    }
    Ok(out)
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    fn square(x0: f64, y0: f64, x1: f64, y1: f64, ccw: bool) -> Vec<P> {
        let s = vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        if ccw {
            s
        } else {
            s.into_iter().rev().collect()
        }
    }

    #[test]
    fn a_ring_splits_into_two_pieces_of_the_right_area() {
        // A 10 × 10 ring with a 6 × 6 counter, bridge 1: two U-shaped pieces.
        let ring = vec![square(0.0, 0.0, 10.0, 10.0, true), square(2.0, 2.0, 8.0, 8.0, false)];
        let ps = glyph_pieces(&ring, 1.0).unwrap();
        assert_eq!(ps.len(), 2);
        let area: f64 = ps.iter().map(|c| area2(c) / 2.0).sum();
        assert!((area - (100.0 - 36.0 - 1.0 * 4.0)).abs() < 1e-6, "{area}");
        assert!(ps.iter().all(|c| area2(c) > 0.0));
        assert!(crate::verify::stencil_problem(&ps).is_none());
        // No counter: the glyph as it is.
        let bar = vec![square(0.0, 0.0, 3.0, 1.0, false)];
        assert_eq!(glyph_pieces(&bar, 1.0).unwrap(), bar);
    }

    #[test]
    fn two_counters_side_by_side_and_a_bowl_over_a_stem() {
        // An 8-like shape turned on its side (two counters at different x), and a concave
        // outline whose strip line crosses it four times (a U over a bar).
        let two = vec![
            square(0.0, 0.0, 20.0, 10.0, true),
            square(2.0, 2.0, 8.0, 8.0, false),
            square(12.0, 2.0, 18.0, 8.0, false),
        ];
        let ps = glyph_pieces(&two, 1.0).unwrap();
        assert_eq!(ps.len(), 3);
        let area: f64 = ps.iter().map(|c| area2(c) / 2.0).sum();
        assert!((area - (200.0 - 72.0 - 2.0 * 4.0)).abs() < 1e-6, "{area}");
        let comb = vec![
            vec![
                [0.0, 0.0],
                [10.0, 0.0],
                [10.0, 10.0],
                [6.0, 10.0],
                [6.0, 4.0],
                [4.0, 4.0],
                [4.0, 10.0],
                [0.0, 10.0],
            ],
            square(1.0, 1.0, 9.0, 3.0, false),
        ];
        let ps = glyph_pieces(&comb, 0.5).unwrap();
        let area: f64 = ps.iter().map(|c| area2(c) / 2.0).sum();
        let whole = area2(&comb[0]) / 2.0 + area2(&comb[1]) / 2.0;
        // The strip at x = 5 crosses paper only below the slot: 1 + 1 of its 4 high.
        assert!((area - (whole - 0.5 * 2.0)).abs() < 1e-6, "{area} of {whole}");
        assert!(crate::verify::stencil_problem(&ps).is_none());
    }
}
