//! The TypeScript declarations of the JavaScript API's values (`CardResult`, the options,
//! the placement search, …), which wasm-bindgen writes into `pkg/popup.d.ts` beside the
//! functions of [`super`]. Kept apart from the conversions: a change to what a function
//! returns changes both.

use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &'static str = r#"
/** One input file: a `.glb`, or a `.gltf` with the `.bin` files it names (matched by name). */
export interface InputFile {
  name: string;
  bytes: Uint8Array | ArrayBuffer;
}

/** A texture image of the model as its file holds it (`modelImages`), for the browser to
 * decode: the generator module has no image decoders. */
export interface ModelImage {
  /** The glTF image index. */
  index: number;
  /** How warnings name it, such as "image 0 ('colormap')". */
  label: string;
  mime: "image/png" | "image/jpeg";
  /** Width and height from its header (checked against `limits.maxImagePixels`). */
  width: number;
  height: number;
  bytes: Uint8Array;
}

/** A texture image decoded outside the generator, for `generate`: its pixels (sRGB RGBA8,
 * straight alpha, rows from the top, the size of its header), or why it could not be decoded
 * (the card is then made without its colour, with a warning that says so). `decodeImages`
 * (`web/images.js`) makes them with the browser's decoders. */
export type DecodedImage =
  | { index: number; width: number; height: number; rgba: Uint8Array | Uint8ClampedArray }
  | { index: number; error: string };

/** Safety limits, each checked before the work it guards. */
export interface GenerateLimits {
  maxInputBytes?: number;
  maxTriangles?: number;
  maxResolution?: number;
  maxGridCells?: number;
  /** Grid columns spanned by the triangles' bounding boxes, summed: the work of voxelization. */
  maxVoxelWork?: number;
  /** Encoded bytes of one texture image; a larger one gives no colour (and a warning). */
  maxImageBytes?: number;
  /** Pixels of one texture image, read from its header before decoding. */
  maxImagePixels?: number;
}

/** Options of the generator (all optional; see `defaultOptions()`). */
export interface GenerateOptions {
  /** Cells along the model's largest extent, 16..512 (default 128). */
  resolution?: number;
  /** Rotation about the vertical axis, degrees, counter-clockwise seen from above. */
  rotateDeg?: number;
  /** Which axis of the file points up (glTF says "y"). */
  upAxis?: "y" | "z";
  /** Ground height as a fraction of the model's height, 0 <= ground < 1. */
  ground?: number;
  /** Backdrop depth as a fraction of the model's depth, 0 <= backdrop < 1. */
  backdrop?: number;
  /** Laplacian smoothing passes over the cut lines (0 keeps the grid's stairs). */
  smoothing?: number;
  /** Lay the grid on the model's planes (walls, roofs and ledges on grid planes, each
   * surface on its nearest one; DESIGN §3.2.1). Default false. */
  fitGrid?: boolean;
  /** Straighten the cut lines after smoothing them: few straight segments between junctions
   * (the hand and cutter presets set it; default false). */
  straightCuts?: boolean;
  /** Place a building's straight cut lines on the model's own outlines, within the half cell
   * the verifier allows (DESIGN §3.5.2). Default true; false: the grid's lines only. */
  outlines?: boolean;
  /** Sheet width in mm (the direction of the central fold). */
  sheetWidthMm?: number;
  /** Sheet height in mm. */
  sheetHeightMm?: number;
  /** Empty border around the card on the sheet, mm (default 10). */
  marginMm?: number;
  /** Patches narrower than this on the sheet (mm) are merged into their neighbours (default 1). */
  minFeatureMm?: number;
  /** Relief shallower than this (mm on the sheet) is flattened into the plane behind it
   * (default 0: none). */
  reliefMm?: number;
  /** Slopes (roofs, ramps) drawn as steps of about this size on the sheet, mm, instead of
   * one-cell stairs (default 0: one-cell stairs; no preset sets it). */
  stepMm?: number;
  /** Patches smaller than this (mm² on the sheet) are merged into their neighbours (default 0). */
  minIslandMm2?: number;
  /** Keep the minimum feature on the cut sheet, measured after smoothing (slower; the hand
   * and cutter presets set it; default false). */
  strictFeature?: boolean;
  /** Cut automatic openings where the model is open behind the card (default true). */
  openings?: boolean;
  /** Hold stairs and stepped roofs across the width by supports at one end (default true). */
  supports?: boolean;
  /** Fold budget: the minimum feature is raised, then the resolution lowered, until the card
   * has at most this many fold segments (null: none). The presets set it. */
  maxFolds?: number | null;
  /** Print the card in the model's colours where it has any (default true). */
  colour?: boolean;
  /** The paper's colour as #rrggbb (default #ffffff, white): ground, backdrop and what the
   * model does not colour. */
  paper?: string;
  limits?: GenerateLimits;
  /** Hand edits, re-verified with the card; a cut-out that would break it is refused. */
  edits?: Edits;
  /** Fold lines as perforations (dashed cuts, a gap at each end and junction) in
   * `svg.cutter` and `dxf`: dash and gap in mm, each 0.1 to 100 (card stock: 1.5 and 1).
   * Null or absent: fold lines. */
  perforate?: { dashMm: number; gapMm: number } | null;
  /** A message on the card, one or two lines ("\n" between them), drawn as glyph outlines
   * of the embedded Popup Sans Bold (Latin-1); empty or absent: none. Refused, naming them,
   * for more lines or characters the font lacks, and when it does not fit on flat paper. */
  message?: string;
  /** The ground (default: near its front edge, tops towards the fold) or the backdrop (near
   * its top edge, tops up): upright for a reader in front of the open card. */
  messageOn?: 'ground' | 'backdrop';
  /** The letters' cap height, mm (2 to 60; default 6). */
  messageSize?: number;
  /** "edge" (default: a band of flat paper added at the free edge, the text in it), "fold"
   * (the first clear place from the fold, on the card as it is) or a distance in mm from the
   * free edge to the text. */
  messagePosition?: 'edge' | 'fold' | number;
  /** "print" (default: filled outlines in the printed outputs) or "stencil" (cut out, with
   * bridges holding the counters; in every cut output). */
  messageMode?: 'print' | 'stencil';
}

/** Hand edits of a card (paper §6). */
export interface Edits {
  /** Regions cut out of the sheet: polygons of [x, y] points in sheet mm (the SVG's frame). */
  cutouts?: [number, number][][];
  /** Cut-line vertices moved by hand, each clamped to its safe zone. */
  moves?: VertexMove[];
  /** Automatic openings kept closed: a point inside each, sheet mm (`Opening.anchorMm`). */
  closedOpenings?: [number, number][];
}

/** One view of the view deviation (DESIGN §7.2). */
export interface ViewFigure {
  view: "front" | "above";
  elevationDeg: number;
  /** Mean |Δdepth| over the union of the silhouettes, mm on the sheet. */
  meanMm: number;
  /** Intersection over union of the card's and the model's silhouettes. */
  iou: number;
}

/** The card against the placed model as a person sees them: depth maps from the front and
 * from 20° above, compared per pixel (DESIGN §7.2). */
export interface ViewDeviation {
  meanMm: number;
  iou: number;
  views: ViewFigure[];
}

/** An opening cut automatically (DESIGN §3.8). */
export interface Opening {
  faces: number;
  /** Bounding box on the sheet, mm: [x0, y0, x1, y1]. */
  bboxMm: [number, number, number, number];
  /** A point inside it, mm: put it in `edits.closedOpenings` to keep it closed. */
  anchorMm: [number, number];
  areaMm2: number;
}

/** Steps across the width held by supports at one end (DESIGN §3.5.1). */
export interface Held {
  /** The columns of the lattice it spans: first and one past the last. */
  columns: [number, number];
  /** Treads kept. */
  steps: number;
  /** Supports (coarser copies of the steps), the columns of each, and their end. */
  supports: number;
  supportCols: number;
  atLeft: boolean;
}

/** What a card costs to make (DESIGN §3.9). */
export interface Cost {
  mountains: number;
  valleys: number;
  /** Cut polylines. */
  cutLines: number;
  /** Total cut length on the sheet, mm. */
  cutLengthMm: number;
  /** Turns sharper than 30° along the cut lines. */
  corners: number;
  /** The narrowest pop-up patch: the shorter side of its bounding box, mm. */
  narrowestMm: number;
  /** Cutting and folding by hand: 8 mm/s of cut, 2 s a corner, 4 s a fold. */
  handMinutes: number;
}

/** How a fold budget was met. */
export interface Budget {
  maxFolds: number;
  met: boolean;
  /** The minimum feature width and resolution that made the card. */
  minFeatureMm: number;
  resolution: number;
  tries: number;
}

/** The tools the presets are for. */
export type Preset = "hand" | "cutter" | "laser";

/** One placement the search tried, and how close its card came. */
export interface PlacementCandidate {
  upAxis: "y" | "z";
  rotateDeg: number;
  ground: number;
  backdrop: number;
  /** The ranking figure (lower is better). */
  score: number;
  /** Its card's view deviation against the whole model. */
  view: ViewDeviation;
  /** Its card's folds (mountains + valleys). */
  folds: number;
  /** Its card's cutting and folding time by hand, minutes. */
  handMinutes: number;
  /** The resolution its card was grown at (the first: the options' own). */
  resolution: number;
  /** Its card's mean deviation from its visible surface, mm on the sheet. */
  eMm: number;
  /** The view deviation against the whole model of its card with the cut lines on the
   *  model's outlines, as the user gets it (the confirmed cards, when `outlines` is on):
   *  what "simpler and closer never loses" compares. */
  deliveredMm?: number;
  /** Its card's layout (print style), for a thumbnail. */
  svg: string;
}

/** What `searchPlacement` found: the best first, then alternatives. */
export interface PlacementSearch {
  upAxis: "y" | "z";
  candidates: PlacementCandidate[];
  /** The model's wall direction: the rotation (degrees, −45..45) that puts its walls along
   *  the fold, and how much it dominates (0..1; from 0.5 the search's front); null: no walls. */
  walls: { rotateDeg: number; strength: number } | null;
  tried: number;
  ms: number;
}

/** What a placement search in steps works from (`PlacementModel.plan`). */
export interface PlacementPlan {
  options: GenerateOptions;
  /** The caller's `outlines`: the confirmed tries are also laid out on the model's outlines. */
  outlines: boolean;
  upAxis: "y" | "z";
  walls: { rotateDeg: number; strength: number } | null;
}

/** One try of the placement search: the full options of one card (`searchStep`). */
export type PlacementTry = GenerateOptions & { resolution: number; rotateDeg: number };

/** A try's outcome handed back to `searchStep`. */
export type PlacementOutcome =
  | { candidate: PlacementCandidate }
  | { error: string; kind: "input" | "unsupported" | "limit" | "options" | "internal" };

/** The next step of the placement search: tries to grow, or the answer. */
export type PlacementStep = { grow: PlacementTry[]; done?: undefined } | { done: PlacementSearch; grow?: undefined };

/** Lattice vertex (col, row) of the layout moved to `toMm` on the sheet. */
export interface VertexMove {
  col: number;
  row: number;
  toMm: [number, number];
}

/** Called between stages with the stage about to run and the share of work done (0..1). */
export type ProgressCallback = (stage: string, fraction: number) => void;

/** The folded card at 90°, mm, for `Renderer.setCard`. Each layout face is two triangles. */
export interface CardMesh {
  /** Vertex positions at 90°, flattened xyz, mm. */
  positions: Float32Array;
  /** Per vertex: 0 horizontal face, 1 vertical face. */
  orientation: Uint8Array;
  /** Per vertex: patch index (into `CardResult.patches`). */
  patch: Uint32Array;
  /** Triangle list. */
  indices: Uint32Array;
  /** Cut and fold segments at 90°: flattened pairs of xyz, mm. */
  lines: Float32Array;
  /** Per segment: 0 cut, 1 mountain, 2 valley. */
  lineKind: Uint8Array;
  /** Bounding box at 90°, mm: min xyz then max xyz. */
  bounds: Float32Array;
  /** Per vertex: sRGB RGBA of its face, when the card is coloured (each face then has its own
   * four vertices). */
  colour?: Uint8Array;
}

/** One patch of the layout, for the 2D view. */
export interface PatchOutline {
  index: number;
  orientation: "horizontal" | "vertical";
  /** "ground", "backdrop" or "popup" (a patch that stands up). */
  role: "ground" | "backdrop" | "popup";
  /** Boundary loops (outer first, then holes) on the sheet, flattened xy, mm. */
  outline: Float64Array[];
}

export interface SheetInfo {
  widthMm: number;
  heightMm: number;
  mmPerCell: number;
  /** Where layout cell (0, 0) lands on the sheet, mm. */
  originMm: [number, number];
}

export interface Fidelity {
  /** E(S, S0) of Eq. 3, cells. */
  error: number;
  /** Mean deviation per base face, cells. */
  meanDeviation: number;
  /** Share of base faces where S equals S0 (0..1). */
  exactShare: number;
  [key: string]: unknown;
}

/** The verifier's report (DESIGN §4). */
export interface VerifierReport {
  ok: boolean;
  problems: string[];
  [key: string]: unknown;
}

export interface StageTiming {
  stage: string;
  ms: number;
}

export interface CardStats {
  patches: number;
  /** Fold segments (mountains + valleys, merged along each fold line). */
  folds: number;
  mountains: number;
  valleys: number;
  /** Cut polylines. */
  cuts: number;
  /** Input triangles used. */
  triangles: number;
  resolution: number;
  /** Edge of one cell on the sheet, mm. */
  cellSizeMm: number;
  /** Edge of one cell in model units (metres for glTF). */
  cellSize: number;
  grid: { nx: number; ny: number; nz: number };
  /** Triangles of the render mesh. */
  meshTriangles: number;
  /** Patches narrower than `minFeatureMm` merged into their neighbours. */
  sliversMerged: number;
  /** The region-growing path weight that gave the least error. */
  pathWeight: number;
}

/** The layout lattice on the sheet: vertex (col, row) is at originMm + (col, row) · mmPerCell. */
export interface LatticeFrame {
  mmPerCell: number;
  originMm: [number, number];
}

/** The lattice vertices on cut lines (the ones a `VertexMove` may move). */
export interface CutVertices {
  /** (col, row) per vertex, flattened. */
  lattice: Int32Array;
  /** Where each one is on the sheet now (after smoothing and moves), flattened xy, mm. */
  positionsMm: Float64Array;
  /** Per vertex: 1 if it lies on a fold line (it then moves only along the fold). */
  onFold: Uint8Array;
}

/** The card's colours (DESIGN §3.10). */
export interface CardColour {
  /** sRGB per layout face, flattened rgb: face (col, row) at index col · rows + (row − mMin),
   * rows = ny + nz, mMin = −nz (the order of `mesh` faces too). */
  faces: Uint8Array;
  /** The paper colour, sRGB. */
  paper: [number, number, number];
  /** The colour layer of the print SVG: a PNG at `dpi` over `rectMm` on the sheet. */
  png: Uint8Array;
  /** [left, top, right, bottom] on the sheet, mm. */
  rectMm: [number, number, number, number];
  dpi: number;
}

/** Whether the card can be printed and cut with one machine: `error` null, or why not (the
 * figures and what to change). The zip itself is built on download: `cardFile`. */
export interface PrintCutZip {
  error: string | null;
}

/** The files of a card built when asked for (`cardFile`, the worker's `file` message): the
 * zips `separate`, `print-cut-silhouette` and `print-cut-cricut`, and `fold-simulator`, the
 * FOLD file in Origami Simulator's form (every face a triangle; JSON, megabytes at N = 128). */
export type FileKind = 'separate' | 'print-cut-silhouette' | 'print-cut-cricut' | 'fold-simulator';

/** A finished, verified card. */
export interface CardResult {
  /** The model's name without extension ("temple" for the sample). */
  title: string;
  svg: { print: string; cutter: string; simulator: string };
  /** FOLD 1.2 JSON. */
  fold: string;
  /** The layout as a PDF the size of the sheet, to print at 100 % (print style, scale bar). */
  pdf: Uint8Array;
  /** The layout as DXF (AutoCAD R12 ASCII, mm): layers OUTLINE (the card's outer edge), CUT,
   * MOUNTAIN, VALLEY, straight runs as single segments, folds perforated with `perforate`. */
  dxf: string;
  /** The key of the card's layout held by the module that made it, for its zips, built on
   * download: `cardFile(cardKey, kind)` — `separate`, the cut, score and (with colours) print
   * parts as separate files (TITLE-cut.svg, TITLE-score.svg, TITLE-print.svg (cutter style),
   * TITLE-cut.dxf, TITLE-score.dxf, for machines that cut whatever one file holds), or
   * `print-cut-silhouette` / `print-cut-cricut`. The module holds the last two cards it made. */
  cardKey: number;
  /** Print then cut (DESIGN §6.1), one zip for each machine's software, built on download
   * (`cardFile`): TITLE-print.svg, TITLE-print.pdf (the colour print; Silhouette's Type 1
   * registration marks on it), TITLE-cut.svg and TITLE-cut.dxf (cutter style, no marks), all
   * in the sheet's frame. `error` says why not (the figures and what to change) when the card
   * overlaps Silhouette's marks or exceeds Cricut's 6.75 × 9.25 in Print Then Cut area. */
  printCut: { silhouette: PrintCutZip; cricut: PrintCutZip };
  mesh: CardMesh;
  /** The placed model as a triangle soup at 90°, flattened xyz, mm. */
  ghost: Float32Array;
  patches: PatchOutline[];
  sheet: SheetInfo;
  /** The lattice frame, for mapping sheet mm to (col, row): col = round((x − originMm[0]) / mmPerCell). */
  frame: LatticeFrame;
  cutVertices: CutVertices;
  fidelity: Fidelity;
  /** The view deviation against the placed model (DESIGN §7.2). */
  view: ViewDeviation;
  /** The openings cut automatically. */
  openings: Opening[];
  /** Steps held by supports. */
  held: Held[];
  /** What the card costs to make: folds, cuts, cut length, narrowest feature, hand time. */
  cost: Cost;
  /** How the fold budget was met, or null when there is none. */
  budget: Budget | null;
  report: VerifierReport;
  timings: StageTiming[];
  stats: CardStats;
  /** The options the card was made with, defaults filled in. */
  options: Required<Omit<GenerateOptions, "limits">> & { limits: Required<GenerateLimits> };
  /** The card's colours, or null (colour off, or a model without colour). */
  colour: CardColour | null;
  /** What the reader read liberally or left out (a missing texture, say): the card was made. */
  warnings: string[];
  /** The message as placed (DESIGN §6.2), or null without one. */
  message: CardMessage | null;
}

/** Where a card's message went. */
export interface CardMessage {
  on: "ground" | "backdrop";
  mode: "print" | "stencil";
  /** Cap height, mm. */
  sizeMm: number;
  /** From the free edge (front of the ground, top of the backdrop) to the text, mm. */
  fromEdgeMm: number;
  /** Stencil bridge width, mm (0 when printed). */
  bridgeMm: number;
  /** The text's ink box on the sheet, mm: [x0, y0, x1, y1]. */
  boundsMm: [number, number, number, number];
  letters: number;
  /** Stencil pieces cut out (0 when printed). */
  pieces: number;
}

/** Errors thrown by `generate`: a JS `Error` with the Rust message and its kind. */
export interface PopupError extends Error {
  kind: "input" | "unsupported" | "limit" | "options" | "internal";
}
"#;
