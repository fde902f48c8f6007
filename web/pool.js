// @ts-check
// The placement search on a pool of workers (DESIGN §1.1), each with its own instance of the
// generator module (web/pkg, compiled once and handed to each): no SharedArrayBuffer, so the
// page needs no special headers. The search runs in steps: one worker reads the model and
// plans (`PlacementModel.plan`), `searchStep` ranks the outcomes so far and names the next
// round's tries, which the workers grow in parallel (`PlacementModel.grow`), each try on the
// first idle worker; the outcomes go back in the order of the tries, so the answer is the one
// `searchPlacement` gives in one worker (and the native search on any number of threads).
//
// Progress: one run 0..1 for the whole search, with the stage. A try whose worker stops (a
// trap, a crash) is tried once more on a fresh worker, then counts as failed (the search
// goes on without it, as a failed try does natively); the search fails only when a round has
// no card at all, and the card on screen is never touched here.

/** @typedef {import('./pkg/popup.js').InputFile} InputFile */
/** @typedef {import('./pkg/popup.js').GenerateOptions} GenerateOptions */
/** @typedef {import('./pkg/popup.js').PlacementSearch} PlacementSearch */
/** @typedef {import('./pkg/popup.js').PlacementPlan} PlacementPlan */
/** @typedef {import('./pkg/popup.js').PlacementTry} PlacementTry */
/** @typedef {import('./pkg/popup.js').PlacementStep} PlacementStep */
/** @typedef {import('./pkg/popup.js').PlacementOutcome} PlacementOutcome */
/** @typedef {import('./protocol.js').FromWorker} FromWorker */
/** @typedef {import('./protocol.js').ToWorker} ToWorker */
/** @typedef {import('./generator.js').RunError} RunError */

/** Workers at most (a round has at most ten tries; each worker holds a wasm memory). */
export const MAX_WORKERS = 8;

/** A pool worker idle with more wasm memory than this is ended after a search, bytes. */
export const POOL_RECYCLE_BYTES = 256 * 1024 * 1024;

/**
 * How many workers the pool runs: as many as the browser has logical processors, 1 to
 * {@link MAX_WORKERS} (2 where it reports 2 or says nothing).
 * @param {number | undefined} hardwareConcurrency
 */
export function poolSize(hardwareConcurrency) {
  const n = Number.isFinite(hardwareConcurrency) && /** @type {number} */ (hardwareConcurrency) >= 1 ? Math.floor(/** @type {number} */ (hardwareConcurrency)) : 2;
  return Math.min(MAX_WORKERS, n);
}

/**
 * The share of a search's work done, from the tries' resolutions (a card's time grows about
 * with N², so one full-resolution try of round 2 outweighs the coarse ones of round 1): before
 * round 2 is known, it is taken as `expected2` tries at `full`. Never goes back.
 */
export class SearchProgress {
  /** @param {number} full the options' resolution @param {number} expected2 round 2's tries, as expected */
  constructor(full, expected2 = 7) {
    this.full = full;
    this.expected2 = expected2;
    this.done = 0;
    this.total = 0;
    this.last = 0;
    /** Work of the rounds already known. */
    this.known = 0;
    this.round = 0;
  }

  /** A round's tries are known. @param {PlacementTry[]} tries */
  round_(tries) {
    this.round++;
    this.known += tries.reduce((a, t) => a + SearchProgress.weight(t.resolution), 0);
  }

  /** @param {number} n */
  static weight(n) {
    return Math.max(1, n) ** 2;
  }

  /** One try of resolution `n` done. @param {number} n */
  tried(n) {
    this.done += SearchProgress.weight(n);
  }

  /** The share done, 0..1, never less than before. */
  fraction() {
    const rest = this.round < 2 ? this.expected2 * SearchProgress.weight(this.full) : 0;
    const f = this.done / Math.max(1, this.known + rest);
    this.last = Math.max(this.last, Math.min(1, f));
    return this.last;
  }
}

/**
 * @typedef {{
 *   worker: Worker, ready: boolean, busy: boolean, memoryBytes: number,
 *   waiting: ToWorker[] | null,
 *   call: { id: number, type: string, resolve: (msg: FromWorker) => void, reject: (err: RunError) => void } | null,
 * }} PoolWorker
 */

const newWorker = () => new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });

export class SearchPool {
  /**
   * @param {WebAssembly.Module | Promise<WebAssembly.Module> | undefined} module the compiled
   *   generator, shared with the workers
   * @param {number} size workers
   */
  constructor(module, size) {
    this.module = module;
    this.size = Math.max(1, size);
    /** @type {PoolWorker[]} */
    this.workers = [];
    this.nextId = 1;
    this.nextKey = 1;
    /** The search running: its cancel, or null. @type {{ cancel: (err: RunError) => void } | null} */
    this.current = null;
    /** Workers started in all (for tests: restarts show here). */
    this.started = 0;
    /** Workers that stopped before they were ready, in a row; at three the pool gives up. */
    this.failedStarts = 0;
    this.gaveUp = false;
  }

  /** Whether a search is running. */
  get running() {
    return this.current !== null;
  }

  /** Starts the workers now (a model was opened: its search comes after its first card). */
  warm() {
    if (this.gaveUp) return;
    while (this.workers.length < this.size) this.workers.push(this.spawn());
  }

  /** @returns {PoolWorker} */
  spawn() {
    this.started++;
    /** @type {PoolWorker} */
    const w = { worker: newWorker(), ready: false, busy: false, memoryBytes: 0, waiting: [], call: null };
    w.worker.onmessage = (e) => this.message(w, e.data);
    w.worker.onerror = (e) => {
      e.preventDefault();
      this.died(w, `a search worker stopped unexpectedly${e.message ? `: ${e.message}` : ''}`);
    };
    w.worker.onmessageerror = () => this.died(w, 'a search worker sent a message that could not be read');
    Promise.resolve(this.module).then(
      (module) => {
        if (!this.workers.includes(w)) return;
        const waiting = w.waiting ?? [];
        w.waiting = null;
        w.worker.postMessage({ type: 'init', module });
        for (const msg of waiting) w.worker.postMessage(msg);
      },
      (err) => this.died(w, `could not load the generator: ${err?.message ?? err}`),
    );
    return w;
  }

  /** @param {PoolWorker} w @param {FromWorker} msg */
  message(w, msg) {
    if (msg.type === 'ready') {
      w.ready = true;
      this.failedStarts = 0;
      return;
    }
    if ('memoryBytes' in msg && typeof msg.memoryBytes === 'number') w.memoryBytes = msg.memoryBytes;
    if (msg.type === 'error' && msg.id === null) {
      this.died(w, msg.message);
      return;
    }
    const call = w.call;
    if (!call || msg.id !== call.id || msg.type === 'progress') return;
    w.call = null;
    w.busy = false;
    if (msg.type === 'error') {
      if (msg.fatal) this.replace(w);
      call.reject(Object.assign(new Error(msg.message), { kind: msg.kind, fatal: msg.fatal }));
    } else {
      call.resolve(msg);
    }
  }

  /** A worker that cannot go on: ended, its call failed, a fresh one in its place. @param {PoolWorker} w @param {string} message */
  died(w, message) {
    const call = w.call;
    w.call = null;
    this.failedStarts = w.ready ? 0 : (this.failedStarts ?? 0) + 1;
    if (this.failedStarts >= 3) {
      // The module cannot be started: no fresh worker in its place.
      this.gaveUp = true;
      w.worker.terminate();
      this.workers = this.workers.filter((x) => x !== w);
    } else {
      this.replace(w);
    }
    call?.reject(Object.assign(new Error(message), { kind: 'internal', fatal: true }));
  }

  /** @param {PoolWorker} w */
  replace(w) {
    w.worker.terminate();
    const k = this.workers.indexOf(w);
    if (k >= 0) this.workers[k] = this.spawn();
  }

  /**
   * Runs `msg` (without its id) on worker `w`, resolving to the worker's answer.
   * @param {PoolWorker} w
   * @param {Record<string, unknown> & { type: string }} msg
   * @returns {Promise<any>}
   */
  call(w, msg) {
    return new Promise((resolve, reject) => {
      const id = this.nextId++;
      w.busy = true;
      w.call = { id, type: msg.type, resolve, reject };
      const full = /** @type {ToWorker} */ (/** @type {unknown} */ ({ ...msg, id }));
      if (w.waiting) w.waiting.push(full);
      else w.worker.postMessage(full);
    });
  }

  /**
   * Searches placements of the model; a search already running is cancelled first.
   * @param {InputFile[] | null} files the model's files (null: the sample)
   * @param {GenerateOptions} options
   * @param {(stage: string, fraction: number) => void} [onProgress]
   * @returns {Promise<{ search: PlacementSearch, ms: number, workers: number }>}
   */
  search(files, options, onProgress = () => {}) {
    this.cancel(true);
    this.warm();
    if (this.gaveUp || this.workers.length === 0) {
      return Promise.reject(Object.assign(new Error('the search workers could not be started; reload the page'), { reported: true }));
    }
    const t0 = performance.now();
    let stopped = /** @type {RunError | null} */ (null);
    /** @type {(err: RunError) => void} */
    let rejectAll = () => {};
    const me = {
      cancel: (/** @type {RunError} */ err) => {
        stopped = err;
        rejectAll(err);
      },
    };
    this.current = me;
    const key = this.nextKey++;
    const check = () => {
      if (stopped) throw stopped;
    };
    const run = async () => {
      onProgress('placement: reading the model', 0);
      const planned = await this.call(this.workers[0], { type: 'plan', key, files, options });
      check();
      /** @type {PlacementPlan} */
      const plan = planned.plan;
      const progress = new SearchProgress(plan.options.resolution ?? 128);
      /** @type {PlacementOutcome[][]} */
      const rounds = [];
      for (;;) {
        const stepped = await this.call(this.idle() ?? this.workers[0], { type: 'step', plan, rounds });
        check();
        /** @type {PlacementStep} */
        const step = stepped.step;
        if (step.done) return step.done;
        const tries = step.grow;
        progress.round_(tries);
        const stage = rounds.length === 0 ? 'placement: rotations' : 'placement: depths';
        let count = 0;
        onProgress(`${stage} (0 of ${tries.length})`, progress.fraction());
        rounds.push(await this.growAll(files, key, tries, () => {
          check();
          count++;
          onProgress(`${stage} (${count} of ${tries.length})`, progress.fraction());
        }, progress));
        check();
      }
    };
    const result = new Promise((resolve, reject) => {
      rejectAll = reject;
      run().then(resolve, reject);
    });
    return /** @type {Promise<PlacementSearch>} */ (result).then(
      (search) => {
        if (this.current === me) this.current = null;
        this.recycle();
        onProgress('done', 1);
        const ms = performance.now() - t0;
        return { search: { ...search, ms }, ms, workers: this.workers.length };
      },
      (err) => {
        if (this.current === me) this.current = null;
        throw err;
      },
    );
  }

  /** An idle worker, if any. */
  idle() {
    return this.workers.find((w) => !w.busy) ?? null;
  }

  /**
   * Grows `tries` on the workers, each on the first idle one; resolves to their outcomes in
   * the order of the tries. A try whose worker stopped is tried once more on a fresh worker.
   * @param {InputFile[] | null} files
   * @param {number} key
   * @param {PlacementTry[]} tries
   * @param {() => void} onTried
   * @param {SearchProgress} progress
   * @returns {Promise<PlacementOutcome[]>}
   */
  growAll(files, key, tries, onTried, progress) {
    /** @type {PlacementOutcome[]} */
    const outcomes = new Array(tries.length);
    /** The tries not started yet (a retried one goes first), and each try's starts. */
    const queue = tries.map((_, k) => k);
    const starts = tries.map(() => 0);
    let left = tries.length;
    return new Promise((resolve, reject) => {
      if (left === 0) resolve(outcomes);
      /** @param {PoolWorker} w @param {number} k */
      const start = (w, k) => {
        starts[k]++;
        this.call(w, { type: 'grow', key, files, options: tries[k] }).then(
          (msg) => finish(k, { candidate: msg.candidate }),
          (/** @type {RunError & { fatal?: boolean }} */ err) => {
            if (this.current === null || err.cancelled) return reject(err);
            if (err.fatal && starts[k] < 2 && !this.gaveUp) {
              // The worker stopped (a trap, a crash): once more, on the fresh one in its place.
              queue.unshift(k);
              dispatch();
              return;
            }
            finish(k, { error: err.message, kind: /** @type {any} */ (err.kind ?? 'internal') });
          },
        );
      };
      /** @param {number} k @param {PlacementOutcome} outcome */
      const finish = (k, outcome) => {
        outcomes[k] = outcome;
        progress.tried(tries[k].resolution);
        left--;
        try {
          onTried();
        } catch (err) {
          reject(err);
          return;
        }
        if (left === 0) resolve(outcomes);
        else dispatch();
      };
      const dispatch = () => {
        for (let w = this.idle(); w && queue.length; w = this.idle()) start(w, /** @type {number} */ (queue.shift()));
        if (queue.length && this.workers.length === 0) reject(Object.assign(new Error('the search workers could not be started; reload the page'), { reported: true }));
      };
      dispatch();
    });
  }

  /** Ends idle workers whose memory has grown past {@link POOL_RECYCLE_BYTES} (started again when needed). */
  recycle() {
    for (const w of [...this.workers]) {
      if (!w.busy && w.memoryBytes > POOL_RECYCLE_BYTES) {
        w.worker.terminate();
        this.workers.splice(this.workers.indexOf(w), 1);
      }
    }
  }

  /**
   * Stops the running search: its workers are ended (a try cannot be interrupted otherwise)
   * and started afresh; the search rejects as `cancelled`.
   * @param {boolean} [superseded] stopped for other work, not by the user
   */
  cancel(superseded = false) {
    const current = this.current;
    if (!current) return;
    this.current = null;
    for (const w of this.workers) {
      w.call = null;
      w.worker.terminate();
    }
    this.workers = [];
    current.cancel(Object.assign(new Error('cancelled'), { cancelled: true, superseded }));
  }
}
