//! `verify::verify_depths`, the check the generator's tries use (the detail pass, the
//! supports), against the verifier itself: on real cards and on thousands of changes made to
//! them — columns copied from a neighbour, cells moved to another depth, cut out — both give
//! the same verdict on the card's lattice layout, and the changes include cards that stand
//! and cards that do not.
#![cfg(not(target_arch = "wasm32"))]

use popup::card::{q_min, Depths, HOLE};
use popup::lattice::Vertices;
use popup::{layout, pipeline, sample, verify, Options};

/// The verifier on `s`'s lattice layout.
fn full(s: &Depths) -> verify::Report {
    verify::verify(&layout::build(s, &Vertices::lattice(s.dims), [210.0, 297.0], 10.0))
}

/// A small deterministic generator (xorshift).
struct Rng(u64);
impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 % n.max(1) as u64) as usize
    }
}

/// One change to card `s`: a run of a column set to the depths of the column beside it, a
/// cell moved to another depth of its row, or a few cells cut out.
fn changed(s: &Depths, r: &mut Rng) -> Depths {
    let d = s.dims;
    let mut t = s.clone();
    let i = 1 + r.below(d.nx - 2);
    let m0 = d.m_min() + 1 + r.below(d.rows() - 2) as i32;
    let len = 1 + r.below(12) as i32;
    let rows = m0..(m0 + len).min(d.m_end() - 1);
    match r.below(3) {
        0 => {
            let j = if r.below(2) == 0 { i - 1 } else { i + 1 };
            for m in rows {
                t.set(i, m, s.get(j, m));
            }
        }
        1 => {
            let (lo, hi) = (q_min(m0), d.q_max(m0));
            t.set(i, m0, lo + r.below((hi - lo + 1) as usize) as i32);
        }
        _ => {
            for m in rows.take(3) {
                t.set(i, m, HOLE);
            }
        }
    }
    t
}

#[test]
fn verify_depths_gives_the_verifiers_verdict_on_cards_and_changes() {
    let models = [
        ("temple", sample::temple()),
        ("house", sample::eaves_house()),
        ("colonnade", sample::colonnade(6)),
        ("deep", sample::deep_building()),
        ("organic", sample::organic(5_000)),
    ];
    let (mut stand, mut fall) = (0, 0);
    for (name, mesh) in models {
        for n in [48, 96] {
            let o = Options { resolution: n, ..Options::default() };
            let card = pipeline::generate_mesh(&mesh, &o, &mut |_, _| {}).expect("a card");
            let s = card.realized;
            let r = verify::verify_depths(&s);
            assert!(r.ok, "{name} N = {n}: {:?}", r.problems);
            assert_eq!((r.patches, r.degrees_of_freedom), (card.report.patches, 0));
            let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ n as u64);
            for k in 0..300 {
                let t = changed(&s, &mut rng);
                let (a, b) = (verify::verify_depths(&t), full(&t));
                assert_eq!(
                    (a.ok, a.patches, a.degrees_of_freedom, a.order_failures.len()),
                    (b.ok, b.patches, b.degrees_of_freedom, b.order_failures.len()),
                    "{name} N = {n}, change {k}: verify_depths {:?} / verify {:?}",
                    a.problems,
                    b.problems
                );
                if a.ok {
                    stand += 1;
                } else {
                    fall += 1;
                }
            }
        }
    }
    // Both verdicts are exercised, each many times.
    assert!(stand >= 300 && fall >= 300, "{stand} changes stand, {fall} do not");
}
