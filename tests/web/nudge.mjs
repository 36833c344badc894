// Fine placement without snapping: the arrow keys nudge the selected wireframe (1 cm, with
// Shift 1 mm) along the floor as the screen shows it, and the Selected panel takes a typed pose.
// Each lands where the session puts the wireframe (its `event`), exactly.

import { join } from 'node:path';
import { SOURCE, assert, browserTest, dragTo, recordDrags, waitFor } from './lib.mjs';

await browserTest('arrow keys and a typed pose place a wireframe',
  join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '2'],
  async (page, out) => {
  await recordDrags(page);  // where the session puts each wireframe
  await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
  const inspector = page.locator('#inspector');
  assert(/metal_part_1/.test(await inspector.innerText()), `the Selected panel shows metal_part_1: ${await inspector.innerText()}`);
  const start = await page.evaluate(() => window.mrs.view.objectCentre('metal_part_1', 'wire'));
  const step = await page.evaluate(() => window.mrs.view.floorStep(1, 0));  // screen right, on the floor

  for (let i = 0; i < 3; ++i) await page.keyboard.press('ArrowRight');
  for (let i = 0; i < 5; ++i) await page.keyboard.press('Shift+ArrowRight');
  const want = start.map((v, i) => v + 0.035 * step[i]);
  await waitFor(page, 'the session to put metal_part_1 3.5 cm to the right', (w) => {
    const p = window.__drags.metal_part_1;
    return p && p.every((v, i) => Math.abs(v - w[i]) < 1e-6);
  }, want, 15000);
  await page.screenshot({ path: join(out, 'nudged.png') });

  // A typed pose.
  const field = (axis) => inspector.getByLabel(`metal_part_1 wireframe ${axis} (m)`);
  await field('x').fill('0.9');
  await field('y').fill('-0.02');
  await field('z').fill('0.04');
  await inspector.getByRole('button', { name: 'Place' }).click();
  await waitFor(page, 'the session to put metal_part_1 at the typed pose', () => {
    const p = window.__drags.metal_part_1;
    return p && Math.abs(p[0] - 0.9) < 1e-9 && Math.abs(p[1] + 0.02) < 1e-9 && Math.abs(p[2] - 0.04) < 1e-9;
  }, null, 15000);
  const shown = await inspector.innerText();
  assert(/wireframe at \[0\.900, -0\.020, 0\.040\] m/.test(shown), `the panel shows the typed pose: ${shown}`);
  const rejected = await page.evaluate(() => window.mrs.model.log.filter((l) => l.kind === 'rejected' || l.kind === 'error').map((l) => l.text));
  assert(rejected.length === 0, `nothing was refused: ${rejected}`);
});
