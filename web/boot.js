// @ts-check
// The page's first module (index.html loads it before app.js): starts fetching and compiling
// the wasm modules and asks for WebGPU's adapter while the page's other modules still load.
// app.js then finds them under way (wasm.js keeps one of each per page).

import { generatorModule, renderBuild, renderModule } from './wasm.js';

generatorModule().catch(() => {}); // app.js reports a failure
renderModule(renderBuild(new URLSearchParams(location.search).get('backend'))).catch(() => {});
