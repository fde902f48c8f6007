//! The placement search as it was before the step machine ([`super::step`]): the reference
//! the steps' answer is checked against, bit for bit (tests only).

use super::*;
use crate::options::{Options, UpAxis};

/// `try_one` as it was: the card's score turned by [`TURN_PENALTY`] here.
fn old_try_one(mesh: &Mesh, o: &Options, side: bool) -> Result<Candidate> {
    let mut c = grow(mesh, o)?;
    if side {
        c.score *= TURN_PENALTY;
    }
    Ok(c)
}

/// The search as it was (one function, its rounds grown with `par::map`).
pub fn search_before_steps(mesh: &Mesh, options: &Options, up: Option<UpAxis>) -> Result<Search> {
    options.validate()?;
    let up_axis = up.unwrap_or_else(|| detect_up(mesh));
    let walls = walls(mesh, up_axis);
    let dominant = walls.filter(Walls::dominate);
    // The front rotations (walls dominating) and round 1's rotations.
    let (front, rotations): (Vec<f64>, Vec<f64>) = match dominant {
        Some(w) => {
            let r = turn(w.rotate_deg);
            // 45° off: both quarter turns are as near the file's front; the ranking decides.
            let front = if r == 45.0 { vec![45.0, -45.0] } else { vec![r] };
            let mut all = front.clone();
            let others = [90.0, 180.0, 270.0].iter().chain(&WALL_ALTERNATIVES);
            for d in others {
                let t = turn(r + d);
                if !all.contains(&t) {
                    all.push(t);
                }
            }
            (front, all)
        }
        None => (Vec::new(), ROTATIONS.to_vec()),
    };
    let is_front = |r: f64| {
        if dominant.is_some() {
            front.contains(&r)
        } else {
            let r = r.rem_euclid(360.0);
            r <= 45.0 || r >= 315.0
        }
    };
    // Off the front, a card must score [`TURN_PENALTY`] better: walls dominating, any turn
    // but the front's; otherwise any turn of the file.
    let turned = |r: f64| {
        if dominant.is_some() {
            !front.contains(&r)
        } else {
            r.rem_euclid(360.0) != 0.0
        }
    };
    let base = Options {
        up_axis,
        edits: Default::default(),
        // The coarse rounds compare placements as they come; a fold budget is met at the end.
        max_folds: None,
        // Colour changes no geometry: only the confirmed cards are coloured.
        colour: false,
        ground: 0.0,
        backdrop: 0.0,
        ..options.clone()
    };
    let mut tried = 0;
    let mut last_err = None;
    let mut round1 = Vec::new();
    let tries: Vec<Options> = rotations
        .iter()
        .map(|&rotate_deg| Options {
            resolution: SEARCH_N_ROTATION.min(options.resolution),
            rotate_deg,
            openings: false,
            ..base.clone()
        })
        .collect();
    // The tries of a round are grown in parallel natively (`par`), and taken in this order:
    // the same answer on any number of threads.
    for r in crate::par::map(&tries, |o| old_try_one(mesh, o, turned(o.rotate_deg))) {
        tried += 1;
        match r {
            Ok(c) => round1.push(c),
            Err(e) => last_err = Some(e),
        }
    }
    round1.sort_by(|a, b| a.score.total_cmp(&b.score));
    if round1.is_empty() {
        return Err(last_err.expect("a placement was tried"));
    }
    // The rotation: the best of round 1 on the front (walls dominating: the walls' own, or
    // the better of two 45° off), or within 45° of the file's front.
    let rotation = round1
        .iter()
        .find(|c| is_front(c.rotate_deg))
        .map_or(if dominant.is_some() { front[0] } else { 0.0 }, |c| c.rotate_deg);
    // Round 2: every depth of that rotation at the full resolution (a coarse card does not
    // always foretell the fine one: region growing can lay a short building flat at one
    // resolution and not at another, and a depth that saves folds on a coarse grid may not
    // on the fine one), and the plain placement (the file as it is) when the walls do not
    // set the front.
    let full = Options {
        resolution: options.resolution,
        max_folds: options.max_folds,
        colour: options.colour,
        ..base.clone()
    };
    let plain =
        Options { rotate_deg: if dominant.is_some() { rotation } else { 0.0 }, ..full.clone() };
    let mut picks = vec![plain.clone()];
    for &backdrop in &BACKDROPS {
        for &ground in &GROUNDS {
            picks.push(Options { rotate_deg: rotation, backdrop, ground, ..full.clone() });
        }
    }
    let mut confirmed: Vec<Candidate> = Vec::new();
    let mut distinct: Vec<Options> = Vec::new();
    for o in picks {
        if !distinct.contains(&o) {
            distinct.push(o);
        }
    }
    for r in crate::par::map(&distinct, |o| old_try_one(mesh, o, turned(o.rotate_deg))) {
        tried += 1;
        match r {
            Ok(c) => confirmed.push(c),
            Err(e) => last_err = Some(e),
        }
    }
    if confirmed.is_empty() {
        return Err(last_err.expect("a placement was tried"));
    }
    // A placement only replaces the plain one if its card is no further from its visible
    // surface either (the mean deviation of Eq. 3 per base face, in mm on the sheet).
    let e_mm = |c: &Candidate| {
        c.card
            .as_ref()
            .map_or(f64::INFINITY, |k| k.fidelity.mean_deviation * k.layout.sheet.mm_per_cell)
    };
    let plain_e = confirmed.iter().find(|c| c.apply(&full) == plain).map(e_mm);
    confirmed.sort_by(|a, b| {
        let bad = |c: &Candidate| plain_e.is_some_and(|p| e_mm(c) > p * E_TOLERANCE);
        bad(a).cmp(&bad(b)).then(a.score.total_cmp(&b.score))
    });
    // A card that is simpler and closer never loses: while a confirmed card has fewer folds
    // and a lower view deviation than the first, the best-scored such card comes first (the
    // folds fall each time, so this ends).
    while let Some(i) = (1..confirmed.len())
        .filter(|&i| dominates(&confirmed[i], &confirmed[0]))
        .min_by(|&i, &j| confirmed[i].score.total_cmp(&confirmed[j].score))
    {
        let c = confirmed.remove(i);
        confirmed.insert(0, c);
    }
    // Alternatives: the next two depths, then the other sides and turns of round 1 (with
    // their coarse cards), then the remaining depths.
    let mut all: Vec<Candidate> = confirmed.drain(..1).collect();
    let rest: Vec<Candidate> = confirmed.drain(..2.min(confirmed.len())).collect();
    let others = round1.into_iter().filter(|c| !is_front(c.rotate_deg));
    for c in rest.into_iter().chain(others).chain(confirmed) {
        if all.len() > ALTERNATIVES {
            break;
        }
        all.push(c);
    }
    Ok(Search { up_axis, candidates: all, walls, tried, ms: 0.0 })
}

/// The figures of a search that must not change, with every card's exact outcome.
fn fingerprint(s: &Search) -> Vec<String> {
    let mut out = vec![format!("{:?} {:?} {}", s.up_axis, s.walls, s.tried)];
    for c in &s.candidates {
        let card = c.card.as_ref().expect("each candidate has its card");
        assert!(card.report.ok, "the verifier passed the card: {:?}", card.report.problems);
        out.push(format!(
            "{:?} {} {} {} {:x} {} {:x} {} {:?} {:?} {:x}",
            c.up_axis,
            c.rotate_deg,
            c.ground,
            c.backdrop,
            c.score.to_bits(),
            c.folds,
            c.hand_minutes.to_bits(),
            c.resolution,
            c.view,
            card.budget,
            c.e_mm.to_bits()
        ));
        out.push(crate::export::svg(&card.layout, crate::options::SvgStyle::Print, ""));
    }
    out
}

/// The step machine driven natively gives the answer the search gave before it, bit for bit
/// (placements, scores, folds, view deviations, every card's layout), on one thread and on
/// four; and driven one try at a time with every try and candidate sent through JSON (as the
/// page's pool sends them through postMessage), the same placements. A building (its
/// walls set the front) and a model without walls (every rotation tried).
#[test]
fn the_steps_give_the_answer_the_search_gave_before_on_one_thread_and_four() {
    let models = [
        ("eaves house", crate::sample::eaves_house(), 48, Some(60)),
        ("blob", crate::sample::organic(4_000), 40, None),
    ];
    for (name, mesh, resolution, max_folds) in models {
        let o = Options { resolution, max_folds, ..Default::default() };
        let on = |threads: usize, f: &(dyn Fn() -> Search + Sync)| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(f)
        };
        // As before the outlines: the confirmed cards on the grid's cut lines too (with the
        // outlines they are also laid out on the model's, `Candidate::delivered_mm`).
        let grid_cuts = Options { outlines: false, ..o.clone() };
        let before = fingerprint(&on(4, &|| search_before_steps(&mesh, &grid_cuts, None).unwrap()));
        for threads in [1, 4] {
            let now = fingerprint(&on(threads, &|| search(&mesh, &grid_cuts, None).unwrap()));
            assert_eq!(now, before, "{name} on {threads} threads");
        }
        // One try at a time, each outcome through JSON and back (its card dropped).
        let plan = plan(&mesh, &o, None).unwrap();
        let plan: Plan = serde_json::from_str(&serde_json::to_string(&plan).unwrap()).unwrap();
        let mut rounds: Vec<Vec<Result<Candidate>>> = Vec::new();
        let s = loop {
            match step(&plan, &rounds).unwrap() {
                Step::Grow(tries) => rounds.push(
                    tries
                        .iter()
                        .map(|t| {
                            let t: Options =
                                serde_json::from_str(&serde_json::to_string(t).unwrap()).unwrap();
                            let c = grow(&mesh, &t)?;
                            assert!(c.card.as_ref().unwrap().report.ok);
                            Ok(serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap())
                        })
                        .collect(),
                ),
                Step::Done(s, _) => break s,
            }
        };
        // JSON text (serde_json without `float_roundtrip`) may move a figure by an ulp or
        // two; postMessage and serde_wasm_bindgen carry the doubles as they are.
        let light = |s: &Search| -> Vec<(f64, f64, f64, usize)> {
            s.candidates.iter().map(|c| (c.rotate_deg, c.ground, c.backdrop, c.folds)).collect()
        };
        let native = search(&mesh, &o, None).unwrap();
        assert_eq!(light(&s), light(&native), "{name} through JSON");
        for (a, b) in s.candidates.iter().zip(&native.candidates) {
            assert!((a.score - b.score).abs() <= 1e-12 * b.score.abs(), "{name}: {a:?} {b:?}");
        }
        assert_eq!(s.tried, native.tried);
    }
}

/// A round whose tries all failed fails the search with the last try's error (the page shows
/// it and keeps the card on screen); a round with the wrong number of outcomes is refused
/// with a message that says so.
#[test]
fn failed_tries_fail_the_search_with_their_error() {
    let mesh = crate::sample::eaves_house();
    let o = Options { resolution: 40, ..Default::default() };
    let plan = plan(&mesh, &o, None).unwrap();
    let Step::Grow(tries) = step(&plan, &[]).unwrap() else { panic!("round 1 first") };
    let failed: Vec<Result<Candidate>> =
        tries.iter().map(|_| Err(Error::internal("the worker stopped"))).collect();
    let e = step(&plan, &[failed]).unwrap_err();
    assert_eq!(e.message, "the worker stopped");
    // One try of round 1 failing is skipped, as natively.
    let mut round1: Vec<Result<Candidate>> = tries.iter().map(|t| grow(&mesh, t)).collect();
    round1[1] = Err(Error::internal("the worker stopped"));
    let Step::Grow(tries2) = step(&plan, &[round1.clone()]).unwrap() else { panic!("round 2") };
    let e = step(&plan, &[round1, vec![]]).unwrap_err();
    assert!(e.message.contains(&format!("0 outcomes for {} tries", tries2.len())), "{}", e.message);
}
