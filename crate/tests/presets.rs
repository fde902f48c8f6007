//! Presets for the tool in hand (issue #13): the fold budgets of `hand` (150) and `cutter`
//! (600) hold on the shared models and on a dense organic model, and the `hand` card stays
//! within 1.5 × the `laser` card's view deviation. Every card goes through the verifier here.

mod common;

use common::{shared, MODELS};
use popup::options::{Options, Preset};
use popup::pipeline::{generate, generate_mesh, Card};
use popup::{sample, verify};

fn checked(c: Card) -> Card {
    let r = verify::verify(&c.layout);
    assert!(r.ok, "the verifier refuses the card: {:?}", r.problems);
    c
}

fn folds(c: &Card) -> usize {
    c.layout.mountains.len() + c.layout.valleys.len()
}

/// The budgets, the minimum feature on the sheet (the 200 k blob of the benchmark, not tested
/// here, keeps three one-column treads of 1.8 mm by hand that no change the verifier accepts
/// removes, DESIGN §3.5), and the view deviation against the laser card's.
fn check(name: &str, make: &dyn Fn(&Options) -> Card) {
    let hand = make(&Preset::Hand.options());
    let cutter = make(&Preset::Cutter.options());
    let laser = make(&Preset::Laser.options());
    assert!(folds(&hand) <= 150, "{name}: hand has {} folds", folds(&hand));
    assert!(folds(&cutter) <= 600, "{name}: cutter has {} folds", folds(&cutter));
    for (p, c) in [("hand", &hand), ("cutter", &cutter)] {
        let b = c.budget.as_ref().expect("a budget");
        assert!(b.met, "{name} {p}: {b:?}");
        assert_eq!(folds(c), c.cost.mountains + c.cost.valleys);
    }
    assert!(laser.budget.is_none());
    for (p, c, mm) in [("hand", &hand, 2.0), ("cutter", &cutter, 1.0)] {
        assert!(c.cost.narrowest_mm >= mm, "{name} {p}: narrowest {} mm", c.cost.narrowest_mm);
    }
    assert!(
        hand.view.mean_mm <= 1.5 * laser.view.mean_mm,
        "{name}: hand {} mm, laser {} mm",
        hand.view.mean_mm,
        laser.view.mean_mm
    );
    // The cost: a cut length wherever there are cut lines, a hand time for every card, and
    // the laser card (the most detail) not much quicker to make than the hand card.
    for c in [&hand, &cutter, &laser] {
        assert!(c.cost.cut_lines == 0 || c.cost.cut_length_mm > 0.0);
        assert!(c.cost.hand_minutes > 0.0);
    }
    assert!(laser.cost.hand_minutes >= hand.cost.hand_minutes * 0.8, "{name}");
}

#[test]
fn the_budgets_hold_on_the_shared_models() {
    for name in MODELS {
        check(name, &|o| checked(generate(&[shared(name)], o).unwrap()));
    }
}

#[test]
fn the_budgets_hold_on_a_dense_organic_model() {
    let mesh = sample::organic(100_000);
    // The plain card at the hand preset's resolution has far more folds: the detail control
    // and the budget did work.
    let plain = Options { resolution: 128, ..Options::default() };
    let before = checked(generate_mesh(&mesh, &plain, &mut |_, _| {}).unwrap());
    assert!(folds(&before) > 150, "{} folds without a budget", folds(&before));
    // A tighter budget is met by widening the features, card after card.
    let tight = Options { max_folds: Some(40), ..Preset::Hand.options() };
    let few = checked(generate_mesh(&mesh, &tight, &mut |_, _| {}).unwrap());
    let b = few.budget.as_ref().unwrap();
    assert!(b.met && b.tries > 1 && b.min_feature_mm > 2.0, "{b:?}");
    assert!(folds(&few) <= 40);
    check("organic", &|o| checked(generate_mesh(&mesh, o, &mut |_, _| {}).unwrap()));
}

#[test]
fn presets_parse_and_options_override_them() {
    assert_eq!(Preset::parse("cutter").unwrap(), Preset::Cutter);
    assert!(Preset::parse("scissors").unwrap_err().message.contains("hand, cutter or laser"));
    let o = Options { resolution: 96, ..Preset::Hand.options() };
    assert_eq!((o.resolution, o.max_folds, o.min_feature_mm), (96, Some(150), 2.0));
    assert_eq!((o.relief_mm, o.min_island_mm2), (1.5, 25.0));
    let bad = Options { relief_mm: -1.0, ..Options::default() };
    assert!(bad.validate().unwrap_err().message.contains("relief"));
    let bad = Options { min_island_mm2: f64::NAN, ..Options::default() };
    assert!(bad.validate().unwrap_err().message.contains("island"));
    let zero = Options { max_folds: Some(0), ..Options::default() };
    assert!(zero.validate().unwrap_err().message.contains("maxFolds"));
}
