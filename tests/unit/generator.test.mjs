// The generator seen from the page (web/generator.js): a card's zips are asked of the worker
// that made the card, made again by a worker that no longer holds it, and a failure rejects
// without touching the card. A fake Worker stands in for web/worker.js.
//   cd tests && npm run unit

import { test } from 'node:test';
import assert from 'node:assert/strict';

/** Every fake worker started, in order. */
const workers = [];
class FakeWorker {
  constructor() {
    this.posted = [];
    this.terminated = false;
    this.onmessage = null;
    workers.push(this);
  }
  postMessage(msg) {
    this.posted.push(msg);
  }
  terminate() {
    this.terminated = true;
  }
  /** A message from the worker to the page. */
  reply(msg) {
    this.onmessage?.({ data: msg });
  }
}
globalThis.Worker = FakeWorker;
const { Generator } = await import('../../web/generator.js');

const hooks = { onProgress() {}, onFatal() {}, searchWorkers: 1 };
const files = [{ name: 'm.glb', bytes: new Uint8Array([1]) }];

/** A card made by the generator's current worker, under `key`. */
async function made(gen, key) {
  const w = gen.worker;
  const running = gen.run(files, { resolution: 64 });
  const run = w.posted.find((m) => m.type === 'run');
  w.reply({ type: 'result', id: run.id, card: { title: 't', cardKey: key }, ms: 1, memoryBytes: 0 });
  return (await running).card;
}

test('a zip is asked of the worker that made the card, under its key', async () => {
  const gen = new Generator({}, hooks);
  const card = await made(gen, 7);
  const w = gen.worker;
  const asked = gen.file(card, files, { resolution: 64 }, 'separate');
  const msg = w.posted.find((m) => m.type === 'file');
  assert.deepEqual({ ...msg, id: 0 }, { type: 'file', id: 0, key: 7, kind: 'separate', files, options: { resolution: 64 } });
  w.reply({ type: 'made-file', id: msg.id, key: 7, bytes: new Uint8Array([0x50, 0x4b]), memoryBytes: 0 });
  assert.deepEqual([...(await asked)], [0x50, 0x4b]);
  assert.equal(gen.fileJobs.size, 0);
});

test('a worker restarted meanwhile makes the card again: the zip is re-asked without a key, and the card gets the new key', async () => {
  const gen = new Generator({}, hooks);
  const card = await made(gen, 3);
  const asked = gen.file(card, files, { resolution: 64 }, 'print-cut-cricut');
  // A new card cancels by restarting the worker: the zip goes to the new one, keyless.
  gen.cancel();
  gen.restart();
  const w = gen.worker;
  const msg = w.posted.filter((m) => m.type === 'file').pop();
  assert.equal(msg.key, null);
  assert.equal(msg.kind, 'print-cut-cricut');
  w.reply({ type: 'made-file', id: msg.id, key: 11, bytes: new Uint8Array([1]), memoryBytes: 0 });
  await asked;
  assert.equal(card.cardKey, 11, 'the card is held under its new key');
  // Asked again: the new worker holds it.
  const again = gen.file(card, files, { resolution: 64 }, 'separate');
  const next = w.posted.filter((m) => m.type === 'file').pop();
  assert.equal(next.key, 11);
  w.reply({ type: 'made-file', id: next.id, key: 11, bytes: new Uint8Array([2]), memoryBytes: 0 });
  await again;
});

test('a card made by another generator is made again; a failed zip rejects with the message and kind', async () => {
  const a = new Generator({}, hooks);
  const card = await made(a, 5);
  const b = new Generator({}, hooks);
  const asked = b.file(card, files, { resolution: 64 }, 'print-cut-silhouette');
  const msg = b.worker.posted.find((m) => m.type === 'file');
  assert.equal(msg.key, null, 'not held by this generator\'s worker');
  b.worker.reply({ type: 'error', id: msg.id, message: 'the card overlaps the marks', kind: 'options', fatal: false, memoryBytes: 0 });
  await assert.rejects(asked, (e) => e.message === 'the card overlaps the marks' && e.kind === 'options');
  assert.equal(card.cardKey, 5, 'the card is left as it was');
});

test('a worker that dies rejects the zips asked of it', async () => {
  const gen = new Generator({}, hooks);
  const card = await made(gen, 1);
  const asked = gen.file(card, files, {}, 'separate');
  gen.worker.onerror({ preventDefault() {}, message: 'boom' });
  await assert.rejects(asked, /the file could not be made: the generator stopped unexpectedly: boom/);
});
