//! The message in the folded 3D view (DESIGN §6.2): its shapes as triangles just off the
//! paper of the ground or the backdrop, dark — printed ink, or a stencil's holes.

use super::{stencil, Message};
use crate::folded::FoldedMesh;
use crate::layout::Layout;
use crate::options::{MessageMode, MessageOn};

/// How far the triangles stand off the paper, mm (above the ground, in front of the backdrop).
pub const LIFT_MM: f64 = 0.05;
/// Their colour, sRGB: ink, or the shadow seen through a stencil's holes.
const INK: [u8; 4] = [24, 22, 20, 255];
const HOLE: [u8; 4] = [70, 62, 54, 255];

fn area2(c: &[[f64; 2]]) -> f64 {
    (0..c.len())
        .map(|k| {
            let (a, b) = (c[k], c[(k + 1) % c.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Ear clipping of a simple polygon: triangles as indices into `poly`, counter-clockwise.
pub(crate) fn triangulate(poly: &[[f64; 2]]) -> Vec<[usize; 3]> {
    let mut idx: Vec<usize> = (0..poly.len()).collect();
    if area2(poly) < 0.0 {
        idx.reverse();
    }
    let mut out = Vec::new();
    while idx.len() > 3 {
        let m = idx.len();
        let ear = (0..m).find_map(|i| {
            let (a, b, c) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            let turn = cross(poly[a], poly[b], poly[c]);
            if turn == 0.0 {
                return Some((i, None));
            }
            if turn < 0.0 {
                return None;
            }
            let inside = idx.iter().any(|&p| {
                p != a
                    && p != b
                    && p != c
                    && cross(poly[a], poly[b], poly[p]) >= 0.0
                    && cross(poly[b], poly[c], poly[p]) >= 0.0
                    && cross(poly[c], poly[a], poly[p]) >= 0.0
            });
            (!inside).then_some((i, Some([a, b, c])))
        });
        let Some((i, tri)) = ear else { break };
        out.extend(tri);
        idx.remove(i);
    }
    if idx.len() == 3 && cross(poly[idx[0]], poly[idx[1]], poly[idx[2]]) > 0.0 {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
}

/// The simple polygons (sheet mm) the view draws: a stencil's pieces, or each printed glyph
/// split by hairline bridges into polygons without holes (a glyph that does not split, such
/// as 'ç' whose parts overlap: its outer contours, counters filled).
fn shapes(layout: &Layout, m: &Message) -> Vec<Vec<[f64; 2]>> {
    match m.mode {
        MessageMode::Stencil => m.outlines_mm(layout),
        MessageMode::Print => m
            .glyphs
            .iter()
            .flat_map(|g| {
                let mm = super::Glyph {
                    contours: g
                        .contours
                        .iter()
                        .map(|c| c.iter().map(|p| layout.sheet.to_mm(*p)).collect())
                        .collect(),
                    ..g.clone()
                };
                stencil::glyph(&mm, 0.02).unwrap_or_else(|_| {
                    let outer = mm.contours.iter().map(|c| area2(c)).fold(0.0, |a: f64, b| {
                        if b.abs() > a.abs() {
                            b
                        } else {
                            a
                        }
                    });
                    mm.contours
                        .into_iter()
                        .filter(|c| area2(c).signum() == outer.signum())
                        .collect()
                })
            })
            .collect(),
    }
}

/// Adds the layout's message, if any, to `mesh` (built by `folded::folded_mesh` from it):
/// its triangles after the faces', each vertex its colour (the faces' vertices, uncoloured
/// before, get alpha 0: the paper).
pub fn add_to_mesh(layout: &Layout, mesh: &mut FoldedMesh) {
    let Some(m) = &layout.message else { return };
    let n0 = mesh.positions.len() / 3;
    if mesh.colour.is_empty() {
        mesh.colour = vec![0; 4 * n0];
    }
    let (patch, orientation) = match m.on {
        MessageOn::Ground => (layout.ground, 0),
        MessageOn::Backdrop => (layout.backdrop, 1),
    };
    let rgba = if m.mode == MessageMode::Print { INK } else { HOLE };
    let sh = &layout.sheet;
    let k = sh.mm_per_cell;
    for poly in shapes(layout, m) {
        let base = (mesh.positions.len() / 3) as u32;
        for p in &poly {
            let c = sh.to_cells(*p);
            let (x, s) = (c[0] * k, c[1] * k);
            let at = match m.on {
                MessageOn::Ground => [x, s, LIFT_MM],
                MessageOn::Backdrop => [x, LIFT_MM, -s],
            };
            mesh.positions.extend(at.map(|v| v as f32));
            mesh.orientation.push(orientation);
            mesh.patch.push(patch);
            mesh.colour.extend_from_slice(&rgba);
        }
        for t in triangulate(&poly) {
            mesh.indices.extend(t.map(|i| base + i as u32));
        }
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    #[test]
    fn ear_clipping_covers_a_concave_polygon_exactly() {
        // An L and a comb, either winding.
        let l = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]];
        let mut comb = vec![[0.0, 0.0], [7.0, 0.0], [7.0, 3.0]];
        for t in 0..3 {
            let x = 6.0 - 2.0 * t as f64;
            comb.extend([[x, 1.0], [x - 1.0, 1.0], [x - 1.0, 3.0]]);
        }
        comb.push([0.0, 3.0]);
        for poly in [l, comb] {
            for p in [poly.clone(), poly.iter().rev().copied().collect()] {
                let tris = triangulate(&p);
                assert_eq!(tris.len(), p.len() - 2);
                let sum: f64 = tris.iter().map(|t| cross(p[t[0]], p[t[1]], p[t[2]])).sum();
                assert!(tris.iter().all(|t| cross(p[t[0]], p[t[1]], p[t[2]]) > 0.0));
                assert!((sum - area2(&p).abs()).abs() < 1e-9);
            }
        }
    }
}
