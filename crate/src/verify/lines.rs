//! Check 4: folds (with their kind) and cuts follow from the joins and must match the claimed
//! lines.

use super::faces::Cells;
use super::patches::Topology;
use super::sheet::{
    fmt_pt, hedge_name, vedge_name, Sheet, C_CUT, C_MOUNTAIN, C_VALLEY, E_BORDER, E_CUT, E_FLAT,
    E_MISSING, E_MOUNTAIN, E_VALLEY,
};
use super::{Cat, Problems, Report, CLAIM_TOL, TOL};
use crate::layout::Layout;

pub(super) fn check_lines(
    layout: &Layout,
    sh: &Sheet,
    cells: &Cells,
    topo: &Topology,
    pr: &mut Problems,
    report: &mut Report,
    name: &dyn Fn(u32) -> String,
) {
    let mut hclaim = vec![0u8; sh.hedges()];
    let mut vclaim = vec![0u8; sh.vedges()];
    let pair_of_h = |i: i64, m: i64| -> String {
        let (a, b) = (topo.patch_of[sh.cell(i, m - 1)], topo.patch_of[sh.cell(i, m)]);
        if a == b {
            format!("inside {}", name(a))
        } else {
            format!("between {} and {}", name(a), name(b))
        }
    };
    let pair_of_v = |i: i64, m: i64| -> String {
        let (a, b) = (topo.patch_of[sh.cell(i - 1, m)], topo.patch_of[sh.cell(i, m)]);
        if a == b {
            format!("inside {}", name(a))
        } else {
            format!("between {} and {}", name(a), name(b))
        }
    };
    // A vertex on a fold line moves only along X (paper §5.3): its image lies on both planes.
    let mut on_fold = vec![false; sh.vertices()];
    for i in 0..sh.nx as i64 {
        for m in sh.m_min..=sh.m_end {
            match topo.h[sh.hedge(i, m)] {
                E_MOUNTAIN => report.mountains += 1,
                E_VALLEY => report.valleys += 1,
                E_CUT => report.cuts += 1,
                _ => continue,
            }
            if topo.h[sh.hedge(i, m)] != E_CUT {
                on_fold[sh.vertex(i, m)] = true;
                on_fold[sh.vertex(i + 1, m)] = true;
            }
        }
    }
    report.cuts += topo.v.iter().filter(|&&k| k == E_CUT).count();
    report.folds = report.mountains + report.valleys;
    for i in 0..=sh.nx as i64 {
        for m in sh.m_min..=sh.m_end {
            let p = cells.vpos[sh.vertex(i, m)];
            if p[0].is_nan() {
                continue;
            }
            if on_fold[sh.vertex(i, m)] && (p[1] - m as f64).abs() > TOL {
                pr.add(Cat::Vertex, || {
                    format!(
                        "lattice vertex ({i}, {m}) lies on a fold line but moved off it, to {} (it \
                         may move only along X)",
                        fmt_pt(p)
                    )
                });
            }
            let off_x = (i == 0 || i as usize == sh.nx) && (p[0] - i as f64).abs() > TOL;
            let off_s = (m == sh.m_min || m == sh.m_end) && (p[1] - m as f64).abs() > TOL;
            if off_x || off_s {
                pr.add(Cat::Vertex, || {
                    format!(
                        "lattice vertex ({i}, {m}) on the sheet's border moved off it, to {}",
                        fmt_pt(p)
                    )
                });
            }
        }
    }

    // Claimed points sit where the faces put their lattice vertex.
    let check_point = |p: [f64; 2],
                       what: &dyn Fn() -> String,
                       pr: &mut Problems|
     -> Option<(i64, i64)> {
        let Some((i, m)) = sh.snap(p) else {
            pr.add(Cat::Claim, || format!("{}: point {} is not on the sheet", what(), fmt_pt(p)));
            return None;
        };
        let q = cells.vpos[sh.vertex(i, m)];
        if !q[0].is_nan() && ((q[0] - p[0]).abs() > CLAIM_TOL || (q[1] - p[1]).abs() > CLAIM_TOL) {
            pr.add(Cat::Claim, || {
                format!(
                    "{}: point {} is not where the faces put lattice vertex ({i}, {m}), {}",
                    what(),
                    fmt_pt(p),
                    fmt_pt(q)
                )
            });
        }
        Some((i, m))
    };

    // Claimed folds: merged straight runs along a row line.
    for (kind, bit, segs) in
        [(E_MOUNTAIN, C_MOUNTAIN, &layout.mountains), (E_VALLEY, C_VALLEY, &layout.valleys)]
    {
        let kname = if kind == E_MOUNTAIN { "mountain" } else { "valley" };
        for (si, seg) in segs.iter().enumerate() {
            let what = || format!("{kname} segment #{si}");
            let a = check_point(seg[0], &what, pr);
            let b = check_point(seg[1], &what, pr);
            let (Some(a), Some(b)) = (a, b) else { continue };
            if a.1 != b.1 || a.0 == b.0 {
                pr.add(Cat::Claim, || {
                    if a == b {
                        format!("{}: it has zero length (lattice vertex {a:?})", what())
                    } else if a.0 == b.0 {
                        format!(
                            "{}: it runs along the column line x = {}, but every hinge is parallel to X",
                            what(),
                            a.0
                        )
                    } else {
                        format!("{}: from {a:?} to {b:?} it does not follow one layout line", what())
                    }
                });
                continue;
            }
            let m = a.1;
            for i in a.0.min(b.0)..a.0.max(b.0) {
                let e = sh.hedge(i, m);
                hclaim[e] |= bit;
                let k = topo.h[e];
                if k == kind || k == E_MISSING {
                    continue;
                }
                pr.add(Cat::Claim, || {
                    let why = match k {
                        E_BORDER => "it is the sheet's border".to_string(),
                        E_FLAT => {
                            format!("the faces there are coplanar and joined, {}", pair_of_h(i, m))
                        }
                        E_CUT => {
                            format!("the faces there are not joined (a cut), {}", pair_of_h(i, m))
                        }
                        _ => format!(
                            "the geometry makes a {} there, {}",
                            if k == E_MOUNTAIN { "mountain" } else { "valley" },
                            pair_of_h(i, m)
                        ),
                    };
                    format!("{} claims a {kname} fold on {}, but {why}", what(), hedge_name(i, m))
                });
            }
        }
    }

    // Claimed cuts: polylines through consecutive lattice vertices.
    for (ci, poly) in layout.cuts.iter().enumerate() {
        let what = || format!("cut polyline #{ci}");
        if poly.len() < 2 {
            pr.add(Cat::Claim, || format!("{}: it has {} point(s)", what(), poly.len()));
            continue;
        }
        let mut prev: Option<(i64, i64)> = None;
        for p in poly {
            let cur = check_point(*p, &what, pr);
            if let (Some(a), Some(b)) = (prev, cur) {
                let (di, dm) = (b.0 - a.0, b.1 - a.1);
                if di.abs() + dm.abs() != 1 {
                    pr.add(Cat::Claim, || {
                        format!(
                            "{}: the step from lattice vertex {a:?} to {b:?} does not join \
                             neighbouring lattice vertices",
                            what()
                        )
                    });
                } else {
                    let row_line = dm == 0;
                    let (i, m) = if row_line { (a.0.min(b.0), a.1) } else { (a.0, a.1.min(b.1)) };
                    let k = if row_line {
                        let e = sh.hedge(i, m);
                        hclaim[e] |= C_CUT;
                        topo.h[e]
                    } else {
                        let e = sh.vedge(i, m);
                        vclaim[e] |= C_CUT;
                        topo.v[e]
                    };
                    if k != E_CUT && k != E_MISSING {
                        pr.add(Cat::Claim, || {
                            let label = if row_line { hedge_name(i, m) } else { vedge_name(i, m) };
                            // Border edges have a face on one side only.
                            let pair = match (k, row_line) {
                                (E_BORDER, _) => String::new(),
                                (_, true) => pair_of_h(i, m),
                                (_, false) => pair_of_v(i, m),
                            };
                            let why = match k {
                                E_BORDER => "it is the sheet's border".to_string(),
                                E_FLAT => {
                                    format!("the faces there are coplanar and joined, {pair}")
                                }
                                _ => format!(
                                    "the faces there are joined by a {} fold, {pair}",
                                    if k == E_MOUNTAIN { "mountain" } else { "valley" }
                                ),
                            };
                            format!("{} claims a cut on {label}, but {why}", what())
                        });
                    }
                }
            }
            prev = cur;
        }
    }

    // Every fold and every cut is drawn, with the right kind.
    for i in 0..sh.nx as i64 {
        for m in sh.m_min + 1..sh.m_end {
            let e = sh.hedge(i, m);
            let (k, c) = (topo.h[e], hclaim[e]);
            let missing = match k {
                E_MOUNTAIN => c & C_MOUNTAIN == 0,
                E_VALLEY => c & C_VALLEY == 0,
                E_CUT => c & C_CUT == 0,
                _ => false,
            };
            if missing {
                pr.add(Cat::Unclaimed, || {
                    let kn = match k {
                        E_MOUNTAIN => "mountain fold",
                        E_VALLEY => "valley fold",
                        _ => "cut",
                    };
                    format!("the {kn} on {} {} is not drawn", hedge_name(i, m), pair_of_h(i, m))
                });
            }
        }
    }
    for i in 1..sh.nx as i64 {
        for m in sh.m_min..sh.m_end {
            let e = sh.vedge(i, m);
            if topo.v[e] == E_CUT && vclaim[e] & C_CUT == 0 {
                pr.add(Cat::Unclaimed, || {
                    format!("the cut on {} {} is not drawn", vedge_name(i, m), pair_of_v(i, m))
                });
            }
        }
    }
}
