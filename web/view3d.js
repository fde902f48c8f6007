// @ts-check
// The 3D view: the wgpu Renderer (WebGPU, or WebGL2), the opening angle and Play, the camera
// under the pointer, and moving the ground and backdrop planes by dragging.

import { $ } from './dom.js';
import { state } from './state.js';
import { syncControlLabels } from './controls.js';
import { runGenerator } from './run.js';
import { orbitGestures } from './orbit.js';
import { createRenderer } from './wasm.js';

/** @typedef {import('./pkg-webgl/popup_webgl.js').Renderer} Renderer */
/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./state.js').Model} Model */

const dpr = () => window.devicePixelRatio || 1;

/**
 * Calls the renderer and asks for a frame. A renderer that throws (a lost device, a trap) is
 * dropped: WebGPU falls back to WebGL2 once, otherwise the page goes on without 3D.
 * @template T
 * @param {(r: Renderer) => T} fn
 * @param {{ redraw?: boolean }} [opts]
 * @returns {T | undefined}
 */
export function withRenderer(fn, { redraw = true } = {}) {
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

/** @param {unknown} err */
const messageOf = (err) => /** @type {{ message?: string } | null | undefined} */ (err)?.message ?? err;

/** @param {unknown} err */
function rendererFailed(err) {
  const r = state.renderer;
  if (!r) return;
  state.renderer = null;
  const failed = state.backendName;
  console.warn(`3D view (${failed}) failed:`, messageOf(err));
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

/** The page without a 3D view (the reason in the corner's tooltip). @param {unknown} [err] */
function rendererUnavailable(err) {
  const backend = $('backend');
  backend.textContent = '3D view unavailable';
  if (err) backend.title = String(messageOf(err));
  document.body.classList.add('no3d');
}

/** The model whose view the camera shows (a new one resets it). @type {Model | null} */
let viewedModel = null;

/** Shows `card` (made from `model`) in the 3D view. @param {CardResult} card @param {Model} model */
export function show3d(card, model) {
  withRenderer((r) => {
    r.setCard(card.mesh);
    r.setGhost($('ghost').checked ? card.ghost : null);
    r.setAngle(state.angle);
    r.setHighlight(-1);
    // A new model gets the default view; new settings for the same model keep the user's.
    if (model !== viewedModel) r.resetView();
    viewedModel = model;
  });
  // For the first-card measurement (tests/bench/first-card.mjs): the frame that draws the
  // first card, queued after the render request, marks the time.
  if (state.renderer && !performance.getEntriesByName('popup:first-card').length) {
    requestAnimationFrame(() => {
      if (!performance.getEntriesByName('popup:first-card').length) performance.mark('popup:first-card');
    });
  }
}

/** The card's opening angle, degrees (0 closed, 90 standing, 180 flat). @param {number} deg */
function setAngle(deg) {
  state.angle = deg;
  $('angle').value = String(deg);
  $('angle-out').textContent = `${Math.round(deg)}°`;
  withRenderer((r) => r.setAngle(deg));
}

// Play: close and open the card through the exact pop-up transform, at 90° a second.
let playDir = -1;
let playLast = 0;
/** @param {number} t */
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

/** Wires the controls under the 3D view: the angle, Play, the ghost, Reset view, Move planes. */
export function attachView3d() {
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
}

/**
 * The pointer on the 3D view: the camera (orbit.js), moving the planes, and hovering, which
 * picks the patch under the pointer (`onHover`, -1: none). Also keeps the drawing buffer at
 * the view's size.
 * @param {{ onHover: (patch: number) => void }} hooks
 */
export function attachViewControls({ onHover }) {
  const wrap = $('view3d-wrap');

  // Moving the ground (lower half of the view) or the backdrop (upper half) by dragging up or
  // down, in "Move planes" mode or with Alt: the slider follows, the card is made on release.
  // Added before the camera's listeners: a pointer taken here does not reach them.
  /** @type {{ id: number, which: 'ground' | 'backdrop', start: number, y: number, h: number } | null} */
  let planes = null;
  const badge = $('plane-badge');
  const showBadge = () => {
    badge.hidden = !planes;
    if (planes) badge.textContent = `${planes.which === 'ground' ? 'Ground height' : 'Backdrop depth'} ${Number($(planes.which).value).toFixed(2)}`;
  };

  wrap.addEventListener('pointerdown', (e) => {
    if ((state.planesMode || e.altKey) && e.button === 0 && !planes && !orbit.dragging() && state.shown) {
      const rect = wrap.getBoundingClientRect();
      const which = e.clientY - rect.top > rect.height / 2 ? 'ground' : 'backdrop';
      planes = { id: e.pointerId, which, start: Number($(which).value), y: e.clientY, h: Math.max(1, rect.height) };
      wrap.setPointerCapture(e.pointerId);
      showBadge();
      e.preventDefault();
      e.stopImmediatePropagation();
    }
  });
  wrap.addEventListener('pointermove', (e) => {
    if (planes && e.pointerId === planes.id) {
      const dy = e.clientY - planes.y;
      // Up raises the ground; down brings the backdrop forwards.
      const v = planes.start + (planes.which === 'ground' ? -dy : dy) / planes.h;
      $(planes.which).value = String(Math.round(Math.max(0, Math.min(0.9, v)) * 100) / 100);
      syncControlLabels();
      showBadge();
      e.stopImmediatePropagation();
    } else if (state.renderer && !orbit.dragging() && e.pointerType === 'mouse') {
      hoverPick(e);
    }
  });
  /** @param {PointerEvent} e */
  const end = (e) => {
    if (!planes || e.pointerId !== planes.id) return;
    const { which, start } = planes;
    planes = null;
    showBadge();
    if (e.type === 'pointerup' && Number($(which).value) !== start) runGenerator(state.model);
    else if (e.type !== 'pointerup') {
      $(which).value = String(start);
      syncControlLabels();
    }
    e.stopImmediatePropagation();
  };
  wrap.addEventListener('pointerup', end);
  wrap.addEventListener('pointercancel', end);
  const orbit = orbitGestures(wrap, (fn) => withRenderer(fn), () => state.renderer !== null);
  wrap.addEventListener('pointerleave', (e) => {
    if (!orbit.dragging() && e.pointerType === 'mouse') onHover(-1);
  });

  /** @type {[number, number] | null} */
  let pickAt = null;
  /** @param {PointerEvent} e */
  function hoverPick(e) {
    const first = pickAt === null;
    pickAt = [e.clientX, e.clientY];
    if (!first) return;
    requestAnimationFrame(() => {
      const [cx, cy] = /** @type {[number, number]} */ (pickAt);
      pickAt = null;
      const patch = withRenderer((r) => {
        const rect = r.canvas().getBoundingClientRect();
        return r.pickPatch(cx - rect.left, cy - rect.top);
      }, { redraw: false });
      onHover(typeof patch === 'number' ? patch : -1);
    });
  }

  new ResizeObserver(resizeRenderer).observe(wrap);
}

/** The drawing buffer at the view's size in device pixels. */
function resizeRenderer() {
  const rect = $('view3d-wrap').getBoundingClientRect();
  // The drawing buffer in device pixels.
  const w = Math.max(1, Math.round(rect.width * dpr()));
  const h = Math.max(1, Math.round(rect.height * dpr()));
  withRenderer((r) => r.resize(w, h));
}

/**
 * Starts the 3D view on the canvas (`prefer`: "webgpu", "webgl2" or automatic) and shows the
 * card on screen in it; without one, the page says so and goes on.
 * @param {string} [prefer]
 */
export async function startRenderer(prefer) {
  const backend = $('backend');
  try {
    const canvas = $('view3d');
    const r = await createRenderer(canvas, prefer);
    const used = r.canvas();
    if (used !== canvas) {
      used.id = 'view3d';
      if (!used.isConnected) (canvas.isConnected ? canvas : backend).before(used);
      if (canvas.isConnected) canvas.remove();
    }
    state.renderer = r;
    state.backendName = r.backend();
    performance.mark('popup:renderer-ready');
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
    console.warn('3D view unavailable:', messageOf(err));
    rendererUnavailable(err);
  }
}
