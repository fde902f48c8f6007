//! A message on the card (DESIGN §6.2): one or two lines of text set in the embedded font,
//! as glyph outlines on the flat paper of the ground or the backdrop, printed or cut as a
//! stencil.
//!
//! On the sheet (SVG frame, y down) the backdrop lies above the central fold and the ground
//! below it; opened to 90°, a backdrop point's height grows as its sheet y falls, and a ground
//! point comes nearer the viewer as its sheet y grows. So text set the usual way on the sheet
//! (tops towards −y, lines left to right along +x) stands upright on the backdrop and, on the
//! ground, has its tops towards the fold, away from the reader: both read upright from in
//! front of the open card (tested through the faces' 3D corners).

use crate::error::{Error, Result};
use crate::layout::Layout;
use crate::options::{MessageMode, MessageOn, MessagePlace, MessagePosition, Options};
use serde::Serialize;

pub mod mesh;
mod stencil;
#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests;

/// The embedded font: Popup Sans Bold, DejaVu Sans Bold 2.37 cut down to Latin-1 and renamed
/// (Bitstream Vera licence: crate/assets/fonts/LICENSE).
pub const FONT: &[u8] = include_bytes!("../assets/fonts/PopupSans-Bold.ttf");
/// The font's name, for messages.
pub const FONT_NAME: &str = "Popup Sans Bold";
/// Curves are flattened to within this of the true outline, mm.
pub const FLATNESS_MM: f64 = 0.05;
/// Least clearance between the message and any cut, fold or the card's edge, mm (the minimum
/// feature width where that is larger).
pub const CLEARANCE_MM: f64 = 2.0;
/// Lines in a message.
pub const MAX_LINES: usize = 2;
/// Characters in one line.
pub const MAX_CHARS: usize = 80;
/// Cap heights accepted, mm.
pub const SIZE_MM: (f64, f64) = (2.0, 60.0);
/// Step of the search for a clear place, mm.
const STEP_MM: f64 = 0.25;
/// Most steps of that search in each direction.
const MAX_STEPS: usize = 400;

/// One glyph of the message, placed: its closed contours (the last point is not repeated).
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Glyph {
    pub ch: char,
    /// 0 for the first line, 1 for the second.
    pub line: usize,
    /// Contours in layout cells (x, s), filled by the non-zero rule.
    pub contours: Vec<Vec<[f64; 2]>>,
}

/// The message as placed on a card (`Layout::message`), in layout cells.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Message {
    pub on: MessageOn,
    pub mode: MessageMode,
    pub glyphs: Vec<Glyph>,
    /// Stencil: the pieces cut out of the paper, simple polygons apart from each other (so
    /// every counter stays joined to the paper round it); empty when printed.
    pub pieces: Vec<Vec<[f64; 2]>>,
    /// The text's ink box, (x0, s0, x1, s1) in cells.
    pub bounds: [f64; 4],
    /// Distance from the free edge (front of the ground, top of the backdrop) to the ink, mm.
    pub from_edge_mm: f64,
    /// Cap height, mm.
    pub size_mm: f64,
    /// Stencil bridge width, mm (0 when printed).
    pub bridge_mm: f64,
}

impl Message {
    /// Every outline in sheet mm: the glyphs' contours when printed, the pieces as a stencil.
    pub fn outlines_mm(&self, layout: &Layout) -> Vec<Vec<[f64; 2]>> {
        let to = |c: &Vec<[f64; 2]>| c.iter().map(|p| layout.sheet.to_mm(*p)).collect();
        match self.mode {
            MessageMode::Print => {
                self.glyphs.iter().flat_map(|g| g.contours.iter().map(to)).collect()
            }
            MessageMode::Stencil => self.pieces.iter().map(to).collect(),
        }
    }
}

fn font() -> Result<ttf_parser::Face<'static>> {
    ttf_parser::Face::parse(FONT, 0)
        .map_err(|e| Error::internal(format!("the embedded font cannot be read ({e}): a bug")))
}

/// The message's lines, '\r' dropped.
fn lines(text: &str) -> Vec<&str> {
    text.split('\n').map(|l| l.trim_end_matches('\r')).collect()
}

/// Checks the message options: at most two lines, characters the font has, size and place.
pub fn check(o: &Options) -> Result<()> {
    if o.message.is_empty() {
        return Ok(());
    }
    let ls = lines(&o.message);
    if ls.len() > MAX_LINES {
        return Err(Error::options(format!(
            "the message has {} lines: give one or two (one '\\n' between them)",
            ls.len()
        )));
    }
    if ls.iter().all(|l| l.trim().is_empty()) {
        return Err(Error::options(
            "the message is only blank: give some text, or leave the message out",
        ));
    }
    if let Some(l) = ls.iter().find(|l| l.chars().count() > MAX_CHARS) {
        return Err(Error::options(format!(
            "a line of the message has {} characters: at most {MAX_CHARS} fit a card",
            l.chars().count()
        )));
    }
    let face = font()?;
    let mut bad: Vec<char> = Vec::new();
    for c in ls.iter().flat_map(|l| l.chars()) {
        let ok = c == ' ' || (!c.is_control() && face.glyph_index(c).is_some());
        if !ok && !bad.contains(&c) {
            bad.push(c);
        }
    }
    if !bad.is_empty() {
        let named: Vec<String> = bad
            .iter()
            .take(10)
            .map(|&c| {
                if c.is_control() {
                    format!("U+{:04X}", c as u32)
                } else {
                    format!("'{c}' (U+{:04X})", c as u32)
                }
            })
            .collect();
        return Err(Error::options(format!(
            "the message has characters the card's font ({FONT_NAME}: Latin letters, digits and \
             punctuation of Latin-1) cannot draw: {}{}; leave them out or replace them",
            named.join(", "),
            if bad.len() > 10 { ", ..." } else { "" }
        )));
    }
    let s = o.message_size;
    if !(s.is_finite() && (SIZE_MM.0..=SIZE_MM.1).contains(&s)) {
        return Err(Error::options(format!(
            "message size {s} mm is out of range: give the letters' cap height, {} to {} mm",
            SIZE_MM.0, SIZE_MM.1
        )));
    }
    if let MessagePosition::Mm(d) = o.message_position {
        if !(d.is_finite() && d >= 0.0) {
            return Err(Error::options(format!(
                "message position {d} mm is out of range: give 0 mm or more from the card's free edge, or edge or fold"
            )));
        }
    }
    Ok(())
}

/// Flattens a glyph's outline into closed polygons (font units, y up).
struct Flatten {
    tol: f64,
    contours: Vec<Vec<[f64; 2]>>,
    cur: Vec<[f64; 2]>,
}

impl Flatten {
    fn last(&self) -> [f64; 2] {
        self.cur.last().copied().unwrap_or([0.0, 0.0])
    }
    fn finish(&mut self) {
        let mut c = std::mem::take(&mut self.cur);
        while c.len() > 1 && c[0] == c[c.len() - 1] {
            c.pop();
        }
        if c.len() >= 3 {
            self.contours.push(c);
        }
    }
    fn segments(&self, second_difference: f64, factor: f64) -> usize {
        // A curve with |B''| ≤ M strays from its chords of parameter step h by M·h²/8.
        ((factor * second_difference / (8.0 * self.tol)).sqrt().ceil() as usize).clamp(1, 64)
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

impl ttf_parser::OutlineBuilder for Flatten {
    fn move_to(&mut self, x: f32, y: f32) {
        self.finish();
        self.cur.push([x as f64, y as f64]);
    }
    fn line_to(&mut self, x: f32, y: f32) {
        self.cur.push([x as f64, y as f64]);
    }
    fn quad_to(&mut self, x1: f32, y1: f32, x: f32, y: f32) {
        let (p0, p1, p2) = (self.last(), [x1 as f64, y1 as f64], [x as f64, y as f64]);
        let d = dist([p0[0] + p2[0], p0[1] + p2[1]], [2.0 * p1[0], 2.0 * p1[1]]);
        let n = self.segments(d, 2.0);
        for k in 1..=n {
            let t = k as f64 / n as f64;
            let (a, b, c) = ((1.0 - t) * (1.0 - t), 2.0 * t * (1.0 - t), t * t);
            self.cur.push([a * p0[0] + b * p1[0] + c * p2[0], a * p0[1] + b * p1[1] + c * p2[1]]);
        }
    }
    fn curve_to(&mut self, x1: f32, y1: f32, x2: f32, y2: f32, x: f32, y: f32) {
        let p = [self.last(), [x1 as f64, y1 as f64], [x2 as f64, y2 as f64], [x as f64, y as f64]];
        let dd = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
            dist([a[0] + c[0], a[1] + c[1]], [2.0 * b[0], 2.0 * b[1]])
        };
        let n = self.segments(dd(p[0], p[1], p[2]).max(dd(p[1], p[2], p[3])), 6.0);
        for k in 1..=n {
            let t = k as f64 / n as f64;
            let u = 1.0 - t;
            let w = [u * u * u, 3.0 * u * u * t, 3.0 * u * t * t, t * t * t];
            let at = |i: usize| (0..4).map(|j| w[j] * p[j][i]).sum::<f64>();
            self.cur.push([at(0), at(1)]);
        }
    }
    fn close(&mut self) {
        self.finish();
    }
}

/// The text set at cap height `size_mm`, in sheet mm relative to its block: each line centred
/// on x = 0, the first baseline at y = 0, y down.
fn set_text(text: &str, size_mm: f64) -> Result<Vec<Glyph>> {
    let face = font()?;
    let cap = face
        .glyph_index('H')
        .and_then(|g| face.glyph_bounding_box(g))
        .map(|b| b.y_max as f64)
        .filter(|&c| c > 0.0)
        .ok_or_else(|| Error::internal("the embedded font has no 'H': a bug"))?;
    let k = size_mm / cap;
    let pitch = (face.ascender() as f64 - face.descender() as f64 + face.line_gap() as f64) * k;
    let mut out = Vec::new();
    for (li, line) in lines(text).into_iter().enumerate() {
        let mut pen = 0.0;
        let mut set = Vec::new();
        for ch in line.chars() {
            let Some(g) = face.glyph_index(ch) else { continue };
            let mut f = Flatten { tol: FLATNESS_MM / k, contours: Vec::new(), cur: Vec::new() };
            if face.outline_glyph(g, &mut f).is_some() {
                f.finish();
            }
            if !f.contours.is_empty() {
                set.push((ch, pen, f.contours));
            }
            pen += face.glyph_hor_advance(g).unwrap_or(0) as f64;
        }
        let x0 = -pen * k / 2.0;
        let y0 = li as f64 * pitch;
        for (ch, at, contours) in set {
            let contours = contours
                .into_iter()
                .map(|c| c.into_iter().map(|p| [x0 + (at + p[0]) * k, y0 - p[1] * k]).collect())
                .collect();
            out.push(Glyph { ch, line: li, contours });
        }
    }
    Ok(out)
}

/// Rows of empty cells to add in front of the ground (first) or on top of the backdrop
/// (second) for the message's band at the free edge: its height, the clearance each side
/// and a cell each side for the refined corners, at the sheet's scale with the band. None
/// for no message, an unusable one (its error comes from [`check`]), or the position "fold"
/// (the card as it is).
pub fn room_cells(o: &Options, d: crate::card::GridDims) -> (usize, usize) {
    if o.message.is_empty() || check(o).is_err() {
        return (0, 0);
    }
    let from = match o.message_position {
        MessagePosition::Place(MessagePlace::Fold) => return (0, 0),
        MessagePosition::Place(MessagePlace::Edge) => 0.0,
        MessagePosition::Mm(d) => d,
    };
    let Ok(glyphs) = set_text(&o.message, o.message_size) else { return (0, 0) };
    let b = ink(&glyphs);
    let c = CLEARANCE_MM.max(o.min_feature_mm);
    let band = from.max(c) + (b[3] - b[1]) + c + STEP_MM;
    let (wu, hu) = (o.sheet_width_mm - 2.0 * o.margin_mm, o.sheet_height_mm - 2.0 * o.margin_mm);
    let rows = d.ny + d.nz;
    let mut k = 0usize;
    for _ in 0..8 {
        let mpc = (wu / d.nx as f64).min(hu / (rows + k) as f64);
        let next = ((band / mpc).ceil() as usize + 2).min(4 * rows);
        if next == k {
            break;
        }
        k = next;
    }
    match o.message_on {
        MessageOn::Ground => (k, 0),
        MessageOn::Backdrop => (0, k),
    }
}

/// The ink box (x0, y0, x1, y1) of glyphs.
fn ink(glyphs: &[Glyph]) -> [f64; 4] {
    let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    for p in glyphs.iter().flat_map(|g| g.contours.iter().flatten()) {
        b = [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])];
    }
    b
}

/// Does segment a–b meet the closed box r = (x0, y0, x1, y1)? (Liang–Barsky.)
pub(crate) fn segment_meets_box(a: [f64; 2], b: [f64; 2], r: [f64; 4]) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let d = [b[0] - a[0], b[1] - a[1]];
    for (p, q) in
        [(-d[0], a[0] - r[0]), (d[0], r[2] - a[0]), (-d[1], a[1] - r[1]), (d[1], r[3] - a[1])]
    {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// The range of base faces (columns i0..=i1, rows m0..=m1) that a box in cells, grown by one
/// cell for the refined corners' safe zones, may touch; empty when i0 > i1 or m0 > m1.
fn near_range(layout: &Layout, r: [f64; 4]) -> (usize, usize, i32, i32) {
    let d = layout.dims;
    let i0 = (crate::num::floor(r[0]) as i64 - 1).max(0) as usize;
    let i1 = ((crate::num::floor(r[2]) as i64 + 1).max(0) as usize).min(d.nx.saturating_sub(1));
    let m0 = (crate::num::floor(r[1]) as i64 - 1).max(d.m_min() as i64) as i32;
    let m1 = (crate::num::floor(r[3]) as i64 + 1).min(d.m_end() as i64 - 1) as i32;
    (i0, i1, m0, m1)
}

/// The base faces (column, row) of [`near_range`].
pub(crate) fn cells_near(layout: &Layout, r: [f64; 4]) -> impl Iterator<Item = (usize, i32)> {
    let (i0, i1, m0, m1) = near_range(layout, r);
    (i0..=i1).flat_map(move |i| (m0..=m1).map(move |m| (i, m)))
}

/// Base faces that are not flat paper of one half, counted by prefix sums: a quick test of a
/// box before [`obstacle`] checks it against the lines.
struct FreeCells {
    rows: usize,
    /// (nx + 1) × (rows + 1) sums of bad cells over [0, i) × [m_min, m_min + r).
    sum: Vec<u32>,
}

impl FreeCells {
    fn new(layout: &Layout, on: MessageOn) -> Self {
        let d = layout.dims;
        let rows = d.rows();
        let mut sum = vec![0u32; (d.nx + 1) * (rows + 1)];
        for i in 0..d.nx {
            for r in 0..rows {
                let m = d.m_min() + r as i32;
                let bad = !flat(layout, i, m, on) as u32;
                sum[(i + 1) * (rows + 1) + r + 1] =
                    bad + sum[i * (rows + 1) + r + 1] + sum[(i + 1) * (rows + 1) + r]
                        - sum[i * (rows + 1) + r];
            }
        }
        FreeCells { rows, sum }
    }
    /// No bad cell near the box r (sheet mm)?
    fn clear(&self, layout: &Layout, r: [f64; 4]) -> bool {
        let sh = &layout.sheet;
        let (p, q) = (sh.to_cells([r[0], r[1]]), sh.to_cells([r[2], r[3]]));
        let (i0, i1, m0, m1) = near_range(layout, [p[0], p[1], q[0], q[1]]);
        if i0 > i1 || m0 > m1 {
            return false;
        }
        let (r0, r1) =
            ((m0 - layout.dims.m_min()) as usize, (m1 - layout.dims.m_min()) as usize + 1);
        let at = |i: usize, r: usize| self.sum[i * (self.rows + 1) + r];
        at(i1 + 1, r1) + at(i0, r0) - at(i0, r1) - at(i1 + 1, r0) == 0
    }
}

/// Is base face (i, m) flat paper of the ground (or the backdrop), by its 3D corners?
fn flat(layout: &Layout, i: usize, m: i32, on: MessageOn) -> bool {
    let f = layout.face(i, m);
    let c3 = &f.corners3d;
    match on {
        MessageOn::Ground => m >= 0 && f.patch == layout.ground && c3.iter().all(|p| p[2] == 0.0),
        MessageOn::Backdrop => {
            m < 0 && f.patch == layout.backdrop && c3.iter().all(|p| p[1] == 0.0)
        }
    }
}

/// Why the box r (sheet mm, clearance included) is not clear flat paper of `on`, if it is not.
fn obstacle(layout: &Layout, r: [f64; 4], on: MessageOn) -> Option<String> {
    let sh = &layout.sheet;
    let seg = |s: &[[f64; 2]; 2]| [sh.to_mm(s[0]), sh.to_mm(s[1])];
    let (lo, hi) = layout.bounds();
    let (a, b) = (sh.to_mm(lo), sh.to_mm(hi));
    if r[0] < a[0] || r[1] < a[1] || r[2] > b[0] || r[3] > b[1] {
        return Some("the card's edge".into());
    }
    for c in &layout.cuts {
        for w in c.windows(2) {
            let [p, q] = seg(&[w[0], w[1]]);
            if segment_meets_box(p, q, r) {
                return Some(format!("a cut at ({:.1}, {:.1}) mm", p[0], p[1]));
            }
        }
    }
    for (kind, segs) in [("mountain", &layout.mountains), ("valley", &layout.valleys)] {
        for s in segs.iter() {
            let [p, q] = seg(s);
            if segment_meets_box(p, q, r) {
                return Some(format!("a {kind} fold at y = {:.1} mm", p[1]));
            }
        }
    }
    let rc = {
        let (p, q) = (sh.to_cells([r[0], r[1]]), sh.to_cells([r[2], r[3]]));
        [p[0], p[1], q[0], q[1]]
    };
    for (i, m) in cells_near(layout, rc) {
        if !flat(layout, i, m, on) {
            let f = layout.face(i, m);
            let at = sh.to_mm(f.corners[0]);
            let what = if f.corners3d[0][0].is_nan() { "a cut-out" } else { "a pop-up part" };
            return Some(format!("{what} at ({:.1}, {:.1}) mm", at[0], at[1]));
        }
    }
    None
}

/// Places the options' message on `layout`: `None` without one; an `options` error with the
/// figures when it does not fit on clear flat paper.
pub fn place(layout: &Layout, o: &Options) -> Result<Option<Message>> {
    if o.message.is_empty() {
        return Ok(None);
    }
    check(o)?;
    let glyphs = set_text(&o.message, o.message_size)?;
    let b = ink(&glyphs);
    if glyphs.is_empty() || !b.iter().all(|v| v.is_finite()) {
        return Err(Error::options("the message draws nothing: give some letters"));
    }
    let sh = &layout.sheet;
    let (lo, hi) = layout.bounds();
    let (ca, cb) = (sh.to_mm(lo), sh.to_mm(hi));
    let fold = sh.to_mm([0.0, 0.0])[1];
    let c = CLEARANCE_MM.max(o.min_feature_mm);
    let (w, h) = (b[2] - b[0], b[3] - b[1]);
    let where_ = match o.message_on {
        MessageOn::Ground => "ground",
        MessageOn::Backdrop => "backdrop",
    };
    let fix = "use a smaller messageSize (--message-size), shorter text, or the other half (--message-on)";
    if w + 2.0 * c > cb[0] - ca[0] {
        return Err(Error::options(format!(
            "the message is {w:.1} mm wide at {} mm letters, but the card is {:.1} mm wide less {c} mm clear at each side: {fix}",
            o.message_size,
            cb[0] - ca[0]
        )));
    }
    // d: from the free edge to the ink; the ink's top (ground) or bottom (backdrop) within c of
    // the fold at most.
    let depth = match o.message_on {
        MessageOn::Ground => cb[1] - fold,
        MessageOn::Backdrop => fold - ca[1],
    };
    let d_max = depth - c - h;
    if d_max < c {
        return Err(Error::options(format!(
            "the message is {h:.1} mm tall at {} mm letters, but the {where_} is {depth:.1} mm deep less {c} mm clear at each end: {fix}",
            o.message_size
        )));
    }
    let centre = (ca[0] + cb[0]) / 2.0;
    let box_at = |d: f64, dx: f64| -> (f64, [f64; 4]) {
        let dy = match o.message_on {
            MessageOn::Ground => cb[1] - d - b[3],
            MessageOn::Backdrop => ca[1] + d - b[1],
        };
        (dy, [dx + b[0] - c, dy + b[1] - c, dx + b[2] + c, dy + b[3] + c])
    };
    // Steps of 0.25 mm, coarser on a huge sheet (at most MAX_STEPS of each).
    let step_d = STEP_MM.max((d_max - c) / MAX_STEPS as f64);
    let steps = (((d_max - c) / step_d).floor() as usize).min(MAX_STEPS);
    let tries: Vec<f64> = match o.message_position {
        MessagePosition::Mm(d) => vec![d],
        MessagePosition::Place(MessagePlace::Edge) => {
            (0..=steps).map(|k| c + k as f64 * step_d).collect()
        }
        MessagePosition::Place(MessagePlace::Fold) => {
            (0..=steps).map(|k| d_max - k as f64 * step_d).collect()
        }
    };
    // Centred across the card first; else the shift nearest the centre that is clear.
    let room = ((cb[0] - ca[0] - w - 2.0 * c) / 2.0).max(0.0);
    let step_x = STEP_MM.max(room / MAX_STEPS as f64);
    let shifts: Vec<f64> = std::iter::once(0.0)
        .chain((1..=((room / step_x).floor() as usize).min(MAX_STEPS)).flat_map(|k| {
            let t = k as f64 * step_x;
            [t, -t]
        }))
        .collect();
    let free = FreeCells::new(layout, o.message_on);
    let mut first_obstacle = None;
    let mut found = None;
    'search: for pass in 0..2 {
        for &d in &tries {
            let shifts = if pass == 0 { &shifts[..1] } else { &shifts[1..] };
            for &sx in shifts {
                let (dy, r) = box_at(d, centre + sx);
                let why = if d < c - 1e-9 {
                    Some(format!("it would lie within {c} mm of the card's edge"))
                } else if d > d_max + 1e-9 {
                    Some(format!("it would lie within {c} mm of the fold, or beyond it"))
                } else if !free.clear(layout, r) {
                    Some(String::new())
                } else {
                    obstacle(layout, r, o.message_on)
                        .map(|o| format!("it would come within {c} mm of {o}"))
                };
                match why {
                    None => {
                        found = Some((d, centre + sx, dy));
                        break 'search;
                    }
                    Some(why) if pass == 0 && first_obstacle.is_none() => {
                        let why = if why.is_empty() {
                            obstacle(layout, r, o.message_on)
                                .map(|o| format!("it would come within {c} mm of {o}"))
                                .unwrap_or_default()
                        } else {
                            why
                        };
                        first_obstacle = Some((d, why));
                    }
                    _ => {}
                }
            }
        }
    }
    let Some((d, dx, dy)) = found else {
        let (d, why) = first_obstacle.unwrap_or((c, String::new()));
        let tried = match o.message_position {
            MessagePosition::Mm(_) => format!("at {d} mm from the {where_}'s free edge"),
            _ => format!(
                "anywhere on the {where_} ({c:.1} to {d_max:.1} mm from its free edge; centred at {d:.1} mm"
            ),
        };
        let close = if matches!(o.message_position, MessagePosition::Mm(_)) { "" } else { ")" };
        return Err(Error::options(format!(
            "the message ({w:.1} × {h:.1} mm at {} mm letters) does not fit on clear flat paper {tried} {why}{close}: {fix}, or another messagePosition",
            o.message_size
        )));
    };
    let to_cells = |p: [f64; 2]| sh.to_cells([p[0] + dx, p[1] + dy]);
    let placed: Vec<Glyph> = glyphs
        .into_iter()
        .map(|g| Glyph {
            contours: g
                .contours
                .iter()
                .map(|c| c.iter().map(|p| [p[0] + dx, p[1] + dy]).collect())
                .collect(),
            ..g
        })
        .collect();
    let (pieces, bridge_mm) = match o.message_mode {
        MessageMode::Print => (Vec::new(), 0.0),
        MessageMode::Stencil => {
            let bridge = stencil::bridge_mm(o.message_size, o.min_feature_mm);
            (stencil::pieces(&placed, bridge)?, bridge)
        }
    };
    let cells = |c: &Vec<[f64; 2]>| c.iter().map(|p| sh.to_cells(*p)).collect::<Vec<_>>();
    let (p0, p1) = (to_cells([b[0], b[1]]), to_cells([b[2], b[3]]));
    Ok(Some(Message {
        on: o.message_on,
        mode: o.message_mode,
        glyphs: placed
            .into_iter()
            .map(|g| Glyph { contours: g.contours.iter().map(cells).collect(), ..g })
            .collect(),
        pieces: pieces.iter().map(cells).collect(),
        bounds: [p0[0], p0[1], p1[0], p1[1]],
        from_edge_mm: d,
        size_mm: o.message_size,
        bridge_mm,
    }))
}
