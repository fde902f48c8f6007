// The generator's thread: runs the wasm pipeline so that the page never freezes.
//
// Messages in:  {type: 'init', module?: WebAssembly.Module}
//               {type: 'run', id, files?: InputFile[], options}   (no files: the sample temple)
// Messages out: {type: 'ready', version}
//               {type: 'progress', id, stage, fraction}
//               {type: 'result', id, card, ms}
//               {type: 'error', id, message, kind, fatal}
// `fatal` means this worker cannot be used again (the module failed to load, or the wasm
// trapped); the page then terminates it and starts a new one.

import init, { generate, generateSample, version } from './pkg/popup.js';

let ready = null;
let broken = null;

function start(module) {
  if (!ready) {
    const source = module ?? new URL('./pkg/popup_bg.wasm', import.meta.url);
    ready = init({ module_or_path: source }).then(
      () => self.postMessage({ type: 'ready', version: version() }),
      (err) => {
        broken = `could not load the generator (web/pkg/popup_bg.wasm): ${err?.message ?? err}`;
        self.postMessage({ type: 'error', id: null, message: broken, kind: 'internal', fatal: true });
      },
    );
  }
  return ready;
}

// Typed arrays of the result move to the page instead of being copied.
function transferables(card) {
  const list = [card.ghost.buffer];
  for (const v of Object.values(card.mesh)) if (ArrayBuffer.isView(v)) list.push(v.buffer);
  for (const p of card.patches) for (const ring of p.outline) list.push(ring.buffer);
  return [...new Set(list)];
}

async function run({ id, files, options }) {
  await start();
  if (broken) {
    self.postMessage({ type: 'error', id, message: broken, kind: 'internal', fatal: true });
    return;
  }
  let lastStage = '';
  let lastPost = 0;
  const progress = (stage, fraction) => {
    const now = performance.now();
    if (stage !== lastStage || now - lastPost > 50 || fraction >= 1) {
      lastStage = stage;
      lastPost = now;
      self.postMessage({ type: 'progress', id, stage, fraction });
    }
  };
  const t0 = performance.now();
  try {
    const card = files ? generate(files, options, progress) : generateSample(options, progress);
    self.postMessage({ type: 'result', id, card, ms: performance.now() - t0 }, transferables(card));
  } catch (err) {
    const panic = self.__popupPanic;
    if (panic || err instanceof WebAssembly.RuntimeError) {
      // A Rust panic or a trap: a bug. The instance is unusable now.
      broken = `internal error: ${panic ?? err.message}`;
      self.postMessage({ type: 'error', id, message: broken, kind: 'internal', fatal: true });
    } else {
      const message = err?.message ?? String(err);
      const kind = err?.kind ?? (err instanceof RangeError ? 'limit' : 'internal');
      self.postMessage({ type: 'error', id, message, kind, fatal: false });
    }
  }
}

self.onmessage = (e) => {
  const msg = e.data;
  if (msg?.type === 'init') start(msg.module);
  else if (msg?.type === 'run') run(msg);
};
