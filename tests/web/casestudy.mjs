// The case study in the browser (thesis chapter 5, figure 5-6), as an operator does it: the page
// of `mrs serve` in Debian's Chromium, driven by playwright-core with real mouse events. Drag
// metal_part_1 and then metal_part_2 onto the welding location; Weld_Metal_Part appears with
// the plan tree of figure 5-6; the robots' joints move; the composite appears, is dragged to the
// pallet and ends there. A screenshot of each stage goes to --out.

import { join } from 'node:path';
import { readFileSync } from 'node:fs';
import {
  SOURCE, args, assert, browserTest, dragTo, jointTravel, joints, labels, recordJointTravel, waitFor,
  waitOnPallet, waitTaskDone,
} from './lib.mjs';

const report = join(args().out, 'casestudy-report.json');
await browserTest('the case study in the browser',
  join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '2', '--report', report],
  async (page, out) => {
  // The scene: the scenario's three robots and its objects, drawn.
  const scene = await page.evaluate(() => ({
    robots: [...window.mrs.view.robots.keys()].sort(),
    capsules: [...window.mrs.view.robots.values()].map((r) => r.capsules.length),
    objects: [...window.mrs.view.objects.keys()].sort(),
    canAct: window.mrs.model.canAct,
  }));
  assert(JSON.stringify(scene.robots) === JSON.stringify(['robot_1', 'robot_2', 'robot_3']), `robots: ${scene.robots}`);
  assert(scene.capsules.every((n) => n >= 3), `every arm has its links drawn: ${scene.capsules}`);
  assert(JSON.stringify(scene.objects) === JSON.stringify(['metal_part_1', 'metal_part_2', 'obstacle', 'pallet']), `objects: ${scene.objects}`);
  assert(scene.canAct, 'the page with the token may act');
  // Labels: readable (at least 12 px) and none over another; the robots' all shown.
  const shown = await labels(page);
  assert(shown.smallest >= 12 && shown.overlaps === 0 && ['robot_1', 'robot_2', 'robot_3'].every((r) => shown.texts.includes(r)),
    `labels of 12 px or more, none overlapping, every robot named: ${JSON.stringify(shown)}`);
  await page.screenshot({ path: join(out, '1-scene.png') });
  const geometries = () => page.evaluate(() => window.mrs.view.renderer.info.memory.geometries);
  const geometriesBefore = await geometries();

  // Hovering a part's wireframe highlights it and the cursor says it can be taken; off it,
  // neither.
  const p1 = await page.evaluate(() => window.mrs.objectScreen('metal_part_1'));
  await page.mouse.move(p1.x, p1.y);
  const hovered = await page.evaluate(() => ({ id: window.mrs.view.hovered, cursor: window.mrs.view.renderer.domElement.style.cursor }));
  assert(hovered.id === 'metal_part_1' && hovered.cursor === 'grab', `hovering metal_part_1: ${JSON.stringify(hovered)}`);
  await page.mouse.move(20, 400);
  const off = await page.evaluate(() => ({ id: window.mrs.view.hovered, cursor: window.mrs.view.renderer.domElement.style.cursor }));
  assert(off.id === null && off.cursor === '', `off every part: ${JSON.stringify(off)}`);

  // The operator's moves, with the mouse: part 1, then part 2 beside it.
  await dragTo(page, 'metal_part_1', 'welding_location', [0.08, 0]);
  await waitFor(page, 'the release of metal_part_1', () => window.mrs.model.log.some((l) => l.text.endsWith('releases metal_part_1')));
  const wire = await page.evaluate(() => window.mrs.view.objectCentre('metal_part_1', 'wire'));
  const solid = await page.evaluate(() => window.mrs.view.objectCentre('metal_part_1', 'solid'));
  assert(Math.abs(wire[0] - 0.88) < 0.03 && Math.abs(wire[1]) < 0.03, `the wireframe went to the welding location: ${wire}`);
  assert(Math.abs(solid[0] - 2.2) < 0.01, `the solid stays where it is until a robot moves it: ${solid}`);
  const q0 = await joints(page);
  await recordJointTravel(page);
  // The timeline's running step, sampled in the page from the release of metal_part_2 until the weld is done (34 steps: ids
  // past s9): per robot at most one, and every step before it done.
  await page.evaluate(() => {
    window.__highlight = { samples: 0, running: 0, wrong: [] };
    const check = () => {
      for (const lane of document.querySelectorAll('#timeline .lane')) {
        const bars = [...lane.querySelectorAll('.bar')];
        const at = bars.findIndex((b) => b.classList.contains('running'));
        const count = bars.filter((b) => b.classList.contains('running')).length;
        window.__highlight.samples += 1;
        window.__highlight.running += count;
        if (count > 1 || (at >= 0 && !bars.slice(0, at).every((b) => b.classList.contains('done')))) {
          window.__highlight.wrong.push(`${lane.dataset.robot}: ${bars.map((b) => b.dataset.step + ':' + b.className).join(' ')}`);
        }
      }
    };
    window.__highlightTimer = setInterval(check, 50);
  });
  await dragTo(page, 'metal_part_2', 'welding_location', [-0.08, 0]);
  await waitFor(page, 'the task Weld_Metal_Part', () => [...window.mrs.model.tasks.values()].some((t) => t.action === 'Weld_Metal_Part'));
  const weld = await page.evaluate(() => [...window.mrs.model.tasks.values()].find((t) => t.action === 'Weld_Metal_Part'));
  assert(JSON.stringify(weld.objects) === JSON.stringify(['metal_part_1', 'metal_part_2']), `the weld's parts: ${weld.objects}`);

  // Its plan tree, as the panel shows it: thesis figure 5-6.
  await waitFor(page, 'the plan tree', () => document.querySelector('#plan-tree li'));
  const tree = await page.evaluate(() => {
    const walk = (li) => {
      const kids = [...li.querySelectorAll(':scope > ul > li')].map(walk);
      return `${li.dataset.pattern}[${[li.dataset.object, li.dataset.agent].filter(Boolean).join(',')}]` + (kids.length ? `(${kids.join(' ')})` : '');
    };
    return walk(document.querySelector('#plan-tree > li'));
  });
  const figure56 = 'weld_objects[robot_3](move_object[metal_part_1,robot_2](move_object[obstacle,robot_1]) move_object[metal_part_2,robot_1])';
  assert(tree === figure56, `the plan tree is figure 5-6:\n  got  ${tree}\n  want ${figure56}`);
  // In the operator's words, the bindings folded.
  const actions = await page.locator('#plan-tree .action').allInnerTexts();
  const words = ['1. robot_3 welds metal_part_1 and metal_part_2 into metal_part_1+metal_part_2',
    '2. robot_2 moves metal_part_1 to welding_location', '3. robot_1 moves obstacle to parking_2',
    '4. robot_1 moves metal_part_2 to welding_location'];
  assert(JSON.stringify(actions) === JSON.stringify(words), `the plan's steps as actions:\n  ${actions.join('\n  ')}`);
  assert(!(await page.locator('#plan-tree .bindings .log-line').first().isVisible()), 'the bindings are folded');
  await page.screenshot({ path: join(out, '2-planned.png') });
  // The robots move: joint values streamed from the simulation change.
  await waitFor(page, 'the robots to move', (q) => {
    for (const [id, r] of window.mrs.view.robots) {
      if (r.q && q[id] && r.q.some((v, i) => Math.abs(v - q[id][i]) > 0.2)) return true;
    }
    return false;
  }, q0);
  await page.screenshot({ path: join(out, '3-executing.png') });
  await waitTaskDone(page, 'Weld_Metal_Part');
  const highlight = await page.evaluate(() => { clearInterval(window.__highlightTimer); return window.__highlight; });
  // The timeline has an axis in simulated seconds, and says what a step is when pointed at.
  const ticks = await page.evaluate(() => [...document.querySelectorAll('#timeline .axis .tick')].map((t) => t.textContent));
  const seconds = ticks.map((t) => Number(t.replace(/ s$/, '')));
  assert(ticks.length >= 3 && ticks.every((t) => / s$/.test(t)) && seconds.every((v, i) => i === 0 || v > seconds[i - 1]),
    `the timeline's axis is in seconds: ${ticks}`);
  await page.locator('#timeline .lane[data-robot="robot_3"] .bar').first().hover();
  const info = await page.locator('#timeline-info').innerText();
  // The wheel zooms the time axis about the pointer; a double click shows it all again.
  const axisBox = await page.locator('#timeline .axis').boundingBox();
  await page.mouse.move(axisBox.x + axisBox.width * 0.75, axisBox.y + 40);
  for (let i = 0; i < 4; ++i) await page.mouse.wheel(0, -100);
  const zoomed = await page.evaluate(() => document.querySelector('#timeline').shown);
  assert(zoomed[0] > 2 && zoomed[1] - zoomed[0] < 6, `four wheel steps zoom in about the pointer: ${zoomed}`);
  await page.mouse.dblclick(axisBox.x + axisBox.width / 2, axisBox.y + 40);
  const whole = await page.evaluate(() => document.querySelector('#timeline').shown);
  assert(whole[0] === 0 && whole[1] > 10, `a double click shows the whole plan: ${whole}`);
  assert(/^s\d+: robot_3 \w+/.test(info) && / s, done$/.test(info), `pointing at robot_3's first step says what it is, done: ${info}`);

  assert(highlight.running > 0, `a running step was highlighted while the weld executed: ${JSON.stringify(highlight)}`);
  assert(highlight.wrong.length === 0, `the running step is each robot's first not done: ${highlight.wrong.slice(0, 3).join('\n')}`);
  const travel = await jointTravel(page);
  assert(Object.values(travel).filter((v) => v > 0.2).length === 3, `all three robots moved: ${JSON.stringify(travel)}`);
  const composite = 'metal_part_1+metal_part_2';
  await waitFor(page, 'the composite', (id) => window.mrs.view.objects.has(id) && !window.mrs.view.objects.has('metal_part_1'), composite);
  await page.screenshot({ path: join(out, '4-welded.png') });
  // The two parts' meshes, lines and labels were freed; the composite has one set of its own.
  const geometriesAfter = await geometries();
  assert(geometriesAfter < geometriesBefore,
    `the welded parts' geometries are disposed: ${geometriesBefore} before the weld, ${geometriesAfter} after`);

  // A page that joins now sees the weld's plan and all its steps done.
  const late = await page.context().browser().newPage({ viewport: { width: 1280, height: 760 } });
  await late.goto(page.url());
  await waitFor(late, 'the late page\'s plan tree and timeline',
    () => document.querySelector('#plan-tree li') && document.querySelectorAll('#timeline .bar').length > 0);
  const lateView = await late.evaluate(() => ({
    pattern: document.querySelector('#plan-tree > li').dataset.pattern,
    bars: document.querySelectorAll('#timeline .bar').length,
    done: document.querySelectorAll('#timeline .bar.done').length,
  }));
  assert(lateView.pattern === 'weld_objects' && lateView.bars === 34 && lateView.done === 34,
    `a late page shows the weld's plan with 34 of 34 steps done: ${JSON.stringify(lateView)}`);
  // And the event history from before it opened, as the operator's page has it.
  const lateLog = await late.locator('#log').innerText();
  for (const line of ['releases metal_part_1', 'releases metal_part_2', 'Weld_Metal_Part (metal_part_1, metal_part_2): done',
    'welded: metal_part_1+metal_part_2', 'what happened before this page opened']) {
    assert(lateLog.includes(line), `the late page's event log has '${line}':\n${lateLog}`);
  }
  await late.screenshot({ path: join(out, '4-late-joiner.png') });
  await late.close();

  // The composite to the pallet.
  await dragTo(page, composite, 'pallet_top');
  // The plan panel follows the new task.
  await waitFor(page, 'the plan panel to show the pallet task\'s plan',
    () => document.querySelector('#plan-tree > li')?.dataset.pattern === 'place_on_pallet');
  await waitTaskDone(page, 'Move_Metal_Part');
  await waitOnPallet(page, composite);
  await page.screenshot({ path: join(out, '5-on-pallet.png') });
  // Nothing moves now: the page draws nothing (frames drawn and state frames over a second).
  const idle = await page.evaluate(() => new Promise((resolve) => {
    const v = window.mrs.view, c = window.mrs.model.counts;
    const d0 = v.framesDrawn, s0 = c.state, a0 = c.applied;
    setTimeout(() => resolve({ drawn: v.framesDrawn - d0, received: c.state - s0, applied: c.applied - a0 }), 1000);
  }));
  assert(idle.drawn === 0, `an idle page draws no frames: ${JSON.stringify(idle)}`);
  // Once mrs serve has ended: its report.
  return () => {
    const r = JSON.parse(readFileSync(report, 'utf8'));
    const final = r.execution.objects[composite];
    assert(final && final.state === 'on pallet_top', `the report has the composite on the pallet: ${JSON.stringify(final)}`);
    assert(r.serve && r.serve.connections_total >= 1 && r.serve.messages_forwarded >= 9,
      `the report has the server's counters: ${JSON.stringify(r.serve)}`);
  };
});
