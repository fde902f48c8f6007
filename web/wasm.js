// @ts-check
// The two wasm modules (DESIGN §5), each fetched and compiled once per page however many
// views use them: the generator (web/pkg, compiled here and handed to every worker, which
// instantiates it) and the renderer with the small helpers (web/pkg-render, instantiated
// here, on the main thread).

/** @typedef {typeof import('./pkg-render/popup_render.js')} RenderModule */

/** @type {Promise<WebAssembly.Module> | null} */
let generator = null;
/** @type {Promise<RenderModule> | null} */
let renderer = null;

/**
 * The generator's compiled module, for `new Generator(module, …)`.
 * @returns {Promise<WebAssembly.Module>}
 */
export function generatorModule() {
  generator ??= WebAssembly.compileStreaming(fetch(new URL('./pkg/popup_bg.wasm', import.meta.url)));
  return generator;
}

/**
 * The renderer's module, ready to use (`Renderer.create`, `defaultOptions`, `sheetFrame`, …).
 * @returns {Promise<RenderModule>}
 */
export function renderModule() {
  renderer ??= import('./pkg-render/popup_render.js').then(async (m) => {
    await m.default({ module_or_path: new URL('./pkg-render/popup_render_bg.wasm', import.meta.url) });
    return m;
  });
  return renderer;
}
