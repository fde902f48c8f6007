// @ts-check
// The Popup page's entry module: wires the page's modules, loads the generator (web/pkg), starts
// the worker and the 3D view, and shows the sample. No framework and no network request but
// the page's own files; no module wires anything or touches the DOM when it is imported.
//
//   dom.js        the page's elements by id, typed        state.js     shared state and types
//   messages.js   the error banner                        settings.js  controls ⇄ options (pure)
//   controls.js   the settings form                       history.js   undo/redo states (pure)
//   generator.js  the worker, seen from the page          protocol.js  page ⇄ worker messages
//   run.js        running the generator, the busy bar     undo.js      Undo/Redo buttons, keys
//   card.js       showing a card (the stats panel)        project.js   project files (pure)
//   files.js      pickers, Sample, dropping files         downloads.js SVG, FOLD, project
//   sheet2d.js    the 2D sheet, zoom and pan              edit2d.js    cut-outs, moved vertices
//   highlight.js  the highlighted patch in both views     view3d.js    the 3D view, Play, planes
//   placement.js  the placement search, its thumbnails    worker.js    the generator's thread

import { $ } from './dom.js';
import { SAMPLE, exposeState, state } from './state.js';
import { attachMessages, showError } from './messages.js';
import { attachControls, syncControlLabels } from './controls.js';
import { Generator } from './generator.js';
import { generatorModule, renderBuild, renderModule } from './wasm.js';
import { attachRunner, scheduleRun, showProgress } from './run.js';
import { attachUndo } from './undo.js';
import { showCard } from './card.js';
import { attachFiles } from './files.js';
import { attachDownloads } from './downloads.js';
import { attachSheet2d } from './sheet2d.js';
import { attachEdit2d, drawTool } from './edit2d.js';
import { setHighlight } from './highlight.js';
import { attachView3d, attachViewControls, startRenderer } from './view3d.js';
import { attachPlacement, loadModel } from './placement.js';

async function main() {
  exposeState();
  // In this order: listeners of one element and event run in the order they were added.
  attachMessages();
  attachUndo();
  attachRunner({ showCard });
  attachFiles();
  attachControls({ onChange: scheduleRun });
  attachDownloads();
  attachSheet2d({ onHover: setHighlight, onZoom: drawTool });
  attachEdit2d();
  attachView3d();
  attachPlacement();

  syncControlLabels();
  // The generator (for the worker) and the renderer load in parallel; the first card is asked
  // for at once (the worker runs it when the module is compiled), before the renderer is ready.
  const prefer = new URLSearchParams(location.search).get('backend') ?? undefined;
  const popupLoad = renderModule(renderBuild(prefer));
  const moduleLoad = generatorModule();
  // The worker starts now and gets the module once it is compiled.
  // `?search-workers=N`: the placement search's pool of N workers (default: one per processor).
  const searchWorkers = Number(new URLSearchParams(location.search).get('search-workers')) || undefined;
  state.generator = new Generator(moduleLoad, { onProgress: showProgress, onFatal: showError, searchWorkers });
  state.model = SAMPLE;
  const firstCard = loadModel(SAMPLE);
  try {
    await moduleLoad;
    performance.mark('popup:generator-compiled');
  } catch (err) {
    showError(`Could not load the generator (web/pkg): ${/** @type {Error} */ (err).message}. Build it with scripts/build-web.sh.`);
    $('backend').textContent = '3D view unavailable';
    return;
  }
  let popup;
  try {
    popup = await popupLoad;
  } catch (err) {
    showError(`Could not load the renderer (web/pkg-webgpu, web/pkg-webgl): ${/** @type {Error} */ (err).message}. Build it with scripts/build-web.sh.`);
    $('backend').textContent = '3D view unavailable';
    return;
  }
  state.popup = popup;
  $('version').textContent = popup.version();
  attachViewControls({ onHover: setHighlight });
  if (prefer === 'webgl2') state.triedWebGl2 = true;
  const rendererReady = startRenderer(prefer);
  await firstCard;
  await rendererReady;
  document.body.classList.add('ready');
}

main();
