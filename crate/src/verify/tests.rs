use super::order::Adjacency;
use super::*;
use crate::card::{self, CreaseKind, Depths, EdgeKind, GridDims};
use crate::layout::{Face, SheetFrame};

/// Builds a layout from depths the way a faithful generator would: faces with their corners
/// at `pos` (the lattice, or refined positions), 3D corners lifted onto their planes, fold
/// runs merged along each row line, and unit cut segments.
fn layout_with(d: &Depths, pos: &dyn Fn(usize, i32) -> [f64; 2]) -> Layout {
    let dims = d.dims;
    let mut faces = Vec::new();
    for i in 0..dims.nx {
        for m in d.rows() {
            let q = d.get(i, m);
            let corners = [pos(i, m), pos(i + 1, m), pos(i + 1, m + 1), pos(i, m + 1)];
            let corners3d = corners.map(|p| card::lift(m, q, p[0], p[1]));
            faces.push(Face { col: i as u32, row: m, q, patch: 0, corners, corners3d });
        }
    }
    let (mut mountains, mut valleys, mut cuts) = (Vec::new(), Vec::new(), Vec::new());
    for m in d.rows().skip(1) {
        // The line s = m between rows m − 1 and m.
        let mut run: Option<(CreaseKind, usize)> = None;
        for i in 0..=dims.nx {
            let k = if i < dims.nx {
                card::row_edge(d.get(i, m - 1), d.get(i, m))
            } else {
                EdgeKind::Flat
            };
            if i < dims.nx && k == EdgeKind::Cut {
                cuts.push(vec![pos(i, m), pos(i + 1, m)]);
            }
            let kind = match k {
                EdgeKind::Crease(f) => Some(f),
                _ => None,
            };
            if let Some((f, start)) = run {
                if kind != Some(f) {
                    let seg = [pos(start, m), pos(i, m)];
                    match f {
                        CreaseKind::Mountain => mountains.push(seg),
                        CreaseKind::Valley => valleys.push(seg),
                    }
                    run = None;
                }
            }
            if run.is_none() {
                run = kind.map(|f| (f, i));
            }
        }
    }
    for i in 1..dims.nx {
        for m in d.rows() {
            if card::column_edge(d.get(i - 1, m), d.get(i, m)) == EdgeKind::Cut {
                cuts.push(vec![pos(i, m), pos(i, m + 1)]);
            }
        }
    }
    Layout {
        dims,
        faces,
        patches: Vec::new(),
        ground: 0,
        backdrop: 0,
        cuts,
        mountains,
        valleys,
        sheet: SheetFrame {
            width_mm: 1.0,
            height_mm: 1.0,
            mm_per_cell: 1.0,
            origin_mm: [0.0, 0.0],
        },
        message: None,
    }
}

fn layout_of(d: &Depths) -> Layout {
    layout_with(d, &|i, m| [i as f64, m as f64])
}

/// A layout refined by pseudo-random moves inside the safe zones: vertices on a fold line
/// move along X only, vertices on the border stay.
fn refined_layout(d: &Depths, seed: u64) -> Layout {
    let dims = d.dims;
    let on_fold = |i: usize, m: i32| -> bool {
        if m <= dims.m_min() || m >= dims.m_end() {
            return false;
        }
        [i.wrapping_sub(1), i].iter().any(|&c| {
            c < dims.nx
                && matches!(card::row_edge(d.get(c, m - 1), d.get(c, m)), EdgeKind::Crease(_))
        })
    };
    let rnd = move |i: usize, m: i32, k: u64| -> f64 {
        let mut h =
            seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ ((m as i64 as u64) << 32) ^ k;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        (h % 1_000_000) as f64 / 1_000_000.0 * 0.9 - 0.45
    };
    layout_with(d, &move |i, m| {
        let (x, s) = (i as f64, m as f64);
        let border_x = i == 0 || i == dims.nx;
        let border_s = m == dims.m_min() || m == dims.m_end();
        let dx = if border_x { 0.0 } else { rnd(i, m, 1) };
        let ds = if border_s || on_fold(i, m) { 0.0 } else { rnd(i, m, 2) };
        [x + dx, s + ds]
    })
}

/// The visible surface (largest candidate on the solid's boundary) of a height field:
/// cells (i, j, k) with k < h(i, j) are solid; ground and backdrop are model faces.
fn from_heights(dims: GridDims, h: &dyn Fn(usize, i32) -> i32) -> Depths {
    let solid = |i: usize, j: i32, k: i32| j >= 0 && k >= 0 && j < dims.ny as i32 && k < h(i, j);
    let mut d = Depths::new(dims, 0);
    for i in 0..dims.nx {
        for m in d.rows() {
            let mut best = card::q_min(m);
            for q in card::q_min(m)..=2 * dims.nz as i32 + 1 {
                let k = q.div_euclid(2);
                let surface = if q % 2 == 0 {
                    (k == 0 && m >= 0) || solid(i, m + k, k - 1)
                } else {
                    m + k + 1 == 0 || solid(i, m + k, k)
                };
                if surface {
                    best = q;
                }
            }
            d.set(i, m, best);
        }
    }
    d
}

fn flat(dims: GridDims) -> Depths {
    from_heights(dims, &|_, _| 0)
}

const DIMS: GridDims = GridDims { nx: 8, ny: 8, nz: 6 };

/// A box x ∈ [x0, x1), y ∈ [y0, y1), z ∈ [0, h).
fn boxed(x0: usize, x1: usize, y0: i32, y1: i32, h: i32) -> impl Fn(usize, i32) -> i32 {
    move |i, j| if i >= x0 && i < x1 && j >= y0 && j < y1 { h } else { 0 }
}

fn box_against_backdrop() -> Depths {
    from_heights(DIMS, &boxed(2, 5, 0, 3, 2))
}

fn has(r: &Report, parts: &[&str]) -> bool {
    r.problems.iter().any(|p| parts.iter().all(|s| p.contains(s)))
}

fn assert_ok(r: &Report) {
    assert!(r.ok, "{:#?}", r.problems);
    assert_eq!(r.problem_count, 0);
    assert_eq!(r.degrees_of_freedom, 0);
}

#[test]
fn flat_card_passes() {
    let r = verify(&layout_of(&flat(DIMS)));
    assert_ok(&r);
    assert_eq!((r.patches, r.folds, r.valleys, r.cuts, r.hinges), (2, 8, 8, 0, 1));
    assert_eq!(r.base_faces, 8 * 14);
}

#[test]
fn box_against_the_backdrop_passes() {
    let d = box_against_backdrop();
    let r = verify(&layout_of(&d));
    assert_ok(&r);
    // Ground, backdrop, top, front.
    assert_eq!((r.patches, r.horizontal_patches, r.vertical_patches), (4, 2, 2));
    // Central fold outside the box (5 columns), and across the box's 3 columns: backdrop–top
    // valley, top–front mountain, front–ground valley.
    assert_eq!((r.mountains, r.valleys), (3, 5 + 3 + 3));
    // Cuts: the backdrop and ground below/behind the box are hidden; its sides are cut.
    assert!(r.cuts > 0);
    assert_eq!(r.hinges, 4);
}

#[test]
fn refined_box_passes() {
    let d = box_against_backdrop();
    for seed in 0..5 {
        let l = refined_layout(&d, seed);
        // The refinement really moved the cut vertices.
        assert!(l.cuts.iter().flatten().any(|p| p[0].fract() != 0.0 && p[1].fract() != 0.0));
        assert_ok(&verify(&l));
    }
}

/// A box standing on the ground away from the backdrop. Its back face faces the backdrop
/// (normal −Y) and is no candidate of any base face (and its projection would overlap the
/// top's), so the card holds only top and front: the top is joined only to the front, the
/// front to the ground, and the ground behind the box is cut from the top. That is a
/// two-link chain pinned at the front's foot: no ordering of Prop. 2 places top or front,
/// and the card has 2 degrees of freedom (the box falls over). Such a box must be held,
/// e.g. by a bridge to the backdrop (next test), or pushed against it (paper Fig. 14 a).
#[test]
fn box_away_from_the_backdrop_falls_over() {
    let d = from_heights(DIMS, &boxed(2, 5, 3, 5, 2));
    let r = verify(&layout_of(&d));
    assert!(!r.ok);
    assert_eq!(r.patches, 4);
    assert_eq!(r.degrees_of_freedom, 2);
    let top = "horizontal patch z = 2 (base face col 2, row 1)";
    let front = "vertical patch y = 5 (base face col 2, row 3)";
    assert_eq!(r.loose_patches, vec![top.to_string(), front.to_string()]);
    assert_eq!(r.order_failures.len(), 2);
    assert!(has(&r, &["Prop. 2", top, front]), "{:#?}", r.problems);
    assert!(has(&r, &["2 degrees of freedom", top]), "{:#?}", r.problems);
    // Nothing else is wrong with it.
    assert_eq!(r.problem_count, 2, "{:#?}", r.problems);
}

#[test]
fn box_away_from_the_backdrop_held_by_a_bridge_passes() {
    let bx = boxed(2, 5, 3, 5, 2);
    let d = from_heights(DIMS, &|i, j| if i == 3 && j < 5 { 2 } else { bx(i, j) });
    assert_ok(&verify(&layout_of(&d)));
}

/// Two steps: a wide low one (z = 1) against the backdrop, a narrow high one (z = 3) on it.
/// In the middle columns the staircase backdrop → top 1 → front 1 → top 2 → front 2 → ground
/// alone would move (Fig. 4 b), but the low step is held by the side columns.
fn stairs() -> Depths {
    from_heights(DIMS, &|i, j| {
        if (3..5).contains(&i) && j < 2 {
            3
        } else if (2..6).contains(&i) && j < 4 {
            1
        } else {
            0
        }
    })
}

#[test]
fn stairs_pass() {
    let r = verify(&layout_of(&stairs()));
    assert_ok(&r);
    assert_eq!(r.patches, 6);
    assert_ok(&verify(&refined_layout(&stairs(), 7)));
}

#[test]
fn a_flap_hinged_on_one_edge_is_loose() {
    // A shelf z = 3 hanging from the backdrop by one valley fold, cut from all else.
    let mut d = flat(DIMS);
    for i in 2..5 {
        d.set(i, -3, 6);
        d.set(i, -2, 6);
    }
    let r = verify(&layout_of(&d));
    assert!(!r.ok);
    let flap = "horizontal patch z = 3 (base face col 2, row -3)";
    assert_eq!(r.degrees_of_freedom, 1);
    assert_eq!(r.loose_patches, vec![flap.to_string()]);
    assert_eq!(r.order_failures, vec![flap.to_string()]);
    assert!(has(&r, &["1 degree of freedom", "1 loose patch:", flap]), "{:#?}", r.problems);
    assert!(has(&r, &["Prop. 2", flap]));
    assert_eq!(r.problem_count, 2, "{:#?}", r.problems);
}

#[test]
fn a_wrong_fold_assignment_is_reported() {
    let mut l = layout_of(&box_against_backdrop());
    let seg = l.mountains.pop().unwrap();
    l.valleys.push(seg);
    let r = verify(&l);
    assert!(!r.ok);
    assert!(
        has(
            &r,
            &[
                "claims a valley fold",
                "the geometry makes a mountain",
                "horizontal patch z = 2 (base face col 2, row -2)",
                "vertical patch y = 3"
            ]
        ),
        "{:#?}",
        r.problems
    );
    assert!(has(&r, &["the mountain fold on row line s = 1", "is not drawn"]), "{:#?}", r.problems);
    assert_eq!(r.degrees_of_freedom, 0);
}

#[test]
fn a_missing_cut_is_reported() {
    let mut l = layout_of(&box_against_backdrop());
    let k = l.cuts.iter().position(|c| *c == vec![[5.0, 1.0], [5.0, 2.0]]).unwrap();
    l.cuts.remove(k);
    let r = verify(&l);
    assert!(!r.ok);
    assert_eq!(r.problem_count, 1, "{:#?}", r.problems);
    let want = "the cut on column line x = 5, s ∈ [1, 2] (between base faces cols 4 and 5, row 1) \
                between vertical patch y = 3 (base face col 2, row 1) and horizontal patch z = 0 \
                (base face col 0, row 0) is not drawn";
    assert_eq!(r.problems, vec![want.to_string()]);
}

#[test]
fn a_cut_on_a_flat_edge_or_fold_is_reported() {
    let mut l = layout_of(&box_against_backdrop());
    l.cuts.push(vec![[0.0, 2.0], [1.0, 2.0], [1.0, 3.0]]); // inside the ground
    l.cuts.push(vec![[6.0, 0.0], [7.0, 0.0]]); // the central fold
    l.cuts.push(vec![[0.0, 0.0], [0.0, 1.0]]); // the border
    let r = verify(&l);
    assert!(
        has(
            &r,
            &[
                "claims a cut on row line s = 2",
                "coplanar and joined",
                "inside horizontal patch z = 0"
            ]
        ),
        "{:#?}",
        r.problems
    );
    assert!(has(&r, &["claims a cut on column line x = 1", "coplanar"]), "{:#?}", r.problems);
    assert!(
        has(&r, &["claims a cut on row line s = 0, x ∈ [6, 7]", "valley fold"]),
        "{:#?}",
        r.problems
    );
    assert!(has(&r, &["claims a cut on column line x = 0", "border"]), "{:#?}", r.problems);
    assert_eq!(r.problem_count, 4, "{:#?}", r.problems);
}

#[test]
fn a_doubly_covered_base_face_is_reported() {
    let mut l = layout_of(&flat(DIMS));
    let f = l.faces[20].clone();
    l.faces.push(f);
    let r = verify(&l);
    assert!(has(&r, &["base face col 1, row 0 is covered 2 times"]), "{:#?}", r.problems);
    assert_eq!(r.problem_count, 1, "{:#?}", r.problems);
}

#[test]
fn a_face_moved_onto_another_cell_is_reported() {
    let d = flat(DIMS);
    let mut l = layout_of(&d);
    // Face (3, 2) moved onto (3, 3), keeping its plane z = 0.
    let k = l.faces.iter().position(|f| f.col == 3 && f.row == 2).unwrap();
    let f = &mut l.faces[k];
    for (p, p3) in f.corners.iter_mut().zip(f.corners3d.iter_mut()) {
        p[1] += 1.0;
        *p3 = card::lift(3, 0, p[0], p[1]);
    }
    let r = verify(&l);
    assert!(has(&r, &["base face col 3, row 2 is not covered"]), "{:#?}", r.problems);
    assert!(has(&r, &["base face col 3, row 3 is covered 2 times"]), "{:#?}", r.problems);
    assert!(!r.ok);
}

#[test]
fn a_missing_face_is_reported() {
    let mut l = layout_of(&box_against_backdrop());
    l.faces.remove(30);
    let r = verify(&l);
    assert!(has(&r, &["base face col 2, row -4 is not covered by any face"]), "{:#?}", r.problems);
    assert!(!r.ok);
}

#[test]
fn a_3d_corner_off_its_plane_is_reported() {
    let mut l = layout_of(&box_against_backdrop());
    let k = l.faces.iter().position(|f| f.col == 3 && f.row == -1).unwrap();
    l.faces[k].corners3d[2][2] += 0.25;
    let r = verify(&l);
    assert!(
        has(&r, &[&format!("face #{k} (base face col 3, row -1)"), "do not lie in one plane"]),
        "{:#?}",
        r.problems
    );
    // A corner moved within the plane no longer projects onto its layout corner.
    let mut l = layout_of(&box_against_backdrop());
    l.faces[k].corners3d[1][1] += 0.25;
    let r = verify(&l);
    assert!(has(&r, &["back-right 3D corner", "does not project"]), "{:#?}", r.problems);
    // A face in a plane at a non-integer offset.
    let mut l = layout_of(&flat(DIMS));
    for p in l.faces[20].corners3d.iter_mut() {
        p[2] += 0.5;
        p[1] += 0.5;
    }
    let r = verify(&l);
    assert!(has(&r, &["not at an integer offset"]), "{:#?}", r.problems);
    // A face behind the backdrop (y = -1) is no candidate of its base face.
    let mut d = flat(DIMS);
    d.set(3, -3, 3);
    let r = verify(&layout_of(&d));
    assert!(
        has(&r, &["base face col 3, row -3) on the vertical plane y = -1 is not a candidate"]),
        "{:#?}",
        r.problems
    );
}

#[test]
fn the_outer_ring_must_be_ground_and_backdrop() {
    let d = from_heights(DIMS, &boxed(5, 8, 0, 2, 2));
    let r = verify(&layout_of(&d));
    assert!(
        has(
            &r,
            &[
                "outer-ring base face col 7, row -2 is not part of the backdrop patch",
                "horizontal patch z = 2"
            ]
        ),
        "{:#?}",
        r.problems
    );
    assert!(has(&r, &["outer-ring base face col 7, row 0 is not part of the ground patch"]));
    let mut d = flat(DIMS);
    d.set(0, 7, 1);
    let r = verify(&layout_of(&d));
    assert!(
        has(
            &r,
            &["the front-left corner base face (col 0, row 7) is not on the ground plane z = 0"]
        ),
        "{:#?}",
        r.problems
    );
    assert!(has(&r, &["not checked without a ground"]));
}

/// Moves lattice vertex (vi, vm) by (dx, ds) in every face that has it, lifting consistently.
fn move_vertex(l: &mut Layout, vi: usize, vm: i32, dx: f64, ds: f64) {
    let mut old = None;
    for f in l.faces.iter_mut() {
        for (k, &(oi, om)) in CORNER_OFFSETS.iter().enumerate() {
            if f.col as usize + oi as usize == vi && f.row + om as i32 == vm {
                old = Some(f.corners[k]);
                f.corners[k][0] += dx;
                f.corners[k][1] += ds;
                f.corners3d[k] = card::lift(f.row, f.q, f.corners[k][0], f.corners[k][1]);
            }
        }
    }
    for p in l
        .cuts
        .iter_mut()
        .flatten()
        .chain(l.mountains.iter_mut().flatten())
        .chain(l.valleys.iter_mut().flatten())
    {
        if Some(*p) == old {
            *p = [p[0] + dx, p[1] + ds];
        }
    }
}

#[test]
fn a_corner_outside_its_safe_zone_is_reported() {
    // Vertex (2, -1) lies on the cut along the box's left side, on no fold.
    let mut l = layout_of(&box_against_backdrop());
    move_vertex(&mut l, 2, -1, 0.3, 0.3);
    assert_ok(&verify(&l));
    move_vertex(&mut l, 2, -1, 0.3, 0.0);
    let r = verify(&l);
    assert!(
        has(
            &r,
            &[
                "outside the safe zone of lattice vertex (2, -1)",
                "base face col 2, row -1",
                "back-left"
            ]
        ),
        "{:#?}",
        r.problems
    );
    // All four faces at the vertex; the cut through it now snaps to another vertex, too.
    assert_eq!(r.problems.iter().filter(|p| p.contains("outside the safe zone")).count(), 4);
    assert!(
        has(&r, &["cut polyline", "does not join neighbouring lattice vertices"]),
        "{:#?}",
        r.problems
    );
}

#[test]
fn a_fold_vertex_may_move_only_along_x() {
    // Vertex (3, 1) lies on the mountain fold between the box's top and front.
    let mut l = layout_of(&box_against_backdrop());
    move_vertex(&mut l, 3, 1, 0.3, 0.0);
    assert_ok(&verify(&l));
    move_vertex(&mut l, 3, 1, 0.0, 0.2);
    let r = verify(&l);
    assert!(
        has(&r, &["lattice vertex (3, 1) lies on a fold line but moved off it"]),
        "{:#?}",
        r.problems
    );
    assert_eq!(r.problem_count, 1, "{:#?}", r.problems);
    // Faces that disagree on a vertex, and a claim that is not where the faces are.
    let mut l = layout_of(&box_against_backdrop());
    l.faces[30].corners[0][0] += 0.1;
    l.faces[30].corners3d[0][0] += 0.1;
    l.mountains[0][0][0] += 0.1;
    let r = verify(&l);
    assert!(has(&r, &["faces disagree on lattice vertex (2, -4)"]), "{:#?}", r.problems);
    assert!(
        has(&r, &["mountain segment #0", "is not where the faces put lattice vertex (2, 1)"]),
        "{:#?}",
        r.problems
    );
}

#[test]
fn a_one_column_staircase_moves_fig_4b() {
    // backdrop → top z = 3 → front y = 2 → top z = 1 → front y = 4 → ground, in the same
    // columns: four links between two fixed pins.
    let d = from_heights(DIMS, &|i, j| {
        if !(2..5).contains(&i) {
            0
        } else if j < 2 {
            3
        } else if j < 4 {
            1
        } else {
            0
        }
    });
    let r = verify(&layout_of(&d));
    assert!(!r.ok);
    assert_eq!(r.patches, 6);
    assert_eq!(r.degrees_of_freedom, 2);
    assert_eq!(r.order_failures.len(), 4);
    assert_eq!(r.loose_patches.len(), 4);
    assert!(
        has(
            &r,
            &[
                "Prop. 2",
                "these 4 of the 6 patches",
                "horizontal patch z = 3 (base face col 2, row -3)"
            ]
        ),
        "{:#?}",
        r.problems
    );
    assert!(has(&r, &["2 degrees of freedom", "vertical patch y = 4"]), "{:#?}", r.problems);
}

#[test]
fn three_links_between_parallel_fixed_patches_move() {
    // A box against the backdrop (top z = 4, front y = 2, columns 2..5) whose top runs deeper
    // (to y = 3) in columns 4..6, where it steps down: y = 3, z = 2, y = 5: a four-bar
    // linkage between the fixed top and the ground.
    let d = from_heights(DIMS, &|i, j| match i {
        2 | 3 if j < 2 => 4,
        4 | 5 if j < 3 => 4,
        4 | 5 if j < 5 => 2,
        _ => 0,
    });
    let r = verify(&layout_of(&d));
    assert!(!r.ok);
    assert_eq!(r.degrees_of_freedom, 1);
    let links = [
        "vertical patch y = 3 (base face col 4, row -1)",
        "horizontal patch z = 2 (base face col 4, row 1)",
        "vertical patch y = 5 (base face col 4, row 3)",
    ];
    assert_eq!(r.loose_patches, links.map(String::from).to_vec());
    assert_eq!(r.order_failures, links.map(String::from).to_vec());
}

/// A slab T (z = 2) whose only hinges are to two coplanar walls along one line (y = 5,
/// z = 2): the wall F of a box against the backdrop (columns 1–2) and a small wall F′
/// (column 4, between T and the ground). Read as "place the pair (F′, T)", Prop. 2's second
/// rule accepts it (F′ touches the ground, T touches F, ground and T are not coplanar), but T
/// turns about its one hinge line. The per-index reading rejects T, and so does the DOF.
#[test]
fn a_slab_hinged_on_one_line_is_caught() {
    let mut d = from_heights(DIMS, &|i, j| match i {
        1 if j < 5 => 4,
        2..=4 if (3..5).contains(&j) => 2,
        _ => 0,
    });
    // Column 3: the slab overhangs, ground below it.
    d.set(3, 3, 0);
    d.set(3, 4, 0);
    let r = verify(&layout_of(&d));
    assert!(!r.ok);
    let slab = "horizontal patch z = 2 (base face col 2, row 1)";
    assert_eq!(r.degrees_of_freedom, 1);
    assert_eq!(r.loose_patches, vec![slab.to_string()]);
    assert_eq!(r.order_failures, vec![slab.to_string()]);
    assert_eq!(r.patches, 6);
    // The "place a connected pair" reading would have placed every patch.
    let l = layout_of(&d);
    let mut pr = Problems::default();
    let sh = Sheet::new(l.dims, &mut pr).unwrap();
    let cells = check_faces(&l, &sh, &mut pr);
    let topo = build_topology(&sh, &cells);
    let (_, adj) = patch_graph(&sh, &cells, &topo);
    let planes: Vec<Plane> = topo.patches.iter().map(|p| p.plane).collect();
    let fixed = [topo.patch_of[sh.cell(0, 7)], topo.patch_of[sh.cell(0, -6)]];
    assert!(pair_rule_order(&planes, &adj, &fixed).iter().all(|&p| p));
    assert!(!prop2_order(&planes, &adj, &fixed).iter().all(|&p| p));
}

/// Prop. 2 read as DESIGN §4 words it, by brute force: place a patch by rule 1, or a
/// connected pair (pk, pk+1) at once by rule 2.
fn pair_rule_order(planes: &[Plane], adj: &Adjacency, fixed: &[u32]) -> Vec<bool> {
    let n = planes.len();
    let mut placed = vec![false; n];
    for &f in fixed {
        placed[f as usize] = true;
    }
    let placed_nbrs = |p: u32, placed: &[bool]| -> Vec<u32> {
        adj.of(p).iter().copied().filter(|&q| placed[q as usize]).collect()
    };
    loop {
        let mut changed = false;
        for k in 0..n as u32 {
            if placed[k as usize] {
                continue;
            }
            let pk = placed_nbrs(k, &placed);
            let rule1 =
                pk.iter().any(|&a| pk.iter().any(|&b| planes[a as usize] != planes[b as usize]));
            if rule1 {
                placed[k as usize] = true;
                changed = true;
                continue;
            }
            for &k1 in adj.of(k) {
                if placed[k1 as usize] || placed_nbrs(k1, &placed).is_empty() {
                    continue;
                }
                if pk.iter().any(|&i| planes[i as usize] != planes[k1 as usize]) {
                    placed[k as usize] = true;
                    placed[k1 as usize] = true;
                    changed = true;
                    break;
                }
            }
        }
        if !changed {
            return placed;
        }
    }
}

#[test]
fn garbage_does_not_panic() {
    let good = layout_of(&box_against_backdrop());
    let mut l = good.clone();
    l.faces[3].corners[1] = [f64::NAN, 0.0];
    l.faces[4].corners3d[1] = [f64::INFINITY, 0.0, 0.0];
    l.faces[5].corners = [[1e300, 1e300]; 4];
    l.faces[6].corners = [[-5.0, -50.0]; 4];
    for p in l.faces[7].corners3d.iter_mut() {
        p[2] = 1e200;
    }
    l.faces[8].corners3d = [[0.0; 3]; 4];
    l.cuts.push(vec![]);
    l.cuts.push(vec![[f64::NAN, 1.0], [1e30, -1e30], [3.0, 3.0], [5.0, 5.0]]);
    l.mountains.push([[2.0, 2.0], [2.0, 2.0]]);
    l.mountains.push([[2.0, 2.0], [2.0, 5.0]]);
    l.valleys.push([[2.0, 2.0], [4.0, 5.0]]);
    l.valleys.push([[-1.0, 0.0], [100.0, 0.0]]);
    let r = verify(&l);
    assert!(!r.ok);
    assert!(r.problems.len() <= 9 * (PER_CATEGORY + 1));
    // Degenerate sheets.
    for dims in [
        GridDims { nx: 0, ny: 3, nz: 3 },
        GridDims { nx: 3, ny: 0, nz: 3 },
        GridDims { nx: usize::MAX, ny: usize::MAX, nz: 2 },
    ] {
        let mut l = good.clone();
        l.dims = dims;
        assert!(!verify(&l).ok);
    }
    // Faces of another sheet, and no faces at all.
    let mut l = good.clone();
    l.dims = GridDims { nx: 3, ny: 2, nz: 2 };
    assert!(!verify(&l).ok);
    let mut l = good.clone();
    l.dims = GridDims { nx: 20, ny: 20, nz: 20 };
    assert!(!verify(&l).ok);
    let mut l = good;
    l.faces.clear();
    let r = verify(&l);
    assert!(!r.ok && r.problem_count > 100);
    // Every face in a random wrong cell or plane.
    let mut l = layout_of(&stairs());
    for (k, f) in l.faces.iter_mut().enumerate() {
        let s = (k * 7919 % 13) as f64 - 6.0;
        for (p, p3) in f.corners.iter_mut().zip(f.corners3d.iter_mut()) {
            p[1] += s * 0.37;
            p3[2] += s;
        }
    }
    assert!(!verify(&l).ok);
}

#[test]
fn report_serializes_in_camel_case() {
    let r = verify(&layout_of(&flat(DIMS)));
    let j = serde_json::to_value(&r).unwrap();
    assert_eq!(j["ok"], true);
    assert_eq!(j["degreesOfFreedom"], 0);
    assert!(j["loosePatches"].is_array() && j["orderFailures"].is_array());
}

/// Random boxes standing on the ground against the backdrop, one per column, of any width,
/// depth and height (neighbouring equal boxes merge into wider ones).
fn random_boxes(dims: GridDims, boxes: &[(i32, i32)]) -> Depths {
    from_heights(dims, &|i, j| {
        if i == 0 || i + 1 >= dims.nx {
            return 0;
        }
        let (h, dp) = boxes[i % boxes.len()];
        let (h, dp) = (h.rem_euclid(dims.nz as i32), dp.rem_euclid(dims.ny as i32));
        if j < dp {
            h
        } else {
            0
        }
    })
}

// proptest is a native dev-dependency only.
#[cfg(not(target_arch = "wasm32"))]
proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    #[test]
    fn random_boxes_against_the_backdrop_pass(
        nx in 3usize..12, ny in 2usize..9, nz in 2usize..9,
        boxes in proptest::collection::vec((0i32..9, 0i32..9), 1..12),
        seed in 0u64..1000,
    ) {
        let dims = GridDims { nx, ny, nz };
        let d = random_boxes(dims, &boxes);
        let r = verify(&layout_of(&d));
        proptest::prop_assert!(r.ok, "{:?}", r.problems);
        let mut l = refined_layout(&d, seed);
        let r = verify(&l);
        proptest::prop_assert!(r.ok, "{:?}", r.problems);
        // Any line left undrawn is noticed.
        let n = l.cuts.len() + l.mountains.len() + l.valleys.len();
        let k = seed as usize % n;
        if k < l.cuts.len() {
            l.cuts.remove(k);
        } else if k < l.cuts.len() + l.mountains.len() {
            l.mountains.remove(k - l.cuts.len());
        } else {
            l.valleys.remove(k - l.cuts.len() - l.mountains.len());
        }
        let r = verify(&l);
        proptest::prop_assert!(!r.ok && has(&r, &["is not drawn"]), "{:?}", r.problems);
    }
}

/// Large synthetic cards: a refined one with many boxes passes; one with a loose two-step
/// staircase in many columns (Fig. 4 b) does not. (Speed is measured by popup-bench.)
#[test]
fn large_cards() {
    let dims = GridDims { nx: 160, ny: 160, nz: 160 };
    let boxes: Vec<(i32, i32)> = (0..31).map(|k| (k * 37 % 120, k * 53 % 140)).collect();
    let d = random_boxes(dims, &boxes);
    let l = refined_layout(&d, 3);
    let r = verify(&l);
    assert!(r.ok, "{:?}", r.problems);
    let d = from_heights(dims, &|i, j| {
        let (a, b) = (2 + (i * 7 % 60) as i32, 1 + (i * 11 % 45) as i32);
        if i == 0 || i + 1 >= dims.nx {
            0
        } else if j < a {
            b + 2 + (i % 29) as i32
        } else if j < a + 20 {
            b
        } else {
            0
        }
    });
    let r = verify(&layout_of(&d));
    assert!(r.degrees_of_freedom > 0);
}
