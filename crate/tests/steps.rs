//! Slopes as designed steps (issue 23, DESIGN §3.3.1): the pitched roof of a house drawn as
//! steps of about `stepMm` on the sheet instead of one-cell stairs, read from the FOLD file's
//! crease pattern — the folds the roof's line crosses — never from the generator's numbers.
#![cfg(not(target_arch = "wasm32"))]

use popup::export::fold_file;
use popup::pipeline::{generate_mesh, Card};
use popup::{sample, verify, Options};
use serde_json::Value;

/// The eaves house as the default search places it: its back half behind the backdrop, so
/// the front slope of its roof faces the viewer.
fn house(step_mm: f64, n: u32) -> Card {
    let o = Options { resolution: n, backdrop: 0.5, step_mm, ..Options::default() };
    let c = generate_mesh(&sample::eaves_house(), &o, &mut |_, _| {}).expect("a card");
    let r = verify::verify(&c.layout);
    assert!(r.ok, "verifier: {:?}", r.problems);
    c
}

/// The heights on the sheet (mm, from the top) of the fold lines that cross the vertical
/// line x = `x` mm of the FOLD file's crease pattern, top to bottom.
fn folds_across(fold: &str, x: f64) -> Vec<f64> {
    let j: Value = serde_json::from_str(fold).expect("FOLD is JSON");
    let p: Vec<[f64; 2]> = j["vertices_coords"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()])
        .collect();
    let mut ys: Vec<f64> = j["edges_vertices"]
        .as_array()
        .unwrap()
        .iter()
        .zip(j["edges_assignment"].as_array().unwrap())
        .filter(|(_, a)| matches!(a.as_str(), Some("M") | Some("V")))
        .filter_map(|(e, _)| {
            let (a, b) = (p[e[0].as_u64()? as usize], p[e[1].as_u64()? as usize]);
            let (x0, x1) = (a[0].min(b[0]), a[0].max(b[0]));
            ((a[1] - b[1]).abs() < 1e-6 && x0 < x && x < x1).then_some(a[1])
        })
        .collect();
    ys.sort_by(f64::total_cmp);
    ys.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    ys
}

#[test]
fn a_pitched_roof_is_drawn_as_steps_of_the_size_asked() {
    for n in [128, 192] {
        let plain = house(0.0, n);
        let stepped = house(5.0, n);
        let k = plain.layout.sheet.mm_per_cell;
        let x = plain.layout.sheet.origin_mm[0] + 0.3 * plain.layout.dims.nx as f64 * k;
        let (a, b) = (
            folds_across(&fold_file(&plain.layout, "plain"), x),
            folds_across(&fold_file(&stepped.layout, "stepped"), x),
        );
        let gaps = |ys: &[f64]| ys.windows(2).map(|w| w[1] - w[0]).collect::<Vec<_>>();
        // Steps under half the size asked: the plain card's roof is a stair of them (one or
        // two cells, as the minimum feature leaves it); the stepped one keeps at most one, a
        // piece cut short where the slope meets a wall, and its treads and risers are about
        // the 5 mm asked.
        let fine = |ys: &[f64]| gaps(ys).iter().filter(|&&g| g < 2.5).count();
        eprintln!("N {n}: {k:.2} mm a cell; plain {:.1?}\n stepped {:.1?}", gaps(&a), gaps(&b));
        assert!(fine(&a) >= 8, "N = {n}: the plain roof's steps: {:.1?}", gaps(&a));
        assert!(fine(&b) <= 1, "N = {n}: steps under 2.5 mm left: {:.1?}", gaps(&b));
        let mut roof: Vec<f64> = gaps(&b).into_iter().filter(|&g| g < 12.0).collect();
        roof.sort_by(f64::total_cmp);
        assert!(roof.len() >= 4, "N = {n}: the roof's steps: {roof:.1?}");
        assert!(roof[roof.len() / 2] >= 3.5, "N = {n}: steps {roof:.1?} mm");
        // Fewer folds, and the card as close to the model as a person sees it.
        let folds = |c: &Card| c.layout.mountains.len() + c.layout.valleys.len();
        assert!(
            2 * folds(&stepped) <= folds(&plain) + 4,
            "N = {n}: {} vs {} folds",
            folds(&stepped),
            folds(&plain)
        );
        assert!(
            stepped.view.mean_mm <= plain.view.mean_mm + 0.6,
            "N = {n}: view {} mm vs {} mm",
            stepped.view.mean_mm,
            plain.view.mean_mm
        );
        assert!(stepped.steps.runs > 0 && stepped.steps.creases_saved > 0);
    }
}
