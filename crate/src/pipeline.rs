//! The whole pipeline, stage by stage (DESIGN §3), with the time of each stage.

use crate::card::Depths;
use crate::colour::{self, Colours};
use crate::cost::{self, Cost};
use crate::error::{Error, Result};
use crate::fidelity::Fidelity;
pub use crate::import::InputFile;
use crate::import::{self, Mesh};
use crate::layout::Layout;
use crate::layout::Vertices;
use crate::openings::{self, Opening};
use crate::options::Options;
use crate::support::{self, Held};
use crate::verify::Report;
use crate::view::{self, ViewDeviation};
use crate::voxelize::{GridFit, Placement};
use crate::{edit, fidelity, layout, realize, refine, verify, visible, voxelize};
use serde::Serialize;

/// A finished, verified card.
#[derive(Debug, Clone)]
pub struct Card {
    /// Edge of one cell in model units (metres for glTF).
    pub cell_size: f64,
    /// How the model was placed on the grid.
    pub placement: Placement,
    /// How the grid was laid on the model's planes (DESIGN §3.2.1).
    pub grid_fit: GridFit,
    /// The visible surface S0 (paper §5.1).
    pub visible: Depths,
    /// The realizable surface S (paper §5.2).
    pub realized: Depths,
    pub layout: Layout,
    pub fidelity: Fidelity,
    /// The view deviation: the card against the model as a person sees them (DESIGN §7.2).
    pub view: ViewDeviation,
    pub report: Report,
    pub timings: Vec<Timing>,
    /// Input triangles used (after dropping degenerate ones).
    pub triangles: usize,
    /// Patches narrower than the minimum feature width that were merged away.
    pub slivers_merged: usize,
    /// The slopes of S0 drawn as designed steps (`options.step_mm`, DESIGN §3.3.1).
    pub steps: crate::steps::Stepped,
    /// Steps held by supports (DESIGN §3.5.1).
    pub held: Vec<Held>,
    /// The openings cut automatically (DESIGN §3.8).
    pub openings: Vec<Opening>,
    /// What the card costs to make (DESIGN §3.9).
    pub cost: Cost,
    /// How a fold budget was met, if one was set.
    pub budget: Option<Budget>,
    /// The path weight of region growing that gave the least error (`realize::PATH_WEIGHTS`).
    pub path_weight: f64,
    /// The placed input model as a triangle soup in the card frame at 90°, mm on the sheet
    /// (flattened xyz), for drawing a translucent ghost over the card.
    pub ghost: Vec<f32>,
    /// The card's colours (DESIGN §3.10), when `options.colour` and the model has colour.
    pub colours: Option<Colours>,
    /// What the reader read liberally or left out (a missing image, say): the card was made.
    pub warnings: Vec<String>,
}

/// The narrowest support of held steps on the sheet, mm (DESIGN §3.5.1).
pub const SUPPORT_MIN_MM: f64 = 3.0;

/// Up to this resolution every path weight is tried at full resolution (`realize_best`); above
/// it the weight is chosen on a grid of this resolution.
pub const WEIGHT_SEARCH_MAX_N: u32 = 64;

/// Called between stages with the stage about to run and the share of the work done (0..1).
pub type Progress<'a> = &'a mut dyn FnMut(&'static str, f64);

#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Timing {
    pub stage: &'static str,
    pub ms: f64,
}

/// Runs the pipeline on an already imported mesh (glTF frame: Y up).
pub fn generate_mesh(mesh: &Mesh, options: &Options, progress: Progress<'_>) -> Result<Card> {
    options.validate()?;
    let mut clock = Clock::new();
    within_budget(mesh, options, progress, &mut clock)
}

/// The largest minimum feature width a fold budget raises it to, mm.
pub const BUDGET_MAX_FEATURE_MM: f64 = 24.0;
/// The lowest resolution a fold budget lowers it to.
pub const BUDGET_MIN_RESOLUTION: u32 = 48;

/// How a fold budget was met (DESIGN §3.9).
#[derive(Debug, Clone, Serialize, PartialEq)]
#[serde(rename_all = "camelCase")]
pub struct Budget {
    pub max_folds: u32,
    /// Whether the card keeps within it.
    pub met: bool,
    /// The settings that made the card: the minimum feature width and the resolution.
    pub min_feature_mm: f64,
    pub resolution: u32,
    /// Cards grown to meet it, the first included.
    pub tries: u32,
}

/// The card, with a fold budget met if `options.max_folds` sets one (DESIGN §3.9): while the
/// card has more folds than the budget, a wider minimum feature (× 1.5 up to
/// [`BUDGET_MAX_FEATURE_MM`]) and then a lower resolution (× ¾ down to
/// [`BUDGET_MIN_RESOLUTION`], not when there are edits, which live on the grid).
///
/// One pass, not a card per try: the grid, S0 and S (voxelize, visible, realize) do not depend
/// on the minimum feature, so they are made once per resolution; a try is only the detail
/// pass, the supports, the openings and the cut-outs ([`shape`]), and its folds are counted on
/// its depths ([`layout::fold_count`], what the layout would count). The layout, the
/// verifier, the colours and the view deviation are made once, for the try kept
/// ([`finish`]). The card is the one the tries would each have made in full; its progress
/// runs once from 0 to 1, and its timings add up every try.
fn within_budget(
    mesh: &Mesh,
    options: &Options,
    progress: Progress<'_>,
    clock: &mut Clock,
) -> Result<Card> {
    let mut grown = grow(mesh, options, progress, clock)?;
    let Some(max) = options.max_folds else {
        let shaped = shape(&mut grown, options, progress, clock, 0.7, None)?;
        return finish(mesh, grown.made(), shaped.expect("a shape"), options, progress, clock);
    };
    let over = |t: &Shaped| layout::fold_count(&t.s) > max as usize;
    let mut o = options.clone();
    // The last try finished, with its options; and the options of the try before, if it was
    // found hopeless (not finished).
    let mut kept: Option<(Options, Shaped)> = None;
    let mut skipped: Option<Options> = None;
    let mut tries = 0u32;
    loop {
        tries += 1;
        // One progress bar for the whole answer: each try further along, never back.
        let at = 0.7 + 0.1 * (1.0 - 0.8f64.powi(tries as i32 - 1));
        if tries > 1 {
            progress("fold budget", at);
        }
        let next = budget_step(&o);
        // A try may be left unfinished only when another on the same grid follows it.
        let hopeless = next.as_ref().filter(|n| n.resolution == o.resolution).map(|_| max);
        match shape(&mut grown, &o, progress, clock, at, hopeless) {
            Ok(Some(t)) => {
                let done = !over(&t);
                kept = Some((o.clone(), t));
                skipped = None;
                if done {
                    break;
                }
            }
            Ok(None) => skipped = Some(o.clone()),
            // The first card's refusal is the answer.
            Err(e) if tries == 1 => return Err(e),
            // A card refused on the way (an edit that no longer fits the wider features,
            // say) ends the search: the last good card is kept, over budget, rather than lost.
            Err(_) => break,
        }
        let Some(n) = next else { break };
        if n.resolution != o.resolution {
            // The last try was finished (`hopeless` is only for a try on the same grid).
            match grow(mesh, &n, progress, clock) {
                Ok(g) => grown = g,
                Err(_) => {
                    tries += 1;
                    break;
                }
            }
        }
        o = n;
    }
    // The try before a refused one was found hopeless: it is the last good one, finished now
    // (on the same grid: a hopeless try is always followed by one on its grid).
    if let Some(prev) = skipped.take() {
        let t = shape(&mut grown, &prev, progress, clock, 0.8, None)?.expect("a shape");
        kept = Some((prev, t));
    }
    let (o, shaped) = kept.expect("a try finished");
    let met = !over(&shaped);
    let mut card = finish(mesh, grown.made(), shaped, &o, progress, clock)?;
    card.budget = Some(Budget {
        max_folds: max,
        met,
        min_feature_mm: o.min_feature_mm,
        resolution: o.resolution,
        tries,
    });
    Ok(card)
}

/// The fold budget's next try after `o` (DESIGN §3.9): the minimum feature (and the relief,
/// where one is set) × 1.5 up to [`BUDGET_MAX_FEATURE_MM`], then the resolution × ¾ down to
/// [`BUDGET_MIN_RESOLUTION`] (never with edits, which live on the grid); `None` after both.
fn budget_step(o: &Options) -> Option<Options> {
    let mut n = o.clone();
    if o.min_feature_mm < BUDGET_MAX_FEATURE_MM {
        n.min_feature_mm = (o.min_feature_mm.max(0.5) * 1.5).min(BUDGET_MAX_FEATURE_MM);
        if o.relief_mm > 0.0 {
            n.relief_mm = (o.relief_mm * 1.5).min(BUDGET_MAX_FEATURE_MM);
        }
    } else if o.resolution > BUDGET_MIN_RESOLUTION && o.edits.is_empty() {
        n.resolution = (o.resolution * 3 / 4).max(BUDGET_MIN_RESOLUTION);
    } else {
        return None;
    }
    Some(n)
}

/// A fold budget's try whose strict detail pass leaves, after its rounds, more than the
/// budget divided by this share of folds is not finished: the one-at-a-time part that
/// follows was measured to leave at least 0.61 of the rounds' folds (the 200 k blob at
/// N = 160, each try of the cutter preset: 0.87, 0.86, 0.87, 0.78, 0.61), so it could not
/// bring them within the budget. Below this share, the try is finished and counted.
pub const BUDGET_HOPELESS: f64 = 0.5;

/// Runs import → place/voxelize → visible → realize → refine → layout → verify.
pub fn generate(files: &[InputFile], options: &Options) -> Result<Card> {
    generate_with(files, options, &mut |_, _| {})
}

/// [`generate`] with a progress callback.
pub fn generate_with(
    files: &[InputFile],
    options: &Options,
    progress: Progress<'_>,
) -> Result<Card> {
    generate_decoded(files, import::DecodedImages::new(), options, progress)
}

/// [`generate_with`], with texture images decoded outside the library (by the browser: see
/// [`import::encoded_images`]), by glTF image index; the others are decoded here.
pub fn generate_decoded(
    files: &[InputFile],
    images: import::DecodedImages,
    options: &Options,
    progress: Progress<'_>,
) -> Result<Card> {
    options.validate()?;
    let mut clock = Clock::new();
    progress("import", 0.0);
    // Texture images are decoded only for a coloured card.
    let mesh = import::load_with(files, &options.limits, options.colour, images)?;
    clock.lap("import");
    within_budget(&mesh, options, progress, &mut clock)
}

/// What a card is grown from, whatever its minimum feature (DESIGN §3.2–3.4): the voxels, S0,
/// S as region growing made it with the path weight of least error, the path prices for
/// growing again, and the placed model.
struct Grown {
    vox: voxelize::Voxels,
    s0: Depths,
    s: Depths,
    stepped: crate::steps::Stepped,
    weight: f64,
    memo: realize::PathMemo,
    placed: Vec<[[f64; 3]; 3]>,
}

/// What [`finish`] takes of a grown card: where the model was placed, S0 and the placed
/// model, and what the growing reported.
#[derive(Clone, Copy)]
struct Made<'a> {
    placement: Placement,
    grid_fit: voxelize::GridFit,
    triangles: usize,
    s0: &'a Depths,
    weight: f64,
    placed: &'a [[[f64; 3]; 3]],
    stepped: crate::steps::Stepped,
}

impl Grown {
    fn made(&self) -> Made<'_> {
        Made {
            placement: self.vox.placement,
            grid_fit: self.vox.fit,
            triangles: self.vox.triangles,
            s0: &self.s0,
            weight: self.weight,
            placed: &self.placed,
            stepped: self.stepped,
        }
    }
}

/// `card` with its cut lines placed on the model's outlines (DESIGN §3.5.2), as if it had been
/// made with `options.outlines`: the same depths, laid out, verified, coloured and measured
/// again. The placement search grows its tries with the grid's lines (their ranking does not
/// follow the outlines' pixels) and the chosen card is given its outlines here, not grown
/// again. `card` as [`generate_mesh`] made it of `mesh` with `options` but for the outlines.
pub fn with_outlines(mesh: &Mesh, card: Card, options: &Options) -> Result<Card> {
    // As `finish` decides: only where the walls dominate.
    if !options.outlines || !walls_dominate(mesh, options) {
        return Ok(card);
    }
    let mut clock = Clock::new();
    let placed = placed_model(mesh, &card.placement);
    let made = Made {
        placement: card.placement,
        grid_fit: card.grid_fit,
        triangles: card.triangles,
        s0: &card.visible,
        weight: card.path_weight,
        placed: &placed,
        stepped: card.steps,
    };
    let shaped = Shaped {
        s: card.realized.clone(),
        slivers_merged: card.slivers_merged,
        held: card.held.clone(),
        openings: card.openings.clone(),
        checked: None,
    };
    // A fold budget's card was finished with the budget's minimum feature.
    let o = Options {
        min_feature_mm: card.budget.as_ref().map_or(options.min_feature_mm, |b| b.min_feature_mm),
        ..options.clone()
    };
    let mut out = finish(mesh, made, shaped, &o, &mut |_, _| {}, &mut clock)?;
    out.budget = card.budget;
    out.timings = card.timings;
    out.timings.extend(clock.laps);
    Ok(out)
}

/// Do the model's walls dominate (DESIGN §1.1)? Where they do, its slopes are drawn as steps
/// and its cut lines placed on its outlines; a tree's or a blob's curves are left alone.
pub(crate) fn walls_dominate(mesh: &Mesh, options: &Options) -> bool {
    crate::placement::walls(mesh, options.up_axis).is_some_and(|w| w.dominate())
}

/// Place/voxelize → visible → realize.
fn grow(
    mesh: &Mesh,
    options: &Options,
    progress: Progress<'_>,
    clock: &mut Clock,
) -> Result<Grown> {
    progress("voxelize", 0.1);
    let vox = voxelize::voxelize(mesh, options)?;
    clock.lap("voxelize");
    progress("visible", 0.3);
    let s0 = visible::visible(&vox);
    clock.lap("visible");
    // Slopes as designed steps (DESIGN §3.3.1): S0 redrawn before it is grown; a building's
    // roofs (walls that dominate, DESIGN §1.1), not the curves of a tree or a blob.
    let placed = placed_model(mesh, &vox.placement);
    let sheet = [options.sheet_width_mm, options.sheet_height_mm];
    let step = if options.step_mm > 0.0 && walls_dominate(mesh, options) {
        (options.step_mm / layout::mm_per_cell(s0.dims, sheet, options.margin_mm)).round()
    } else {
        0.0
    };
    let (s0, stepped) = crate::steps::design_steps(&s0, step as i32);
    if stepped.cells >= 2 {
        clock.lap("steps");
    }
    progress("realize", 0.35);
    // Path prices are kept for the growing that follows: other weights, and the sliver pass.
    let mut memo = realize::PathMemo::default();
    let (s, weight) = if options.resolution <= WEIGHT_SEARCH_MAX_N {
        let (s, _, w) = realize::realize_best_memo(&s0, &realize::PATH_WEIGHTS, &mut memo);
        (s, w)
    } else {
        // Above this resolution the path weight is chosen on a coarser grid of the same
        // model (a fraction of the work), then the card is grown once at full resolution.
        let f = options.resolution.div_ceil(WEIGHT_SEARCH_MAX_N) as usize;
        let c0 = visible::visible(&vox.downsample(f));
        let c0 = crate::steps::design_steps(&c0, (step / f as f64).round() as i32).0;
        let w = realize::realize_best(&c0, &realize::PATH_WEIGHTS).2;
        (realize::realize_memo(&s0, w, &mut memo).0, w)
    };
    if (0..s.cols()).any(|i| s.column(i).contains(&crate::card::UNSET)) {
        return Err(Error::internal(
            "region growing left a base face without a face; this is a bug in Popup, please report it with the model and options",
        ));
    }
    clock.lap("realize");
    Ok(Grown { vox, s0, s, stepped, weight, memo, placed })
}

/// A card's depths once the detail pass, the supports, the openings and the cut-outs have
/// changed them (what its folds depend on), and what they did.
struct Shaped {
    s: Depths,
    slivers_merged: usize,
    held: Vec<Held>,
    openings: Vec<Opening>,
    /// The openings' last accepted try, laid out and verified, when it may be the card's.
    checked: Option<(Depths, layout::Layout, verify::Report)>,
}

/// Refine (the detail pass) → supports → openings → cut-outs, on `grown` with the detail
/// settings of `options`; `at` is the share of the work done when it starts. With `hopeless`
/// (a fold budget's try that is not the last), `None` when the rounds of the strict detail
/// pass leave so many folds that its one-at-a-time part could not bring them within it
/// ([`BUDGET_HOPELESS`]): the try is not finished.
fn shape(
    grown: &mut Grown,
    options: &Options,
    progress: Progress<'_>,
    clock: &mut Clock,
    at: f64,
    hopeless: Option<u32>,
) -> Result<Option<Shaped>> {
    let Grown { vox, s0, s, weight, memo, placed, .. } = grown;
    let (s0, weight, placed) = (&*s0, *weight, &*placed);
    let s = s.clone();
    progress("refine", at);
    let sheet = [options.sheet_width_mm, options.sheet_height_mm];
    let mpc = layout::mm_per_cell(s.dims, sheet, options.margin_mm);
    let min_cells = (options.min_feature_mm / mpc).ceil().max(0.0) as usize;
    let detail = refine::Detail {
        min_cells,
        min_width: options.min_feature_mm / mpc,
        cuts: options.cut_lines(),
        relief_cells: (options.relief_mm / mpc).floor() as i32,
        island_cells: (options.min_island_mm2 / (mpc * mpc)).ceil() as usize,
        strict: options.strict_feature,
        exact_planes: vox.fit.planar >= crate::voxelize::MIN_PLANAR,
    };
    let accept = |t: &Depths| verify::stands(t);
    let (s, rounds) = refine::detail_rounds(s0, s, &detail, weight, memo, accept);
    if detail.strict
        && hopeless.is_some_and(|max| layout::fold_count(&s) as f64 * BUDGET_HOPELESS > max as f64)
    {
        clock.lap("refine");
        return Ok(None);
    }
    let (s, one_by_one) = refine::one_by_one_after(s, &detail, accept);
    let slivers_merged = rounds + one_by_one;
    clock.lap("refine");
    // Steps across the width held by supports at one end (DESIGN §3.5.1).
    progress("support", at + 0.005);
    let width = min_cells.max((SUPPORT_MIN_MM / mpc).ceil() as usize).max(2);
    let (mut s, held) = if options.supports {
        support::hold_steps(s0, s, width, verify::stands)
    } else {
        (s, Vec::new())
    };
    clock.lap("support");
    let frame = layout::sheet_frame(s.dims, sheet, options.margin_mm);
    // Automatic openings (DESIGN §3.8), kept only if the card then looks more like the model:
    // the view deviation no worse and the silhouette no smaller.
    let mut openings = Vec::new();
    let mut checked: Option<(Depths, layout::Layout, verify::Report)> = None;
    if options.openings {
        progress("openings", at + 0.01);
        let closed = &options.edits.closed_openings;
        let mut t = s.clone();
        // Both cards as their lattice layouts would show them, read from the depths: the one
        // with openings no further from the model, its silhouette no smaller.
        let stage = view::Stage::of_grid(s.dims);
        let (k, across) = (frame.mm_per_cell, view::PIXELS_ACROSS_QUICK);
        let looks_ok = |before: &Depths, after: &Depths| {
            let [a, b] =
                view::lattice_view_deviations_on([after, before], k, placed, &stage, across);
            a.mean_mm <= b.mean_mm && a.iou >= b.iou - 0.002
        };
        // Each try is checked as it would be laid out (its cut lines smoothed), and the last
        // one accepted kept with its layout and report: when the openings stay and nothing is
        // edited, that is the card's layout, not made and verified a second time.
        let mut taken = 0;
        let o =
            openings::open(&mut t, vox, &frame, options.min_feature_mm, closed, looks_ok, |t| {
                let (v, g) = refine::place_with_graph(t, options.cut_lines());
                let l = layout::build_on(t, &v, &g, sheet, options.margin_mm);
                let r = verify::verify(&l);
                let ok = r.ok;
                taken += ok as usize;
                checked = if ok { Some((t.clone(), l, r)) } else { None };
                ok
            });
        // Each try taken looked no worse than the card before it; when there were several,
        // the set is held to the same rule against the card without openings (the
        // silhouettes' allowances could add up). One try taken was compared with it already.
        if !o.is_empty() && (taken == 1 || looks_ok(&s, &t)) {
            s = t;
            openings = o;
        }
        if openings.is_empty() || !options.edits.cutouts.is_empty() {
            checked = None; // not the card's layout: its memory back before the next
        }
        clock.lap("openings");
    }
    let edits = &options.edits;
    for (k, poly) in edits.cutouts.iter().enumerate() {
        progress("edit", at + 0.02);
        edit::cut_out(&mut s, &frame, poly, k)?;
        // Each cut-out is checked on its own, so a refusal names the one to blame.
        let plain = layout::build(&s, &Vertices::lattice(s.dims), sheet, options.margin_mm);
        let r = verify::verify(&plain);
        if !r.ok {
            return Err(Error::options(format!(
                "cut-out {} would break the card, so it was not made: {}. Make it smaller, or keep it away from the folds that hold this part up",
                k + 1,
                r.problems.first().cloned().unwrap_or_default()
            )));
        }
    }
    if !edits.is_empty() {
        clock.lap("edit");
    }
    if !edits.moves.is_empty() {
        // Moved vertices that no longer fit this card refuse it here, as they would when it
        // is laid out, so that a fold budget's try is refused where a full card would be.
        let (mut v, _) = refine::place_with_graph(&s, options.cut_lines());
        edit::move_vertices(&s, &mut v, &frame, &edits.moves)?;
    }
    Ok(Some(Shaped { s, slivers_merged, held, openings, checked }))
}

/// Layout → verify → colour → view: the card of `shaped`, grown as `grown`.
fn finish(
    mesh: &Mesh,
    made: Made<'_>,
    shaped: Shaped,
    options: &Options,
    progress: Progress<'_>,
    clock: &mut Clock,
) -> Result<Card> {
    let Shaped { s, slivers_merged, held, openings, mut checked } = shaped;
    let Made { placement, grid_fit, triangles, s0, weight, placed, stepped } = made;
    let sheet = [options.sheet_width_mm, options.sheet_height_mm];
    let frame = layout::sheet_frame(s.dims, sheet, options.margin_mm);
    let edits = &options.edits;
    let mut warnings = Vec::new();
    // The model's outlines (DESIGN §3.5.2): a building's straight edges (walls that dominate,
    // DESIGN §1.1), not the curves of a tree or a blob, which smoothing rounds.
    let on_outlines = options.outlines && walls_dominate(mesh, options);
    let (layout, report) = match checked.take() {
        // The openings' card, already laid out and verified.
        Some((c, l, r))
            if c == s && edits.cutouts.is_empty() && edits.moves.is_empty() && !on_outlines =>
        {
            (l, r)
        }
        _ => {
            // The model drawn once for the card's grid.
            let outlines = on_outlines.then(|| crate::outline::Outlines::new(placed, s.dims));
            if outlines.is_some() {
                clock.lap("outlines");
            }
            // One progress bar: a layout made again (the outlines refused or narrowed, the
            // straight lines refused) moves it on, never back.
            let mut laid = 0u32;
            let mut lay_out = |cuts: refine::CutLines,
                               outlines: Option<(&crate::outline::Outlines, &[bool])>,
                               clock: &mut Clock|
             -> Result<_> {
                let (mut v, g) = refine::place_on_model(&s, cuts, outlines);
                edit::move_vertices(&s, &mut v, &frame, &edits.moves)?;
                clock.lap("refine");
                let at = (0.82 + 0.02 * laid as f64).min(0.88);
                laid += 1;
                progress("layout", at);
                let layout = layout::build_on(&s, &v, &g, sheet, options.margin_mm);
                clock.lap("layout");
                progress("verify", at + 0.01);
                let report = verify::verify(&layout);
                clock.lap("verify");
                Ok((layout, report))
            };
            let on_model = outlines.as_ref().map(|o| (o, &[][..]));
            let (mut layout, mut report) = lay_out(options.cut_lines(), on_model, clock)?;
            if let (true, Some(o)) = (report.ok, &outlines) {
                // The outlines may narrow a patch the detail pass kept at the minimum feature:
                // that patch's lines then stay the lattice's; if the card is still narrower,
                // the lattice's lines throughout, if they keep it wider.
                let off = crate::outline::narrow(&layout, options.min_feature_mm);
                if off.iter().any(|&b| b) {
                    let narrowest = cost::cost(&layout).narrowest_mm;
                    let (l, r) = lay_out(options.cut_lines(), Some((o, &off)), clock)?;
                    let (l, r) =
                        if r.ok && cost::cost(&l).narrowest_mm >= options.min_feature_mm - 1e-9 {
                            (l, r)
                        } else {
                            lay_out(options.cut_lines(), None, clock)?
                        };
                    if r.ok && cost::cost(&l).narrowest_mm > narrowest {
                        (layout, report) = (l, r);
                    }
                }
            }
            if !report.ok && outlines.is_some() {
                // The outlines are the verifier's to accept; refused, the lattice's lines.
                warnings.push(format!(
                    "the cut lines on the model's outlines were refused by the verifier ({}), so they follow the grid instead",
                    report.problems.first().cloned().unwrap_or_default()
                ));
                (layout, report) = lay_out(options.cut_lines(), None, clock)?;
            }
            if !report.ok && options.straight_cuts {
                // The straight cut lines are the verifier's to accept; smoothed ones stay in
                // the zones of the paper's refinement.
                warnings.push(format!(
                    "the straightened cut lines were refused by the verifier ({}), so they are smoothed instead",
                    report.problems.first().cloned().unwrap_or_default()
                ));
                lay_out(refine::CutLines { straight: false, ..options.cut_lines() }, None, clock)?
            } else {
                (layout, report)
            }
        }
    };
    if !report.ok {
        return Err(Error::internal(format!(
            "the generated card failed verification ({}); this is a bug in Popup, please report it with the model and options",
            report.problems.iter().take(3).cloned().collect::<Vec<_>>().join("; ")
        )));
    }
    let (layout, report) = with_message(layout, report, options, clock)?;
    let colours = if options.colour && mesh.surface.has_colour() {
        progress("colour", 0.9);
        let c = colour::colour(&layout, s0, placed, &mesh.surface, options.paper_rgb()?);
        clock.lap("colour");
        Some(c)
    } else {
        None
    };
    let fidelity = fidelity::fidelity(&s, s0);
    progress("view", 0.95);
    let view = view::view_deviation(&layout, placed);
    clock.lap("view");
    let k = layout.sheet.mm_per_cell;
    let ghost: Vec<f32> = placed.iter().flatten().flatten().map(|c| (c * k) as f32).collect();
    progress("done", 1.0);
    let cost = cost::cost(&layout);
    Ok(Card {
        cell_size: placement.cell,
        placement,
        grid_fit,
        visible: s0.clone(),
        realized: s,
        layout,
        fidelity,
        view,
        report,
        timings: std::mem::take(&mut clock.laps),
        triangles,
        slivers_merged,
        steps: stepped,
        held,
        openings,
        cost,
        budget: None,
        path_weight: weight,
        ghost,
        colours,
        warnings: mesh.warnings.iter().cloned().chain(warnings).collect(),
    })
}

/// The verified card with its message placed (DESIGN §6.2) and verified again; as it is
/// without one.
fn with_message(
    mut layout: Layout,
    report: verify::Report,
    options: &Options,
    clock: &mut Clock,
) -> Result<(Layout, verify::Report)> {
    let Some(m) = crate::message::place(&layout, options)? else { return Ok((layout, report)) };
    layout.message = Some(m);
    let report = verify::verify(&layout);
    clock.lap("message");
    if !report.ok {
        return Err(Error::internal(format!(
            "the card with its message failed verification ({}); this is a bug in Popup, please report it with the model and options",
            report.problems.iter().take(3).cloned().collect::<Vec<_>>().join("; ")
        )));
    }
    Ok((layout, report))
}

/// The model's triangles placed in the card frame at 90°, in cells of the grid.
pub fn placed_model(mesh: &Mesh, placement: &Placement) -> Vec<[[f64; 3]; 3]> {
    // `to_grid` is affine: its matrix once (the rotation's sine and cosine included), then
    // three multiply-adds per coordinate.
    let o = placement.to_grid([0.0; 3]);
    let axis = |e: [f32; 3]| {
        let g = placement.to_grid(e);
        [g[0] - o[0], g[1] - o[1], g[2] - o[2]]
    };
    let (a, b, c) = (axis([1.0, 0.0, 0.0]), axis([0.0, 1.0, 0.0]), axis([0.0, 0.0, 1.0]));
    let map = |p: [f32; 3]| {
        let [x, y, z] = p.map(f64::from);
        [0, 1, 2].map(|r| o[r] + a[r] * x + b[r] * y + c[r] * z)
    };
    mesh.triangles.iter().map(|t| t.map(map)).collect()
}

/// Stage timer that works natively and in wasm (where `std::time::Instant` panics).
struct Clock {
    last: f64,
    laps: Vec<Timing>,
}

impl Clock {
    fn new() -> Self {
        Clock { last: now_ms(), laps: Vec::new() }
    }
    /// Ends a stage; a stage timed in several pieces adds up in one entry.
    fn lap(&mut self, stage: &'static str) {
        let t = now_ms();
        match self.laps.iter_mut().find(|l| l.stage == stage) {
            Some(l) => l.ms += t - self.last,
            None => self.laps.push(Timing { stage, ms: t - self.last }),
        }
        self.last = t;
    }
}

#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn now_ms() -> f64 {
    use std::sync::OnceLock;
    static START: OnceLock<std::time::Instant> = OnceLock::new();
    START.get_or_init(std::time::Instant::now).elapsed().as_secs_f64() * 1e3
}

/// `performance.now()` where the global has it (pages and workers), else `Date.now()`.
#[cfg(target_arch = "wasm32")]
pub(crate) fn now_ms() -> f64 {
    use wasm_bindgen::JsCast;
    let perf = js_sys::Reflect::get(&js_sys::global(), &"performance".into()).ok();
    let now = perf.as_ref().and_then(|p| js_sys::Reflect::get(p, &"now".into()).ok());
    match (perf, now.and_then(|f| f.dyn_into::<js_sys::Function>().ok())) {
        (Some(p), Some(f)) => {
            f.call0(&p).ok().and_then(|v| v.as_f64()).unwrap_or_else(js_sys::Date::now)
        }
        _ => js_sys::Date::now(),
    }
}
