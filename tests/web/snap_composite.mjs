// A welded composite snaps to a location's goal pose as a single part does: in the case study,
// once the weld is done, metal_part_1+metal_part_2 dragged to 2.5 cm off the centre of
// pallet_top snaps there (the notice says so while the button is down), the session puts its box
// centre on the centre of the location's floor, and the robots carry it onto the pallet with no
// request. The target is the location's, from the welcome: no name of the case study in the
// page.

import { join } from 'node:path';
import { SOURCE, assert, browserTest, dragTo, recordDrags, waitFor, waitOnPallet, waitTaskDone } from './lib.mjs';

const composite = 'metal_part_1+metal_part_2';

await browserTest('a composite snaps to a location\'s centre as a part does',
  join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '2'],
  async (page, out) => {
  await recordDrags(page);  // where the session puts each wireframe
  await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
  await dragTo(page, 'metal_part_2', 'welding_location', [-0.08, 0]);
  await waitTaskDone(page, 'Weld_Metal_Part');
  await waitFor(page, 'the composite', (id) => window.mrs.view.objects.has(id), composite);
  // Once the robots are back at rest, the composite's targets are the locations' centres.
  const targets = await page.evaluate((id) => window.mrs.view.snapper.targets(id, window.mrs.view).map((t) => t.text).sort(), composite);
  assert(targets.includes(`${composite} at the centre of pallet_top`), `the composite's targets: ${JSON.stringify(targets)}`);

  let held = null;
  await dragTo(page, composite, 'pallet_top', [0.025, -0.01], async (p) => {
    await waitFor(p, 'the snap notice', () => !document.querySelector('#snap').hidden, null, 10000);
    held = await p.evaluate(() => document.querySelector('#snap').innerText);
    await p.screenshot({ path: join(out, 'composite-snap-held.png') });
  });
  assert(held === `Snaps: ${composite} at the centre of pallet_top. Hold Alt to place it freely.`, `while held: ${held}`);
  const want = await page.evaluate((id) => {
    const l = window.mrs.view.locations.find((q) => q.spec.name === 'pallet_top');
    const e = window.mrs.view.objects.get(id);
    // Resting on the floor as it stands: half its height, as the box is turned.
    const c = window.mrs.view.objectCentre(id, 'wire');
    return [l.spec.center[0], l.spec.center[1], c[2], e.box.size_m];
  }, composite);
  await waitFor(page, 'the session to put the composite on the centre of pallet_top', (w) => {
    const p = window.__drags[w.id];
    return p && Math.abs(p[0] - w.x) < 1e-6 && Math.abs(p[1] - w.y) < 1e-6;
  }, { id: composite, x: want[0], y: want[1] });
  await waitOnPallet(page, composite);
  const requests = await page.evaluate(() => window.mrs.model.log.filter((l) => /^request \d/.test(l.text)).map((l) => l.text));
  assert(requests.length === 0, `no request opened: ${requests}`);
  await page.screenshot({ path: join(out, 'composite-on-pallet.png') });
}, { viewport: { width: 1280, height: 800 } });
