// Types of <popup-card> (popup-card.js). The generator's types are in pkg/popup.d.ts.
import type { CardResult, GenerateOptions, InputFile } from './pkg/popup.js';

export type DownloadKind = 'svg' | 'svg-print' | 'svg-cutter' | 'svg-simulator' | 'pdf' | 'fold' | 'fold-simulator' | 'dxf' | 'separate' | 'print-cut-silhouette' | 'print-cut-cricut';
export type Source = string | File | Blob | ArrayBuffer | Uint8Array | File[] | InputFile[] | null;

/** Attribute → generator option, and how the attribute's text is read. */
export declare const OPTIONS: Record<string, [keyof GenerateOptions, 'number' | 'axis' | 'bool' | 'count' | 'text']>;

export interface PopupCardEventMap extends HTMLElementEventMap {
  progress: CustomEvent<{ stage: string; fraction: number }>;
  card: CustomEvent<{ card: CardResult; ms: number }>;
  error: CustomEvent<{ message: string; kind: string }>;
}

export declare class PopupCard extends HTMLElement {
  static readonly observedAttributes: string[];
  /** The card on screen: svg.{print,cutter,simulator}, fold, pdf, dxf, report, stats, … (null before the first). */
  readonly card: CardResult | null;
  /** A URL (the `src` attribute), or a File, Blob, bytes or files set from script; null: the sample. */
  src: Source | undefined;
  /** The options set by the attributes (a `preset` attribute's options come under them when the card is made). */
  readonly options: GenerateOptions;
  /** Saves the card as a file (default: the print SVG). Throws before the first card, and for a
   * print-then-cut zip the card cannot take (the reason). The zips (`separate`, `print-cut-*`)
   * and the FOLD file for Origami Simulator (`fold-simulator`) are built when asked for, in the
   * element's worker: a promise of true once saved, false when the file could not be built
   * (the reason in the status and an `error` event). */
  download(kind: 'separate' | 'print-cut-silhouette' | 'print-cut-cricut' | 'fold-simulator'): Promise<boolean>;
  download(kind?: Exclude<DownloadKind, 'separate' | 'print-cut-silhouette' | 'print-cut-cricut' | 'fold-simulator'>): void;
  /** Makes the card now. */
  generate(): Promise<void>;
  addEventListener<K extends keyof PopupCardEventMap>(type: K, listener: (this: PopupCard, ev: PopupCardEventMap[K]) => unknown, options?: boolean | AddEventListenerOptions): void;
  addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void;
}

declare global {
  interface HTMLElementTagNameMap {
    'popup-card': PopupCard;
  }
}
