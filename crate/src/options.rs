//! Placement, resolution, sheet and safety-limit options (DESIGN §1). One set of options for the
//! command line, the JS API and the tests.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Which axis of the file points up. glTF says +Y; some exporters write +Z anyway.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "camelCase")]
pub enum UpAxis {
    #[default]
    Y,
    Z,
}

/// The style of an SVG layout (DESIGN §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "camelCase")]
pub enum SvgStyle {
    /// Solid cuts, dashed valleys, dash-dot mountains.
    #[default]
    Print,
    /// Solid, colour-coded lines for cutting machines.
    Cutter,
    /// Origami Simulator's conventions: flat coloured lines, opacity 0.5 for 90°.
    Simulator,
}

impl SvgStyle {
    pub const ALL: [SvgStyle; 3] = [SvgStyle::Print, SvgStyle::Cutter, SvgStyle::Simulator];
    pub fn name(self) -> &'static str {
        match self {
            SvgStyle::Print => "print",
            SvgStyle::Cutter => "cutter",
            SvgStyle::Simulator => "simulator",
        }
    }
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "print" => Ok(SvgStyle::Print),
            "cutter" => Ok(SvgStyle::Cutter),
            "simulator" => Ok(SvgStyle::Simulator),
            _ => Err(Error::options(format!(
                "unknown SVG style '{s}': use print, cutter or simulator"
            ))),
        }
    }
}

/// Where a card's message lies (DESIGN §6.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "camelCase")]
pub enum MessageOn {
    /// On the ground, near its front edge; the letters' tops towards the fold.
    #[default]
    Ground,
    /// On the backdrop, near its top edge; the letters' tops up.
    Backdrop,
}

/// How a card's message is made (DESIGN §6.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "camelCase")]
pub enum MessageMode {
    /// Filled glyph outlines in the printed outputs.
    #[default]
    Print,
    /// The glyphs cut out of the paper, with bridges that hold their counters.
    Stencil,
}

/// Where the message sits between the card's free edge and the fold: the first place clear
/// of every line from the free edge (`"edge"`) or from the fold (`"fold"`), or a distance in mm
/// from the free edge (front edge of the ground, top edge of the backdrop) to the text.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "PositionRepr")]
pub enum MessagePosition {
    Mm(f64),
    Place(MessagePlace),
}

/// [`MessagePosition`] as JSON gives it: a number, or a name checked by
/// [`MessagePosition::parse`] (so an unknown one is named in the error).
#[derive(Deserialize)]
#[serde(untagged)]
enum PositionRepr {
    Mm(f64),
    Name(String),
}

impl TryFrom<PositionRepr> for MessagePosition {
    type Error = String;
    fn try_from(r: PositionRepr) -> std::result::Result<Self, String> {
        match r {
            PositionRepr::Mm(v) => Ok(MessagePosition::Mm(v)),
            PositionRepr::Name(s) => MessagePosition::parse(&s).map_err(|e| e.message),
        }
    }
}

/// The named places of [`MessagePosition`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum MessagePlace {
    Edge,
    Fold,
}

impl Default for MessagePosition {
    fn default() -> Self {
        MessagePosition::Place(MessagePlace::Edge)
    }
}

impl MessagePosition {
    /// "edge", "fold" or a number of mm.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "edge" => Ok(MessagePosition::Place(MessagePlace::Edge)),
            "fold" => Ok(MessagePosition::Place(MessagePlace::Fold)),
            _ => s.parse::<f64>().map(MessagePosition::Mm).map_err(|_| {
                Error::options(format!(
                    "unknown message position '{s}': use edge, fold or a distance in mm from the card's free edge"
                ))
            }),
        }
    }
}

/// Safety limits, each checked before the work it guards.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase")]
pub struct Limits {
    /// Total bytes of all input files.
    pub max_input_bytes: u64,
    /// Triangles after expanding strips and fans.
    pub max_triangles: u64,
    /// Largest resolution N accepted.
    pub max_resolution: u32,
    /// Cells of the voxel grid (nx·ny·nz).
    pub max_grid_cells: u64,
    /// Grid columns spanned by the triangles' bounding boxes, summed: the work of
    /// voxelization.
    pub max_voxel_work: u64,
    /// Encoded bytes of one texture image (a larger one is not decoded: no colour from it).
    pub max_image_bytes: u64,
    /// Pixels (width × height) of one texture image, read from its header before decoding.
    pub max_image_pixels: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_input_bytes: 256 << 20,
            max_triangles: 4_000_000,
            max_resolution: 512,
            max_grid_cells: 160_000_000,
            max_voxel_work: 200_000_000,
            max_image_bytes: 64 << 20,
            max_image_pixels: 1 << 26,
        }
    }
}

/// The tool a card is made for (DESIGN §3.9): each sets the resolution, the minimum feature
/// width and the fold budget, and every one of them can be overridden.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Preset {
    /// Scissors and a craft knife: no feature under 2 mm, at most 150 folds.
    Hand,
    /// A cutting machine (Cricut, Silhouette, ScanNCut): 1 mm, at most 600 folds.
    Cutter,
    /// A laser: 0.3 mm, no fold limit, resolution 256.
    Laser,
}

impl Preset {
    pub const ALL: [Preset; 3] = [Preset::Hand, Preset::Cutter, Preset::Laser];
    pub fn name(self) -> &'static str {
        match self {
            Preset::Hand => "hand",
            Preset::Cutter => "cutter",
            Preset::Laser => "laser",
        }
    }
    pub fn parse(s: &str) -> Result<Self> {
        Preset::ALL.into_iter().find(|p| p.name() == s).ok_or_else(|| {
            Error::options(format!("unknown preset '{s}': use hand, cutter or laser"))
        })
    }
    /// The default options with this preset's settings.
    pub fn options(self) -> Options {
        let (resolution, min_feature_mm, relief_mm, min_island_mm2, max_folds) = match self {
            Preset::Hand => (128, 2.0, 1.5, 25.0, Some(150)),
            Preset::Cutter => (160, 1.0, 0.0, 4.0, Some(600)),
            Preset::Laser => (256, 0.3, 0.0, 0.0, None),
        };
        Options {
            resolution,
            min_feature_mm,
            relief_mm,
            min_island_mm2,
            strict_feature: self != Preset::Laser,
            straight_cuts: self != Preset::Laser,
            max_folds,
            ..Options::default()
        }
    }
}

/// Everything the generator can be told.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase")]
pub struct Options {
    /// N: cells along the model's largest extent (paper: 128). 16 to 512.
    pub resolution: u32,
    /// Rotation of the model about the vertical axis, degrees, counter-clockwise seen from above.
    pub rotate_deg: f64,
    /// Which axis of the file is up.
    pub up_axis: UpAxis,
    /// Ground height as a fraction of the model's height (0 = its lowest point).
    pub ground: f64,
    /// Backdrop depth as a fraction of the model's depth (0 = its rearmost point).
    pub backdrop: f64,
    /// Laplacian smoothing passes over the cut lines (paper §5.3); 0 keeps the grid's stairs.
    /// With `straight_cuts`, the passes made before the lines are straightened.
    pub smoothing: u32,
    /// Straighten the cut lines after smoothing them: few straight segments between
    /// junctions, each vertex within 0.45 cell of its lattice point (DESIGN §3.5; the hand
    /// and cutter presets set it).
    pub straight_cuts: bool,
    /// Place the cut lines on the model's own outlines where it has them (DESIGN §3.5.2,
    /// issue 23): straight where its edges are straight, at their place within the half cell
    /// the verifier allows; off: on the lattice, smoothed and straightened only.
    pub outlines: bool,
    /// Sheet width in mm (the direction of the central fold).
    pub sheet_width_mm: f64,
    /// Sheet height in mm (backdrop above, ground below).
    pub sheet_height_mm: f64,
    /// Empty border kept around the card on the sheet, mm.
    pub margin_mm: f64,
    /// Patches narrower than this on the sheet (mm) are merged into their neighbours.
    pub min_feature_mm: f64,
    /// Relief shallower than this (mm on the sheet) is flattened into the plane behind it
    /// (DESIGN §3.5); 0: none.
    pub relief_mm: f64,
    /// Patches smaller than this (mm² on the sheet) are merged into their neighbours; 0: none.
    pub min_island_mm2: f64,
    /// Keep the minimum feature on the cut sheet, measured after smoothing: more rounds of
    /// merging and, for what is left, one patch at a time (slower; the hand and cutter presets
    /// set it). Otherwise one round on the grid's cells.
    pub strict_feature: bool,
    /// Lay the grid on the model's planes (DESIGN §3.2.1, issue 23): the cell within 6 % of
    /// size / N and the columns' phase chosen so that walls, roofs and ledges fall on grid
    /// planes, where each surface is put on its nearest grid plane instead of the cells it
    /// touches. Off: the grid of size / N and the closed voxelization (§3.2).
    pub fit_grid: bool,
    /// Slopes as designed steps (DESIGN §3.3.1, issue 23): a roof's or a ramp's one-cell
    /// stairs are drawn as steps of about this size on the sheet (mm); 0: one-cell steps.
    pub step_mm: f64,
    /// Cut automatic openings where the model is open behind the card (`openings`).
    pub openings: bool,
    /// Hold steps across the width (stairs, stepped roofs) by supports at one end
    /// (`supports`, DESIGN §3.5.1).
    pub supports: bool,
    /// A fold budget: at most this many fold segments (mountains and valleys). Met by raising
    /// the minimum feature width step by step, then, if that is not enough, the resolution
    /// (DESIGN §3.9). `None`: no budget.
    pub max_folds: Option<u32>,
    /// Print the card in the model's colours where it has any (DESIGN §3.10).
    pub colour: bool,
    /// The paper's colour, "#rrggbb": the ground, the backdrop and what the model does not
    /// colour.
    pub paper: String,
    pub limits: Limits,
    /// Cut-outs and moved cut-line vertices (paper §6), re-verified with the card.
    pub edits: Edits,
    /// Fold lines as perforations in the cutter SVG and the DXF (`export::lines`, DESIGN §6):
    /// `{dashMm, gapMm}`; `None`: fold lines. Changes only the outputs, not the card.
    pub perforate: Option<crate::export::Perforation>,
    /// A message on the card, one or two lines ('\n' between them), drawn as glyph outlines
    /// (DESIGN §6.2); empty: none.
    pub message: String,
    /// The ground or the backdrop.
    pub message_on: MessageOn,
    /// Cap height of the message's letters, mm (2 to 60).
    pub message_size: f64,
    pub message_position: MessagePosition,
    pub message_mode: MessageMode,
}

impl Options {
    /// How the cut lines are drawn (`smoothing`, `straight_cuts`).
    pub fn cut_lines(&self) -> crate::refine::CutLines {
        crate::refine::CutLines { smoothing: self.smoothing, straight: self.straight_cuts }
    }
}

impl Default for Options {
    fn default() -> Self {
        Options {
            resolution: 128,
            rotate_deg: 0.0,
            up_axis: UpAxis::Y,
            ground: 0.0,
            backdrop: 0.0,
            smoothing: 20,
            straight_cuts: false,
            outlines: true,
            sheet_width_mm: 210.0,
            sheet_height_mm: 297.0,
            margin_mm: 10.0,
            min_feature_mm: 1.0,
            relief_mm: 0.0,
            min_island_mm2: 0.0,
            strict_feature: false,
            fit_grid: false,
            step_mm: 0.0,
            openings: true,
            supports: true,
            max_folds: None,
            colour: true,
            paper: "#ffffff".into(),
            limits: Limits::default(),
            edits: Default::default(),
            perforate: None,
            message: String::new(),
            message_on: MessageOn::Ground,
            message_size: 6.0,
            message_position: MessagePosition::default(),
            message_mode: MessageMode::Print,
        }
    }
}

impl Options {
    /// Checks every option's range; the message names the option and the accepted values.
    pub fn validate(&self) -> Result<()> {
        let max_n = self.limits.max_resolution;
        if self.resolution < 16 {
            return Err(Error::options(format!(
                "resolution {} is too small: use at least 16",
                self.resolution
            )));
        }
        if self.resolution > max_n {
            return Err(Error::limit(format!(
                "resolution {} is above the limit of {max_n}: lower it, or raise limits.maxResolution",
                self.resolution
            )));
        }
        if !self.rotate_deg.is_finite() {
            return Err(Error::options("rotation must be a finite number of degrees"));
        }
        for (name, v) in [("ground", self.ground), ("backdrop", self.backdrop)] {
            if !(0.0..1.0).contains(&v) {
                return Err(Error::options(format!(
                    "{name} is {v}: give a fraction of the model's extent, at least 0 and below 1"
                )));
            }
        }
        if self.smoothing > 1000 {
            return Err(Error::options("smoothing passes must be at most 1000"));
        }
        for (name, v) in
            [("sheet width", self.sheet_width_mm), ("sheet height", self.sheet_height_mm)]
        {
            if !(v.is_finite() && (20.0..=5000.0).contains(&v)) {
                return Err(Error::options(format!(
                    "{name} {v} mm is out of range: use 20 to 5000 mm"
                )));
            }
        }
        let m = self.margin_mm;
        if !(m.is_finite()
            && m >= 0.0
            && 2.0 * m < self.sheet_width_mm.min(self.sheet_height_mm) - 10.0)
        {
            return Err(Error::options(format!(
                "margin {m} mm leaves no room on the sheet: use 0 mm or more, under half the sheet's shorter side"
            )));
        }
        if self.max_folds == Some(0) {
            return Err(Error::options(
                "a fold budget (maxFolds) of 0 leaves no card: give at least 1, or none",
            ));
        }
        self.paper_rgb()?;
        if let Some(p) = &self.perforate {
            p.check()?;
        }
        crate::message::check(self)?;
        let f = self.min_feature_mm;
        if !(f.is_finite() && (0.0..=50.0).contains(&f)) {
            return Err(Error::options(format!(
                "minimum feature width {f} mm is out of range: use 0 to 50 mm"
            )));
        }
        let r = self.relief_mm;
        if !(r.is_finite() && (0.0..=50.0).contains(&r)) {
            return Err(Error::options(format!(
                "relief depth {r} mm is out of range: use 0 (keep all relief) to 50 mm"
            )));
        }
        let st = self.step_mm;
        if !(st.is_finite() && (0.0..=50.0).contains(&st)) {
            return Err(Error::options(format!(
                "step size {st} mm is out of range: use 0 (one-cell steps) to 50 mm"
            )));
        }
        let a = self.min_island_mm2;
        if !(a.is_finite() && (0.0..=2500.0).contains(&a)) {
            return Err(Error::options(format!(
                "smallest island {a} mm² is out of range: use 0 (keep all) to 2500 mm²"
            )));
        }
        Ok(())
    }
}

impl Options {
    /// The paper colour as sRGB bytes.
    pub fn paper_rgb(&self) -> Result<[u8; 3]> {
        parse_hex_colour(&self.paper).ok_or_else(|| {
            Error::options(format!(
                "paper colour '{}' is not a colour: give it as #rrggbb, e.g. #ffffff for white",
                self.paper
            ))
        })
    }
}

/// "#rrggbb" → sRGB bytes.
pub fn parse_hex_colour(s: &str) -> Option<[u8; 3]> {
    let h = s.strip_prefix('#')?;
    if h.len() != 6 || !h.is_ascii() {
        return None;
    }
    let b = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
    Some([b(0)?, b(2)?, b(4)?])
}

/// All edits of a card (paper §6), applied by `edit`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase")]
pub struct Edits {
    /// Regions to cut out of the sheet: polygons in sheet millimetres (the SVG's frame). Every
    /// base face whose centre lies inside is removed.
    pub cutouts: Vec<Vec<[f64; 2]>>,
    /// Cut-line vertices moved by hand, applied after smoothing.
    pub moves: Vec<VertexMove>,
    /// Automatic openings kept closed: a point (sheet mm) inside each (`Opening::anchor_mm`).
    pub closed_openings: Vec<[f64; 2]>,
}

/// A lattice vertex of the layout (column line `col`, row line `row`) moved to `to_mm` on the
/// sheet; it stays inside its safe zone (paper §5.3, Fig. 9), only along the fold on a fold
/// line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct VertexMove {
    pub col: u32,
    pub row: i32,
    pub to_mm: [f64; 2],
}

impl Edits {
    pub fn is_empty(&self) -> bool {
        self.cutouts.is_empty() && self.moves.is_empty() && self.closed_openings.is_empty()
    }
}
