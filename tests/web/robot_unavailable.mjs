// The case study with robot_3 (the only welder) out at the start: the weld cannot be planned,
// the request appears in the view at the welding location, the test clicks its
// "robot_3 available" button with the mouse, and the weld happens.

import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import {
  args, assert, dragTo, launch, playwright, scenarioVariant, startServe, stopServe, waitFor,
} from './lib.mjs';

const a = args();
const pw = await playwright();
const dir = mkdtempSync(join(tmpdir(), 'mrs-browser-'));
const scenario = scenarioVariant(dir, 'robot_3_out.yaml', (text) => {
  const edited = text.replace('  - id: robot_3\n', '  - id: robot_3\n    available: false\n');
  if (edited === text) throw new Error('the case study has no robot_3 to take out');
  return edited;
});
const serve = startServe(a.mrs, scenario, ['--speed', '2']);
let browser;
try {
  const url = await serve.url;
  browser = await launch(pw);
  const page = await browser.newPage({ viewport: { width: 1280, height: 760 } });
  await page.goto(url);
  await waitFor(page, 'the scene', () => window.mrs && window.mrs.model.robots.length === 3 && window.mrs.model.counts.state > 0);
  assert(await page.evaluate(() => !window.mrs.view.robots.get('robot_3').available), 'robot_3 is drawn as unavailable');

  await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
  await dragTo(page, 'metal_part_2', 'welding_location', [-0.08, 0]);
  await waitFor(page, 'a request', () => document.querySelector('#bubbles .bubble'));
  const request = await page.evaluate(() => {
    const r = [...window.mrs.model.requests.values()][0];
    return { kind: r.kind, constraint: r.constraint, objects: r.objects, accepts: r.accepts };
  });
  assert(request.kind === 'needs_user', `the request is needs_user: ${JSON.stringify(request)}`);
  assert(request.objects.includes('robot_3'), `the request names robot_3: ${JSON.stringify(request)}`);

  // The request is shown at the welding location, where the parts' wireframes are.
  const bubble = await page.locator('#bubbles .bubble').boundingBox();
  const spot = await page.evaluate(() => window.mrs.locationScreen('welding_location'));
  const dx = bubble.x + bubble.width / 2 - spot.x;
  const below = spot.y - (bubble.y + bubble.height);
  assert(Math.abs(dx) < 120 && below > -40 && below < 200,
    `the request's bubble is at the welding location: bubble ${JSON.stringify(bubble)}, location ${JSON.stringify(spot)}`);
  await page.screenshot({ path: join(a.out, 'robot_3-request.png') });

  // "robot_3 available", clicked with the mouse.
  const button = page.locator('#bubbles .bubble button[data-answer="robot_available"][data-robot="robot_3"]');
  await button.click();
  await waitFor(page, 'the request to close', () => window.mrs.model.requests.size === 0);
  await waitFor(page, 'robot_3 to be drawn available', () => window.mrs.view.robots.get('robot_3').available);
  await waitFor(page, 'the weld to be done', () => [...window.mrs.model.tasks.values()].some((t) => t.action === 'Weld_Metal_Part' && t.state === 'done'), undefined, 90000);
  await waitFor(page, 'the composite', () => window.mrs.view.objects.has('metal_part_1+metal_part_2'));
  await page.screenshot({ path: join(a.out, 'robot_3-welded.png') });
  await browser.close();
  browser = null;
  const end = await stopServe(serve);
  assert(end.code === 0, `mrs serve exits 0 after Ctrl-C, not ${end.code}:\n${end.err.slice(-2000)}`);
  console.log(`PASS: the request answered in the browser; screenshots in ${a.out}`);
} catch (e) {
  console.error(`FAIL: ${e.message}`);
  if (browser) await browser.close();
  serve.proc.kill('SIGKILL');
  console.error(serve.stderr().slice(-3000));
  process.exitCode = 1;
} finally {
  rmSync(dir, { recursive: true, force: true });
}
