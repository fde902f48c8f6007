// @ts-check
// The wasm modules (DESIGN §5), each fetched and compiled once per page however many views
// use them: the generator (web/pkg, compiled here and handed to every worker, which
// instantiates it) and a renderer with the small helpers, instantiated here on the main
// thread: WebGPU's (web/pkg-webgpu, no wgpu-core and no shader translator, a tenth of the
// size) where the browser has `navigator.gpu`, else, or when it fails, WebGL2's
// (web/pkg-webgl).

/** @typedef {typeof import('./pkg-webgl/popup_webgl.js')} RenderModule */
/** @typedef {import('./pkg-webgl/popup_webgl.js').Renderer} Renderer */
/** @typedef {'webgpu' | 'webgl'} RenderBuild */

/** @type {Promise<WebAssembly.Module> | null} */
let generator = null;
/** @type {Partial<Record<RenderBuild, Promise<RenderModule>>>} */
const renderers = {};
/** @type {Promise<unknown> | null} */
let adapter = null;

/**
 * WebGPU's adapter, or null where there is none. Asked once, as early as possible: the first
 * request starts the browser's GPU process (a quarter of a second in headless Chromium), which
 * the renderer's own request, later, then finds ready.
 * @returns {Promise<unknown>}
 */
export function webgpuAdapter() {
  const gpu = typeof navigator === 'undefined' ? undefined : /** @type {{ gpu?: { requestAdapter(): Promise<unknown> } }} */ (/** @type {unknown} */ (navigator)).gpu;
  adapter ??= gpu ? gpu.requestAdapter().catch(() => null) : Promise.resolve(null);
  return adapter;
}

/**
 * The generator's compiled module, for `new Generator(module, …)`.
 * @returns {Promise<WebAssembly.Module>}
 */
export function generatorModule() {
  generator ??= WebAssembly.compileStreaming(fetch(new URL('./pkg/popup_bg.wasm', import.meta.url)));
  return generator;
}

/**
 * Which renderer module `prefer` ("webgpu", "webgl2", or nothing: automatic) asks for.
 * @param {string | null | undefined} prefer
 * @returns {RenderBuild}
 */
export function renderBuild(prefer) {
  const p = (prefer ?? '').trim().toLowerCase();
  if (p === 'webgl2' || p === 'webgl') return 'webgl';
  if (p === 'webgpu') return 'webgpu';
  return typeof navigator !== 'undefined' && 'gpu' in navigator ? 'webgpu' : 'webgl';
}

/**
 * A renderer module, ready to use (`Renderer.create`, `defaultOptions`, `sheetFrame`, …).
 * @param {RenderBuild} build
 * @returns {Promise<RenderModule>}
 */
export function renderModule(build) {
  if (build === 'webgpu') webgpuAdapter();
  renderers[build] ??= (build === 'webgpu'
    ? import('./pkg-webgpu/popup_webgpu.js').then(async (m) => {
      await m.default({ module_or_path: new URL('./pkg-webgpu/popup_webgpu_bg.wasm', import.meta.url) });
      return /** @type {RenderModule} */ (/** @type {unknown} */ (m));
    })
    : import('./pkg-webgl/popup_webgl.js').then(async (m) => {
      await m.default({ module_or_path: new URL('./pkg-webgl/popup_webgl_bg.wasm', import.meta.url) });
      return m;
    }));
  return renderers[build];
}

/**
 * A Renderer on `canvas` (`prefer` as for `renderBuild`): automatic tries WebGPU's module where
 * there is an adapter and, if it fails, WebGL2's. The renderer may have put a fresh canvas in
 * the old one's place (`r.canvas()`).
 * @param {HTMLCanvasElement} canvas
 * @param {string | null | undefined} prefer
 * @returns {Promise<Renderer>}
 */
export async function createRenderer(canvas, prefer) {
  const auto = !prefer || prefer === 'auto';
  let build = renderBuild(prefer);
  if (auto && build === 'webgpu' && !(await webgpuAdapter())) build = 'webgl';
  const m = await renderModule(build);
  try {
    return await m.Renderer.create(canvas, auto ? undefined : prefer ?? undefined);
  } catch (err) {
    if (!auto || build !== 'webgpu') throw err;
    console.warn('WebGPU unavailable, trying WebGL2:', /** @type {Error} */ (err)?.message ?? err);
    const gl = await renderModule('webgl');
    return gl.Renderer.create(canvas, 'webgl2');
  }
}
