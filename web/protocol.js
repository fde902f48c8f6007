// @ts-check
// The messages between the page (generator.js) and the generator's worker (worker.js). Types
// only: this module exports nothing at run time.
//
// Messages in:  {type: 'init', module?: WebAssembly.Module}
//               {type: 'run', id, files?: InputFile[], options, detect?}   (no files: the sample
//                 temple; `detect`: the up axis detected first, `options.upAxis` replaced)
//               {type: 'search', id, files?: InputFile[], options}  (the placement search)
//               {type: 'plan', id, key, files?, options}   (the pool's search in steps, pool.js:
//               {type: 'step', id, plan, rounds}            the model read once per worker and
//               {type: 'grow', id, key, files?, options}    search `key`; options: a try's)
//               {type: 'file', id, key, kind, files?, options}   (one of a card's files built on download, from the
//                 layout the worker holds under `key` (`CardResult.cardKey`); `key` null or no
//                 longer held: the card is made again from `files` and `options` first)
// Messages out: {type: 'ready', version}
//               {type: 'progress', id, stage, fraction}
//               {type: 'result', id, card, ms, memoryBytes, upAxis?}   (`upAxis`: the one detected)
//               {type: 'placement', id, search, ms, memoryBytes}
//               {type: 'planned', id, plan, memoryBytes} · {type: 'stepped', id, step, memoryBytes}
//               {type: 'grown', id, candidate, memoryBytes}
//               {type: 'made-file', id, key, bytes, memoryBytes}   (`key`: the card's, new if made again)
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
/** @typedef {import('./pkg/popup.js').PlacementPlan} PlacementPlan */
/** @typedef {import('./pkg/popup.js').PlacementTry} PlacementTry */
/** @typedef {import('./pkg/popup.js').PlacementStep} PlacementStep */
/** @typedef {import('./pkg/popup.js').PlacementCandidate} PlacementCandidate */
/** @typedef {import('./pkg/popup.js').PlacementOutcome} PlacementOutcome */
/** @typedef {import('./pkg/popup.js').FileKind} FileKind */

/**
 * @typedef {{ type: 'init', module?: WebAssembly.Module }
 *   | { type: 'run', id: number, files?: InputFile[] | null, options: GenerateOptions, detect?: boolean }
 *   | { type: 'search', id: number, files?: InputFile[] | null, options: GenerateOptions }
 *   | { type: 'plan', id: number, key: number, files?: InputFile[] | null, options: GenerateOptions }
 *   | { type: 'step', id: number, plan: PlacementPlan, rounds: PlacementOutcome[][] }
 *   | { type: 'grow', id: number, key: number, files?: InputFile[] | null, options: PlacementTry }
 *   | { type: 'file', id: number, key: number | null, kind: FileKind, files?: InputFile[] | null, options: GenerateOptions }} ToWorker
 */

/**
 * @typedef {{ type: 'ready', version: string }
 *   | { type: 'progress', id: number, stage: string, fraction: number }
 *   | { type: 'result', id: number, card: CardResult, ms: number, memoryBytes: number, upAxis?: 'y' | 'z' }
 *   | { type: 'placement', id: number, search: PlacementSearch, ms: number, memoryBytes: number }
 *   | { type: 'planned', id: number, plan: PlacementPlan, memoryBytes: number }
 *   | { type: 'stepped', id: number, step: PlacementStep, memoryBytes: number }
 *   | { type: 'grown', id: number, candidate: PlacementCandidate, memoryBytes: number }
 *   | { type: 'made-file', id: number, key: number, bytes: Uint8Array, memoryBytes: number }
 *   | { type: 'error', id: number | null, message: string, kind: string, fatal: boolean, memoryBytes?: number }} FromWorker
 */

export {};
