//! Buildings nobody shaped for the method (issue #12): a colonnade under an entablature, an
//! arched bridge, a house with eaves and a gabled roof, a stair across the full width, a
//! stepped pyramid in front of the backdrop, and the house written Z-up — built procedurally
//! (`popup::sample::hard_building`). Every card goes through the verifier here, on its own
//! layout, whatever the pipeline says; each test then asserts that the feature that makes the
//! building recognisable survives.

use popup::card::Orientation;
use popup::import::Mesh;
use popup::options::{Options, UpAxis};
use popup::pipeline::{generate_mesh, placed_model, Card};
use popup::{placement, sample, verify, view};

fn card(mesh: &Mesh, o: &Options) -> Card {
    let c = generate_mesh(mesh, o, &mut |_, _| {}).expect("a card");
    let r = verify::verify(&c.layout);
    assert!(r.ok, "the verifier refuses the card: {:?}", r.problems);
    c
}

fn building(name: &str) -> Mesh {
    sample::hard_building(name).expect("a known building")
}

/// Distinct heights (cells) of the horizontal patches that stand above the ground.
fn levels(c: &Card) -> Vec<i32> {
    let mut z: Vec<i32> = c
        .layout
        .patches
        .iter()
        .filter(|p| p.orientation == Orientation::Horizontal && p.plane > 0)
        .map(|p| p.plane)
        .collect();
    z.sort();
    z.dedup();
    z
}

/// Runs of the card's silhouette along the front view's row at height `z_frac` of the card's
/// height (the pixels where the card stands off the backdrop's and the ground's planes).
fn silhouette_runs(c: &Card, mesh: &Mesh, z_frac: f64) -> usize {
    let placed = placed_model(mesh, &c.placement);
    let maps = view::depth_maps(&c.layout, &placed, 0.0);
    let y = (maps.h as f64 * z_frac) as usize;
    let row = &maps.card_pop[y * maps.w..(y + 1) * maps.w];
    row.windows(2).filter(|p| p[1] && !p[0]).count() + row[0] as usize
}

#[test]
fn every_building_gives_a_verified_card_as_placed_and_as_searched() {
    for name in sample::HARD_BUILDINGS {
        let mesh = building(name);
        let plain = Options::default();
        card(&mesh, &plain);
        let s = placement::search(&mesh, &plain, None).expect("a placement");
        assert!(s.candidates.len() >= 3, "{name}: {} candidates", s.candidates.len());
        let best = s.candidates[0].apply(&plain);
        let c = card(&mesh, &best);
        assert!(c.view.mean_mm.is_finite() && c.view.iou > 0.5, "{name}: {:?}", c.view);
    }
}

#[test]
fn the_gaps_between_the_columns_stay_open() {
    let mesh = building("colonnade");
    let c = card(&mesh, &Options::default());
    // Halfway up the columns (the stylobate is 6 %, the entablature starts at 69 % of the
    // model's height) the front view crosses six columns and the five gaps between them.
    let runs = silhouette_runs(&c, &mesh, 0.3);
    assert_eq!(runs, 6, "the front view halfway up the columns");
}

#[test]
fn the_arches_of_the_bridge_are_opened() {
    let mesh = building("bridge");
    let with = card(&mesh, &Options::default());
    let without = card(&mesh, &Options { openings: false, ..Options::default() });
    assert!(with.openings.len() >= 2, "openings: {:?}", with.openings);
    assert!(without.openings.is_empty());
    // The arches let the view through: the view deviation falls by at least 40 %.
    assert!(
        with.view.mean_mm <= 0.6 * without.view.mean_mm,
        "view deviation {} mm with openings, {} mm without",
        with.view.mean_mm,
        without.view.mean_mm
    );
    // Three arches: at the height of their crowns' underside the front view is open three
    // times between the four piers.
    let runs = silhouette_runs(&with, &mesh, 0.25);
    assert_eq!(runs, 4, "the piers halfway up the arches");
    // A closed opening stays closed.
    let mut o = Options::default();
    o.edits.closed_openings.push(with.openings[0].anchor_mm);
    let closed = card(&mesh, &o);
    assert_eq!(closed.openings.len(), with.openings.len() - 1);
}

#[test]
fn the_house_keeps_its_roof_as_steps() {
    let mesh = building("house");
    let s = placement::search(&mesh, &Options::default(), None).unwrap();
    let c = card(&mesh, &s.candidates[0].apply(&Options::default()));
    let roof: Vec<i32> = levels(&c);
    assert!(roof.len() >= 3, "horizontal levels of the roof: {roof:?}");
}

#[test]
fn the_stair_keeps_its_six_steps_held_by_supports() {
    let mesh = building("stair");
    let plain = Options::default();
    let with = card(&mesh, &plain);
    let without = card(&mesh, &Options { supports: false, ..plain.clone() });
    assert_eq!(with.held.len(), 1, "{:?}", with.held);
    assert_eq!(with.held[0].steps, 6);
    assert!(without.held.is_empty());
    // Six treads, each at the height of one of the model's (S0's), all standing.
    let treads = |d: &popup::card::Depths| {
        let col = d.column(d.cols() / 2);
        let mut z: Vec<i32> =
            col.iter().filter(|q| **q > 0 && **q % 2 == 0).map(|q| q / 2).collect();
        z.dedup();
        z
    };
    assert_eq!(treads(&with.realized), treads(&with.visible));
    assert_eq!(treads(&with.realized).len(), 6, "{:?}", treads(&with.realized));
    // What a person sees: at least 40 % closer; and closer along the 45° view too.
    assert!(
        with.view.mean_mm <= 0.6 * without.view.mean_mm,
        "{:?} vs {:?}",
        with.view,
        without.view
    );
    assert!(with.fidelity.error < without.fidelity.error);
}

#[test]
fn the_pyramid_stands() {
    let mesh = building("pyramid");
    let plain = Options::default();
    let s = placement::search(&mesh, &plain, None).unwrap();
    let c = card(&mesh, &s.candidates[0].apply(&plain));
    // Standing: tiers at several heights, the highest at least 60 % of the model's height up.
    let z = levels(&c);
    assert!(z.len() >= 3, "tier levels {z:?}");
    let top = (c.layout.dims.nz - popup::voxelize::MARGIN_FRONT_TOP) as i32;
    assert!(*z.last().unwrap() as f64 >= 0.6 * top as f64, "tiers {z:?} of a model {top} high");
    // And closer to the model, seen whole, than the card of the plain placement.
    let flat = card(&mesh, &plain);
    let whole = |c: &Card| placement::against_whole(c, &mesh).0;
    let (a, b) = (whole(&c), whole(&flat));
    assert!(a.mean_mm < 0.6 * b.mean_mm, "searched {a:?}, plain {b:?}");
}

#[test]
fn a_house_written_z_up_stands_as_the_house_written_y_up() {
    let y = building("house");
    let z = building("house-z");
    assert_eq!(placement::detect_up(&z), UpAxis::Z);
    let sy = placement::search(&y, &Options::default(), None).unwrap();
    let sz = placement::search(&z, &Options::default(), None).unwrap();
    assert_eq!(sz.up_axis, UpAxis::Z);
    let (a, b) = (&sy.candidates[0], &sz.candidates[0]);
    assert_eq!((a.rotate_deg, a.backdrop, a.ground), (b.rotate_deg, b.backdrop, b.ground));
    let cy = card(&y, &a.apply(&Options::default()));
    let cz = card(&z, &b.apply(&Options::default()));
    assert_eq!(
        cy.realized.column(cy.layout.dims.nx / 2),
        cz.realized.column(cz.layout.dims.nx / 2)
    );
}
