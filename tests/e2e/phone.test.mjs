// The Popup page on a phone (390 × 844, isMobile, hasTouch): the card comes first — the 3D
// view and its opening slider in the first screen, drawn — and the settings below it.
//
//   cd tests && node --test e2e/phone.test.mjs

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { foreground, launch, pixels } from './harness.mjs';

const W = 390;
const H = 844;
let h;

before(async () => {
  h = await launch({ viewport: { width: W, height: H }, mobile: true });
});

after(async () => {
  await h?.close();
});

test('on a phone the 3D view with the opening slider is in the first screen, above the settings', async () => {
  const { page } = h;
  await page.goto(h.url);
  await h.waitForCardOnly(0);
  await page.waitForFunction(() => document.body.classList.contains('ready'));
  const box = await page.evaluate(() => {
    const r = (id) => {
      const b = document.getElementById(id).getBoundingClientRect();
      return { top: b.top, bottom: b.bottom, left: b.left, right: b.right };
    };
    return {
      view: r('view3d-wrap'),
      canvas: r('view3d'),
      angle: r('angle'),
      controls: r('controls'),
      scroll: document.documentElement.scrollWidth,
      backend: document.getElementById('backend').textContent,
    };
  });
  assert.ok(['WebGPU', 'WebGL2'].includes(box.backend), `a 3D view (${box.backend})`);
  assert.ok(box.scroll <= W, `no sideways scrolling (${box.scroll} px)`);
  assert.ok(box.view.top >= 0 && box.view.bottom <= H, `the 3D view is in the first screen: ${JSON.stringify(box.view)}`);
  assert.ok(box.view.bottom - box.view.top >= 300 && box.view.right - box.view.left >= W - 40, `and large: ${JSON.stringify(box.view)}`);
  assert.ok(box.angle.bottom <= H, `the opening slider too: ${JSON.stringify(box.angle)}`);
  assert.ok(box.controls.top >= box.view.bottom, 'the settings come after the card');

  // The view shows the card: the screenshot of the first screen has paper in the view.
  await h.frames();
  const shot = await page.screenshot({ clip: { x: box.view.left, y: box.view.top, width: box.view.right - box.view.left, height: box.view.bottom - box.view.top } });
  // Pixels away from the view's background (its most common colour): the card.
  const fg = foreground(await pixels(page, shot)).share;
  assert.ok(fg > 0.1, `the card is drawn in the view (${(100 * fg).toFixed(1)} % of it)`);

  // One finger orbits the card.
  const cx = (box.view.left + box.view.right) / 2;
  const cy = (box.view.top + box.view.bottom) / 2;
  const before = await page.locator('#view3d').screenshot();
  const cdp = await page.context().newCDPSession(page);
  const touch = (type, x) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: type === 'touchEnd' ? [] : [{ x, y: cy }] });
  await touch('touchStart', cx);
  for (let i = 1; i <= 5; i++) await touch('touchMove', cx + 16 * i);
  await touch('touchEnd', cx);
  await h.frames();
  const afterShot = await page.locator('#view3d').screenshot();
  assert.notDeepEqual(before, afterShot, 'a drag with one finger turns the card');
  assert.deepEqual(h.consoleErrors, []);
});
