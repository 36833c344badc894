// Snapping in the case study: metal_part_2's wireframe dragged to 2.5 cm short of where its
// welding spot meets metal_part_1's (the near miss of near_miss.mjs, which opens a request when
// placed by the scenario's script). While the button is down the page says what it snaps to and
// draws the mating spots; let go there, the wireframe is where the two spots meet, and the weld
// is planned and done with no request. (A drop 6 cm off does not snap: near_miss.mjs.)

import { join } from 'node:path';
import { SOURCE, assert, browserTest, dragTo, waitFor, waitTaskDone } from './lib.mjs';

await browserTest('a drop 2.5 cm off the aligned pose snaps, and the weld needs no request',
  join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '2'],
  async (page, out) => {
  const contact = await page.evaluate(() => window.mrs.view.snapper.contactM);
  assert(contact === 0.01, `the welcome gives the welding spots' tolerance, 1 cm: ${contact}`);
  await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
  const p1 = await page.evaluate(() => window.mrs.view.objectCentre('metal_part_1', 'wire'));

  let held = null;
  await dragTo(page, 'metal_part_2', 'welding_location', [-0.105, 0], async (p) => {
    await waitFor(p, 'the snap notice', () => !document.querySelector('#snap').hidden, null, 10000);
    held = await p.evaluate(() => ({
      notice: document.querySelector('#snap').innerText,
      lit: [...window.mrs.view.snapMarks.marks].filter(([, m]) => m.userData.lit).map(([k]) => k).sort(),
    }));
    await p.screenshot({ path: join(out, 'snap-held.png') });
  });
  assert(/Snaps: east_edge of metal_part_2 meets west_edge of metal_part_1/.test(held.notice),
    `while held, the page says what the part snaps to: ${held.notice}`);
  assert(JSON.stringify(held.lit) === JSON.stringify(['metal_part_1/west_edge', 'metal_part_2/east_edge']),
    `the two mating spots are highlighted: ${held.lit}`);
  assert(await page.locator('#snap').isHidden(), 'the notice goes with the drop');

  // Where the session put the wireframe (its event): the spots meet.
  await waitFor(page, 'the session\'s drop of metal_part_2', () =>
    window.mrs.model.log.some((l) => l.text.startsWith('metal_part_2 snapped:')));
  const p2 = await page.evaluate(() => window.mrs.view.objectCentre('metal_part_2', 'wire'));
  const gap = Math.hypot(p2[0] + 0.08 - (p1[0] - 0.08), p2[1] - p1[1], p2[2] - p1[2]);
  assert(gap < 1e-6, `metal_part_2's east spot is on metal_part_1's west spot: ${p1} and ${p2}, ${gap} m apart`);

  await waitTaskDone(page, 'Weld_Metal_Part');
  const requests = await page.evaluate(() => window.mrs.model.log.filter((l) => /^request \d/.test(l.text)).map((l) => l.text));
  assert(requests.length === 0, `no request opened: ${requests}`);
  await waitFor(page, 'the composite', () => window.mrs.view.objects.has('metal_part_1+metal_part_2'));
  await page.screenshot({ path: join(out, 'snap-welded.png') });
});
