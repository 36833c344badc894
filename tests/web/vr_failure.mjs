// "Enter VR" that cannot start says why. Headless Chromium has no WebXR, so the page gets a
// stand-in navigator.xr that offers immersive VR and refuses the session as a browser does
// with no headset; the click must show the reason and raise no error in the page.

import { join } from 'node:path';
import { SOURCE, assert, browserTest, waitFor } from './lib.mjs';

const refusingXR = () => {
  Object.defineProperty(navigator, 'xr', {
    configurable: true,
    value: {
      isSessionSupported: async () => true,
      requestSession: async () => { throw new DOMException('no XR device is connected', 'NotSupportedError'); },
      addEventListener() {},
      removeEventListener() {},
    },
  });
};

await browserTest('a failing Enter VR shows why', join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), [],
  async (page, out) => {
    await waitFor(page, 'the Enter VR button', () => document.querySelector('#enter-vr'));
    assert(await page.locator('#xr-error').isHidden(), 'no VR message before the click');
    await page.getByRole('button', { name: 'Enter VR' }).click();
    await waitFor(page, 'the reason VR did not start', () => !document.querySelector('#xr-error').hidden);
    const text = await page.locator('#xr-error').innerText();
    assert(/VR did not start: no XR device is connected/.test(text), `the message says why: ${text}`);
    await page.screenshot({ path: join(out, 'vr-failure.png') });
  }, { init: refusingXR });
