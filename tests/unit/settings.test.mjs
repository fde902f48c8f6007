// Unit tests of web/settings.js: the controls ⇄ the generator's options, and edits that follow
// a new sheet.   cd tests && npm run unit

import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  CONTROL_IDS, NO_EDITS, PLACEMENT_IDS, PRESETS, SHEETS, presetOf, candidateControls, candidateLabel, controlsFromOptions,
  editsOf, followSheet, hasEdits, round3, runOptions, samePlacement, samePlacementControls, sheetSize,
  sliderDeg, toOptions, upAxisOf,
} from '../../web/settings.js';

/** The controls as the page starts (index.html). */
const DEFAULT_CONTROLS = Object.freeze({
  resolution: '128', rotate: '0', ground: '0', backdrop: '0', smoothing: '20', 'up-axis': 'auto',
  sheet: 'a4', orientation: 'portrait', 'sheet-w': '210', 'sheet-h': '297', margin: '10',
  'min-feature': '1', relief: '0', step: '0', 'min-island': '0', 'strict-feature': 'false', 'straight-cuts': 'false', outlines: 'true', 'fit-grid': 'false', openings: 'true', supports: 'true', 'max-folds': '',
  preset: 'custom', 'model-colours': 'true', paper: '#ffffff', perforate: '',
  message: '', 'message-on': 'ground', 'message-position': 'edge', 'message-size': '6', 'message-mode': 'print',
});
const controls = (over = {}) => ({ ...DEFAULT_CONTROLS, ...over });

test('the controls are the ones the form has, in one list', () => {
  assert.deepEqual([...CONTROL_IDS].sort(), Object.keys(DEFAULT_CONTROLS).sort());
});

test('sheetSize turns presets and custom sizes to the orientation', () => {
  assert.deepEqual(sheetSize(controls()), [210, 297]);
  assert.deepEqual(sheetSize(controls({ orientation: 'landscape' })), [297, 210]);
  assert.deepEqual(sheetSize(controls({ sheet: 'letter' })), [215.9, 279.4]);
  assert.deepEqual(sheetSize(controls({ sheet: 'a3', orientation: 'landscape' })), [420, 297]);
  // Custom: the fields' numbers, swapped when they disagree with the orientation.
  assert.deepEqual(sheetSize(controls({ sheet: 'custom', 'sheet-w': '100', 'sheet-h': '150' })), [100, 150]);
  assert.deepEqual(sheetSize(controls({ sheet: 'custom', 'sheet-w': '150', 'sheet-h': '100' })), [100, 150]);
  assert.deepEqual(sheetSize(controls({ sheet: 'custom', 'sheet-w': '100', 'sheet-h': '150', orientation: 'landscape' })), [150, 100]);
  // A preset ignores the custom fields.
  assert.deepEqual(sheetSize(controls({ sheet: 'a5', 'sheet-w': '1', 'sheet-h': '2' })), SHEETS.a5);
});

test('toOptions converts every control to the option the generator takes', () => {
  const o = toOptions(controls({
    resolution: '200', rotate: '-45', ground: '0.25', backdrop: '0.5', smoothing: '3',
    'up-axis': 'z', orientation: 'landscape', margin: '7.5', 'min-feature': '0.4', openings: 'false',
    supports: 'false', 'model-colours': 'false', paper: '#FFEEDD', 'straight-cuts': 'true', 'fit-grid': 'true',
  }));
  assert.deepEqual(o, {
    resolution: 200, rotateDeg: -45, ground: 0.25, backdrop: 0.5, smoothing: 3, upAxis: 'z',
    sheetWidthMm: 297, sheetHeightMm: 210, marginMm: 7.5, minFeatureMm: 0.4, reliefMm: 0, stepMm: 0,
    minIslandMm2: 0, strictFeature: false, straightCuts: true, outlines: true, fitGrid: true, openings: false, supports: false, maxFolds: null,
    colour: false, paper: '#ffeedd', perforate: null,
    message: '', messageOn: 'ground', messagePosition: 'edge', messageSize: 6, messageMode: 'print',
  });
  for (const [k, v] of Object.entries(o)) if (!['upAxis', 'openings', 'supports', 'strictFeature', 'straightCuts', 'outlines', 'fitGrid', 'maxFolds', 'colour', 'paper', 'perforate', 'message', 'messageOn', 'messagePosition', 'messageMode'].includes(k)) assert.equal(typeof v, 'number', k);
  assert.equal(toOptions(controls()).colour, true, 'the model\'s colours are on by default');
  assert.equal(toOptions(controls({ paper: 'red' })).paper, '#ffffff', 'a colour the generator cannot read is white');
  assert.equal(toOptions(controls({ 'max-folds': '150' })).maxFolds, 150, 'a fold budget');
  assert.equal(toOptions(controls()).openings, true, 'automatic openings are on by default');
  assert.equal(toOptions(controls()).supports, true, 'supports are on by default');
  assert.equal(toOptions(controls()).straightCuts, false, 'the cut lines are smoothed by default');
  assert.equal(toOptions(controls()).fitGrid, false, 'the plain grid by default');
  assert.equal(toOptions(controls()).outlines, true, 'the cut lines on the model\'s outlines by default');
  assert.equal(toOptions(controls({ outlines: 'false' })).outlines, false, 'unchecked: the grid\'s lines');
  assert.equal(controlsFromOptions({ resolution: 64 }, {}).outlines, 'true', 'options written before the outlines: on');
  assert.equal(controlsFromOptions({ outlines: false }, {}).outlines, 'false');
  assert.equal(controlsFromOptions({ fitGrid: true }, {})['fit-grid'], 'true', 'a project with the grid on its planes');
  assert.equal(controlsFromOptions({ resolution: 64 }, {})['fit-grid'], 'false', 'options written before it: the plain grid');
  assert.equal(toOptions(controls()).perforate, null, 'fold lines by default');
  assert.deepEqual(toOptions(controls({ perforate: 'card' })).perforate, { dashMm: 1.5, gapMm: 1 });
  assert.equal(toOptions(controls({ perforate: 'toString' })).perforate, null, 'only the presets');
  for (const name of ['card', 'heavy', 'paper']) {
    assert.equal(controlsFromOptions(toOptions(controls({ perforate: name }))).perforate, name, 'both ways');
  }
  assert.equal(controlsFromOptions({ perforate: { dashMm: 7, gapMm: 2 } }).perforate, '', 'not a preset: fold lines shown');
  const m = toOptions(controls({ message: 'Happy\nBirthday', 'message-on': 'backdrop', 'message-size': '8.5', 'message-mode': 'stencil' }));
  assert.deepEqual([m.message, m.messageOn, m.messageSize, m.messageMode], ['Happy\nBirthday', 'backdrop', 8.5, 'stencil']);
  const back = controlsFromOptions(m);
  assert.deepEqual([back.message, back['message-on'], back['message-size'], back['message-mode']], ['Happy\nBirthday', 'backdrop', '8.5', 'stencil'], 'both ways');
  assert.equal(toOptions(controls({ 'message-on': 'roof', 'message-mode': 'x' })).messageOn, 'ground', 'only the two halves');
  assert.equal(toOptions(controls({ 'message-position': 'fold' })).messagePosition, 'fold');
  assert.equal(toOptions(controls({ 'message-position': 'middle' })).messagePosition, 'edge', 'only the two places');
  assert.equal(controlsFromOptions({ messagePosition: 'fold' }, {})['message-position'], 'fold', 'both ways');
  assert.equal(controlsFromOptions({ messagePosition: 12 }, {})['message-position'], 'edge', 'a distance from the free edge shows as the edge');
});

test('the up axis: auto is the detected axis, else Y; Y and Z are themselves', () => {
  assert.equal(toOptions(controls()).upAxis, 'y', 'auto before a search: Y, as glTF says');
  assert.equal(toOptions(controls(), 'z').upAxis, 'z', 'auto after a search that found Z');
  assert.equal(toOptions(controls({ 'up-axis': 'y' }), 'z').upAxis, 'y', 'a chosen axis wins');
  assert.equal(toOptions(controls({ 'up-axis': 'z' }), 'y').upAxis, 'z');
  assert.equal(upAxisOf('auto', null), 'y');
  assert.equal(upAxisOf('auto', undefined), 'y');
  assert.equal(runOptions(controls(), NO_EDITS, null, 'z').upAxis, 'z');
});

test('runOptions: the base options, then the controls, then copies of the edits', () => {
  const edits = { cutouts: [[[1, 2], [3, 2], [3, 4]]], moves: [{ col: 1, row: 2, toMm: [5, 6] }], closedOpenings: [[7, 8]] };
  const base = { limits: { maxTriangles: 9 }, resolution: 64, edits: { cutouts: [[[0, 0]]] } };
  const o = runOptions(controls(), edits, base);
  assert.deepEqual(o.limits, { maxTriangles: 9 }, 'options no control shows are kept');
  assert.equal(o.resolution, 128, 'the controls win over the base');
  assert.deepEqual(o.edits, edits, 'the edits given, not the base\'s');
  assert.notEqual(o.edits.cutouts, edits.cutouts, 'a copy of the lists');
  assert.notEqual(o.edits.moves, edits.moves);
  assert.notEqual(o.edits.closedOpenings, edits.closedOpenings);
  assert.deepEqual(base.edits, { cutouts: [[[0, 0]]] }, 'the base is not changed');
  assert.deepEqual(runOptions(controls(), NO_EDITS, null).edits, { cutouts: [], moves: [], closedOpenings: [] });
  assert.equal(runOptions(controls({ openings: 'false' }), NO_EDITS, { openings: true }).openings, false, 'the setting wins over the base');
  assert.equal('limits' in runOptions(controls(), NO_EDITS, undefined), false);
});

test('controlsFromOptions finds presets (either way round, within 0.05 mm) and fills in defaults', () => {
  const defaults = toOptions(controls());
  assert.deepEqual(controlsFromOptions({}, defaults), DEFAULT_CONTROLS, 'defaults alone give the start');
  const land = controlsFromOptions({ sheetWidthMm: 297.04, sheetHeightMm: 210 }, defaults);
  assert.equal(land.sheet, 'a4');
  assert.equal(land.orientation, 'landscape');
  assert.equal(land['sheet-w'], '297.04');
  assert.equal(controlsFromOptions({ sheetWidthMm: 279.4, sheetHeightMm: 215.9 }, defaults).sheet, 'letter');
  const custom = controlsFromOptions({ sheetWidthMm: 100, sheetHeightMm: 297.1 }, defaults);
  assert.equal(custom.sheet, 'custom');
  assert.equal(custom.orientation, 'portrait');
  assert.equal(controlsFromOptions({ sheetWidthMm: 210.1, sheetHeightMm: 297 }, defaults).sheet, 'custom', '0.1 mm off is not A4');
  const c = controlsFromOptions({ resolution: 300, upAxis: 'z', minFeatureMm: 2, openings: false }, defaults);
  assert.equal(c.resolution, '300');
  assert.equal(c['up-axis'], 'z');
  assert.equal(c.openings, 'false');
  assert.equal(controlsFromOptions({ upAxis: 'y' }, defaults)['up-axis'], 'y', 'a project\'s axis is kept');
  assert.equal(controlsFromOptions({}, { ...defaults, upAxis: 'y' })['up-axis'], 'auto', 'no axis given: auto');
  // Options written before automatic openings: the default, on.
  assert.equal(controlsFromOptions({ resolution: 64 }, {})['openings'], 'true');
  assert.equal(controlsFromOptions({ resolution: 64 }, {}).supports, 'true', 'and before supports');
  assert.equal(controlsFromOptions({ supports: false }, {}).supports, 'false');
  assert.equal(controlsFromOptions({ resolution: 64 }, {})['straight-cuts'], 'false', 'options written before straight cut lines: smoothed');
  assert.equal(controlsFromOptions({ straightCuts: true }, defaults)['straight-cuts'], 'true');
  assert.equal(controlsFromOptions({ resolution: 64 }, { ...defaults, openings: true }).openings, 'true');
  assert.equal(c['min-feature'], '2');
  assert.equal(c.margin, '10', 'from the defaults');
  for (const v of Object.values(c)) assert.equal(typeof v, 'string');
});

test('controls → options → controls is the identity for what the controls can show', () => {
  for (const c of [
    controls(),
    controls({ sheet: 'a3', orientation: 'landscape', 'sheet-w': '420', 'sheet-h': '297', rotate: '90', 'up-axis': 'z' }),
    controls({ sheet: 'custom', 'sheet-w': '123', 'sheet-h': '45', orientation: 'landscape', ground: '0.3', margin: '0', 'up-axis': 'y', openings: 'false' }),
    controls({ 'straight-cuts': 'true', 'strict-feature': 'true', smoothing: '0' }),
  ]) {
    const back = controlsFromOptions(toOptions(c));
    // 'auto' is written as the axis it stood for: the options say which axis made the card.
    assert.deepEqual(back, { ...c, 'up-axis': c['up-axis'] === 'auto' ? 'y' : c['up-axis'] });
  }
});

test('presets: the controls each sets, found again from the values; by hand they are custom', () => {
  for (const [name, p] of Object.entries(PRESETS)) {
    assert.equal(presetOf(controls(p)), name);
    const back = controlsFromOptions(toOptions(controls({ ...p, preset: name })));
    assert.equal(back.preset, name, `${name} survives a round trip through the options`);
    assert.equal(back['max-folds'], p['max-folds']);
  }
  assert.equal(presetOf(controls()), 'custom', 'the page starts on its own settings');
  assert.equal(presetOf(controls({ ...PRESETS.hand, resolution: '96' })), 'custom', 'one value changed by hand');
  assert.deepEqual(PRESETS.hand, { resolution: '128', 'min-feature': '2', relief: '1.5', step: '0', 'min-island': '25', 'strict-feature': 'true', 'straight-cuts': 'true', 'max-folds': '150' });
  // Straight cut lines: by hand and on a cutter, not on a laser (the generator's `Preset::options`).
  assert.deepEqual(Object.fromEntries(Object.entries(PRESETS).map(([name, p]) => [name, toOptions(controls(p)).straightCuts])), { hand: true, cutter: true, laser: false });
  assert.equal(presetOf(controls({ ...PRESETS.cutter, 'straight-cuts': 'false' })), 'custom', 'the cut lines are part of it');
  assert.equal(presetOf(controls({ ...PRESETS.laser, 'straight-cuts': 'true' })), 'custom');
  assert.equal(presetOf({ ...PRESETS.laser, 'straight-cuts': undefined }), 'laser', 'a checkbox left out is off');
  assert.equal(presetOf(controls({ ...PRESETS.hand, relief: '1' })), 'custom', 'the relief is part of it');
  const o = toOptions(controls(PRESETS.hand));
  assert.deepEqual([o.reliefMm, o.stepMm, o.minIslandMm2], [1.5, 0, 25]);
  assert.equal(presetOf(controls({ ...PRESETS.hand, step: '5' })), 'custom', 'the roof steps are part of it');
  assert.equal(controlsFromOptions({ resolution: 64 }, {}).step, '0', 'options written before it: one-cell stairs');
  assert.equal(toOptions(controls(PRESETS.laser)).maxFolds, null, 'the laser has no fold limit');
});

test('editsOf gives all lists, whatever the options hold', () => {
  const none = { cutouts: [], moves: [], closedOpenings: [] };
  assert.deepEqual(editsOf(undefined), none);
  assert.deepEqual(editsOf(null), none);
  assert.deepEqual(editsOf({}), none);
  assert.deepEqual(NO_EDITS, none);
  const cutouts = [[[1, 1], [2, 1], [2, 2]]];
  assert.deepEqual(editsOf({ edits: { cutouts } }), { cutouts, moves: [], closedOpenings: [] }, 'edits written before closedOpenings');
  assert.deepEqual(editsOf({ edits: { closedOpenings: [[3, 4]] } }).closedOpenings, [[3, 4]]);
  assert.equal(hasEdits(editsOf({ edits: { closedOpenings: [[3, 4]] } })), true, 'a closed opening is an edit');
  assert.equal(hasEdits(editsOf({ edits: { cutouts } })), true);
  assert.equal(hasEdits(editsOf({ edits: { moves: [{ col: 0, row: 0, toMm: [0, 0] }] } })), true);
  assert.equal(hasEdits(NO_EDITS), false);
  assert.ok(Object.isFrozen(NO_EDITS) && Object.isFrozen(NO_EDITS.cutouts) && Object.isFrozen(NO_EDITS.closedOpenings));
});

test('round3 rounds to a thousandth', () => {
  assert.equal(round3(1.23456), 1.235);
  assert.equal(round3(-0.0004), -0);
  assert.equal(round3(10), 10);
});

// followSheet: a card whose lattice has cell (0, 0) at (10, 20) mm and 2 mm cells.
const shown = {
  options: { sheetWidthMm: 210, sheetHeightMm: 297, marginMm: 10 },
  card: { stats: { grid: { nx: 8, ny: 5, nz: 3 } }, frame: { mmPerCell: 2, originMm: [10, 20] } },
};
const edits = {
  cutouts: [[[10, 20], [14, 20], [14, 26]]],
  moves: [{ col: 1, row: 2, toMm: [12, 24] }],
  closedOpenings: [[16, 22]],
};

test('followSheet maps the edits onto the new sheet\'s lattice', () => {
  const calls = [];
  const sheetFrame = (...args) => {
    calls.push(args);
    return { mmPerCell: 3, originMm: [5, 7] };
  };
  const out = followSheet(edits, controls({ orientation: 'landscape' }), shown, sheetFrame);
  assert.deepEqual(calls, [[8, 5, 3, 297, 210, 10]], 'the frame of the same grid on the new sheet');
  calls.length = 0;
  assert.deepEqual(out.cutouts, [[[5, 7], [11, 7], [11, 16]]]);
  assert.deepEqual(out.moves, [{ col: 1, row: 2, toMm: [8, 13] }]);
  assert.deepEqual(out.closedOpenings, [[14, 10]], 'a closed opening stays on its cells');
  // Closed openings alone follow the sheet too.
  const closedOnly = { cutouts: [], moves: [], closedOpenings: [[16, 22]] };
  assert.deepEqual(followSheet(closedOnly, controls({ orientation: 'landscape' }), shown, sheetFrame).closedOpenings, [[14, 10]]);
  assert.deepEqual(edits.moves[0].toMm, [12, 24], 'the input is not changed');
  // A margin alone moves them too; thirds are rounded to a thousandth.
  const third = followSheet(edits, controls({ margin: '12' }), shown, () => ({ mmPerCell: 1 / 3, originMm: [0, 0] }));
  assert.deepEqual(third.moves[0].toMm, [0.333, 0.667]);
});

test('followSheet leaves the edits as they are when nothing moves or it cannot tell', () => {
  const frame = () => ({ mmPerCell: 3, originMm: [5, 7] });
  const same = controls({ 'sheet-w': '210', 'sheet-h': '297' });
  assert.equal(followSheet(edits, same, shown, frame), edits, 'the same sheet and margin');
  assert.equal(followSheet(edits, controls({ resolution: '64' }), shown, frame), edits, 'another control');
  const other = controls({ sheet: 'a3' });
  assert.equal(followSheet(edits, other, null, frame), edits, 'no card on screen');
  assert.equal(followSheet(NO_EDITS, other, shown, frame), NO_EDITS, 'no edits');
  assert.equal(followSheet(edits, other, shown, undefined), edits, 'no generator');
  assert.equal(followSheet(edits, other, shown, () => { throw new Error('no'); }), edits, 'the frame fails');
  assert.equal(followSheet(edits, other, shown, () => ({ mmPerCell: 0, originMm: [0, 0] })), edits, 'a degenerate frame');
  assert.notEqual(followSheet(edits, other, shown, frame), edits, 'but a new sheet does move them');
});

test('placement: slider degrees, the controls of a candidate, and comparing placements', () => {
  assert.deepEqual(PLACEMENT_IDS, ['rotate', 'ground', 'backdrop', 'up-axis']);
  assert.equal(sliderDeg(0), 0);
  assert.equal(sliderDeg(345), -15);
  assert.equal(sliderDeg(180), 180);
  assert.equal(sliderDeg(270), -90);
  assert.equal(sliderDeg(-180), 180);
  assert.equal(sliderDeg(720 + 15), 15);
  const cand = { upAxis: 'z', rotateDeg: 315, ground: 0.15, backdrop: 0.25 };
  assert.deepEqual(candidateControls(cand, 'z'), { rotate: '-45', ground: '0.15', backdrop: '0.25', 'up-axis': 'auto' });
  assert.deepEqual(candidateControls(cand, 'y'), { rotate: '-45', ground: '0.15', backdrop: '0.25', 'up-axis': 'z' }, 'an axis other than the detected one is chosen');
  // The candidate's controls give its placement back.
  assert.ok(samePlacement(toOptions(controls(candidateControls(cand, 'z')), 'z'), cand));
  assert.ok(samePlacement({ rotateDeg: -15, ground: 0, backdrop: 0, upAxis: 'y' }, { rotateDeg: 345, ground: 0, backdrop: 0, upAxis: 'y' }), 'modulo 360°');
  assert.ok(!samePlacement({ rotateDeg: 0, ground: 0, backdrop: 0, upAxis: 'y' }, { rotateDeg: 0, ground: 0, backdrop: 0, upAxis: 'z' }));
  assert.ok(!samePlacement({ rotateDeg: 0, ground: 0, backdrop: 0.25 }, { rotateDeg: 0, ground: 0, backdrop: 0 }));
  assert.ok(!samePlacement({ rotateDeg: 0, ground: 0.15, backdrop: 0 }, { rotateDeg: 0, ground: 0, backdrop: 0 }));
  assert.ok(!samePlacement({ rotateDeg: 15 }, { rotateDeg: 0 }));
  assert.ok(samePlacement({}, { rotateDeg: 0, ground: 0, backdrop: 0, upAxis: 'y' }), 'missing fields are the defaults');
  // Placement controls: only those four count.
  assert.ok(samePlacementControls(controls(), controls({ resolution: '64', smoothing: '3', openings: 'false' })));
  for (const id of PLACEMENT_IDS) assert.ok(!samePlacementControls(controls(), controls({ [id]: id === 'up-axis' ? 'z' : '0.3' })), id);
  assert.equal(candidateLabel({ rotateDeg: 345, ground: 0.15, backdrop: 0.5, view: { meanMm: 3.14159 } }), '-15° · backdrop 0.50 · ground 0.15 · 3.1 mm');
});
