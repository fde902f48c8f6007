// The Popup page: controls, the generator worker, the 3D view (wgpu Renderer) and the 2D sheet.
// No framework and no network request but the page's own files.

const $ = (id) => document.getElementById(id);
const SVG_NS = 'http://www.w3.org/2000/svg';
const DEBOUNCE_MS = 150;
const SHEETS = { a4: [210, 297], a5: [148, 210], letter: [215.9, 279.4] };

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

const CONTROL_IDS = ['resolution', 'rotate', 'ground', 'backdrop', 'smoothing', 'up-axis', 'sheet', 'orientation', 'sheet-w', 'sheet-h'];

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
  };
}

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
  shown: null, // { model, controls, card }
  // The model the next run uses (the shown one, or one just dropped).
  model: null, // { name, files: InputFile[] | null (the sample) }
  runSeq: 0,
  angle: 90,
  playing: false,
  highlight: -1,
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

async function runGenerator(model) {
  if (!state.generator || !model) return;
  clearTimeout(debounceTimer);
  const controls = readControls();
  const options = toOptions(controls);
  const seq = ++state.runSeq;
  // Settings changed while this runs apply to this model, not to the one on screen.
  state.model = model;
  showBusy(true);
  try {
    const { card, ms } = await state.generator.run(model.files, options);
    if (seq !== state.runSeq) return;
    state.shown = { model, controls, card, ms };
    state.model = model;
    clearError();
    showCard(card, model);
  } catch (err) {
    if (seq !== state.runSeq) return; // superseded by a newer run
    // The previous card stays, and so do the settings that made it.
    restoreShown();
    if (!err.cancelled && !err.reported) {
      showError(`${model.name}: ${err.message}`);
    } else if (err.reported) {
      showError(err.message);
    }
  } finally {
    if (seq === state.runSeq) showBusy(false);
  }
}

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
  if (!main) {
    showError(`No model among ${files.map((f) => f.name).join(', ')}: open a .glb, or a .gltf with its .bin files.`);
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

$('load-sample').addEventListener('click', () => runGenerator(SAMPLE));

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
for (const id of ['up-axis', 'sheet', 'orientation', 'sheet-w', 'sheet-h']) {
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
  const report = card.report ?? {};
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
  host.replaceChildren(svg);
  updateLegend(svg);
  state.highlight = -1;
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
  const t = e.target;
  const patch = t instanceof SVGElement && t.dataset.patch !== undefined ? Number(t.dataset.patch) : -1;
  setHighlight(patch);
});
$('sheet2d').addEventListener('pointerleave', () => setHighlight(-1));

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

  wrap.addEventListener('contextmenu', (e) => e.preventDefault());
  wrap.addEventListener('pointerdown', (e) => {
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
