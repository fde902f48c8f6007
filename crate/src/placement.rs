//! Placement that works without thinking (paper §6, Fig. 12; DESIGN §1.1): which axis of the
//! file is up, and a search over rotation, backdrop depth and ground height for the card
//! closest to the model.
//!
//! The search runs the whole pipeline on coarse grids, first over [`ROTATIONS`], then over
//! [`BACKDROPS`] and [`GROUNDS`] for the best rotations, and ranks the cards by their view deviation
//! (DESIGN §7.2) against the *whole* model — standing on its own lowest point, against a wall
//! at its rearmost point — so that a backdrop through the middle of the building is paid for
//! by what it cuts away, not rewarded for leaving less to match. Deviations are divided by the
//! model's size, so cards of different scales compare fairly. The default stays within 45° of
//! the model's own front (a plain back wall is easy to match and says nothing of the
//! building); other sides are offered as alternatives.

use crate::error::Result;
use crate::import::Mesh;
use crate::options::{Options, UpAxis};
use crate::pipeline::{self, Card};
use crate::view::{self, Stage, ViewDeviation};
use crate::voxelize;
use serde::Serialize;

/// Resolution of the cards compared for backdrop and ground (round 2).
pub const SEARCH_N: u32 = 40;
/// Resolution of the cards compared for rotation (round 1).
pub const SEARCH_N_ROTATION: u32 = 32;
/// Rotations tried about the vertical axis, degrees: around the front, and the other sides.
pub const ROTATIONS: [f64; 10] = [0.0, 15.0, 30.0, 45.0, 345.0, 330.0, 315.0, 90.0, 180.0, 270.0];
/// Rotations near the front kept for round 2.
pub const KEPT_ROTATIONS: usize = 2;
/// Backdrop depths tried, as fractions of the model's depth.
pub const BACKDROPS: [f64; 3] = [0.0, 0.25, 0.5];
/// Ground heights tried, as fractions of the model's height.
pub const GROUNDS: [f64; 2] = [0.0, 0.15];
/// A card seen from another side than the model's front must score this much better (a
/// factor on its score) to be chosen.
pub const TURN_PENALTY: f64 = 1.1;
/// The price of one fold in the ranking, as a share of the model's size in deviation: a
/// hundred folds weigh as much as a deviation of 1 % of the model's size. A building turned
/// off its axes steps every wall into many small folds; this keeps that for where it pays.
pub const FOLD_COST: f64 = 1e-4;
/// Candidates of the coarse rounds grown again at the full resolution, besides the plain
/// placement (rotation, backdrop and ground 0).
pub const CONFIRMED: usize = 2;
/// A confirmed placement whose mean deviation from its visible surface (Eq. 3, per base
/// face, mm on the sheet) exceeds the plain placement's by more than this factor is not
/// chosen over it.
pub const E_TOLERANCE: f64 = 1.0;
/// Alternatives returned besides the best.
pub const ALTERNATIVES: usize = 4;

/// One placement and how close its card came.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Candidate {
    pub up_axis: UpAxis,
    pub rotate_deg: f64,
    pub ground: f64,
    pub backdrop: f64,
    /// The ranking figure: lower is better (see [`score`]).
    pub score: f64,
    /// The coarse card's view deviation against the whole model.
    pub view: ViewDeviation,
    /// The coarse card's layout, for a thumbnail (print-style SVG).
    #[serde(skip)]
    pub card: Option<Card>,
}

impl Candidate {
    /// `options` with this placement.
    pub fn apply(&self, options: &Options) -> Options {
        Options {
            up_axis: self.up_axis,
            rotate_deg: self.rotate_deg,
            ground: self.ground,
            backdrop: self.backdrop,
            ..options.clone()
        }
    }
}

/// What the search found: the detected up axis, the best placement first, then up to
/// [`ALTERNATIVES`] others, each from a different rotation or depth.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Search {
    pub up_axis: UpAxis,
    pub candidates: Vec<Candidate>,
    /// Placements tried.
    pub tried: usize,
    pub ms: f64,
}

/// Which axis of the file is up, from two signs read on a coarse voxel grid (N = 32), each in
/// the Y and the Z reading:
/// - *support*: the share of marked cells with material below them in their column — a real
///   model, often open at the bottom, is fully supported only in its true reading;
/// - *taper*: a building narrows towards the top, so its filled cross-section is larger in the
///   lower third than in the upper third along the true up axis, and about the same at both
///   ends of the front–back axis.
///
/// Y is kept (glTF says Y) unless Z is clearly better on one sign and not clearly worse on the
/// other. The thresholds were set on the shared models and the procedural buildings in both
/// orientations (the tests below); a model symmetric in both readings stays Y.
pub fn detect_up(mesh: &Mesh) -> UpAxis {
    let o = Options { resolution: 32, ..Options::default() };
    let Ok(vox) = voxelize::voxelize(mesh, &o) else {
        return UpAxis::Y;
    };
    let d = vox.dims;
    // Filled cross-sections: per layer along z (the file's Y) and along y (the file's Z), the
    // sum over columns i of the span between the first and last marked cell.
    let mut z_lo = vec![usize::MAX; d.nx * d.nz];
    let mut z_hi = vec![0usize; d.nx * d.nz];
    let mut y_lo = vec![usize::MAX; d.nx * d.ny];
    let mut y_hi = vec![0usize; d.nx * d.ny];
    vox.for_each(|i, j, k| {
        let a = i * d.nz + k;
        z_lo[a] = z_lo[a].min(j);
        z_hi[a] = z_hi[a].max(j);
        let b = i * d.ny + j;
        y_lo[b] = y_lo[b].min(k);
        y_hi[b] = y_hi[b].max(k);
    });
    let section = |lo: &[usize], hi: &[usize], layers: usize| -> Vec<f64> {
        (0..layers)
            .map(|l| {
                (0..d.nx)
                    .map(|i| {
                        let a = i * layers + l;
                        if lo[a] == usize::MAX {
                            0.0
                        } else {
                            (hi[a] - lo[a] + 1) as f64
                        }
                    })
                    .sum()
            })
            .collect()
    };
    // Layers along the file's Y are card z (index k), along the file's Z card y (index j).
    let taper = |a: &[f64]| {
        let used: Vec<f64> = a.iter().copied().skip_while(|v| *v == 0.0).collect();
        let used: Vec<f64> = {
            let end = used.iter().rposition(|v| *v > 0.0).map_or(0, |p| p + 1);
            used[..end].to_vec()
        };
        let n = used.len();
        let max = used.iter().copied().fold(0.0, f64::max);
        if n < 3 || max == 0.0 {
            return 0.0;
        }
        let third = n / 3;
        let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len().max(1) as f64;
        (mean(&used[..third]) - mean(&used[n - third..])) / max
    };
    let ty = taper(&section(&z_lo, &z_hi, d.nz));
    // For a Z-up file its base is its lowest Z, which the Y reading puts at the back (low y).
    let tz = taper(&section(&y_lo, &y_hi, d.ny));
    // Support: the share of marked cells with material below them in their column (or in
    // the lowest two layers), in each reading: a building stands on what is below it; an
    // open-bottomed real model is fully supported in its true reading.
    let (mut sy, mut sz, mut n) = (0usize, 0usize, 0usize);
    vox.for_each(|i, j, k| {
        n += 1;
        sy += (k < 2 || y_lo[i * d.ny + j] < k) as usize;
        sz += (j < 2 || z_lo[i * d.nz + k] < j) as usize;
    });
    let (sy, sz) = (sy as f64 / n.max(1) as f64, sz as f64 / n.max(1) as f64);
    // Y (as glTF says) unless the evidence for Z is clear: full support in the Y reading
    // settles it for Y; full support only along Z, or a clear taper along Z, for Z.
    let stands_y = sy >= 0.995 && sy > sz + 0.05;
    let stands_z = sz >= 0.995 && sz > sy + 0.05 && tz >= ty - 0.2;
    let tapers_z = tz > 0.15 && tz > ty + 0.15 && sz >= sy - 0.15;
    if !stands_y && (stands_z || tapers_z) {
        UpAxis::Z
    } else {
        UpAxis::Y
    }
}

/// The ranking figure of a card against the whole model: the mean depth deviation of the two
/// views as a fraction of the model's size, plus the share of the silhouettes missed times
/// 0.1, plus [`FOLD_COST`] per fold; times [`TURN_PENALTY`] when seen from another side than
/// the front.
pub fn score(
    view: &ViewDeviation,
    size_cells: f64,
    rotate_deg: f64,
    mm_per_cell: f64,
    folds: usize,
) -> f64 {
    let dev = view.mean_mm / mm_per_cell / size_cells.max(1.0);
    let s = dev + (1.0 - view.iou) * 0.1 + FOLD_COST * folds as f64;
    if rotate_deg.rem_euclid(360.0) == 0.0 {
        s
    } else {
        s * TURN_PENALTY
    }
}
/// The stage of the whole model in `card`'s grid (standing on its lowest point against a
/// wall at its rearmost point, whatever the card's ground and backdrop), and the model's size
/// in cells; `placed` is the model placed in the card frame ([`pipeline::placed_model`]).
pub fn whole_stage(card: &Card, placed: &[[[f64; 3]; 3]]) -> (Stage, f64) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in placed.iter().flatten() {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let d = card.layout.dims;
    let stage = Stage {
        planes: [lo[1], lo[2]],
        depth: (d.m_end() as f64).max(hi[1]),
        height: (-d.m_min() as f64).max(hi[2]),
    };
    let size = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
    (stage, size)
}

/// Does `card` clip the model at its ground or backdrop (so that the whole model's view
/// differs from the card's own view deviation)? `placed` as for [`whole_stage`]. Not when the
/// whole model's stage is the card's own to a millionth of a cell (the placed model is
/// computed again, in another order).
pub fn clips_model(card: &Card, placed: &[[[f64; 3]; 3]]) -> bool {
    let (a, b) = (whole_stage(card, placed).0, Stage::of_card(&card.layout));
    let near = |x: f64, y: f64| (x - y).abs() <= 1e-6;
    !(near(a.planes[0], b.planes[0])
        && near(a.planes[1], b.planes[1])
        && near(a.depth, b.depth)
        && near(a.height, b.height))
}

/// The view deviation of `card` against the whole model (on [`whole_stage`]), and the model's
/// size in cells.
pub fn against_whole(card: &Card, mesh: &Mesh) -> (ViewDeviation, f64) {
    let placed = pipeline::placed_model(mesh, &card.placement);
    let (stage, size) = whole_stage(card, &placed);
    (view::view_deviation_on(&card.layout, &placed, &stage, view::PIXELS_ACROSS_QUICK), size)
}

fn try_one(mesh: &Mesh, o: &Options) -> Result<Candidate> {
    let card = pipeline::generate_mesh(mesh, o, &mut |_, _| {})?;
    let (view, size) = against_whole(&card, mesh);
    let k = card.layout.sheet.mm_per_cell;
    let folds = card.layout.mountains.len() + card.layout.valleys.len();
    Ok(Candidate {
        up_axis: o.up_axis,
        rotate_deg: o.rotate_deg,
        ground: o.ground,
        backdrop: o.backdrop,
        score: score(&view, size, o.rotate_deg, k, folds),
        view,
        card: Some(card),
    })
}

/// Searches placements for `mesh` with the other settings of `options` (sheet, margin,
/// minimum feature, openings); `up` fixes the up axis, or it is detected. In two rounds:
/// 1. every rotation of [`ROTATIONS`] with the backdrop and the ground at the model's back and
///    foot, at N = [`SEARCH_N_ROTATION`], openings off;
/// 2. for the [`KEPT_ROTATIONS`] best rotations within ±45° of the front, every backdrop of
///    [`BACKDROPS`] and ground of [`GROUNDS`], at N = [`SEARCH_N`].
///
/// 3. the best [`CONFIRMED`] of those and the plain placement again at the full resolution;
///    one whose mean deviation from its visible surface is worse than the plain one's
///    ([`E_TOLERANCE`]) ranks after it.
///
/// The best confirmed card comes first (within 45° of the front: the default), its `card`
/// at the full resolution; the alternatives are the next best of round 2 and the best other
/// sides of round 1, with their coarse cards.
pub fn search(mesh: &Mesh, options: &Options, up: Option<UpAxis>) -> Result<Search> {
    let t0 = crate::pipeline::now_ms();
    options.validate()?;
    let up_axis = up.unwrap_or_else(|| detect_up(mesh));
    let base = Options {
        up_axis,
        edits: Default::default(),
        // The coarse rounds compare placements as they come; a fold budget is met at the end.
        max_folds: None,
        // Colour changes no geometry: only the confirmed cards are coloured.
        colour: false,
        ground: 0.0,
        backdrop: 0.0,
        ..options.clone()
    };
    let mut tried = 0;
    let mut last_err = None;
    let mut round1 = Vec::new();
    let tries: Vec<Options> = ROTATIONS
        .iter()
        .map(|&rotate_deg| Options {
            resolution: SEARCH_N_ROTATION.min(options.resolution),
            rotate_deg,
            openings: false,
            ..base.clone()
        })
        .collect();
    // The candidates are grown in parallel natively (`par`), and taken in this order.
    for r in crate::par::map(&tries, |o| try_one(mesh, o)) {
        tried += 1;
        match r {
            Ok(c) => round1.push(c),
            Err(e) => last_err = Some(e),
        }
    }
    round1.sort_by(|a, b| a.score.total_cmp(&b.score));
    let near_front = |r: f64| {
        let r = r.rem_euclid(360.0);
        r <= 45.0 || r >= 315.0
    };
    let rotations: Vec<f64> = round1
        .iter()
        .filter(|c| near_front(c.rotate_deg))
        .take(KEPT_ROTATIONS)
        .map(|c| c.rotate_deg)
        .collect();
    let mut round2 = Vec::new();
    let mut tries = Vec::new();
    for &rotate_deg in &rotations {
        for &backdrop in &BACKDROPS {
            for &ground in &GROUNDS {
                tries.push(Options {
                    resolution: SEARCH_N.min(options.resolution),
                    rotate_deg,
                    backdrop,
                    ground,
                    ..base.clone()
                });
            }
        }
    }
    for r in crate::par::map(&tries, |o| try_one(mesh, o)) {
        tried += 1;
        match r {
            Ok(c) => round2.push(c),
            Err(e) => last_err = Some(e),
        }
    }
    round2.sort_by(|a, b| a.score.total_cmp(&b.score));
    let mut out: Vec<Candidate> = Vec::new();
    let push = |c: &Candidate, out: &mut Vec<Candidate>| {
        let same = |o: &Candidate| {
            o.rotate_deg == c.rotate_deg && o.backdrop == c.backdrop && o.ground == c.ground
        };
        if out.len() <= ALTERNATIVES && !out.iter().any(same) {
            out.push(c.clone());
        }
    };
    if let Some(best) = round2.first() {
        push(best, &mut out);
    }
    // Alternatives: two more depths of the front, then the best other sides.
    for c in round2.iter().skip(1).take(2) {
        push(c, &mut out);
    }
    for c in round1.iter().filter(|c| !near_front(c.rotate_deg)) {
        push(c, &mut out);
    }
    for c in round2.iter().chain(&round1) {
        push(c, &mut out);
    }
    if out.is_empty() {
        return Err(last_err.expect("a placement was tried"));
    }
    // The coarse grid does not always foretell the fine one (region growing can lay a short
    // building flat at one resolution and not at another): the best [`CONFIRMED`] and the
    // plain placement are grown at the full resolution and ranked again.
    let plain = Options {
        resolution: options.resolution,
        max_folds: options.max_folds,
        colour: options.colour,
        ..base.clone()
    };
    let mut confirmed: Vec<Candidate> = Vec::new();
    let picks: Vec<Options> = out
        .iter()
        .take(CONFIRMED)
        .map(|c| c.apply(&plain))
        .chain(std::iter::once(plain.clone()))
        .collect();
    // Each distinct pick grown once (in parallel natively), then taken in order as before.
    let mut distinct: Vec<Options> = Vec::new();
    for o in &picks {
        if !distinct.contains(o) {
            distinct.push(o.clone());
        }
    }
    let grown = crate::par::map(&distinct, |o| try_one(mesh, o).ok());
    for o in picks {
        if confirmed.iter().any(|c| c.apply(&plain) == o) {
            continue;
        }
        tried += 1;
        let k = distinct.iter().position(|d| *d == o).expect("each pick is among them");
        if let Some(c) = &grown[k] {
            confirmed.push(c.clone());
        }
    }
    // A placement only replaces the plain one if its card is no further from its visible
    // surface either (the mean deviation of Eq. 3 per base face, in mm on the sheet).
    let e_mm = |c: &Candidate| {
        c.card
            .as_ref()
            .map_or(f64::INFINITY, |k| k.fidelity.mean_deviation * k.layout.sheet.mm_per_cell)
    };
    let plain_e = confirmed.iter().find(|c| c.apply(&plain) == plain).map(e_mm);
    confirmed.sort_by(|a, b| {
        let bad = |c: &Candidate| plain_e.is_some_and(|p| e_mm(c) > p * E_TOLERANCE);
        bad(a).cmp(&bad(b)).then(a.score.total_cmp(&b.score))
    });
    let mut all = confirmed;
    for c in out {
        if !all.iter().any(|a| a.apply(&plain) == c.apply(&plain)) && all.len() <= ALTERNATIVES {
            all.push(c);
        }
    }
    Ok(Search { up_axis, candidates: all, tried, ms: crate::pipeline::now_ms() - t0 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample;

    #[test]
    fn a_house_written_z_up_is_read_z_up_and_one_written_y_up_y_up() {
        let house = sample::eaves_house();
        assert_eq!(detect_up(&house), UpAxis::Y);
        assert_eq!(detect_up(&sample::z_up(&house)), UpAxis::Z);
        assert_eq!(detect_up(&sample::temple()), UpAxis::Y);
        assert_eq!(detect_up(&sample::z_up(&sample::temple())), UpAxis::Z);
        assert_eq!(detect_up(&sample::stepped_pyramid(5)), UpAxis::Y);
        assert_eq!(detect_up(&sample::z_up(&sample::stepped_pyramid(5))), UpAxis::Z);
    }
}
#[cfg(test)]
mod shared {
    use crate::options::UpAxis;

    /// The shared models (Y-up files) are read Y-up; written Z-up, three of four are read Z-up
    /// (building-small-c is nearly the same both ways and stays Y: the glTF default).
    #[test]
    fn the_shared_models_keep_y_and_most_are_found_when_written_z_up() {
        for (m, z_found) in [
            ("building-garage", true),
            ("building-small-b", true),
            ("building-small-c", false),
            ("grass-trees-tall", true),
        ] {
            let p = format!("{}/../tests/models/{m}.glb", env!("CARGO_MANIFEST_DIR"));
            let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{p}: {e}"));
            let f = crate::pipeline::InputFile { name: format!("{m}.glb"), bytes };
            let mesh = crate::import::load(&[f], &Default::default()).unwrap();
            assert_eq!(super::detect_up(&mesh), UpAxis::Y, "{m}");
            let want = if z_found { UpAxis::Z } else { UpAxis::Y };
            assert_eq!(super::detect_up(&crate::sample::z_up(&mesh)), want, "{m} written Z-up");
        }
        for m in crate::sample::HARD_BUILDINGS.iter().filter(|m| **m != "house-z") {
            let mesh = crate::sample::hard_building(m).unwrap();
            assert_eq!(super::detect_up(&mesh), UpAxis::Y, "{m}");
        }
    }
}
