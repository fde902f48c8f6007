// Unit tests of web/project.js: writing and reading .popup.json project files.
//   cd tests && npm run unit

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { fromBase64, projectOf, readProject, toBase64 } from '../../web/project.js';
import { SAMPLE } from '../../web/state.js';
import { NO_EDITS, controlsFromOptions, editsOf, runOptions, toOptions } from '../../web/settings.js';

const options = { resolution: 96, sheetWidthMm: 210, sheetHeightMm: 297, edits: { cutouts: [[[1, 2], [3, 2], [3, 4]]], moves: [] } };
const project = (over) => JSON.stringify({ format: 'popup-project', version: 1, model: { sample: true }, options, ...over });

test('base64 both ways, in chunks and with every byte value', () => {
  assert.equal(toBase64(new Uint8Array([77, 97, 110])), 'TWFu');
  assert.equal(toBase64(new Uint8Array([77, 97])), 'TWE=');
  assert.equal(toBase64(new Uint8Array([])), '');
  assert.deepEqual(fromBase64('TWE='), new Uint8Array([77, 97]));
  // Longer than one 32 KiB chunk of the fallback, with every byte value.
  const big = new Uint8Array(0x8000 * 2 + 17).map((_, i) => (i * 7 + (i >> 8)) & 255);
  const text = toBase64(big);
  assert.equal(text, Buffer.from(big).toString('base64'));
  assert.deepEqual(fromBase64(text), big);
  assert.throws(() => fromBase64('not base64!'));
});

test('projectOf writes the sample, or the model files in base64, and the exact options', () => {
  assert.deepEqual(projectOf({ model: SAMPLE, options }), { format: 'popup-project', version: 1, model: { sample: true }, options });
  const glb = new Uint8Array([103, 108, 84, 70, 2, 0, 0, 0]);
  const p = projectOf({ model: { name: 'a.gltf', files: [{ name: 'a.gltf', bytes: glb }, { name: 'a.bin', bytes: glb.buffer.slice(0, 2) }] }, options });
  assert.deepEqual(p.model, { files: [{ name: 'a.gltf', base64: 'Z2xURgIAAAA=' }, { name: 'a.bin', base64: 'Z2w=' }] });
  assert.equal(p.options, options);
});

test('readProject reads back what projectOf wrote', () => {
  const files = [{ name: 'house.glb', bytes: new Uint8Array([1, 2, 3, 250]) }, { name: 'extra.bin', bytes: new Uint8Array([9]) }];
  const back = readProject(JSON.stringify(projectOf({ model: { name: 'house.glb', files }, options })));
  assert.equal(back.model.name, 'house.glb');
  assert.deepEqual(back.model.files, files);
  assert.deepEqual(back.options, options);
  const sample = readProject(JSON.stringify(projectOf({ model: SAMPLE, options })));
  assert.equal(sample.model, SAMPLE, 'the sample is the page\'s own sample model');
  assert.deepEqual(readProject(project({ options: undefined })).options, {}, 'no options: the defaults');
  // The main file names the model, wherever it is in the list.
  const m = readProject(project({ model: { files: [{ name: 'x.bin', base64: 'AA==' }, { name: 'X.GLTF', base64: 'AA==' }] } }));
  assert.equal(m.model.name, 'X.GLTF');
});

test('readProject says what is wrong with a file that is not a project it can read', () => {
  const bad = (text, re) => assert.throws(() => readProject(text), (err) => err instanceof Error && re.test(err.message), String(re));
  bad('{"format": ', /not a Popup project: the file is not JSON/);
  bad('[]', /needs "format": "popup-project"/);
  bad('null', /needs "format": "popup-project"/);
  bad(JSON.stringify({ format: 'fold' }), /needs "format": "popup-project"/);
  bad(project({ version: 2 }), /project version 2 is not supported/);
  bad(project({ version: undefined }), /project version undefined is not supported/);
  bad(project({ model: undefined }), /has no "model"/);
  bad(project({ model: [] }), /has no "model"/);
  bad(project({ model: { sample: 'yes' } }), /model has no files/);
  bad(project({ model: { files: [] } }), /model has no files/);
  bad(project({ model: { files: [{ name: 'a.glb' }] } }), /model file 1 of the project needs a "name" and a "base64"/);
  bad(project({ model: { files: [{ name: 'a.glb', base64: 'AA==' }, { name: '', base64: 'AA==' }] } }), /model file 2 /);
  bad(project({ model: { files: [{ name: 'a.glb', base64: '#%' }] } }), /model file "a.glb" of the project is not valid base64/);
  bad(project({ model: { files: [{ name: 'a.bin', base64: 'AA==' }, { name: 'b.obj', base64: 'AA==' }] } }), /\(a\.bin, b\.obj\) hold no \.glb or \.gltf/);
  bad(project({ options: [1] }), /"options" must be an object/);
  bad(project({ options: 'fast' }), /"options" must be an object/);
  bad(project({ options: { edits: [] } }), /"options.edits" must be/);
  bad(project({ options: { edits: { cutouts: {} } } }), /"options.edits" must be/);
  bad(project({ options: { edits: { moves: 'none' } } }), /"options.edits" must be/);
  bad(project({ options: { edits: { closedOpenings: { x: 1 } } } }), /"options.edits" must be/);
  bad(project({ options: { openings: 'yes' } }), /"options.openings" must be true or false/);
  bad(project({ options: { supports: 1 } }), /"options.supports" must be true or false/);
  bad(project({ options: { straightCuts: 'yes' } }), /"options.straightCuts" must be true or false/);
  bad(project({ options: { outlines: 'yes' } }), /"options.outlines" must be true or false/);
  bad(project({ options: { colour: 1 } }), /"options.colour" must be true or false/);
  bad(project({ options: { paper: 'white' } }), /"options.paper" must be a colour/);
  bad(project({ options: { perforate: { dashMm: '1' } } }), /"options.perforate" must be null or/);
  assert.doesNotThrow(() => readProject(project({ options: { perforate: { dashMm: 1.5, gapMm: 1 } } })));
  assert.doesNotThrow(() => readProject(project({ options: { perforate: null } })));
  assert.doesNotThrow(() => readProject(project({ options: { edits: {} } })));
});

/** The controls as the page starts (index.html). */
const START = Object.freeze({
  resolution: '128', rotate: '0', ground: '0', backdrop: '0', smoothing: '20', 'up-axis': 'auto',
  sheet: 'a4', orientation: 'portrait', 'sheet-w': '210', 'sheet-h': '297', margin: '10',
  'min-feature': '1', relief: '0', step: '0', 'min-island': '0', 'strict-feature': 'false', 'straight-cuts': 'false', 'fit-grid': 'false', openings: 'true', supports: 'true', 'max-folds': '',
  preset: 'custom', 'model-colours': 'true', paper: '#ffffff', perforate: '',
  message: '', 'message-on': 'ground', 'message-position': 'edge', 'message-size': '6', 'message-mode': 'print',
});

test('a project keeps the message, both ways; a message that is not text is refused', () => {
  const controls = { ...START, message: 'Happy\nBirthday', 'message-on': 'backdrop', 'message-size': '9', 'message-mode': 'stencil' };
  const options = runOptions(controls, NO_EDITS, null, 'y');
  const back = readProject(JSON.stringify(projectOf({ model: SAMPLE, options })));
  assert.deepEqual([back.options.message, back.options.messageOn, back.options.messageSize, back.options.messageMode], ['Happy\nBirthday', 'backdrop', 9, 'stencil']);
  const c = controlsFromOptions(back.options, toOptions(START));
  assert.deepEqual([c.message, c['message-on'], c['message-size'], c['message-mode']], ['Happy\nBirthday', 'backdrop', '9', 'stencil']);
  assert.throws(() => readProject(project({ options: { message: 42 } })), /"options.message" must be text/);
  // A project written before the message: none.
  assert.equal(controlsFromOptions({ resolution: 64 }, {}).message, '');
});

test('a project keeps the colour choice and the paper colour, both ways', () => {
  const controls = { ...START, 'model-colours': 'false', paper: '#ffd0d0' };
  const options = runOptions(controls, NO_EDITS, null, 'y');
  const back = readProject(JSON.stringify(projectOf({ model: SAMPLE, options })));
  assert.equal(back.options.colour, false);
  assert.equal(back.options.paper, '#ffd0d0');
  const c = controlsFromOptions(back.options, toOptions(START));
  assert.equal(c['model-colours'], 'false', 'the checkbox comes back unchecked');
  assert.equal(c.paper, '#ffd0d0');
  // A project written before colour: on, white.
  const old = controlsFromOptions({ resolution: 64 }, {});
  assert.equal(old['model-colours'], 'true');
  assert.equal(old.paper, '#ffffff');
});

test('a project keeps the automatic-openings setting and the closed openings, both ways', () => {
  const controls = { ...START, openings: 'false', supports: 'false', 'straight-cuts': 'true', rotate: '-15', ground: '0.15' };
  const edits = { cutouts: [[[1, 2], [3, 2], [3, 4]]], moves: [], closedOpenings: [[46.429, 157.786], [105, 157.786]] };
  const options = runOptions(controls, edits, null, 'z');
  const files = [{ name: 'bridge.glb', bytes: new Uint8Array([1, 2, 3]) }];
  const back = readProject(JSON.stringify(projectOf({ model: { name: 'bridge.glb', files }, options })));
  assert.deepEqual(back.options, options);
  assert.equal(back.options.openings, false);
  assert.deepEqual(editsOf(back.options), edits, 'the closed openings come back as edits');
  const c = controlsFromOptions(back.options, toOptions(START));
  assert.equal(c.openings, 'false', 'the checkbox comes back unchecked');
  assert.equal(c.supports, 'false', 'and the supports checkbox');
  assert.equal(back.options.straightCuts, true);
  assert.equal(c['straight-cuts'], 'true', 'the straight cut lines checkbox comes back checked');
  assert.equal(c['up-axis'], 'z', 'the axis that made the card');
  assert.equal(c.rotate, '-15');
  assert.equal(c.ground, '0.15');
  // And on: the default.
  const on = readProject(JSON.stringify(projectOf({ model: SAMPLE, options: runOptions(START, NO_EDITS, null) })));
  assert.equal(on.options.openings, true);
  assert.deepEqual(on.options.edits.closedOpenings, []);
});

test('a project written before automatic openings opens with the defaults', () => {
  // As the page wrote them: no "openings", edits without "closedOpenings".
  const old = JSON.stringify({
    format: 'popup-project', version: 1, model: { sample: true },
    options: { resolution: 96, rotateDeg: 0, ground: 0, backdrop: 0, smoothing: 20, upAxis: 'y', sheetWidthMm: 210, sheetHeightMm: 297, marginMm: 10, minFeatureMm: 1, edits: { cutouts: [], moves: [] } },
  });
  const p = readProject(old);
  assert.equal(p.model, SAMPLE);
  assert.equal('openings' in p.options, false, 'the options are the file\'s: the generator fills in its default');
  assert.deepEqual(editsOf(p.options), { cutouts: [], moves: [], closedOpenings: [] });
  const c = controlsFromOptions(p.options, { ...toOptions(START), openings: true });
  assert.equal(c.openings, 'true', 'automatic openings on');
  assert.equal(c['straight-cuts'], 'false', 'the cut lines smoothed');
  assert.equal(c['up-axis'], 'y');
  assert.equal(c.resolution, '96');
});
