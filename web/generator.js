// @ts-check
// The generator worker, seen from the page: one card at a time, cancelled by restarting the
// worker; a worker that dies is restarted (three failed starts in a row give up). The placement
// search runs on a pool of workers of its own (pool.js); a new card stops a search in
// progress: the card comes first. WebAssembly memory never shrinks, so a worker whose memory has grown past
// MEMORY_RECYCLE_BYTES (after an N = 512 card, say) is replaced by a fresh one once it is idle.

/** @typedef {import('./pkg/popup.js').InputFile} InputFile */
/** @typedef {import('./pkg/popup.js').GenerateOptions} GenerateOptions */
/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./pkg/popup.js').PlacementSearch} PlacementSearch */
/** @typedef {import('./pkg/popup.js').FileKind} FileKind */
/** @typedef {import('./protocol.js').FromWorker} FromWorker */
/** @typedef {import('./protocol.js').ToWorker} ToWorker */

import { SearchPool, poolSize } from './pool.js';

/**
 * A failed run: `kind` is the generator's (PopupError), `cancelled` a cancelled run (a search
 * stopped for a new card is also `superseded`) and `reported` a failure whose message says it
 * all (the generator cannot start).
 * @typedef {Error & { kind?: string, cancelled?: boolean, superseded?: boolean, reported?: boolean }} RunError
 */

/**
 * @typedef {{ id: number, resolve: (result: { card: CardResult, ms: number, upAxis?: 'y' | 'z' }) => void, reject: (err: RunError) => void }} Job
 */

/**
 * A zip asked of the worker (`zip`): the message to post again to a new worker, and the card.
 * @typedef {{ msg: Extract<ToWorker, { type: 'file' }>, card: CardResult, resolve: (bytes: Uint8Array) => void, reject: (err: RunError) => void }} FileJob
 */


/** A worker idle with more wasm memory than this is restarted (its memory given back), bytes. */
export const MEMORY_RECYCLE_BYTES = 256 * 1024 * 1024;

/** A worker started before any Generator (`prestartWorker`), for the first one. @type {Worker | null} */
let spare = null;

const newWorker = () => new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });

/**
 * Starts a worker now, for the first Generator to take: its script and the generator's JS
 * then load while the page's own modules and the wasm still do (web/boot.js).
 */
export function prestartWorker() {
  spare ??= newWorker();
}

export class Generator {
  /**
   * Starts the worker at once; messages wait until the module is there to hand over.
   * @param {WebAssembly.Module | Promise<WebAssembly.Module> | undefined} module the compiled
   *   wasm, shared with the worker (a promise that fails stops the generator: `dead`, its jobs
   *   rejected as `reported`; the caller says why)
   * @param {{
   *   onProgress: (stage: string, fraction: number) => void,
   *   onFatal: (message: string) => void,
   *   onReady?: (version: string) => void,
   *   searchWorkers?: number,
   * }} hooks `searchWorkers`: the placement search's workers (default: `poolSize`)
   */
  constructor(module, { onProgress, onFatal, onReady, searchWorkers }) {
    this.module = module;
    this.onProgress = onProgress;
    this.onFatal = onFatal;
    this.onReady = onReady;
    this.nextId = 1;
    /** @type {Job | null} */
    this.job = null;
    /** Zips asked for and not yet made, by message id. @type {Map<number, FileJob>} */
    this.fileJobs = new Map();
    /** The worker that made each card, which holds its layout for its zips (`zip`). @type {WeakMap<CardResult, Worker>} */
    this.madeBy = new WeakMap();
    /** The placement search's workers (started with the first search, or `warmSearch`). */
    this.pool = new SearchPool(module, searchWorkers ?? poolSize(typeof navigator === 'undefined' ? undefined : navigator.hardwareConcurrency));
    this.failedStarts = 0;
    /** Set once the worker could not be started three times in a row. */
    this.dead = false;
    this.readyOnce = false;
    /** Messages posted before `init` was (the module still compiling). @type {ToWorker[] | null} */
    this.waiting = null;
    /** The wasm memory of the current worker after its last job, its largest of any worker, bytes. */
    this.memory = { bytes: 0, peak: 0, recycled: 0 };
    /** @type {Worker} */
    this.worker = this.start();
  }

  /** @returns {Worker} */
  start() {
    this.readyOnce = false;
    this.memory.bytes = 0;
    this.worker = spare ?? newWorker();
    spare = null;
    this.worker.onmessage = (e) => this.message(e.data);
    this.worker.onerror = (e) => {
      e.preventDefault();
      this.died(`the generator stopped unexpectedly${e.message ? `: ${e.message}` : ''}`);
    };
    this.worker.onmessageerror = () => this.died('the generator sent a message that could not be read');
    const worker = this.worker;
    if (this.module instanceof Promise) {
      const waiting = /** @type {ToWorker[]} */ ([]);
      this.waiting = waiting;
      this.module.then(
        (module) => {
          if (this.worker !== worker) return; // restarted meanwhile
          this.waiting = null;
          worker.postMessage({ type: 'init', module });
          for (const msg of waiting) worker.postMessage(msg);
        },
        (err) => {
          if (this.worker !== worker) return;
          this.waiting = null;
          this.dead = true;
          worker.terminate();
          const message = `could not load the generator: ${err?.message ?? err}`;
          this.job?.reject(Object.assign(new Error(message), { reported: true }));
          this.job = null;
        },
      );
    } else {
      this.waiting = null;
      this.post({ type: 'init', module: this.module });
    }
    return worker;
  }

  /** @param {ToWorker} msg */
  post(msg) {
    if (this.waiting) this.waiting.push(msg);
    else this.worker.postMessage(msg);
  }

  restart() {
    this.worker.terminate();
    this.start();
    // Zips asked for go to the new worker, which makes their cards again.
    for (const z of this.fileJobs.values()) this.post({ ...z.msg, key: null });
  }

  /** @param {string} message */
  died(message) {
    const job = this.job;
    this.job = null;
    this.failedStarts += this.readyOnce ? 0 : 1;
    this.worker.terminate();
    const zips = [...this.fileJobs.values()];
    this.fileJobs.clear();
    for (const z of zips) z.reject(Object.assign(new Error(`the file could not be made: ${message}`), { kind: 'internal' }));
    if (this.failedStarts >= 3) {
      this.dead = true;
      this.onFatal(`${message}. The generator could not be started; reload the page.`);
      if (job) job.reject(Object.assign(new Error(message), { reported: true }));
      return;
    }
    this.start();
    if (job) job.reject(new Error(message));
    else this.onFatal(`${message}; it was restarted.`);
  }

  /** @param {FromWorker} msg */
  message(msg) {
    this.handle(msg);
    if ('memoryBytes' in msg && typeof msg.memoryBytes === 'number') {
      this.memory.bytes = msg.memoryBytes;
      this.memory.peak = Math.max(this.memory.peak, msg.memoryBytes);
      this.recycleIfLarge();
    }
  }

  /** Restarts an idle worker whose memory has grown past {@link MEMORY_RECYCLE_BYTES}. */
  recycleIfLarge() {
    if (this.memory.bytes > MEMORY_RECYCLE_BYTES && !this.job && !this.fileJobs.size && !this.dead) {
      this.memory.recycled++;
      this.restart();
    }
  }

  /** @param {FromWorker} msg */
  handle(msg) {
    if (msg.type === 'ready') {
      this.readyOnce = true;
      this.failedStarts = 0;
      this.onReady?.(msg.version);
      return;
    }
    if (msg.type === 'error' && msg.id === null) {
      this.died(msg.message);
      return;
    }
    const zip = msg.id === null ? undefined : this.fileJobs.get(msg.id);
    if (zip && (msg.type === 'made-file' || msg.type === 'error')) {
      this.fileJobs.delete(/** @type {number} */ (msg.id));
      if (msg.type === 'made-file') {
        // Made again (the worker had restarted): the card's layout is held under a new key.
        if (msg.key !== zip.card.cardKey) {
          zip.card.cardKey = msg.key;
          this.madeBy.set(zip.card, this.worker);
        }
        zip.resolve(msg.bytes);
      } else {
        if (msg.fatal) this.restart();
        zip.reject(Object.assign(new Error(msg.message), { kind: msg.kind }));
      }
      return;
    }
    const job = this.job;
    if (!job || msg.id !== job.id) return; // a stale message of a cancelled run
    if (msg.type === 'progress') {
      this.onProgress(msg.stage, msg.fraction);
    } else if (msg.type === 'result') {
      this.job = null;
      this.madeBy.set(msg.card, this.worker);
      job.resolve({ card: msg.card, ms: msg.ms, upAxis: msg.upAxis });
    } else if (msg.type === 'error') {
      this.job = null;
      if (msg.fatal) this.restart();
      job.reject(Object.assign(new Error(msg.message), { kind: msg.kind }));
    }
  }

  /** Whether a card is being made (a placement search alone is not `busy`). */
  get busy() {
    return this.job !== null;
  }

  /** Whether a placement search is running or queued. */
  get searching() {
    return this.pool.running;
  }

  /**
   * Makes one card; a card already being made is cancelled first, and so is a placement
   * search (rejected as `superseded`: the page may start it again after the card).
   * @param {InputFile[] | null} files the model's files (null: the sample)
   * @param {GenerateOptions} options
   * @param {{ detect?: boolean }} [how] `detect`: the model's up axis detected first (its
   *   `options.upAxis` replaced), and resolved as `upAxis`
   * @returns {Promise<{ card: CardResult, ms: number, upAxis?: 'y' | 'z' }>}
   */
  run(files, options, { detect = false } = {}) {
    if (this.job) this.cancel();
    else if (this.pool.running) this.stopSearch(true);
    if (this.dead) {
      return Promise.reject(Object.assign(new Error('the generator could not be started; reload the page'), { reported: true }));
    }
    return new Promise((resolve, reject) => {
      const id = this.nextId++;
      this.job = { id, resolve, reject };
      this.post({ type: 'run', id, files, options, ...(detect ? { detect } : {}) });
    });
  }

  /**
   * Builds one of `card`'s files built on download (the zips `separate`, `print-cut-silhouette`,
   * `print-cut-cricut`, and `fold-simulator`, the FOLD file for Origami Simulator) in the
   * worker, from the card's layout it holds: cards carry none of them until asked for. A card
   * whose layout the worker no longer holds (it restarted, or has made other cards since) is
   * made again from `files` and `options` (the exact ones it was made with: `Shown.options`),
   * then the file built. Waits behind a card being made; a card run meanwhile does not cancel it.
   * Rejects with the generator's error (`kind`: `options` when the card cannot be printed and
   * cut for that machine, the reason in the message).
   * @param {CardResult} card
   * @param {InputFile[] | null} files the card's model's files (null: the sample)
   * @param {GenerateOptions} options the options the card was made with
   * @param {FileKind} kind
   * @returns {Promise<Uint8Array>}
   */
  file(card, files, options, kind) {
    if (this.dead) {
      return Promise.reject(Object.assign(new Error('the generator could not be started; reload the page'), { reported: true }));
    }
    const held = this.madeBy.get(card) === this.worker && Number.isFinite(card.cardKey);
    /** @type {Extract<ToWorker, { type: 'file' }>} */
    const msg = { type: 'file', id: this.nextId++, key: held ? card.cardKey : null, kind, files, options };
    return new Promise((resolve, reject) => {
      this.fileJobs.set(msg.id, { msg, card, resolve, reject });
      this.post(msg);
    });
  }

  /**
   * Searches placements of the model on the pool of workers (pool.js; the answer of
   * `searchPlacement`); a search already running is stopped first.
   * @param {InputFile[] | null} files the model's files (null: the sample)
   * @param {GenerateOptions} options
   * @param {(stage: string, fraction: number) => void} [onProgress] the whole search's progress, one run 0..1
   * @returns {Promise<{ search: PlacementSearch, ms: number, workers: number }>}
   */
  search(files, options, onProgress) {
    if (this.dead) {
      return Promise.reject(Object.assign(new Error('the generator could not be started; reload the page'), { reported: true }));
    }
    return this.pool.search(files, options, onProgress);
  }

  /** Starts the search's workers now (a model was opened: its search follows its first card). */
  warmSearch() {
    if (!this.dead) this.pool.warm();
  }

  /**
   * Stops a placement search (its workers end; they start again with the next).
   * @param {boolean} [superseded] stopped for other work, not by the user
   */
  stopSearch(superseded = false) {
    this.pool.cancel(superseded);
  }

  /** Stops the running job and any placement search by terminating the worker and starting a fresh one. */
  cancel() {
    const job = this.job;
    this.pool.cancel();
    if (!job) return;
    this.job = null;
    this.restart();
    job.reject(Object.assign(new Error('cancelled'), { cancelled: true }));
  }
}
