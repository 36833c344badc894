// The view an engineer trusts: the scene tree's toggles hide what they name (a hidden
// wireframe cannot be taken), labels and frame axes go on and off, a robot clicked in the tree
// shows its joint values and limits and the camera turns to it, and the camera presets frame
// the cell (Top looks down, Fit all has every robot in view, Reset goes back to the opening
// view).

import { join } from 'node:path';
import { SOURCE, assert, browserTest, waitFor } from './lib.mjs';

await browserTest('the scene tree, the inspector of a robot and the camera presets',
  join(SOURCE, 'config', 'scenarios', 'weld_cell.yaml'), ['--speed', '2'],
  async (page, out) => {
  const camera = () => page.evaluate(() => {
    const v = window.mrs.view;
    return { position: v.camera.position.toArray(), target: v.controls.target.toArray() };
  });
  const opening = await camera();
  await page.getByText('Scene', { exact: true }).click();
  await waitFor(page, 'the scene tree', () => document.querySelector('#tree .tree-row[data-id="obstacle"]'));

  // The obstacle's wireframe hidden: drawn no more, and the pointer on it takes nothing.
  const obstacle = await page.evaluate(() => window.mrs.objectScreen('obstacle'));
  await page.getByLabel('show obstacle wireframe').uncheck();
  await page.mouse.move(obstacle.x, obstacle.y);
  const hidden = await page.evaluate(() => ({ visible: window.mrs.view.objects.get('obstacle').wire.visible, hovered: window.mrs.view.hovered }));
  assert(!hidden.visible && hidden.hovered !== 'obstacle', `the hidden wireframe is neither drawn nor taken: ${JSON.stringify(hidden)}`);
  await page.getByLabel('show obstacle wireframe').check();
  await page.mouse.move(obstacle.x, obstacle.y);
  assert(await page.evaluate(() => window.mrs.view.hovered) === 'obstacle', 'shown again, it can be taken');
  await page.mouse.move(20, 300);

  // Labels off and on; frame axes on.
  await page.getByLabel('show labels').uncheck();
  assert(await page.locator('#labels').isHidden(), 'labels off');
  await page.getByLabel('show labels').check();
  await page.getByLabel('show frame axes').check();
  assert(await page.evaluate(() => window.mrs.view.axes.visible && [...window.mrs.view.robots.values()].every((r) => r.toolAxes.visible && r.baseAxes.visible)),
    'the frame axes are drawn: the world\'s, and each robot\'s base and tool');

  // A robot from the tree: its joints in the Selected panel, the camera on its tool.
  await page.locator('#tree button[data-name="robot_2"]').click();
  const inspector = page.locator('#inspector');
  await waitFor(page, 'robot_2 in the Selected panel', () => document.querySelectorAll('#inspector tr[data-joint]').length > 0);
  const text = await inspector.innerText();
  const joints = await page.evaluate(() => window.mrs.model.robots.find((r) => r.id === 'robot_2').joints);
  assert(/robot_2/.test(text) && /available/.test(text) && joints.every((j) => text.includes(j)) && /rad \(-?\d+\.\d°\)/.test(text),
    `the panel shows robot_2 and each of its joints' values: ${text}`);
  const limits = await page.locator('#inspector tr[data-joint] .range').count();
  assert(limits === joints.length && / -?\d+\.\d° to -?\d+\.\d°/.test(text), `and each joint's limits: ${text}`);
  const focused = await page.evaluate(() => {
    const t = window.mrs.view.controls.target, p = window.mrs.view.anchorOf('robot_2');
    return Math.hypot(t.x - p[0], t.y - p[1], t.z - p[2]);
  });
  assert(focused < 1e-6, `the camera turned to robot_2's tool: ${focused} m off`);
  await page.screenshot({ path: join(out, 'scene-tree-robot.png') });

  // Camera presets, with the mouse.
  await page.getByRole('button', { name: 'Top' }).click();
  const down = await page.evaluate(() => {
    const d = window.mrs.view.controls.target.clone().sub(window.mrs.view.camera.position).normalize();
    return d.z;
  });
  assert(down < -0.99, `Top looks down: ${down}`);
  await page.screenshot({ path: join(out, 'camera-top.png') });
  await page.getByRole('button', { name: 'Side' }).click();
  await page.getByRole('button', { name: 'Fit all' }).click();
  const inView = await page.evaluate(() => {
    const r = window.mrs.view.renderer.domElement.getBoundingClientRect();
    return window.mrs.model.robots.map((q) => {
      const s = window.mrs.screenOf(q.base);
      return s && s.x > r.left && s.x < r.right && s.y > r.top && s.y < r.bottom;
    });
  });
  assert(inView.every(Boolean), `Fit all has every robot's base in view: ${inView}`);
  await page.getByRole('button', { name: 'Reset' }).click();
  const back = await camera();
  const off = Math.hypot(...back.position.map((v, i) => v - opening.position[i])) +
    Math.hypot(...back.target.map((v, i) => v - opening.target[i]));
  assert(off < 1e-6, `Reset goes back to the opening view: ${JSON.stringify(back)} vs ${JSON.stringify(opening)}`);
});
