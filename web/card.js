// @ts-check
// Showing a card: the stats panel, then the 2D sheet and its edits, then (in the next task)
// the 3D view.

import { $ } from './dom.js';
import { state } from './state.js';
import { NO_EDITS } from './settings.js';
import { show2d } from './sheet2d.js';
import { drawEdits, showEditsList, showOpeningsList } from './edit2d.js';
import { show3d } from './view3d.js';
import { placementAfterCard } from './placement.js';

/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./state.js').Model} Model */

/** @param {number | undefined} n @param {number} [digits] */
function fmt(n, digits = 2) {
  return Number.isFinite(n) ? /** @type {number} */ (n).toFixed(digits) : '—';
}

let cardsShown = 0;

/**
 * Under the fold budget's field: what the card took to keep within it. The budget widens the
 * minimum feature (and the relief), then lowers the resolution, on the card only: the fields
 * keep what was set, so the note says what was reached beside what was set.
 * @param {CardResult['budget']} b @param {number} folds
 * @param {{ minFeatureMm?: number, resolution?: number } | undefined} asked
 */
function showBudget(b, folds, asked) {
  const note = $('budget-note');
  note.hidden = !b;
  note.classList.toggle('bad', Boolean(b && !b.met));
  if (!b) {
    note.textContent = '';
    return;
  }
  const mm = (/** @type {number} */ v) => `${Number(v.toFixed(2))} mm`;
  const setMf = asked?.minFeatureMm;
  const widened = Number.isFinite(setMf) && b.minFeatureMm > /** @type {number} */ (setMf) + 1e-9;
  const lowered = Number.isFinite(asked?.resolution) && b.resolution !== asked?.resolution;
  const reached = `min. feature ${mm(b.minFeatureMm)}${widened ? ` (set: ${mm(/** @type {number} */ (setMf))})` : ''}, N = ${b.resolution}${lowered ? ` (set: ${asked?.resolution})` : ''}`;
  if (!b.met) note.textContent = `Over the budget: ${folds} folds of ${b.maxFolds}, even at ${reached}.`;
  else if (widened || lowered) note.textContent = `${folds} of ${b.maxFolds} folds, reached at ${reached}.`;
  else note.textContent = `${folds} of ${b.maxFolds} folds with these settings.`;
}

/**
 * Shows `card` (made from `model`) everywhere on the page. `state.shown` is already this card.
 * @param {CardResult} card
 * @param {Model} model
 */
export function showCard(card, model) {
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
  const k = card.cost;
  if (k) {
    $('stat-cutting').textContent = `${(k.cutLengthMm / 1000).toFixed(2)} m, ${k.corners} corners · narrowest ${k.narrowestMm.toFixed(1)} mm`;
    $('stat-cutting').title = `${k.cutLines} cut lines, ${k.cutLengthMm.toFixed(0)} mm in all; the narrowest pop-up patch is ${k.narrowestMm.toFixed(1)} mm across`;
    $('stat-hand').textContent = `about ${Math.max(1, Math.round(k.handMinutes))} min`;
    $('stat-hand').title = 'cut with a craft knife at 8 mm/s, 2 s a corner, 4 s to score and crease a fold';
  }
  const b = card.budget;
  if (b) $('stat-folds').title += `; budget ${b.maxFolds}: ${b.met ? 'met' : 'not met'} (min. feature ${b.minFeatureMm.toFixed(2)} mm, N = ${b.resolution})`;
  showBudget(b, st.folds, state.shown?.options);
  $('stat-triangles').textContent = String(st.triangles);
  $('stat-grid').textContent = `${st.grid.nx}×${st.grid.ny}×${st.grid.nz}`;
  $('stat-grid').title = `resolution N = ${st.resolution}`;
  $('stat-cell').textContent = `${fmt(st.cellSizeMm, 2)} mm`;
  const f = /** @type {Partial<CardResult['fidelity']>} */ (card.fidelity ?? {});
  $('stat-deviation').textContent = `${fmt(f.meanDeviation, 3)} cells`;
  $('stat-exact').textContent = Number.isFinite(f.exactShare) ? `${(100 * /** @type {number} */ (f.exactShare)).toFixed(1)} %` : '—';
  const v = card.view;
  if (v && Number.isFinite(v.meanMm)) {
    $('stat-view').textContent = `${v.meanMm.toFixed(1)} mm · silhouette ${Math.round(100 * v.iou)} %`;
    $('stat-view').title = `the folded card against the model, seen ${v.views.map((f) => `${f.view === 'front' ? 'from the front' : `from ${f.elevationDeg}° above`}: ${f.meanMm.toFixed(1)} mm, silhouette ${(100 * f.iou).toFixed(1)} %`).join('; ')}`;
  } else {
    $('stat-view').textContent = '—';
    $('stat-view').title = '';
  }
  $('stat-openings').textContent = String(card.openings?.length ?? 0);
  $('stat-openings').title = 'openings cut automatically where the model is open behind a face (arches, gaps)';
  const held = card.held ?? [];
  $('stat-held').textContent = held.length
    ? held.map((h) => `${h.steps} by ${h.supports} support${h.supports === 1 ? '' : 's'}`).join(', ')
    : 'none';
  $('stat-held').title = 'stairs and stepped roofs across the width held as steps by supports at one end (coarser copies of the steps)';
  const colourOn = state.shown?.options?.colour !== false;
  $('stat-colour').textContent = card.colour ? 'from the model' : colourOn ? 'none in the model' : 'off';
  $('stat-colour').title = card.colour ? `the print SVG carries a ${card.colour.dpi} dpi colour layer under the lines` : '';
  const warnings = card.warnings ?? [];
  $('warnings').replaceChildren(...warnings.slice(0, 20).map((w) => {
    const li = document.createElement('li');
    li.textContent = `warning: ${w}`;
    return li;
  }));
  $('warnings').hidden = warnings.length === 0;
  $('stat-slivers').textContent = String(st.sliversMerged ?? 0);
  $('stat-slivers').title = `patches narrower than ${state.shown?.options?.minFeatureMm ?? 1} mm merged into their neighbours; path weight ${st.pathWeight ?? '—'}`;
  const report = /** @type {Partial<CardResult['report']>} */ (card.report ?? {});
  $('stat-holes').textContent = `${report.holes ?? 0} cells`;
  $('stat-holes').title = 'base faces removed by cut-outs and automatic openings';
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
  $('download-fold-simulator').disabled = false;
  $('download-pdf').disabled = false;
  $('download-dxf').disabled = false;
  $('download-separate').disabled = false;
  for (const m of /** @type {const} */ (['silhouette', 'cricut'])) {
    // Disabled, with the reason as its tooltip, when the card cannot be printed and cut so.
    const button = /** @type {HTMLButtonElement} */ ($(`download-print-cut-${m}`));
    const pc = card.printCut[m];
    button.disabled = Boolean(pc.error);
    if (!button.dataset.hint) button.dataset.hint = button.title;
    button.title = pc.error ?? button.dataset.hint;
  }
  $('save-project').disabled = false;
  showEditsList(state.shown?.edits ?? NO_EDITS);
  showOpeningsList(card);

  show2d(card);
  drawEdits();
  placementAfterCard(model);
  // The 3D view in a task of its own: taking a large card in (the 2D sheet, then the mesh
  // upload) would otherwise block the page for one long stretch. Skipped if another card
  // has been shown meanwhile.
  setTimeout(() => {
    if (state.shown?.card === card) show3d(card, model);
  }, 0);
}

/** @param {string} stage @param {number} ms @param {string} [cls] */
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
