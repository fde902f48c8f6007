// @ts-check
// <popup-card>: a pop-up card made from a glTF model and shown folded in a wgpu 3D view, as a
// custom element (shadow DOM, no framework) for any page:
//
//   <script type="module" src="…/popup-card.js"></script>
//   <popup-card src="house.glb" resolution="96" angle="90" controls></popup-card>
//
// Generation runs in a worker (generator.js, worker.js); the wasm modules are fetched and
// compiled once per page however many cards there are (wasm.js). No inline script or style:
// it works under a CSP like the Popup page's (script-src 'self' 'wasm-unsafe-eval';
// worker-src 'self'; style-src 'self' — its styles are a constructed stylesheet).
//
// Attributes: `src` (a URL; no src: the built-in sample), `preset` (hand | cutter | laser),
// one per generator option (OPTIONS below), `angle` (opening, degrees, 0..180, default 90),
// `controls` (an opening slider and Play), `backend` (webgpu | webgl2, read when the 3D view
// starts). From script, `src` may also be a File, a Blob, bytes (ArrayBuffer or Uint8Array)
// or an array of Files (a .gltf with its .bin files). Properties: `card` (the CardResult: svg, fold, pdf, report, …,
// null before the first), `options` (what the next card is made with). Methods:
// `download(kind)`, `generate()`. Events: `progress` {stage, fraction}, `card` {card, ms},
// `error` {message, kind} (a failed card keeps the previous one on screen).

import { Generator } from './generator.js';
import { createRenderer, generatorModule, renderBuild, renderModule } from './wasm.js';
import { orbitGestures } from './orbit.js';
import { cardFileName, download } from './save.js';

/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./pkg/popup.js').GenerateOptions} GenerateOptions */
/** @typedef {import('./pkg/popup.js').InputFile} InputFile */
/** @typedef {import('./wasm.js').Renderer} Renderer */
/** @typedef {import('./generator.js').RunError} RunError */
/** @typedef {'svg' | 'svg-print' | 'svg-cutter' | 'svg-simulator' | 'pdf' | 'fold' | 'fold-simulator' | 'dxf' | 'separate' | 'print-cut-silhouette' | 'print-cut-cricut'} DownloadKind */
/** @typedef {string | File | Blob | ArrayBuffer | Uint8Array | File[] | InputFile[] | null} Source */

/**
 * Attribute → generator option, and how the attribute's text is read.
 * @type {Record<string, [keyof GenerateOptions, 'number' | 'axis' | 'bool' | 'count' | 'text' | 'message' | 'position']>}
 */
export const OPTIONS = {
  resolution: ['resolution', 'number'],
  rotate: ['rotateDeg', 'number'],
  'up-axis': ['upAxis', 'axis'],
  ground: ['ground', 'number'],
  backdrop: ['backdrop', 'number'],
  smoothing: ['smoothing', 'number'],
  'straight-cuts': ['straightCuts', 'bool'],
  outlines: ['outlines', 'bool'],
  'fit-grid': ['fitGrid', 'bool'],
  'sheet-width': ['sheetWidthMm', 'number'],
  'sheet-height': ['sheetHeightMm', 'number'],
  margin: ['marginMm', 'number'],
  'min-feature': ['minFeatureMm', 'number'],
  relief: ['reliefMm', 'number'],
  step: ['stepMm', 'number'],
  'min-island': ['minIslandMm2', 'number'],
  'strict-feature': ['strictFeature', 'bool'],
  openings: ['openings', 'bool'],
  supports: ['supports', 'bool'],
  colour: ['colour', 'bool'],
  paper: ['paper', 'text'],
  'max-folds': ['maxFolds', 'count'],
  message: ['message', 'message'],
  'message-on': ['messageOn', 'text'],
  'message-size': ['messageSize', 'number'],
  'message-position': ['messagePosition', 'position'],
  'message-mode': ['messageMode', 'text'],
};

const CSS = `
:host { display: flex; flex-direction: column; position: relative; width: 100%; max-width: 100%;
  aspect-ratio: 4 / 3; min-height: 200px; box-sizing: border-box; font: 13px/1.3 system-ui, sans-serif;
  color: #24211d; background: #e9e4dc; border-radius: 8px; overflow: hidden; contain: content; }
:host([hidden]) { display: none; }
.wrap { position: relative; flex: 1; min-height: 0; touch-action: none; user-select: none; cursor: grab; }
.wrap:active { cursor: grabbing; }
canvas { position: absolute; inset: 0; width: 100%; height: 100%; display: block; }
.status { position: absolute; left: 8px; top: 8px; right: 8px; pointer-events: none; font-size: 12px;
  color: #6f675c; }
.status.error { color: #b3261e; background: rgba(253, 236, 234, 0.92); padding: 4px 8px;
  border-radius: 6px; pointer-events: auto; white-space: pre-wrap; }
progress { display: block; width: 100%; height: 4px; accent-color: #b5542c; }
.controls { display: flex; gap: 8px; align-items: center; padding: 6px 10px; background: #fffdf9; }
.controls input { flex: 1; min-width: 60px; accent-color: #b5542c; }
.controls output { min-width: 3.5ch; font-variant-numeric: tabular-nums; color: #6f675c; }
button { font: inherit; border: 1px solid #dcd4c7; background: #fff; color: inherit;
  border-radius: 6px; padding: 3px 10px; cursor: pointer; min-height: 28px; }
:host(:not([controls])) .controls { display: none; }
.no3d canvas { visibility: hidden; }
`;

/** @type {CSSStyleSheet | null} */
let sheet = null;

/** @param {string | null} text */
const isOff = (text) => text !== null && /^(false|off|no|0)$/i.test(text.trim());

export class PopupCard extends HTMLElement {
  static get observedAttributes() {
    return ['src', 'preset', 'angle', 'controls', 'backend', ...Object.keys(OPTIONS)];
  }

  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    if (!sheet) {
      sheet = new CSSStyleSheet();
      sheet.replaceSync(CSS);
    }
    root.adoptedStyleSheets = [sheet];
    const wrap = document.createElement('div');
    wrap.className = 'wrap';
    wrap.setAttribute('part', 'view');
    const canvas = document.createElement('canvas');
    canvas.setAttribute('aria-label', 'The pop-up card, folded (drag to turn it)');
    const status = document.createElement('div');
    status.className = 'status';
    status.setAttribute('role', 'status');
    wrap.append(canvas, status);
    const controls = document.createElement('div');
    controls.className = 'controls';
    controls.setAttribute('part', 'controls');
    const label = document.createElement('label');
    label.textContent = 'Opening';
    const slider = document.createElement('input');
    Object.assign(slider, { type: 'range', min: '0', max: '180', step: '0.5', value: '90' });
    slider.setAttribute('aria-label', 'Opening angle');
    const out = document.createElement('output');
    out.textContent = '90°';
    const play = document.createElement('button');
    play.type = 'button';
    play.textContent = 'Play';
    play.setAttribute('aria-pressed', 'false');
    controls.append(label, slider, out, play);
    root.append(wrap, controls);
    this.ui = { wrap, canvas, status, slider, out, play };

    /** @type {CardResult | null} */
    this._card = null;
    /** What the card on screen was made from, for its zips (made on download). @type {{ files: InputFile[] | null, options: GenerateOptions } | null} */
    this._made = null;
    /** @type {Source | undefined} set from script; wins over the attribute */
    this._src = undefined;
    /** @type {Generator | null} */
    this._gen = null;
    /** @type {Renderer | null} */
    this._renderer = null;
    /** @type {Promise<void> | null} */
    this._rendererStart = null;
    this._angle = 90;
    this._playing = false;
    this._queued = false;
    this._connected = false;
    this._frame = 0;
    this._ticket = 0;

    slider.addEventListener('input', () => {
      this._stopPlay();
      this._setAngle(Number(slider.value));
    });
    play.addEventListener('click', () => (this._playing ? this._stopPlay() : this._play()));
    orbitGestures(wrap, (fn) => this._with(fn), () => this._renderer !== null);
    new ResizeObserver(() => this._resize()).observe(wrap);
  }

  /** The card on screen (null before the first). @returns {CardResult | null} */
  get card() {
    return this._card;
  }

  /** The model: a URL (the attribute), or a File, Blob, bytes or files set from script. */
  get src() {
    return this._src !== undefined ? this._src : this.getAttribute('src');
  }

  /** @param {Source | undefined} value */
  set src(value) {
    if (typeof value === 'string' || value === null || value === undefined) {
      this._src = undefined;
      if (typeof value === 'string') this.setAttribute('src', value);
      else this.removeAttribute('src');
    } else {
      this._src = value;
    }
    this._schedule();
  }

  /** The options the attributes set (the `preset` attribute's come under them: `_optionsWithPreset`). */
  get options() {
    /** @type {Record<string, unknown>} */
    const o = {};
    for (const [attr, [key, kind]] of Object.entries(OPTIONS)) {
      const text = this.getAttribute(attr);
      if (text === null) continue;
      if (kind === 'bool') o[key] = !isOff(text);
      else if (kind === 'axis' || kind === 'text') o[key] = text.trim().toLowerCase();
      else if (kind === 'message') o[key] = text.replace(/\\n/g, '\n');
      else if (kind === 'position') o[key] = /^(edge|fold)$/i.test(text.trim()) ? text.trim().toLowerCase() : Number(text);
      else if (kind === 'count' && /^(|none)$/i.test(text.trim())) o[key] = null;
      else o[key] = Number(text);
    }
    return /** @type {GenerateOptions} */ (o);
  }

  connectedCallback() {
    this._connected = true;
    this._startRenderer();
    this._schedule();
  }

  disconnectedCallback() {
    this._connected = false;
    this._stopPlay();
    // The worker goes (a card being made is dropped); the compiled module stays for the page.
    this._gen?.worker.terminate();
    this._gen = null;
  }

  /** @param {string} name @param {string | null} old @param {string | null} value */
  attributeChangedCallback(name, old, value) {
    if (old === value) return;
    if (name === 'angle') {
      const a = Number(value ?? 90);
      if (Number.isFinite(a)) this._setAngle(Math.max(0, Math.min(180, a)));
    } else if (name === 'backend') {
      // Read once, when the 3D view starts.
    } else if (name !== 'controls') {
      if (name === 'src') this._src = undefined;
      this._schedule();
    }
  }

  /**
   * Saves the card: `svg` (print style; also `svg-print`, `svg-cutter`, `svg-simulator`),
   * `pdf`, `fold`, `fold-simulator` (the FOLD file for Origami Simulator), `dxf`, `separate`
   * (the cut, score and print files in one zip) or `print-cut-silhouette` / `print-cut-cricut`
   * (print then cut, one zip). Throws if there is no card yet, or if the card cannot be
   * printed and cut for that machine (the reason). The zips and the simulator's FOLD file are
   * built when asked for, in the element's worker: for them it returns a promise of true once
   * saved, or of false when the file could not be built (the reason in the status and an
   * `error` event; the card stays). The other kinds are saved at once.
   * @param {DownloadKind} [kind]
   * @returns {void | Promise<boolean>}
   */
  download(kind = 'svg') {
    const card = this._card;
    if (!card) throw new Error('popup-card: no card yet (wait for the "card" event)');
    if (kind === 'pdf') return download(card.pdf, `${card.title}.pdf`, 'application/pdf');
    if (kind === 'fold') return download(card.fold, `${card.title}.fold`, 'application/json');
    if (kind === 'dxf') return download(card.dxf, `${card.title}.dxf`, 'application/dxf');
    if (kind === 'print-cut-silhouette' || kind === 'print-cut-cricut') {
      const pc = card.printCut[kind === 'print-cut-silhouette' ? 'silhouette' : 'cricut'];
      if (pc.error) throw new Error(`popup-card: ${pc.error}`);
    }
    if (kind === 'separate' || kind === 'print-cut-silhouette' || kind === 'print-cut-cricut' || kind === 'fold-simulator') return this._downloadFile(card, kind);
    const style = kind === 'svg' ? 'print' : kind.replace(/^svg-/, '');
    if (!(style in card.svg)) {
      throw new Error(`popup-card: unknown download kind "${kind}": use svg, svg-cutter, svg-simulator, pdf, fold, fold-simulator, dxf, separate, print-cut-silhouette or print-cut-cricut`);
    }
    const svg = card.svg[/** @type {keyof CardResult['svg']} */ (style)];
    download(svg, `${card.title}-${style}.svg`, 'image/svg+xml');
  }

  /**
   * Builds `card`'s file `kind` in the worker (made again there if it no longer holds the card) and
   * saves it; a failure is shown and sent as an `error` event, never thrown.
   * @param {CardResult} card @param {import('./pkg/popup.js').FileKind} kind
   * @returns {Promise<boolean>}
   */
  async _downloadFile(card, kind) {
    const made = this._made;
    try {
      if (!made) throw new Error('the card is not known to the generator');
      const gen = await this._generator();
      const bytes = await gen.file(card, made.files, made.options, kind);
      const { name, type } = cardFileName(card.title, kind);
      download(bytes, name, type);
      return true;
    } catch (err) {
      const e = /** @type {RunError} */ (err);
      const message = `popup-card: the ${kind} file could not be made: ${e?.message ?? e}`;
      this.ui.status.className = 'status error';
      this.ui.status.textContent = message;
      this.dispatchEvent(new CustomEvent('error', { detail: { message, kind: e?.kind ?? 'internal' } }));
      return false;
    }
  }

  /** Makes the card now (attributes and `src` changes do it by themselves). */
  async generate() {
    this._queued = false;
    if (!this._connected) return;
    // A later call wins, even if this one's model arrives after it.
    const ticket = ++this._ticket;
    let files;
    let options;
    try {
      [files, options] = await Promise.all([this._files(), this._optionsWithPreset()]);
    } catch (err) {
      if (ticket === this._ticket) this._failed(/** @type {RunError} */ (err), 'input');
      return;
    }
    if (ticket !== this._ticket) return;
    try {
      const gen = await this._generator();
      this._status('Starting…', 0);
      const { card, ms } = await gen.run(files, options);
      this._card = card;
      this._made = { files, options };
      this._status(null);
      this._show();
      this.dispatchEvent(new CustomEvent('card', { detail: { card, ms } }));
    } catch (err) {
      const e = /** @type {RunError} */ (err);
      if (e.cancelled) return;
      this._failed(e, e.kind ?? 'internal');
    }
  }

  // ------------------------------------------------------------------------------------------

  _schedule() {
    if (this._queued || !this._connected) return;
    this._queued = true;
    queueMicrotask(() => this.generate());
  }

  /** @param {RunError} err @param {string} kind */
  _failed(err, kind) {
    const message = err?.message ?? String(err);
    this.ui.status.className = 'status error';
    this.ui.status.textContent = this._card ? `${message} (the card shown is the previous one)` : message;
    this.dispatchEvent(new CustomEvent('error', { detail: { message, kind } }));
  }

  /** @param {string | null} stage @param {number} [fraction] */
  _status(stage, fraction = 0) {
    const s = this.ui.status;
    s.className = 'status';
    if (stage === null) {
      s.replaceChildren();
      return;
    }
    const bar = document.createElement('progress');
    bar.max = 1;
    bar.value = fraction;
    s.replaceChildren(document.createTextNode(stage), bar);
  }

  /** @returns {Promise<Generator>} */
  async _generator() {
    if (this._gen && !this._gen.dead) return this._gen;
    this._gen = new Generator(generatorModule(), {
      onProgress: (stage, fraction) => {
        this._status(stage, fraction);
        this.dispatchEvent(new CustomEvent('progress', { detail: { stage, fraction } }));
      },
      onFatal: (message) => this._failed(Object.assign(new Error(message), { kind: 'internal' }), 'internal'),
    });
    return this._gen;
  }

  async _optionsWithPreset() {
    const preset = this.getAttribute('preset');
    const own = this.options;
    if (!preset) return own;
    const popup = await renderModule(renderBuild(this.getAttribute('backend')));
    return { ...popup.presetOptions(/** @type {import('./pkg/popup.js').Preset} */ (preset.trim())), ...own };
  }

  /** The model's files (null: the sample). @returns {Promise<InputFile[] | null>} */
  async _files() {
    const src = this.src;
    if (src === null || src === undefined || src === '') return null;
    if (typeof src === 'string') return fetchModel(new URL(src, document.baseURI));
    if (src instanceof ArrayBuffer || ArrayBuffer.isView(src)) {
      const bytes = src instanceof ArrayBuffer ? new Uint8Array(src) : new Uint8Array(src.buffer, src.byteOffset, src.byteLength);
      return [{ name: nameOf(bytes), bytes: bytes.slice() }];
    }
    const list = Array.isArray(src) ? src : [src];
    return Promise.all(list.map(async (f) => {
      if (f instanceof Blob) {
        const bytes = new Uint8Array(await f.arrayBuffer());
        return { name: f instanceof File ? f.name : nameOf(bytes), bytes };
      }
      return /** @type {InputFile} */ (f);
    }));
  }

  _startRenderer() {
    if (this._renderer || this._rendererStart) return;
    this._rendererStart = (async () => {
      try {
        const r = await createRenderer(this.ui.canvas, this.getAttribute('backend'));
        const used = r.canvas();
        if (used !== this.ui.canvas) {
          if (!used.isConnected) this.ui.canvas.replaceWith(used);
          this.ui.canvas = used;
        }
        this._renderer = r;
        this.ui.wrap.classList.remove('no3d');
        this.dataset.backend = r.backend();
        this._resize();
        this._show();
      } catch (err) {
        this.ui.wrap.classList.add('no3d');
        this.dataset.backend = 'none';
        console.warn('popup-card: 3D view unavailable:', /** @type {Error} */ (err)?.message ?? err);
      }
    })();
  }

  /**
   * Calls the renderer and asks for a frame; a renderer that throws is dropped.
   * @param {(r: Renderer) => void} fn @param {boolean} [redraw]
   */
  _with(fn, redraw = true) {
    const r = this._renderer;
    if (!r) return;
    try {
      fn(r);
      if (redraw && !this._frame) {
        this._frame = requestAnimationFrame(() => {
          this._frame = 0;
          this._with((x) => x.render(), false);
        });
      }
    } catch (err) {
      console.warn('popup-card: 3D view failed:', /** @type {Error} */ (err)?.message ?? err);
      this._renderer = null;
      this.ui.wrap.classList.add('no3d');
    }
  }

  _show() {
    const card = this._card;
    if (!card || !this._renderer) return;
    const first = this.dataset.shown === undefined;
    this._with((r) => {
      r.setCard(card.mesh);
      r.setAngle(this._angle);
      if (first) r.resetView();
    });
    // For pages and tests: how many cards this element has shown in 3D.
    this.dataset.shown = String(Number(this.dataset.shown ?? 0) + 1);
  }

  _resize() {
    const rect = this.ui.wrap.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(rect.width * dpr));
    const h = Math.max(1, Math.round(rect.height * dpr));
    this._with((r) => r.resize(w, h));
  }

  /** @param {number} deg */
  _setAngle(deg) {
    this._angle = deg;
    this.ui.slider.value = String(deg);
    this.ui.out.textContent = `${Math.round(deg)}°`;
    this._with((r) => r.setAngle(deg));
  }

  _play() {
    this._playing = true;
    this.ui.play.textContent = 'Pause';
    this.ui.play.setAttribute('aria-pressed', 'true');
    let dir = this._angle >= 180 ? -1 : this._angle <= 0 ? 1 : -1;
    let last = 0;
    /** @param {number} t */
    const frame = (t) => {
      if (!this._playing) return;
      const dt = last ? Math.min(0.1, (t - last) / 1000) : 0;
      last = t;
      let a = this._angle + dir * 90 * dt;
      if (a <= 0) [a, dir] = [0, 1];
      if (a >= 180) [a, dir] = [180, -1];
      this._setAngle(a);
      requestAnimationFrame(frame);
    };
    requestAnimationFrame(frame);
  }

  _stopPlay() {
    this._playing = false;
    this.ui.play.textContent = 'Play';
    this.ui.play.setAttribute('aria-pressed', 'false');
  }
}

/**
 * A name for a model given as bytes, by its first bytes: a zip archive, an STL (ASCII, or
 * binary by its size) or else a GLB.
 * @param {Uint8Array} b
 */
function nameOf(b) {
  if (b[0] === 0x50 && b[1] === 0x4b) return 'model.zip';
  const head = new TextDecoder().decode(b.subarray(0, 5));
  const count = b.length >= 84 ? new DataView(b.buffer, b.byteOffset, b.byteLength).getUint32(80, true) : -1;
  if (b.length === 84 + 50 * count || head === 'solid') return 'model.stl';
  return 'model.glb';
}

/**
 * Fetches a model: a .glb, a .zip or an .stl; a .gltf and the buffers it names; an .obj, the
 * .mtl files it names and the textures they name (all relative to it; data: URIs stay inside
 * the file).
 * @param {URL} url
 * @returns {Promise<InputFile[]>}
 */
async function fetchModel(url) {
  const get = async (/** @type {URL} */ u) => {
    const res = await fetch(u);
    if (!res.ok) throw Object.assign(new Error(`could not load the model ${u.pathname.split('/').pop()}: HTTP ${res.status}`), { kind: 'input' });
    return new Uint8Array(await res.arrayBuffer());
  };
  const name = decodeURIComponent(url.pathname.split('/').pop() || 'model.glb');
  const bytes = await get(url);
  const files = [{ name, bytes }];
  if (/\.gltf$/i.test(name)) {
    /** @type {{ buffers?: { uri?: string }[] }} */
    let json;
    try {
      json = JSON.parse(new TextDecoder().decode(bytes));
    } catch {
      return files; // the generator names the problem
    }
    for (const b of json.buffers ?? []) {
      if (b.uri && !b.uri.startsWith('data:')) {
        files.push({ name: decodeURIComponent(b.uri), bytes: await get(new URL(b.uri, url)) });
      }
    }
  }
  if (/\.obj$/i.test(name)) {
    /** @param {Uint8Array} text @param {RegExp} re */
    const named = (text, re) => [...new TextDecoder().decode(text).matchAll(re)].map((m) => m[1].trim());
    for (const lib of named(bytes, /^\s*mtllib\s+(.+)$/gm)) {
      const libUrl = new URL(lib, url);
      const libRes = await fetch(libUrl);
      // A missing .mtl or texture is the generator's warning (no colour from it), not an error.
      if (!libRes.ok) continue;
      const mtl = new Uint8Array(await libRes.arrayBuffer());
      files.push({ name: lib, bytes: mtl });
      for (const tex of new Set(named(mtl, /^\s*map_Kd\s+(?:-\S+(?:\s+[-\d.]+)*\s+)*(.+)$/gm))) {
        const texUrl = new URL(tex.replaceAll('\\', '/'), libUrl);
        const res = await fetch(texUrl);
        if (res.ok) files.push({ name: tex, bytes: new Uint8Array(await res.arrayBuffer()) });
      }
    }
  }
  return files;
}

if (!customElements.get('popup-card')) customElements.define('popup-card', PopupCard);
