//! Placement that works without thinking (paper §6, Fig. 12; DESIGN §1.1): which axis of the
//! file is up, which way the model's walls run, and a search over rotation, backdrop depth and
//! ground height for the card closest to the model that a crafter would choose.
//!
//! The front is the rotation that puts the model's dominant walls ([`walls`]) along the fold,
//! facing the viewer; a model without a dominant wall direction keeps the file's own front and
//! tries [`ROTATIONS`]. The search compares rotations on coarse cards, then grows every depth
//! of [`BACKDROPS`] and [`GROUNDS`] on the chosen rotation at the full resolution, and ranks
//! the cards by their view deviation (DESIGN §7.2) against the *whole* model — standing on its
//! own lowest point, against a wall at its rearmost point — so that a backdrop through the
//! middle of the building is paid for by what it cuts away, not rewarded for leaving less to
//! match, and by the minutes a crafter spends on the card. Deviations are divided by the
//! model's size, so cards of different scales compare fairly. A card with fewer folds and a
//! lower view deviation than the one ranked first is chosen over it. The default stays on
//! the front (a plain back wall is easy to match and says nothing of the building); other
//! sides are offered as alternatives.

use crate::error::{Error, Result};
use crate::import::Mesh;
use crate::options::{Options, UpAxis};
use crate::pipeline::{self, Card};
use crate::view::{self, Stage, ViewDeviation};
use crate::voxelize;
use serde::{Deserialize, Serialize};

/// Resolution of the cards compared for rotation (round 1).
pub const SEARCH_N_ROTATION: u32 = 32;
/// Rotations tried about the vertical axis, degrees: around the front, and the other sides.
pub const ROTATIONS: [f64; 10] = [0.0, 15.0, 30.0, 45.0, 345.0, 330.0, 315.0, 90.0, 180.0, 270.0];
/// A wall direction dominates when [`Walls::strength`] is at least this. Measured
/// (`walls_strength_of_the_test_models` prints them): a box, the temple and the procedural
/// buildings 1.00, the shared buildings 0.95 (garage), 0.98 (small-b), 0.97 (small-c); the
/// grove of grass-trees-tall 0.11, the organic blob 0.004, a sphere 0.00. Halfway between.
pub const WALLS_DOMINATE: f64 = 0.5;
/// Turns off the walls' direction tried as alternatives (round 1 only), degrees.
pub const WALL_ALTERNATIVES: [f64; 2] = [15.0, -15.0];
/// Backdrop depths tried, as fractions of the model's depth.
pub const BACKDROPS: [f64; 3] = [0.0, 0.25, 0.5];
/// Ground heights tried, as fractions of the model's height.
pub const GROUNDS: [f64; 2] = [0.0, 0.15];
/// A card seen from another side than the model's front must score this much better (a
/// factor on its score) to be chosen.
pub const TURN_PENALTY: f64 = 1.1;
/// The price of one minute of cutting and folding by hand (`cost::cost`) in the ranking, as a
/// share of the model's size in deviation: five minutes (75 folds, or 2.4 m of cut) weigh as
/// much as a deviation of 1 % of the model's size. A building turned off its walls steps
/// every wall into many small folds and cuts; this keeps that for where it pays.
pub const MINUTE_COST: f64 = 2e-3;
/// A placement whose mean deviation from its visible surface (Eq. 3, per base
/// face, mm on the sheet) exceeds the plain placement's by more than this factor is not
/// chosen over it.
pub const E_TOLERANCE: f64 = 1.0;
/// Alternatives returned besides the best.
pub const ALTERNATIVES: usize = 4;

/// One placement and how close its card came.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Candidate {
    pub up_axis: UpAxis,
    pub rotate_deg: f64,
    pub ground: f64,
    pub backdrop: f64,
    /// The ranking figure: lower is better (see [`score`]).
    pub score: f64,
    /// The card's view deviation against the whole model.
    pub view: ViewDeviation,
    /// The card's folds (mountains + valleys).
    pub folds: usize,
    /// The card's cutting and folding time by hand, minutes (`cost::cost`).
    pub hand_minutes: f64,
    /// The resolution the card was grown at: the options' own for the confirmed cards (the
    /// best comes first), coarser for the rounds before.
    pub resolution: u32,
    /// The card's mean deviation from its visible surface (Eq. 3 per base face), mm on the
    /// sheet: a placement further from it than the plain one ranks after it.
    pub e_mm: f64,
    /// The view deviation against the whole model (mm) of the card as the user gets it, its
    /// cut lines on the model's outlines (§3.5.2), where the try was asked for them (the
    /// confirmed cards); what [`dominates`] compares. The ranking ([`score`]) stays on the
    /// grid's lines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delivered_mm: Option<f64>,
    /// The card's layout as a thumbnail (print-style SVG), where the try was grown in wasm
    /// (natively: `card`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub svg: Option<String>,
    /// The card, where the try was grown here.
    #[serde(skip)]
    pub card: Option<Card>,
}

impl Candidate {
    /// This candidate without its card (its figures and thumbnail only).
    pub fn without_card(&self) -> Candidate {
        Candidate {
            up_axis: self.up_axis,
            rotate_deg: self.rotate_deg,
            ground: self.ground,
            backdrop: self.backdrop,
            score: self.score,
            view: self.view.clone(),
            folds: self.folds,
            hand_minutes: self.hand_minutes,
            resolution: self.resolution,
            e_mm: self.e_mm,
            delivered_mm: self.delivered_mm,
            svg: self.svg.clone(),
            card: None,
        }
    }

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
    /// The model's wall direction (`None`: no walls), dominant or not; when it dominates the
    /// search's front is its rotation.
    pub walls: Option<Walls>,
    /// Placements tried.
    pub tried: usize,
    pub ms: f64,
}

/// The model's dominant wall direction (DESIGN §1.1), read in the card frame of `up` before
/// any rotation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Walls {
    /// The rotation (degrees, in (−45, 45], to a tenth) that turns the walls
    /// parallel and perpendicular to the fold; its quarter turns show the other sides.
    pub rotate_deg: f64,
    /// How much one direction, folded modulo 90°, dominates: the length of the area-weighted
    /// mean of the horizontal normals' angle × 4 on the unit circle, 0 (no direction: a
    /// sphere, a tree) to 1 (a box).
    pub strength: f64,
}

impl Walls {
    /// Does one wall direction dominate (at least [`WALLS_DOMINATE`])?
    pub fn dominate(&self) -> bool {
        self.strength >= WALLS_DOMINATE
    }
}

/// The dominant wall direction of `mesh` read with `up` as the up axis: each triangle's normal
/// (its cross product, so area-weighted) is mapped into the card frame (DESIGN §1), and its
/// horizontal part h, of length |h| = 2·area·sin(tilt) (a wall counts whole, a roof in part,
/// a floor not at all), adds |h|·(cos 4θ, sin 4θ), θ its angle: the four walls of a box, and
/// both faces of each, agree. The mean's angle ÷ 4 is the walls' direction φ; the rotation
/// −φ turns them onto the axes. `None` for a model without walls (every triangle flat or
/// degenerate).
pub fn walls(mesh: &Mesh, up: UpAxis) -> Option<Walls> {
    let (mut c4, mut s4, mut total) = (0.0f64, 0.0f64, 0.0f64);
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|p| {
            let [x, y, z] = p.map(f64::from);
            // The up-axis map of DESIGN §1 (horizontal part only: card x, y).
            match up {
                UpAxis::Y => [x, z, y],
                UpAxis::Z => [x, -y, z],
            }
        });
        let (u, v) =
            ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
        // Horizontal part of u × v.
        let (hx, hy) = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2]);
        let len = hx.hypot(hy);
        if !(len.is_finite() && len > 0.0) {
            continue;
        }
        let (cx, cy) = (hx / len, hy / len);
        // (cos 2θ, sin 2θ), squared again: (cos 4θ, sin 4θ).
        let (c2, s2) = (cx * cx - cy * cy, 2.0 * cx * cy);
        c4 += len * (c2 * c2 - s2 * s2);
        s4 += len * 2.0 * c2 * s2;
        total += len;
    }
    if !(total.is_finite() && total > 0.0) {
        return None;
    }
    let strength = (c4.hypot(s4) / total).min(1.0);
    // A rotation r adds r to every normal's angle: r = −φ puts the walls at multiples of 90°.
    let phi = s4.atan2(c4).to_degrees() / 4.0;
    let r = tenth(-phi);
    Some(Walls { rotate_deg: if r <= -45.0 { r + 90.0 } else { r }, strength })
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
    let Ok(vox) = voxelize::voxelize_closed(mesh, &o) else {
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

/// The ranking figure of a card against the whole model (lower is better): the mean depth
/// deviation of the two views (front and 20° above, DESIGN §7.2) as a fraction of the
/// model's size, plus the share of the silhouettes missed times 0.1, plus [`MINUTE_COST`]
/// per minute of cutting and folding by hand (`cost::cost`: folds, cut length and corners);
/// times [`TURN_PENALTY`] when seen from another side than the front (`side`).
pub fn score(
    view: &ViewDeviation,
    size_cells: f64,
    side: bool,
    mm_per_cell: f64,
    hand_minutes: f64,
) -> f64 {
    let dev = view.mean_mm / mm_per_cell / size_cells.max(1.0);
    let s = dev + (1.0 - view.iou) * 0.1 + MINUTE_COST * hand_minutes;
    if side {
        s * TURN_PENALTY
    } else {
        s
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

/// Grows one placement's card and ranks it as seen from the front (its score without
/// [`TURN_PENALTY`], which [`step`] applies): one try of the search, what [`Step::Grow`] asks
/// for, each on its own (natively in parallel, on the page in a pool of workers).
pub fn grow(mesh: &Mesh, o: &Options) -> Result<Candidate> {
    let grid = Options { outlines: false, ..o.clone() };
    let card = pipeline::generate_mesh(mesh, &grid, &mut |_, _| {})?;
    let (view, size) = against_whole(&card, mesh);
    let k = card.layout.sheet.mm_per_cell;
    let folds = card.cost.mountains + card.cost.valleys;
    let hand_minutes = card.cost.hand_minutes;
    Ok(Candidate {
        up_axis: o.up_axis,
        rotate_deg: o.rotate_deg,
        ground: o.ground,
        backdrop: o.backdrop,
        score: score(&view, size, false, k, hand_minutes),
        view,
        folds,
        hand_minutes,
        resolution: o.resolution,
        e_mm: card.fidelity.mean_deviation * k,
        delivered_mm: None,
        svg: None,
        card: Some(card),
    })
    .and_then(|mut c| {
        // Asked for its outlines, and they apply (the walls dominate): the card as the user
        // gets it, and its view for `dominates`.
        if o.outlines && pipeline::walls_dominate(mesh, o) {
            if let Some(card) = c.card.take() {
                let card = pipeline::with_outlines(mesh, card, o)?;
                c.delivered_mm = Some(against_whole(&card, mesh).0.mean_mm);
                c.card = Some(card);
            }
        }
        Ok(c)
    })
}

/// `deg` rounded to a tenth of a degree (written with one decimal: the nearest double of
/// it): float noise in a file's turn gives the same placement, and walls a few hundredths of
/// a degree off the file's axes (the shared buildings: 0.01°) are taken as on them; 0.05°
/// off at most is 0.11 cells over 128.
fn tenth(deg: f64) -> f64 {
    (deg * 10.0).round() / 10.0 + 0.0
}

/// `deg` in (−180, 180], to a [`tenth`] of a degree.
fn turn(deg: f64) -> f64 {
    let r = tenth(deg.rem_euclid(360.0));
    if r > 180.0 {
        tenth(r - 360.0)
    } else {
        r
    }
}

/// Does `a` dominate `b` as a crafter sees it: fewer folds and closer to the whole model, as
/// the cards are delivered (`delivered_mm`, else the ranked card's view)?
pub fn dominates(a: &Candidate, b: &Candidate) -> bool {
    let view = |c: &Candidate| c.delivered_mm.unwrap_or(c.view.mean_mm);
    a.folds < b.folds && view(a) < view(b)
}

/// What the search works from besides the tries' outcomes ([`step`]): the settings, the up
/// axis and the model's walls, read once from the model ([`plan`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Plan {
    pub options: Options,
    /// The caller's `outlines`: the confirmed cards are given them (the tries are ranked on
    /// the grid's lines, `options.outlines` false).
    #[serde(default)]
    pub outlines: bool,
    pub up_axis: UpAxis,
    pub walls: Option<Walls>,
}

/// The [`Plan`] of a search of `mesh` with `options` (less the message); `up` fixes the up
/// axis, or it is detected.
pub fn plan(mesh: &Mesh, options: &Options, up: Option<UpAxis>) -> Result<Plan> {
    options.validate()?;
    let up_axis = up.unwrap_or_else(|| detect_up(mesh));
    // The tries are made without the message: it does not change the ranking, and a place
    // where it does not fit is the card's error, said once, not a failed try. And ranked on
    // the grid's cut lines, so that the ranking does not hang on where the outlines' pixels
    // fall; the confirmed tries are also laid out on the outlines (`outlines`, [`grow`]), for
    // [`dominates`] and the card delivered.
    let outlines = options.outlines;
    let options = Options { message: String::new(), outlines: false, ..options.clone() };
    Ok(Plan { options, outlines, up_axis, walls: walls(mesh, up_axis) })
}

/// What the search does next ([`step`]).
#[derive(Debug)]
pub enum Step {
    /// Grow each of these placements ([`grow`]) and call [`step`] again with their outcomes,
    /// in this order, as one more round.
    Grow(Vec<Options>),
    /// The answer (its `ms` 0, for the caller; its candidates without their cards), and where
    /// each candidate came from: (round, index in the round).
    Done(Search, Vec<(usize, usize)>),
}

/// Searches placements for `mesh` with the other settings of `options` (sheet, margin,
/// minimum feature, openings); `up` fixes the up axis, or it is detected: [`plan`], then the
/// rounds of [`step`], each round's tries grown in parallel natively ([`crate::par`]) and
/// taken in their order, so that the answer is the same on any number of threads, and the
/// same as the page's pool of workers gets driving [`step`] itself.
pub fn search(mesh: &Mesh, options: &Options, up: Option<UpAxis>) -> Result<Search> {
    let t0 = crate::pipeline::now_ms();
    let plan = plan(mesh, options, up)?;
    let mut rounds: Vec<Vec<Result<Candidate>>> = Vec::new();
    loop {
        match step(&plan, &rounds)? {
            Step::Grow(tries) => rounds.push(crate::par::map(&tries, |o| grow(mesh, o))),
            Step::Done(mut s, from) => {
                for (c, &(r, k)) in s.candidates.iter_mut().zip(&from) {
                    if let Ok(g) = &mut rounds[r][k] {
                        c.card = g.card.take();
                    }
                }
                s.ms = crate::pipeline::now_ms() - t0;
                return Ok(s);
            }
        }
    }
}

/// The search as steps: given the outcomes of the rounds so far (`rounds`, each in the order
/// this asked for its tries, as [`grow`] gives them), the tries of the next round, or the
/// answer. Ranking only: nothing here needs the model, so whoever grows the tries (rayon
/// natively, the page's pool of workers in wasm) gets the same answer.
///
/// The *front*: when a wall direction dominates ([`walls`], [`WALLS_DOMINATE`]), the rotation
/// that puts the walls along the fold nearest the file's front (both, when they are 45° off
/// it); otherwise every rotation within 45° of the file's front. In two rounds:
/// 1. with the backdrop and the ground at the model's back and foot, at N =
///    [`SEARCH_N_ROTATION`], openings off: walls dominating, the front, its other three
///    sides and the turns [`WALL_ALTERNATIVES`] off it; otherwise every rotation of
///    [`ROTATIONS`]. The best on the front is the rotation;
/// 2. at the full resolution (the coarse grid does not always foretell the fine one: region
///    growing can lay a short building flat at one resolution and not at another), every
///    backdrop of [`BACKDROPS`] and ground of [`GROUNDS`] on that rotation, and, when no wall
///    direction dominates, the file as it is (rotation, backdrop and ground 0): the *plain*
///    placement (walls dominating: the rotation's, with backdrop and ground 0). They are
///    ranked by [`score`], one whose mean deviation from its visible surface is worse than
///    the plain one's ([`E_TOLERANCE`]) after it; then, while another card [`dominates`] the
///    first (fewer folds and a lower view deviation against the whole model), the best-scored
///    of those comes first.
///
/// The first card is the default, at the full resolution; the alternatives (up to
/// [`ALTERNATIVES`]) are the next two cards of round 2, the other sides and turns of round 1
/// with their coarse cards, then the rest of round 2.
pub fn step(plan: &Plan, rounds: &[Vec<Result<Candidate>>]) -> Result<Step> {
    let (options, up_axis, walls) = (&plan.options, plan.up_axis, plan.walls);
    options.validate()?;
    let dominant = walls.filter(Walls::dominate);
    // The front rotations (walls dominating) and round 1's rotations.
    let (front, rotations): (Vec<f64>, Vec<f64>) = match dominant {
        Some(w) => {
            let r = turn(w.rotate_deg);
            // 45° off: both quarter turns are as near the file's front; the ranking decides.
            let front = if r == 45.0 { vec![45.0, -45.0] } else { vec![r] };
            let mut all = front.clone();
            let others = [90.0, 180.0, 270.0].iter().chain(&WALL_ALTERNATIVES);
            for d in others {
                let t = turn(r + d);
                if !all.contains(&t) {
                    all.push(t);
                }
            }
            (front, all)
        }
        None => (Vec::new(), ROTATIONS.to_vec()),
    };
    let is_front = |r: f64| {
        if dominant.is_some() {
            front.contains(&r)
        } else {
            let r = r.rem_euclid(360.0);
            r <= 45.0 || r >= 315.0
        }
    };
    // Off the front, a card must score [`TURN_PENALTY`] better: walls dominating, any turn
    // but the front's; otherwise any turn of the file.
    let turned = |r: f64| {
        if dominant.is_some() {
            !front.contains(&r)
        } else {
            r.rem_euclid(360.0) != 0.0
        }
    };
    // An outcome of `grow` as ranked here, and where it came from.
    let ranked = |c: &Candidate, at: (usize, usize)| {
        let mut c = c.without_card();
        if turned(c.rotate_deg) {
            c.score *= TURN_PENALTY;
        }
        (c, at)
    };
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
    let Some(outcomes) = rounds.first() else {
        return Ok(Step::Grow(
            rotations
                .iter()
                .map(|&rotate_deg| Options {
                    resolution: SEARCH_N_ROTATION.min(options.resolution),
                    rotate_deg,
                    openings: false,
                    ..base.clone()
                })
                .collect(),
        ));
    };
    for (k, r) in outcomes.iter().enumerate() {
        tried += 1;
        match r {
            Ok(c) => round1.push(ranked(c, (0, k))),
            Err(e) => last_err = Some(e.clone()),
        }
    }
    round1.sort_by(|a, b| a.0.score.total_cmp(&b.0.score));
    if round1.is_empty() {
        return Err(last_err.unwrap_or_else(|| Error::internal("the search tried no placement")));
    }
    // The rotation: the best of round 1 on the front (walls dominating: the walls' own, or
    // the better of two 45° off), or within 45° of the file's front.
    let rotation = round1
        .iter()
        .find(|c| is_front(c.0.rotate_deg))
        .map_or(if dominant.is_some() { front[0] } else { 0.0 }, |c| c.0.rotate_deg);
    // Round 2: every depth of that rotation at the full resolution (a coarse card does not
    // always foretell the fine one: region growing can lay a short building flat at one
    // resolution and not at another, and a depth that saves folds on a coarse grid may not
    // on the fine one), and the plain placement (the file as it is) when the walls do not
    // set the front.
    // Each confirmed card is also laid out on the model's outlines, as the user gets it: a
    // card simpler and closer as delivered must not lose (`dominates`).
    let full = Options {
        resolution: options.resolution,
        max_folds: options.max_folds,
        colour: options.colour,
        outlines: plan.outlines,
        ..base.clone()
    };
    let plain =
        Options { rotate_deg: if dominant.is_some() { rotation } else { 0.0 }, ..full.clone() };
    let mut picks = vec![plain.clone()];
    for &backdrop in &BACKDROPS {
        for &ground in &GROUNDS {
            picks.push(Options { rotate_deg: rotation, backdrop, ground, ..full.clone() });
        }
    }
    let mut distinct: Vec<Options> = Vec::new();
    for o in picks {
        if !distinct.contains(&o) {
            distinct.push(o);
        }
    }
    let Some(outcomes) = rounds.get(1) else {
        return Ok(Step::Grow(distinct));
    };
    if outcomes.len() != distinct.len() {
        return Err(Error::internal(format!(
            "the search's second round has {} outcomes for {} tries: give one per try, in order",
            outcomes.len(),
            distinct.len()
        )));
    }
    let mut confirmed = Vec::new();
    for (k, r) in outcomes.iter().enumerate() {
        tried += 1;
        match r {
            Ok(c) => confirmed.push(ranked(c, (1, k))),
            Err(e) => last_err = Some(e.clone()),
        }
    }
    if confirmed.is_empty() {
        return Err(last_err.unwrap_or_else(|| Error::internal("the search tried no placement")));
    }
    // A placement only replaces the plain one if its card is no further from its visible
    // surface either (the mean deviation of Eq. 3 per base face, in mm on the sheet).
    let plain_e = confirmed.iter().find(|c| c.0.apply(&full) == plain).map(|c| c.0.e_mm);
    confirmed.sort_by(|a, b| {
        let bad = |c: &Candidate| plain_e.is_some_and(|p| c.e_mm > p * E_TOLERANCE);
        bad(&a.0).cmp(&bad(&b.0)).then(a.0.score.total_cmp(&b.0.score))
    });
    // A card that is simpler and closer never loses: while a confirmed card has fewer folds
    // and a lower view deviation than the first, the best-scored such card comes first (the
    // folds fall each time, so this ends).
    while let Some(i) = (1..confirmed.len())
        .filter(|&i| dominates(&confirmed[i].0, &confirmed[0].0))
        .min_by(|&i, &j| confirmed[i].0.score.total_cmp(&confirmed[j].0.score))
    {
        let c = confirmed.remove(i);
        confirmed.insert(0, c);
    }
    // Alternatives: the next two depths, then the other sides and turns of round 1 (with
    // their coarse cards), then the remaining depths.
    let mut all: Vec<(Candidate, (usize, usize))> = confirmed.drain(..1).collect();
    let rest: Vec<_> = confirmed.drain(..2.min(confirmed.len())).collect();
    let others = round1.into_iter().filter(|c| !is_front(c.0.rotate_deg));
    for c in rest.into_iter().chain(others).chain(confirmed) {
        if all.len() > ALTERNATIVES {
            break;
        }
        all.push(c);
    }
    let (candidates, from) = all.into_iter().unzip();
    Ok(Step::Done(Search { up_axis, candidates, walls, tried, ms: 0.0 }, from))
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

    /// The wall direction: a box's walls along the axes, turned with the box; one direction
    /// dominates on every building, not on a sphere or a blob. The figures behind
    /// [`super::WALLS_DOMINATE`] are printed.
    #[test]
    fn walls_strength_of_the_test_models() {
        let cube = crate::sample::boxes(&[([0.0; 3], [1.0; 3])]);
        let w = super::walls(&cube, UpAxis::Y).unwrap();
        assert_eq!((w.rotate_deg, (w.strength * 1e6).round()), (0.0, 1e6), "{w:?}");
        // Turned 30° counter-clockwise seen from above in the card frame.
        let (s, c) = 30f32.to_radians().sin_cos();
        let t = crate::import::Mesh {
            triangles: cube
                .triangles
                .iter()
                .map(|t| t.map(|[x, y, z]| [c * x - s * z, y, s * x + c * z]))
                .collect(),
            ..cube.clone()
        };
        let w = super::walls(&t, UpAxis::Y).unwrap();
        assert!((w.rotate_deg.abs() - 30.0).abs() < 0.02 && w.dominate(), "{w:?}");
        // The rotation turns the walls back onto the axes.
        let back = crate::pipeline::placed_model(
            &t,
            &crate::voxelize::voxelize(
                &t,
                &crate::options::Options {
                    rotate_deg: w.rotate_deg,
                    resolution: 16,
                    ..Default::default()
                },
            )
            .unwrap()
            .placement,
        );
        let spread = |a: usize| {
            let v: Vec<f64> = back.iter().flatten().map(|p| p[a]).collect();
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - lo
        };
        assert!((spread(0) - spread(1)).abs() < 1e-3 * spread(0), "{} {}", spread(0), spread(1));
        let mut lines = Vec::new();
        for m in crate::test_util::MODELS {
            let f = crate::pipeline::InputFile {
                name: m.into(),
                bytes: crate::test_util::model_bytes(m),
            };
            let mesh = crate::import::load(&[f], &Default::default()).unwrap();
            let w = super::walls(&mesh, UpAxis::Y).unwrap();
            lines.push(format!("{m}: {w:?}"));
            // The three buildings' walls dominate, on the file's axes; the trees' do not.
            let building = m.starts_with("building");
            assert_eq!(w.dominate(), building, "{m}: {w:?}");
            assert!(!building || w.rotate_deg == 0.0, "{m}: {w:?}");
        }
        for m in crate::sample::HARD_BUILDINGS {
            let mesh = crate::sample::hard_building(m).unwrap();
            let up = super::detect_up(&mesh);
            let w = super::walls(&mesh, up).unwrap();
            lines.push(format!("{m}: {w:?}"));
            assert!(w.dominate() && w.rotate_deg == 0.0, "{m}: {w:?}");
        }
        for (m, mesh) in [
            ("sphere", crate::sample::sphere([0.0; 3], 1.0, 48)),
            ("organic", crate::sample::organic(20_000)),
        ] {
            let w = super::walls(&mesh, UpAxis::Y).unwrap();
            lines.push(format!("{m}: {w:?}"));
            assert!(!w.dominate(), "{m}: {w:?}");
        }
        eprintln!("{}", lines.join("\n"));
    }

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

#[cfg(all(test, not(target_arch = "wasm32")))]
#[path = "placement_steps_test.rs"]
mod steps_test;
