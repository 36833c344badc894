// Turning a wireframe about the vertical: R turns the selected wireframe 5° anticlockwise seen
// from above (Shift+R clockwise, with Alt 1°), and the Selected panel takes a typed yaw. Each
// turn lands where the session puts the wireframe (its `event`'s `yaw_rad`). Then both parts,
// turned a quarter turn, are put side by side along y: the snap follows the turn (the turned
// spots meet), and the weld is planned and done with no request.

import { join } from 'node:path';
import { SOURCE, assert, browserTest, dragObject, dragTo, waitFor, waitTaskDone } from './lib.mjs';

const deg = Math.PI / 180;

await browserTest('R and a typed yaw turn a wireframe, and turned parts snap and weld',
  join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '2'],
  async (page, out) => {
  // Keep the session's drag events: where each wireframe went, how it is turned.
  await page.evaluate(() => {
    window.__drags = {};
    window.mrs.onMessage = (m) => {
      if (m.type === 'event' && m.kind === 'drag') window.__drags[m.object] = { p: m.position, yaw: m.yaw_rad };
    };
  });
  const sessionYaw = (id, want, what) => waitFor(page, what, ([o, w]) => {
    const d = window.__drags[o];
    return d && Math.abs(d.yaw - w) < 1e-6;
  }, [id, want], 15000);

  await dragTo(page, 'metal_part_1', 'welding_location', [0, 0.08]);
  const inspector = page.locator('#inspector');
  assert(/wireframe at .* m, yaw 0\.0°/.test(await inspector.innerText()), `the panel shows the yaw: ${await inspector.innerText()}`);
  const before = await page.evaluate(() => window.mrs.view.objectCentre('metal_part_1', 'wire'));

  // A quarter turn: 18 presses of 5°; two of 1° and back.
  for (let i = 0; i < 18; ++i) await page.keyboard.press('r');
  await sessionYaw('metal_part_1', 90 * deg, 'the session to turn metal_part_1 to 90°');
  for (let i = 0; i < 2; ++i) await page.keyboard.press('Alt+r');
  await sessionYaw('metal_part_1', 92 * deg, 'metal_part_1 at 92°');
  for (let i = 0; i < 2; ++i) await page.keyboard.press('Alt+Shift+R');
  await sessionYaw('metal_part_1', 90 * deg, 'metal_part_1 back at 90°');
  await waitFor(page, 'the panel to show 90°', () => /yaw 90\.0°/.test(document.querySelector('#inspector').innerText));
  // Turned about its box centre: it stays where it was.
  const after = await page.evaluate(() => window.__drags.metal_part_1.p);
  assert(after.every((v, i) => Math.abs(v - before[i]) < 1e-9), `a turn keeps the box centre: ${before} then ${after}`);
  // The drawn wireframe is turned too: its long side (x, 16 cm) along the cell's y.
  const drawn = await page.evaluate(() => window.mrs.view.wireYaw('metal_part_1'));
  assert(Math.abs(drawn - 90 * deg) < 1e-6, `the drawn wireframe's yaw is 90°: ${drawn / deg}`);
  await page.screenshot({ path: join(out, 'turned.png') });

  // metal_part_2 dragged onto the welding location, 5 cm short of where its spot would meet
  // metal_part_1's once turned; then a typed yaw turns it.
  await dragTo(page, 'metal_part_2', 'welding_location', [0, -0.13]);
  await waitFor(page, 'metal_part_2 in the Selected panel', () => /metal_part_2/.test(document.querySelector('#inspector').innerText));
  const field = (name) => inspector.getByLabel(`metal_part_2 wireframe ${name}`);
  const z = after[2];
  await field('yaw (°)').fill('');
  await inspector.getByRole('button', { name: 'Place' }).click();
  await waitFor(page, 'the panel to refuse an empty yaw',
    () => /the yaw must be a number/.test(document.querySelector('#inspector').innerText));
  await field('yaw (°)').fill('90');
  await inspector.getByRole('button', { name: 'Place' }).click();
  await sessionYaw('metal_part_2', 90 * deg, 'the session to turn metal_part_2 to the typed 90°');
  assert(!/the yaw must be a number/.test(await inspector.innerText()), 'the refusal goes once the yaw is good');

  // Dragged 1.5 cm short of the aligned pose: it snaps, the turned spots meeting.
  let held = null;
  const to = await page.evaluate((zz) => window.mrs.screenOf([0.8, -0.095, zz]), z);
  await dragObject(page, 'metal_part_2', to, async (p) => {
    await waitFor(p, 'the snap notice', () => !document.querySelector('#snap').hidden, null, 10000);
    held = await p.evaluate(() => document.querySelector('#snap').innerText);
    await p.screenshot({ path: join(out, 'turned-snap-held.png') });
  });
  assert(/Snaps: east_edge of metal_part_2 meets west_edge of metal_part_1/.test(held), `the turned part snaps spot to spot: ${held}`);
  await waitFor(page, 'the session\'s drop of metal_part_2 where the spots meet', () => {
    const d = window.__drags.metal_part_2;
    return d && Math.abs(d.p[0] - 0.8) < 1e-6 && Math.abs(d.p[1] + 0.08) < 1e-6 && Math.abs(d.yaw - Math.PI / 2) < 1e-6;
  });

  await waitTaskDone(page, 'Weld_Metal_Part');
  const requests = await page.evaluate(() => window.mrs.model.log.filter((l) => /^request \d/.test(l.text)).map((l) => l.text));
  assert(requests.length === 0, `no request opened: ${requests}`);
  const rejected = await page.evaluate(() => window.mrs.model.log.filter((l) => l.kind === 'rejected').map((l) => l.text));
  assert(rejected.length === 0, `nothing was rejected: ${rejected}`);
  await waitFor(page, 'the composite', () => window.mrs.view.objects.has('metal_part_1+metal_part_2'));
  await page.screenshot({ path: join(out, 'turned-welded.png') });
});
