// The case study with robot_3 (the only welder) out at the start: the weld cannot be planned,
// the request appears in the view at the welding location, the test clicks its
// "robot_3 available" button with the mouse, and the weld happens.

import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { assert, browserTest, dragTo, scenarioVariant, waitFor, waitTaskDone } from './lib.mjs';

const dir = mkdtempSync(join(tmpdir(), 'mrs-browser-'));
const scenario = scenarioVariant(dir, 'robot_3_out.yaml', (text) => {
  const edited = text.replace('  - id: robot_3\n', '  - id: robot_3\n    available: false\n');
  if (edited === text) throw new Error('the case study has no robot_3 to take out');
  return edited;
});
try {
  await browserTest('the request answered in the browser', scenario, ['--speed', '2'], async (page, out) => {
    assert(await page.evaluate(() => !window.mrs.view.robots.get('robot_3').available), 'robot_3 is drawn as unavailable');
    await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
    await dragTo(page, 'metal_part_2', 'welding_location', [-0.08, 0]);
    await waitFor(page, 'a request', () => document.querySelector('#bubbles .bubble'));
    const request = await page.evaluate(() => {
      const r = [...window.mrs.model.requests.values()][0];
      return { kind: r.kind, constraint: r.constraint, objects: r.objects, accepts: r.accepts };
    });
    assert(request.kind === 'needs_user', `the request is needs_user: ${JSON.stringify(request)}`);
    assert(request.objects.includes('robot_3'), `the request names robot_3: ${JSON.stringify(request)}`);

    // The request is shown at the welding location, where the parts' wireframes are.
    const bubble = await page.locator('#bubbles .bubble').boundingBox();
    const spot = await page.evaluate(() => window.mrs.locationScreen('welding_location'));
    const dx = bubble.x + bubble.width / 2 - spot.x;
    const below = spot.y - (bubble.y + bubble.height);
    assert(Math.abs(dx) < 120 && below > -40 && below < 200,
      `the request's bubble is at the welding location: bubble ${JSON.stringify(bubble)}, location ${JSON.stringify(spot)}`);
    await page.screenshot({ path: join(out, 'robot_3-request.png') });

    // "robot_3 available", clicked with the mouse.
    await page.locator('#bubbles .bubble button[data-answer="robot_available"][data-robot="robot_3"]').click();
    await waitFor(page, 'the request to close', () => window.mrs.model.requests.size === 0);
    await waitFor(page, 'robot_3 to be drawn available', () => window.mrs.view.robots.get('robot_3').available);
    await waitTaskDone(page, 'Weld_Metal_Part');
    await waitFor(page, 'the composite', () => window.mrs.view.objects.has('metal_part_1+metal_part_2'));
    await page.screenshot({ path: join(out, 'robot_3-welded.png') });
  });
} finally {
  rmSync(dir, { recursive: true, force: true });
}
