//! The verifier (DESIGN §4): checks a finished card from its geometry alone.
//!
//! It reads only the sheet size (`layout.dims`), each face's layout corners and 3D corners, and
//! the claimed cut, mountain and valley lines. Which base face a face covers, its depth, the
//! patches, the ground and the backdrop are all recomputed here from coordinates, so a slip in
//! the generator's bookkeeping cannot hide a bad card. The checks, in order:
//!
//! 1. every face is planar and axis-aligned at an integer offset, its 3D corners project onto
//!    its layout corners along (0, 1, 1), its corners stay in their safe zones (paper §5.3) and
//!    faces meeting at a lattice vertex agree on its position;
//! 2. every base face is covered exactly once, by one of its candidates (Prop. 1);
//! 3. joins come from the snapped 3D geometry; patches, ground and backdrop are rebuilt and the
//!    outer ring of the sheet must be plain ground and backdrop (Def. 2);
//! 4. folds (with their kind) and cuts follow from the joins and must match the claimed lines;
//! 5. a patch ordering of Prop. 2 exists (a monotone fixpoint; rule 2 read per index, as the
//!    proposition states it, see `prop2_order`);
//! 6. the planar linkage in the YZ plane has no degree of freedom with ground and backdrop fixed
//!    (DESIGN §4, beyond the paper's sufficient condition);
//! 7. a message lies on ground or backdrop paper away from every line, and a stencil's pieces
//!    are simple polygons apart from each other (nothing else comes loose).
//!
//! Lengths are in cells. The verifier never panics on a malformed layout: it reports.

mod faces;
mod freedom;
mod lines;
mod message;
mod order;
mod patches;
mod sheet;

use crate::card::Depths;
use crate::layout::Layout;
use faces::check_faces;
use freedom::degrees_of_freedom;
use lines::check_lines;
pub use message::stencil_problem;
use order::{patch_graph, prop2_order};
use patches::{build_topology, patch_name};
use serde::Serialize;
use sheet::{Plane, Sheet, K_H, K_V};

/// The verifier's findings. `ok` holds exactly when `problems` is empty.
#[derive(Debug, Clone, Serialize, Default)]
#[serde(rename_all = "camelCase")]
pub struct Report {
    /// No problem found.
    pub ok: bool,
    /// One line per problem, at most [`PER_CATEGORY`] of each kind, then a line saying how
    /// many more there were.
    pub problems: Vec<String>,
    /// All problems found, including those only counted.
    pub problem_count: usize,
    /// Faces in the layout.
    pub faces: usize,
    /// Base faces of the sheet rectangle: nx · (ny + nz).
    pub base_faces: usize,
    /// Base faces cut out of the sheet (edits).
    pub holes: usize,
    /// Patches recomputed from the geometry (ground and backdrop included).
    pub patches: usize,
    pub horizontal_patches: usize,
    pub vertical_patches: usize,
    /// Unit lattice edges that are folds (mountains + valleys).
    pub folds: usize,
    pub mountains: usize,
    pub valleys: usize,
    /// Unit lattice edges that are cuts.
    pub cuts: usize,
    /// Distinct hinges: a pair of patches and a hinge line (y, z) between them.
    pub hinges: usize,
    /// Infinitesimal degrees of freedom of the card with ground and backdrop fixed (check 6).
    pub degrees_of_freedom: usize,
    /// Patches that move in that case (at most [`NAME_CAP`] named).
    pub loose_patches: Vec<String>,
    /// Patches that no ordering of Prop. 2 places (at most [`NAME_CAP`] named).
    pub order_failures: Vec<String>,
}

/// Problem lines kept per category; the rest are counted.
pub const PER_CATEGORY: usize = 20;
/// Patch names kept in `loose_patches` and `order_failures`.
pub const NAME_CAP: usize = 100;

/// Geometric tolerance for coordinates (cells).
const TOL: f64 = 1e-9;
/// Tolerance between a claimed line's vertex and the faces' position of that vertex.
const CLAIM_TOL: f64 = 1e-6;
/// Largest sheet (in base faces) the verifier allocates for.
const MAX_CELLS: usize = 1 << 27;
/// Largest |plane offset| accepted, so that integer arithmetic cannot overflow.
const MAX_PLANE: f64 = (1u64 << 24) as f64;
const NONE: u32 = u32::MAX;

const CORNER_NAMES: [&str; 4] = ["back-left", "back-right", "front-right", "front-left"];
const CORNER_OFFSETS: [(i64, i64); 4] = [(0, 0), (1, 0), (1, 1), (0, 1)];

// ---------------------------------------------------------------------------------------------
// Problems

#[derive(Clone, Copy)]
enum Cat {
    Sheet,
    Face,
    Vertex,
    Coverage,
    Ring,
    Claim,
    Unclaimed,
    Order,
    Dof,
    Message,
}

const CAT_NAMES: [&str; 10] = [
    "sheet",
    "face",
    "vertex",
    "coverage",
    "outer-ring",
    "claimed-line",
    "undrawn-line",
    "ordering",
    "degree-of-freedom",
    "message",
];

#[derive(Default)]
struct Problems {
    lines: Vec<String>,
    counts: [usize; 10],
}

impl Problems {
    fn add(&mut self, cat: Cat, msg: impl FnOnce() -> String) {
        let n = &mut self.counts[cat as usize];
        *n += 1;
        if *n <= PER_CATEGORY {
            self.lines.push(msg());
        }
    }
    fn any(&self) -> bool {
        self.counts.iter().any(|&n| n > 0)
    }
    fn finish(mut self, report: &mut Report) {
        for (k, &n) in self.counts.iter().enumerate() {
            if n > PER_CATEGORY {
                self.lines.push(format!(
                    "... and {} more {} problems",
                    n - PER_CATEGORY,
                    CAT_NAMES[k]
                ));
            }
        }
        report.problem_count = self.counts.iter().sum();
        report.ok = report.problem_count == 0;
        report.problems = self.lines;
    }
}

/// Checks a finished card from its geometry alone (DESIGN §4); see the module documentation.
pub fn verify(layout: &Layout) -> Report {
    let mut pr = Problems::default();
    let mut report = Report { faces: layout.faces.len(), ..Default::default() };
    let Some(sh) = Sheet::new(layout.dims, &mut pr) else {
        pr.finish(&mut report);
        return report;
    };
    let cells = check_faces(layout, &sh, &mut pr);
    check_card(&sh, &cells, Some(layout), false, pr, report)
}

/// The checks that decide whether card `s` stands, run on its depths instead of a layout: what
/// [`verify`] finds on `s`'s lattice layout (`layout::build` with `Vertices::lattice`), whose
/// faces are its cells lifted onto their planes and whose lines are drawn from the same
/// joins, so that checks 1 and 4 hold on it by construction: check 2's candidate rule and
/// checks 3, 5 and 6 (DESIGN §4). For the generator's tries (the detail pass, the supports),
/// a fraction of the time of laying out and verifying each; a finished card is always laid out
/// and given to [`verify`]. `crate/tests/verify_depths.rs` holds the two to the same answer.
pub fn verify_depths(s: &Depths) -> Report {
    depths_report(s, false)
}

/// [`verify_depths`]; with `quick`, it stops at the first check that finds a problem (the
/// report then says only that it is not ok).
fn depths_report(s: &Depths, quick: bool) -> Report {
    let mut pr = Problems::default();
    let mut report = Report { faces: s.dims.nx * s.dims.rows(), ..Default::default() };
    let Some(sh) = Sheet::new(s.dims, &mut pr) else {
        pr.finish(&mut report);
        return report;
    };
    let cells = faces::cells_of_depths(s, &sh, &mut pr);
    check_card(&sh, &cells, None, quick, pr, report)
}

/// Does card `s` stand: [`verify_depths`]`(s).ok`. With debug assertions (the tests) it is
/// also held to [`verify`] of `s`'s lattice layout, on every try the generator makes.
pub fn stands(s: &Depths) -> bool {
    let ok = depths_report(s, true).ok;
    debug_assert_eq!(
        ok,
        verify(&crate::layout::build(
            s,
            &crate::lattice::Vertices::lattice(s.dims),
            [210.0, 297.0],
            10.0
        ))
        .ok,
        "verify_depths and verify disagree on a card of {:?}",
        s.dims
    );
    ok
}

/// Checks 2 to 7 on the base faces' planes `cells` (check 4 and 7 only with the `layout` whose
/// lines and message they read); with `quick`, none after the first that finds a problem.
fn check_card(
    sh: &Sheet,
    cells: &faces::Cells,
    layout: Option<&Layout>,
    quick: bool,
    mut pr: Problems,
    mut report: Report,
) -> Report {
    report.base_faces = sh.cells();
    report.holes = cells.hole.iter().filter(|&&h| h).count();
    let topo = build_topology(sh, cells);
    report.patches = topo.patches.len();
    report.horizontal_patches = topo.patches.iter().filter(|p| p.plane.kind == K_H).count();
    report.vertical_patches = report.patches - report.horizontal_patches;
    let name = |p: u32| patch_name(sh, &topo.patches[p as usize]);
    let cell_desc = |cell: usize| match topo.patch_of[cell] {
        NONE => "no usable face".to_string(),
        p => name(p),
    };

    // Ground and backdrop (Def. 2): the ground is the z = 0 patch at the sheet's front-left
    // corner, the backdrop the y = 0 patch at its back-left corner; the outer ring is theirs.
    let find_fixed = |cell: usize, kind: u8, what: &str, pr: &mut Problems| -> Option<u32> {
        match cells.plane(cell) {
            Some(pl) if pl.kind == kind && pl.c == 0 => Some(topo.patch_of[cell]),
            _ => {
                let (i, m) = sh.cell_coords(cell);
                let plane = if kind == K_H { "ground plane z = 0" } else { "backdrop plane y = 0" };
                pr.add(Cat::Ring, || {
                    format!(
                        "the {what} corner base face (col {i}, row {m}) is not on the {plane} (it \
                         has {})",
                        cell_desc(cell)
                    )
                });
                None
            }
        }
    };
    let ground = find_fixed(sh.cell(0, sh.m_end - 1), K_H, "front-left", &mut pr);
    let backdrop = find_fixed(sh.cell(0, sh.m_min), K_V, "back-left", &mut pr);
    for cell in 0..sh.cells() {
        let (i, m) = sh.cell_coords(cell);
        let ring = i == 0 || i as usize == sh.nx - 1 || m == sh.m_min || m == sh.m_end - 1;
        if !ring {
            continue;
        }
        let (want, what) = if m >= 0 { (ground, "ground") } else { (backdrop, "backdrop") };
        if let Some(w) = want {
            if topo.patch_of[cell] != w {
                pr.add(Cat::Ring, || {
                    format!(
                        "outer-ring base face col {i}, row {m} is not part of the {what} patch (it has \
                         {})",
                        cell_desc(cell)
                    )
                });
            }
        }
    }

    if let Some(layout) = layout {
        // Check 4: folds and cuts against the claims.
        check_lines(layout, sh, cells, &topo, &mut pr, &mut report, &name);
        // Check 7: the message on flat paper, a stencil's pieces apart.
        message::check_message(layout, sh, cells, &topo, [ground, backdrop], &mut pr);
    }

    let stop = |pr: Problems, mut report: Report| {
        pr.finish(&mut report);
        report
    };
    if quick && pr.any() {
        return stop(pr, report);
    }
    let (hinges, adj) = patch_graph(sh, cells, &topo);
    report.hinges = hinges.len();
    let np = topo.patches.len();

    let (Some(g), Some(b)) = (ground, backdrop) else {
        pr.add(Cat::Order, || {
            "the patch ordering (Prop. 2) and the degrees of freedom are not checked without a \
             ground and a backdrop"
                .to_string()
        });
        pr.finish(&mut report);
        return report;
    };
    let planes: Vec<Plane> = topo.patches.iter().map(|p| p.plane).collect();

    // Check 5: Prop. 2.
    let placed = prop2_order(&planes, &adj, &[g, b]);
    let unplaced: Vec<u32> = (0..np as u32).filter(|&p| !placed[p as usize]).collect();
    if !unplaced.is_empty() {
        report.order_failures = unplaced.iter().take(NAME_CAP).map(|&p| name(p)).collect();
        pr.add(Cat::Order, || {
            format!(
                "Prop. 2: no patch ordering places these {} of the {np} patches: {}{}",
                unplaced.len(),
                report.order_failures.iter().take(10).cloned().collect::<Vec<_>>().join("; "),
                if unplaced.len() > 10 { "; ..." } else { "" }
            )
        });
    }

    if quick && pr.any() {
        return stop(pr, report);
    }
    // Check 6: degrees of freedom of the planar linkage.
    let (dof, loose) = degrees_of_freedom(np, &adj, &hinges, &[g, b]);
    report.degrees_of_freedom = dof;
    if dof > 0 {
        report.loose_patches = loose.iter().take(NAME_CAP).map(|&p| name(p)).collect();
        pr.add(Cat::Dof, || {
            format!(
                "the card moves with ground and backdrop fixed: {dof} degree{} of freedom; {} loose \
                 patch{}: {}{}",
                if dof == 1 { "" } else { "s" },
                loose.len(),
                if loose.len() == 1 { "" } else { "es" },
                report.loose_patches.iter().take(10).cloned().collect::<Vec<_>>().join("; "),
                if loose.len() > 10 { "; ..." } else { "" }
            )
        });
    }
    pr.finish(&mut report);
    report
}

#[cfg(test)]
mod tests;
