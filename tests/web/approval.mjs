// Approval mode in the browser (`mrs serve --approve`): the weld's plan waits for the operator
// with its ranked alternatives shown at the parts; the test approves the best one with the
// mouse and the weld happens.

import { join } from 'node:path';
import {
  SOURCE, args, assert, dragTo, launch, playwright, startServe, stopServe, waitFor,
} from './lib.mjs';

const a = args();
const pw = await playwright();
const serve = startServe(a.mrs, join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'),
  ['--speed', '4', '--approve']);
let browser;
try {
  const url = await serve.url;
  browser = await launch(pw);
  const page = await browser.newPage({ viewport: { width: 1280, height: 760 } });
  await page.goto(url);
  await waitFor(page, 'the scene', () => window.mrs && window.mrs.model.robots.length === 3 && window.mrs.model.counts.state > 0);
  await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
  await dragTo(page, 'metal_part_2', 'welding_location', [-0.08, 0]);
  await waitFor(page, 'the approval request', () => document.querySelector('#bubbles .bubble[data-kind="approval"]'));
  const proposals = await page.evaluate(() => [...window.mrs.model.requests.values()][0].proposals);
  assert(proposals.length >= 2, `the plan comes with its alternatives: ${JSON.stringify(proposals)}`);
  assert(proposals[0].rank === 1 && proposals[0].makespan_s <= proposals[1].makespan_s,
    `ranked by makespan: ${JSON.stringify(proposals)}`);
  const shown = await page.locator('#bubbles .bubble .proposal').count();
  assert(shown === proposals.length, `every proposal is shown: ${shown} of ${proposals.length}`);
  await page.screenshot({ path: join(a.out, 'approval-request.png') });
  await page.locator('#bubbles .bubble button[data-answer="approve"][data-rank="1"]').click();
  await waitFor(page, 'the weld to be done', () => [...window.mrs.model.tasks.values()].some((t) => t.action === 'Weld_Metal_Part' && t.state === 'done'), undefined, 90000);
  const plan = await page.evaluate(() => window.mrs.model.plans.get(1).origin);
  assert(plan === 'approved 1', `the plan executed is the one approved: ${plan}`);
  await browser.close();
  browser = null;
  const end = await stopServe(serve);
  assert(end.code === 0, `mrs serve exits 0 after Ctrl-C, not ${end.code}:\n${end.err.slice(-2000)}`);
  console.log(`PASS: a plan approved in the browser; screenshots in ${a.out}`);
} catch (e) {
  console.error(`FAIL: ${e.message}`);
  if (browser) await browser.close();
  serve.proc.kill('SIGKILL');
  console.error(serve.stderr().slice(-3000));
  process.exit(1);
}
