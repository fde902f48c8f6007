// @ts-check
// The highlighted patch, shown in both views: hovered in the 2D sheet or picked in the 3D view.

import { state } from './state.js';
import { highlight2d } from './sheet2d.js';
import { withRenderer } from './view3d.js';

/** Highlights patch `patch` in both views (-1: none). @param {number} patch */
export function setHighlight(patch) {
  if (patch === state.highlight) return;
  state.highlight = patch;
  highlight2d(patch);
  withRenderer((r) => r.setHighlight(patch));
}
