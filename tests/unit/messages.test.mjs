// The error banner's text (web/messages.js): a message names its file once.   cd tests && npm run unit

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { aboutFile } from '../../web/messages.js';

test('a message that names its file already is shown as it is; one that does not gets the name first', () => {
  assert.equal(aboutFile('corrupt.glb', "not a glTF model: 'corrupt.glb' is JSON but not an object"), "not a glTF model: 'corrupt.glb' is JSON but not an object");
  assert.equal(aboutFile('badopt.popup.json', 'resolution 3 is too small'), 'badopt.popup.json: resolution 3 is too small');
  assert.equal(aboutFile('', 'no name'), 'no name');
  // A label with a note: the file's name is what the message is checked for.
  assert.equal(aboutFile('house.glb (placement)', "'house.glb': the glTF JSON is malformed"), "'house.glb': the glTF JSON is malformed");
  assert.equal(aboutFile('house.glb (placement)', 'resolution 3 is too small'), 'house.glb (placement): resolution 3 is too small');
  // A project names its model inside: the project's name comes first, the model's once.
  assert.equal(aboutFile('town.popup.json', "'house.glb': no triangles"), "town.popup.json: 'house.glb': no triangles");
  const shown = aboutFile('house.glb', "'house.glb': the glTF JSON is malformed");
  assert.equal(shown.split('house.glb').length - 1, 1, shown);
});
