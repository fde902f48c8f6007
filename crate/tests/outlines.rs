//! Cut lines on the model's outlines (issue 23 item 2, DESIGN §3.5.2): a box whose side falls
//! between the grid's lines is cut at its side, in one straight line, not where the grid's
//! column ends — measured from the FOLD file's folded form and its `popup:modelToFolded`
//! matrix, never from the generator's own numbers. Every card goes through the verifier.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use popup::export::fold_file_placed;
use popup::pipeline::generate_mesh;
use popup::{sample, verify, Options};

/// What the folded form says of the box's right side: the largest x of a face that stands
/// off the ground and the backdrop, the spread of the x of those faces' vertices within a
/// cell of it (0 for one straight edge), and the box's right side mapped into the same
/// frame; with the card's cell in mm.
fn right_side(size: [f32; 3], n: u32, outlines: bool) -> (f64, f64, f64, f64) {
    let mesh = sample::boxes(&[([0.0; 3], size)]);
    let o = Options { resolution: n, outlines, ..Options::default() };
    let c = generate_mesh(&mesh, &o, &mut |_, _| {}).expect("the box makes a card");
    let r = verify::verify(&c.layout);
    assert!(r.ok, "verifier: {:?}", r.problems);
    let fold = fold_file_placed(&c.layout, "box", &c.placement);
    let folded = common::Folded::read(&fold);
    let [w, h, d] = size.map(f64::from);
    let side = folded.map([w, h / 2.0, d / 2.0])[0];
    let cell = c.layout.sheet.mm_per_cell;
    let mut xs = Vec::new();
    for f in &folded.faces {
        let vs = folded.face(f);
        let on = |k: usize| vs.iter().all(|v| v[k].abs() < 1e-6);
        if !on(1) && !on(2) {
            xs.extend(vs.iter().map(|v| v[0]));
        }
    }
    let right = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let near: Vec<f64> = xs.iter().copied().filter(|&x| x > right - cell).collect();
    let lo = near.iter().copied().fold(f64::INFINITY, f64::min);
    (right, right - lo, side, cell)
}

#[test]
fn a_box_side_between_grid_lines_is_cut_at_the_side_in_one_straight_line() {
    // Tall boxes: N counts along the height, so the side at x = w falls inside a column (a
    // box is mirror-symmetric, so the grid is centred across it: its sides lie 0.46, 0.5 and
    // 0.4 cell inside their columns).
    for (size, n) in [([1.22f32, 2.0, 0.93], 128), ([1.22, 2.0, 0.93], 100), ([1.1, 2.0, 0.7], 64)]
    {
        let (right, spread, side, cell) = right_side(size, n, true);
        let (grid_right, ..) = right_side(size, n, false);
        eprintln!(
            "box {size:?} N = {n}: side at {side:.3} mm; cut at {right:.3} (spread {spread:.3}), \
             on the grid {grid_right:.3}; cell {cell:.3} mm"
        );
        // Within the depth maps' pixel (a quarter cell) of the side, or as near as the safe
        // zone (0.4 cell from the grid's line, smoothed cuts) lets it; and one straight line.
        let reach = ((grid_right - side).abs() - 0.4 * cell).max(0.0);
        assert!(
            (right - side).abs() <= (0.3 * cell).max(reach + 0.01),
            "N = {n}: cut at {right:.3} mm, the box's side at {side:.3}"
        );
        assert!(spread < 0.01, "N = {n}: the side's cut spreads over {spread:.3} mm");
        // And nearer the side than the grid's own line (which is off it, or the test says
        // nothing).
        assert!(
            (grid_right - side).abs() > 0.3 * cell,
            "N = {n}: the grid's line at {grid_right:.3} mm is on the side already"
        );
    }
}

/// The cutter SVG's cut layer, read by roxmltree: every segment of its polylines, mm.
fn cut_segments(svg: &str) -> Vec<[[f64; 2]; 2]> {
    let (cuts, _) = common::read_svg_lines(svg);
    cuts.iter().flat_map(|pts| pts.windows(2).map(|w| [w[0], w[1]])).collect()
}

/// The colonnade's columns (issue 23: "each straight vertical edge of the model is one
/// straight cut segment"): on the model's outlines their sides are single vertical segments
/// the columns' height, where the grid's lines break them into pieces; the cut layer has
/// far fewer segments. Read from the cutter SVG, both cards verified.
#[test]
fn the_colonnades_columns_are_cut_in_one_straight_segment_a_side() {
    let mesh = sample::hard_building("colonnade").expect("the colonnade");
    let figures = |outlines: bool| {
        let o = Options { outlines, ..Options::default() };
        let c = generate_mesh(&mesh, &o, &mut |_, _| {}).expect("a card");
        let r = verify::verify(&c.layout);
        assert!(r.ok, "verifier: {:?}", r.problems);
        let svg = popup::export::svg(&c.layout, popup::options::SvgStyle::Cutter, "");
        let segs = cut_segments(&svg);
        let long = segs
            .iter()
            .filter(|[a, b]| (a[0] - b[0]).abs() < 1e-3 && (a[1] - b[1]).abs() > 70.0)
            .count();
        (segs.len(), long)
    };
    let (n_on, long_on) = figures(true);
    let (n_grid, long_grid) = figures(false);
    eprintln!(
        "colonnade: {n_on} cut segments, {long_on} vertical over 70 mm; on the grid {n_grid}, \
         {long_grid}"
    );
    assert!(long_on >= long_grid + 8, "{long_on} long vertical cuts, the grid's {long_grid}");
    assert!(5 * n_on < 4 * n_grid, "{n_on} cut segments, the grid's {n_grid}");
}
