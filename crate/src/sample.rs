//! Procedural models: the built-in sample the page opens on, and scenes for tests.
//! Coordinates are glTF's: Y up, the front facing +Z, metres.

use crate::import::Mesh;

/// Appends an axis-aligned box [lo, hi] (12 triangles, outward-facing, counter-clockwise).
pub fn push_box(mesh: &mut Mesh, lo: [f32; 3], hi: [f32; 3]) {
    let c = |x: bool, y: bool, z: bool| {
        [
            if x { hi[0] } else { lo[0] },
            if y { hi[1] } else { lo[1] },
            if z { hi[2] } else { lo[2] },
        ]
    };
    // Each face as four corners counter-clockwise seen from outside.
    let quads = [
        [c(false, false, true), c(true, false, true), c(true, true, true), c(false, true, true)], // +Z
        [
            c(true, false, false),
            c(false, false, false),
            c(false, true, false),
            c(true, true, false),
        ], // −Z
        [c(true, false, true), c(true, false, false), c(true, true, false), c(true, true, true)], // +X
        [
            c(false, false, false),
            c(false, false, true),
            c(false, true, true),
            c(false, true, false),
        ], // −X
        [c(false, true, true), c(true, true, true), c(true, true, false), c(false, true, false)], // +Y
        [
            c(false, false, false),
            c(true, false, false),
            c(true, false, true),
            c(false, false, true),
        ], // −Y
    ];
    for q in quads {
        mesh.triangles.push([q[0], q[1], q[2]]);
        mesh.triangles.push([q[0], q[2], q[3]]);
    }
}

/// A mesh of boxes, each given as (lo, hi).
pub fn boxes(list: &[([f32; 3], [f32; 3])]) -> Mesh {
    let mut m = Mesh::default();
    for &(lo, hi) in list {
        push_box(&mut m, lo, hi);
    }
    m
}

/// The built-in sample: a small classical temple on a stepped plinth — a cella with a
/// stepped roof, and a free-standing colonnade with capitals in front of it. Everything
/// stands on what is below it and nothing overhangs towards the viewer, so the card can keep
/// it (an entablature over the gaps between columns would be an overhang, paper Fig. 8).
pub fn temple() -> Mesh {
    let mut m = Mesh::default();
    let (w, d) = (1.6f32, 1.0f32);
    // Three steps of the plinth, each set back.
    for s in 0..3 {
        let inset = 0.06 * s as f32;
        let y0 = 0.05 * s as f32;
        push_box(
            &mut m,
            [-w / 2.0 + inset, y0, -d / 2.0],
            [w / 2.0 - inset, y0 + 0.05, d / 2.0 - inset],
        );
    }
    let top = 0.15;
    // The cella and its entablature.
    push_box(&mut m, [-0.6, top, -0.5], [0.6, top + 0.6, 0.0]);
    push_box(&mut m, [-0.66, top + 0.6, -0.5], [0.66, top + 0.7, 0.04]);
    // Stepped roof, receding towards the back.
    for s in 0..4 {
        let inset = 0.13 * s as f32;
        let y0 = top + 0.7 + 0.06 * s as f32;
        push_box(
            &mut m,
            [-0.62 + inset, y0, -0.5],
            [0.62 - inset, y0 + 0.06, 0.0 - 0.07 * s as f32],
        );
    }
    // Six columns in front of the cella, each with a plinth block and a capital.
    for c in 0..6 {
        let x = -0.575 + c as f32 * 0.23;
        push_box(&mut m, [x - 0.06, top, 0.16], [x + 0.06, top + 0.04, 0.28]);
        push_box(&mut m, [x - 0.04, top, 0.18], [x + 0.04, top + 0.5, 0.26]);
        push_box(&mut m, [x - 0.06, top + 0.5, 0.16], [x + 0.06, top + 0.55, 0.28]);
    }
    m
}

/// Appends a parametric surface: `f(u, v)` for u, v in [0, 1] on a `nu` × `nv` grid of quads.
pub fn push_surface(mesh: &mut Mesh, nu: usize, nv: usize, f: impl Fn(f32, f32) -> [f32; 3]) {
    let p = |a: usize, b: usize| f(a as f32 / nu as f32, b as f32 / nv as f32);
    for a in 0..nu {
        for b in 0..nv {
            let (p00, p10, p11, p01) = (p(a, b), p(a + 1, b), p(a + 1, b + 1), p(a, b + 1));
            mesh.triangles.push([p00, p10, p11]);
            mesh.triangles.push([p00, p11, p01]);
        }
    }
}

/// A sphere of radius r around c (glTF frame), as a latitude–longitude mesh.
pub fn sphere(c: [f32; 3], r: f32, segments: usize) -> Mesh {
    let mut m = Mesh::default();
    let tau = std::f32::consts::TAU;
    push_surface(&mut m, segments * 2, segments, |u, v| {
        let (th, ph) = (u * tau, v * std::f32::consts::PI);
        [c[0] + r * ph.sin() * th.cos(), c[1] + r * ph.cos(), c[2] + r * ph.sin() * th.sin()]
    });
    m
}

/// Half a torus standing on the ground, its hole facing the viewer (paper Fig. 14b): major
/// radius `big`, tube radius `small`.
pub fn half_torus(big: f32, small: f32, segments: usize) -> Mesh {
    let mut m = Mesh::default();
    let (pi, tau) = (std::f32::consts::PI, std::f32::consts::TAU);
    push_surface(&mut m, segments, segments, |u, v| {
        let (a, b) = (u * pi, v * tau);
        let rr = big + small * b.cos();
        [rr * a.cos(), rr * a.sin(), small * b.sin()]
    });
    m
}

/// A dense organic blob standing on the ground: a sphere with lobes and bumps, about
/// `triangles` triangles (for benchmarks: smooth, curved, and nothing like a building).
pub fn organic(triangles: usize) -> Mesh {
    let nv = ((triangles as f64 / 4.0).sqrt().round() as usize).max(4);
    let mut m = Mesh::default();
    let (pi, tau) = (std::f32::consts::PI, std::f32::consts::TAU);
    push_surface(&mut m, 2 * nv, nv, |u, v| {
        let (th, ph) = (u * tau, v * pi);
        let r = 0.5
            + 0.12 * (3.0 * th).sin() * (2.0 * ph).sin()
            + 0.05 * (7.0 * th + 1.0).cos() * (5.0 * ph).sin()
            + 0.02 * (17.0 * th).sin() * (13.0 * ph).cos();
        [r * ph.sin() * th.cos(), 0.6 + 0.6 * r * ph.cos(), r * ph.sin() * th.sin()]
    });
    m
}

/// Appends a prism: the convex polygon `poly` (counter-clockwise in the (a, b) plane) swept
/// along the third axis from `t0` to `t1`. `axes` names which file axes a, b and t are
/// (0 = X, 1 = Y, 2 = Z), a right-handed order such as (0, 1, 2) or (2, 1, 0)… either order
/// works: faces are emitted both ways round where the orientation cannot be told, which the
/// voxelizer ignores anyway (it marks touched cells).
pub fn push_prism(mesh: &mut Mesh, poly: &[[f32; 2]], axes: [usize; 3], t0: f32, t1: f32) {
    let p = |ab: [f32; 2], t: f32| {
        let mut v = [0.0f32; 3];
        v[axes[0]] = ab[0];
        v[axes[1]] = ab[1];
        v[axes[2]] = t;
        v
    };
    let n = poly.len();
    for k in 1..n - 1 {
        mesh.triangles.push([p(poly[0], t1), p(poly[k], t1), p(poly[k + 1], t1)]);
        mesh.triangles.push([p(poly[0], t0), p(poly[k + 1], t0), p(poly[k], t0)]);
    }
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        mesh.triangles.push([p(a, t0), p(b, t0), p(b, t1)]);
        mesh.triangles.push([p(a, t0), p(b, t1), p(a, t1)]);
    }
}

/// The buildings that the method finds hard, made to test it (issue: architecture that stays
/// recognisable). glTF frame: Y up, the front facing +Z, about a metre across. `name` is one
/// of [`HARD_BUILDINGS`].
pub fn hard_building(name: &str) -> Option<Mesh> {
    Some(match name {
        "colonnade" => colonnade(6),
        "bridge" => arched_bridge(3),
        "house" => eaves_house(),
        "stair" => full_stair(6),
        "pyramid" => stepped_pyramid(5),
        "house-z" => z_up(&eaves_house()),
        _ => return None,
    })
}

/// The names [`hard_building`] knows.
pub const HARD_BUILDINGS: [&str; 6] =
    ["colonnade", "bridge", "house", "stair", "pyramid", "house-z"];

/// A temple front: `k` columns under an entablature and a pediment, in front of a cella,
/// on a stylobate. The entablature spans the gaps between the columns: an overhang.
pub fn colonnade(k: usize) -> Mesh {
    let mut m = Mesh::default();
    let (w, d) = (1.4f32, 1.0f32);
    push_box(&mut m, [0.0, 0.0, 0.0], [w, 0.06, d]);
    // The cella, set back behind a deep portico.
    push_box(&mut m, [0.15, 0.06, 0.0], [w - 0.15, 0.68, 0.5]);
    // Columns along the front.
    let cw = 0.08;
    for c in 0..k {
        let x = 0.08 + (w - 0.16 - cw) * c as f32 / (k - 1) as f32;
        push_box(&mut m, [x, 0.06, 0.84], [x + cw, 0.68, 0.84 + cw]);
    }
    // Entablature over the columns and the portico, and a pediment above it.
    push_box(&mut m, [0.04, 0.68, 0.0], [w - 0.04, 0.78, 0.95]);
    push_prism(&mut m, &[[0.04, 0.78], [w - 0.04, 0.78], [w / 2.0, 0.98]], [0, 1, 2], 0.0, 0.95);
    m
}

/// A bridge of `k` round arches on piers, its deck on top, standing on the ground.
pub fn arched_bridge(k: usize) -> Mesh {
    let mut m = Mesh::default();
    let span = 0.5f32;
    let pier = 0.1f32;
    let w = k as f32 * span + (k + 1) as f32 * pier;
    let (z0, z1) = (0.0f32, 0.25f32);
    let (spring, deck) = (0.12f32, 0.42f32);
    // Deck and parapet.
    push_box(&mut m, [0.0, deck, z0], [w, deck + 0.06, z1]);
    push_box(&mut m, [0.0, deck + 0.06, z1 - 0.03], [w, deck + 0.12, z1]);
    for a in 0..=k {
        let x = a as f32 * (span + pier);
        push_box(&mut m, [x, 0.0, z0], [x + pier, deck, z1]);
    }
    // Each arch as thin slices of spandrel above a semicircle.
    let r = span / 2.0;
    let slices = 16;
    for a in 0..k {
        let x0 = pier + a as f32 * (span + pier);
        for s in 0..slices {
            let (u0, u1) = (s as f32 / slices as f32, (s + 1) as f32 / slices as f32);
            let xa = x0 + u0 * span;
            let xb = x0 + u1 * span;
            let xm = (xa + xb) / 2.0 - (x0 + r);
            let y = spring + (r * r - xm * xm).max(0.0).sqrt();
            push_box(&mut m, [xa, y.min(deck), z0], [xb, deck, z1]);
        }
    }
    m
}

/// A house with eaves on all sides and a gabled roof across its whole width (the ridge runs
/// along X), a chimney and a door step.
pub fn eaves_house() -> Mesh {
    let mut m = Mesh::default();
    let (w, d, h) = (1.2f32, 0.7f32, 0.5f32);
    push_box(&mut m, [0.0, 0.0, 0.0], [w, h, d]);
    // The roof overhangs the walls by 0.1 on every side; the ridge at the middle of the depth.
    let o = 0.1;
    push_prism(&mut m, &[[d + o, h], [d / 2.0, h + 0.32], [-o, h]], [2, 1, 0], -o, w + o);
    push_box(&mut m, [0.85, h, 0.15], [0.97, h + 0.42, 0.27]);
    push_box(&mut m, [0.5, 0.0, d], [0.7, 0.04, d + 0.08]);
    m
}

/// A stair of `k` steps across the whole width, rising towards the back.
pub fn full_stair(k: usize) -> Mesh {
    let mut m = Mesh::default();
    let (w, d, h) = (1.0f32, 1.0f32, 0.8f32);
    for s in 0..k {
        let y = h * (s + 1) as f32 / k as f32;
        let z = d * (k - s) as f32 / k as f32;
        push_box(&mut m, [0.0, 0.0, 0.0], [w, y, z]);
    }
    m
}

/// A stepped pyramid of `k` tiers with a shrine on top, free-standing (it does not touch the
/// backdrop's plane but at its rearmost point).
pub fn stepped_pyramid(k: usize) -> Mesh {
    let mut m = Mesh::default();
    let base = 1.0f32;
    let th = 0.11f32;
    for t in 0..k {
        let inset = 0.09 * t as f32;
        push_box(
            &mut m,
            [inset, th * t as f32, inset],
            [base - inset, th * (t + 1) as f32, base - inset],
        );
    }
    let top = th * k as f32;
    let i = 0.09 * k as f32 + 0.05;
    push_box(&mut m, [i, top, i], [base - i, top + 0.14, base - i]);
    m
}

/// The benchmark's models beyond the shared GLBs (`popup-bench`, `sample:NAME` on the command
/// line): `deep`, a building whose grid is as deep as it is wide ([`deep_building`]), and
/// `wedge`, the worst case of the path programme ([`wedge`]).
pub fn bench_model(name: &str) -> Option<Mesh> {
    Some(match name {
        "deep" => deep_building(),
        "wedge" => wedge(),
        _ => return None,
    })
}

/// The names [`bench_model`] knows.
pub const BENCH_MODELS: [&str; 2] = ["deep", "wedge"];

/// A deep building: a square footprint (1 × 1) with walls the full depth on both sides and
/// at the back, four storeys behind a front of piers and lintels with window openings (the
/// floors seen through them), a parapet, and a stepped roof house set back on the flat roof.
/// About 0.95 high, so at N = 128 the grid is about 133 × 130 × 123 cells: long runs in
/// most columns, front to back and bottom to top.
pub fn deep_building() -> Mesh {
    let mut m = Mesh::default();
    let (w, d, h) = (1.0f32, 1.0f32, 0.78f32);
    let t = 0.05f32;
    // Side walls the full depth, the back wall, and the roof slab.
    push_box(&mut m, [0.0, 0.0, 0.0], [t, h, d]);
    push_box(&mut m, [w - t, 0.0, 0.0], [w, h, d]);
    push_box(&mut m, [0.0, 0.0, 0.0], [w, h, t]);
    push_box(&mut m, [0.0, h - 0.04, 0.0], [w, h, d]);
    // Floors inside, seen through the windows, and an inner wall halfway back.
    let storeys = 4;
    let sh = h / storeys as f32;
    for s in 0..storeys {
        push_box(&mut m, [t, s as f32 * sh, t], [w - t, s as f32 * sh + 0.02, d - t]);
    }
    push_box(&mut m, [t, 0.0, 0.45], [w - t, h, 0.5]);
    // The front: a band under each storey's windows, piers between them.
    let windows = 5;
    let pier = 0.07f32;
    let ww = (w - 2.0 * t - (windows + 1) as f32 * pier) / windows as f32;
    for s in 0..storeys {
        let y0 = s as f32 * sh;
        push_box(&mut m, [0.0, y0, d - t], [w, y0 + 0.07, d]);
        push_box(&mut m, [0.0, y0 + sh - 0.04, d - t], [w, y0 + sh, d]);
        for p in 0..=windows {
            let x = t + p as f32 * (pier + ww);
            push_box(&mut m, [x, y0, d - t], [x + pier, y0 + sh, d]);
        }
    }
    // Parapet and a roof house in two steps, set back.
    push_box(&mut m, [0.0, h, d - 0.03], [w, h + 0.05, d]);
    push_box(&mut m, [0.2, h, 0.1], [0.8, h + 0.1, 0.7]);
    push_box(&mut m, [0.35, h + 0.1, 0.15], [0.65, h + 0.17, 0.5]);
    m
}

/// A wedge across the whole width: a ramp from the ground at the front up to the top of the
/// backdrop, so every column of the card is one long run whose levels change at every row —
/// the worst case of the path programme (O(rows × levels) per run, DESIGN §3.4).
pub fn wedge() -> Mesh {
    let mut m = Mesh::default();
    push_prism(&mut m, &[[0.0, 0.0], [1.0, 0.0], [0.0, 0.8]], [2, 1, 0], 0.0, 1.0);
    m
}

/// The same model written Z-up, facing −Y (as exporters without the Y-up conversion do):
/// file (x, y, z) ↦ (x, −z, y).
pub fn z_up(mesh: &Mesh) -> Mesh {
    Mesh {
        triangles: mesh.triangles.iter().map(|t| t.map(|p| [p[0], -p[2], p[1]])).collect(),
        surface: mesh.surface.clone(),
        warnings: mesh.warnings.clone(),
    }
}

/// A mesh as a binary glTF (GLB): indexed triangle lists, positions only, vertices shared
/// by exact position; one primitive per material when the mesh's surface has materials (their
/// base colour factors are written; textures and vertex colours are not). For writing the
/// procedural models to files (`popup --write-glb`).
pub fn glb(mesh: &Mesh) -> Vec<u8> {
    use crate::import::surface::NO_MATERIAL;
    let mut at = std::collections::HashMap::new();
    let mut verts: Vec<[f32; 3]> = Vec::new();
    // Triangles grouped by material, in the order the materials first appear.
    let mut groups: Vec<(u32, Vec<u32>)> = Vec::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let mat = mesh.surface.material.get(t).copied().unwrap_or(NO_MATERIAL);
        let g = match groups.iter().position(|g| g.0 == mat) {
            Some(g) => g,
            None => {
                groups.push((mat, Vec::new()));
                groups.len() - 1
            }
        };
        for p in tri {
            let key = p.map(f32::to_bits);
            let id = *at.entry(key).or_insert_with(|| {
                verts.push(*p);
                verts.len() as u32 - 1
            });
            groups[g].1.push(id);
        }
    }
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for v in &verts {
        for a in 0..3 {
            lo[a] = lo[a].min(v[a]);
            hi[a] = hi[a].max(v[a]);
        }
    }
    let mut bin: Vec<u8> = Vec::with_capacity(verts.len() * 12);
    verts.iter().flatten().for_each(|c| bin.extend_from_slice(&c.to_le_bytes()));
    let mut views =
        vec![serde_json::json!({"buffer": 0, "byteOffset": 0, "byteLength": bin.len()})];
    let mut accessors = vec![serde_json::json!({"bufferView": 0, "componentType": 5126,
        "count": verts.len(), "type": "VEC3", "min": lo, "max": hi})];
    let mut primitives = Vec::new();
    for (mat, ix) in &groups {
        let start = bin.len();
        ix.iter().for_each(|i| bin.extend_from_slice(&i.to_le_bytes()));
        views.push(
            serde_json::json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start}),
        );
        accessors.push(serde_json::json!({"bufferView": views.len() - 1, "componentType": 5125,
            "count": ix.len(), "type": "SCALAR"}));
        let mut prim =
            serde_json::json!({"attributes": {"POSITION": 0}, "indices": accessors.len() - 1});
        if (*mat as usize) < mesh.surface.materials.len() {
            prim["material"] = serde_json::json!(mat);
        }
        primitives.push(prim);
    }
    let mut json = serde_json::json!({
        "asset": {"version": "2.0", "generator": "popup sample"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": primitives}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": views,
        "accessors": accessors,
    });
    if !mesh.surface.materials.is_empty() {
        let mats: Vec<serde_json::Value> = mesh
            .surface
            .materials
            .iter()
            .map(|m| serde_json::json!({"pbrMetallicRoughness": {"baseColorFactor": m.factor}}))
            .collect();
        json["materials"] = serde_json::json!(mats);
    }
    glb_container(&serde_json::to_vec(&json).expect("JSON of a mesh"), &bin)
}

/// The temple of [`temple`] in material colours (base colour factors only, the usual way of
/// low-poly packs): a grey stone plinth, a cream cella and columns, a terracotta roof.
pub fn temple_coloured() -> Mesh {
    use crate::import::surface::{srgb_to_linear, Material};
    let mut m = temple();
    let n = m.triangles.len();
    // temple(): 3 plinth boxes, the cella and its entablature, 4 roof steps, 18 column boxes.
    let part = |t: usize| match t / 12 {
        0..=2 => 0,
        3 | 4 => 1,
        5..=8 => 2,
        _ => 1,
    };
    m.surface.material = (0..n).map(|t| part(t) as u32).collect();
    let factor = |c: [u8; 3]| {
        let l = c.map(srgb_to_linear);
        [l[0], l[1], l[2], 1.0]
    };
    m.surface.materials = [[150, 150, 145], [236, 226, 200], [190, 80, 50]]
        .map(|c| Material { factor: factor(c), texture: None })
        .to_vec();
    m
}

/// The sRGB colours of [`checker_png`]'s quadrants: top-left, top-right, bottom-left,
/// bottom-right.
pub const CHECKER: [[u8; 3]; 4] = [[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 0]];
/// The base colour factor of the coloured model's other faces of the large box (sRGB bytes
/// of the linear factor (1, 0, 1)).
pub const COLOURED_FACTOR: [u8; 3] = [255, 0, 255];
/// The vertex colour of the coloured model's small box.
pub const COLOURED_VERTEX: [u8; 3] = [0, 255, 255];

/// An 8 × 8 PNG of four 4 × 4 quadrants in the [`CHECKER`] colours (indexed).
pub fn checker_png() -> Vec<u8> {
    let px: Vec<u16> = (0..64).map(|k| ((k / 8) / 4 * 2 + (k % 8) / 4) as u16).collect();
    crate::colour::encode_png(8, 8, &px, &CHECKER)
}

/// A model in glTF's three colour paths, for the colour tests: a box 2 wide, 1 high, 1 deep
/// against the back (x ∈ [0, 2]) whose front face carries a base colour texture (the 2 × 2
/// checker: uv (0, 0) at its top-left corner, nearest filtering) and whose other faces a base
/// colour factor ([`COLOURED_FACTOR`]); and a box 1 × 0.5 × 0.5 at x ∈ [3, 4] with
/// normalized UNSIGNED_BYTE vertex colours ([`COLOURED_VERTEX`]). Returns the glTF JSON (its
/// image named by `image_uri`, or stored in the buffer when `None`) and the buffer.
pub fn coloured_gltf(image_uri: Option<&str>) -> (serde_json::Value, Vec<u8>) {
    let mut a = Mesh::default();
    push_box(&mut a, [0.0, 0.0, 0.0], [2.0, 1.0, 1.0]);
    let mut b = Mesh::default();
    push_box(&mut b, [3.0, 0.0, 0.0], [4.0, 0.5, 0.5]);
    let front = |t: &[[f32; 3]; 3]| t.iter().all(|p| p[2] == 1.0);
    let (fa, other): (Vec<_>, Vec<_>) = a.triangles.iter().partition(|t| front(t));
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut view = |bin: &mut Vec<u8>, data: &[u8]| {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        views.push(
            serde_json::json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": data.len()}),
        );
        bin.extend_from_slice(data);
        views.len() - 1
    };
    let floats = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    let mut positions = |bin: &mut Vec<u8>,
                         tris: &[&[[f32; 3]; 3]],
                         accessors: &mut Vec<serde_json::Value>| {
        let flat: Vec<f32> = tris.iter().flat_map(|t| t.iter().flatten().copied()).collect();
        let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in tris.iter().flat_map(|t| t.iter()) {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let v = view(bin, &floats(&flat));
        accessors.push(serde_json::json!({"bufferView": v, "componentType": 5126, "type": "VEC3",
            "count": tris.len() * 3, "min": lo, "max": hi}));
        accessors.len() - 1
    };
    let pos_front = positions(&mut bin, &fa, &mut accessors);
    let pos_other = positions(&mut bin, &other, &mut accessors);
    let b_tris: Vec<&[[f32; 3]; 3]> = b.triangles.iter().collect();
    let pos_b = positions(&mut bin, &b_tris, &mut accessors);
    let uv: Vec<f32> =
        fa.iter().flat_map(|t| t.iter().flat_map(|p| [p[0] / 2.0, 1.0 - p[1]])).collect();
    let v = view(&mut bin, &floats(&uv));
    accessors.push(serde_json::json!({"bufferView": v, "componentType": 5126, "type": "VEC2", "count": fa.len() * 3}));
    let uv_acc = accessors.len() - 1;
    let rgba = [COLOURED_VERTEX[0], COLOURED_VERTEX[1], COLOURED_VERTEX[2], 255];
    let colours: Vec<u8> = (0..b_tris.len() * 3).flat_map(|_| rgba).collect();
    let v = view(&mut bin, &colours);
    accessors.push(serde_json::json!({"bufferView": v, "componentType": 5121, "normalized": true,
        "type": "VEC4", "count": b_tris.len() * 3}));
    let col_acc = accessors.len() - 1;
    let image = match image_uri {
        Some(uri) => serde_json::json!({"uri": uri, "name": "checker"}),
        None => {
            let v = view(&mut bin, &checker_png());
            serde_json::json!({"bufferView": v, "mimeType": "image/png", "name": "checker"})
        }
    };
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": "popup sample"},
        "extensionsUsed": ["KHR_texture_transform"],
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": pos_front, "TEXCOORD_0": uv_acc}, "material": 0},
            {"attributes": {"POSITION": pos_other}, "material": 1},
            {"attributes": {"POSITION": pos_b, "COLOR_0": col_acc}}
        ]}],
        "materials": [
            {"name": "checker", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0,
                "extensions": {"KHR_texture_transform": {"offset": [0.0, 0.0], "scale": [1.0, 1.0]}}}}},
            {"name": "magenta", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.0, 1.0, 1.0]}}
        ],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}],
        "images": [image],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": views,
        "accessors": accessors,
    });
    (json, bin)
}

/// [`coloured_gltf`] as one GLB, the image inside.
pub fn coloured_glb() -> Vec<u8> {
    let (json, bin) = coloured_gltf(None);
    glb_container(&serde_json::to_vec(&json).expect("JSON of a model"), &bin)
}

/// The GLB container (glTF §4.4) around a JSON text and a binary buffer: the 12-byte header,
/// the JSON chunk (padded with spaces) and, unless `bin` is empty, the BIN chunk (padded with
/// zeros). The JSON is written as given, so tests can frame broken documents too.
pub fn glb_container(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |b: &[u8], with: u8| {
        let mut v = b.to_vec();
        v.resize(b.len().next_multiple_of(4), with);
        v
    };
    let (j, b) = (pad(json, b' '), pad(bin, 0));
    let total = 12 + 8 + j.len() + if b.is_empty() { 0 } else { 8 + b.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    if !b.is_empty() {
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&b);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_coloured_temple_reads_back_with_its_materials() {
        let t = temple_coloured();
        let files = [crate::InputFile { name: "t.glb".into(), bytes: glb(&t) }];
        let m = crate::import::load(&files, &Default::default()).unwrap();
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        assert_eq!(m.surface.materials, t.surface.materials);
        assert!(m.surface.has_colour());
        // Triangles are regrouped by material: the same triangles with the same materials.
        let key = |tri: &[[f32; 3]; 3], mat: u32| (tri.map(|p| p.map(f32::to_bits)), mat);
        let mut a: Vec<_> =
            t.triangles.iter().zip(&t.surface.material).map(|(x, &k)| key(x, k)).collect();
        let mut b: Vec<_> =
            m.triangles.iter().zip(&m.surface.material).map(|(x, &k)| key(x, k)).collect();
        a.sort();
        b.sort();
        assert_eq!(a, b);
    }

    #[test]
    fn temple_is_a_closed_box_soup() {
        let t = temple();
        assert_eq!(t.triangles.len(), 12 * (3 + 2 + 4 + 18));
        for tri in &t.triangles {
            for v in tri {
                assert!(v.iter().all(|c| c.is_finite()));
            }
        }
    }
}
