// The case study with robot_3 (the only welder) out at the start: the weld cannot be planned and
// a request opens. Its headline is one plain sentence and what to do, its details folded; it is
// in the log once; a small marker stands at robot_3 and a click on it looks at robot_3. The test
// clicks "robot_3 available" with the mouse, and the weld happens.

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
    await waitFor(page, 'a request in the requests panel', () => document.querySelector('#requests .request'));
    const request = await page.evaluate(() => {
      const r = [...window.mrs.model.requests.values()][0];
      return { kind: r.kind, constraint: r.constraint, objects: r.objects, accepts: r.accepts, message: r.message };
    });
    assert(request.kind === 'needs_user', `the request is needs_user: ${JSON.stringify(request)}`);
    assert(request.objects.includes('robot_3'), `the request names robot_3: ${JSON.stringify(request)}`);

    // Its headline, in plain words: what happened and what the operator can do.
    const card = page.locator('#requests .request');
    const headline = await card.locator('.headline').innerText();
    assert(headline === '1. robot_3 is out of service. Mark it available, or cancel the task.',
      `the headline is plain words: '${headline}'`);
    // The session's wording is folded below it, not shown until asked for.
    assert(!(await card.locator('.message').isVisible()), 'the solver\'s wording is folded');
    await card.getByText('details').click();
    assert(/IsAgentAvailable/.test(await card.locator('.message').innerText()), 'unfolded, the details name the constraint');
    // Written once in the log, in the headline's words, and nothing of it elsewhere.
    const log = await page.evaluate(() => window.mrs.model.log.map((l) => l.text));
    assert(log.filter((l) => l.includes('out of service')).length === 1 && !log.some((l) => l.includes('finds no value')),
      `the request is in the log once, as its headline:\n  ${log.join('\n  ')}`);
    // Nothing large covers the cell: no bubble; a small marker at robot_3, which a click looks at.
    assert(await page.locator('#bubbles, .bubble').count() === 0, 'no bubble in the view');
    const marker = page.locator('#markers .marker[data-object="robot_3"]');
    const box = await marker.boundingBox();
    assert(box && box.width < 60 && box.height < 30, `the marker is small: ${JSON.stringify(box)}`);
    const tool = await page.evaluate(() => window.mrs.view.anchorOf('robot_3'));
    const markerAt = await page.evaluate((p) => window.mrs.screenOf(p), tool);
    assert(Math.abs(box.x + box.width / 2 - markerAt.x) < 2 && Math.abs(box.y + box.height - markerAt.y) < 2,
      `the marker stands at robot_3: ${JSON.stringify(box)} for ${JSON.stringify(markerAt)}`);
    await page.screenshot({ path: join(out, 'robot_3-request.png') });
    await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
    await waitFor(page, 'the view to look at robot_3', (p) => {
      const t = window.mrs.view.controls.target;
      return Math.hypot(t.x - p[0], t.y - p[1], t.z - p[2]) < 1e-6;
    }, tool, 5000);
    const centred = await page.evaluate(() => {
      const r = window.mrs.view.renderer.domElement.getBoundingClientRect();
      const s = window.mrs.screenOf(window.mrs.view.anchorOf('robot_3'));
      return { dx: s.x - (r.left + r.width / 2), dy: s.y - (r.top + r.height / 2) };
    });
    assert(Math.abs(centred.dx) < 2 && Math.abs(centred.dy) < 2, `robot_3 is in the middle of the view: ${JSON.stringify(centred)}`);
    await page.screenshot({ path: join(out, 'robot_3-focused.png') });

    // "robot_3 available", clicked with the mouse.
    await card.locator('button[data-answer="robot_available"][data-robot="robot_3"]').click();
    await waitFor(page, 'the request to close', () => window.mrs.model.requests.size === 0);
    await waitFor(page, 'robot_3 to be drawn available', () => window.mrs.view.robots.get('robot_3').available);
    await waitTaskDone(page, 'Weld_Metal_Part');
    await waitFor(page, 'the composite', () => window.mrs.view.objects.has('metal_part_1+metal_part_2'));
    await page.screenshot({ path: join(out, 'robot_3-welded.png') });
  });
} finally {
  rmSync(dir, { recursive: true, force: true });
}
