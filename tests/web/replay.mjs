// `mrs replay` of a recorded case study in the browser (docs/ros2.md, "Recording and replay"):
// `mrs run --record` runs the shipped case study (its script: both parts welded, the composite
// to the pallet), `mrs replay` plays the bag into the page of `mrs serve` at --speed 10, and the
// page shows what the session ended with: both tasks done, the weld's 34 of 34 steps done, the
// composite on the pallet where the run's report puts it; watch-only. A page that opens after the
// end shows the same. Screenshots go to --out.

import { spawn, spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { args, assert, fail, launch, playwright, stopServe, waitFor, waitOnPallet } from './lib.mjs';

const a = args();
const pw = await playwright();
const tmp = mkdtempSync(join(tmpdir(), 'mrs-replay-'));
const bag = join(tmp, 'case_study');
const reportFile = join(tmp, 'report.json');
const composite = 'metal_part_1+metal_part_2';

function startReplay() {
  const proc = spawn(a.mrs, ['replay', bag, '--listen', '127.0.0.1:0', '--speed', '10'], { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  let err = '';
  const exited = new Promise((res) => proc.on('exit', (code, signal) => res({ code, signal, out, err })));
  const url = new Promise((res, rej) => {
    const timer = setTimeout(() => rej(new Error(`mrs replay printed no address in 60 s:\n${out}\n${err}`)), 60000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:\d+\//);
      if (m) {
        clearTimeout(timer);
        res(m[0]);
      }
    });
    proc.stderr.on('data', (d) => { err += d; });
    proc.on('exit', (code) => rej(new Error(`mrs replay exited (${code}) before printing its address:\n${out}\n${err}`)));
  });
  return { proc, url, exited, stderr: () => err };
}

/// What the page shows of the session: the tasks, the weld's steps, the objects and where the
/// composite's solid is.
async function shown(page) {
  return page.evaluate((id) => {
    const tasks = [...window.mrs.model.tasks.values()];
    const weld = tasks.find((t) => t.action === 'Weld_Metal_Part');
    const steps = [...window.mrs.model.steps.values()].filter((s) => weld && s.task === weld.task);
    return {
      tasks: tasks.map((t) => `${t.action}:${t.state}`).sort(),
      weldSteps: steps.length,
      weldStepsOk: steps.filter((s) => s.ok).length,
      objects: [...window.mrs.view.objects.keys()].sort(),
      solid: window.mrs.view.objectCentre(id, 'solid'),
      canAct: window.mrs.model.canAct,
    };
  }, composite);
}

function expectFinal(s, want, who) {
  assert(JSON.stringify(s.tasks) === JSON.stringify(['Move_Metal_Part:done', 'Weld_Metal_Part:done']), `${who}: both tasks done: ${s.tasks}`);
  assert(s.weldSteps === 34 && s.weldStepsOk === 34, `${who}: the weld's 34 of 34 steps done: ${s.weldStepsOk} of ${s.weldSteps}`);
  assert(JSON.stringify(s.objects) === JSON.stringify([composite, 'obstacle', 'pallet']), `${who}: the objects: ${s.objects}`);
  assert(s.solid && s.solid.every((v, i) => Math.abs(v - want[i]) < 1e-6),
    `${who}: the composite where the run's report has it (${want}): ${s.solid}`);
  assert(!s.canAct, `${who}: a replay's page only watches`);
}

let replay = null;
let browser = null;
try {
  const rec = spawnSync(a.mrs, ['run', '-q', '--record', bag, '--report', reportFile], { encoding: 'utf8', timeout: 120000 });
  if (rec.status !== 0) fail(`mrs run --record exited ${rec.status}:\n${rec.stdout}\n${rec.stderr}`);
  const want = JSON.parse(readFileSync(reportFile, 'utf8')).execution.objects[composite].solid;

  replay = startReplay();
  const url = await replay.url;
  browser = await launch(pw);
  const page = await browser.newPage({ viewport: { width: 1280, height: 760 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url);
  await waitFor(page, 'the scene', () => window.mrs && window.mrs.model.robots.length > 0 && window.mrs.model.counts.applied > 0);
  await page.screenshot({ path: join(a.out, 'replay-1-start.png') });
  // The recording plays: the robots weld, then carry the composite to the pallet.
  await waitFor(page, 'the replayed session to end', () => window.mrs.model.ended !== null);
  await waitOnPallet(page, composite);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  expectFinal(await shown(page), want, 'the page');
  assert(await page.locator('#log').innerText().then((t) => t.includes('the session ended: exit code 0')), 'the log says the session ended');
  await page.screenshot({ path: join(a.out, 'replay-2-end.png') });

  // A page that opens after the end: the history, the scene and the last state frame.
  const late = await browser.newPage({ viewport: { width: 1280, height: 760 } });
  late.on('pageerror', (e) => errors.push(e.message));
  await late.goto(url);
  await waitFor(late, 'the late page\'s scene and history',
    () => window.mrs && window.mrs.model.counts.applied > 0 && window.mrs.model.ended !== null);
  await waitOnPallet(late, composite);
  expectFinal(await shown(late), want, 'a late page');
  await late.screenshot({ path: join(a.out, 'replay-3-late.png') });
  assert(errors.length === 0, `the page threw: ${errors.join('; ')}`);
  await browser.close();
  browser = null;
  const end = await stopServe(replay);
  replay = null;
  assert(end.code === 0, `mrs replay exits 0 after Ctrl-C, not ${end.code}:\n${end.err.slice(-2000)}`);
  console.log(`PASS: mrs replay of a recorded case study; screenshots in ${a.out}`);
} catch (e) {
  console.error(`FAIL: ${e.message}`);
  if (browser) await browser.close();
  if (replay) {
    replay.proc.kill('SIGKILL');
    console.error(replay.stderr().slice(-3000));
  }
  process.exitCode = 1;
} finally {
  rmSync(tmp, { recursive: true, force: true });
}
