//! The search puts a model's walls along the fold and ranks as a crafter would (issue 23,
//! part 3; DESIGN §1.1): a model turned in its file gives the card it gives unturned, and no
//! card the search chooses is beaten by another it tried on both folds and view deviation.
//! Every card the tests see goes through the verifier. N = 64 throughout (the cards of the
//! search's coarse rounds are at 32 and 40 as always).

mod common;

use popup::import::Mesh;
use popup::options::{Options, UpAxis};
use popup::pipeline::generate_mesh;
use popup::placement::{self, Candidate, Search};
use popup::{sample, verify};

const N: u32 = 64;

fn opts() -> Options {
    Options { resolution: N, ..Options::default() }
}

/// The fixture buildings (tests/fixtures/buildings), the built-in temple and a cube, with
/// the up axis of their files.
fn models() -> Vec<(String, Mesh, UpAxis)> {
    let dir = format!("{}/../tests/fixtures/buildings", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".glb"))
        .collect();
    names.sort();
    assert!(names.len() >= 6, "fixture buildings: {names:?}");
    let mut out: Vec<(String, Mesh, UpAxis)> = names
        .iter()
        .map(|n| {
            let bytes = std::fs::read(format!("{dir}/{n}")).unwrap();
            let mesh = popup::import::load(&[common::file(n, bytes)], &Default::default())
                .unwrap_or_else(|e| panic!("{n}: {}", e.message));
            let up = if n.contains("-z") { UpAxis::Z } else { UpAxis::Y };
            (n.clone(), mesh, up)
        })
        .collect();
    out.push(("temple".into(), sample::temple(), UpAxis::Y));
    out.push(("cube".into(), sample::boxes(&[([0.0; 3], [1.0; 3])]), UpAxis::Y));
    out
}

/// The shared models whose walls dominate (the three buildings; not the grove).
fn shared_buildings() -> Vec<(String, Mesh, UpAxis)> {
    common::MODELS
        .iter()
        .filter(|m| m.starts_with("building"))
        .map(|m| {
            let mesh = popup::import::load(&[common::shared(m)], &Default::default()).unwrap();
            (m.to_string(), mesh, UpAxis::Y)
        })
        .collect()
}

/// `mesh` turned by `deg` about its file's up axis.
fn turned(mesh: &Mesh, deg: f64, up: UpAxis) -> Mesh {
    let (s, c) = deg.to_radians().sin_cos();
    let turn = |p: [f32; 3]| {
        let [x, y, z] = p.map(f64::from);
        match up {
            UpAxis::Y => [c * x + s * z, y, -s * x + c * z],
            UpAxis::Z => [c * x - s * y, s * x + c * y, z],
        }
        .map(|v| v as f32)
    };
    Mesh { triangles: mesh.triangles.iter().map(|t| t.map(turn)).collect(), ..mesh.clone() }
}

/// The search at N = 64, every card it returns at the full resolution verified.
fn search(name: &str, mesh: &Mesh) -> Search {
    let s = placement::search(mesh, &opts(), None).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    assert_eq!(s.candidates[0].resolution, N, "{name}: the first card is a confirmed one");
    for c in &s.candidates {
        let card = c.card.as_ref().expect("a card");
        let r = verify::verify(&card.layout);
        assert!(
            r.ok,
            "{name} at {}°: the verifier refuses the card: {:?}",
            c.rotate_deg, r.problems
        );
    }
    s
}

/// `deg` in [0, 360), to a tenth of a degree.
fn angle(deg: f64) -> f64 {
    ((deg.rem_euclid(360.0) * 10.0).round() / 10.0).rem_euclid(360.0)
}

/// Each model turned 0, 15, 30 and 45° about its up axis in the file: the search finds the
/// walls at the turn and chooses the rotation that undoes it (at 45° either quarter turn:
/// both face the viewer as squarely). On the shared buildings the card is the same (folds
/// ±2, view deviation against the whole model within 0.5 mm, issue 23's measure). The depths
/// may differ where two give cards that close: building-small-c turned 15° takes backdrop
/// 0.5 (38 folds, 9.14 mm) for the unturned card's 0 (37 folds, 9.11 mm), as the turn's
/// float noise gives its 0 / 0 card 39 folds, and the 0.5 / 0 card is then simpler and
/// closer as delivered (8.27 against 8.29 mm on the model's outlines, `dominates`). On
/// the cube and the procedural buildings only the rotation is compared: their faces lie
/// exactly on grid lines and on the backdrop fractions, where the voxelizer's closed cells
/// (DESIGN §3.2) turn the 10⁻⁷ float noise of a turn into a whole cell — the cube's card at
/// 0° has 5 folds and 7.3 mm, turned 15° 7 folds and 1.3 mm, the same placement. That is
/// the grid's phase (issue 23, parts 1–2), not the search's choice.
#[test]
fn a_model_turned_in_its_file_is_turned_back_and_gives_the_same_card() {
    let mut bad = Vec::new();
    let cards = shared_buildings();
    let same_card: Vec<String> = cards.iter().map(|m| m.0.clone()).collect();
    for (name, mesh, up) in models().into_iter().chain(cards) {
        let mut first: Option<Candidate> = None;
        for deg in [0.0, 15.0, 30.0, 45.0] {
            let s = search(&name, &turned(&mesh, deg, up));
            let w = s.walls.expect("walls");
            let c = s.candidates[0].clone();
            eprintln!(
                "{name} turned {deg}°: walls {}° ({:.3}), chosen {}° / {} / {}: {} folds, {:.2} mm",
                w.rotate_deg,
                w.strength,
                c.rotate_deg,
                c.backdrop,
                c.ground,
                c.folds,
                c.view.mean_mm
            );
            assert!(w.dominate(), "{name} turned {deg}°: walls {w:?}");
            let Some(f) = &first else {
                first = Some(c);
                continue;
            };
            // The turn undone: the rotation is the unturned one's plus the turn, or at 45°
            // the other quarter turn as near the front.
            let undone = angle(c.rotate_deg - deg - f.rotate_deg);
            if !(undone == 0.0 || (w.rotate_deg.abs() == 45.0 && undone == 270.0)) {
                bad.push(format!(
                    "{name} turned {deg}°: rotation {}°, unturned {}°",
                    c.rotate_deg, f.rotate_deg
                ));
            }
            // At 45° the other quarter turn shows the building's other face: another card,
            // not to be compared with the unturned one's.
            if same_card.contains(&name)
                && undone == 0.0
                && (c.folds.abs_diff(f.folds) > 2 || (c.view.mean_mm - f.view.mean_mm).abs() > 0.5)
            {
                bad.push(format!(
                    "{name} turned {deg}°: {} / {}, {} folds, {:.2} mm; unturned {} / {}, {} \
                     folds, {:.2} mm",
                    c.backdrop,
                    c.ground,
                    c.folds,
                    c.view.mean_mm,
                    f.backdrop,
                    f.ground,
                    f.folds,
                    f.view.mean_mm
                ));
            }
        }
    }
    assert!(bad.is_empty(), "not turned back, or not the same card:\n{}", bad.join("\n"));
}

#[test]
fn no_chosen_card_is_beaten_on_folds_and_view_by_another_the_search_tried() {
    let mut all = models();
    for m in common::MODELS {
        let mesh = popup::import::load(&[common::shared(m)], &Default::default()).unwrap();
        all.push((m.to_string(), mesh, UpAxis::Y));
    }
    // And the fixtures turned 30° in the file.
    for (name, mesh, up) in models() {
        all.push((format!("{name} turned 30°"), turned(&mesh, 30.0, up), up));
    }
    for (name, mesh, _) in all {
        let s = search(&name, &mesh);
        let best = &s.candidates[0];
        // The cards the search grew at the full resolution.
        for c in s.candidates.iter().filter(|c| c.resolution == N).skip(1) {
            assert!(
                !placement::dominates(c, best),
                "{name}: {}° / {} / {} ({} folds, {:.2} mm) beats the chosen {}° / {} / {} \
                 ({} folds, {:.2} mm)",
                c.rotate_deg,
                c.backdrop,
                c.ground,
                c.folds,
                c.view.mean_mm,
                best.rotate_deg,
                best.backdrop,
                best.ground,
                best.folds,
                best.view.mean_mm
            );
        }
        // Every depth the search compared on the chosen rotation, grown at the full
        // resolution too: none simpler and closer, each card as the user gets it (its cut
        // lines on the model's outlines), the chosen one too.
        let chosen = generate_mesh(&mesh, &best.apply(&opts()), &mut |_, _| {}).unwrap();
        let best = placement::Candidate {
            view: placement::against_whole(&chosen, &mesh).0,
            folds: chosen.layout.mountains.len() + chosen.layout.valleys.len(),
            ..best.clone()
        };
        for backdrop in placement::BACKDROPS {
            for ground in placement::GROUNDS {
                let o = Options { backdrop, ground, ..best.apply(&opts()) };
                let card = generate_mesh(&mesh, &o, &mut |_, _| {}).unwrap();
                let r = verify::verify(&card.layout);
                assert!(r.ok, "{name}: the verifier refuses the card: {:?}", r.problems);
                let (view, _) = placement::against_whole(&card, &mesh);
                let folds = card.layout.mountains.len() + card.layout.valleys.len();
                eprintln!(
                    "{name}: {}° / {backdrop} / {ground}: {folds} folds, {:.2} mm (chosen {} / {}: \
                     {} folds, {:.2} mm)",
                    best.rotate_deg, view.mean_mm, best.backdrop, best.ground, best.folds,
                    best.view.mean_mm
                );
                assert!(
                    !(folds < best.folds && view.mean_mm < best.view.mean_mm),
                    "{name}: backdrop {backdrop}, ground {ground} ({folds} folds, {:.2} mm) beats \
                     the chosen {} / {} ({} folds, {:.2} mm)",
                    view.mean_mm,
                    best.backdrop,
                    best.ground,
                    best.folds,
                    best.view.mean_mm
                );
            }
        }
    }
}
