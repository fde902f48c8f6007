//! Laying the grid on the model (DESIGN §3.2.1): the cell size and the columns' phase chosen
//! so that the model's main planes — the walls facing the viewer, roofs and ledges, side
//! walls — fall on grid planes, where the voxelization puts them exactly.
//!
//! The backdrop and the ground are grid planes y = 0 and z = 0 by construction, so a wall at
//! depth Y lies on a grid plane when Y / h is an integer, and a ledge at height Z when Z / h
//! is. The cell h may stray by [`FIT_RANGE`] from size / N; the columns may start anywhere in
//! their first cell. The choice minimises the area-weighted squared distance (in cells) of
//! the planes from their nearest grid plane, so a card no longer changes with where the grid
//! happens to fall (issue 23: the same model at N = 120 … 136).

use super::FIT_RANGE;

/// How the grid was laid: its cell, the columns' phase (the model's leftmost point lies at
/// grid x = `MARGIN_X` + phase, [`super::MARGIN_X`]) and what was left: the area-weighted mean squared distance of
/// the planes from grid planes, in cells², before and after.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridFit {
    pub cell: f64,
    pub phase: f64,
    pub misfit_before: f64,
    pub misfit: f64,
    /// The share of the model's area that faces an axis (within 1°): what the grid can be
    /// laid on. Under [`super::MIN_PLANAR`] the grid is not laid on it (an organic model).
    pub planar: f64,
}

/// A plane facing along one axis: its offset from that axis's origin (model units) and the
/// area of the model lying in it.
#[derive(Debug, Clone, Copy)]
struct Plane {
    at: f64,
    area: f64,
}

/// Triangles within this angle of facing an axis lie in a plane of it (cos 1°).
const FACING: f64 = 0.999_847_7;
/// Planes kept per axis, the largest first.
const PLANES: usize = 48;
/// A plane counts when it holds at least this share of the model's area.
const MIN_SHARE: f64 = 1e-3;
/// Steps of the scan over the cell's range.
const SCAN: usize = 480;
/// What a stray of the whole range costs, against a squared misfit of one cell², per unit
/// of plane area: a small pull towards the N asked for, so that a model with no planes
/// keeps it exactly.
const STRAY_COST: f64 = 1e-3;

/// Lays the grid for triangles `tris` (card frame, model units) whose axes start at `origin`
/// (the leftmost x, the backdrop's y, the ground's z), around the cell `h0` = size / N.
pub fn fit_grid(tris: &[[[f64; 3]; 3]], origin: [f64; 3], h0: f64) -> GridFit {
    let planes = planes(tris, origin, h0);
    let area: f64 = planes.iter().flatten().map(|p| p.area).sum();
    if area <= 0.0 {
        return GridFit { cell: h0, phase: 0.0, misfit_before: 0.0, misfit: 0.0, planar: 0.0 };
    }
    let [xs, ys, zs] = &planes;
    let cost = |h: f64| -> (f64, f64) {
        let yz: f64 = ys.iter().chain(zs).map(|p| p.area * off(p.at / h).powi(2)).sum();
        let (x, phase) = best_phase(xs, h);
        let stray = ((h - h0) / (h0 * FIT_RANGE)).powi(2) * STRAY_COST * area;
        ((yz + x) / area + stray / area, phase)
    };
    let (before, _) = cost(h0);
    // Candidates: an even scan of the range, and every cell that puts one of the larger
    // walls or ledges exactly on a grid plane.
    let (lo, hi) = (h0 * (1.0 - FIT_RANGE), h0 * (1.0 + FIT_RANGE));
    let mut cands: Vec<f64> = (0..=SCAN).map(|s| lo + (hi - lo) * s as f64 / SCAN as f64).collect();
    for p in ys.iter().take(8).chain(zs.iter().take(8)) {
        let (k0, k1) = ((p.at / hi).ceil().max(1.0) as u64, (p.at / lo).floor() as u64);
        cands.extend((k0..=k1.min(k0 + 64)).map(|k| p.at / k as f64));
    }
    let mut best = (before, h0, cost(h0).1);
    for h in cands {
        let (c, phase) = cost(h);
        if c < best.0 - 1e-12 {
            best = (c, h, phase);
        }
    }
    // To six significant digits: cells that lay the same planes, found from another N or
    // another plane's float, are the same cell, and so the same card. The phase for it.
    let cell = best.1;
    let unit = 10f64.powi(cell.log10().floor() as i32 - 5);
    let cell = (cell / unit).round() * unit;
    let (_, phase) = best_phase(xs, cell);
    let misfit = |h: f64, phase: f64| {
        let yz: f64 = ys.iter().chain(zs).map(|p| p.area * off(p.at / h).powi(2)).sum();
        let x: f64 = xs.iter().map(|p| p.area * off(p.at / h + phase).powi(2)).sum();
        (yz + x) / area
    };
    GridFit {
        cell,
        phase,
        misfit_before: misfit(h0, 0.0),
        misfit: misfit(cell, phase),
        planar: planar_share(tris),
    }
}

/// The share of the area of `tris` whose triangles face an axis within 1°.
pub fn planar_share(tris: &[[[f64; 3]; 3]]) -> f64 {
    let (mut facing, mut total) = (0.0, 0.0);
    for t in tris {
        let (u, v) = (sub(t[1], t[0]), sub(t[2], t[0]));
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        total += len;
        if n.iter().any(|c| c.abs() >= FACING * len) {
            facing += len;
        }
    }
    if total > 0.0 {
        facing / total
    } else {
        0.0
    }
}

/// Distance of u from the nearest integer.
#[inline]
fn off(u: f64) -> f64 {
    u - u.round()
}

/// The columns' phase in [0, 1) that lays the side walls best on column lines at cell h, and
/// its area-weighted squared misfit. A model mirror-symmetric across X keeps its mirror
/// plane on a column line or a column's middle, so its card can be symmetric too.
fn best_phase(xs: &[Plane], h: f64) -> (f64, f64) {
    if xs.is_empty() {
        return (0.0, 0.0);
    }
    let cost = |phase: f64| xs.iter().map(|p| p.area * off(p.at / h + phase).powi(2)).sum::<f64>();
    let frac = |u: f64| u - u.floor();
    // A side wall's phase to 1/1024 of a cell (a hair under 1 is 0: the same columns, one
    // further on), so that walls laid alike from another plane's float are the same columns.
    let snapped = |u: f64| {
        let p = (frac(u) * 1024.0).round() / 1024.0;
        if p >= 1.0 {
            0.0
        } else {
            p
        }
    };
    let mut cands: Vec<f64> = vec![0.0];
    match mirror(xs) {
        Some(c) => cands.extend([frac(-c / h), frac(0.5 - c / h)]),
        None => cands.extend(xs.iter().map(|p| snapped(-p.at / h))),
    }
    let mut best = (f64::INFINITY, 0.0);
    for phase in cands {
        let c = cost(phase);
        if c < best.0 - 1e-12 {
            best = (c, phase);
        }
    }
    best
}

/// The mirror plane of the side walls (offset from the leftmost x), when they are
/// mirror-symmetric about the middle of their extent: nine tenths of their area has a
/// partner of like area at the mirrored place.
fn mirror(xs: &[Plane]) -> Option<f64> {
    let (a, b) =
        xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.at), b.max(p.at)));
    if b.is_nan() || a.is_nan() || b <= a {
        return None;
    }
    let c = 0.5 * (a + b);
    let tol = (b - a) * 1e-4;
    let total: f64 = xs.iter().map(|p| p.area).sum();
    let matched: f64 = xs
        .iter()
        .filter(|p| {
            xs.iter().any(|q| {
                (q.at - (2.0 * c - p.at)).abs() <= tol
                    && (q.area - p.area).abs() <= 0.1 * p.area.max(q.area)
            })
        })
        .map(|p| p.area)
        .sum();
    (matched >= 0.9 * total).then_some(c)
}

/// The planes facing X, Y and Z, offsets from `origin`, largest first: what lies in the
/// backdrop or the ground (or behind or below) is left out, and so are planes holding under
/// [`MIN_SHARE`] of the area.
fn planes(tris: &[[[f64; 3]; 3]], origin: [f64; 3], h0: f64) -> [Vec<Plane>; 3] {
    let mut raw: [Vec<Plane>; 3] = Default::default();
    let mut total = 0.0;
    for t in tris {
        let (u, v) = (sub(t[1], t[0]), sub(t[2], t[0]));
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        total += 0.5 * len;
        for a in 0..3 {
            if n[a].abs() >= FACING * len {
                let at = (t[0][a] + t[1][a] + t[2][a]) / 3.0 - origin[a];
                // The backdrop and the ground lie on grid planes already (a tenth of a cell
                // from them is the same plane); the leftmost x is a side like any other.
                if a == 0 || at > 0.1 * h0 {
                    raw[a].push(Plane { at, area: 0.5 * len });
                }
            }
        }
    }
    let tol = h0 * 1e-3;
    raw.map(|mut ps| {
        ps.sort_by(|p, q| p.at.total_cmp(&q.at));
        let mut merged: Vec<Plane> = Vec::new();
        for p in ps {
            match merged.last_mut() {
                // Coplanar triangles: the area-weighted mean offset.
                Some(m) if p.at - m.at <= tol => {
                    m.at = (m.at * m.area + p.at * p.area) / (m.area + p.area);
                    m.area += p.area;
                }
                _ => merged.push(p),
            }
        }
        merged.retain(|p| p.area >= MIN_SHARE * total);
        merged.sort_by(|p, q| q.area.total_cmp(&p.area));
        merged.truncate(PLANES);
        merged
    })
}

#[inline]
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> [[[f64; 3]; 3]; 2] {
        [[a, b, c], [a, c, d]]
    }

    /// The six faces of an axis-aligned box.
    fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> Vec<[[f64; 3]; 3]> {
        let [x0, y0, z0] = lo;
        let [x1, y1, z1] = hi;
        let mut t = Vec::new();
        t.extend(quad([x0, y1, z0], [x1, y1, z0], [x1, y1, z1], [x0, y1, z1])); // front
        t.extend(quad([x0, y0, z0], [x0, y0, z1], [x1, y0, z1], [x1, y0, z0])); // back
        t.extend(quad([x0, y0, z1], [x0, y1, z1], [x1, y1, z1], [x1, y0, z1])); // top
        t.extend(quad([x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0])); // bottom
        t.extend(quad([x0, y0, z0], [x0, y1, z0], [x0, y1, z1], [x0, y0, z1])); // left
        t.extend(quad([x1, y0, z0], [x1, y0, z1], [x1, y1, z1], [x1, y1, z0])); // right
        t
    }

    #[test]
    fn a_box_lands_on_grid_planes() {
        // 2 × 1.37 × 0.9: at N = 100 the faces at 1.37 and 0.9 fall between grid planes.
        let tris = cuboid([0.0; 3], [2.0, 1.37, 0.9]);
        let h0 = 2.0 / 100.0;
        let f = fit_grid(&tris, [0.0; 3], h0);
        assert!((f.cell / h0 - 1.0).abs() <= FIT_RANGE + 1e-12);
        // Before: the front face half a cell off (68.5 cells); after, every face within a
        // twentieth of a cell of a grid plane, the sides (0 and 2.0) within a twelfth.
        assert!(f.misfit < 0.005 && f.misfit < f.misfit_before / 10.0, "{f:?}");
        for at in [1.37, 0.9] {
            assert!(off(at / f.cell).abs() < 0.05, "{at}: {}", at / f.cell);
        }
        for at in [0.0, 2.0] {
            assert!(off(at / f.cell + f.phase).abs() < 0.08, "{at}: {f:?}");
        }
    }

    #[test]
    fn a_model_with_no_planes_keeps_its_cell() {
        // A tilted triangle: nothing faces an axis.
        let tris = vec![[[0.0, 0.0, 0.0], [1.0, 0.3, 0.2], [0.2, 1.0, 0.7]]];
        let f = fit_grid(&tris, [0.0; 3], 0.01);
        assert_eq!((f.cell, f.phase), (0.01, 0.0));
    }

    #[test]
    fn side_walls_set_the_phase_and_a_mirror_plane_stays_on_a_line_or_a_middle() {
        // Two boxes: side walls at 0.0, 0.33, 0.67 and 1.0 (mirror-symmetric about 0.5).
        let mut tris = cuboid([0.0, 0.0, 0.0], [0.33, 0.5, 0.5]);
        tris.extend(cuboid([0.67, 0.0, 0.0], [1.0, 0.5, 0.5]));
        let f = fit_grid(&tris, [0.0; 3], 1.0 / 64.0);
        let c = 0.5 / f.cell + f.phase;
        assert!((2.0 * c - (2.0 * c).round()).abs() < 1e-9, "mirror plane at {c} cells");
    }
}
