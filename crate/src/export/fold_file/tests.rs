use super::*;
use crate::export::test_layouts::*;
use crate::export::{card_rect_mm, svg};
use crate::options::SvgStyle;
use serde_json::Value;
use std::collections::{HashMap, HashSet};

#[derive(Debug, Default, PartialEq, Eq)]
struct Counts {
    b: usize,
    m: usize,
    v: usize,
    f: usize,
    vertices: usize,
    faces: usize,
    /// The most FOLD vertices at one lattice vertex.
    most_copies: usize,
    /// Connected pieces of paper.
    pieces: usize,
}

/// Which graph a FOLD text holds: a vertex at every lattice vertex on a face's outline
/// ([`lattice_graph`]), or straight runs merged ([`fold_file`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Runs {
    Lattice,
    Straight,
}

/// The FOLD graph of the box against the backdrop, by hand and from the builder alike.
const BOX_AGAINST: Counts =
    Counts { b: 14, m: 1, v: 4, f: 0, vertices: 14, faces: 4, most_copies: 1, pieces: 1 };
/// The same for the box away from the backdrop from the builder: its smoothed cuts are
/// straight, so the graph is the box against the backdrop's.
const BOX_AWAY: Counts = BOX_AGAINST;
/// The box away from the backdrop by hand with jittered vertices: each cut's inner vertices
/// move along x by different amounts, so the cuts zigzag and their sides keep them.
const BOX_AWAY_JITTERED: Counts =
    Counts { b: 16, m: 1, v: 4, f: 0, vertices: 16, faces: 4, most_copies: 2, pieces: 1 };

fn arr(v: &Value) -> &Vec<Value> {
    v.as_array().expect("array")
}
fn nums(v: &Value) -> Vec<f64> {
    arr(v).iter().map(|x| x.as_f64().unwrap()).collect()
}
fn idx(v: &Value) -> Vec<usize> {
    arr(v).iter().map(|x| x.as_u64().unwrap() as usize).collect()
}
fn sub(a: &[f64], b: &[f64]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn close(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1.1e-3)
}
/// A position in mm as a key, to the 0.001 mm the file keeps.
fn key(p: &[f64]) -> (i64, i64) {
    ((p[0] * 1000.0).round() as i64, (p[1] * 1000.0).round() as i64)
}
/// A crease-pattern point (y up) back on the sheet (the SVG's frame, y down).
fn on_sheet(l: &Layout, p: &[f64]) -> [f64; 2] {
    [p[0], l.sheet.height_mm - p[1]]
}
/// A folded-form point (x, y up, z towards the viewer) back in the card frame (X, Y, Z).
fn in_card(p: &[f64]) -> [f64; 3] {
    [p[0], p[2], p[1]]
}
/// Twice the signed area of a ring (positive counter-clockwise with y up).
fn shoelace(ring: &[[f64; 2]]) -> f64 {
    (0..ring.len())
        .map(|c| {
            let (a, b) = (ring[c], ring[(c + 1) % ring.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

/// The FOLD text of `l` with a vertex at every lattice vertex on a face's outline.
fn lattice_text(l: &Layout, title: &str) -> String {
    write(&lattice_graph(l), title, None, None)
}

/// The kind of the layout edge between two layout faces beside one side.
fn kind_between(l: &Layout, a: usize, b: usize) -> EdgeKind {
    let (fa, fb) = (&l.faces[a], &l.faces[b]);
    if fa.col == fb.col {
        let (b, f) = if fa.row < fb.row { (fa, fb) } else { (fb, fa) };
        card::row_edge(b.q, f.q)
    } else {
        let (lf, r) = if fa.col < fb.col { (fa, fb) } else { (fb, fa) };
        card::column_edge(lf.q, r.q)
    }
}

/// Parses the FOLD text of `l` back and checks every invariant of the export.
fn check_fold(l: &Layout, text: &str, runs: Runs) -> Counts {
    let j: Value = serde_json::from_str(text).expect("valid JSON");
    assert_eq!(j["file_spec"].as_f64(), Some(1.2));
    assert_eq!(j["file_creator"], "popup");
    assert_eq!(j["file_classes"], serde_json::json!(["singleModel"]));
    assert_eq!(j["frame_classes"], serde_json::json!(["creasePattern"]));
    assert_eq!(
        j["frame_attributes"],
        serde_json::json!(["2D", "manifold", "orientable", "noCuts"])
    );
    assert_eq!(j["frame_unit"], "mm");
    let frames = arr(&j["file_frames"]);
    assert_eq!(frames.len(), 1);
    let folded = &frames[0];
    assert_eq!(folded["frame_classes"], serde_json::json!(["foldedForm"]));
    assert_eq!(folded["frame_parent"], 0);
    assert_eq!(folded["frame_inherit"], true);
    assert_eq!(
        folded["frame_attributes"],
        serde_json::json!(["3D", "manifold", "orientable", "noCuts"])
    );

    let p2: Vec<Vec<f64>> = arr(&j["vertices_coords"]).iter().map(nums).collect();
    let p3: Vec<Vec<f64>> = arr(&folded["vertices_coords"]).iter().map(nums).collect();
    let ev: Vec<Vec<usize>> = arr(&j["edges_vertices"]).iter().map(idx).collect();
    let ef: Vec<Vec<usize>> = arr(&j["edges_faces"]).iter().map(idx).collect();
    let ea: Vec<&str> = arr(&j["edges_assignment"]).iter().map(|a| a.as_str().unwrap()).collect();
    let fa = nums(&j["edges_foldAngle"]);
    let fv: Vec<Vec<usize>> = arr(&j["faces_vertices"]).iter().map(idx).collect();
    let (nv, ne, nf) = (p2.len(), ev.len(), fv.len());
    assert_eq!(p3.len(), nv);
    assert!(p2.iter().all(|p| p.len() == 2) && p3.iter().all(|p| p.len() == 3));
    assert!(ef.len() == ne && ea.len() == ne && fa.len() == ne);
    let mpc = l.sheet.mm_per_cell;
    // Each vertex on the sheet (y down, as the layout's `to_mm`) and in the card frame.
    let s2: Vec<[f64; 2]> = p2.iter().map(|p| on_sheet(l, p)).collect();
    let c3: Vec<[f64; 3]> = p3.iter().map(|p| in_card(p)).collect();

    // The layout's paper: each face's corners (patch and 3D point) by 2D position, each
    // face side by its 2D segment, and each patch's area.
    let present: Vec<usize> = (0..l.faces.len()).filter(|&k| l.faces[k].q != card::HOLE).collect();
    type Corners = Vec<(u32, [f64; 3])>;
    type Side = [(i64, i64); 2];
    let side = |a: &[f64], b: &[f64]| -> Side {
        let mut s = [key(a), key(b)];
        s.sort();
        s
    };
    let mut corners_at: HashMap<(i64, i64), Corners> = HashMap::new();
    let mut sides_at: HashMap<Side, Vec<usize>> = HashMap::new();
    // Unit sides from each lattice point: the other end, as a key and in mm.
    let mut sides_from: HashMap<(i64, i64), Vec<[f64; 2]>> = HashMap::new();
    let mut patch_area = vec![0.0; l.patches.len()];
    for &k in &present {
        let face = &l.faces[k];
        let c2: Vec<[f64; 2]> = face.corners.iter().map(|&c| l.sheet.to_mm(c)).collect();
        for c in 0..4 {
            corners_at
                .entry(key(&c2[c]))
                .or_default()
                .push((face.patch, face.corners3d[c].map(|x| x * mpc)));
            let (a, b) = (c2[c], c2[(c + 1) % 4]);
            let ks = sides_at.entry(side(&a, &b)).or_default();
            if ks.is_empty() {
                sides_from.entry(key(&a)).or_default().push(b);
                sides_from.entry(key(&b)).or_default().push(a);
            }
            ks.push(k);
        }
        patch_area[face.patch as usize] += shoelace(&c2).abs();
    }
    // The sides of faces cut out by an edit: the paper's edge there too.
    let mut hole_sides: HashSet<Side> = HashSet::new();
    for face in l.faces.iter().filter(|f| f.q == card::HOLE) {
        for c in 0..4 {
            let (a, b) = (l.sheet.to_mm(face.corners[c]), l.sheet.to_mm(face.corners[(c + 1) % 4]));
            hole_sides.insert(side(&a, &b));
        }
    }
    // The unit layout sides along edge e, from its first vertex to its second.
    let run_of = |e: usize| -> Vec<Side> {
        let (from, to) = (s2[ev[e][0]], s2[ev[e][1]]);
        let d = [to[0] - from[0], to[1] - from[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let (mut at, mut t_at, mut run) = (from, 0.0, Vec::new());
        while key(&at) != key(&to) {
            let next = sides_from
                .get(&key(&at))
                .into_iter()
                .flatten()
                .copied()
                .find(|p| {
                    let t = ((p[0] - from[0]) * d[0] + (p[1] - from[1]) * d[1]) / len2;
                    let off =
                        ((p[0] - from[0]) * d[1] - (p[1] - from[1]) * d[0]).abs() / len2.sqrt();
                    let len = len2.sqrt();
                    off < 2e-3 && (t - t_at) * len > 1e-3 && (t - 1.0) * len < 2e-3
                })
                .unwrap_or_else(|| {
                    panic!("edge {e} {} leaves the layout sides at {at:?} (to {to:?})", ea[e])
                });
            run.push(side(&at, &next));
            t_at = ((next[0] - from[0]) * d[0] + (next[1] - from[1]) * d[1]) / len2;
            at = next;
        }
        run
    };

    // Faces: each the paper of one patch, as a polygon whose vertices are corners of that
    // patch's layout faces (in 2D and in 3D), non-degenerate and counter-clockwise seen from
    // the front of the sheet (positive signed area, y up); together they cover each patch's
    // area exactly; folded normals on the pop-up side: up on horizontal patches, towards the
    // viewer on vertical ones.
    let mut used = vec![false; nv];
    let mut face_patch = vec![0u32; nf];
    let mut fold_area = vec![0.0; l.patches.len()];
    let mut fold_perimeter = vec![0.0; l.patches.len()];
    let mut normals = vec![[0.0; 3]; nf];
    for (k, vs) in fv.iter().enumerate() {
        assert!(vs.len() >= 3, "face {k} has {} vertices", vs.len());
        assert_eq!(vs.iter().collect::<HashSet<_>>().len(), vs.len(), "face {k} repeats a vertex");
        let mut patches: Option<HashSet<u32>> = None;
        for &v in vs {
            assert!(v < nv);
            used[v] = true;
            let here: HashSet<u32> = corners_at
                .get(&key(&s2[v]))
                .into_iter()
                .flatten()
                .filter(|(_, q3)| close(&c3[v], q3))
                .map(|(p, _)| *p)
                .collect();
            assert!(!here.is_empty(), "face {k}: vertex {v} is no corner of the layout");
            patches = Some(match patches {
                None => here,
                Some(s) => s.intersection(&here).copied().collect(),
            });
        }
        let patches = patches.unwrap_or_default();
        assert_eq!(patches.len(), 1, "face {k}: vertices of patches {patches:?}");
        let p = *patches.iter().next().unwrap();
        face_patch[k] = p;
        let ring: Vec<[f64; 2]> = vs.iter().map(|&v| [p2[v][0], p2[v][1]]).collect();
        let area = shoelace(&ring);
        assert!(area > 0.0, "face {k} clockwise or degenerate: area {area}");
        fold_area[p as usize] += area;
        fold_perimeter[p as usize] += (0..ring.len())
            .map(|c| {
                let (a, b) = (ring[c], ring[(c + 1) % ring.len()]);
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
            })
            .sum::<f64>();
        // Newell's normal of the folded face.
        let mut n = [0.0; 3];
        for c in 0..vs.len() {
            let (a, b) = (&p3[vs[c]], &p3[vs[(c + 1) % vs.len()]]);
            n[0] += (a[1] - b[1]) * (a[2] + b[2]);
            n[1] += (a[2] - b[2]) * (a[0] + b[0]);
            n[2] += (a[0] - b[0]) * (a[1] + b[1]);
        }
        let up = l.patches[p as usize].orientation == card::Orientation::Horizontal;
        let (along, across) = if up { (n[1], n[2]) } else { (n[2], n[1]) };
        assert!(along > 0.0 && across.abs() <= 1e-3 * along, "face {k} normal {n:?}");
        assert!(n[0].abs() <= 1e-3 * along, "face {k} normal {n:?}");
        normals[k] = n;
    }
    // Coordinates are rounded to 0.001 mm, which moves an area by at most that much times
    // the perimeter.
    for (p, (a, b)) in patch_area.iter().zip(&fold_area).enumerate() {
        assert!(
            (a - b).abs() <= 1e-3 * fold_perimeter[p] + 1e-9 * a,
            "patch {p}: {a} mm² of paper, {b} in FOLD faces"
        );
    }
    assert!(used.iter().all(|&u| u), "a vertex without faces");

    // Upright: the folded form stands on the ground (y = 0) against the backdrop (z = 0),
    // nothing below the ground or behind the backdrop; on the crease pattern the backdrop is
    // above the ground.
    let mut of_patch: Vec<HashSet<usize>> = vec![HashSet::new(); l.patches.len()];
    for (k, vs) in fv.iter().enumerate() {
        of_patch[face_patch[k] as usize].extend(vs.iter().copied());
    }
    // (A layout by hand with random depths and jitter may reach a little below.)
    if crate::verify::verify(l).ok {
        assert!(p3.iter().all(|p| p[1] >= 0.0 && p[2] >= 0.0), "below the ground or behind");
    }
    let (ground, backdrop) = (&of_patch[l.ground as usize], &of_patch[l.backdrop as usize]);
    let plane_of = |p: u32| (l.patches[p as usize].orientation, l.patches[p as usize].plane);
    // (Depths drawn at random may put no ground or backdrop there.)
    if plane_of(l.ground) == (card::Orientation::Horizontal, 0) {
        assert!(ground.iter().all(|&v| p3[v][1] == 0.0), "ground off y = 0");
    }
    if plane_of(l.backdrop) == (card::Orientation::Vertical, 0) {
        assert!(backdrop.iter().all(|&v| p3[v][2] == 0.0), "backdrop off z = 0");
    }
    let top = |vs: &HashSet<usize>| vs.iter().map(|&v| p2[v][1]).fold(f64::MIN, f64::max);
    let bottom = |vs: &HashSet<usize>| vs.iter().map(|&v| p2[v][1]).fold(f64::MAX, f64::min);
    assert!(top(backdrop) > top(ground) && bottom(backdrop) > bottom(ground), "upside down");

    // Edges: one per vertex pair, each face side an existing edge, each edge used by its
    // faces in the right direction.
    let mut by_pair: HashMap<(usize, usize), usize> = HashMap::new();
    for (e, uv) in ev.iter().enumerate() {
        assert_eq!(uv.len(), 2);
        assert_ne!(uv[0], uv[1]);
        let key = (uv[0].min(uv[1]), uv[0].max(uv[1]));
        assert!(by_pair.insert(key, e).is_none(), "two edges {key:?}");
    }
    let mut uses = vec![Vec::new(); ne];
    for (k, vs) in fv.iter().enumerate() {
        for c in 0..vs.len() {
            let (a, b) = (vs[c], vs[(c + 1) % vs.len()]);
            let e = by_pair[&(a.min(b), a.max(b))];
            uses[e].push((k, ev[e][0] == a));
        }
    }
    let mut counts = Counts { vertices: nv, faces: nf, ..Counts::default() };
    // FOLD edges along each unit side of the layout.
    let mut covered: HashMap<Side, Vec<usize>> = HashMap::new();
    for e in 0..ne {
        let (a, angle) = (ea[e], fa[e]);
        let mut want: Vec<usize> = uses[e].iter().map(|u| u.0).collect();
        // The face to the left of (u, v) comes first.
        want.sort_by_key(|&k| !uses[e].iter().any(|u| u.0 == k && u.1));
        assert_eq!(ef[e], want, "edge {e}");
        let forward = uses[e].iter().filter(|u| u.1).count();
        assert_eq!(forward, 1, "edge {e}: one face to the left of (u, v)");
        let expect_angle = match a {
            "M" => -90.0,
            "V" => 90.0,
            _ => 0.0,
        };
        assert_eq!(angle, expect_angle, "edge {e} {a}");
        match a {
            "B" => assert_eq!(uses[e].len(), 1, "edge {e} {a}"),
            "M" | "V" | "F" => assert_eq!(uses[e].len(), 2, "edge {e} {a}"),
            _ => panic!("assignment {a}"),
        }
        let run = run_of(e);
        if runs == Runs::Lattice {
            assert_eq!(run.len(), 1, "edge {e} spans {} lattice sides", run.len());
        }
        for s in &run {
            covered.entry(*s).or_default().push(e);
            // The layout faces along this side: one on the paper's edge, two elsewhere.
            let beside = &sides_at[s];
            match a {
                "B" if beside.len() == 1 => {
                    let (x0, y0, x1, y1) = card_rect_mm(l);
                    let on = |p: (i64, i64)| {
                        let p = [p.0 as f64 / 1000.0, p.1 as f64 / 1000.0];
                        [p[0] - x0, p[0] - x1, p[1] - y0, p[1] - y1].iter().any(|d| d.abs() < 1e-3)
                    };
                    assert!(
                        (on(s[0]) && on(s[1]) && (s[0].0 == s[1].0 || s[0].1 == s[1].1))
                            || hole_sides.contains(s),
                        "border edge {e} inside the card and not around a cut-out"
                    );
                }
                "B" => {
                    assert_eq!(beside.len(), 2, "edge {e}");
                    assert_eq!(kind_between(l, beside[0], beside[1]), EdgeKind::Cut, "edge {e}");
                }
                _ => {
                    assert_eq!(beside.len(), 2, "edge {e} {a}: layout faces {beside:?}");
                    let (left, right) = (
                        uses[e].iter().find(|u| u.1).unwrap().0,
                        uses[e].iter().find(|u| !u.1).unwrap().0,
                    );
                    // The layout face of the left FOLD face's patch is the one on the left.
                    let (kl, kr) = if l.faces[beside[0]].patch == face_patch[left] {
                        (beside[0], beside[1])
                    } else {
                        (beside[1], beside[0])
                    };
                    let (fl, fr) = (&l.faces[kl], &l.faces[kr]);
                    assert_eq!(fl.patch, face_patch[left], "edge {e}: left face");
                    assert_eq!(fr.patch, face_patch[right], "edge {e}: right face");
                    let (pl, pr) = (card::plane(fl.row, fl.q), card::plane(fr.row, fr.q));
                    if a == "F" {
                        assert_eq!(fl.patch, fr.patch, "flat edge {e} joins two patches");
                        assert_eq!(pl, pr, "flat edge {e} joins two planes");
                        continue;
                    }
                    assert_ne!(pl.0, pr.0, "fold {e} between parallel faces");
                    let (b, f) = if fl.row < fr.row { (fl, fr) } else { (fr, fl) };
                    let kind = if a == "M" { CreaseKind::Mountain } else { CreaseKind::Valley };
                    assert_eq!(card::row_edge(b.q, f.q), EdgeKind::Crease(kind));
                    // FOLD's meaning: at a valley the normals point into each other.
                    let n = normals[left];
                    let mid: Vec<f64> =
                        (0..3).map(|c| (p3[ev[e][0]][c] + p3[ev[e][1]][c]) / 2.0).collect();
                    // The middle of the layout face on the right, next to the fold, upright.
                    let centre: Vec<f64> = (0..3)
                        .map(|c| {
                            let c = [0, 2, 1][c];
                            fr.corners3d.iter().map(|p| p[c] * mpc).sum::<f64>() / 4.0
                        })
                        .collect();
                    let toward = dot(n, sub(&centre, &mid));
                    assert!(
                        if a == "V" { toward > 0.0 } else { toward < 0.0 },
                        "edge {e} {a}: {toward}"
                    );
                }
            }
        }
        match a {
            "B" => counts.b += 1,
            "M" => counts.m += 1,
            "V" => counts.v += 1,
            _ => counts.f += 1,
        }
    }
    // Every side of the paper is written once, but a cut's (once per side) and a flat join's
    // (once as `F` between quadrilaterals, else not at all, inside a polygon).
    for (s, beside) in &sides_at {
        let on = covered.get(s).map_or(&[][..], Vec::as_slice);
        let kind = (beside.len() == 2).then(|| kind_between(l, beside[0], beside[1]));
        match kind {
            None => assert_eq!(on.len(), 1, "paper's edge {s:?}"),
            Some(EdgeKind::Cut) => {
                assert_eq!(on.len(), 2, "cut {s:?}: one edge per side");
                let patch = |e: usize| face_patch[uses[e][0].0];
                assert_ne!(patch(on[0]), patch(on[1]), "cut {s:?} inside a patch");
                assert!(on.iter().all(|&e| ea[e] == "B"), "cut {s:?}");
            }
            Some(EdgeKind::Flat) => {
                assert!(on.len() <= 1 && on.iter().all(|&e| ea[e] == "F"), "flat join {s:?}");
            }
            Some(EdgeKind::Crease(k)) => {
                let want = if k == CreaseKind::Mountain { "M" } else { "V" };
                assert!(on.len() == 1 && ea[on[0]] == want, "crease {s:?}: {on:?}");
            }
        }
    }

    // No vertex inside an edge, but across a cut: the other side's vertices may lie along a
    // straight run of this side.
    for (e, uv) in ev.iter().enumerate() {
        let (a, b) = (&p2[uv[0]], &p2[uv[1]]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        assert!(len2 > 1e-6, "edge {e} has no length");
        for (v, p) in p2.iter().enumerate() {
            let t = ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2;
            let dist = ((p[0] - a[0]) * d[1] - (p[1] - a[1]) * d[0]).abs() / len2.sqrt();
            if dist < 1e-3 && t > 1e-3 && t < 1.0 - 1e-3 {
                let across_a_cut = ea[e] == "B" && !fv[uses[e][0].0].contains(&v);
                assert!(across_a_cut, "vertex {v} {p:?} inside edge {e} {}", ea[e]);
            }
        }
    }

    // Straight runs are one edge: no vertex joins exactly two collinear edges of one
    // assignment between the same faces.
    let mut at_vertex = vec![Vec::new(); nv];
    for (e, uv) in ev.iter().enumerate() {
        at_vertex[uv[0]].push(e);
        at_vertex[uv[1]].push(e);
    }
    let mut in_line = 0;
    for (v, edges) in at_vertex.iter().enumerate() {
        let [e1, e2] = edges[..] else { continue };
        let other = |e: usize| if ev[e][0] == v { ev[e][1] } else { ev[e][0] };
        // In whole micrometres, as written.
        let um = |v: usize| [0, 1].map(|c| (p2[v][c] * 1000.0).round() as i64);
        let (a, b, p) = (um(other(e1)), um(other(e2)), um(v));
        let (da, db) = ([a[0] - p[0], a[1] - p[1]], [b[0] - p[0], b[1] - p[1]]);
        let cross = da[0] * db[1] - da[1] * db[0];
        let between = da[0] * db[0] + da[1] * db[1] < 0;
        let faces = |e: usize| uses[e].iter().map(|u| u.0).collect::<HashSet<_>>();
        if cross == 0 && between && ea[e1] == ea[e2] && faces(e1) == faces(e2) {
            in_line += 1;
        }
    }
    if runs == Runs::Straight {
        assert_eq!(in_line, 0, "vertices in line on a straight run");
    }

    // FOLD vertices at each lattice vertex: one per class of faces joined around it. For a
    // vertex with four faces that is max(1, cuts); on the border 1 + cuts; at a corner 1.
    // Straight runs drop the in-line ones.
    let dims = l.dims;
    let (nx, m0, m1) = (dims.nx, dims.m_min(), dims.m_end());
    // FOLD vertices are found at their lattice vertex by position (vertices move within
    // disjoint safe zones, so positions tell lattice vertices apart).
    let mut lattice_of: HashMap<(i64, i64), (usize, i32)> = HashMap::new();
    for &k in &present {
        let face = &l.faces[k];
        let (i, m) = (face.col as usize, face.row);
        for (c, at) in [(i, m), (i + 1, m), (i + 1, m + 1), (i, m + 1)].into_iter().enumerate() {
            lattice_of.insert(key(&l.sheet.to_mm(face.corners[c])), at);
        }
    }
    let mut at: HashMap<(usize, i32), HashSet<usize>> = HashMap::new();
    for (v, p) in s2.iter().enumerate() {
        let lv =
            lattice_of.get(&key(p)).unwrap_or_else(|| panic!("vertex {v} at no lattice vertex"));
        at.entry(*lv).or_default().insert(v);
    }
    let q = |i: usize, m: i32| l.face(i, m).q;
    for i in 0..=nx {
        for m in m0..=m1 {
            // The faces around the vertex with paper, joined across the edges through it
            // that are not cuts: one FOLD vertex per class.
            let around: Vec<Option<(usize, i32)>> =
                [(i.wrapping_sub(1), m - 1), (i, m - 1), (i.wrapping_sub(1), m), (i, m)]
                    .into_iter()
                    .map(|(ii, mm)| {
                        (ii < nx && mm >= m0 && mm < m1 && q(ii, mm) != card::HOLE)
                            .then_some((ii, mm))
                    })
                    .collect();
            let mut class = [0usize, 1, 2, 3];
            // Pairs around the vertex: left–right behind and in front, back–front on each side.
            for (x, y, row) in [(0, 1, false), (2, 3, false), (0, 2, true), (1, 3, true)] {
                let (Some(fa), Some(fb)) = (around[x], around[y]) else { continue };
                let kind = if row {
                    card::row_edge(q(fa.0, fa.1), q(fb.0, fb.1))
                } else {
                    card::column_edge(q(fa.0, fa.1), q(fb.0, fb.1))
                };
                if kind != EdgeKind::Cut {
                    let (cx, cy) = (class[x], class[y]);
                    for c in class.iter_mut() {
                        if *c == cy {
                            *c = cx;
                        }
                    }
                }
            }
            let classes = (0..4)
                .filter(|&k| around[k].is_some())
                .map(|k| class[k])
                .collect::<HashSet<_>>()
                .len();
            let inner = around.iter().flatten().count();
            // Inside a patch (four faces, four flat joins) a vertex may be left out, when
            // its patch is written as one polygon.
            let flat = |k: EdgeKind| k == EdgeKind::Flat;
            let interior = inner == 4
                && i > 0
                && [m - 1, m].iter().all(|&mm| flat(card::column_edge(q(i - 1, mm), q(i, mm))))
                && [i - 1, i].iter().all(|&ii| flat(card::row_edge(q(ii, m - 1), q(ii, m))));
            let copies = at.get(&(i, m)).map_or(0, HashSet::len);
            match runs {
                Runs::Lattice if copies == 0 => {
                    // (inside a cut-out there is no paper at all)
                    assert!(
                        interior || classes == 0,
                        "lattice vertex ({i}, {m}) has no FOLD vertex"
                    );
                }
                Runs::Lattice => assert_eq!(copies, classes, "lattice vertex ({i}, {m})"),
                Runs::Straight => assert!(copies <= classes, "lattice vertex ({i}, {m})"),
            }
            counts.most_copies = counts.most_copies.max(copies);
            if let Some(copies) = at.get(&(i, m)) {
                let first = &p2[*copies.iter().next().unwrap()];
                assert!(copies.iter().all(|&v| close(&p2[v], first)), "copies of ({i}, {m}) apart");
            }
        }
    }
    assert_eq!(at.values().map(HashSet::len).sum::<usize>(), nv);

    // Euler: V − E + F = 2·components − boundary loops (a planar surface with boundary).
    let mut faces_uf = UnionFind::new(nf);
    for u in uses.iter().filter(|u| u.len() == 2) {
        faces_uf.union(u[0].0, u[1].0);
    }
    let components = (0..nf).filter(|&k| faces_uf.find(k) == k).count();
    let mut degree = vec![0; nv];
    let mut loops_uf = UnionFind::new(nv);
    for e in (0..ne).filter(|&e| uses[e].len() == 1) {
        degree[ev[e][0]] += 1;
        degree[ev[e][1]] += 1;
        loops_uf.union(ev[e][0], ev[e][1]);
    }
    assert!(degree.iter().all(|&d| d == 0 || d == 2), "boundary not a set of loops");
    let loops = (0..nv).filter(|&v| degree[v] > 0 && loops_uf.find(v) == v).count();
    assert_eq!(nv as i64 - ne as i64 + nf as i64, 2 * components as i64 - loops as i64);
    counts.pieces = components;
    counts
}

/// Checks both graphs of `l`: with a vertex at every lattice vertex on an outline, and as
/// written, straight runs merged; returns the counts of each.
fn check_both(l: &Layout, title: &str) -> (Counts, Counts) {
    let lattice = check_fold(l, &lattice_text(l, title), Runs::Lattice);
    let straight = check_fold(l, &fold_file(l, title), Runs::Straight);
    assert!(straight.vertices <= lattice.vertices);
    assert_eq!((straight.faces, straight.pieces), (lattice.faces, lattice.pieces));
    (lattice, straight)
}

#[test]
fn fold_of_a_flat_card() {
    // Backdrop and ground, 4 × 6 faces. On the lattice: 20 border edges, 4 valleys along the
    // central fold, 23 vertices (the border's 20 and 3 on the fold). Straight: the four
    // corners and the fold's two ends, the fold one valley, the border six edges.
    let l = layout_of(&flat_depths(4, 3, 3), false);
    let (lattice, straight) = check_both(&l, "flat");
    let one =
        |b, v, vertices| Counts { b, m: 0, v, f: 0, vertices, faces: 2, most_copies: 1, pieces: 1 };
    assert_eq!(lattice, one(20, 4, 23));
    assert_eq!(straight, one(6, 1, 6));
}

#[test]
fn fold_is_upright() {
    // The flat card, 4 cells wide, 3 deep and 3 high: the crease pattern is the sheet seen
    // from the front with y up (backdrop on top), the folded form stands on y = 0 against
    // z = 0, and the valley between them keeps its sign.
    let l = layout_of(&flat_depths(4, 3, 3), false);
    let j: Value = serde_json::from_str(&fold_file(&l, "flat")).unwrap();
    let p2: Vec<Vec<f64>> = arr(&j["vertices_coords"]).iter().map(nums).collect();
    let p3: Vec<Vec<f64>> = arr(&j["file_frames"][0]["vertices_coords"]).iter().map(nums).collect();
    let (k, h) = (l.sheet.mm_per_cell, l.sheet.height_mm);
    let (x0, y0, x1, y1) = card_rect_mm(&l);
    let want2 = [
        [x0, h - y0],
        [x1, h - y0],
        [x0, h - y1],
        [x1, h - y1],
        [x0, h - (y0 + 3.0 * k)],
        [x1, h - (y0 + 3.0 * k)],
    ];
    let want3 = [
        [0.0, 3.0 * k, 0.0],
        [4.0 * k, 3.0 * k, 0.0],
        [0.0, 0.0, 3.0 * k],
        [4.0 * k, 0.0, 3.0 * k],
        [0.0, 0.0, 0.0],
        [4.0 * k, 0.0, 0.0],
    ];
    let sorted = |v: &mut Vec<Vec<f64>>| v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let (mut got2, mut got3) = (p2.clone(), p3.clone());
    let mut want2: Vec<Vec<f64>> = want2.iter().map(|p| p.map(round3).to_vec()).collect();
    let mut want3: Vec<Vec<f64>> = want3.iter().map(|p| p.map(round3).to_vec()).collect();
    for v in [&mut got2, &mut got3, &mut want2, &mut want3] {
        sorted(v);
    }
    assert!(got2.iter().zip(&want2).all(|(a, b)| close(a, b)), "{got2:?} vs {want2:?}");
    assert!(got3.iter().zip(&want3).all(|(a, b)| close(a, b)), "{got3:?} vs {want3:?}");
    // The one valley is the central fold: on the x axis folded, at the backdrop's foot flat.
    let ea: Vec<&str> = arr(&j["edges_assignment"]).iter().map(|a| a.as_str().unwrap()).collect();
    let ev: Vec<Vec<usize>> = arr(&j["edges_vertices"]).iter().map(idx).collect();
    let valley = ea.iter().position(|&a| a == "V").unwrap();
    assert_eq!(j["edges_foldAngle"][valley], 90.0);
    for &v in &ev[valley] {
        assert!(p3[v][1] == 0.0 && p3[v][2] == 0.0, "{:?}", p3[v]);
        assert!((p2[v][1] - round3(h - (y0 + 3.0 * k))).abs() < 1e-9);
    }
}

#[test]
fn fold_of_a_box_against_the_backdrop() {
    // 4 × 6 faces in four patches (backdrop, ground, the box's top and front), each one
    // polygon. Side cuts at x = 1 and x = 3 in rows −2..0, each side one straight border
    // edge; the cuts split (x, −1) and (x, 0) on each side. Mountains: the box's top front;
    // valleys: the central fold on each side of the box, the top's back and the front's foot.
    let l = layout_of(&box_against(), false);
    let (lattice, straight) = check_both(&l, "box");
    assert_eq!(straight, BOX_AGAINST);
    // On the lattice: the 20 border edges and both sides of the 6 unit cuts; unit creases.
    assert_eq!(lattice.b, 20 + 2 * l.cuts.len());
    assert_eq!((lattice.m, lattice.v), (l.mountains.len(), l.valleys.len()));
    // The sides of a cut separate in 3D: at (1, −1) the backdrop and the box's top. Written,
    // the backdrop's vertex there is in line on the straight cut and goes.
    let at = |text: &str| {
        let j: Value = serde_json::from_str(text).unwrap();
        let p2: Vec<Vec<f64>> = arr(&j["vertices_coords"]).iter().map(nums).collect();
        let p3: Vec<Vec<f64>> =
            arr(&j["file_frames"][0]["vertices_coords"]).iter().map(nums).collect();
        let here = l.sheet.to_mm(l.face(0, -2).corners[FR]);
        let here = [here[0], l.sheet.height_mm - here[1]];
        (0..p2.len()).filter(|&v| close(&p2[v], &here)).map(|v| p3[v].clone()).collect::<Vec<_>>()
    };
    let mpc = l.sheet.mm_per_cell;
    // Upright: (x, height, depth).
    let (backdrop, top) = ([mpc, mpc, 0.0], [mpc, 2.0 * mpc, mpc]);
    let copies = at(&lattice_text(&l, "box"));
    assert_eq!(copies.len(), 2, "two vertices at (1, −1)");
    assert!(
        copies.iter().any(|p| close(p, &backdrop)) && copies.iter().any(|p| close(p, &top)),
        "{copies:?}"
    );
    let copies = at(&fold_file(&l, "box"));
    assert!(copies.len() == 1 && close(&copies[0], &top), "{copies:?}");
}

#[test]
fn fold_of_a_box_away_from_the_backdrop() {
    // 5 × 7 faces, four patches. Side cuts at x = 1 and x = 4 in rows −1..1, splitting (x, 0)
    // and (x, 1) on each side. Mountains: the top's front; valleys: the top's back, the
    // front's foot and the central fold on each side of the box. Refined (jittered)
    // vertices: the cuts are no longer straight, so their sides keep their vertices.
    let l = layout_of(&box_away(), true);
    let (_, straight) = check_both(&l, "box away");
    assert_eq!(straight, BOX_AWAY_JITTERED);
}

#[test]
fn fold_of_layouts_from_the_real_builder() {
    // Merged folds and chained, smoothed cuts: the graph is the same as by hand (the box away
    // from the backdrop by hand has jittered, zigzag cuts).
    let l = built(&box_against());
    assert_eq!(check_both(&l, "box").1, BOX_AGAINST);
    let l = built(&box_away());
    assert_eq!(check_both(&l, "box away").1, BOX_AWAY);
    for seed in 0..8 {
        check_both(&built(&random_depths(seed)), "random");
    }
    // A whole card: the sample temple, with smoothed cuts and a cut-out window.
    let mut opts = crate::Options { resolution: 48, ..Default::default() };
    let card =
        crate::pipeline::generate_mesh(&crate::sample::temple(), &opts, &mut |_, _| {}).unwrap();
    let (lattice, c) = check_both(&card.layout, "temple");
    assert!(c.faces < card.layout.faces.len() / 10 && c.m > 0, "{c:?}");
    assert!(c.vertices < lattice.vertices && c.b < lattice.b, "{lattice:?} {c:?}");
    opts.edits.cutouts.push(vec![[95.0, 60.0], [115.0, 60.0], [115.0, 75.0], [95.0, 75.0]]);
    let card = crate::pipeline::generate_mesh(&crate::sample::temple(), &opts, &mut |_, _| {})
        .expect("the window is accepted");
    assert!(card.layout.faces.iter().any(|f| f.q == card::HOLE));
    check_both(&card.layout, "temple with a window");
}

#[test]
fn fold_text_is_written_into_one_allocation_of_about_its_size() {
    for (k, l) in
        [built(&box_against()), built(&box_away()), built(&random_depths(3))].iter().enumerate()
    {
        let title = "a \"quoted\" title";
        let (text, want) = (fold_file(l, title), fold_len(&graph(l), title));
        assert!(
            want >= text.len() && want - text.len() < 1200,
            "layout {k}: {} bytes, {want} reserved",
            text.len()
        );
    }
}

#[test]
fn fold_invariants_hold_for_any_depths() {
    let (mut most, mut polygons, mut quads) = (0, 0, 0);
    for seed in 0..24 {
        let l = layout_of(&random_depths(seed), seed % 2 == 1);
        let (_, c) = check_both(&l, "random");
        most = most.max(c.most_copies);
        // Patches with holes (or touching themselves) are written face by face.
        if c.faces > l.patches.len() {
            quads += 1;
        }
        if c.faces < l.faces.len() {
            polygons += 1;
        }
    }
    assert_eq!(most, 4, "some vertex where four cuts meet");
    assert!(
        polygons == 24,
        "{polygons} layouts with merged patches, {quads} with a patch face by face"
    );
}

#[test]
fn fold_of_a_card_with_a_cut_out_window() {
    // A hole in the backdrop: its patch has an inner boundary, so it is written face by
    // face (with flat joins), and the window's sides are border edges.
    let mut d = flat_depths(6, 4, 4);
    d.set(2, -2, card::HOLE);
    let l = built(&d);
    let (lattice, c) = check_both(&l, "window");
    assert!(c.faces > l.patches.len() && c.f > 0, "{c:?}");
    assert_eq!(lattice.b, 2 * (6 + 8) + 4, "{lattice:?}");
}

#[test]
fn fold_of_a_patch_inside_another() {
    // One backdrop face raised into a patch of its own, cut free on all four sides: the
    // backdrop around it has a hole and is written face by face; the island is a polygon.
    let mut d = flat_depths(6, 4, 4);
    d.set(2, -2, 5);
    let l = layout_of(&d, true);
    let (_, c) = check_both(&l, "island");
    assert_eq!(l.patches.len(), 3);
    assert!(c.faces > l.patches.len() && c.faces < l.faces.len() && c.f > 0, "{c:?}");
}

#[test]
fn fold_title_is_json_escaped_and_bad_layouts_do_not_panic() {
    let mut l = layout_of(&box_against(), false);
    let j: Value = serde_json::from_str(&fold_file(&l, "a \"b\"\n\\c")).unwrap();
    assert_eq!(j["file_title"], "a \"b\"\n\\c");
    l.faces.pop();
    let j: Value = serde_json::from_str(&fold_file(&l, "broken")).unwrap();
    assert_eq!(arr(&j["faces_vertices"]).len(), 0);
    let _ = svg(&l, SvgStyle::Print, "broken");
}

/// The simulator's FOLD file (`fold_file_simulator`): every face a counter-clockwise
/// triangle with positive area, the paper of the polygon file; every edge between the faces
/// `edges_faces` names, the first on its left; the folds and cuts of the polygon file, and
/// one `F` diagonal per layout face.
#[test]
fn fold_for_the_simulator_is_triangles_of_the_same_paper() {
    let mut layouts = vec![built(&box_against()), built(&box_away())];
    layouts.extend((0..6).map(|seed| layout_of(&random_depths(seed), seed % 2 == 1)));
    let mut d = flat_depths(6, 4, 4);
    d.set(2, -2, card::HOLE);
    layouts.push(built(&d));
    for (k, l) in layouts.iter().enumerate() {
        let j: Value = serde_json::from_str(&fold_file_simulator(l, "t", None)).unwrap();
        let p: Vec<Vec<f64>> = arr(&j["vertices_coords"]).iter().map(nums).collect();
        let fv: Vec<Vec<usize>> = arr(&j["faces_vertices"]).iter().map(idx).collect();
        let ev: Vec<Vec<usize>> = arr(&j["edges_vertices"]).iter().map(idx).collect();
        let ef: Vec<Vec<usize>> = arr(&j["edges_faces"]).iter().map(idx).collect();
        let ea: Vec<&str> =
            arr(&j["edges_assignment"]).iter().map(|a| a.as_str().unwrap()).collect();
        let present = l.faces.iter().filter(|f| f.q != card::HOLE).count();
        assert_eq!(fv.len(), 2 * present, "layout {k}");
        let mut area = 0.0;
        for f in &fv {
            assert_eq!(f.len(), 3);
            let a = shoelace(&f.iter().map(|&v| [p[v][0], p[v][1]]).collect::<Vec<_>>());
            assert!(a > 0.0, "layout {k}: a triangle of area {a}");
            area += a;
        }
        // The polygon file's paper.
        let jp: Value = serde_json::from_str(&fold_file(l, "t")).unwrap();
        let pp: Vec<Vec<f64>> = arr(&jp["vertices_coords"]).iter().map(nums).collect();
        let want: f64 = arr(&jp["faces_vertices"])
            .iter()
            .map(|f| shoelace(&idx(f).iter().map(|&v| [pp[v][0], pp[v][1]]).collect::<Vec<_>>()))
            .sum();
        assert!((area - want).abs() < 1e-6 * want.max(1.0), "layout {k}: {area} against {want}");
        // Each edge a side of its faces: u → v in the first, v → u in the second.
        let runs =
            |f: &[usize], u: usize, v: usize| (0..3).any(|i| f[i] == u && f[(i + 1) % 3] == v);
        let mut sides = 0;
        for (e, uv) in ev.iter().enumerate() {
            let (u, v) = (uv[0], uv[1]);
            assert!(runs(&fv[ef[e][0]], u, v), "layout {k}: edge {e} not on its first face's left");
            if let Some(&g) = ef[e].get(1) {
                assert!(runs(&fv[g], v, u), "layout {k}: edge {e}");
            }
            sides += ef[e].len();
        }
        assert_eq!(sides, 3 * fv.len(), "layout {k}: every side of every triangle an edge");
        let count = |s: &str, a: &[&str]| a.iter().filter(|&&x| x == s).count();
        let pa: Vec<&str> =
            arr(&jp["edges_assignment"]).iter().map(|a| a.as_str().unwrap()).collect();
        let lattice = |s: &str| {
            let g = lattice_graph(l);
            g.assignment.iter().filter(|&&a| a == s.as_bytes()[0]).count()
        };
        // Folds and the paper's edge lattice segment by lattice segment, as on the lattice.
        for s in ["M", "V", "B"] {
            assert_eq!(count(s, &ea), lattice(s), "layout {k}: {s}");
            assert!(count(s, &pa) <= count(s, &ea));
        }
        assert!(count("F", &ea) >= present, "layout {k}");
    }
}
