// @ts-check
// The camera under the pointer, for any element showing a Renderer (the page's 3D view and
// <popup-card>). Mouse: left drag orbits, right or shift drag pans, the wheel zooms. Touch:
// one finger orbits, two pinch and pan. Listeners added to `el` before these run first and
// may take a pointer for themselves with `stopImmediatePropagation()`.

/** @typedef {import('./pkg-webgl/popup_webgl.js').Renderer} Renderer */

/**
 * @param {HTMLElement} el the element under the pointer (the canvas's container)
 * @param {(fn: (r: Renderer) => void) => void} withRenderer calls `fn` with the renderer, if
 *   there is one, and redraws
 * @param {() => boolean} hasRenderer whether there is one now
 * @returns {{ dragging: () => boolean }}
 */
export function orbitGestures(el, withRenderer, hasRenderer) {
  const dpr = () => window.devicePixelRatio || 1;
  /** @type {Map<number, { x: number, y: number }>} */
  const pointers = new Map();
  /** @type {'orbit' | 'pan' | 'touch' | null} */
  let mode = null;
  /** @type {{ cx: number, cy: number, d: number } | null} */
  let lastPinch = null;
  const pinchOf = () => {
    const [a, b] = [...pointers.values()];
    return { cx: (a.x + b.x) / 2, cy: (a.y + b.y) / 2, d: Math.hypot(a.x - b.x, a.y - b.y) };
  };

  el.addEventListener('contextmenu', (e) => e.preventDefault());
  el.addEventListener('pointerdown', (e) => {
    if (!hasRenderer()) return;
    el.setPointerCapture(e.pointerId);
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    if (e.pointerType === 'touch') {
      mode = 'touch';
      lastPinch = pointers.size === 2 ? pinchOf() : null;
    } else {
      mode = e.button === 2 || e.button === 1 || e.shiftKey ? 'pan' : 'orbit';
    }
    e.preventDefault();
  });
  el.addEventListener('pointermove', (e) => {
    const p = pointers.get(e.pointerId);
    if (!p || !hasRenderer()) return;
    const dx = e.clientX - p.x;
    const dy = e.clientY - p.y;
    p.x = e.clientX;
    p.y = e.clientY;
    withRenderer((r) => {
      if (mode === 'touch') {
        if (pointers.size === 1) r.orbit(dx, dy);
        else if (pointers.size === 2) {
          const now = pinchOf();
          if (lastPinch) {
            r.pan((now.cx - lastPinch.cx) * dpr(), (now.cy - lastPinch.cy) * dpr());
            if (lastPinch.d > 0 && now.d > 0) r.zoom(now.d / lastPinch.d);
          }
          lastPinch = now;
        }
      } else if (mode === 'pan') {
        r.pan(dx * dpr(), dy * dpr());
      } else {
        r.orbit(dx, dy);
      }
    });
  });
  /** @param {PointerEvent} e */
  const end = (e) => {
    pointers.delete(e.pointerId);
    lastPinch = pointers.size === 2 ? pinchOf() : null;
    if (pointers.size === 0) mode = null;
  };
  el.addEventListener('pointerup', end);
  el.addEventListener('pointercancel', end);
  el.addEventListener('wheel', (e) => {
    if (!hasRenderer()) return;
    e.preventDefault();
    const unit = e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1;
    withRenderer((r) => r.zoom(Math.exp(-e.deltaY * unit * 0.0015)));
  }, { passive: false });
  return { dragging: () => pointers.size > 0 };
}
