// A page opened without the token watches only: it says so at once and for as long as it is
// open, and a press-and-drag on a part's wireframe selects nothing, moves nothing, sends
// nothing, and says why, while the operator's page (with the token) sees no event.

import { join } from 'node:path';
import { SOURCE, assert, browserTest, waitFor } from './lib.mjs';

await browserTest('a watching page refuses a drag, visibly', join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'),
  ['--speed', '2'], async (page, out) => {
  assert(await page.locator('#watching').isHidden(), 'the page with the token shows no watch-only notice');
  const url = new URL(page.url());
  url.searchParams.delete('token');
  const watcher = await page.context().browser().newPage({ viewport: { width: 1280, height: 760 } });
  watcher.on('pageerror', (e) => { throw new Error(`the watching page threw: ${e.message}`); });
  await watcher.goto(url.toString());
  await waitFor(watcher, 'the watcher\'s scene',
    () => window.mrs && window.mrs.model.robots.length > 0 && window.mrs.model.counts.applied > 0);
  await watcher.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const notice = watcher.locator('#watching');
  assert(await notice.isVisible(), 'the watching page shows its notice');
  assert(/watches only/.test(await notice.innerText()), `the notice says the page watches only: ${await notice.innerText()}`);

  // Press on metal_part_2's wireframe and drag it towards the welding location.
  const before = await watcher.evaluate(() => window.mrs.view.objectCentre('metal_part_2', 'wire'));
  const from = await watcher.evaluate(() => window.mrs.objectScreen('metal_part_2'));
  const to = await watcher.evaluate(() => window.mrs.locationScreen('welding_location'));
  await watcher.mouse.move(from.x, from.y);
  const cursor = await watcher.evaluate(() => window.mrs.view.renderer.domElement.style.cursor);
  assert(cursor === 'not-allowed', `over a part the watching page's cursor says no: '${cursor}'`);
  await watcher.mouse.down();
  for (let i = 1; i <= 8; ++i) {
    await watcher.mouse.move(from.x + (to.x - from.x) * i / 8, from.y + (to.y - from.y) * i / 8);
    await watcher.waitForTimeout(30);
  }
  await watcher.mouse.up();
  assert(/metal_part_2 was not moved/.test(await notice.innerText()),
    `the notice says the press was refused: ${await notice.innerText()}`);
  await watcher.screenshot({ path: join(out, 'watcher-refused.png') });
  const after = await watcher.evaluate(() => ({
    wire: window.mrs.view.objectCentre('metal_part_2', 'wire'),
    selected: window.mrs.view.selected ?? null,
  }));
  assert(after.selected === null, `nothing is selected on the watching page: ${after.selected}`);
  assert(after.wire.every((v, i) => Math.abs(v - before[i]) < 1e-9), `the wireframe did not move: ${before} -> ${after.wire}`);
  // The operator's page saw no event of it (a select would be logged there as the watcher's).
  await page.waitForTimeout(500);
  const events = await page.evaluate(() => window.mrs.model.log.filter((l) => l.kind === 'event').map((l) => l.text));
  assert(events.length === 0, `no operator event reached the session: ${events}`);
  await watcher.close();
});
