// The Popup page: controls, the generator worker, the 3D view (wgpu Renderer) and the 2D sheet.
// No framework and no network request but the page's own files.

const $ = (id) => document.getElementById(id);
const SVG_NS = 'http://www.w3.org/2000/svg';
const DEBOUNCE_MS = 150;
const SHEETS = { a4: [210, 297], a5: [148, 210], a3: [297, 420], letter: [215.9, 279.4] };
const NO_EDITS = Object.freeze({ cutouts: Object.freeze([]), moves: Object.freeze([]) });
const HISTORY_MAX = 100;
// Cards kept in memory for undo and redo on each side of the current state; older states
// are regenerated (and so re-verified) when they are visited.
const HISTORY_CARDS = 4;

// ---------------------------------------------------------------------------------------------
// Messages

function showError(message) {
  $('error-text').textContent = message;
  $('error').hidden = false;
}

function clearError() {
  $('error').hidden = true;
  $('error-text').textContent = '';
}

$('error-close').addEventListener('click', clearError);

// ---------------------------------------------------------------------------------------------
// Settings: the controls as a plain object, and the options the generator takes

const CONTROL_IDS = ['resolution', 'rotate', 'ground', 'backdrop', 'smoothing', 'up-axis', 'sheet', 'orientation', 'sheet-w', 'sheet-h', 'margin', 'min-feature'];

function readControls() {
  const v = {};
  for (const id of CONTROL_IDS) v[id] = $(id).value;
  return v;
}

function writeControls(values) {
  for (const id of CONTROL_IDS) if (values[id] !== undefined) $(id).value = values[id];
  syncControlLabels();
}

function sheetSize(c) {
  let [w, h] = c.sheet === 'custom' ? [Number(c['sheet-w']), Number(c['sheet-h'])] : SHEETS[c.sheet];
  const landscape = c.orientation === 'landscape';
  if ((landscape && w < h) || (!landscape && w > h)) [w, h] = [h, w];
  return [w, h];
}

function toOptions(c) {
  const [w, h] = sheetSize(c);
  return {
    resolution: Number(c.resolution),
    rotateDeg: Number(c.rotate),
    ground: Number(c.ground),
    backdrop: Number(c.backdrop),
    smoothing: Number(c.smoothing),
    upAxis: c['up-axis'],
    sheetWidthMm: w,
    sheetHeightMm: h,
    marginMm: Number(c.margin),
    minFeatureMm: Number(c['min-feature']),
  };
}

/** The options of a run: `base` (the card on screen: keeps options no control shows, such as
 * limits), then the controls, then the edits. */
function runOptions(controls, edits, base) {
  const o = { ...(base ?? {}) };
  delete o.edits;
  Object.assign(o, toOptions(controls));
  o.edits = { cutouts: [...edits.cutouts], moves: [...edits.moves] };
  return o;
}

const near = (a, b) => Math.abs(a - b) < 0.05;

/** The controls that show `options` (a project's): the sheet becomes a preset when it is one. */
function controlsFromOptions(options) {
  const d = { ...(state.popup?.defaultOptions?.() ?? {}), ...options };
  const w = Number(d.sheetWidthMm);
  const h = Number(d.sheetHeightMm);
  let sheet = 'custom';
  for (const [name, [a, b]] of Object.entries(SHEETS)) {
    if ((near(a, w) && near(b, h)) || (near(a, h) && near(b, w))) sheet = name;
  }
  return {
    resolution: String(d.resolution),
    rotate: String(d.rotateDeg),
    ground: String(d.ground),
    backdrop: String(d.backdrop),
    smoothing: String(d.smoothing),
    'up-axis': String(d.upAxis),
    sheet,
    orientation: w > h ? 'landscape' : 'portrait',
    'sheet-w': String(w),
    'sheet-h': String(h),
    margin: String(d.marginMm),
    'min-feature': String(d.minFeatureMm),
  };
}

function editsOf(options) {
  const e = options?.edits ?? {};
  return { cutouts: e.cutouts ?? [], moves: e.moves ?? [] };
}

const hasEdits = (e) => e.cutouts.length > 0 || e.moves.length > 0;

/**
 * Edits are in sheet millimetres. When only the sheet or its margin changes, the grid stays
 * and the card is scaled and re-centred: the edits follow it, so they stay on the same cells.
 */
function followSheet(edits, controls) {
  const shown = state.shown;
  if (!shown || !hasEdits(edits) || !state.popup?.sheetFrame) return edits;
  const o = toOptions(controls);
  const was = shown.options;
  if (near(o.sheetWidthMm, was.sheetWidthMm) && near(o.sheetHeightMm, was.sheetHeightMm) && o.marginMm === was.marginMm) return edits;
  let to;
  try {
    const g = shown.card.stats.grid;
    to = state.popup.sheetFrame(g.nx, g.ny, g.nz, o.sheetWidthMm, o.sheetHeightMm, o.marginMm);
  } catch {
    return edits;
  }
  const from = shown.card.frame;
  if (!(to?.mmPerCell > 0) || !(from?.mmPerCell > 0)) return edits;
  const map = ([x, y]) => [
    round3(to.originMm[0] + ((x - from.originMm[0]) / from.mmPerCell) * to.mmPerCell),
    round3(to.originMm[1] + ((y - from.originMm[1]) / from.mmPerCell) * to.mmPerCell),
  ];
  return {
    cutouts: edits.cutouts.map((poly) => poly.map(map)),
    moves: edits.moves.map((m) => ({ ...m, toMm: map(m.toMm) })),
  };
}

const round3 = (v) => Math.round(v * 1000) / 1000;

function syncControlLabels() {
  $('resolution-out').textContent = $('resolution').value;
  $('rotate-out').textContent = `${$('rotate').value}°`;
  $('ground-out').textContent = Number($('ground').value).toFixed(2);
  $('backdrop-out').textContent = Number($('backdrop').value).toFixed(2);
  $('smoothing-out').textContent = $('smoothing').value;
  const custom = $('sheet').value === 'custom';
  $('sheet-w').disabled = !custom;
  $('sheet-h').disabled = !custom;
  if (!custom) {
    const [w, h] = sheetSize(readControls());
    $('sheet-w').value = String(w);
    $('sheet-h').value = String(h);
  }
}

// ---------------------------------------------------------------------------------------------
// The generator worker

class Generator {
  constructor(module, { onProgress, onFatal, onReady }) {
    this.module = module;
    this.onProgress = onProgress;
    this.onFatal = onFatal;
    this.onReady = onReady;
    this.nextId = 1;
    this.job = null;
    this.failedStarts = 0;
    this.start();
  }

  start() {
    this.readyOnce = false;
    this.worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    this.worker.onmessage = (e) => this.message(e.data);
    this.worker.onerror = (e) => {
      e.preventDefault();
      this.died(`the generator stopped unexpectedly${e.message ? `: ${e.message}` : ''}`);
    };
    this.worker.onmessageerror = () => this.died('the generator sent a message that could not be read');
    this.worker.postMessage({ type: 'init', module: this.module });
  }

  restart() {
    this.worker.terminate();
    this.start();
  }

  died(message) {
    const job = this.job;
    this.job = null;
    this.failedStarts += this.readyOnce ? 0 : 1;
    this.worker.terminate();
    if (this.failedStarts >= 3) {
      this.dead = true;
      this.onFatal(`${message}. The generator could not be started; reload the page.`);
      if (job) job.reject(Object.assign(new Error(message), { reported: true }));
      return;
    }
    this.start();
    if (job) job.reject(new Error(message));
    else this.onFatal(`${message}; it was restarted.`);
  }

  message(msg) {
    if (msg.type === 'ready') {
      this.readyOnce = true;
      this.failedStarts = 0;
      this.onReady?.(msg.version);
      return;
    }
    if (msg.type === 'error' && msg.id === null) {
      this.died(msg.message);
      return;
    }
    const job = this.job;
    if (!job || msg.id !== job.id) return; // a stale message of a cancelled run
    if (msg.type === 'progress') {
      this.onProgress(msg.stage, msg.fraction);
    } else if (msg.type === 'result') {
      this.job = null;
      job.resolve({ card: msg.card, ms: msg.ms });
    } else if (msg.type === 'error') {
      this.job = null;
      if (msg.fatal) this.restart();
      job.reject(Object.assign(new Error(msg.message), { kind: msg.kind }));
    }
  }

  get busy() {
    return this.job !== null;
  }

  /** Runs one job; a job already running is cancelled first. */
  run(files, options) {
    if (this.job) this.cancel();
    if (this.dead) {
      return Promise.reject(Object.assign(new Error('the generator could not be started; reload the page'), { reported: true }));
    }
    return new Promise((resolve, reject) => {
      const id = this.nextId++;
      this.job = { id, resolve, reject };
      this.worker.postMessage({ type: 'run', id, files, options });
    });
  }

  /** Stops the running job by terminating the worker and starting a fresh one. */
  cancel() {
    const job = this.job;
    if (!job) return;
    this.job = null;
    this.restart();
    job.reject(Object.assign(new Error('cancelled'), { cancelled: true }));
  }
}

// ---------------------------------------------------------------------------------------------
// State

const state = {
  popup: null,
  generator: null,
  renderer: null,
  backendName: '',
  triedWebGl2: false,
  // What is on screen: the model, the controls that made the card, and the card.
  shown: null, // { model, controls, edits, options, card, ms }; also a state of the history
  // The model the next run uses (the shown one, or one just dropped).
  model: null, // { name, files: InputFile[] | null (the sample) }
  runSeq: 0,
  angle: 90,
  playing: false,
  highlight: -1,
  history: { entries: [], index: -1 },
  planesMode: false,
};

// For tests and for the console: the card on screen and how it was made.
window.__popup = {
  get card() {
    return state.shown?.card ?? null;
  },
  get options() {
    return state.shown?.options ?? null;
  },
  get edits() {
    return state.shown?.edits ?? null;
  },
  get history() {
    return { index: state.history.index, length: state.history.entries.length };
  },
};

// ---------------------------------------------------------------------------------------------
// Running the generator

let debounceTimer = 0;

function scheduleRun() {
  clearTimeout(debounceTimer);
  debounceTimer = setTimeout(() => runGenerator(state.model), DEBOUNCE_MS);
}

function showBusy(on) {
  $('busy').hidden = !on;
  document.body.classList.toggle('busy', on);
  if (on) {
    $('progress-stage').textContent = 'Starting…';
    $('progress').value = 0;
  }
}

function stageLabel(stage) {
  const s = String(stage).replace(/[-_]/g, ' ');
  return s.charAt(0).toUpperCase() + s.slice(1);
}

/**
 * Runs the generator on `model` and shows the card, which the generator has verified. What the
 * card is made with:
 * - `how.controls`: the settings (default: the controls on the page);
 * - `how.edits`: the edits (default: those of the card on screen for the same model, following
 *   a new sheet; none for another model);
 * - `how.options`: exact options (a project, or a state of the history);
 * - `how.history`: `{index}` when going back or forth in the history; otherwise the new card
 *   is pushed onto it. A refused or failed run pushes nothing and keeps the card on screen.
 * Resolves to true when a card was shown.
 */
async function runGenerator(model, how = {}) {
  if (!state.generator || !model) return false;
  clearTimeout(debounceTimer);
  const controls = how.controls ?? readControls();
  let edits = how.edits ?? (state.shown && model === state.shown.model ? state.shown.edits : NO_EDITS);
  if (!how.edits && !how.options) edits = followSheet(edits, controls);
  const options = how.options ?? runOptions(controls, edits, state.shown?.options);
  const seq = ++state.runSeq;
  // Settings changed while this runs apply to this model, not to the one on screen.
  state.model = model;
  showBusy(true);
  try {
    const { card, ms } = await state.generator.run(model.files, options);
    if (seq !== state.runSeq) return false;
    const shown = { model, controls, edits, options, card, ms };
    state.shown = shown;
    state.model = model;
    if (how.controls) writeControls(controls);
    clearError();
    if (how.history && Number.isInteger(how.history.index)) {
      state.history.entries[how.history.index] = shown;
      state.history.index = how.history.index;
      pruneHistory();
    } else {
      pushHistory(shown);
    }
    showCard(card, model);
    return true;
  } catch (err) {
    if (seq !== state.runSeq) return false; // superseded by a newer run
    // The previous card stays, and so do the settings that made it.
    restoreShown();
    if (!err.cancelled && !err.reported) {
      showError(`${how.label ?? model.name}: ${err.message}`);
    } else if (err.reported) {
      showError(err.message);
    }
    return false;
  } finally {
    if (seq === state.runSeq) showBusy(false);
  }
}

// ---------------------------------------------------------------------------------------------
// History: every card shown (settings, edits and model) is a state; undo and redo move
// between them. Nearby states keep their card; farther ones are regenerated when visited.

function pushHistory(entry) {
  const h = state.history;
  h.entries.splice(h.index + 1);
  h.entries.push(entry);
  while (h.entries.length > HISTORY_MAX) h.entries.shift();
  h.index = h.entries.length - 1;
  pruneHistory();
}

function pruneHistory() {
  const h = state.history;
  h.entries.forEach((e, k) => {
    if (Math.abs(k - h.index) > HISTORY_CARDS) e.card = null;
  });
  $('undo').disabled = h.index <= 0;
  $('redo').disabled = h.index >= h.entries.length - 1;
}

async function goHistory(k) {
  const h = state.history;
  if (!state.generator || k < 0 || k >= h.entries.length || k === h.index) return false;
  const e = h.entries[k];
  cancelToolGesture();
  if (!e.card) {
    return runGenerator(e.model, { controls: e.controls, edits: e.edits, options: e.options, history: { index: k } });
  }
  // A kept card: shown at once. A run in progress is stopped; its result would be stale.
  clearTimeout(debounceTimer);
  state.runSeq++;
  if (state.generator.busy) state.generator.cancel();
  showBusy(false);
  h.index = k;
  state.shown = e;
  state.model = e.model;
  writeControls(e.controls);
  clearError();
  pruneHistory();
  showCard(e.card, e.model);
  return true;
}

const undo = () => goHistory(state.history.index - 1);
const redo = () => goHistory(state.history.index + 1);

$('undo').addEventListener('click', undo);
$('redo').addEventListener('click', redo);
window.addEventListener('keydown', (e) => {
  if (e.key === 'Escape') {
    cancelToolGesture();
    return;
  }
  if (!(e.ctrlKey || e.metaKey) || e.altKey) return;
  const t = e.target;
  // Text fields keep their own undo.
  if ((t instanceof HTMLInputElement && ['number', 'text', 'search'].includes(t.type)) || t instanceof HTMLTextAreaElement) return;
  const key = e.key.toLowerCase();
  if (key === 'z' && !e.shiftKey) undo();
  else if ((key === 'z' && e.shiftKey) || key === 'y') redo();
  else return;
  e.preventDefault();
});

function restoreShown() {
  if (state.shown) {
    writeControls(state.shown.controls);
    state.model = state.shown.model;
  }
}

$('cancel').addEventListener('click', () => {
  state.generator?.cancel();
});

// ---------------------------------------------------------------------------------------------
// Files: the picker and dropping anywhere on the page

async function openFiles(fileList) {
  const files = [...fileList];
  if (files.length === 0) return;
  const main = files.find((f) => /\.(glb|gltf)$/i.test(f.name));
  const project = files.find((f) => /\.json$/i.test(f.name));
  if (!main && project) {
    await openProject(project);
    return;
  }
  if (!main) {
    showError(`No model among ${files.map((f) => f.name).join(', ')}: open a .glb, a .gltf with its .bin files, or a .popup.json project.`);
    return;
  }
  let inputs;
  try {
    inputs = await Promise.all(files.map(async (f) => ({ name: f.name, bytes: new Uint8Array(await f.arrayBuffer()) })));
  } catch (err) {
    showError(`Could not read ${main.name}: ${err.message}`);
    return;
  }
  await runGenerator({ name: main.name, files: inputs });
}

$('file-input').addEventListener('change', async (e) => {
  const input = e.currentTarget;
  const files = [...input.files];
  input.value = '';
  await openFiles(files);
});

$('project-input').addEventListener('change', async (e) => {
  const input = e.currentTarget;
  const files = [...input.files];
  input.value = '';
  await openFiles(files);
});

$('load-sample').addEventListener('click', () => runGenerator(SAMPLE, { edits: NO_EDITS }));

const SAMPLE = { name: 'Sample: temple', files: null };

let dragDepth = 0;
const hasFiles = (e) => [...(e.dataTransfer?.types ?? [])].includes('Files');
window.addEventListener('dragenter', (e) => {
  if (!hasFiles(e)) return;
  e.preventDefault();
  dragDepth++;
  document.body.classList.add('dragging');
});
window.addEventListener('dragover', (e) => {
  if (!hasFiles(e)) return;
  e.preventDefault();
  e.dataTransfer.dropEffect = 'copy';
});
window.addEventListener('dragleave', () => {
  dragDepth = Math.max(0, dragDepth - 1);
  if (dragDepth === 0) document.body.classList.remove('dragging');
});
window.addEventListener('drop', (e) => {
  e.preventDefault();
  dragDepth = 0;
  document.body.classList.remove('dragging');
  if (e.dataTransfer?.files?.length) openFiles(e.dataTransfer.files);
});

// ---------------------------------------------------------------------------------------------
// Controls

for (const id of ['resolution', 'rotate', 'ground', 'backdrop', 'smoothing']) {
  $(id).addEventListener('input', () => {
    syncControlLabels();
    scheduleRun();
  });
}
for (const id of ['up-axis', 'sheet', 'orientation', 'sheet-w', 'sheet-h', 'margin', 'min-feature']) {
  // Number fields recompute on 'change' (Enter or leaving the field), not on every keystroke.
  $(id).addEventListener('change', () => {
    syncControlLabels();
    scheduleRun();
  });
}
$('controls').addEventListener('submit', (e) => e.preventDefault());

// ---------------------------------------------------------------------------------------------
// Showing a card

function fmt(n, digits = 2) {
  return Number.isFinite(n) ? n.toFixed(digits) : '—';
}

let cardsShown = 0;

function showCard(card, model) {
  // For tests and styles: how many cards this page has shown.
  document.body.dataset.cards = String(++cardsShown);
  $('model-name').textContent = model.name;
  $('model-name').title = model.name;
  const st = card.stats;
  $('stat-patches').textContent = String(st.patches);
  $('stat-folds').textContent = String(st.folds);
  $('stat-folds').title = `${st.mountains} mountain, ${st.valleys} valley`;
  $('stat-mv').textContent = `${st.mountains} / ${st.valleys}`;
  $('stat-cuts').textContent = String(st.cuts);
  $('stat-triangles').textContent = String(st.triangles);
  $('stat-grid').textContent = `${st.grid.nx}×${st.grid.ny}×${st.grid.nz}`;
  $('stat-grid').title = `resolution N = ${st.resolution}`;
  $('stat-cell').textContent = `${fmt(st.cellSizeMm, 2)} mm`;
  const f = card.fidelity ?? {};
  $('stat-deviation').textContent = `${fmt(f.meanDeviation, 3)} cells`;
  $('stat-exact').textContent = Number.isFinite(f.exactShare) ? `${(100 * f.exactShare).toFixed(1)} %` : '—';
  $('stat-slivers').textContent = String(st.sliversMerged ?? 0);
  $('stat-slivers').title = `patches narrower than ${state.shown?.options?.minFeatureMm ?? 1} mm merged into their neighbours; path weight ${st.pathWeight ?? '—'}`;
  const report = card.report ?? {};
  $('stat-holes').textContent = `${report.holes ?? 0} cells`;
  $('stat-holes').title = 'base faces removed by cut-outs';
  const verdict = $('stat-verdict');
  verdict.textContent = report.ok ? 'passed' : `failed (${(report.problems ?? []).length} problems)`;
  verdict.className = report.ok ? 'ok' : 'bad';
  const problems = $('verifier-problems');
  problems.replaceChildren(...(report.problems ?? []).slice(0, 20).map((p) => {
    const li = document.createElement('li');
    li.textContent = p;
    return li;
  }));
  problems.hidden = !(report.problems ?? []).length;

  const rows = (card.timings ?? []).map((t) => timingRow(t.stage, t.ms));
  const total = (card.timings ?? []).reduce((a, t) => a + t.ms, 0);
  rows.push(timingRow('total', total, 'total'));
  $('timings').tBodies[0].replaceChildren(...rows);

  $('download-svg').disabled = false;
  $('download-fold').disabled = false;
  $('save-project').disabled = false;
  showEditsList(state.shown?.edits ?? NO_EDITS);

  show2d(card);
  show3d(card, model);
}

function timingRow(stage, ms, cls) {
  const tr = document.createElement('tr');
  if (cls) tr.className = cls;
  const a = document.createElement('td');
  a.textContent = stage;
  const b = document.createElement('td');
  b.textContent = `${ms < 10 ? ms.toFixed(1) : Math.round(ms)} ms`;
  tr.append(a, b);
  return tr;
}

// ---------------------------------------------------------------------------------------------
// Downloads

function download(text, filename, type) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = filename;
  a.rel = 'noopener';
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

$('download-svg').addEventListener('click', () => {
  const card = state.shown?.card;
  if (!card) return;
  const style = $('svg-style').value;
  download(card.svg[style], `${card.title}-${style}.svg`, 'image/svg+xml');
});

$('download-fold').addEventListener('click', () => {
  const card = state.shown?.card;
  if (!card) return;
  download(card.fold, `${card.title}.fold`, 'application/json');
});

// ---------------------------------------------------------------------------------------------
// Projects: one JSON file with the model, the settings and the edits

function toBase64(bytes) {
  if (typeof bytes.toBase64 === 'function') return bytes.toBase64();
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

function fromBase64(text) {
  if (typeof Uint8Array.fromBase64 === 'function') return Uint8Array.fromBase64(text);
  const bin = atob(text);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function projectOf(shown) {
  const model = shown.model.files
    ? { files: shown.model.files.map((f) => ({ name: f.name, base64: toBase64(new Uint8Array(f.bytes)) })) }
    : { sample: true };
  return { format: 'popup-project', version: 1, model, options: shown.options };
}

$('save-project').addEventListener('click', () => {
  const shown = state.shown;
  if (!shown) return;
  download(JSON.stringify(projectOf(shown)), `${shown.card.title}.popup.json`, 'application/json');
});

const isObject = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);

/** Reads a project file; throws an Error saying what is wrong with it. */
function readProject(text) {
  let p;
  try {
    p = JSON.parse(text);
  } catch (err) {
    throw new Error(`this is not a Popup project: the file is not JSON (${err.message})`);
  }
  if (!isObject(p) || p.format !== 'popup-project') {
    throw new Error('this is not a Popup project: it needs "format": "popup-project"');
  }
  if (p.version !== 1) {
    throw new Error(`project version ${JSON.stringify(p.version)} is not supported: this page reads version 1`);
  }
  if (!isObject(p.model)) {
    throw new Error('the project has no "model": give {"sample": true} or {"files": [{"name", "base64"}]}');
  }
  let model;
  if (p.model.sample === true) {
    model = SAMPLE;
  } else {
    const list = p.model.files;
    if (!Array.isArray(list) || list.length === 0) {
      throw new Error('the project\'s model has no files: give "files": [{"name", "base64"}] or "sample": true');
    }
    const files = list.map((f, i) => {
      if (!isObject(f) || typeof f.name !== 'string' || !f.name || typeof f.base64 !== 'string') {
        throw new Error(`model file ${i + 1} of the project needs a "name" and a "base64" string`);
      }
      let bytes;
      try {
        bytes = fromBase64(f.base64);
      } catch {
        throw new Error(`model file "${f.name}" of the project is not valid base64`);
      }
      return { name: f.name, bytes };
    });
    const main = files.find((f) => /\.(glb|gltf)$/i.test(f.name));
    if (!main) throw new Error(`the project's model files (${files.map((f) => f.name).join(', ')}) hold no .glb or .gltf`);
    model = { name: main.name, files };
  }
  const options = p.options ?? {};
  if (!isObject(options)) throw new Error('the project\'s "options" must be an object');
  const e = options.edits;
  if (e !== undefined && (!isObject(e) || (e.cutouts !== undefined && !Array.isArray(e.cutouts)) || (e.moves !== undefined && !Array.isArray(e.moves)))) {
    throw new Error('the project\'s "options.edits" must be {"cutouts": [...], "moves": [...]}');
  }
  return { model, options };
}

/** Opens a project: the model, the settings and the edits, regenerated (and so re-verified). */
async function openProject(file) {
  let project;
  try {
    project = readProject(await file.text());
  } catch (err) {
    showError(`${file.name}: ${err.message}`);
    return false;
  }
  const { model, options } = project;
  const controls = controlsFromOptions(options);
  writeControls(controls);
  return runGenerator(model, { controls, edits: editsOf(options), options, label: file.name });
}

// ---------------------------------------------------------------------------------------------
// 2D view: the print-style SVG and an overlay of the patches

let overlayPaths = [];

/** Parses our own SVG output and keeps only inert SVG (no scripts, handlers or external refs). */
function parseSvg(text) {
  const doc = new DOMParser().parseFromString(text, 'image/svg+xml');
  const root = doc.documentElement;
  if (doc.getElementsByTagName('parsererror').length || root.localName !== 'svg') {
    throw new Error('the card SVG could not be parsed');
  }
  for (const el of [...root.querySelectorAll('script, foreignObject, iframe, image, use')]) el.remove();
  for (const el of [root, ...root.querySelectorAll('*')]) {
    for (const attr of [...el.attributes]) {
      const name = attr.name.toLowerCase();
      const value = attr.value.trim().toLowerCase();
      if (name.startsWith('on') || name === 'style' || ((name === 'href' || name === 'xlink:href') && !value.startsWith('#'))) {
        el.removeAttribute(attr.name);
      }
    }
  }
  return document.importNode(root, true);
}

function layerOf(svg, kind) {
  for (const g of svg.querySelectorAll('g')) {
    const names = [g.id, g.getAttribute('class'), g.getAttribute('inkscape:label'), g.getAttribute('data-layer')]
      .filter(Boolean)
      .join(' ')
      .toLowerCase();
    if (names.includes(kind)) return g;
  }
  return null;
}

function updateLegend(svg) {
  for (const kind of ['cut', 'mountain', 'valley']) {
    const g = layerOf(svg, kind);
    const swatch = $(`swatch-${kind}`);
    if (!g || !swatch) continue;
    const first = g.querySelector('line, path, polyline') ?? g;
    const pick = (a) => first.getAttribute(a) ?? g.getAttribute(a);
    const stroke = pick('stroke');
    if (stroke) swatch.setAttribute('stroke', stroke);
    const dash = pick('stroke-dasharray');
    if (dash && dash !== 'none') swatch.setAttribute('stroke-dasharray', dash);
    else swatch.removeAttribute('stroke-dasharray');
  }
}

function ringPath(ring) {
  let d = '';
  for (let i = 0; i + 1 < ring.length; i += 2) {
    d += `${i === 0 ? 'M' : 'L'}${ring[i].toFixed(3)} ${ring[i + 1].toFixed(3)}`;
  }
  return d ? `${d}Z` : '';
}

function show2d(card) {
  const host = $('sheet2d');
  let svg;
  try {
    svg = parseSvg(card.svg.print);
  } catch (err) {
    host.replaceChildren();
    showError(err.message);
    return;
  }
  svg.removeAttribute('width');
  svg.removeAttribute('height');
  svg.setAttribute('preserveAspectRatio', 'xMidYMid meet');
  svg.setAttribute('role', 'img');
  svg.classList.add('sheet-svg');
  if (!svg.getAttribute('viewBox')) svg.setAttribute('viewBox', `0 0 ${card.sheet.widthMm} ${card.sheet.heightMm}`);

  const overlay = document.createElementNS(SVG_NS, 'g');
  overlay.setAttribute('class', 'patch-overlay');
  overlayPaths = card.patches.map((p) => {
    const path = document.createElementNS(SVG_NS, 'path');
    path.setAttribute('d', p.outline.map(ringPath).join(''));
    path.setAttribute('fill-rule', 'evenodd');
    path.setAttribute('class', `patch ${p.role} ${p.orientation}`);
    path.dataset.patch = String(p.index);
    overlay.append(path);
    return path;
  });
  // Under the lines, so that the lines stay visible over a highlighted patch.
  const paper = [...svg.children].find((c) => c.localName === 'rect');
  if (paper) paper.after(overlay);
  else svg.prepend(overlay);
  // Edits and the tools' feedback go over the lines.
  const edits = document.createElementNS(SVG_NS, 'g');
  edits.setAttribute('class', 'edit-layer');
  svg.append(edits);
  host.replaceChildren(svg);
  apply2dView(svg, card);
  updateLegend(svg);
  state.highlight = -1;
  drawEdits();
}

// Zoom (wheel) and pan (drag; with a tool on, the middle or right button) of the 2D view, kept
// while the same model is edited on the same sheet, so that an edit does not move the view.
const view2d = { box: null, key: '' };

function apply2dView(svg, card) {
  const key = `${card.sheet.widthMm}x${card.sheet.heightMm}`;
  if (view2d.key !== key || view2d.model !== state.shown?.model) {
    view2d.box = null;
    view2d.key = key;
    view2d.model = state.shown?.model;
  }
  set2dBox(view2d.box);
}

function set2dBox(box) {
  const card = state.shown?.card;
  const svg = sheetSvg();
  if (!card || !svg) return;
  const [W, H] = [card.sheet.widthMm, card.sheet.heightMm];
  if (box) {
    const w = Math.min(W, Math.max(W / 50, box[2]));
    const h = (w * H) / W;
    box = w >= W * 0.999 ? null : [Math.min(Math.max(0, box[0]), W - w), Math.min(Math.max(0, box[1]), H - h), w, h];
  }
  view2d.box = box;
  svg.setAttribute('viewBox', (box ?? [0, 0, W, H]).map((v) => round3(v)).join(' '));
  $('fit-2d').disabled = !box;
}

$('fit-2d').addEventListener('click', () => set2dBox(null));

{
  const host = $('sheet2d');
  host.addEventListener('wheel', (e) => {
    const card = state.shown?.card;
    const at = card && sheetPoint(e);
    if (!at) return;
    e.preventDefault();
    const [W, H] = [card.sheet.widthMm, card.sheet.heightMm];
    const box = view2d.box ?? [0, 0, W, H];
    const unit = e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1;
    const w = Math.min(W, Math.max(W / 50, box[2] * Math.exp(e.deltaY * unit * 0.0015)));
    const f = w / box[2];
    // The point under the pointer stays there.
    set2dBox([at.mm[0] - (at.mm[0] - box[0]) * f, at.mm[1] - (at.mm[1] - box[1]) * f, w, (w * H) / W]);
    drawTool();
  }, { passive: false });
  let pan = null;
  host.addEventListener('contextmenu', (e) => {
    if (view2d.box || tool.kind) e.preventDefault();
  });
  host.addEventListener('pointerdown', (e) => {
    const byButton = e.button === 1 || e.button === 2;
    if (!view2d.box || !(byButton || (e.button === 0 && !tool.kind))) return;
    const at = sheetPoint(e);
    if (!at) return;
    e.preventDefault();
    e.stopImmediatePropagation();
    host.setPointerCapture(e.pointerId);
    pan = { id: e.pointerId, x: e.clientX, y: e.clientY, box: [...view2d.box], mmPerPx: at.mmPerPx };
    host.classList.add('panning');
  });
  host.addEventListener('pointermove', (e) => {
    if (!pan || e.pointerId !== pan.id) return;
    e.stopImmediatePropagation();
    const [x, y, w, h] = pan.box;
    set2dBox([x - (e.clientX - pan.x) * pan.mmPerPx, y - (e.clientY - pan.y) * pan.mmPerPx, w, h]);
  });
  const end = (e) => {
    if (!pan || e.pointerId !== pan.id) return;
    e.stopImmediatePropagation();
    pan = null;
    host.classList.remove('panning');
  };
  host.addEventListener('pointerup', end);
  host.addEventListener('pointercancel', end);
}

function highlight2d(patch) {
  for (const p of host2dHighlighted) p.classList.remove('hl');
  host2dHighlighted = [];
  if (patch >= 0 && overlayPaths[patch]) {
    overlayPaths[patch].classList.add('hl');
    host2dHighlighted.push(overlayPaths[patch]);
  }
}
let host2dHighlighted = [];

function setHighlight(patch) {
  if (patch === state.highlight) return;
  state.highlight = patch;
  highlight2d(patch);
  withRenderer((r) => r.setHighlight(patch));
}

$('sheet2d').addEventListener('pointermove', (e) => {
  if (tool.kind) return;
  const t = e.target;
  const patch = t instanceof SVGElement && t.dataset.patch !== undefined ? Number(t.dataset.patch) : -1;
  setHighlight(patch);
});
$('sheet2d').addEventListener('pointerleave', () => setHighlight(-1));

// ---------------------------------------------------------------------------------------------
// Editing in the 2D view: cut-outs and moved cut-line vertices. Every edit makes a new card,
// which the generator verifies; a refused edit leaves the card on screen as it was.

const tool = { kind: null, drag: null, poly: [] };
const TOOL_HINTS = {
  cutout: 'Drag a rectangle, or click points and double-click to close a polygon. Esc cancels.',
  vertex: 'Drag a vertex of a cut line (dots); it stays within its safe zone.',
};

function setTool(kind) {
  tool.kind = tool.kind === kind ? null : kind;
  tool.drag = null;
  tool.poly = [];
  $('tool-cutout').setAttribute('aria-pressed', String(tool.kind === 'cutout'));
  $('tool-vertex').setAttribute('aria-pressed', String(tool.kind === 'vertex'));
  $('sheet2d').dataset.tool = tool.kind ?? '';
  $('tool-hint').textContent = TOOL_HINTS[tool.kind] ?? '';
  if (tool.kind) setHighlight(-1);
  drawEdits();
}

function cancelToolGesture() {
  if (!tool.drag && tool.poly.length === 0) return;
  tool.drag = null;
  tool.poly = [];
  drawTool();
}

$('tool-cutout').addEventListener('click', () => setTool('cutout'));
$('tool-vertex').addEventListener('click', () => setTool('vertex'));

const sheetSvg = () => $('sheet2d').querySelector('svg.sheet-svg');

/** A pointer position in sheet mm (the inline SVG's viewBox), and the size of a pixel there. */
function sheetPoint(e) {
  const svg = sheetSvg();
  const m = svg?.getScreenCTM();
  if (!m) return null;
  const p = new DOMPoint(e.clientX, e.clientY).matrixTransform(m.inverse());
  return { mm: [p.x, p.y], mmPerPx: 1 / Math.hypot(m.a, m.b) };
}

function svgEl(tag, attrs) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, String(v));
  return el;
}

const pointsAttr = (poly) => poly.map(([x, y]) => `${x.toFixed(3)},${y.toFixed(3)}`).join(' ');

/** The edits of the card on screen, drawn over it, then the tool's own marks. */
function drawEdits() {
  const layer = sheetSvg()?.querySelector('.edit-layer');
  if (!layer) return;
  const shown = state.shown;
  const edits = shown?.edits ?? NO_EDITS;
  const kids = [];
  edits.cutouts.forEach((poly, k) => {
    kids.push(svgEl('polygon', { class: 'cutout', 'data-cutout': k, points: pointsAttr(poly) }));
  });
  const cv = shown?.card?.cutVertices;
  if (cv && edits.moves.length) {
    for (const mv of edits.moves) {
      const j = cutVertexIndex(cv, mv.col, mv.row);
      if (j < 0) continue;
      kids.push(svgEl('circle', { class: 'moved', cx: cv.positionsMm[2 * j], cy: cv.positionsMm[2 * j + 1], r: 1 }));
    }
  }
  if (tool.kind === 'vertex' && cv) {
    // Every movable vertex as a dot, in one path.
    const r = Math.min(0.6, 0.3 * shown.card.frame.mmPerCell);
    let d = '';
    for (let j = 0; j < cv.onFold.length; j++) {
      const x = cv.positionsMm[2 * j];
      const y = cv.positionsMm[2 * j + 1];
      d += `M${(x - r).toFixed(2)} ${y.toFixed(2)}a${r} ${r} 0 1 0 ${2 * r} 0a${r} ${r} 0 1 0 ${-2 * r} 0`;
    }
    kids.push(svgEl('path', { class: 'cut-vertices', d }));
  }
  const toolLayer = svgEl('g', { class: 'tool-layer' });
  kids.push(toolLayer);
  layer.replaceChildren(...kids);
  drawTool();
}

function cutVertexIndex(cv, col, row) {
  for (let j = 0; j < cv.onFold.length; j++) {
    if (cv.lattice[2 * j] === col && cv.lattice[2 * j + 1] === row) return j;
  }
  return -1;
}

/** The rubber band, the polygon being drawn, or the vertex being dragged. */
function drawTool() {
  const g = sheetSvg()?.querySelector('.tool-layer');
  if (!g) return;
  const kids = [];
  const d = tool.drag;
  if (tool.kind === 'cutout') {
    if (d?.moved) {
      const [x0, y0] = d.start;
      const [x1, y1] = d.now;
      kids.push(svgEl('rect', { class: 'rubber', x: Math.min(x0, x1), y: Math.min(y0, y1), width: Math.abs(x1 - x0), height: Math.abs(y1 - y0) }));
    }
    if (tool.poly.length) {
      const pts = d && !d.moved ? tool.poly : [...tool.poly, ...(tool.hover ? [tool.hover] : [])];
      kids.push(svgEl('polyline', { class: 'rubber', points: pointsAttr(pts) }));
      for (const [x, y] of tool.poly) kids.push(svgEl('circle', { class: 'poly-point', cx: x, cy: y, r: 0.8 }));
    }
  } else if (tool.kind === 'vertex' && d?.vertex) {
    const [x, y] = d.vertex.at;
    kids.push(svgEl('circle', { class: `picked${d.vertex.onCut ? '' : ' off-cut'}`, cx: x, cy: y, r: 1.2 }));
    if (d.moved) {
      kids.push(svgEl('line', { class: 'rubber', x1: x, y1: y, x2: d.now[0], y2: d.now[1] }));
      kids.push(svgEl('circle', { class: 'picked target', cx: d.now[0], cy: d.now[1], r: 0.8 }));
    }
  }
  g.replaceChildren(...kids);
}

/**
 * The lattice vertex a press at `p` (mm) picks: the nearest cut-line vertex when one is near,
 * else the lattice vertex under the pointer (which the generator refuses to move, saying why).
 */
function pickVertex(p, mmPerPx) {
  const card = state.shown.card;
  const cv = card.cutVertices;
  const k = card.frame.mmPerCell;
  const [ox, oy] = card.frame.originMm;
  let best = -1;
  let bestD = Infinity;
  for (let j = 0; j < cv.onFold.length; j++) {
    const d = Math.hypot(cv.positionsMm[2 * j] - p[0], cv.positionsMm[2 * j + 1] - p[1]);
    if (d < bestD) [best, bestD] = [j, d];
  }
  if (best >= 0 && bestD <= Math.max(0.75 * k, 10 * mmPerPx)) {
    return { col: cv.lattice[2 * best], row: cv.lattice[2 * best + 1], at: [cv.positionsMm[2 * best], cv.positionsMm[2 * best + 1]], onCut: true };
  }
  const col = Math.round((p[0] - ox) / k);
  const row = Math.round((p[1] - oy) / k);
  const g = card.stats.grid;
  if (col < 0 || col > g.nx || row < -g.nz || row > g.ny) return null;
  return { col, row, at: [ox + col * k, oy + row * k], onCut: false };
}

function runEdit(edits) {
  if (!state.shown) return Promise.resolve(false);
  return runGenerator(state.shown.model, { edits });
}

function addCutout(poly) {
  const e = state.shown.edits;
  return runEdit({ cutouts: [...e.cutouts, poly.map(([x, y]) => [round3(x), round3(y)])], moves: e.moves });
}

function moveVertex(v, to) {
  const e = state.shown.edits;
  const moves = e.moves.filter((m) => m.col !== v.col || m.row !== v.row);
  moves.push({ col: v.col, row: v.row, toMm: [round3(to[0]), round3(to[1])] });
  return runEdit({ cutouts: e.cutouts, moves });
}

{
  const host = $('sheet2d');
  const DRAG_PX = 4;
  host.addEventListener('pointerdown', (e) => {
    if (!tool.kind || e.button !== 0 || !state.shown) return;
    const at = sheetPoint(e);
    if (!at) return;
    e.preventDefault();
    host.setPointerCapture(e.pointerId);
    const drag = { id: e.pointerId, start: at.mm, now: at.mm, x: e.clientX, y: e.clientY, moved: false, mmPerPx: at.mmPerPx };
    if (tool.kind === 'vertex') {
      drag.vertex = pickVertex(at.mm, at.mmPerPx);
      if (!drag.vertex) return;
    }
    tool.drag = drag;
    drawTool();
  });
  host.addEventListener('pointermove', (e) => {
    if (!tool.kind) return;
    const at = sheetPoint(e);
    if (!at) return;
    const d = tool.drag;
    if (d && d.id === e.pointerId) {
      d.now = at.mm;
      if (Math.hypot(e.clientX - d.x, e.clientY - d.y) > DRAG_PX) d.moved = true;
    } else {
      tool.hover = at.mm;
    }
    drawTool();
  });
  const finish = (e) => {
    const d = tool.drag;
    if (!d || d.id !== e.pointerId) return;
    tool.drag = null;
    if (tool.kind === 'cutout') {
      if (d.moved) {
        const [x0, y0] = d.start;
        const [x1, y1] = d.now;
        tool.poly = [];
        drawTool();
        addCutout([[Math.min(x0, x1), Math.min(y0, y1)], [Math.max(x0, x1), Math.min(y0, y1)], [Math.max(x0, x1), Math.max(y0, y1)], [Math.min(x0, x1), Math.max(y0, y1)]]);
        return;
      }
      // A click: a point of a polygon; a click on its first point closes it.
      const close = 6 * d.mmPerPx;
      const first = tool.poly[0];
      const last = tool.poly[tool.poly.length - 1];
      if (tool.poly.length >= 3 && Math.hypot(d.now[0] - first[0], d.now[1] - first[1]) < close) {
        commitPolygon();
        return;
      }
      if (!last || Math.hypot(d.now[0] - last[0], d.now[1] - last[1]) > 1.5 * d.mmPerPx) tool.poly.push(d.now);
      drawTool();
    } else if (tool.kind === 'vertex') {
      drawTool();
      if (d.moved) moveVertex(d.vertex, d.now);
    }
  };
  host.addEventListener('pointerup', finish);
  host.addEventListener('pointercancel', () => {
    tool.drag = null;
    drawTool();
  });
  host.addEventListener('dblclick', (e) => {
    if (tool.kind !== 'cutout') return;
    e.preventDefault();
    if (tool.poly.length >= 3) commitPolygon();
  });
  host.addEventListener('pointerleave', () => {
    tool.hover = null;
    if (!tool.drag) drawTool();
  });
}

function commitPolygon() {
  const poly = tool.poly;
  tool.poly = [];
  drawTool();
  if (poly.length >= 3) addCutout(poly);
}

/** The list of edits under the 2D view, each with a button that removes it. */
function showEditsList(edits) {
  const items = [];
  const item = (label, title, remove, attrs) => {
    const li = document.createElement('li');
    for (const [k, v] of Object.entries(attrs)) li.dataset[k] = String(v);
    const span = document.createElement('span');
    span.textContent = label;
    span.title = title;
    const x = document.createElement('button');
    x.type = 'button';
    x.className = 'remove';
    x.textContent = '×';
    x.setAttribute('aria-label', `Remove ${label.toLowerCase()}`);
    x.addEventListener('click', remove);
    li.append(span, x);
    items.push(li);
    return li;
  };
  edits.cutouts.forEach((poly, k) => {
    const xs = poly.map((p) => p[0]);
    const ys = poly.map((p) => p[1]);
    const size = `${(Math.max(...xs) - Math.min(...xs)).toFixed(1)} × ${(Math.max(...ys) - Math.min(...ys)).toFixed(1)} mm`;
    const li = item(`Cut-out ${k + 1}`, `${poly.length} points, ${size}`, () => {
      runEdit({ cutouts: edits.cutouts.filter((_, j) => j !== k), moves: edits.moves });
    }, { cutout: k });
    const mark = (on) => sheetSvg()?.querySelector(`.cutout[data-cutout="${k}"]`)?.classList.toggle('hl', on);
    li.addEventListener('pointerenter', () => mark(true));
    li.addEventListener('pointerleave', () => mark(false));
  });
  edits.moves.forEach((m, k) => {
    item(`Vertex ${m.col}, ${m.row}`, `moved to ${m.toMm[0].toFixed(1)}, ${m.toMm[1].toFixed(1)} mm`, () => {
      runEdit({ cutouts: edits.cutouts, moves: edits.moves.filter((_, j) => j !== k) });
    }, { move: k });
  });
  $('edits-list').replaceChildren(...items);
  $('edits').hidden = items.length === 0;
}

$('clear-edits').addEventListener('click', () => runEdit({ cutouts: [], moves: [] }));

// ---------------------------------------------------------------------------------------------
// 3D view

const dpr = () => window.devicePixelRatio || 1;

/**
 * Calls the renderer and asks for a frame. A renderer that throws (a lost device, a trap) is
 * dropped: WebGPU falls back to WebGL2 once, otherwise the page goes on without 3D.
 */
function withRenderer(fn, { redraw = true } = {}) {
  const r = state.renderer;
  if (!r) return undefined;
  try {
    const out = fn(r);
    if (redraw) requestRender();
    return out;
  } catch (err) {
    rendererFailed(err);
    return undefined;
  }
}

let renderQueued = false;
function requestRender() {
  if (!state.renderer || renderQueued) return;
  renderQueued = true;
  requestAnimationFrame(() => {
    renderQueued = false;
    withRenderer((r) => r.render(), { redraw: false });
  });
}

function rendererFailed(err) {
  const r = state.renderer;
  if (!r) return;
  state.renderer = null;
  const failed = state.backendName;
  console.warn(`3D view (${failed}) failed:`, err?.message ?? err);
  try {
    r.free();
  } catch {
    // A renderer stuck mid-call cannot be freed; let it go.
  }
  if (failed === 'WebGPU' && !state.triedWebGl2) {
    state.triedWebGl2 = true;
    // A fresh canvas: one that had a WebGPU context cannot give a WebGL2 one.
    const old = $('view3d');
    const fresh = document.createElement('canvas');
    fresh.id = 'view3d';
    old.replaceWith(fresh);
    startRenderer('webgl2');
  } else {
    rendererUnavailable(err);
  }
}

function rendererUnavailable(err) {
  const backend = $('backend');
  backend.textContent = '3D view unavailable';
  if (err) backend.title = String(err?.message ?? err);
  document.body.classList.add('no3d');
}

let viewedModel = null;

function show3d(card, model) {
  withRenderer((r) => {
    r.setCard(card.mesh);
    r.setGhost($('ghost').checked ? card.ghost : null);
    r.setAngle(state.angle);
    r.setHighlight(-1);
    // A new model gets the default view; new settings for the same model keep the user's.
    if (model !== viewedModel) r.resetView();
    viewedModel = model;
  });
}

function setAngle(deg) {
  state.angle = deg;
  $('angle').value = String(deg);
  $('angle-out').textContent = `${Math.round(deg)}°`;
  withRenderer((r) => r.setAngle(deg));
}

$('angle').addEventListener('input', () => {
  stopPlay();
  setAngle(Number($('angle').value));
});

$('ghost').addEventListener('change', () => {
  withRenderer((r) => r.setGhost($('ghost').checked && state.shown ? state.shown.card.ghost : null));
});

$('reset-view').addEventListener('click', () => withRenderer((r) => r.resetView()));

$('tool-planes').addEventListener('click', () => {
  state.planesMode = !state.planesMode;
  $('tool-planes').setAttribute('aria-pressed', String(state.planesMode));
  $('view3d-wrap').classList.toggle('planes', state.planesMode);
});

// Play: close and open the card through the exact pop-up transform, at 90° a second.
let playDir = -1;
let playLast = 0;
function playFrame(t) {
  if (!state.playing) return;
  const dt = playLast ? Math.min(0.1, (t - playLast) / 1000) : 0;
  playLast = t;
  let a = state.angle + playDir * 90 * dt;
  if (a <= 0) {
    a = 0;
    playDir = 1;
  }
  if (a >= 180) {
    a = 180;
    playDir = -1;
  }
  setAngle(a);
  requestAnimationFrame(playFrame);
}
function stopPlay() {
  state.playing = false;
  $('play').textContent = 'Play';
  $('play').setAttribute('aria-pressed', 'false');
}
$('play').addEventListener('click', () => {
  if (state.playing) return stopPlay();
  state.playing = true;
  playLast = 0;
  if (state.angle <= 0) playDir = 1;
  if (state.angle >= 180) playDir = -1;
  $('play').textContent = 'Pause';
  $('play').setAttribute('aria-pressed', 'true');
  requestAnimationFrame(playFrame);
});

/** Mouse: left drag orbits, right or shift drag pans, the wheel zooms. Touch: one finger
 * orbits, two pinch and pan. Hovering picks the patch under the pointer. */
function attachViewControls(wrap) {
  const pointers = new Map(); // id → {x, y}
  let mode = null; // 'orbit' | 'pan' | 'touch'
  let lastPinch = null;

  const pinchOf = () => {
    const [a, b] = [...pointers.values()];
    return { cx: (a.x + b.x) / 2, cy: (a.y + b.y) / 2, d: Math.hypot(a.x - b.x, a.y - b.y) };
  };

  // Moving the ground (lower half of the view) or the backdrop (upper half) by dragging up or
  // down, in "Move planes" mode or with Alt: the slider follows, the card is made on release.
  let planes = null;
  const badge = $('plane-badge');
  const showBadge = () => {
    badge.hidden = !planes;
    if (planes) badge.textContent = `${planes.which === 'ground' ? 'Ground height' : 'Backdrop depth'} ${Number($(planes.which).value).toFixed(2)}`;
  };

  wrap.addEventListener('contextmenu', (e) => e.preventDefault());
  wrap.addEventListener('pointerdown', (e) => {
    if ((state.planesMode || e.altKey) && e.button === 0 && !planes && pointers.size === 0 && state.shown) {
      const rect = wrap.getBoundingClientRect();
      const which = e.clientY - rect.top > rect.height / 2 ? 'ground' : 'backdrop';
      planes = { id: e.pointerId, which, start: Number($(which).value), y: e.clientY, h: Math.max(1, rect.height) };
      wrap.setPointerCapture(e.pointerId);
      showBadge();
      e.preventDefault();
      return;
    }
    if (!state.renderer) return;
    wrap.setPointerCapture(e.pointerId);
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    if (e.pointerType === 'touch') {
      mode = 'touch';
      lastPinch = pointers.size === 2 ? pinchOf() : null;
    } else {
      mode = e.button === 2 || e.button === 1 || e.shiftKey ? 'pan' : 'orbit';
    }
    e.preventDefault();
  });
  wrap.addEventListener('pointermove', (e) => {
    if (planes && e.pointerId === planes.id) {
      const dy = e.clientY - planes.y;
      // Up raises the ground; down brings the backdrop forwards.
      const v = planes.start + (planes.which === 'ground' ? -dy : dy) / planes.h;
      $(planes.which).value = String(Math.round(Math.max(0, Math.min(0.9, v)) * 100) / 100);
      syncControlLabels();
      showBadge();
      return;
    }
    if (!state.renderer) return;
    const p = pointers.get(e.pointerId);
    if (!p) {
      if (e.pointerType === 'mouse') hoverPick(e);
      return;
    }
    const dx = e.clientX - p.x;
    const dy = e.clientY - p.y;
    p.x = e.clientX;
    p.y = e.clientY;
    withRenderer((r) => {
      if (mode === 'touch') {
        if (pointers.size === 1) r.orbit(dx, dy);
        else if (pointers.size === 2) {
          const now = pinchOf();
          if (lastPinch) {
            r.pan((now.cx - lastPinch.cx) * dpr(), (now.cy - lastPinch.cy) * dpr());
            if (lastPinch.d > 0 && now.d > 0) r.zoom(now.d / lastPinch.d);
          }
          lastPinch = now;
        }
      } else if (mode === 'pan') {
        r.pan(dx * dpr(), dy * dpr());
      } else {
        r.orbit(dx, dy);
      }
    });
  });
  const end = (e) => {
    if (planes && e.pointerId === planes.id) {
      const { which, start } = planes;
      planes = null;
      showBadge();
      if (e.type === 'pointerup' && Number($(which).value) !== start) runGenerator(state.model);
      else if (e.type !== 'pointerup') {
        $(which).value = String(start);
        syncControlLabels();
      }
      return;
    }
    pointers.delete(e.pointerId);
    lastPinch = pointers.size === 2 ? pinchOf() : null;
    if (pointers.size === 0) mode = null;
  };
  wrap.addEventListener('pointerup', end);
  wrap.addEventListener('pointercancel', end);
  wrap.addEventListener('pointerleave', (e) => {
    if (!pointers.size && e.pointerType === 'mouse') setHighlight(-1);
  });
  wrap.addEventListener('wheel', (e) => {
    if (!state.renderer) return;
    e.preventDefault();
    const unit = e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1;
    withRenderer((r) => r.zoom(Math.exp(-e.deltaY * unit * 0.0015)));
  }, { passive: false });

  let pickAt = null;
  function hoverPick(e) {
    const first = pickAt === null;
    pickAt = [e.clientX, e.clientY];
    if (!first) return;
    requestAnimationFrame(() => {
      const [cx, cy] = pickAt;
      pickAt = null;
      const patch = withRenderer((r) => {
        const rect = r.canvas().getBoundingClientRect();
        return r.pickPatch(cx - rect.left, cy - rect.top);
      }, { redraw: false });
      setHighlight(typeof patch === 'number' ? patch : -1);
    });
  }
}

function resizeRenderer() {
  const rect = $('view3d-wrap').getBoundingClientRect();
  // The drawing buffer in device pixels.
  const w = Math.max(1, Math.round(rect.width * dpr()));
  const h = Math.max(1, Math.round(rect.height * dpr()));
  withRenderer((r) => r.resize(w, h));
}

async function startRenderer(prefer) {
  const popup = state.popup;
  const backend = $('backend');
  if (typeof popup.Renderer?.create !== 'function') {
    rendererUnavailable();
    return;
  }
  try {
    const canvas = $('view3d');
    const r = await popup.Renderer.create(canvas, prefer);
    const used = r.canvas();
    if (used !== canvas) {
      used.id = 'view3d';
      if (!used.isConnected) (canvas.isConnected ? canvas : backend).before(used);
      if (canvas.isConnected) canvas.remove();
    }
    state.renderer = r;
    state.backendName = r.backend();
    backend.textContent = state.backendName;
    backend.title = '';
    document.body.classList.remove('no3d');
    resizeRenderer();
    withRenderer((x) => x.setAngle(state.angle));
    if (state.shown) {
      viewedModel = null;
      show3d(state.shown.card, state.shown.model);
    }
  } catch (err) {
    console.warn('3D view unavailable:', err?.message ?? err);
    rendererUnavailable(err);
  }
}

// ---------------------------------------------------------------------------------------------
// Start

async function main() {
  syncControlLabels();
  let popup;
  let module;
  try {
    popup = await import('./pkg/popup.js');
    const wasmUrl = new URL('./pkg/popup_bg.wasm', import.meta.url);
    module = await WebAssembly.compileStreaming(fetch(wasmUrl));
    await popup.default({ module_or_path: module });
  } catch (err) {
    showError(`Could not load the generator (web/pkg): ${err.message}. Build it with scripts/build-web.sh.`);
    $('backend').textContent = '3D view unavailable';
    return;
  }
  state.popup = popup;
  $('version').textContent = popup.version();
  state.generator = new Generator(module, {
    onProgress: (stage, fraction) => {
      $('progress-stage').textContent = stageLabel(stage);
      $('progress').value = Math.max(0, Math.min(1, fraction));
    },
    onFatal: (message) => showError(message),
  });
  state.model = SAMPLE;
  const wrap = $('view3d-wrap');
  attachViewControls(wrap);
  new ResizeObserver(resizeRenderer).observe(wrap);
  const prefer = new URLSearchParams(location.search).get('backend') ?? undefined;
  if (prefer === 'webgl2') state.triedWebGl2 = true;
  const rendererReady = startRenderer(prefer);
  await runGenerator(SAMPLE);
  await rendererReady;
  document.body.classList.add('ready');
}

main();
