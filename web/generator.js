// @ts-check
// The generator worker, seen from the page: one job at a time, cancelled by restarting the
// worker; a worker that dies is restarted (three failed starts in a row give up).

/** @typedef {import('./pkg/popup.js').InputFile} InputFile */
/** @typedef {import('./pkg/popup.js').GenerateOptions} GenerateOptions */
/** @typedef {import('./pkg/popup.js').CardResult} CardResult */
/** @typedef {import('./protocol.js').FromWorker} FromWorker */
/** @typedef {import('./protocol.js').ToWorker} ToWorker */

/**
 * A failed run: `kind` is the generator's (PopupError), `cancelled` a cancelled run and
 * `reported` a failure whose message says it all (the generator cannot start).
 * @typedef {Error & { kind?: string, cancelled?: boolean, reported?: boolean }} RunError
 */

/**
 * @typedef {{ id: number, resolve: (result: { card: CardResult, ms: number }) => void, reject: (err: RunError) => void }} Job
 */

export class Generator {
  /**
   * Starts the worker at once.
   * @param {WebAssembly.Module | undefined} module the compiled wasm, shared with the worker
   * @param {{
   *   onProgress: (stage: string, fraction: number) => void,
   *   onFatal: (message: string) => void,
   *   onReady?: (version: string) => void,
   * }} hooks
   */
  constructor(module, { onProgress, onFatal, onReady }) {
    this.module = module;
    this.onProgress = onProgress;
    this.onFatal = onFatal;
    this.onReady = onReady;
    this.nextId = 1;
    /** @type {Job | null} */
    this.job = null;
    this.failedStarts = 0;
    /** Set once the worker could not be started three times in a row. */
    this.dead = false;
    this.readyOnce = false;
    /** @type {Worker} */
    this.worker = this.start();
  }

  /** @returns {Worker} */
  start() {
    this.readyOnce = false;
    this.worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    this.worker.onmessage = (e) => this.message(e.data);
    this.worker.onerror = (e) => {
      e.preventDefault();
      this.died(`the generator stopped unexpectedly${e.message ? `: ${e.message}` : ''}`);
    };
    this.worker.onmessageerror = () => this.died('the generator sent a message that could not be read');
    this.post({ type: 'init', module: this.module });
    return this.worker;
  }

  /** @param {ToWorker} msg */
  post(msg) {
    this.worker.postMessage(msg);
  }

  restart() {
    this.worker.terminate();
    this.start();
  }

  /** @param {string} message */
  died(message) {
    const job = this.job;
    this.job = null;
    this.failedStarts += this.readyOnce ? 0 : 1;
    this.worker.terminate();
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
    const job = this.job;
    if (!job || msg.id !== job.id) return; // a stale message of a cancelled run
    if (msg.type === 'progress') {
      this.onProgress(msg.stage, msg.fraction);
    } else if (msg.type === 'result') {
      this.job = null;
      job.resolve({ card: msg.card, ms: msg.ms });
    } else if (msg.type === 'error') {
      this.job = null;
      if (msg.fatal) this.restart();
      job.reject(Object.assign(new Error(msg.message), { kind: msg.kind }));
    }
  }

  get busy() {
    return this.job !== null;
  }

  /**
   * Runs one job; a job already running is cancelled first.
   * @param {InputFile[] | null} files the model's files (null: the sample)
   * @param {GenerateOptions} options
   * @returns {Promise<{ card: CardResult, ms: number }>}
   */
  run(files, options) {
    if (this.job) this.cancel();
    if (this.dead) {
      return Promise.reject(Object.assign(new Error('the generator could not be started; reload the page'), { reported: true }));
    }
    return new Promise((resolve, reject) => {
      const id = this.nextId++;
      this.job = { id, resolve, reject };
      this.post({ type: 'run', id, files, options });
    });
  }

  /** Stops the running job by terminating the worker and starting a fresh one. */
  cancel() {
    const job = this.job;
    if (!job) return;
    this.job = null;
    this.restart();
    job.reject(Object.assign(new Error('cancelled'), { cancelled: true }));
  }
}
