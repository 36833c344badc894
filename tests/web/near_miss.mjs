// A near miss corrected in the browser: metal_part_2's wireframe dropped 6 cm from the pose
// where its welding spot meets metal_part_1's, beyond the page's snapping distance (4 cm; a drop
// 2.5 cm off snaps: snap.mjs), so it stays where it was dropped. The weld cannot be planned and a
// request opens;
// the operator drags metal_part_2 again to the aligned pose (a correction of the weld's task,
// not a task of its own), clicks Retry, and the weld runs; the composite is dragged to the
// pallet and ends there. Ctrl-C: exit 0, and the report accounts for every task and event.

import { join } from 'node:path';
import { readFileSync } from 'node:fs';
import { SOURCE, args, assert, browserTest, dragTo, waitFor, waitOnPallet, waitTaskDone } from './lib.mjs';

const report = join(args().out, 'near-miss-report.json');
const composite = 'metal_part_1+metal_part_2';
await browserTest('a near miss corrected by a drag, then Retry',
  join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '2', '--report', report],
  async (page, out) => {
  await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
  // 6 cm short of the aligned pose (-0.08): no snapping.
  let snapped = null;
  await dragTo(page, 'metal_part_2', 'welding_location', [-0.14, 0], async (p) => {
    snapped = await p.evaluate(() => (document.querySelector('#snap').hidden ? null : document.querySelector('#snap').innerText));
  });
  assert(snapped === null, `a drop 6 cm off does not snap: ${snapped}`);
  const dropped = await page.evaluate(() => window.mrs.view.objectCentre('metal_part_2', 'wire'));
  const at = await page.evaluate(() => window.mrs.view.objectCentre('metal_part_1', 'wire'));
  assert(Math.abs(at[0] - 0.16 - dropped[0] - 0.06) < 0.01, `metal_part_2 stays about 6 cm off: ${dropped} beside ${at}`);
  await waitFor(page, 'a request', () => document.querySelector('#requests .request'));
  const request = await page.evaluate(() => {
    const r = [...window.mrs.model.requests.values()][0];
    return { id: r.id, kind: r.kind, message: r.message, accepts: r.accepts, objects: r.objects };
  });
  assert(request.accepts.includes('retry'), `the request accepts retry: ${JSON.stringify(request)}`);
  assert(/do not meet/.test(request.message), `the request says the welding spots do not meet: ${JSON.stringify(request)}`);
  // Its headline: the pattern's words for the operator, then what to do; in the log once.
  const headline = await page.locator('#requests .request .headline').innerText();
  const words = 'The welding spots of metal_part_1 and metal_part_2 do not meet; place the wireframes so that they touch. Then press Retry, or cancel the task.';
  assert(headline === `${request.id}. ${words}`, `the request's headline: '${headline}'`);
  const logged = await page.evaluate((m) => window.mrs.model.log.filter((l) => l.text.includes(m)).length, words);
  assert(logged === 1, `the request is logged once, not ${logged} times`);
  // Each line has the wall-clock time of day beside the simulated time.
  const first = await page.evaluate(() => document.querySelector('#log .log-line').textContent);
  assert(/^\d\d:\d\d:\d\d t=\d+\.\ds /.test(first), `a log line reads 'HH:MM:SS t=S.Ss ...': ${first}`);
  await page.screenshot({ path: join(out, 'near-miss-request.png') });

  // The correction: metal_part_2 to the aligned pose. No new task: it is the weld's.
  await dragTo(page, 'metal_part_2', 'welding_location', [-0.08, 0]);
  // Pressing the centre of metal_part_2, which stands now on the welding location where the
  // obstacle's wireframe is too, takes metal_part_2 (a press and a release in place: one more
  // correction of the weld's task).
  const aim = await page.evaluate(() => {
    const v = window.mrs.view;
    const s = window.mrs.objectScreen('metal_part_2');
    const r = v.renderer.domElement.getBoundingClientRect();
    const ray = new v.raycaster.ray.constructor();
    v.raycaster.setFromCamera({ x: ((s.x - r.left) / r.width) * 2 - 1, y: -((s.y - r.top) / r.height) * 2 + 1 }, v.camera);
    ray.copy(v.raycaster.ray);
    const meets = (id) => v.raycaster.intersectObject(v.objects.get(id).pick, false).length > 0;
    return { s, obstacle: meets('obstacle'), part: meets('metal_part_2') };
  });
  assert(aim.obstacle && aim.part, `the press at metal_part_2's centre meets the obstacle's wireframe too: ${JSON.stringify(aim)}`);
  await page.mouse.move(aim.s.x, aim.s.y);
  const hovered = await page.evaluate(() => window.mrs.view.hovered);
  assert(hovered === 'metal_part_2', `the pointer at metal_part_2's centre highlights metal_part_2, not ${hovered}`);
  // Both are under the pointer: the page says so, and Tab chooses the other, then back.
  const picks = page.locator('#picks');
  assert(await picks.isVisible() && /Here: metal_part_2, obstacle\./.test(await picks.innerText()) &&
    await picks.locator('strong').innerText() === 'metal_part_2', `the overlap is named: ${await picks.innerText()}`);
  await page.keyboard.press('Tab');
  const other = await page.evaluate(() => window.mrs.view.hovered);
  assert(other === 'obstacle' && await picks.locator('strong').innerText() === 'obstacle', `Tab chooses the obstacle: ${other}`);
  await page.keyboard.press('Tab');
  assert(await page.evaluate(() => window.mrs.view.hovered) === 'metal_part_2', 'Tab again: metal_part_2');
  await page.mouse.down();
  const taken = await page.evaluate(() => window.mrs.view.drag?.id ?? null);
  await page.mouse.up();
  assert(taken === 'metal_part_2', `the press takes metal_part_2, not ${taken}`);
  await waitFor(page, 'the release of the part pressed', () =>
    window.mrs.model.log.filter((l) => l.text.endsWith('releases metal_part_2')).length >= 3);

  const rejected = await page.evaluate(() => window.mrs.model.log.filter((l) => l.kind === 'rejected').map((l) => l.text));
  assert(rejected.length === 0, `the press took metal_part_2, not the obstacle: ${rejected}`);
  await waitFor(page, 'the drag to be merged into the weld\'s task',
    () => [...window.mrs.model.tasks.values()].some((t) => t.state === 'merged'));
  const tasks = await page.evaluate(() => [...window.mrs.model.tasks.values()]
    .map((t) => ({ action: t.action, state: t.state, objects: t.objects })));
  assert(!tasks.some((t) => t.action !== 'Weld_Metal_Part' && t.state !== 'merged'),
    `the drag is no task of its own: ${JSON.stringify(tasks)}`);
  assert(await page.evaluate(() => window.mrs.model.requests.size) === 1, 'the request is still open');

  await page.locator('#requests .request button[data-answer="retry"]').click();
  await waitFor(page, 'the request to close', () => window.mrs.model.requests.size === 0);
  await waitTaskDone(page, 'Weld_Metal_Part');
  await waitFor(page, 'the composite', (id) => window.mrs.view.objects.has(id) && !window.mrs.view.objects.has('metal_part_1'), composite);
  await page.screenshot({ path: join(out, 'near-miss-welded.png') });

  await dragTo(page, composite, 'pallet_top');
  await waitTaskDone(page, 'Move_Metal_Part');
  await waitOnPallet(page, composite);
  await page.screenshot({ path: join(out, 'near-miss-on-pallet.png') });
  return () => {
    const r = JSON.parse(readFileSync(report, 'utf8'));
    const b = r.balance;
    const final = r.execution.objects[composite];
    assert(final && final.state === 'on pallet_top', `the report has the composite on the pallet: ${JSON.stringify(final)}`);
    assert(b.tasks_done === 2 && b.tasks_failed === 0 && b.tasks_merged === 2,
      `two tasks done, none failed, the correction and the press in place merged: ${JSON.stringify(b)}`);
    assert(b.tasks_unaccounted === 0 && b.events_unaccounted === 0 && b.requests_open === 0,
      `nothing unaccounted, no request open: ${JSON.stringify(b)}`);
  };
});
