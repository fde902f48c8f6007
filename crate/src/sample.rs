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

#[cfg(test)]
mod tests {
    use super::*;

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
