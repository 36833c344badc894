// Turning a wireframe about the vertical: R turns the selected wireframe 5° anticlockwise seen
// from above (Shift+R clockwise, with Alt 1°), and the Selected panel takes a typed yaw. Each
// turn lands where the session puts the wireframe (its `event`'s `yaw_rad`). In a case study
// whose metal_part_2 has one welding spot, on its east edge: metal_part_1 is turned on the
// welding location by keys, a quarter turn and back; metal_part_2, where it lies, half a turn
// by a typed yaw (robot_1 turns the solid part so). Dragged east of metal_part_1, metal_part_2
// snaps where its turned spot meets metal_part_1's east edge (unturned, it would snap to the
// west edge), and the weld's plan finds the spots meeting.

import { join } from 'node:path';
import { args, assert, browserTest, dragObject, dragTo, scenarioVariant, waitFor, waitTaskDone } from './lib.mjs';

const deg = Math.PI / 180;
const scenario = scenarioVariant(args().out, 'one_sided_part_2.yaml', (t) => {
  const part = t.indexOf('- id: metal_part_2');
  const spot = '      - {name: west_edge, xyz: [-0.08, 0, 0.04], process: arc}\n';
  const at = t.indexOf(spot, part);
  return t.slice(0, at) + t.slice(at + spot.length);
});

await browserTest('R and a typed yaw turn a wireframe; a turned part snaps where its turned spot meets',
  scenario, ['--speed', '2'],
  async (page, out) => {
  // Keep the session's drag events: where each wireframe went, how it is turned.
  await page.evaluate(() => {
    window.__drags = {};
    window.mrs.onMessage = (m) => {
      if (m.type === 'event' && m.kind === 'drag') window.__drags[m.object] = { p: m.position, yaw: m.yaw_rad };
    };
  });
  // Headings compared within a turn (half a turn is pi or -pi).
  const sessionYaw = (id, want, what) => waitFor(page, what, ([o, w]) => {
    const d = window.__drags[o];
    return d && Math.abs(Math.atan2(Math.sin(d.yaw - w), Math.cos(d.yaw - w))) < 1e-6;
  }, [id, want], 15000);

  await dragTo(page, 'metal_part_1', 'welding_location', [-0.08, 0]);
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
  await page.screenshot({ path: join(out, 'turned.png') });
  // Turned about its box centre: it stays where it was.
  const after = await page.evaluate(() => window.__drags.metal_part_1.p);
  assert(after.every((v, i) => Math.abs(v - before[i]) < 1e-9), `a turn keeps the box centre: ${before} then ${after}`);
  // The drawn wireframe is turned too: its long side (x, 16 cm) along the cell's y.
  const drawn = await page.evaluate(() => window.mrs.view.wireYaw('metal_part_1'));
  assert(Math.abs(drawn - 90 * deg) < 1e-6, `the drawn wireframe's yaw is 90°: ${drawn / deg}`);
  // And back, clockwise.
  for (let i = 0; i < 18; ++i) await page.keyboard.press('Shift+R');
  await sessionYaw('metal_part_1', 0, 'metal_part_1 back at 0°');

  // metal_part_2, taken in the scene tree where it lies, turned by a typed yaw: a task of its
  // own (a Move_Metal_Part to where it is, turned), and robot_1 turns the solid part so.
  await page.getByText('Scene', { exact: true }).click();
  await page.locator('#tree button[data-name="metal_part_2"]').click();
  await page.getByRole('button', { name: 'Reset' }).click();
  await waitFor(page, 'metal_part_2 in the Selected panel', () => document.querySelector('#inspector strong')?.innerText === 'metal_part_2');
  const field = (name) => inspector.getByLabel(`metal_part_2 wireframe ${name}`);
  const z = after[2];
  await field('yaw (°)').fill('');
  await inspector.getByRole('button', { name: 'Place' }).click();
  await waitFor(page, 'the panel to refuse an empty yaw',
    () => /the yaw must be a number/.test(document.querySelector('#inspector').innerText));
  await field('yaw (°)').fill('180');
  await inspector.getByRole('button', { name: 'Place' }).click();
  await sessionYaw('metal_part_2', 180 * deg, 'the session to turn metal_part_2 to the typed 180°');
  assert(!/the yaw must be a number/.test(await inspector.innerText()), 'the refusal goes once the yaw is good');
  await waitTaskDone(page, 'Move_Metal_Part');
  const solidYaw = await page.evaluate(() => {
    const q = window.mrs.view.objects.get('metal_part_2').solid.quaternion;
    return Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
  });
  assert(Math.abs(Math.abs(solidYaw) - 180 * deg) < 0.05, `robot_1 turned the solid metal_part_2 to 180°: ${solidYaw / deg}°`);

  // Dragged 1.5 cm beyond the aligned pose (x = 0.88): it snaps, the turned spot meeting.
  let held = null;
  const to = await page.evaluate((zz) => window.mrs.screenOf([0.895, 0, zz]), z);
  await dragObject(page, 'metal_part_2', to, async (p) => {
    await waitFor(p, 'the snap notice', () => !document.querySelector('#snap').hidden, null, 10000);
    held = await p.evaluate(() => document.querySelector('#snap').innerText);
    await p.screenshot({ path: join(out, 'turned-snap-held.png') });
  });
  assert(/Snaps: east_edge of metal_part_2 meets east_edge of metal_part_1/.test(held), `the turned part snaps spot to spot: ${held}`);
  await waitFor(page, 'the session\'s drop of metal_part_2 where the spots meet', () => {
    const d = window.__drags.metal_part_2;
    return d && Math.abs(d.p[0] - 0.88) < 1e-6 && Math.abs(d.p[1]) < 1e-6 && Math.abs(Math.abs(d.yaw) - Math.PI) < 1e-6;
  });

  // The weld is deduced, and its plan finds the spots meeting (Aligned holds). (It then needs
  // the operator for another reason: robot_1's wrist cannot turn the part half a turn at that
  // place within its joint limits.)
  const weldPlanned = () => {
    const t = [...window.mrs.model.tasks.values()].find((x) => x.action === 'Weld_Metal_Part');
    return t && !['waiting', 'planning'].includes(t.state);
  };
  await waitFor(page, 'the weld deduced and planned', weldPlanned, null, 90000);
  const constraints = await page.evaluate(() => [...window.mrs.model.requests.values()].map((r) => r.constraint));
  assert(!constraints.includes('Aligned'), `no request says the spots do not meet: ${constraints}`);
  const rejected = await page.evaluate(() => window.mrs.model.log.filter((l) => l.kind === 'rejected').map((l) => l.text));
  assert(rejected.length === 0, `nothing was rejected: ${rejected}`);
  await page.screenshot({ path: join(out, 'turned-weld-planned.png') });
  // A request still open is cancelled (the session then ends with exit code 0).
  if (constraints.length) {
    await page.getByRole('button', { name: 'Cancel task' }).first().click();
    await waitFor(page, 'the request closed', () => window.mrs.model.requests.size === 0);
  }
}, { viewport: { width: 1280, height: 800 } });
