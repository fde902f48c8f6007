use super::*;
use crate::layout::Layout;
use crate::options::{MessageMode, MessageOn, MessagePosition, Options};
use ttf_parser::OutlineBuilder;

/// A tower at the back and two low posts at the front corners: flat ground in front of the
/// tower, flat backdrop beside it.
pub(crate) fn forecourt() -> crate::import::Mesh {
    crate::sample::boxes(&[
        ([-0.3, 0.0, -1.0], [0.3, 1.0, -0.6]),
        ([-1.0, 0.0, 0.9], [-0.95, 0.1, 1.0]),
        ([0.95, 0.0, 0.9], [1.0, 0.1, 1.0]),
    ])
}

fn options(text: &str, on: MessageOn, mode: MessageMode) -> Options {
    Options {
        resolution: 48,
        message: text.into(),
        message_on: on,
        message_mode: mode,
        ..Default::default()
    }
}

fn card(o: &Options) -> crate::error::Result<crate::pipeline::Card> {
    crate::pipeline::generate_mesh(&forecourt(), o, &mut |_, _| {})
}

/// The 90° position (cells) of layout point p, from the 3D corners of the face under it
/// (the affine map of the corner triangle holding it).
fn lift(l: &Layout, p: [f64; 2]) -> [f64; 3] {
    let (i, m) = (p[0].floor() as usize, p[1].floor() as i32);
    let f = l.face(i, m);
    let (c, d) = (&f.corners, &f.corners3d);
    for t in [[0, 1, 2], [0, 2, 3]] {
        let (a, b, e) = (c[t[0]], c[t[1]], c[t[2]]);
        let det = (b[0] - a[0]) * (e[1] - a[1]) - (e[0] - a[0]) * (b[1] - a[1]);
        let u = ((p[0] - a[0]) * (e[1] - a[1]) - (e[0] - a[0]) * (p[1] - a[1])) / det;
        let v = ((b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1])) / det;
        if u >= -1e-9 && v >= -1e-9 && u + v <= 1.0 + 1e-9 {
            let (a3, b3, e3) = (d[t[0]], d[t[1]], d[t[2]]);
            return [0, 1, 2].map(|k| a3[k] + u * (b3[k] - a3[k]) + v * (e3[k] - a3[k]));
        }
    }
    panic!("no face holds {p:?}");
}

fn bbox(c: &[[f64; 2]]) -> [f64; 4] {
    c.iter().fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, p| {
        [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])]
    })
}

#[test]
fn curves_are_flattened_within_the_tolerance() {
    let mut f = Flatten { tol: 0.05, contours: Vec::new(), cur: Vec::new() };
    f.move_to(0.0, 0.0);
    f.quad_to(10.0, 0.0, 10.0, 10.0);
    f.curve_to(10.0, 20.0, -5.0, 20.0, 0.0, 0.0);
    f.close();
    assert_eq!(f.contours.len(), 1);
    let poly = &f.contours[0];
    let near = |q: [f64; 2]| {
        (0..poly.len())
            .map(|k| {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                let d = [b[0] - a[0], b[1] - a[1]];
                let t = (((q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1])
                    / (d[0] * d[0] + d[1] * d[1]))
                    .clamp(0.0, 1.0);
                dist(q, [a[0] + t * d[0], a[1] + t * d[1]])
            })
            .fold(f64::INFINITY, f64::min)
    };
    for k in 0..=1000 {
        let t = k as f64 / 1000.0;
        let u = 1.0 - t;
        let quad = [2.0 * u * t * 10.0 + t * t * 10.0, t * t * 10.0];
        let cubic = [
            u * u * u * 10.0 + 3.0 * u * u * t * 10.0 + 3.0 * u * t * t * -5.0,
            u * u * u * 10.0 + 3.0 * u * u * t * 20.0 + 3.0 * u * t * t * 20.0,
        ];
        assert!(near(quad) <= 0.05, "quad at t = {t}: {}", near(quad));
        assert!(near(cubic) <= 0.05, "cubic at t = {t}: {}", near(cubic));
    }
    assert!(poly.len() < 200, "{} points", poly.len());
}

#[test]
fn text_is_set_in_closed_outlines_centred_on_its_block() {
    let g = set_text("Hello\nWorld", 6.0).unwrap();
    assert_eq!(g.len(), 10);
    assert!(g.iter().all(|g| g.contours.iter().all(|c| c.len() >= 3 && c[0] != c[c.len() - 1])));
    let h = ink(&g[..1]);
    assert!((-h[1] - 6.0).abs() < 0.01, "the H's cap height is the size: {h:?}");
    for line in 0..2 {
        let b = ink(&g.iter().filter(|g| g.line == line).cloned().collect::<Vec<_>>());
        assert!((b[0] + b[2]).abs() < 1.5, "line {line} centred: {b:?}");
    }
    let (l0, l1) = (ink(&g[..5]), ink(&g[5..]));
    assert!(l1[1] > l0[3] - 2.0 && l1[1] > l0[1] + 6.0, "the second line below the first");
}

#[test]
fn bad_text_is_refused_naming_the_problem() {
    let err = |text: &str, size: f64| {
        let o = Options { message: text.into(), message_size: size, ..Default::default() };
        o.validate().unwrap_err().to_string()
    };
    assert!(err("one\ntwo\nthree", 6.0).contains("3 lines"));
    let e = err("Ωmega ☃", 6.0);
    assert!(e.contains("'Ω' (U+03A9)") && e.contains("'☃' (U+2603)"), "{e}");
    assert!(err("tab\there", 6.0).contains("U+0009"));
    assert!(err("   ", 6.0).contains("blank"));
    assert!(err("ok", 0.5).contains("message size"));
    assert!(err(&"x".repeat(81), 6.0).contains("81 characters"));
    let o = Options { message: "Café Ünïcode ß".into(), ..Default::default() };
    o.validate().unwrap();
}

/// The message reads upright from in front of the open card: on the 90° card a glyph's
/// baseline→top runs away from the reader (−Y) on the ground and up (+Z) on the backdrop, and
/// the first glyph lies to the reader's left (−X) of the second.
#[test]
fn the_message_is_upright_in_the_folded_card() {
    for on in [MessageOn::Ground, MessageOn::Backdrop] {
        let c = card(&options("TL", on, MessageMode::Print)).unwrap();
        assert!(c.report.ok);
        let l = &c.layout;
        let m = l.message.as_ref().expect("placed");
        assert_eq!(m.glyphs.len(), 2);
        let (t, ll) = (bbox(&m.glyphs[0].contours[0]), bbox(&m.glyphs[1].contours[0]));
        // The T's bar: the row of the T's outline that is widest, at the top of the glyph.
        let pts = &m.glyphs[0].contours[0];
        let wide: Vec<_> =
            pts.iter().filter(|p| p[0] < t[0] + 0.05 || p[0] > t[2] - 0.05).collect();
        let bar_s = wide.iter().map(|p| p[1]).sum::<f64>() / wide.len() as f64;
        let (foot_s, mid) = (
            if (bar_s - t[1]).abs() < (bar_s - t[3]).abs() { t[3] } else { t[1] },
            (t[0] + t[2]) / 2.0,
        );
        let foot = lift(l, [mid, foot_s]);
        let top = lift(l, [mid, bar_s]);
        let up = [top[0] - foot[0], top[1] - foot[1], top[2] - foot[2]];
        match on {
            MessageOn::Ground => {
                assert!(up[1] < -0.5 && up[2].abs() < 1e-9 && up[0].abs() < 1e-9, "{up:?}");
            }
            MessageOn::Backdrop => {
                assert!(up[2] > 0.5 && up[1].abs() < 1e-9 && up[0].abs() < 1e-9, "{up:?}");
            }
        }
        let (a, b) = (lift(l, [t[0], t[3]]), lift(l, [ll[0], ll[3]]));
        assert!(a[0] < b[0], "T left of L as the reader sees them");
        // The L's foot runs to the reader's right of its stem: its widest row is its base.
        let lp = &m.glyphs[1].contours[0];
        let right: Vec<_> = lp.iter().filter(|p| p[0] > ll[2] - 0.05).collect();
        let foot_row = right.iter().map(|p| p[1]).sum::<f64>() / right.len() as f64;
        let base = lift(l, [ll[2], foot_row]);
        let stem_top = lift(l, [ll[0], ll[1]]);
        match on {
            MessageOn::Ground => {
                assert!(base[1] > stem_top[1], "the L's foot is nearer the reader");
            }
            MessageOn::Backdrop => assert!(base[2] < stem_top[2], "the L's foot is lower"),
        }
    }
}

/// Every outline within its half and at least the clearance from every cut, fold and edge.
#[test]
fn the_message_keeps_clear_of_every_line() {
    for on in [MessageOn::Ground, MessageOn::Backdrop] {
        for mode in [MessageMode::Print, MessageMode::Stencil] {
            let c = card(&options("Hi there\nPopup 24", on, mode)).unwrap();
            let l = &c.layout;
            let m = l.message.as_ref().unwrap();
            let k = l.sheet.mm_per_cell;
            let mut segs: Vec<[[f64; 2]; 2]> =
                l.mountains.iter().chain(&l.valleys).copied().collect();
            for cut in &l.cuts {
                segs.extend(cut.windows(2).map(|w| [w[0], w[1]]));
            }
            let (lo, hi) = l.bounds();
            segs.extend([
                [[lo[0], lo[1]], [hi[0], lo[1]]],
                [[hi[0], lo[1]], [hi[0], hi[1]]],
                [[hi[0], hi[1]], [lo[0], hi[1]]],
                [[lo[0], hi[1]], [lo[0], lo[1]]],
            ]);
            let outlines: Vec<&Vec<[f64; 2]>> = match mode {
                MessageMode::Print => m.glyphs.iter().flat_map(|g| g.contours.iter()).collect(),
                MessageMode::Stencil => m.pieces.iter().collect(),
            };
            assert!(!outlines.is_empty());
            let mut least = f64::INFINITY;
            for p in outlines.iter().flat_map(|c| c.iter()) {
                assert_eq!(p[1] >= 0.0, on == MessageOn::Ground, "on its half");
                for s in &segs {
                    let d = [s[1][0] - s[0][0], s[1][1] - s[0][1]];
                    let len2 = d[0] * d[0] + d[1] * d[1];
                    let t = if len2 > 0.0 {
                        (((p[0] - s[0][0]) * d[0] + (p[1] - s[0][1]) * d[1]) / len2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    least = least.min(dist(*p, [s[0][0] + t * d[0], s[0][1] + t * d[1]]) * k);
                }
            }
            assert!(least >= CLEARANCE_MM - 1e-6, "{on:?} {mode:?}: {least} mm from a line");
        }
    }
}

/// A stencil's counters stay held: on a 0.05 mm raster of the ink box, every pixel of paper
/// (outside all pieces) is reached from the box's border without crossing a piece.
#[test]
fn a_stencil_leaves_no_loose_paper() {
    let c = card(&options("OBA8\nade@%", MessageOn::Ground, MessageMode::Stencil)).unwrap();
    assert!(c.report.ok, "{:?}", c.report.problems);
    let l = &c.layout;
    let m = l.message.as_ref().unwrap();
    assert!(m.pieces.len() > m.glyphs.len(), "bridges split the glyphs with counters");
    let mm: Vec<Vec<[f64; 2]>> = m.outlines_mm(l);
    let b = mm.iter().fold(
        [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY],
        |b, c| {
            let c = bbox(c);
            [b[0].min(c[0]), b[1].min(c[1]), b[2].max(c[2]), b[3].max(c[3])]
        },
    );
    let px = 0.05;
    let (w, h) = (((b[2] - b[0]) / px) as usize + 3, ((b[3] - b[1]) / px) as usize + 3);
    let mut cut = vec![false; w * h];
    for (j, row) in cut.chunks_mut(w).enumerate() {
        let y = b[1] + (j as f64 - 1.0 + 0.5) * px;
        for (i, v) in row.iter_mut().enumerate() {
            let x = b[0] + (i as f64 - 1.0 + 0.5) * px;
            *v = mm.iter().any(|c| {
                let mut inside = false;
                for k in 0..c.len() {
                    let (p, q) = (c[k], c[(k + 1) % c.len()]);
                    if (p[1] > y) != (q[1] > y)
                        && x < p[0] + (y - p[1]) / (q[1] - p[1]) * (q[0] - p[0])
                    {
                        inside = !inside;
                    }
                }
                inside
            });
        }
    }
    let mut seen = vec![false; w * h];
    let mut stack: Vec<usize> = (0..w).chain((0..w).map(|i| (h - 1) * w + i)).collect();
    while let Some(k) = stack.pop() {
        if seen[k] || cut[k] {
            continue;
        }
        seen[k] = true;
        let (i, j) = (k % w, k / w);
        if i > 0 {
            stack.push(k - 1);
        }
        if i + 1 < w {
            stack.push(k + 1);
        }
        if j > 0 {
            stack.push(k - w);
        }
        if j + 1 < h {
            stack.push(k + w);
        }
    }
    let loose = (0..w * h).filter(|&k| !cut[k] && !seen[k]).count();
    assert_eq!(loose, 0, "{loose} pixels of paper are not joined to the card");
    // The text has counters (contours wound against their glyph's outer one): without the
    // bridges the raster would have islands.
    let counters: usize = m
        .glyphs
        .iter()
        .map(|g| {
            let outer = g
                .contours
                .iter()
                .map(|c| stencil::area2(c))
                .max_by(|a, b| a.abs().total_cmp(&b.abs()))
                .unwrap();
            g.contours.iter().filter(|c| stencil::area2(c).signum() != outer.signum()).count()
        })
        .sum();
    assert!(counters >= 9, "the text has counters: {counters}");
}

#[test]
fn the_verifier_refuses_a_message_off_flat_paper_or_a_stencil_with_loose_paper() {
    let c = card(&options("OK", MessageOn::Ground, MessageMode::Stencil)).unwrap();
    assert!(c.report.ok);
    // Two pieces overlapping: the paper between them would fall out.
    let mut l = c.layout.clone();
    let m = l.message.as_mut().unwrap();
    let moved: Vec<[f64; 2]> = m.pieces[0].iter().map(|p| [p[0] + 0.05, p[1]]).collect();
    m.pieces.push(moved);
    let r = crate::verify::verify(&l);
    assert!(!r.ok && r.problems.iter().any(|p| p.contains("meet")), "{:?}", r.problems);
    // The message moved onto the central fold.
    let mut l = c.layout.clone();
    let m = l.message.as_mut().unwrap();
    let s0 = m.bounds[1];
    for p in m.pieces.iter_mut().flatten() {
        p[1] -= s0;
    }
    let r = crate::verify::verify(&l);
    assert!(!r.ok && r.problems.iter().any(|p| p.contains("not flat")), "{:?}", r.problems);
}

#[test]
fn a_message_that_does_not_fit_is_refused_with_the_figures() {
    let mut o = options(
        "A much longer message than this card holds",
        MessageOn::Ground,
        MessageMode::Print,
    );
    o.message_size = 20.0;
    let e = card(&o).err().unwrap().to_string();
    assert!(e.contains("mm wide") && e.contains("--message-size"), "{e}");
    // Placed from the fold, on the card as it is, the tower fills the middle of the backdrop:
    // the text goes beside it.
    let mut o = options("Hi", MessageOn::Backdrop, MessageMode::Print);
    o.message_size = 12.0;
    o.message_position = MessagePosition::Place(crate::options::MessagePlace::Fold);
    let c = card(&o).unwrap();
    let m = c.layout.message.as_ref().unwrap();
    let mid = c.layout.dims.nx as f64 / 2.0;
    assert!(m.bounds[2] < mid || m.bounds[0] > mid, "beside the tower: {:?}", m.bounds);
    o.message_position = MessagePosition::Mm(0.5);
    let e = card(&o).err().unwrap().to_string();
    assert!(e.contains("within 2 mm of the card's edge"), "{e}");
}

#[test]
fn no_message_leaves_the_layout_without_one() {
    let c = card(&Options { resolution: 48, ..Default::default() }).unwrap();
    assert!(c.layout.message.is_none());
    assert!(!serde_json::to_string(&c.layout).unwrap().contains("message"));
}

/// At the free edge (the default) the card gets a band of flat paper for the message: more
/// rows in front of the ground, or on top of the backdrop, and the text centred in it.
#[test]
fn a_band_of_paper_is_added_for_the_message_at_the_free_edge() {
    let plain = card(&Options { resolution: 48, ..Default::default() }).unwrap().layout.dims;
    for on in [MessageOn::Ground, MessageOn::Backdrop] {
        let c = card(&options("Hello", on, MessageMode::Print)).unwrap();
        let (d, m) = (c.layout.dims, c.layout.message.as_ref().unwrap());
        assert_eq!(d.nx, plain.nx);
        match on {
            MessageOn::Ground => assert!(d.ny > plain.ny && d.nz == plain.nz, "{d:?}"),
            MessageOn::Backdrop => assert!(d.nz > plain.nz && d.ny == plain.ny, "{d:?}"),
        }
        let mid = (m.bounds[0] + m.bounds[2]) / 2.0;
        assert!((mid - d.nx as f64 / 2.0).abs() < 0.5, "centred: {mid}");
        assert!((m.from_edge_mm - CLEARANCE_MM).abs() < 1e-9);
    }
}

/// The folded view's mesh carries the message: dark triangles just off the ground covering
/// exactly the glyphs' area, after the faces' triangles, which keep the paper (alpha 0).
#[test]
fn the_folded_mesh_draws_the_message_on_the_paper() {
    let c = card(&options("Popup 8", MessageOn::Ground, MessageMode::Print)).unwrap();
    let l = &c.layout;
    let mut bare = l.clone();
    bare.message = None;
    let (with, without) =
        (crate::folded::folded_mesh(l, None), crate::folded::folded_mesh(&bare, None));
    assert!(without.colour.is_empty());
    let n0 = without.positions.len() / 3;
    assert_eq!(with.positions[..3 * n0], without.positions[..]);
    assert_eq!(with.indices[..without.indices.len()], without.indices[..]);
    assert_eq!(with.colour.len(), with.positions.len() / 3 * 4);
    assert!(with.colour[..4 * n0].iter().all(|&v| v == 0), "the faces stay paper");
    let at = |v: u32| [0, 1, 2].map(|a| with.positions[3 * v as usize + a] as f64);
    let mut area = 0.0;
    for t in with.indices[without.indices.len()..].chunks(3) {
        let (a, b, e) = (at(t[0]), at(t[1]), at(t[2]));
        assert!(t.iter().all(|&v| v as usize >= n0 && with.colour[4 * v as usize + 3] == 255));
        assert!(
            [a, b, e].iter().all(|p| (p[2] - mesh::LIFT_MM).abs() < 1e-4),
            "just above the ground"
        );
        area += ((b[0] - a[0]) * (e[1] - a[1]) - (e[0] - a[0]) * (b[1] - a[1])).abs() / 2.0;
    }
    let k = l.sheet.mm_per_cell;
    let glyphs: f64 = l
        .message
        .as_ref()
        .unwrap()
        .glyphs
        .iter()
        .map(|g| {
            let a: Vec<f64> = g.contours.iter().map(|c| stencil::area2(c) / 2.0).collect();
            let outer = a.iter().copied().max_by(|x, y| x.abs().total_cmp(&y.abs())).unwrap();
            a.iter().sum::<f64>() * outer.signum()
        })
        .sum::<f64>()
        * k
        * k;
    assert!(
        area > 0.97 * glyphs && area < 1.001 * glyphs,
        "{area} mm² of triangles, {glyphs} mm² of glyphs"
    );
}

#[test]
fn the_position_reads_from_json_as_a_name_or_mm() {
    let read = |j: &str| serde_json::from_str::<Options>(j).map(|o| o.message_position);
    assert_eq!(read(r#"{"messagePosition": 12.5}"#).unwrap(), MessagePosition::Mm(12.5));
    assert_eq!(
        read(r#"{"messagePosition": "fold"}"#).unwrap(),
        MessagePosition::Place(crate::options::MessagePlace::Fold)
    );
    assert_eq!(read("{}").unwrap(), MessagePosition::default());
    let e = read(r#"{"messagePosition": "middle"}"#).unwrap_err().to_string();
    assert!(e.contains("unknown message position 'middle'"), "{e}");
    let o: Options = serde_json::from_str(
        r#"{"message": "Hi", "messageOn": "backdrop", "messageMode": "stencil", "messageSize": 9}"#,
    )
    .unwrap();
    assert_eq!(
        (o.message_on, o.message_mode, o.message_size),
        (MessageOn::Backdrop, MessageMode::Stencil, 9.0)
    );
}

/// Every character the font has, alone at 6 mm, cuts as a stencil: pieces without holes,
/// apart from each other, covering the glyph less its bridges.
#[test]
fn every_character_of_the_font_cuts_as_a_stencil() {
    let chars: String =
        (' '..='~').chain('\u{a1}'..='\u{ff}').filter(|c| !c.is_control()).collect();
    let mut failed = Vec::new();
    for ch in chars.chars().filter(|c| *c != ' ') {
        let g = set_text(&ch.to_string(), 6.0).unwrap();
        if g.is_empty() {
            continue;
        }
        if "Çç".contains(ch) {
            // Composite: the cedilla overlaps the c.
            let e = stencil::pieces(&g, 1.0).unwrap_err().to_string();
            assert!(e.contains(&format!("the letter '{ch}' has parts that touch")), "{e}");
            continue;
        }
        match stencil::pieces(&g, stencil::bridge_mm(6.0, 1.0)) {
            Ok(p) => {
                let area: f64 = p.iter().map(|c| stencil::area2(c).abs() / 2.0).sum();
                let a: Vec<f64> = g[0].contours.iter().map(|c| stencil::area2(c) / 2.0).collect();
                let outer = a.iter().copied().max_by(|x, y| x.abs().total_cmp(&y.abs())).unwrap();
                let whole = a.iter().sum::<f64>() * outer.signum();
                // '$' loses most: two small counters, two strips across a narrow glyph.
                if !(area <= whole + 1e-6 && area > 0.5 * whole) {
                    failed.push(format!("{ch}: {area:.2} of {whole:.2} mm²"));
                }
            }
            Err(e) => failed.push(format!("{ch}: {e}")),
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// Random text, printable or not, is either refused or placed: never a panic.
#[test]
fn random_text_is_refused_or_placed_never_a_panic() {
    let mut rng = crate::test_util::Lcg(24);
    let pool: Vec<char> = "aZ09 ,.!?éßØ@%&\n\r\t\u{0}\u{301}Ω☃😀~".chars().collect();
    let layout = card(&Options { resolution: 32, ..Default::default() }).unwrap().layout;
    for _ in 0..200 {
        let n = rng.below(12) as usize;
        let text: String = (0..n).map(|_| pool[rng.below(pool.len() as u64) as usize]).collect();
        let o = Options {
            message: text,
            message_size: [1.0, 3.0, 6.0, 30.0, 80.0][rng.below(5) as usize],
            message_mode: if rng.below(2) == 0 { MessageMode::Print } else { MessageMode::Stencil },
            ..Default::default()
        };
        if o.validate().is_ok() {
            let _ = place(&layout, &o);
        }
    }
}

/// A stencil's pieces are counted in what the card costs to cut; a printed message is not.
#[test]
fn a_stencil_adds_its_cuts_to_the_cost() {
    let c = card(&options("OBA", MessageOn::Ground, MessageMode::Stencil)).unwrap();
    let mut bare = c.layout.clone();
    let pieces = bare.message.take().unwrap().pieces;
    let (with, without) = (crate::cost::cost(&c.layout), crate::cost::cost(&bare));
    assert_eq!(with.cut_lines, without.cut_lines + pieces.len());
    let k = c.layout.sheet.mm_per_cell;
    let len: f64 = pieces
        .iter()
        .map(|p| (0..p.len()).map(|i| dist(p[i], p[(i + 1) % p.len()])).sum::<f64>() * k)
        .sum();
    assert!((with.cut_length_mm - without.cut_length_mm - len).abs() < 1e-6);
    assert!(with.hand_minutes > without.hand_minutes);
    let p = card(&options("OBA", MessageOn::Ground, MessageMode::Print)).unwrap();
    assert_eq!(
        p.cost,
        crate::cost::cost(&{
            let mut l = p.layout.clone();
            l.message = None;
            l
        })
    );
}

/// On the backdrop the view's triangles stand just in front of it (y = the lift) and above
/// the fold, stencil pieces included.
#[test]
fn the_folded_mesh_puts_a_backdrop_message_in_front_of_the_backdrop() {
    let c = card(&options("Hi O", MessageOn::Backdrop, MessageMode::Stencil)).unwrap();
    let l = &c.layout;
    let mut bare = l.clone();
    bare.message = None;
    let n0 = crate::folded::folded_mesh(&bare, None).positions.len() / 3;
    let m = crate::folded::folded_mesh(l, None);
    let extra = &m.positions[3 * n0..];
    let pieces: usize = l.message.as_ref().unwrap().pieces.iter().map(|p| p.len()).sum();
    assert_eq!(extra.len(), 3 * pieces);
    for p in extra.chunks(3) {
        assert!((p[1] as f64 - mesh::LIFT_MM).abs() < 1e-4 && p[2] > 0.0, "{p:?}");
    }
    assert!(m.orientation[n0..].iter().all(|&o| o == 1));
    assert!(m.patch[n0..].iter().all(|&p| p == l.backdrop));
}

/// The prefix-sum test of a box agrees with looking at each face near it.
#[test]
fn the_quick_free_cells_test_agrees_with_the_faces() {
    let c = card(&Options { resolution: 32, ..Default::default() }).unwrap();
    let l = &c.layout;
    let mut rng = crate::test_util::Lcg(7);
    let (w, h) = (l.sheet.width_mm, l.sheet.height_mm);
    for on in [MessageOn::Ground, MessageOn::Backdrop] {
        let free = FreeCells::new(l, on);
        let (mut yes, mut no) = (0, 0);
        for _ in 0..2000 {
            let x0 = rng.below(w as u64) as f64 + 0.37;
            let y0 = rng.below(h as u64) as f64 + 0.61;
            let r = [x0, y0, x0 + rng.below(40) as f64 + 0.5, y0 + rng.below(30) as f64 + 0.5];
            let (p, q) = (l.sheet.to_cells([r[0], r[1]]), l.sheet.to_cells([r[2], r[3]]));
            let cells: Vec<_> = cells_near(l, [p[0], p[1], q[0], q[1]]).collect();
            let want = !cells.is_empty() && cells.iter().all(|&(i, m)| flat(l, i, m, on));
            assert_eq!(free.clear(l, r), want, "{on:?} {r:?}");
            if want {
                yes += 1;
            } else {
                no += 1;
            }
        }
        assert!(yes > 50 && no > 50, "both answers tried: {yes} / {no}");
    }
}
