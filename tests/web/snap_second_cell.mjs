// Snapping in a cell that is not the case study (tests/data/web/plates_cell.yaml): two plates
// with their welding spots on their long edges, a bench elsewhere. What the page snaps to comes
// from that file: plate_a dropped 2 cm from the bench's centre rests at the centre; plate_b
// dropped 2 cm from plate_a's north edge meets it seam to seam (the names are the file's), and the
// weld is done with no request.

import { join } from 'node:path';
import { SOURCE, assert, browserTest, dragTo, waitFor, waitTaskDone } from './lib.mjs';

const near = (a, b, eps = 1e-6) => a.every((v, i) => Math.abs(v - b[i]) < eps);

await browserTest('snapping in a second cell comes from its own data',
  join(SOURCE, 'tests', 'data', 'web', 'plates_cell.yaml'), ['--speed', '2'],
  async (page, out) => {
  // The targets for plate_b, as the page has them from the welcome: the seams of plate_a, and
  // the locations' centres.
  const targets = await page.evaluate(() => window.mrs.view.snapper.targets('plate_b', window.mrs.view)
    .map((t) => t.text).sort());
  assert(targets.includes('north_seam of plate_b meets south_seam of plate_a') &&
    targets.includes('south_seam of plate_b meets north_seam of plate_a') &&
    targets.includes('plate_b at the centre of bench') && targets.includes('plate_b at the centre of shelf') &&
    targets.length === 4, `plate_b's targets are the file's: ${JSON.stringify(targets)}`);

  const notice = async (p) => {
    await waitFor(p, 'the snap notice', () => !document.querySelector('#snap').hidden, null, 10000);
    return p.evaluate(() => document.querySelector('#snap').innerText);
  };
  let said = null;
  await dragTo(page, 'plate_a', 'bench', [0.02, -0.01], async (p) => { said = await notice(p); });
  assert(/Snaps: plate_a at the centre of bench/.test(said), `plate_a snaps to the bench's centre: ${said}`);
  const a = await page.evaluate(() => window.mrs.view.objectCentre('plate_a', 'wire'));
  assert(near(a, [0.75, 0.05, 0.015]), `plate_a rests at the bench's centre: ${a}`);

  await dragTo(page, 'plate_b', 'bench', [0.01, 0.115], async (p) => {
    said = await notice(p);
    await p.screenshot({ path: join(out, 'snap-second-cell.png') });
  });
  assert(/Snaps: south_seam of plate_b meets north_seam of plate_a/.test(said), `plate_b snaps seam to seam: ${said}`);
  const b = await page.evaluate(() => window.mrs.view.objectCentre('plate_b', 'wire'));
  assert(near(b, [0.75, 0.15, 0.015]), `plate_b's south seam is on plate_a's north seam: ${b}`);

  await waitTaskDone(page, 'Weld_Metal_Part');
  const requests = await page.evaluate(() => window.mrs.model.log.filter((l) => /^request \d/.test(l.text)).map((l) => l.text));
  assert(requests.length === 0, `no request opened: ${requests}`);
  await waitFor(page, 'the welded plates', () => window.mrs.view.objects.has('plate_a+plate_b'));
});
