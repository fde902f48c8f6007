// @ts-check
// The messages between the page (generator.js) and the generator's worker (worker.js). Types
// only: this module exports nothing at run time.
//
// Messages in:  {type: 'init', module?: WebAssembly.Module}
//               {type: 'run', id, files?: InputFile[], options, detect?}   (no files: the sample
//                 temple; `detect`: the up axis detected first, `options.upAxis` replaced)
//               {type: 'search', id, files?: InputFile[], options}  (the placement search)
// Messages out: {type: 'ready', version}
//               {type: 'progress', id, stage, fraction}
//               {type: 'result', id, card, ms, memoryBytes, upAxis?}   (`upAxis`: the one detected)
//               {type: 'placement', id, search, ms, memoryBytes}
//               {type: 'error', id, message, kind, fatal, memoryBytes?}
// `memoryBytes` is the size of the worker's wasm memory after the job (it never shrinks; the
// page restarts a worker that has grown past a bound, between jobs).
// The worker takes one message at a time, in order: a search posted after a run starts when
// the run's card is made.
// `fatal` means this worker cannot be used again (the module failed to load, or the wasm
// trapped); the page then terminates it and starts a new one.

/** @typedef {import('./pkg/popup.js').InputFile} InputFile */
/** @typedef {import('./pkg/popup.js').GenerateOptions} GenerateOptions */
/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./pkg/popup.js').PlacementSearch} PlacementSearch */

/**
 * @typedef {{ type: 'init', module?: WebAssembly.Module }
 *   | { type: 'run', id: number, files?: InputFile[] | null, options: GenerateOptions, detect?: boolean }
 *   | { type: 'search', id: number, files?: InputFile[] | null, options: GenerateOptions }} ToWorker
 */

/**
 * @typedef {{ type: 'ready', version: string }
 *   | { type: 'progress', id: number, stage: string, fraction: number }
 *   | { type: 'result', id: number, card: CardResult, ms: number, memoryBytes: number, upAxis?: 'y' | 'z' }
 *   | { type: 'placement', id: number, search: PlacementSearch, ms: number, memoryBytes: number }
 *   | { type: 'error', id: number | null, message: string, kind: string, fatal: boolean, memoryBytes?: number }} FromWorker
 */

export {};
