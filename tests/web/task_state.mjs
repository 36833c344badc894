// The Selected panel says where the selected object is in its task net, in the net's own words
// (its state names), and follows it live: metal_part_1 taken ("Metal_Part In Motion"), let go
// alone at the welding location ("Free Position"); metal_part_2 let go beside it, the weld
// deduced ("Welding Position"); the composite the weld made, in its net's composite state; a
// late page is told the same.

import { join } from 'node:path';
import { SOURCE, assert, browserTest, dragObject, dragTo, waitFor, waitTaskDone } from './lib.mjs';

const netLine = (page) => page.locator('#inspector [data-field="net"]').innerText();

await browserTest('the Selected panel shows the object\'s state in its task net, live',
  join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '2'],
  async (page, out) => {
  let whileHeld = null;
  const to = await page.evaluate(() => {
    const half = window.mrs.view.objects.get('metal_part_1').box.size_m[2] / 2;
    return window.mrs.locationScreen('welding_location', [0.08, 0, half]);
  });
  await dragObject(page, 'metal_part_1', to, async (p) => {
    await waitFor(p, 'the panel to say metal_part_1 is in motion', () =>
      /in its task net metal_part: Metal_Part In Motion/.test(document.querySelector('#inspector').innerText), null, 15000);
    whileHeld = await netLine(p);
    await p.screenshot({ path: join(out, 'task-state-held.png') });
  });
  assert(whileHeld === 'in its task net metal_part: Metal_Part In Motion', `while held: ${whileHeld}`);
  await waitFor(page, 'metal_part_1 let go alone at the welding location: Free Position', () =>
    document.querySelector('#inspector [data-field="net"]').innerText === 'in its task net metal_part: Free Position');

  await dragTo(page, 'metal_part_2', 'welding_location', [-0.08, 0]);
  await waitFor(page, 'metal_part_2 beside it: Welding Position', () =>
    document.querySelector('#inspector [data-field="net"]').innerText === 'in its task net metal_part: Welding Position');
  assert(/metal_part_2/.test(await page.locator('#inspector').innerText()), 'the panel shows metal_part_2');
  await page.screenshot({ path: join(out, 'task-state-welding.png') });

  await waitTaskDone(page, 'Weld_Metal_Part');
  const composite = 'metal_part_1+metal_part_2';
  await waitFor(page, 'the composite', (c) => window.mrs.view.objects.has(c), composite);
  // The composite, pressed where it stands (a press and a release in place): the panel shows
  // it, in its net's states.
  await waitFor(page, 'the composite on screen', (c) => window.mrs.objectScreen(c), composite);
  const at = await page.evaluate((c) => window.mrs.objectScreen(c), composite);
  await page.mouse.click(at.x, at.y);
  await waitFor(page, 'the composite in the Selected panel', (c) =>
    document.querySelector('#inspector strong')?.innerText === c, composite);
  await waitFor(page, 'the composite\'s state in its net', () =>
    /^in its task net metal_part: (Welding Position|Metal_Part In Motion|Free Position)$/.test(document.querySelector('#inspector [data-field="net"]').innerText));
  // Welded parts are no longer traced.
  const gone = await page.evaluate(() => ['metal_part_1', 'metal_part_2'].filter((p) => window.mrs.model.netStates.has(p)));
  assert(gone.length === 0, `the welded parts have no state of their own: ${gone}`);

  // A late page: told the states as they are (the welcome's object_states).
  const late = await page.context().browser().newPage();
  await late.goto(page.url());
  await waitFor(late, 'the late page\'s scene', () => window.mrs && window.mrs.model.robots.length > 0);
  const states = await late.evaluate(() => Object.fromEntries([...window.mrs.model.netStates].map(([k, v]) => [k, v.state])));
  const mine = await page.evaluate(() => Object.fromEntries([...window.mrs.model.netStates].map(([k, v]) => [k, v.state])));
  assert(JSON.stringify(states) === JSON.stringify(mine), `the late page knows the same states: ${JSON.stringify(states)} and ${JSON.stringify(mine)}`);
  await late.close();
}, { viewport: { width: 1280, height: 800 } });
