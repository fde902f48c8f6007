// @ts-check
// Placement: after the first card of a newly opened model, the worker searches placements
// (up axis, rotation, backdrop, ground; `searchPlacement`). Its candidates are shown as
// thumbnails that apply a placement; the best is applied once by itself if the user has not
// placed the model meanwhile; the up-axis control shows the axis it detected. A new card stops
// a search in progress (the worker is single-threaded and the card comes first); the search
// starts again after the card, unless the user stopped it.

import { $ } from './dom.js';
import { state } from './state.js';
import { PLAIN_PLACEMENT, candidateControls, candidateLabel, hasEdits, samePlacement, samePlacementControls } from './settings.js';
import { readControls, writeControls } from './controls.js';
import { runGenerator, stageLabel } from './run.js';

/** @typedef {import('./state.js').Model} Model */
/** @typedef {import('./state.js').Controls} Controls */
/** @typedef {import('./run.js').RunHow} RunHow */
/** @typedef {import('./pkg/popup.js').PlacementSearch} PlacementSearch */
/** @typedef {import('./pkg/popup.js').PlacementCandidate} PlacementCandidate */
/** @typedef {import('./generator.js').RunError} RunError */

/** Thumbnails shown at most. */
export const MAX_CANDIDATES = 5;

/**
 * What the page knows of one model's placement.
 * - `status`: 'pending' (opened, no card yet), 'searching', 'superseded' (stopped for a new
 *   card: started again after it), 'stopped' (by the user), 'done' or 'failed' (`message`);
 * - `auto`: the best is still to be applied by itself (a model opened, not a project);
 * - `baseline`: the controls of the model's first card (a placement control changed since
 *   means the user has placed the model);
 * - `urls`: the thumbnails' blob URLs;
 * - `stage`, `fraction`: the running search's progress (one bar for the whole search).
 * @typedef {{
 *   status: 'pending' | 'searching' | 'superseded' | 'stopped' | 'done' | 'failed',
 *   auto: boolean, baseline: Controls | null, search: PlacementSearch | null, ms: number,
 *   message: string, urls: string[], stage: string, fraction: number,
 * }} PlacementInfo
 */

/** @type {WeakMap<Model, PlacementInfo>} */
const infos = new WeakMap();

/** @param {boolean} auto @returns {PlacementInfo} */
const freshInfo = (auto) => ({ status: 'pending', auto, baseline: null, search: null, ms: 0, message: '', urls: [], stage: '', fraction: 0 });

/** The search's bar and stage, shown while it runs. @param {PlacementInfo | undefined} info */
function showSearchProgress(info) {
  const on = info?.status === 'searching';
  $('placement-progress-wrap').hidden = !on;
  if (!on || !info) return;
  $('placement-stage').textContent = stageLabel(info.stage || 'starting');
  /** @type {HTMLProgressElement} */ ($('placement-progress')).value = info.fraction;
}

/** @param {PlacementInfo | undefined} info */
function dropUrls(info) {
  for (const u of info?.urls ?? []) URL.revokeObjectURL(u);
  if (info) info.urls = [];
}

/**
 * Opens `model` (a new model, the sample, or a project's): its card is made, then its
 * placements are searched. `auto`: the best placement may be applied by itself (not for a
 * project, whose placement is the user's), and the first card starts fresh, with the plain
 * placement and the detected up axis ({@link PLAIN_PLACEMENT}), not the previous model's;
 * the other settings stay. Resolves to true when the card was shown.
 * @param {Model} model
 * @param {RunHow} [how]
 * @param {{ auto?: boolean }} [opts]
 * @returns {Promise<boolean>}
 */
export async function loadModel(model, how = {}, { auto = true } = {}) {
  const before = infos.get(model);
  const info = freshInfo(auto);
  infos.set(model, info);
  if (auto && !how.controls && !how.options) how = { ...how, controls: { ...readControls(), ...PLAIN_PLACEMENT } };
  // The search's workers start while the first card is made (not for the page's first card:
  // the page loading has enough to do).
  if (state.shown) state.generator?.warmSearch();
  const ok = await runGenerator(model, how);
  if (!ok && before && infos.get(model) === info && info.status === 'pending') {
    // A model on screen opened again, refused: as it was.
    infos.set(model, before);
  } else if (before !== info) {
    dropUrls(before);
  }
  return ok;
}

/** The status for tests and styles: `body[data-placement]` (searching while a search runs). @param {string} status */
function flag(status) {
  document.body.dataset.placement = status;
}

/**
 * After a card of `model` is shown: starts its search (the first card of a model just opened,
 * or after a search stopped for a card), and shows what is known of its placement.
 * @param {Model} model
 */
export function placementAfterCard(model) {
  const info = infos.get(model);
  if (info && state.shown?.model === model && !state.generator?.busy) {
    if (info.status === 'pending') {
      info.baseline = { ...state.shown.controls };
      startSearch(model, info);
    } else if (info.status === 'superseded') {
      startSearch(model, info);
    }
  }
  showPlacement();
}

/** @param {Model} model @param {PlacementInfo} info */
function startSearch(model, info) {
  const shown = state.shown;
  if (!state.generator || !shown) return;
  const options = { ...shown.options };
  delete options.edits;
  info.status = 'searching';
  info.message = '';
  info.stage = '';
  info.fraction = 0;
  flag('searching');
  /** The whole search's progress, one bar (the pool's workers report to it together). @param {string} stage @param {number} fraction */
  const onProgress = (stage, fraction) => {
    if (infos.get(model) !== info || info.status !== 'searching') return;
    info.stage = stage;
    info.fraction = fraction;
    if (state.shown?.model === model) showSearchProgress(info);
  };
  state.generator.search(model.files, options, onProgress).then(
    ({ search, ms }) => {
      if (infos.get(model) !== info) return; // opened again since
      dropUrls(info);
      info.search = search;
      info.ms = ms;
      info.status = 'done';
      model.detectedUp = search.upAxis;
      info.urls = search.candidates.slice(0, MAX_CANDIDATES).map((c) => URL.createObjectURL(new Blob([c.svg ?? ''], { type: 'image/svg+xml' })));
      const applied = autoApply(model, info);
      showPlacement();
      // After the auto-applied run has started (the busy bar is up), so that nothing looks idle between.
      flag(applied ? 'applied' : 'done');
    },
    (/** @type {RunError} */ err) => {
      if (infos.get(model) !== info) return;
      if (err.cancelled) {
        info.status = err.superseded ? 'superseded' : 'stopped';
      } else {
        info.status = 'failed';
        info.message = err.message;
      }
      showPlacement();
      flag(info.status);
    },
  );
}

/**
 * Applies the best placement once, if the user has not placed the model (no placement control
 * changed since its first card, none waiting to run) nor edited the card, and it differs from
 * the placement on screen. Returns true when it did.
 * @param {Model} model
 * @param {PlacementInfo} info
 */
function autoApply(model, info) {
  const shown = state.shown;
  const best = info.search?.candidates[0];
  const was = info.auto;
  info.auto = false;
  if (!was || !best || !shown || shown.model !== model || !info.baseline || state.generator?.busy) return false;
  if (hasEdits(shown.edits)) return false;
  if (!samePlacementControls(shown.controls, info.baseline) || !samePlacementControls(readControls(), info.baseline)) return false;
  if (samePlacement(shown.options, best)) return false;
  applyCandidate(model, best);
  return true;
}

/**
 * Makes the card of `model` with `candidate`'s placement (an undoable state, as any change).
 * @param {Model} model
 * @param {PlacementCandidate} candidate
 */
function applyCandidate(model, candidate) {
  const controls = { ...readControls(), ...candidateControls(candidate, model.detectedUp) };
  writeControls(controls);
  return runGenerator(model, { controls, label: `${model.name} (placement)` });
}

/** The placement panel and the up-axis label, for the model on screen. */
export function showPlacement() {
  const shown = state.shown;
  const model = shown?.model;
  const info = model ? infos.get(model) : undefined;
  const auto = /** @type {HTMLOptionElement | null} */ ($('up-axis').querySelector('option[value="auto"]'));
  if (auto) auto.textContent = model?.detectedUp ? `auto (detected: ${model.detectedUp})` : 'auto';
  const status = $('placement-status');
  const list = $('placement-list');
  $('placement').hidden = !info;
  $('placement-stop').hidden = info?.status !== 'searching';
  showSearchProgress(info);
  $('placement-retry').hidden = !(info && ['stopped', 'failed', 'superseded'].includes(info.status));
  status.classList.toggle('bad', info?.status === 'failed');
  if (!info || !shown || !model) {
    list.replaceChildren();
    return;
  }
  if (info.status === 'searching' || info.status === 'pending') {
    status.textContent = 'Finding the placement that looks most like the model…';
  } else if (info.status === 'failed') {
    status.textContent = `The placement search failed: ${info.message}`;
  } else if (info.status === 'stopped' || info.status === 'superseded') {
    status.textContent = 'The placement search was stopped.';
  } else if (info.search) {
    const s = info.search;
    status.textContent = `${s.tried} placements tried in ${(info.ms / 1000).toFixed(1)} s; up axis ${s.upAxis}. Click one to use it.`;
  }
  const candidates = info.status === 'done' ? (info.search?.candidates ?? []).slice(0, MAX_CANDIDATES) : [];
  list.replaceChildren(...candidates.map((c, k) => {
    const li = document.createElement('li');
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'candidate';
    b.dataset.candidate = String(k);
    b.setAttribute('aria-pressed', String(samePlacement(shown.options, c)));
    const label = candidateLabel(c);
    const v = c.view.views.map((f) => `${f.view === 'front' ? 'front' : `${f.elevationDeg}° above`} ${f.meanMm.toFixed(1)} mm, silhouette ${Math.round(100 * f.iou)} %`).join('; ');
    b.title = `${k === 0 ? 'Best: ' : ''}rotation ${label}; up axis ${c.upAxis}; view deviation ${v}; score ${c.score.toFixed(3)}`;
    const img = document.createElement('img');
    img.src = info.urls[k] ?? '';
    img.alt = '';
    img.decoding = 'async';
    const span = document.createElement('span');
    span.className = 'label';
    span.textContent = `${k === 0 ? 'Best · ' : ''}${label}`;
    b.append(img, span);
    b.addEventListener('click', () => applyCandidate(model, c));
    li.append(b);
    return li;
  }));
}

/** Wires the Stop and Search again buttons, and `window.__popup.placement` for tests. */
export function attachPlacement() {
  $('placement-stop').addEventListener('click', () => state.generator?.stopSearch());
  $('placement-retry').addEventListener('click', () => {
    const model = state.shown?.model;
    const info = model && infos.get(model);
    if (model && info && !state.generator?.busy) {
      startSearch(model, info);
      showPlacement();
    }
  });
  const exposed = /** @type {Window & { __popup?: object }} */ (window).__popup;
  if (exposed) {
    Object.defineProperty(exposed, 'placement', {
      get() {
        const model = state.shown?.model;
        const info = model ? infos.get(model) : undefined;
        return info ? { status: info.status, search: info.search, detectedUp: model?.detectedUp ?? null, workers: state.generator?.pool.size ?? 0 } : null;
      },
    });
    // The search's pool itself, for tests that stop one of its workers.
    Object.defineProperty(exposed, 'searchPool', { get: () => state.generator?.pool ?? null });
  }
}
