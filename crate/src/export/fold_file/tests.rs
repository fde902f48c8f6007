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
    c: usize,
    vertices: usize,
    faces: usize,
    /// The most FOLD vertices at one lattice vertex.
    most_copies: usize,
    /// Connected pieces of paper.
    pieces: usize,
}

/// The FOLD graph of the box against the backdrop, by hand and from the builder alike.
const BOX_AGAINST: Counts =
    Counts { b: 20, m: 2, v: 6, f: 0, c: 12, vertices: 35, faces: 4, most_copies: 2, pieces: 1 };
/// The same for the box away from the backdrop.
const BOX_AWAY: Counts =
    Counts { b: 24, m: 3, v: 8, f: 0, c: 12, vertices: 42, faces: 4, most_copies: 2, pieces: 1 };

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

fn a_is_border(a: &str) -> bool {
    a == "B"
}

/// Parses the FOLD text of `l` back and checks every invariant of the export.
fn check_fold(l: &Layout, text: &str) -> Counts {
    let j: Value = serde_json::from_str(text).expect("valid JSON");
    assert_eq!(j["file_spec"].as_f64(), Some(1.2));
    assert_eq!(j["file_creator"], "popup");
    assert_eq!(j["file_classes"], serde_json::json!(["singleModel"]));
    assert_eq!(j["frame_classes"], serde_json::json!(["creasePattern"]));
    assert_eq!(j["frame_attributes"][0], "2D");
    assert_eq!(j["frame_unit"], "mm");
    let frames = arr(&j["file_frames"]);
    assert_eq!(frames.len(), 1);
    let folded = &frames[0];
    assert_eq!(folded["frame_classes"], serde_json::json!(["foldedForm"]));
    assert_eq!(folded["frame_parent"], 0);
    assert_eq!(folded["frame_inherit"], true);
    assert_eq!(folded["frame_attributes"][0], "3D");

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
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1.1e-3);
    let key = |p: &[f64]| ((p[0] * 1000.0).round() as i64, (p[1] * 1000.0).round() as i64);
    let shoelace = |ring: &[[f64; 2]]| -> f64 {
        (0..ring.len())
            .map(|c| {
                let (a, b) = (ring[c], ring[(c + 1) % ring.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            / 2.0
    };
    // The layout's paper: each face's corners (patch and 3D point) by 2D position, each
    // face side by its 2D segment, and each patch's area.
    let present: Vec<usize> = (0..l.faces.len()).filter(|&k| l.faces[k].q != card::HOLE).collect();
    type Corners = Vec<(u32, [f64; 3])>;
    let mut corners_at: HashMap<(i64, i64), Corners> = HashMap::new();
    let mut sides_at: HashMap<[(i64, i64); 2], Vec<usize>> = HashMap::new();
    let mut patch_area = vec![0.0; l.patches.len()];
    for &k in &present {
        let face = &l.faces[k];
        let c2: Vec<[f64; 2]> = face.corners.iter().map(|&c| l.sheet.to_mm(c)).collect();
        for c in 0..4 {
            corners_at
                .entry(key(&c2[c]))
                .or_default()
                .push((face.patch, face.corners3d[c].map(|x| x * mpc)));
            let mut seg = [key(&c2[c]), key(&c2[(c + 1) % 4])];
            seg.sort();
            sides_at.entry(seg).or_default().push(k);
        }
        patch_area[face.patch as usize] += shoelace(&c2);
    }
    // The sides of faces cut out by an edit: the paper's edge there too.
    let mut hole_sides: HashSet<[(i64, i64); 2]> = HashSet::new();
    for face in l.faces.iter().filter(|f| f.q == card::HOLE) {
        for c in 0..4 {
            let mut seg = [
                key(&l.sheet.to_mm(face.corners[c])),
                key(&l.sheet.to_mm(face.corners[(c + 1) % 4])),
            ];
            seg.sort();
            hole_sides.insert(seg);
        }
    }
    let layout_faces_of = |e: usize| -> Vec<usize> {
        let mut seg = [key(&p2[ev[e][0]]), key(&p2[ev[e][1]])];
        seg.sort();
        sides_at.get(&seg).cloned().unwrap_or_default()
    };

    // Faces: each the paper of one patch, as a polygon whose vertices are corners of that
    // patch's layout faces (in 2D and in 3D), counter-clockwise (positive signed area)
    // in these coordinates read as FOLD reads them, x right and y up; together they cover
    // each patch's area exactly; folded normals on the pop-up side.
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
                .get(&key(&p2[v]))
                .into_iter()
                .flatten()
                .filter(|(_, q3)| close(&p3[v], q3))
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
        assert!(area > 0.0, "face {k} clockwise");
        fold_area[p as usize] += area;
        fold_perimeter[p as usize] += (0..ring.len())
            .map(|c| {
                let (a, b) = (ring[c], ring[(c + 1) % ring.len()]);
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
            })
            .sum::<f64>();
        // Newell's normal of the folded face, toward the viewer along (0, 1, 1).
        let mut n = [0.0; 3];
        for c in 0..vs.len() {
            let (a, b) = (&p3[vs[c]], &p3[vs[(c + 1) % vs.len()]]);
            n[0] += (a[1] - b[1]) * (a[2] + b[2]);
            n[1] += (a[2] - b[2]) * (a[0] + b[0]);
            n[2] += (a[0] - b[0]) * (a[1] + b[1]);
        }
        assert!(dot(n, [0.0, 1.0, 1.0]) > 0.0, "face {k} normal {n:?}");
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
    for e in 0..ne {
        // The layout faces along this edge: one on the border, two elsewhere.
        let beside = layout_faces_of(e);
        assert_eq!(
            beside.len(),
            if a_is_border(ea[e]) { 1 } else { 2 },
            "edge {e} {}: layout faces {beside:?}",
            ea[e]
        );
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
            "B" | "C" => assert_eq!(uses[e].len(), 1, "edge {e} {a}"),
            "M" | "V" | "F" => assert_eq!(uses[e].len(), 2, "edge {e} {a}"),
            _ => panic!("assignment {a}"),
        }
        match a {
            "B" => {
                counts.b += 1;
                let (x0, y0, x1, y1) = card_rect_mm(l);
                let on = |p: &[f64]| {
                    [p[0] - x0, p[0] - x1, p[1] - y0, p[1] - y1].iter().any(|d| d.abs() < 1e-3)
                };
                let mut seg = [key(&p2[ev[e][0]]), key(&p2[ev[e][1]])];
                seg.sort();
                assert!(
                    (on(&p2[ev[e][0]]) && on(&p2[ev[e][1]])) || hole_sides.contains(&seg),
                    "border edge {e} inside the card and not around a cut-out"
                );
            }
            "C" => {
                counts.c += 1;
                // The other side of the cut: the same segment, another edge, not joined.
                let twin = (0..ne).find(|&o| {
                    o != e && ea[o] == "C" && {
                        let (a0, a1, b0, b1) =
                            (&p2[ev[e][0]], &p2[ev[e][1]], &p2[ev[o][0]], &p2[ev[o][1]]);
                        (close(a0, b0) && close(a1, b1)) || (close(a0, b1) && close(a1, b0))
                    }
                });
                let o = twin.unwrap_or_else(|| panic!("cut edge {e} has no other side"));
                assert_ne!(
                    face_patch[uses[e][0].0], face_patch[uses[o][0].0],
                    "cut {e} inside a patch"
                );
                let (fa_, fb) = (&l.faces[beside[0]], &l.faces[beside[1]]);
                let kind = if fa_.col == fb.col {
                    let (b, f) = if fa_.row < fb.row { (fa_, fb) } else { (fb, fa_) };
                    card::row_edge(b.q, f.q)
                } else {
                    let (lf, r) = if fa_.col < fb.col { (fa_, fb) } else { (fb, fa_) };
                    card::column_edge(lf.q, r.q)
                };
                assert_eq!(kind, EdgeKind::Cut);
            }
            _ => {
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
                    counts.f += 1;
                    assert_eq!(fl.patch, fr.patch, "flat edge {e} joins two patches");
                    assert_eq!(pl, pr, "flat edge {e} joins two planes");
                } else {
                    assert_ne!(pl.0, pr.0, "fold {e} between parallel faces");
                    let (b, f) = if fl.row < fr.row { (fl, fr) } else { (fr, fl) };
                    let kind = if a == "M" { CreaseKind::Mountain } else { CreaseKind::Valley };
                    assert_eq!(card::row_edge(b.q, f.q), EdgeKind::Crease(kind));
                    if a == "M" {
                        counts.m += 1
                    } else {
                        counts.v += 1
                    }
                    // FOLD's meaning: at a valley the normals point into each other.
                    let n = normals[left];
                    let mid: Vec<f64> =
                        (0..3).map(|c| (p3[ev[e][0]][c] + p3[ev[e][1]][c]) / 2.0).collect();
                    // The middle of the layout face on the right, next to the fold.
                    let centre: Vec<f64> = (0..3)
                        .map(|c| fr.corners3d.iter().map(|p| p[c] * mpc).sum::<f64>() / 4.0)
                        .collect();
                    let side = dot(n, sub(&centre, &mid));
                    assert!(if a == "V" { side > 0.0 } else { side < 0.0 }, "edge {e} {a}: {side}");
                }
            }
        }
    }

    // No vertex inside another edge.
    for (e, uv) in ev.iter().enumerate() {
        let (a, b) = (&p2[uv[0]], &p2[uv[1]]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        assert!(len2 > 1e-6, "edge {e} has no length");
        for p in &p2 {
            let t = ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2;
            let dist = ((p[0] - a[0]) * d[1] - (p[1] - a[1]) * d[0]).abs() / len2.sqrt();
            assert!(!(dist < 1e-3 && t > 1e-3 && t < 1.0 - 1e-3), "vertex {p:?} inside edge {e}");
        }
    }

    // FOLD vertices at each lattice vertex: one per class of faces joined around it. For a
    // vertex with four faces that is max(1, cuts); on the border 1 + cuts; at a corner 1.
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
    for (v, p) in p2.iter().enumerate() {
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
            let Some(copies) = at.get(&(i, m)) else {
                // (inside a cut-out there is no paper at all)
                assert!(interior || classes == 0, "lattice vertex ({i}, {m}) has no FOLD vertex");
                continue;
            };
            assert_eq!(copies.len(), classes, "lattice vertex ({i}, {m})");
            counts.most_copies = counts.most_copies.max(classes);
            let first = &p2[*copies.iter().next().unwrap()];
            assert!(copies.iter().all(|&v| close(&p2[v], first)), "copies of ({i}, {m}) apart");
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
    let cuts = j["frame_attributes"][3].as_str().unwrap();
    assert_eq!(cuts, if counts.c > 0 { "cuts" } else { "noCuts" });
    counts
}

#[test]
fn fold_of_a_flat_card() {
    let l = layout_of(&flat_depths(4, 3, 3), false);
    let c = check_fold(&l, &fold_file(&l, "flat"));
    assert_eq!(
        c,
        Counts { b: 20, m: 0, v: 4, f: 0, c: 0, vertices: 23, faces: 2, most_copies: 1, pieces: 1 }
    );
}

#[test]
fn fold_of_a_box_against_the_backdrop() {
    // 4 × 6 faces on 5 × 7 lattice vertices, in four patches (backdrop, ground, the box's
    // top and front), each one polygon. Side cuts at x = 1 and x = 3 in rows −2..0 (3
    // each, 12 C edges); 4 split vertices (s = −1, 0 on each side). Mountains: the box's
    // top front (2); valleys: the central fold beside the box (2), the top's back and the
    // front's foot (4). The 4 lattice vertices inside the backdrop and ground are left out.
    let l = layout_of(&box_against(), false);
    let text = fold_file(&l, "box");
    let c = check_fold(&l, &text);
    assert_eq!(c, BOX_AGAINST);
    assert_eq!((c.m, c.v, c.c), (l.mountains.len(), l.valleys.len(), 2 * l.cuts.len()));
    // The sides of a cut separate in 3D: at (1, −1) the backdrop and the box's top.
    let j: Value = serde_json::from_str(&text).unwrap();
    let p2: Vec<Vec<f64>> = arr(&j["vertices_coords"]).iter().map(nums).collect();
    let p3: Vec<Vec<f64>> = arr(&j["file_frames"][0]["vertices_coords"]).iter().map(nums).collect();
    let here = l.sheet.to_mm(l.face(0, -2).corners[FR]);
    let copies: Vec<&Vec<f64>> =
        (0..p2.len()).filter(|&v| close3(&p2[v], &here)).map(|v| &p3[v]).collect();
    let mpc = l.sheet.mm_per_cell;
    assert_eq!(copies.len(), 2, "two vertices at (1, −1)");
    let (backdrop, top) = ([mpc, 0.0, mpc], [mpc, mpc, 2.0 * mpc]);
    assert!(
        copies.iter().any(|p| close3(p, &backdrop)) && copies.iter().any(|p| close3(p, &top)),
        "{copies:?}"
    );
}

fn close3(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1.1e-3)
}

#[test]
fn fold_of_a_box_away_from_the_backdrop() {
    // 5 × 7 faces on 6 × 8 lattice vertices (24 border edges), four patches. Side cuts at
    // x = 1 and x = 4 in rows −1..1 (6 cuts, 12 C edges), splitting (x, 0) and (x, 1) on
    // each side. Mountains: the top's front (3); valleys: the top's back (3), the front's
    // foot (3) and the central fold beside the box (2). Refined (jittered) vertices.
    let l = layout_of(&box_away(), true);
    let c = check_fold(&l, &fold_file(&l, "box away"));
    assert_eq!(c, BOX_AWAY);
}

#[test]
fn fold_of_layouts_from_the_real_builder() {
    // Merged folds and chained, smoothed cuts: the graph is the same as by hand.
    let l = built(&box_against());
    let c = check_fold(&l, &fold_file(&l, "box"));
    assert_eq!(c, BOX_AGAINST);
    let l = built(&box_away());
    let c = check_fold(&l, &fold_file(&l, "box away"));
    assert_eq!(c, BOX_AWAY);
    for seed in 0..8 {
        let l = built(&random_depths(seed));
        check_fold(&l, &fold_file(&l, "random"));
    }
    // A whole card: the sample temple, with smoothed cuts and a cut-out window.
    let mut opts = crate::Options { resolution: 48, ..Default::default() };
    let card =
        crate::pipeline::generate_mesh(&crate::sample::temple(), &opts, &mut |_, _| {}).unwrap();
    let c = check_fold(&card.layout, &fold_file(&card.layout, "temple"));
    assert!(c.faces < card.layout.faces.len() / 10 && c.m > 0 && c.c > 0, "{c:?}");
    opts.edits.cutouts.push(vec![[95.0, 60.0], [115.0, 60.0], [115.0, 75.0], [95.0, 75.0]]);
    let card = crate::pipeline::generate_mesh(&crate::sample::temple(), &opts, &mut |_, _| {})
        .expect("the window is accepted");
    assert!(card.layout.faces.iter().any(|f| f.q == card::HOLE));
    check_fold(&card.layout, &fold_file(&card.layout, "temple with a window"));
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
        let c = check_fold(&l, &fold_file(&l, "random"));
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
    let c = check_fold(&l, &fold_file(&l, "window"));
    assert!(c.faces > l.patches.len() && c.f > 0, "{c:?}");
    assert_eq!(c.b, 2 * (6 + 8) + 4, "{c:?}");
}

#[test]
fn fold_of_a_patch_inside_another() {
    // One backdrop face raised into a patch of its own, cut free on all four sides: the
    // backdrop around it has a hole and is written face by face; the island is a polygon.
    let mut d = flat_depths(6, 4, 4);
    d.set(2, -2, 5);
    let l = layout_of(&d, true);
    let c = check_fold(&l, &fold_file(&l, "island"));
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
