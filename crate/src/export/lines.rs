//! Machine-ready lines (DESIGN §6, issue 24): what every export draws, in sheet millimetres
//! (x right, y down). Straight runs of a cut are one segment — a vertex lying on the straight
//! segment between the vertices kept around it (within [`STRAIGHT_TOL_MM`]) is dropped, no
//! point moves, and corners and junctions (where another cut or a fold meets the line) stay
//! — and fold lines may be written as perforations, dashed cuts with a gap at each end and
//! at each junction ([`Perforation`]).

use crate::error::{Error, Result};
use crate::layout::Layout;
use crate::options::MessageMode;
use std::collections::HashMap;

/// How far (mm) a vertex may lie off the straight segment between its kept neighbours and
/// still be dropped: exact collinearity, up to floating-point rounding.
pub const STRAIGHT_TOL_MM: f64 = 1e-6;

/// The lines of a layout in sheet mm: cut polylines (straight runs merged) and fold segments.
#[derive(Debug, Clone, Default)]
pub struct SheetLines {
    pub cuts: Vec<Vec<[f64; 2]>>,
    pub mountains: Vec<[[f64; 2]; 2]>,
    pub valleys: Vec<[[f64; 2]; 2]>,
}

/// A point's key: its integer thousandths of a mm (the resolution of every export).
fn key(p: [f64; 2]) -> (i64, i64) {
    ((p[0] * 1000.0).round() as i64, (p[1] * 1000.0).round() as i64)
}

/// The layout's lines in sheet mm, cuts with their straight runs as single segments.
pub fn sheet_lines(layout: &Layout) -> SheetLines {
    let sheet = &layout.sheet;
    let seg = |s: &[[f64; 2]; 2]| [sheet.to_mm(s[0]), sheet.to_mm(s[1])];
    let mountains: Vec<_> = layout.mountains.iter().map(seg).collect();
    let valleys: Vec<_> = layout.valleys.iter().map(seg).collect();
    let raw: Vec<Vec<[f64; 2]>> = layout
        .cuts
        .iter()
        .filter(|c| c.len() >= 2)
        .map(|c| c.iter().map(|p| sheet.to_mm(*p)).collect())
        .collect();
    // Junctions: the ends of every line, and any vertex more than one cut passes through.
    let mut seen: HashMap<(i64, i64), u32> = HashMap::new();
    for c in &raw {
        let closed = key(c[0]) == key(c[c.len() - 1]);
        let inner = if closed { &c[..c.len() - 1] } else { &c[1..c.len() - 1] };
        for p in inner {
            *seen.entry(key(*p)).or_default() += 1;
        }
        if !closed {
            for p in [c[0], c[c.len() - 1]] {
                *seen.entry(key(p)).or_default() += 2;
            }
        }
    }
    for s in mountains.iter().chain(&valleys) {
        for p in s {
            *seen.entry(key(*p)).or_default() += 2;
        }
    }
    let on_fold = FoldIndex::new(mountains.iter().chain(&valleys));
    let junction = |p: [f64; 2]| seen.get(&key(p)).is_some_and(|&n| n >= 2) || on_fold.contains(p);
    let mut cuts: Vec<Vec<[f64; 2]>> = raw.iter().map(|c| straight_runs(c, junction)).collect();
    // A stencil message's pieces (DESIGN §6.2): closed cuts, the first point repeated.
    if let Some(m) = layout.message.as_ref().filter(|m| m.mode == MessageMode::Stencil) {
        cuts.extend(m.outlines_mm(layout).into_iter().filter(|c| !c.is_empty()).map(|mut c| {
            c.push(c[0]);
            c
        }));
    }
    SheetLines { cuts, mountains, valleys }
}

/// The fold segments, to find the cut vertices lying on one (where a cut crosses a fold):
/// horizontal folds (all of them: a vertex on a fold line moves only along it) by their y in
/// thousandths of a mm, others in a list.
struct FoldIndex {
    rows: HashMap<i64, Vec<(f64, f64)>>,
    others: Vec<[[f64; 2]; 2]>,
}

impl FoldIndex {
    fn new<'a>(folds: impl Iterator<Item = &'a [[f64; 2]; 2]>) -> Self {
        let mut ix = FoldIndex { rows: HashMap::new(), others: Vec::new() };
        for f in folds {
            let (ya, yb) = (key(f[0]).1, key(f[1]).1);
            if ya == yb {
                let (a, b) = (f[0][0].min(f[1][0]), f[0][0].max(f[1][0]));
                ix.rows.entry(ya).or_default().push((a, b));
            } else {
                ix.others.push(*f);
            }
        }
        ix
    }

    fn contains(&self, p: [f64; 2]) -> bool {
        let eps = 1e-3;
        if let Some(row) = self.rows.get(&key(p).1) {
            if row.iter().any(|&(a, b)| p[0] >= a - eps && p[0] <= b + eps) {
                return true;
            }
        }
        self.others.iter().any(|f| {
            let d = [f[1][0] - f[0][0], f[1][1] - f[0][1]];
            let len = d[0].hypot(d[1]).max(1e-12);
            let e = [p[0] - f[0][0], p[1] - f[0][1]];
            let s = (d[0] * e[0] + d[1] * e[1]) / len;
            (d[0] * e[1] - d[1] * e[0]).abs() / len <= eps && s >= -eps && s <= len + eps
        })
    }
}

/// Whether the points strictly between `run[0]` and its last point lie on the segment
/// joining them (within [`STRAIGHT_TOL_MM`]) in order, each strictly inside it.
fn is_straight(run: &[[f64; 2]]) -> bool {
    let (a, c) = (run[0], run[run.len() - 1]);
    let d = [c[0] - a[0], c[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    if len2 <= STRAIGHT_TOL_MM * STRAIGHT_TOL_MM {
        return false;
    }
    let len = len2.sqrt();
    let mut last_t = 0.0;
    for b in &run[1..run.len() - 1] {
        let e = [b[0] - a[0], b[1] - a[1]];
        let off = (d[0] * e[1] - d[1] * e[0]).abs() / len;
        let t = (d[0] * e[0] + d[1] * e[1]) / len2;
        if off > STRAIGHT_TOL_MM || t <= last_t || t >= 1.0 {
            return false;
        }
        last_t = t;
    }
    true
}

/// The polyline `c` without the vertices on a straight run: a vertex is dropped when it and
/// every vertex dropped since the last kept one lie on the segment from that kept vertex to
/// the next one, and `keep` does not hold it (a junction). Ends stay; no point moves.
pub fn straight_runs(c: &[[f64; 2]], keep: impl Fn([f64; 2]) -> bool) -> Vec<[f64; 2]> {
    if c.len() <= 2 {
        return c.to_vec();
    }
    let mut out = vec![c[0]];
    let mut start = 0;
    for j in 1..c.len() - 1 {
        if keep(c[j]) || !is_straight(&c[start..=j + 1]) {
            out.push(c[j]);
            start = j;
        }
    }
    out.push(c[c.len() - 1]);
    out
}

/// Fold lines as perforations: dashes of `dash_mm` cut, `gap_mm` of paper between them, and a
/// gap of at least `gap_mm` at each end of a fold and at each junction on it (DESIGN §6), so
/// the paper never tears through where lines meet.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Perforation {
    pub dash_mm: f64,
    pub gap_mm: f64,
}

impl Perforation {
    /// Card stock up to about 250 g/m²: 1.5 mm cut, 1 mm paper.
    pub const CARD: Perforation = Perforation { dash_mm: 1.5, gap_mm: 1.0 };
    /// Heavy card (300 g/m² and up): longer cuts, 3 mm cut, 1 mm paper.
    pub const HEAVY_CARD: Perforation = Perforation { dash_mm: 3.0, gap_mm: 1.0 };
    /// Paper (80–160 g/m²): short cuts, wide bridges, 1 mm cut, 1.5 mm paper.
    pub const PAPER: Perforation = Perforation { dash_mm: 1.0, gap_mm: 1.5 };

    /// `DASH,GAP` in mm, or a preset name (`card`, `heavy`, `paper`).
    pub fn parse(s: &str) -> Result<Self> {
        let p = match s.trim() {
            "card" => Self::CARD,
            "heavy" => Self::HEAVY_CARD,
            "paper" => Self::PAPER,
            t => {
                let bad = || {
                    Error::options(format!(
                        "perforation '{s}': give DASH,GAP in mm (for example 1.5,1) or a preset: card (1.5,1), heavy (3,1), paper (1,1.5)"
                    ))
                };
                let (d, g) = t.split_once(',').ok_or_else(bad)?;
                let num = |v: &str| v.trim().parse::<f64>().map_err(|_| bad());
                Perforation { dash_mm: num(d)?, gap_mm: num(g)? }
            }
        };
        p.check()?;
        Ok(p)
    }

    /// Dash and gap finite, each 0.1 to 100 mm.
    pub fn check(&self) -> Result<()> {
        for (name, v) in [("dash", self.dash_mm), ("gap", self.gap_mm)] {
            if !(v.is_finite() && (0.1..=100.0).contains(&v)) {
                return Err(Error::options(format!(
                    "perforation {name} {v} mm: give 0.1 to 100 mm"
                )));
            }
        }
        Ok(())
    }

    /// The dashes of the straight piece a–b: as many whole dashes as fit with a gap of at
    /// least `gap_mm` at both ends and exactly `gap_mm` between them, centred (the two end
    /// gaps equal). None when the piece is too short for one dash.
    pub fn dashes(&self, a: [f64; 2], b: [f64; 2], out: &mut Vec<[[f64; 2]; 2]>) {
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = d[0].hypot(d[1]);
        let (dash, gap) = (self.dash_mm, self.gap_mm);
        // n dashes take n·dash + (n − 1)·gap, plus a gap at each end.
        let n = ((len - gap) / (dash + gap) + 1e-9).floor();
        if n.is_nan() || n < 1.0 {
            return;
        }
        let end = (len - n * dash - (n - 1.0) * gap) / 2.0;
        let at = |s: f64| [a[0] + d[0] * s / len, a[1] + d[1] * s / len];
        for k in 0..n as usize {
            let s = end + k as f64 * (dash + gap);
            out.push([at(s), at(s + dash)]);
        }
    }

    /// The dashes of every fold in `folds`, each fold first split at the junctions on it:
    /// the vertices of `cuts` and the ends of `others` (and of the other folds) that lie
    /// on it.
    pub fn perforate(
        &self,
        folds: &[[[f64; 2]; 2]],
        others: &[[[f64; 2]; 2]],
        cuts: &[Vec<[f64; 2]>],
    ) -> Vec<[[f64; 2]; 2]> {
        let points: Vec<[f64; 2]> = cuts
            .iter()
            .flatten()
            .copied()
            .chain(folds.iter().chain(others).flatten().copied())
            .collect();
        let mut out = Vec::new();
        for f in folds {
            let (a, b) = (f[0], f[1]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let len = d[0].hypot(d[1]);
            if len <= STRAIGHT_TOL_MM {
                continue;
            }
            let (lo, hi) = ([a[0].min(b[0]), a[1].min(b[1])], [a[0].max(b[0]), a[1].max(b[1])]);
            let mut cuts_at: Vec<f64> = points
                .iter()
                .filter(|p| {
                    p[0] >= lo[0] - 1e-3
                        && p[0] <= hi[0] + 1e-3
                        && p[1] >= lo[1] - 1e-3
                        && p[1] <= hi[1] + 1e-3
                })
                .filter_map(|p| {
                    let e = [p[0] - a[0], p[1] - a[1]];
                    let off = (d[0] * e[1] - d[1] * e[0]).abs() / len;
                    let s = (d[0] * e[0] + d[1] * e[1]) / len;
                    (off <= 1e-3 && s > 1e-3 && s < len - 1e-3).then_some(s)
                })
                .collect();
            cuts_at.push(0.0);
            cuts_at.push(len);
            cuts_at.sort_by(f64::total_cmp);
            cuts_at.dedup_by(|x, y| (*x - *y).abs() <= 1e-3);
            let at = |s: f64| [a[0] + d[0] * s / len, a[1] + d[1] * s / len];
            for w in cuts_at.windows(2) {
                self.dashes(at(w[0]), at(w[1]), &mut out);
            }
        }
        out
    }
}

/// One straight piece of line on the sheet, mm: its two ends.
pub type Segment = [[f64; 2]; 2];

/// The folds of `lines` as perforations with `p`: (mountain dashes, valley dashes).
pub fn perforated(lines: &SheetLines, p: &Perforation) -> (Vec<Segment>, Vec<Segment>) {
    (
        p.perforate(&lines.mountains, &lines.valleys, &lines.cuts),
        p.perforate(&lines.valleys, &lines.mountains, &lines.cuts),
    )
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    #[test]
    fn straight_runs_drop_only_vertices_on_the_line() {
        let never = |_: [f64; 2]| false;
        // An L: the corner stays, the points along each arm go.
        let l: Vec<[f64; 2]> =
            (0..=5).map(|k| [k as f64, 0.0]).chain((1..=4).map(|k| [5.0, k as f64])).collect();
        assert_eq!(straight_runs(&l, never), vec![[0.0, 0.0], [5.0, 0.0], [5.0, 4.0]]);
        // A junction in a straight run stays.
        let keep = |p: [f64; 2]| p == [2.0, 0.0];
        assert_eq!(straight_runs(&l, keep), vec![[0.0, 0.0], [2.0, 0.0], [5.0, 0.0], [5.0, 4.0]]);
        // Off the line by more than the tolerance: kept. Within it: dropped.
        let bent = [[0.0, 0.0], [1.0, 1e-5], [2.0, 0.0]];
        assert_eq!(straight_runs(&bent, never).len(), 3);
        let flat = [[0.0, 0.0], [1.0, 1e-7], [2.0, 0.0]];
        assert_eq!(straight_runs(&flat, never).len(), 2);
        // Going back along the line is a corner.
        let back = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.0]];
        assert_eq!(straight_runs(&back, never).len(), 3);
        // A slow curve: each vertex close to its neighbours' chord, but not to the long one.
        let curve: Vec<[f64; 2]> =
            (0..200).map(|k| [k as f64 * 0.01, (k as f64 * 0.01).powi(2) * 1e-3]).collect();
        let s = straight_runs(&curve, never);
        for w in s.windows(2) {
            let run: Vec<_> = curve.iter().filter(|p| p[0] > w[0][0] && p[0] < w[1][0]).collect();
            for p in run {
                let t = (p[0] - w[0][0]) / (w[1][0] - w[0][0]);
                let y = w[0][1] + t * (w[1][1] - w[0][1]);
                assert!((p[1] - y).abs() <= STRAIGHT_TOL_MM, "{p:?} off the segment");
            }
        }
        assert!(s.len() > 10, "the curve keeps its shape: {}", s.len());
        // Diagonal, with rounding noise below the tolerance.
        let diag: Vec<[f64; 2]> = (0..50).map(|k| [0.1 * k as f64, 0.3 * k as f64]).collect();
        assert_eq!(straight_runs(&diag, never).len(), 2);
    }

    #[test]
    fn dashes_have_the_dash_and_gap_and_stop_short_of_the_ends() {
        let p = Perforation { dash_mm: 2.0, gap_mm: 1.0 };
        let mut out = Vec::new();
        p.dashes([0.0, 0.0], [10.0, 0.0], &mut out);
        // 3 dashes take 8 mm; 1 mm at each end.
        assert_eq!(out.len(), 3);
        let xs: Vec<_> = out.iter().map(|d| (d[0][0], d[1][0])).collect();
        for (k, (x0, x1)) in xs.iter().enumerate() {
            assert!((x1 - x0 - 2.0).abs() < 1e-9);
            assert!((x0 - (1.0 + 3.0 * k as f64)).abs() < 1e-9, "{xs:?}");
        }
        out.clear();
        p.dashes([0.0, 0.0], [3.9, 0.0], &mut out);
        assert!(out.is_empty(), "too short for a dash with a gap at both ends");
        // A junction in the middle of a fold: a gap either side of it.
        let fold = [[[0.0, 0.0], [20.0, 0.0]]];
        let cut = vec![vec![[10.0, 0.0], [10.0, 5.0]]];
        let d = p.perforate(&fold, &[], &cut);
        for s in &d {
            let (x0, x1) = (s[0][0].min(s[1][0]), s[0][0].max(s[1][0]));
            assert!(x0 >= 1.0 - 1e-9 && x1 <= 19.0 + 1e-9);
            assert!(x1 <= 9.0 + 1e-9 || x0 >= 11.0 - 1e-9, "{s:?} crosses the junction");
        }
        assert_eq!(d.len(), 6);
    }

    #[test]
    fn perforation_values_are_checked() {
        assert_eq!(Perforation::parse("1.5, 1").unwrap(), Perforation::CARD);
        assert_eq!(Perforation::parse("heavy").unwrap(), Perforation::HEAVY_CARD);
        for bad in ["", "1", "a,b", "0,1", "1,-1", "inf,1", "1,500"] {
            let e = Perforation::parse(bad).unwrap_err();
            assert!(e.message.contains("perforation"), "{bad}: {}", e.message);
        }
    }
}
