// bench_page: the page of `mrs serve` in headless Chromium, four pages at once (one operator's,
// three watchers'), on this machine's two cores with the session and the server:
//
//   page_display_lag_p50_ms, _p99_ms, _max_ms   how old the state each page draws is: from its
//                                   frame's arrival in the page to its drawing, measured in the
//                                   page (window.mrs.model.displayLagMs), over the four pages,
//                                   while the case study's weld runs paced to the wall clock
//                                   goal: at most 100 ms
//   page_frames_drawn_idle          frames the four pages draw in 2 s once the cell stands still
//                                   goal: 0
//   page_state_frames_per_s_min     state frames a second the slowest page receives meanwhile
//   page_frames_drawn_per_s_min     frames a second the slowest page draws meanwhile (WebGL in
//                                   software, SwiftShader, on the same two cores)
//
// Usage: node bench/bench_page.mjs [--mrs build/bin/mrs] [--out DIR]
// Needs Chromium and playwright-core (scripts/install-web), like the browser tests.

import { join } from 'node:path';
import {
  SOURCE, args, dragTo, launch, playwright, startServe, stopServe, waitFor, waitTaskDone,
} from '../tests/web/lib.mjs';

const a = args();
if (!process.argv.includes('--mrs')) a.mrs = join(SOURCE, 'build', 'bin', 'mrs');
const pw = await playwright();
const serve = startServe(a.mrs, join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '1']);
const result = (name, value, unit) => console.log(`RESULT ${name} ${Number(value.toPrecision(4))} ${unit}`);
let browser;
try {
  const url = await serve.url;
  browser = await launch(pw);
  const watchUrl = url.replace(/\?token=\S+/, '');
  const pages = [];
  for (let i = 0; i < 4; ++i) {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    await page.goto(i === 0 ? url : watchUrl);
    await waitFor(page, 'the scene', () => window.mrs && window.mrs.model.robots.length > 0 && window.mrs.model.counts.applied > 0);
    pages.push(page);
  }
  const [op] = pages;
  await op.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await dragTo(op, 'metal_part_1', 'welding_location', [0.08, 0]);
  await waitFor(op, 'the release of metal_part_1', () => window.mrs.model.log.some((l) => l.text.endsWith('releases metal_part_1')));
  // From here to the weld's end: the lag each page's drawn states have, and the frames it got.
  const mark = () => Promise.all(pages.map((p) => p.evaluate(() => ({
    lags: window.mrs.model.displayLagMs.length, states: window.mrs.model.counts.state,
    drawn: window.mrs.view.framesDrawn, t: performance.now(),
  }))));
  await dragTo(op, 'metal_part_2', 'welding_location', [-0.08, 0]);
  const before = await mark();
  await waitTaskDone(op, 'Weld_Metal_Part', 120000);
  const after = await mark();
  const lags = [];
  let slowest = Infinity, fewestDrawn = Infinity;
  for (let i = 0; i < pages.length; ++i) {
    const l = await pages[i].evaluate((from) => window.mrs.model.displayLagMs.slice(from), before[i].lags);
    lags.push(...l);
    const seconds = (after[i].t - before[i].t) / 1000;
    slowest = Math.min(slowest, (after[i].states - before[i].states) / seconds);
    fewestDrawn = Math.min(fewestDrawn, (after[i].drawn - before[i].drawn) / seconds);
  }
  lags.sort((x, y) => x - y);
  const at = (q) => lags[Math.min(lags.length - 1, Math.ceil(q * lags.length) - 1)];
  result('page_display_lag_p50_ms', at(0.5), 'ms');
  result('page_display_lag_p99_ms', at(0.99), 'ms');
  result('page_display_lag_max_ms', lags[lags.length - 1], 'ms');
  result('page_display_lag_samples', lags.length, 'count');
  result('page_state_frames_per_s_min', slowest, 'Hz');
  result('page_frames_drawn_per_s_min', fewestDrawn, 'Hz');
  // The cell stands still once the robots are back home: then no page draws.
  await waitFor(op, 'the robots at rest', () => ![...window.mrs.model.tasks.values()].some((t) => t.state === 'executing'), null, 60000);
  await op.waitForTimeout(3000);
  const drawn = await Promise.all(pages.map((p) => p.evaluate(() => new Promise((resolve) => {
    const d0 = window.mrs.view.framesDrawn;
    setTimeout(() => resolve(window.mrs.view.framesDrawn - d0), 2000);
  }))));
  result('page_frames_drawn_idle', drawn.reduce((x, y) => x + y, 0), 'count');
  await browser.close();
  browser = null;
  await stopServe(serve);
} catch (e) {
  console.error(`bench_page: ${e.message}`);
  if (browser) await browser.close();
  serve.proc.kill('SIGKILL');
  process.exitCode = 1;
}
