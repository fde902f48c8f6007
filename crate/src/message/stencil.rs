//! The stencil (DESIGN §6.2): the glyphs' union less bridge strips, so that every counter
//! stays joined to the paper round it and each piece cut out is a simple polygon.

use super::{union, Glyph};
use crate::error::{Error, Result};
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::float::single::SingleFloatOverlay;

/// Bridge width for letters of cap height `size` mm: 15 % of it, at least the minimum feature
/// (up to a quarter of the cap height) and 0.4 mm.
pub(super) fn bridge_mm(size: f64, min_feature_mm: f64) -> f64 {
    (0.15 * size).max(min_feature_mm.min(0.25 * size)).max(0.4)
}

fn bbox(c: &[[f64; 2]]) -> [f64; 4] {
    c.iter().fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, p| {
        [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])]
    })
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

/// Twice the signed area.
fn area2(c: &[[f64; 2]]) -> f64 {
    (0..c.len())
        .map(|k| {
            let (a, b) = (c[k], c[(k + 1) % c.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

/// A shape (outer contour, then holes) less a strip across each hole: vertical through the
/// hole's middle on the first pass, horizontal on the second.
fn bridged(shape: Vec<Vec<[f64; 2]>>, bridge: f64, pass: usize) -> Vec<Vec<Vec<[f64; 2]>>> {
    if shape.len() < 2 {
        return vec![shape];
    }
    let sb = bbox(&shape[0]);
    let w = bridge / 2.0;
    let strips: Vec<Vec<[f64; 2]>> = shape[1..]
        .iter()
        .map(|h| {
            let hb = bbox(h);
            let (x, y) = ((hb[0] + hb[2]) / 2.0, (hb[1] + hb[3]) / 2.0);
            if pass == 0 {
                rect(x - w, sb[1] - 1.0, x + w, sb[3] + 1.0)
            } else {
                rect(sb[0] - 1.0, y - w, sb[2] + 1.0, y + w)
            }
        })
        .collect();
    shape.overlay(&strips, OverlayRule::Difference, FillRule::NonZero)
}

/// The pieces cut out (sheet mm), each a simple polygon without holes.
pub(super) fn pieces(glyphs: &[Glyph], bridge: f64) -> Result<Vec<Vec<[f64; 2]>>> {
    let mut out = Vec::new();
    for shape in union(glyphs) {
        let mut todo = vec![shape];
        for pass in 0..3 {
            let mut next = Vec::new();
            for s in todo {
                if s.len() == 1 || pass == 2 {
                    next.push(s);
                } else {
                    next.extend(bridged(s, bridge, pass));
                }
            }
            todo = next;
        }
        for s in todo {
            if s.len() > 1 {
                return Err(Error::options(format!(
                    "the message cannot be cut as a stencil: a counter stays closed after the \
                     {bridge:.2} mm bridges; use a larger messageSize or messageMode print"
                )));
            }
            let c = s.into_iter().next().unwrap_or_default();
            if c.len() >= 3 && area2(&c).abs() / 2.0 > 1e-4 {
                out.push(c);
            }
        }
    }
    if let Some(why) = crate::verify::stencil_problem(&out) {
        return Err(Error::options(format!(
            "the message cannot be cut as a stencil ({why}): use a larger messageSize or messageMode print"
        )));
    }
    Ok(out)
}
