// What the browser tests share: starting `mrs serve` on a free loopback port, Debian's Chromium
// under playwright-core, real mouse drags in the 3-D view, and bounded waits.
//
// Run by ctest (label `browser`): node tests/web/<test>.mjs --mrs BUILD/bin/mrs --out DIR.
// Exits 77 (ctest: skipped) when Chromium or playwright-core is missing, unless
// MRS_REQUIRE_BROWSER=1 (make test sets it: its install step puts both there).

import { spawn } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const SOURCE = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const WEB = join(SOURCE, 'serve', 'web');
const CHROMIUM = process.env.MRS_CHROMIUM || '/usr/bin/chromium';

export function args() {
  const a = { mrs: join(SOURCE, 'build', 'release', 'bin', 'mrs'), out: join(SOURCE, 'build', 'web-test') };
  for (let i = 2; i < process.argv.length; i += 2) a[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
  mkdirSync(a.out, { recursive: true });
  return a;
}

export function skipOrFail(why) {
  if (process.env.MRS_REQUIRE_BROWSER === '1') {
    console.error(`FAIL: ${why}`);
    process.exit(1);
  }
  console.log(`SKIP: ${why} (run scripts/install-deps and scripts/install-web, or make test)`);
  process.exit(77);
}

export async function playwright() {
  if (!existsSync(CHROMIUM)) skipOrFail(`no Chromium at ${CHROMIUM}`);
  const entry = join(WEB, 'node_modules', 'playwright-core', 'index.mjs');
  if (!existsSync(entry)) skipOrFail(`playwright-core is not installed under ${join(WEB, 'node_modules')}`);
  return import(entry);
}

/// A failure that says what was being waited for, and stops the test.
export function fail(message) {
  throw new Error(message);
}

export async function waitFor(page, what, fn, arg, timeoutMs = 60000) {
  try {
    return await page.waitForFunction(fn, arg, { timeout: timeoutMs, polling: 100 });
  } catch (e) {
    const log = await page.evaluate(() => window.mrs ? window.mrs.model.log.slice(-15).map((l) => l.text) : []);
    fail(`timed out waiting for ${what}; the page's last events:\n  ${log.join('\n  ')}`);
  }
}

/// A scenario file for a test: the case study with `edit` applied to its text, written into
/// `dir` with the paths it names made absolute.
export function scenarioVariant(dir, name, edit) {
  const base = join(SOURCE, 'config', 'scenarios');
  let text = readFileSync(join(base, 'weld_cell.yaml'), 'utf8');
  text = text.replaceAll('../robots/', resolve(base, '../robots') + '/')
    .replace('task_nets: [../nets/', `task_nets: [${resolve(base, '../nets')}/`)
    .replace('patterns: ../patterns', `patterns: ${resolve(base, '../patterns')}`);
  text = edit(text);
  const path = join(dir, name);
  writeFileSync(path, text);
  return path;
}

/// Starts `mrs serve` on a free loopback port; resolves once it prints its address.
export function startServe(mrs, scenario, extra = []) {
  const token = 'browser-test-' + process.pid;
  const argv = ['serve', scenario, '--listen', '127.0.0.1:0', '--token', token, ...extra];
  const proc = spawn(mrs, argv, { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  let err = '';
  const exited = new Promise((res) => proc.on('exit', (code, signal) => res({ code, signal, out, err })));
  const url = new Promise((res, rej) => {
    const timer = setTimeout(() => rej(new Error(`mrs serve printed no address in 60 s:\n${out}\n${err}`)), 60000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:\d+\/\?token=\S+/);
      if (m) {
        clearTimeout(timer);
        res(m[0]);
      }
    });
    proc.stderr.on('data', (d) => { err += d; });
    proc.on('exit', (code) => rej(new Error(`mrs serve exited (${code}) before printing its address:\n${out}\n${err}`)));
  });
  return { proc, url, exited, token, stdout: () => out, stderr: () => err };
}

export async function launch(pw) {
  return pw.chromium.launch({
    executablePath: CHROMIUM,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--no-first-run'],
  });
}

/// Drags an object's wireframe with the mouse: press on it, move in steps, let go at `to`
/// (screen coordinates). `beforeUp(page)`, if given, runs while the button is still down at `to`.
export async function dragObject(page, object, to, beforeUp = null) {
  const from = await page.evaluate((id) => window.mrs.objectScreen(id), object);
  if (!from) fail(`${object} is not on screen`);
  const released = (id) => window.mrs.model.log.filter((l) => l.text.endsWith(`releases ${id}`)).length;
  const before = await page.evaluate(released, object);
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  for (let i = 1; i <= 12; ++i) {
    await page.mouse.move(from.x + (to.x - from.x) * i / 12, from.y + (to.y - from.y) * i / 12);
    await page.waitForTimeout(40);
  }
  if (beforeUp) await beforeUp(page);
  await page.mouse.up();
  // This drag's release, not an earlier one of the same object.
  await waitFor(page, `the page to take the drag of ${object} (its release)`,
    ([id, n]) => window.mrs.model.log.filter((l) => l.text.endsWith(`releases ${id}`)).length > n, [object, before], 30000);
}

/// Keeps, in the page's `window.__drags[object]`, the position of the last drag event the
/// session sent for each object: where the session put the wireframe.
export async function recordDrags(page) {
  await page.evaluate(() => {
    window.__drags = {};
    window.mrs.onMessage = (m) => { if (m.type === 'event' && m.kind === 'drag') window.__drags[m.object] = m.position; };
  });
}

/// Drags an object's wireframe so that it rests on a location's floor, its box centre `offset`
/// (x, y) from the location's centre: the pointer goes where that box centre will be.
export async function dragTo(page, object, location, offset = [0, 0], beforeUp = null) {
  const to = await page.evaluate(([id, l, o]) => {
    const half = window.mrs.view.objects.get(id).box.size_m[2] / 2;
    return window.mrs.locationScreen(l, [o[0], o[1], half]);
  }, [object, location, offset]);
  if (!to) fail(`location ${location} is not on screen`);
  await dragObject(page, object, to, beforeUp);
}

/// Starts keeping, in the page, the largest change of any joint of each robot from its values
/// now, sampled at 100 Hz; `jointTravel` reads it.
export async function recordJointTravel(page) {
  await page.evaluate(() => {
    const q0 = Object.fromEntries([...window.mrs.view.robots].map(([id, r]) => [id, r.q.slice()]));
    window.__travel = {};
    setInterval(() => {
      for (const [id, r] of window.mrs.view.robots) {
        const d = Math.max(...r.q.map((v, i) => Math.abs(v - q0[id][i])));
        window.__travel[id] = Math.max(window.__travel[id] || 0, d);
      }
    }, 10);
  });
}

export async function jointTravel(page) {
  return page.evaluate(() => window.__travel);
}

export async function joints(page) {
  return page.evaluate(() => Object.fromEntries([...window.mrs.view.robots].map(([id, r]) => [id, r.q])));
}

/// The labels shown in the view: their texts, the smallest font size (px), and how many pairs
/// overlap.
export async function labels(page) {
  return page.evaluate(() => {
    const shown = [...document.querySelectorAll('#labels .label')].filter((e) => !e.hidden);
    const boxes = shown.map((e) => e.getBoundingClientRect());
    let overlaps = 0;
    for (let i = 0; i < boxes.length; ++i) {
      for (let j = i + 1; j < boxes.length; ++j) {
        const a = boxes[i], b = boxes[j];
        if (a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom) overlaps += 1;
      }
    }
    return { texts: shown.map((e) => e.textContent), smallest: Math.min(...shown.map((e) => parseFloat(getComputedStyle(e).fontSize))), overlaps };
  });
}

export function assert(condition, message) {
  if (!condition) fail(message);
}

/// Ends the session as Ctrl-C does, and waits for it to exit (its report written).
export async function stopServe(serve, timeoutMs = 120000) {
  serve.proc.kill('SIGINT');
  const timer = setTimeout(() => serve.proc.kill('SIGKILL'), timeoutMs);
  const r = await serve.exited;
  clearTimeout(timer);
  return r;
}

/// Waits until `object`'s solid is on the case study's pallet (the robots have put it there).
export async function waitOnPallet(page, object) {
  await waitFor(page, `the solid of ${object} on the pallet`, (id) => {
    const c = window.mrs.view.objectCentre(id, 'solid');
    return c && Math.abs(c[0] - 0.2) < 0.2 && Math.abs(c[1] - 0.8) < 0.2;
  }, object);
}

/// Waits until the task of `action` is done.
export async function waitTaskDone(page, action, timeoutMs = 90000) {
  await waitFor(page, `${action} to be done`,
    (x) => [...window.mrs.model.tasks.values()].some((t) => t.action === x && t.state === 'done'),
    action, timeoutMs);
}

/// One browser test: `mrs serve SCENARIO EXTRA...`, Chromium on its page, `body(page)`, then
/// Ctrl-C and exit code 0. A failure prints what went wrong and the server's log, and exits 1.
/// `body` may return a function, run with the server's exit (for checks of its report).
/// `options.init`: a script run in the page before its own (page.addInitScript), e.g. a stand-in
/// for a browser API. `options.viewport`: the page's size (1280x760 unless given).
export async function browserTest(name, scenario, extra, body, options = {}) {
  const a = args();
  const pw = await playwright();
  const serve = startServe(a.mrs, scenario, extra);
  let browser;
  try {
    const url = await serve.url;
    browser = await launch(pw);
    const page = await browser.newPage({ viewport: options.viewport ?? { width: 1280, height: 760 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    if (options.init) await page.addInitScript(options.init);
    await page.goto(url);
    await waitFor(page, 'the scene',
      () => window.mrs && window.mrs.model.robots.length > 0 && window.mrs.model.counts.applied > 0);
    // Two frames drawn: the camera has taken its place, and what is on screen is where it is.
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const after = await body(page, a.out);
    assert(errors.length === 0, `the page threw: ${errors.join('; ')}`);
    await browser.close();
    browser = null;
    const end = await stopServe(serve);
    assert(end.code === 0, `mrs serve exits 0 after Ctrl-C, not ${end.code}:\n${end.err.slice(-2000)}`);
    if (after) await after(end);
    console.log(`PASS: ${name}; screenshots in ${a.out}`);
  } catch (e) {
    console.error(`FAIL: ${e.message}`);
    if (browser) await browser.close();
    serve.proc.kill('SIGKILL');
    console.error(serve.stderr().slice(-3000));
    process.exitCode = 1;
  }
}
