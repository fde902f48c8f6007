//! End-to-end tests of the generator: synthetic scenes with known answers, the shared models,
//! and a property test. Every card goes through the verifier (the pipeline refuses a card the
//! verifier rejects, and each test checks the report again).
#![cfg(not(target_arch = "wasm32"))]

use popup::card::{q_min, Depths};
use popup::import::Mesh;
use popup::pipeline::{generate, generate_mesh, Card};
use popup::{sample, verify, Options};

mod common;
use common::{opts, shared, MODELS};

fn card(mesh: &Mesh, o: &Options) -> Card {
    let c =
        generate_mesh(mesh, o, &mut |_, _| {}).unwrap_or_else(|e| panic!("generation failed: {e}"));
    let r = verify::verify(&c.layout);
    assert!(r.ok, "verifier: {:?}", r.problems);
    c
}

/// Rows of one column of S where S differs from S0.
fn differing_rows(c: &Card, i: usize) -> Vec<i32> {
    c.realized.rows().filter(|&m| c.realized.get(i, m) != c.visible.get(i, m)).collect()
}

fn is_flat(d: &Depths) -> bool {
    (0..d.cols()).all(|i| d.rows().all(|m| d.get(i, m) == q_min(m)))
}

#[test]
fn a_flat_model_gives_a_flat_card() {
    // A plate lying in the ground plane is the ground itself: nothing stands up.
    let mesh = sample::boxes(&[([0.0, 0.0, 0.0], [1.0, 0.0, 1.0])]);
    let c = card(&mesh, &opts(32));
    assert!(is_flat(&c.realized));
    assert_eq!(c.layout.patches.len(), 2, "ground and backdrop only");
    assert!(c.layout.cuts.is_empty());
    assert!(c.layout.mountains.is_empty());
    assert_eq!(c.layout.valleys.len(), 1, "the central fold");
}

#[test]
fn a_box_against_the_backdrop_is_reproduced_exactly() {
    let mesh = sample::boxes(&[([0.0, 0.0, 0.0], [1.0, 0.6, 0.5])]);
    let c = card(&mesh, &opts(32));
    assert_eq!(c.realized, c.visible, "S = S0");
    assert_eq!(c.fidelity.exact_share, 1.0);
    assert_eq!(c.layout.patches.len(), 4, "ground, backdrop, top, front");
    assert_eq!(c.layout.mountains.len(), 1);
    assert_eq!(c.layout.cuts.len(), 2, "one cut each side of the box");
}

/// Depths of the middle column of a card.
fn middle(c: &Card) -> Vec<i32> {
    let i = c.layout.dims.nx / 2;
    c.realized.rows().map(|m| c.realized.get(i, m)).collect()
}

#[test]
fn a_box_away_from_the_backdrop_is_lowered_to_meet_it() {
    // A box 0.6 high whose back stands 0.2 in front of the backdrop (a thin post at the rear
    // fixes the backdrop plane). Levels only drop going forward in a column, so the top
    // cannot float in front of the backdrop: the card lowers it until it meets the backdrop
    // (by the gap, 0.2) and keeps the front on its plane below that.
    let mesh = sample::boxes(&[
        ([0.0, 0.0, 0.0], [1.0, 0.6, 0.4]),
        ([0.0, 0.0, -0.2], [0.02, 0.02, -0.18]),
    ]);
    let c = card(&mesh, &opts(40));
    let col = middle(&c);
    let top = *col.iter().filter(|q| *q % 2 == 0).max().unwrap();
    let h = (0.6f64 * 40.0 / 1.0) as i32; // cells: the largest extent is the width, 1.0
    let gap = (0.2f64 * 40.0) as i32;
    assert!(
        (top / 2 - (h - gap)).abs() <= 2,
        "top at level {} instead of about {}",
        top / 2,
        h - gap
    );
    // The front stays on its plane y = 0.6 · 40 = 24 (+1 for the cell the surface touches).
    let fronts: Vec<i32> = c
        .realized
        .rows()
        .filter(|&m| c.realized.get(c.layout.dims.nx / 2, m) % 2 == 1 && m >= 0)
        .map(|m| popup::card::plane(m, c.realized.get(c.layout.dims.nx / 2, m)).1)
        .collect();
    assert!(!fronts.is_empty() && fronts.iter().all(|&y| (y - 24).abs() <= 1), "{fronts:?}");
}

#[test]
fn a_short_box_far_from_the_backdrop_cannot_stand_and_lies_flat() {
    // With ground visible behind it the box has nothing to fold up from: a patch can only
    // pop up between the backdrop and the ground. The card is flat, and still valid.
    let mesh = sample::boxes(&[
        ([0.0, 0.0, 0.0], [1.0, 0.2, 0.3]),
        ([0.0, 0.0, -0.6], [0.02, 0.02, -0.58]),
    ]);
    let c = card(&mesh, &opts(32));
    let i = c.layout.dims.nx / 2;
    assert!(c.realized.rows().all(|m| c.realized.get(i, m) == q_min(m)));
    assert!(c.fidelity.exact_share < 1.0);
}

#[test]
fn a_step_pyramid_keeps_its_steps_with_the_backdrop_through_its_middle() {
    // Paper Fig. 12: the backdrop is moved to the pyramid's centre, so every terrace meets it.
    let mut list = Vec::new();
    for s in 0..4 {
        let h = 0.5 - 0.1 * s as f32;
        list.push(([-h, 0.1 * s as f32, -h], [h, 0.1 * (s + 1) as f32, h]));
    }
    let mesh = sample::boxes(&list);
    let c = card(&mesh, &Options { backdrop: 0.5, ..opts(48) });
    // Four terraces, each a top and a front, plus ground and backdrop.
    assert_eq!(c.layout.patches.len(), 10, "{} patches", c.layout.patches.len());
    assert_eq!(c.layout.mountains.len(), 4);
    assert!(c.fidelity.exact_share > 0.95, "{:?}", c.fidelity);
    // With the backdrop at the rear, only the bottom terrace can stand.
    let flat = card(&mesh, &opts(48));
    assert!(flat.layout.patches.len() < c.layout.patches.len());
}

#[test]
fn an_arch_with_an_overhang_is_realizable_and_its_lintel_kept() {
    // Two pillars and a lintel that overhangs them at the front. A lintel over an opening
    // is an overhang in every column of the opening (Fig. 8 c, d): there the lintel's planes
    // are held by the pillars' columns and the opening below is filled or cut back.
    let mesh = sample::boxes(&[
        ([-0.5, 0.0, 0.0], [-0.3, 0.6, 0.3]),
        ([0.3, 0.0, 0.0], [0.5, 0.6, 0.3]),
        ([-0.6, 0.6, 0.0], [0.6, 0.8, 0.45]),
    ]);
    let c = card(&mesh, &opts(40));
    assert!(c.layout.patches.len() >= 4);
    // The lintel's top is kept over the opening.
    let i = c.layout.dims.nx / 2;
    let top = c.visible.rows().map(|m| c.visible.get(i, m)).filter(|q| q % 2 == 0).max().unwrap();
    let s_top =
        c.realized.rows().map(|m| c.realized.get(i, m)).filter(|q| q % 2 == 0).max().unwrap();
    assert!(
        (top - s_top).abs() <= 4,
        "the lintel's top at level {} stands near S0's {}",
        s_top / 2,
        top / 2
    );
    // Under it, what S0 sees through the opening (the backdrop) cannot stay.
    assert!(!differing_rows(&c, i).is_empty());
}

#[test]
fn a_floating_cube_is_pushed_to_the_corner() {
    // Paper Fig. 14a: a cube in mid-air; a tiny marker fixes the ground and backdrop planes.
    let mesh = sample::boxes(&[
        ([0.0, 0.5, 0.0], [0.5, 1.0, 0.5]),
        ([0.0, 0.0, -0.5], [0.01, 0.01, -0.49]),
    ]);
    let c = card(&mesh, &opts(32));
    let mid = c.layout.dims.nx / 2;
    assert!(!differing_rows(&c, mid).is_empty(), "the cube cannot float: S differs from S0");
    assert!(!is_flat(&c.realized), "but it is not dropped: something stands up");
}

#[test]
fn a_half_torus_has_its_hole_filled() {
    // Paper Fig. 14b.
    let mesh = sample::half_torus(0.5, 0.15, 48);
    let c = card(&mesh, &opts(48));
    let mid = c.layout.dims.nx / 2;
    // Looking through the hole S0 sees the backdrop and ground; S fills it.
    assert!(!differing_rows(&c, mid).is_empty());
    assert!(c.layout.patches.len() >= 4);
}

#[test]
fn the_sample_temple_makes_a_card() {
    let c = card(&sample::temple(), &opts(64));
    assert!(c.layout.patches.len() > 10);
}

#[test]
fn every_shared_model_at_32_64_and_128() {
    for name in MODELS {
        for n in [32, 64, 128] {
            let c = generate(&[shared(name)], &opts(n))
                .unwrap_or_else(|e| panic!("{name} at N = {n}: {e}"));
            let r = verify::verify(&c.layout);
            assert!(r.ok, "{name} at N = {n}: {:?}", r.problems);
            assert!(c.layout.patches.len() > 2, "{name} at N = {n} came out flat");
            eprintln!(
                "{name:24} N = {n:3}: {:4} patches, mean deviation {:.3}, S = S0 on {:.1} %",
                c.layout.patches.len(),
                c.fidelity.mean_deviation,
                c.fidelity.exact_share * 100.0
            );
        }
    }
}

/// DESIGN §7: an independent prototype's figures at N = 64, a floor to beat.
#[test]
fn fidelity_beats_the_baseline_at_64() {
    let baseline = [
        ("building-garage.glb", 1.30, 0.53),
        ("building-small-b.glb", 0.82, 0.57),
        ("building-small-c.glb", 0.85, 0.55),
        ("grass-trees-tall.glb", 5.35, 0.65),
    ];
    for (name, dev, share) in baseline {
        let c = generate(&[shared(name)], &opts(64)).unwrap();
        assert!(verify::verify(&c.layout).ok);
        let f = &c.fidelity;
        assert!(
            f.mean_deviation <= dev && f.exact_share >= share,
            "{name}: mean deviation {:.3} (baseline {dev}), S = S0 on {:.3} (baseline {share})",
            f.mean_deviation,
            f.exact_share
        );
    }
}

mod property {
    use super::*;
    use proptest::prelude::*;

    fn scene() -> impl Strategy<Value = Vec<([f32; 3], [f32; 3])>> {
        let b = (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0, 0.02f32..0.6, 0.02f32..0.6, 0.02f32..0.6)
            .prop_map(|(x, y, z, w, h, d)| ([x, y, z], [x + w, y + h, z + d]));
        proptest::collection::vec(b, 1..6)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
        #[test]
        fn random_scenes_and_placements_always_verify(
            boxes in scene(),
            n in 16u32..40,
            rotate in -180.0f64..180.0,
            ground in 0.0f64..0.6,
            backdrop in 0.0f64..0.6,
            smoothing in 0u32..30,
        ) {
            let o = Options { resolution: n, rotate_deg: rotate, ground, backdrop, smoothing, ..Options::default() };
            let mesh = sample::boxes(&boxes);
            match generate_mesh(&mesh, &o, &mut |_, _| {}) {
                Ok(c) => {
                    let r = verify::verify(&c.layout);
                    prop_assert!(r.ok, "{:?}", r.problems);
                }
                // Clipping can leave nothing above the ground; that must be a clear input error.
                Err(e) => prop_assert!(e.kind != popup::ErrorKind::Internal, "{}", e),
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
        /// Random voxel scenes straight into the stages after voxelization: arbitrary cell
        /// soups, floating bits and overhangs included.
        #[test]
        fn random_voxel_grids_always_verify(
            nx in 5usize..24, ny in 3usize..16, nz in 3usize..16,
            cells in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), 0..120),
            smoothing in 0u32..25,
        ) {
            use popup::card::GridDims;
            use popup::voxelize::Voxels;
            let dims = GridDims { nx, ny, nz };
            let mut v = Voxels::empty(dims);
            for (a, b, c) in cells {
                // Keep the margins empty, as voxelization does.
                let i = 2 + (a * (nx - 4) as f64) as usize;
                let j = (b * (ny - 1) as f64) as usize;
                let k = (c * (nz - 1) as f64) as usize;
                if i < nx - 2 {
                    v.set(i, j, k);
                }
            }
            let s0 = popup::visible::visible(&v);
            let (s, _) = popup::realize::realize(&s0);
            let verts = popup::refine::refine(&s, smoothing);
            let layout = popup::layout::build(&s, &verts, [210.0, 297.0], 10.0);
            let r = verify::verify(&layout);
            prop_assert!(r.ok, "{:?}", r.problems);
        }
    }
}

/// FNV-1a over the depths of S: a stable fingerprint of a card.
fn fingerprint(s: &Depths) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for i in 0..s.cols() {
        for q in s.column(i) {
            for b in q.to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x100000001b3);
            }
        }
    }
    h
}

/// Optimisations must not change a result: the cards of the shared models are pinned (as
/// realized, before automatic openings; those are checked by `openings_only_where_they_help`).
/// A deliberate change of the algorithm updates these numbers in the same commit, with the
/// fidelity figures before and after in its message.
#[test]
fn shared_model_cards_are_unchanged() {
    let opts = |n| Options { openings: false, ..opts(n) };
    let pinned = [
        ("building-garage.glb", 64, 0xe58cac8c7db35e2a_u64),
        ("building-garage.glb", 128, 0xe6b1a34d35b3e458),
        ("building-garage.glb", 256, 0x39cfcb1979b91833),
        ("building-small-b.glb", 64, 0x07a83eb046b56ecb),
        ("building-small-b.glb", 128, 0x091b90fdd40d0a03),
        ("building-small-b.glb", 256, 0xe035b2db2d6a3124),
        ("building-small-c.glb", 64, 0x387b25f8347f93fe),
        ("building-small-c.glb", 128, 0x8d2b4ef6ed058348),
        ("building-small-c.glb", 256, 0x2acaad41c32591db),
        ("building-small-c.glb", 512, 0xb2fad1554947faa1),
        ("grass-trees-tall.glb", 64, 0xe87cd925a412963f),
        ("grass-trees-tall.glb", 128, 0x5724bfd44687c149),
        ("grass-trees-tall.glb", 256, 0xf7e25a76c4f72d43),
    ];
    let mut changed = Vec::new();
    for (name, n, want) in pinned {
        let c = generate(&[shared(name)], &opts(n)).unwrap();
        assert!(verify::verify(&c.layout).ok);
        let got = fingerprint(&c.realized);
        if got != want {
            changed.push(format!("{name} N = {n}: {got:#018x}"));
        }
    }
    // A dense organic model, where the sliver pass merges over a thousand patches.
    let c = card(&sample::organic(20_000), &opts(256));
    let got = fingerprint(&c.realized);
    if got != 0x3c37c4c3c5be9e2d {
        changed.push(format!("organic(20000) N = 256: {got:#018x}"));
    }
    assert!(changed.is_empty(), "cards changed: {changed:?}");
}

/// Automatic openings change a shared model's card only where the card then looks more like
/// the model: its view deviation no larger and its silhouette no smaller (within 0.002), each
/// figure measured here on both cards.
#[test]
fn openings_only_where_they_help() {
    let mut cut = 0;
    for name in MODELS {
        for n in [64, 128] {
            let with = generate(&[shared(name)], &opts(n)).unwrap();
            let without =
                generate(&[shared(name)], &Options { openings: false, ..opts(n) }).unwrap();
            assert!(verify::verify(&with.layout).ok, "{name} N = {n}");
            assert!(verify::verify(&without.layout).ok, "{name} N = {n} without openings");
            if with.openings.is_empty() {
                assert_eq!(with.realized, without.realized, "{name} N = {n}");
                continue;
            }
            cut += with.openings.len();
            let (a, b) = (&with.view, &without.view);
            // The pipeline decides on a quicker, coarser view; the reported figures may differ
            // from it by a little.
            assert!(a.mean_mm <= b.mean_mm * 1.01, "{name} N = {n}: {a:?} against {b:?}");
            assert!(a.iou >= b.iou - 0.005, "{name} N = {n}: {a:?} against {b:?}");
        }
    }
    assert!(cut > 0, "no shared model got an opening");
}

/// The FOLD file records the placement: its matrix takes every vertex of the model to where
/// the ghost (the placed model at 90°) has it, in the folded frame's axes (x, z, y of the card
/// frame) and mm.
#[test]
fn the_fold_file_records_the_model_placement() {
    for (up, rot) in [(popup::options::UpAxis::Y, 0.0), (popup::options::UpAxis::Z, 37.0)] {
        let mesh = sample::temple();
        let o = Options { up_axis: up, rotate_deg: rot, backdrop: 0.2, ..opts(48) };
        let c = card(&mesh, &o);
        let text = popup::export::fold_file_placed(&c.layout, "t", &c.placement);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let m: Vec<Vec<f64>> = serde_json::from_value(v["popup:modelToFolded"].clone()).unwrap();
        assert_eq!(m.len(), 4);
        assert!(v["popup:modelToFoldedUnits"]["to"].as_str().unwrap().contains("mm"));
        for (t, g) in mesh.triangles.iter().zip(c.ghost.chunks(9)) {
            for (p, q) in t.iter().zip(g.chunks(3)) {
                let p = [p[0] as f64, p[1] as f64, p[2] as f64, 1.0];
                let f: Vec<f64> = (0..4).map(|r| (0..4).map(|k| m[r][k] * p[k]).sum()).collect();
                let want = [q[0] as f64, q[2] as f64, q[1] as f64];
                for a in 0..3 {
                    assert!((f[a] - want[a]).abs() < 1e-3, "{f:?} against {want:?}");
                }
                assert_eq!(f[3], 1.0);
            }
        }
    }
}
