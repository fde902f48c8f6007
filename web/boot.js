// @ts-check
// The page's first module (index.html loads it before app.js): starts fetching and compiling
// the wasm modules, asks for WebGPU's adapter and starts the generator's worker while the
// page's other modules still load. app.js then finds them under way (wasm.js keeps one of
// each per page; the first Generator takes the worker).

import { generatorModule, renderBuild, renderModule } from './wasm.js';
import { prestartWorker } from './generator.js';

generatorModule().catch(() => {}); // app.js reports a failure
prestartWorker();
renderModule(renderBuild(new URLSearchParams(location.search).get('backend'))).catch(() => {});
