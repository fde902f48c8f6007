//! The card's planes against the model's (issue 23, DESIGN §3.2.1): a box on the ground
//! against the backdrop, with its faces on the grid's lines and off them, measured from the
//! FOLD file — its folded form and the `popup:modelToFolded` matrix — never from the
//! generator's own numbers.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use popup::export::fold_file_placed;
use popup::options::Preset;
use popup::pipeline::{generate_mesh, Card};
use popup::{sample, verify, Options};

fn card(size: [f32; 3], n: u32) -> Card {
    let mesh = sample::boxes(&[([0.0; 3], size)]);
    let o = Options { resolution: n, fit_grid: true, ..Options::default() };
    let c = generate_mesh(&mesh, &o, &mut |_, _| {}).expect("the box makes a card");
    let r = verify::verify(&c.layout);
    assert!(r.ok, "verifier: {:?}", r.problems);
    c
}

/// The folded form's planes off the ground and the backdrop, mm: the depths of its vertical
/// faces and the heights of its horizontal ones; and the box's front depth and top height
/// mapped into the same frame.
fn planes(fold: &str, size: [f32; 3]) -> (Vec<f64>, Vec<f64>, f64, f64) {
    let folded = common::Folded::read(fold);
    let [w, h, d] = size.map(f64::from);
    let front = folded.map([w / 2.0, h / 2.0, d])[2];
    let top = folded.map([w / 2.0, h, d / 2.0])[1];
    let (mut depths, mut heights) = (Vec::new(), Vec::new());
    for f in &folded.faces {
        let vs = folded.face(f);
        let flat = |k: usize| vs.iter().all(|v| (v[k] - vs[0][k]).abs() < 1e-6);
        if flat(2) && vs[0][2] > 0.01 {
            depths.push(vs[0][2]);
        } else if flat(1) && vs[0][1] > 0.01 {
            heights.push(vs[0][1]);
        }
    }
    (depths, heights, front, top)
}

/// Every vertical face off the backdrop within `tol` mm of the box's front, every horizontal
/// face off the ground within `tol` of its top, and the view deviation under 0.3 mm.
fn assert_box(size: [f32; 3], n: u32, tol: f64) {
    let c = card(size, n);
    let fold = fold_file_placed(&c.layout, "box", &c.placement);
    let (depths, heights, front, top) = planes(&fold, size);
    assert!(!depths.is_empty() && !heights.is_empty(), "N = {n}: the card has a front and a top");
    let worst = |v: &[f64], at: f64| v.iter().map(|z| (z - at).abs()).fold(0.0, f64::max);
    eprintln!(
        "box {size:?} N = {n}: wall {:.3} mm, roof {:.3} mm off; view deviation {:.3} mm",
        worst(&depths, front),
        worst(&heights, top),
        c.view.mean_mm
    );
    for z in &depths {
        assert!(
            (z - front).abs() <= tol,
            "N = {n}: a wall at {z:.3} mm, the box's front at {front:.3}"
        );
    }
    for y in &heights {
        assert!((y - top).abs() <= tol, "N = {n}: a roof at {y:.3} mm, the box's top at {top:.3}");
    }
    assert!(c.view.mean_mm < 0.3, "N = {n}: view deviation {:.2} mm", c.view.mean_mm);
}

#[test]
fn a_box_on_the_grid_lines_is_reproduced_within_005_mm() {
    for n in [64, 128, 256] {
        assert_box([2.0, 1.0, 1.5], n, 0.05);
        assert_box([2.0, 1.5, 1.0], n, 0.05);
    }
}

/// Off the lines, one cell within [`popup::voxelize::FIT_RANGE`] of what N asks cannot put
/// both the front (1.37) and the top (0.93) exactly on grid planes: what is left is under
/// 0.1 mm at N = 128 and 256 (at N = 64 no cell in the range fits both: 1.05 mm of view
/// deviation). Issue 23's 0.05 mm needs planes placed continuously (DESIGN §3.2.1).
#[test]
fn a_box_off_the_grid_lines_is_reproduced_within_01_mm() {
    for n in [128, 256] {
        assert_box([2.0, 0.93, 1.37], n, 0.1);
    }
}

/// Laid on the model's planes, a building's card no longer changes with where the grid
/// happens to fall: building-small-b at N = 124 … 136 (a few per cent apart) is one card. On
/// the plain grid the same N give cards of 55 to 61 folds, 8.4 to 11.5 mm of view deviation
/// (issue 23); that plain cards differ is checked too, so this test fails if the fit stops
/// doing its work.
#[test]
fn a_building_laid_on_its_planes_is_the_same_card_for_nearby_n() {
    let cards = |fit_grid: bool| -> Vec<Card> {
        [124, 128, 132, 136]
            .into_iter()
            .map(|n| {
                let o = Options { fit_grid, ..common::opts(n) };
                let c = popup::pipeline::generate(&[common::shared("building-small-b.glb")], &o)
                    .expect("a card");
                let r = verify::verify(&c.layout);
                assert!(r.ok, "verifier: {:?}", r.problems);
                c
            })
            .collect()
    };
    let fitted = cards(true);
    for c in &fitted[1..] {
        assert_eq!(c.realized, fitted[0].realized, "N = 124 and another N give other cards");
        assert_eq!(c.layout.mountains.len(), fitted[0].layout.mountains.len());
    }
    let plain = cards(false);
    assert!(plain.windows(2).any(|w| w[0].realized != w[1].realized), "the plain grid");
}

/// The columns of `s` that differ from their mirror image across the card's middle.
fn unmirrored(s: &popup::card::Depths) -> usize {
    let n = s.cols();
    (0..n / 2).filter(|&i| s.column(i) != s.column(n - 1 - i)).count()
}

/// A segment of a crease pattern, mm.
type Segment = ([f64; 2], [f64; 2]);

/// How far a FOLD file's crease pattern is from its mirror image, mm: each cut's and fold's
/// ends and middle mirrored about the middle of the folds' extent (the central fold aside),
/// the largest distance to a segment of the same kind.
fn sheet_asymmetry(fold: &str) -> f64 {
    let j: serde_json::Value = serde_json::from_str(fold).expect("FOLD is JSON");
    let v: Vec<[f64; 2]> = j["vertices_coords"]
        .as_array()
        .expect("vertices")
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect();
    let mut segs: std::collections::HashMap<String, Vec<Segment>> = Default::default();
    for (e, t) in j["edges_vertices"].as_array().unwrap().iter().zip(
        j["edges_assignment"].as_array().unwrap().iter().map(|t| t.as_str().unwrap().to_string()),
    ) {
        let (a, b) = (e[0].as_u64().unwrap() as usize, e[1].as_u64().unwrap() as usize);
        segs.entry(t).or_default().push((v[a], v[b]));
    }
    let width = v.iter().map(|p| p[0]).fold(f64::MIN, f64::max)
        - v.iter().map(|p| p[0]).fold(f64::MAX, f64::min);
    let folds: Vec<&Segment> = ["M", "V"]
        .iter()
        .flat_map(|t| segs.get(*t).into_iter().flatten())
        .filter(|s| (s.0[0] - s.1[0]).abs() < 0.9 * width)
        .collect();
    let lo = folds.iter().map(|s| s.0[0].min(s.1[0])).fold(f64::MAX, f64::min);
    let hi = folds.iter().map(|s| s.0[0].max(s.1[0])).fold(f64::MIN, f64::max);
    let c = (lo + hi) / 2.0;
    let to_seg = |p: [f64; 2], s: &Segment| {
        let (a, b) = *s;
        let d = [b[0] - a[0], b[1] - a[1]];
        let l = d[0] * d[0] + d[1] * d[1];
        let t = if l == 0.0 {
            0.0
        } else {
            (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l).clamp(0.0, 1.0)
        };
        (a[0] + t * d[0] - p[0]).hypot(a[1] + t * d[1] - p[1])
    };
    let mut worst: f64 = 0.0;
    for list in segs.values() {
        for &(a, b) in list {
            for p in [a, b, [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0]] {
                let q = [2.0 * c - p[0], p[1]];
                worst = worst.max(list.iter().map(|s| to_seg(q, s)).fold(f64::MAX, f64::min));
            }
        }
    }
    worst
}

/// A model mirror-symmetric across X gives a mirror-symmetric card at every N, on either
/// grid (DESIGN §3.2, §3.2.1, §3.4): the plain grid is centred across the model and the fit
/// snaps the columns' phase, so that the mirror plane lies on a column line or a column's
/// middle and S0 is symmetric; region growing then takes each commit's mirror with it, and
/// smoothing, straightening and the outlines place a cut and its mirror image alike. Read
/// back from the FOLD file, the sheet is its own mirror image within 0.1 mm (it was 5–21 mm
/// off before).
#[test]
fn a_symmetric_model_gives_a_symmetric_card() {
    let mut bad = Vec::new();
    for (name, mesh) in [("temple", sample::temple()), ("colonnade", sample::colonnade(6))] {
        for fit_grid in [false, true] {
            for n in [64, 120, 124, 128, 132, 136, 256] {
                let o = Options { resolution: n, fit_grid, ..Options::default() };
                let c = generate_mesh(&mesh, &o, &mut |_, _| {}).expect("a card");
                assert!(verify::verify(&c.layout).ok);
                let (s0, s) = (unmirrored(&c.visible), unmirrored(&c.realized));
                let sheet = sheet_asymmetry(&fold_file_placed(&c.layout, name, &c.placement));
                if s0 + s > 0 || sheet > 0.1 {
                    bad.push(format!(
                        "{name} N = {n} fit {fit_grid}: S0 {s0}, S {s} columns, sheet {sheet:.3} mm"
                    ));
                }
            }
        }
    }
    // The presets: straight cuts, the strict minimum feature, the fold budget.
    for (name, mesh) in [("temple", sample::temple()), ("colonnade", sample::colonnade(6))] {
        for p in [Preset::Hand, Preset::Cutter, Preset::Laser] {
            let c = generate_mesh(&mesh, &p.options(), &mut |_, _| {}).expect("a card");
            assert!(verify::verify(&c.layout).ok);
            let sheet = sheet_asymmetry(&fold_file_placed(&c.layout, name, &c.placement));
            if unmirrored(&c.realized) > 0 || sheet > 0.1 {
                bad.push(format!("{name} {p:?}: sheet {sheet:.3} mm"));
            }
        }
    }
    assert!(bad.is_empty(), "not symmetric: {bad:#?}");
}

/// Thin parts laid exactly as thin as the model has them (the eaves of the house, a cell
/// thick) are widened to the hand preset's 2 mm, not merged away: the house's hand card with
/// the grid on its planes is within 10 % of the plain grid's view deviation (merged, it was
/// 22.4 mm against 15.0) and keeps the minimum feature.
#[test]
fn thin_eaves_on_a_fitted_grid_are_widened_by_hand_not_lost() {
    let mesh = sample::hard_building("house").expect("the house");
    let hand = popup::options::Preset::Hand.options();
    let make = |fit_grid: bool| {
        let o = Options { fit_grid, ..hand.clone() };
        let c = generate_mesh(&mesh, &o, &mut |_, _| {}).expect("a card");
        assert!(verify::verify(&c.layout).ok);
        c
    };
    let (fitted, plain) = (make(true), make(false));
    assert!(fitted.cost.narrowest_mm >= 2.0, "narrowest {} mm", fitted.cost.narrowest_mm);
    assert!(
        fitted.view.mean_mm <= 1.1 * plain.view.mean_mm,
        "fitted {:.2} mm, plain {:.2} mm",
        fitted.view.mean_mm,
        plain.view.mean_mm
    );
}
