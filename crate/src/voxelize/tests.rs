use super::*;
use crate::sample;

fn opts(n: u32) -> Options {
    Options { resolution: n, ..Options::default() }
}

#[test]
fn runs_set_a_word_at_a_time_mark_what_cells_one_by_one_do() {
    let dims = GridDims { nx: 3, ny: 5, nz: 150 };
    let mut seed = 3u64;
    for _ in 0..300 {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let (i, j) = ((seed >> 20) as usize % 3, (seed >> 30) as usize % 5);
        let k0 = (seed >> 40) as usize % 150;
        let k1 = k0 + (seed >> 50) as usize % (150 - k0);
        let (mut a, mut b) = (Voxels::empty(dims), Voxels::empty(dims));
        a.set_run(i, j, k0, k1);
        for k in k0..=k1 {
            b.set(i, j, k);
        }
        assert_eq!(a.bits, b.bits, "({i}, {j}) {k0}..={k1}");
    }
}

#[test]
fn clipping_on_the_stack_and_into_vecs_agree() {
    let mut seed = 11u64;
    let mut r = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 6.0
    };
    for _ in 0..2000 {
        let t = [[r(), r(), r()], [r(), r(), r()], [r(), r(), r()]];
        let dims = GridDims { nx: 7, ny: 7, nz: 7 };
        for cols in [Columns::Middles, Columns::Slabs, Columns::Closed] {
            let (mut a, mut b) = (Voxels::empty(dims), Voxels::empty(dims));
            let fast = mark_triangle_in::<Poly, Voxels, true>(&mut a, dims, &t, cols);
            let slow = mark_triangle_in::<Vec<[f64; 3]>, Voxels, false>(&mut b, dims, &t, cols);
            assert_eq!(fast, slow);
            assert_eq!(a.bits, b.bits);
        }
    }
}

#[test]
fn flat_slabs_are_marked_as_clipping_each_column_would() {
    let mut seed = 5u64;
    let mut r = |scale: f64| {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * scale
    };
    let dims = GridDims { nx: 9, ny: 9, nz: 6 };
    for n in 0..6000 {
        // Horizontal or nearly so, at heights on and off the cell boundaries.
        let z = if n % 3 == 0 { (r(5.0) as i32) as f64 } else { r(5.0) };
        let tilt = if n % 2 == 0 { 0.0 } else { r(0.3) };
        // Corners on the column lines too (a third of the triangles): slabs that touch a
        // column at a point or along an edge.
        let mut c = |n: usize| if n % 5 < 2 { (r(8.0) as i32) as f64 } else { r(8.0) };
        let t = [[c(n), c(n), z], [c(n + 1), c(n + 2), z + tilt], [c(n + 3), c(n + 4), z]];
        for cols in [Columns::Middles, Columns::Slabs, Columns::Closed] {
            let (mut a, mut b) = (Voxels::empty(dims), Voxels::empty(dims));
            let fast = mark_triangle_in::<Poly, Voxels, true>(&mut a, dims, &t, cols);
            let slow = mark_triangle_in::<Vec<[f64; 3]>, Voxels, false>(&mut b, dims, &t, cols);
            assert_eq!(fast, slow, "{t:?}");
            assert_eq!(a.bits, b.bits, "{t:?}");
        }
    }
}

#[test]
fn for_each_visits_every_marked_cell_in_order() {
    let dims = GridDims { nx: 4, ny: 7, nz: 23 };
    let mut v = Voxels::empty(dims);
    let mut want = Vec::new();
    let mut seed = 9u64;
    for i in 0..dims.nx {
        for j in 0..dims.ny {
            for k in 0..dims.nz {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                if (seed >> 33).is_multiple_of(11) || (i, j) == (3, 6) {
                    v.set(i, j, k);
                    want.push((i, j, k));
                }
            }
        }
    }
    let mut got = Vec::new();
    v.for_each(|i, j, k| got.push((i, j, k)));
    assert_eq!(got, want);
}

/// A grid with cells marked at random (runs of every length, across word boundaries),
/// for the walks that read whole columns.
pub(crate) fn random_grid(dims: GridDims, seed: u64) -> Voxels {
    let mut v = Voxels::empty(dims);
    let mut seed = seed;
    let mut r = |n: u64| {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) % n
    };
    for i in 0..dims.nx {
        for j in 0..dims.ny {
            let mut k = r(8) as usize;
            while k < dims.nz {
                let long = r(3) == 0;
                let len = 1 + r(if long { 90 } else { 4 }) as usize;
                for kk in k..(k + len).min(dims.nz) {
                    v.set(i, j, kk);
                }
                k += len + 1 + r(10) as usize;
            }
        }
    }
    v
}

#[test]
fn columns_runs_and_bits_read_back_the_cells() {
    for (n, dims) in
        [(1, GridDims { nx: 5, ny: 6, nz: 23 }), (2, GridDims { nx: 3, ny: 4, nz: 130 })]
    {
        let v = random_grid(dims, n);
        let mut col = vec![0u64; v.column_words()];
        for i in 0..dims.nx {
            for j in 0..dims.ny {
                v.column(i, j, &mut col);
                let want: Vec<usize> = (0..dims.nz).filter(|&k| v.get(i, j, k)).collect();
                let mut bits = Vec::new();
                for_bits(&col, |k| bits.push(k));
                assert_eq!(bits, want, "({i}, {j})");
                let mut runs = Vec::new();
                for_runs(&col, |a, b| runs.extend(a..=b));
                assert_eq!(runs, want, "({i}, {j})");
            }
        }
    }
}

#[test]
fn downsampling_marks_a_coarse_cell_when_any_of_its_fine_cells_is() {
    let v = random_grid(GridDims { nx: 13, ny: 17, nz: 140 }, 7);
    for f in [2, 3, 4] {
        let c = v.downsample(f);
        let mut want = Voxels::empty(c.dims);
        let d = v.dims;
        v.for_each(|i, j, k| {
            let ci =
                if i < MARGIN_X { i } else { MARGIN_X + (i - MARGIN_X) / f }.min(c.dims.nx - 2);
            want.set(ci, (j / f).min(c.dims.ny - 2), (k / f).min(c.dims.nz - 2));
        });
        assert!(d.nx > c.dims.nx);
        assert_eq!(c.bits, want.bits, "f = {f}");
    }
}

#[test]
fn unit_cube_fills_its_cells_and_keeps_the_margin() {
    // A 1 m cube at N = 16, the grid laid on it: 16 model cells per axis plus the margins.
    let mesh = sample::boxes(&[([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])]);
    let v = voxelize(&mesh, &Options { fit_grid: true, ..opts(16) }).unwrap();
    assert_eq!(v.dims, GridDims { nx: 17 + 4, ny: 18, nz: 18 });
    // The surface is marked, the inside is not (only faces are triangles). Each face
    // marks the cells whose front or top face it lies in: the box is exactly its cells.
    assert!(v.get(MARGIN_X, 0, 15), "the top's back-left cell");
    assert!(!v.get(MARGIN_X - 1, 0, 15), "the left side lies on a column line");
    assert!(!v.get(MARGIN_X + 16, 8, 8), "the right side lies on a column line");
    assert!(v.get(MARGIN_X + 15, 15, 15));
    assert!(v.get(MARGIN_X + 8, 15, 0), "the front wall reaches the ground");
    assert!(!v.get(MARGIN_X + 8, 8, 0), "the bottom face lies in the ground plane: no slab");
    assert!(v.get(MARGIN_X + 8, 15, 8)); // the front face (y = 16): cells 15 only
    assert!(!v.get(MARGIN_X + 8, 16, 8));
    assert!(!v.get(MARGIN_X + 8, 8, 16), "nothing above the top (z = 16)");
    assert!(!v.get(MARGIN_X + 8, 8, 8));
    // Margins stay empty.
    for j in 0..v.dims.ny {
        for k in 0..v.dims.nz {
            assert!(!v.get(0, j, k) && !v.get(v.dims.nx - 1, j, k));
        }
    }
    for i in 0..v.dims.nx {
        for j in 0..v.dims.ny {
            assert!(!v.get(i, j, v.dims.nz - 1));
        }
        for k in 0..v.dims.nz {
            assert!(!v.get(i, v.dims.ny - 1, k));
        }
    }
}

/// Marks a triangle (grid coordinates) by the columns' middles.
fn mark(v: &mut Voxels, t: &[[f64; 3]; 3]) -> bool {
    let d = v.dims;
    mark_triangle(v, d, t, Columns::Middles)
}

#[test]
fn a_diagonal_triangle_marks_exactly_the_cells_its_sections_touch() {
    // Compare against brute-force sampling of the triangle's sections through the
    // columns' middles: every sampled cell must be marked, only columns whose middle the
    // triangle spans are, and every marked cell must be within one cell of the triangle.
    let d = GridDims { nx: 12, ny: 12, nz: 12 };
    let mut v = Voxels::empty(d);
    let t = [[1.3, 2.2, 1.1], [9.7, 3.9, 6.4], [4.4, 10.1, 9.8]];
    assert!(mark(&mut v, &t));
    let mut sampled = 0;
    for i in 1..=9 {
        // The section through x = i + ½: where the plane crosses the triangle's edges.
        let c = i as f64 + 0.5;
        let mut ends = Vec::new();
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            if (a[0] - c) * (b[0] - c) <= 0.0 && a[0] != b[0] {
                let s = (c - a[0]) / (b[0] - a[0]);
                ends.push([c, a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])]);
            }
        }
        assert!(ends.len() >= 2, "column {i}");
        let (p, q) = (ends[0], ends[1]);
        for n in 0..=2000 {
            let s = n as f64 / 2000.0;
            let (y, z) = (p[1] + s * (q[1] - p[1]), p[2] + s * (q[2] - p[2]));
            let (j, k) = (y.floor() as usize, z.floor() as usize);
            assert!(v.get(i, j, k), "section point ({c}, {y}, {z}) in unmarked cell {i} {j} {k}");
            sampled += 1;
        }
    }
    assert!(sampled > 500);
    // Columns 1 and 10: the triangle spans x ∈ [1.3, 9.7], so middles 1.5 … 9.5.
    v.for_each(|i, _, _| assert!((1..=9).contains(&i), "column {i} marked"));
    // Marked cells far from the plane would be a bug: check the plane distance of centres.
    let n = {
        let u = sub(t[1], t[0]);
        let w = sub(t[2], t[0]);
        let c = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
        let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        c.map(|x| x / l)
    };
    v.for_each(|i, j, k| {
        let c = [i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5];
        let dist = (0..3).map(|a| (c[a] - t[0][a]) * n[a]).sum::<f64>().abs();
        assert!(dist <= 0.5 * 3f64.sqrt() + 1e-9, "cell {i} {j} {k} is {dist} from the plane");
    });
}

#[test]
fn downsampling_keeps_the_shape_and_the_margins() {
    let mesh = sample::temple();
    let fine = voxelize(&mesh, &opts(128)).unwrap();
    let coarse = fine.downsample(2);
    let direct = voxelize(&mesh, &opts(64)).unwrap();
    assert!((coarse.dims.nx as i64 - direct.dims.nx as i64).abs() <= 2);
    assert!((coarse.dims.nz as i64 - direct.dims.nz as i64).abs() <= 2);
    let d = coarse.dims;
    coarse.for_each(|i, j, k| {
        assert!(
            i > 0 && i + 1 < d.nx && j + 1 < d.ny && k + 1 < d.nz,
            "margin cell {i} {j} {k} marked"
        );
    });
    assert!(coarse.count() * 3 > direct.count() && coarse.count() < direct.count() * 3);
}

#[test]
fn a_surface_in_the_ground_or_backdrop_plane_marks_nothing() {
    let mut v = Voxels::empty(GridDims { nx: 8, ny: 8, nz: 8 });
    assert!(!mark(&mut v, &[[1.0, 1.0, 0.0], [5.0, 1.0, 0.0], [1.0, 5.0, 0.0]]));
    assert!(!mark(&mut v, &[[1.0, 0.0, 1.0], [5.0, 0.0, 1.0], [1.0, 0.0, 5.0]]));
    assert_eq!(v.count(), 0);
    // Just above the ground it is a slab one cell high.
    assert!(mark(&mut v, &[[1.0, 1.0, 0.01], [5.0, 1.0, 0.01], [1.0, 5.0, 0.01]]));
}

#[test]
fn ground_and_backdrop_clip_the_model() {
    let mesh = sample::boxes(&[([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])]);
    let o = Options { ground: 0.5, backdrop: 0.5, fit_grid: true, ..opts(16) };
    let v = voxelize(&mesh, &o).unwrap();
    // 8 cells + 1 touching + margin.
    assert_eq!((v.dims.ny, v.dims.nz), (10, 10));
    // The front face (y = 8 cells), cut at the ground: the cells behind it.
    assert!(v.get(MARGIN_X + 4, 7, 0) && !v.get(MARGIN_X + 4, 8, 0));
}

#[test]
fn rotation_and_up_axis() {
    let mesh = sample::boxes(&[([0.0, 0.0, 0.0], [2.0, 1.0, 1.0])]);
    let v = voxelize(&mesh, &Options { rotate_deg: 90.0, ..opts(16) }).unwrap();
    // Rotated a quarter turn the long side runs along Y.
    assert!(v.dims.ny > v.dims.nx - 2 * MARGIN_X);
    let z = voxelize(&mesh, &Options { up_axis: UpAxis::Z, ..opts(16) }).unwrap();
    // Z up: the file's z (1 m) is the height; y becomes depth.
    assert_eq!(z.dims.nz, 9 + 1);
}

#[test]
fn bad_geometry_gets_clear_errors() {
    let mut m = Mesh::default();
    m.triangles.push([[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
    let e = voxelize(&m, &opts(16)).unwrap_err();
    assert!(e.message.contains("degenerate"), "{e}");
    let m = Mesh::plain(vec![[[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]]);
    assert!(voxelize(&m, &opts(16)).unwrap_err().message.contains("finite"));
    let m = Mesh::plain(vec![[[-1e30, 0.0, 0.0], [1e30, 0.0, 0.0], [0.0, 1e30, 1e30]]]);
    // Huge but finite coordinates still place.
    assert!(voxelize(&m, &opts(16)).is_ok());
    assert!(voxelize(&Mesh::default(), &opts(16)).is_err());
}

#[test]
fn grid_limit_is_checked_before_allocating() {
    let mesh = sample::boxes(&[([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])]);
    let mut o = opts(64);
    o.limits.max_grid_cells = 1000;
    let e = voxelize(&mesh, &o).unwrap_err();
    assert_eq!(e.kind, crate::ErrorKind::Limit);
    assert!(e.message.contains("maxGridCells"));
}

/// The model's triangles in the card frame, as `voxelize_as` reads them.
fn card_tris(mesh: &Mesh) -> (Vec<[[f64; 3]; 3]>, f64, f64) {
    let tris: Vec<[[f64; 3]; 3]> =
        mesh.triangles.iter().map(|t| t.map(|v| to_card(v, UpAxis::Y, 0.0))).collect();
    let xs = tris.iter().flatten().map(|p| p[0]);
    let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    (tris, lo, hi)
}

#[test]
fn mirror_symmetry_is_found_on_symmetric_models_only_and_centres_the_plain_grid() {
    let symmetric =
        [sample::temple(), sample::colonnade(6), sample::boxes(&[([0.0; 3], [1.0; 3])])];
    for mesh in &symmetric {
        let (tris, lo, hi) = card_tris(mesh);
        assert!(mirror_symmetric(&tris, lo, hi));
        // A quad split along its other diagonal is as symmetric.
        let flipped: Vec<[[f64; 3]; 3]> = tris.iter().map(|t| [t[1], t[2], t[0]]).collect();
        assert!(mirror_symmetric(&flipped, lo, hi));
    }
    // The house's chimney stands at one end; a box beside a smaller one is lopsided.
    let lopsided = [
        sample::eaves_house(),
        sample::boxes(&[([0.0; 3], [1.0; 3]), ([1.0, 0.0, 0.0], [1.2, 0.5, 0.5])]),
    ];
    for mesh in &lopsided {
        let (tris, lo, hi) = card_tris(mesh);
        assert!(!mirror_symmetric(&tris, lo, hi));
    }
    // The centred phase: the same slack at both sides, the middle on a line or a middle.
    for w in [10.0, 10.3, 87.68, 61.0, 0.4] {
        let p = centred_phase(w);
        let right = (w + p).floor() + 1.0 - (w + p);
        assert!((p - right).abs() < 1e-9 && p > 0.0, "w {w}: {p} and {right}");
        let mid = 2.0 * (p + w / 2.0);
        assert!((mid - mid.round()).abs() < 1e-9, "w {w}: middle at {}", mid / 2.0);
    }
}
