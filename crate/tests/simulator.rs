//! Origami Simulator (amandaghassaei/OrigamiSimulator) reads Popup's FOLD files: a
//! re-implementation of its import of a FOLD file (`js/importer.js` → `pattern.setFoldData`
//! → `processFold`) and of what its dynamic solver needs of the triangles it makes, run on
//! the simulator FOLD files (`export::fold_file_simulator`) of the shared models and the
//! sample buildings at N = 64 and 128 (DESIGN §6, "Origami Simulator").
//!
//! The import, as `js/pattern.js` has it: 2D `vertices_coords` (x, y) become (x, 0, y) and
//! the file counts as 2D; `splitCuts` and `removeRedundantVertices` run only when some edge
//! is `C` (`FOLD.filter.cutEdges`); there is no vertex merge (`collapseNearbyVertices` is on
//! the SVG path only); `triangulatePolys` keeps triangles, splits a quadrilateral along its
//! shorter diagonal (corners 1–3 when strictly shorter, else 0–2) and ear-cuts every larger
//! face with mapbox earcut on (x, z), adding an `F` edge for each new side;
//! `getFacesAndVerticesForEdges` makes a crease of each `M`, `V` or `F` edge that two
//! triangles share (the first two that list both its ends).
//!
//! What the solver needs (`js/dynamic/dynamicSolver.js`, the shaders in `index.html`):
//! * no triangle of zero area: `normalCalc` is `normalize(cross(b − a, c − a))`, NaN for a
//!   zero cross product, and the NaN spreads through the creases to every vertex in a step;
//! * every crease's moment arm h (the distance of each triangle's third vertex from the
//!   crease, `Crease.getLengthTo`) long enough for the explicit integration to be stable.
//!   `positionCalc` pushes a vertex by `angForce / momentArm`, with `angForce` = k θ and
//!   k = 0.7 L (`creaseStiffness` = `panelStiffness` = 0.7 × the crease length L,
//!   `Crease.getK`): a node stiffness of k / h². Unit masses (`Node.getSimMass`); the time
//!   step is `calcDt` = 0.9 / (2π ω), ω the largest beam frequency √(20 / ℓ) over the edges'
//!   lengths ℓ (`axialStiffness` = 20, `Beam.getK`). Stable (ω dt < 2) needs
//!   √(0.7 L) / h < 2 / dt, i.e. **h > dt √(0.7 L) / 2**. A sliver (three nearly in-line
//!   points) has a moment arm of micrometres over a crease of centimetres and fails it.
#![cfg(not(target_arch = "wasm32"))]

use popup::pipeline::{generate, generate_mesh, Card};
use popup::{export, sample, verify};
use serde_json::Value;

mod common;
use common::{opts, shared, MODELS};

/// A FOLD file as Origami Simulator has it after `processFold`.
struct Imported {
    coords: Vec<[f64; 2]>,
    edges: Vec<[usize; 2]>,
    assignment: Vec<String>,
    triangles: Vec<[usize; 3]>,
    /// (edge, the two triangles) of each crease.
    creases: Vec<(usize, [usize; 2])>,
}

fn ids(v: &Value) -> Vec<usize> {
    v.as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as usize).collect()
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// `processFold` of Origami Simulator on FOLD text (see the module documentation).
fn import(text: &str) -> Imported {
    let j: Value = serde_json::from_str(text).unwrap();
    let coords: Vec<[f64; 2]> = j["vertices_coords"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let p = p.as_array().unwrap();
            assert_eq!(p.len(), 2, "a 2D crease pattern (its `is2d`)");
            [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()]
        })
        .collect();
    let mut edges: Vec<[usize; 2]> = j["edges_vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let e = ids(e);
            [e[0], e[1]]
        })
        .collect();
    let mut assignment: Vec<String> = j["edges_assignment"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap().to_string())
        .collect();
    // `processFold`: `splitCuts` (and the removal of in-line vertices after it) run only
    // for `C` edges; these files write each side of a cut as `B`, so neither runs.
    assert!(assignment.iter().all(|a| a != "C"), "a C edge: its splitCuts would run");
    let faces: Vec<Vec<usize>> = j["faces_vertices"].as_array().unwrap().iter().map(ids).collect();

    // `triangulatePolys`.
    let mut triangles = Vec::new();
    let add_f = |edges: &mut Vec<[usize; 2]>, assignment: &mut Vec<String>, e: [usize; 2]| {
        edges.push(e);
        assignment.push("F".into());
    };
    for face in &faces {
        match face.len() {
            3 => triangles.push([face[0], face[1], face[2]]),
            4 => {
                let c = |k: usize| coords[face[k]];
                if dist2(c(1), c(3)) < dist2(c(0), c(2)) {
                    add_f(&mut edges, &mut assignment, [face[1], face[3]]);
                    triangles.push([face[0], face[1], face[3]]);
                    triangles.push([face[1], face[2], face[3]]);
                } else {
                    add_f(&mut edges, &mut assignment, [face[0], face[2]]);
                    triangles.push([face[0], face[1], face[2]]);
                    triangles.push([face[0], face[2], face[3]]);
                }
            }
            _ => {
                let flat: Vec<f64> = face.iter().flat_map(|&v| coords[v]).collect();
                let t = earcutr::earcut(&flat, &[], 2).unwrap_or_default();
                // Its sides already edges of the file: those with both ends in the face.
                let mut known: std::collections::HashSet<(usize, usize)> = edges
                    .iter()
                    .filter(|e| face.contains(&e[0]) && face.contains(&e[1]))
                    .map(|e| (e[0].min(e[1]), e[0].max(e[1])))
                    .collect();
                for k in t.chunks(3) {
                    let tri = [face[k[0]], face[k[1]], face[k[2]]];
                    for (a, b) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
                        if known.insert((a.min(b), a.max(b))) {
                            add_f(&mut edges, &mut assignment, [a, b]);
                        }
                    }
                    triangles.push(tri);
                }
            }
        }
    }

    // `getFacesAndVerticesForEdges`: the first two triangles listing both ends.
    let mut at: Vec<Vec<usize>> = vec![Vec::new(); coords.len()];
    for (t, tri) in triangles.iter().enumerate() {
        for &v in tri {
            at[v].push(t);
        }
    }
    let mut creases = Vec::new();
    for (e, &[u, v]) in edges.iter().enumerate() {
        if !matches!(assignment[e].as_str(), "M" | "V" | "F") {
            continue;
        }
        let two: Vec<usize> =
            at[u].iter().copied().filter(|&t| triangles[t].contains(&v)).take(2).collect();
        if two.len() == 2 {
            creases.push((e, [two[0], two[1]]));
        }
    }
    Imported { coords, edges, assignment, triangles, creases }
}

/// What the solver would choke on (see the module documentation).
#[derive(Debug, Default, PartialEq)]
struct Problems {
    /// Triangles with a zero cross product in f32 (NaN normals).
    zero_area: usize,
    /// Triangles with a moment arm under the stability bound of a crease along one side.
    slivers: usize,
    /// Vertices in no triangle.
    loose: usize,
    /// Folds (`M`, `V`) that two triangles do not share: no crease, the fold not simulated.
    lost_folds: usize,
}

struct Report {
    problems: Problems,
    triangles: usize,
    /// Smallest angle of any triangle, degrees.
    min_angle: f64,
    /// Smallest moment arm over its bound.
    worst_arm: f64,
}

fn check(m: &Imported) -> Report {
    let p = |v: usize| m.coords[v];
    let mut problems = Problems::default();
    // `calcDt`: 0.9 / (2π √(20 / ℓ_min)).
    let l_min = m.edges.iter().map(|e| dist2(p(e[0]), p(e[1])).sqrt()).fold(f64::MAX, f64::min);
    let dt = 0.9 / (2.0 * std::f64::consts::PI * (20.0 / l_min).sqrt());
    let mut min_angle = f64::MAX;
    for tri in &m.triangles {
        let q = tri.map(|v| p(v).map(|c| c as f32));
        let cross =
            (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[1][1] - q[0][1]) * (q[2][0] - q[0][0]);
        if cross == 0.0 {
            problems.zero_area += 1;
        }
        let c = tri.map(p);
        for k in 0..3 {
            let (a, b, o) = (c[k], c[(k + 1) % 3], c[(k + 2) % 3]);
            let (u, w) = ([b[0] - a[0], b[1] - a[1]], [o[0] - a[0], o[1] - a[1]]);
            let cos = (u[0] * w[0] + u[1] * w[1]) / (dist2(a, b) * dist2(a, o)).sqrt();
            min_angle = min_angle.min(cos.clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    let mut worst_arm = f64::MAX;
    let mut bad = vec![false; m.triangles.len()];
    for &(e, two) in &m.creases {
        let [u, v] = m.edges[e];
        let l = dist2(p(u), p(v)).sqrt();
        let bound = dt * (0.7 * l).sqrt() / 2.0;
        for t in two {
            let o = m.triangles[t].iter().copied().find(|&x| x != u && x != v).unwrap();
            let (a, b, c) = (p(u), p(v), p(o));
            let area2 = ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs();
            let h = area2 / l;
            worst_arm = worst_arm.min(h / bound);
            bad[t] |= h <= bound;
        }
    }
    problems.slivers = bad.iter().filter(|&&b| b).count();
    let mut used = vec![false; m.coords.len()];
    m.triangles.iter().flatten().for_each(|&v| used[v] = true);
    problems.loose = used.iter().filter(|&&u| !u).count();
    let creased: std::collections::HashSet<usize> = m.creases.iter().map(|c| c.0).collect();
    problems.lost_folds = (0..m.edges.len())
        .filter(|e| matches!(m.assignment[*e].as_str(), "M" | "V") && !creased.contains(e))
        .count();
    Report { problems, triangles: m.triangles.len(), min_angle, worst_arm }
}

fn verified(c: Card) -> Card {
    let r = verify::verify(&c.layout);
    assert!(r.ok, "verifier: {:?}", r.problems);
    c
}

/// The cards: the shared models and the sample buildings, at N = 64 and 128.
fn cards() -> Vec<(String, Card)> {
    let mut out = Vec::new();
    for n in [64, 128] {
        for name in MODELS {
            out.push((
                format!("{name} N={n}"),
                verified(generate(&[shared(name)], &opts(n)).unwrap()),
            ));
        }
        let mut meshes = vec![("temple".to_string(), sample::temple())];
        for name in sample::HARD_BUILDINGS {
            meshes.push((name.to_string(), sample::hard_building(name).unwrap()));
        }
        for (name, mesh) in meshes {
            let c = generate_mesh(&mesh, &opts(n), &mut |_, _| {}).unwrap();
            out.push((format!("sample:{name} N={n}"), verified(c)));
        }
    }
    out
}

/// The simulator FOLD files import as triangles the solver can step: none of zero area,
/// every crease's moment arm over the stability bound, every vertex in a triangle, every
/// fold a crease between two triangles. The polygon FOLD files (`export::fold_file`, what
/// `--fold` writes without `--style simulator`) fail it: counted and printed here, and at
/// least one of them must fail, so the check is seen to catch what the issue measured.
#[test]
fn simulator_fold_files_import_without_slivers() {
    let mut polygon_failures = 0;
    for (name, c) in cards() {
        let before = check(&import(&export::fold_file(&c.layout, "t")));
        let after =
            check(&import(&export::fold_file_simulator(&c.layout, "t", Some(&c.placement))));
        eprintln!(
            "{name}: polygons {:?} ({} triangles, min angle {:.3}°, arm/bound {:.3}); \
             simulator {} triangles, min angle {:.2}°, arm/bound {:.1}",
            before.problems,
            before.triangles,
            before.min_angle,
            before.worst_arm,
            after.triangles,
            after.min_angle,
            after.worst_arm
        );
        polygon_failures += (before.problems != Problems::default()) as usize;
        assert_eq!(after.problems, Problems::default(), "{name}");
        assert!(after.min_angle > 0.0 && after.worst_arm > 1.0, "{name}");
    }
    assert!(polygon_failures > 0, "the polygon files all pass: the check catches nothing");
}

/// The check itself: a pentagon's vertex 1 µm out of the line through its neighbours makes an
/// ear-cut sliver under the bound (10 mm off, none); a square as two triangles passes; a
/// fold that only one triangle has is lost; a vertex in no face is loose.
#[test]
fn the_check_finds_slivers_and_loose_vertices() {
    let fold = |coords: &str, faces: &str, edges: &str, assign: &str| {
        format!(
            r#"{{"vertices_coords":{coords},"faces_vertices":{faces},"edges_vertices":{edges},"edges_assignment":{assign}}}"#
        )
    };
    let (edges, assign) = ("[[0,1],[1,2],[2,3],[3,4],[4,0]]", r#"["B","B","B","B","B"]"#);
    let pentagon = |y: &str| {
        let coords = format!("[[0,0],[50,{y}],[100,0],[100,100],[0,100]]");
        check(&import(&fold(&coords, "[[0,1,2,3,4]]", edges, assign))).problems
    };
    assert_eq!(pentagon("-0.001"), Problems { slivers: 1, ..Problems::default() });
    assert_eq!(pentagon("10"), Problems::default());
    let square = fold(
        "[[0,0],[100,0],[100,100],[0,100]]",
        "[[0,1,2],[0,2,3]]",
        "[[0,1],[1,2],[2,3],[3,0],[0,2]]",
        r#"["B","B","B","B","V"]"#,
    );
    let r = check(&import(&square));
    assert_eq!(r.problems, Problems::default());
    assert!((r.min_angle - 45.0).abs() < 1e-9);
    // The fold lost when only one triangle has it.
    let one =
        fold("[[0,0],[100,0],[100,100]]", "[[0,1,2]]", "[[0,1],[1,2],[2,0]]", r#"["M","B","B"]"#);
    assert_eq!(check(&import(&one)).problems, Problems { lost_folds: 1, ..Problems::default() });
    let stray = fold(
        "[[0,0],[100,0],[100,100],[5,5]]",
        "[[0,1,2]]",
        "[[0,1],[1,2],[2,0]]",
        r#"["B","B","B"]"#,
    );
    assert_eq!(check(&import(&stray)).problems, Problems { loose: 1, ..Problems::default() });
}
