// Robots drawn from their URDF visuals (tests/data/web/visual_cell: robot_1's URDF has a
// cylinder, boxes, a sphere, with origins, the STL meshes/wrist.stl, the COLLADA meshes/elbow.dae
// (in centimetres), and a mesh outside the
// scenario's folder): the page draws each as the URDF gives it, fetches the STL from `mrs serve`
// (which serves nothing outside the scenario's folder), keeps the capsules for robots without
// visuals and as a toggle in the scene tree, and the visuals follow the joints: the wrist's mesh
// stands where the simulation's tool frame says the wrist is, while robot_1 moves a part.

import { join } from 'node:path';
import { SOURCE, assert, browserTest, dragTo, waitFor } from './lib.mjs';

await browserTest('robots drawn from their URDF visuals, following the joints',
  join(SOURCE, 'tests', 'data', 'web', 'visual_cell', 'visual_cell.yaml'), ['--speed', '2'],
  async (page, out) => {
  await waitFor(page, 'the wrist\'s STL drawn', () => {
    const r = window.mrs.view.robots.get('robot_1');
    return r && r.visuals.some((v) => v.link === 'link_6' && v.state === 'drawn')
      && r.visuals.some((v) => v.link === 'link_3' && v.shape === 'mesh' && v.state !== 'loading');
  }, null, 20000);
  // The COLLADA elbow (meshes/elbow.dae, in centimetres): drawn at its unit, 0.01 m.
  const elbow = await page.evaluate(() => {
    const v = window.mrs.view.robots.get('robot_1').visuals.find((x) => x.link === 'link_3' && x.shape === 'mesh');
    const o = v.holder.children[0];
    let vertices = 0;
    v.holder.traverse((m) => { if (m.geometry) vertices += m.geometry.attributes.position.count; });
    return { state: v.state, scale: o ? [o.scale.x, o.scale.y, o.scale.z] : null, vertices };
  });
  assert(elbow.state === 'drawn' && elbow.vertices >= 4, `the COLLADA elbow is drawn: ${JSON.stringify(elbow)}`);
  assert(elbow.scale.every((x) => Math.abs(x - 0.01) < 1e-12), `at its file's unit: ${elbow.scale}`);
  const drawn = await page.evaluate(() => {
    const r = window.mrs.view.robots.get('robot_1');
    const wrist = r.visuals.find((v) => v.link === 'link_6');
    let vertices = 0;
    wrist.holder.traverse((o) => { if (o.geometry) vertices += o.geometry.attributes.position.count; });
    return {
      shapes: r.visuals.map((v) => `${v.link}:${v.shape}:${v.state}`),
      vertices,
      capsules1: r.capsules.filter((c) => c.mesh.visible).length,
      capsules2: window.mrs.view.robots.get('robot_2').capsules.filter((c) => c.mesh.visible).length,
      visuals2: window.mrs.view.robots.get('robot_2').visuals.length,
    };
  });
  assert(JSON.stringify(drawn.shapes) === JSON.stringify(['base_link:cylinder:drawn', 'link_1:box:drawn',
    'link_2:box:drawn', 'link_3:cylinder:drawn', 'link_3:mesh:drawn', 'link_4:sphere:drawn', 'link_5:mesh:not served', 'link_6:mesh:drawn']),
  `robot_1's visuals as its URDF gives them: ${drawn.shapes}`);
  assert(drawn.vertices === 72, `the STL's 24 triangles are drawn: ${drawn.vertices} vertices`);
  assert(drawn.capsules1 === 0, `robot_1 is drawn from its visuals, not as capsules: ${drawn.capsules1}`);
  assert(drawn.visuals2 === 0 && drawn.capsules2 > 0, `robot_2 has no visuals: its capsules are drawn (${drawn.capsules2})`);

  // mrs serve gives the scenario's meshes, and nothing else of its folder or outside it.
  const status = await page.evaluate(async () => {
    const get = async (u) => (await fetch(u)).status;
    return [await get('files/meshes/wrist.stl'), await get('files/visual_cell.yaml'), await get('files/visual_arm.urdf'),
      await get('files/meshes/../../outside.stl'), await get('files/%2e%2e/outside.stl'), await get('files/meshes/none.stl')];
  });
  assert(JSON.stringify(status) === JSON.stringify([200, 404, 404, 404, 404, 404]), `what /files/ serves: ${status}`);

  // Placed as the URDF says: the base's cylinder 0.2 m above the base, on its axis.
  const base = await page.evaluate(() => {
    const r = window.mrs.view.robots.get('robot_1');
    const v = r.visuals.find((x) => x.link === 'base_link');
    return [v.holder.matrix.elements[12], v.holder.matrix.elements[13], v.holder.matrix.elements[14]];
  });
  assert(Math.abs(base[0]) < 1e-9 && Math.abs(base[1]) < 1e-9 && Math.abs(base[2] - 0.2) < 1e-9, `the base's cylinder: ${base}`);

  // The scene tree says what is drawn, and toggles it.
  await page.getByText('Scene', { exact: true }).click();
  await waitFor(page, 'the scene tree\'s note on visuals', () => /8 URDF visual\(s\); 1 mesh\(es\) not drawn: not under the scenario's folder/
    .test(document.querySelector('#tree [data-field="visuals"]')?.innerText || ''));
  await page.getByLabel('draw robots as capsules').check();
  const both = await page.evaluate(() => window.mrs.view.robots.get('robot_1').capsules.every((c) => c.mesh.visible));
  assert(both, 'with the toggle, robot_1\'s capsules are drawn too');
  await page.getByLabel('draw robots from their URDF visuals').uncheck();
  const hidden = await page.evaluate(() => window.mrs.view.robots.get('robot_1').visuals.every((v) => !v.holder.visible));
  assert(hidden, 'without the visuals toggle, no visual is drawn');
  await page.getByLabel('draw robots from their URDF visuals').check();
  await page.getByLabel('draw robots as capsules').uncheck();
  await page.locator('#tree button[data-name="robot_1"]').click();
  await page.screenshot({ path: join(out, 'urdf-visuals.png') });

  // robot_1 moves metal_part_2 (a drag onto a parking place): its visuals go with its joints.
  await page.getByRole('button', { name: 'Reset' }).click();
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const q0 = await page.evaluate(() => window.mrs.view.robots.get('robot_1').q.slice());
  await dragTo(page, 'metal_part_2', 'parking_2');
  await waitFor(page, 'robot_1 to move', (q) => {
    const r = window.mrs.view.robots.get('robot_1');
    return r.q.some((v, i) => Math.abs(v - q[i]) > 0.3);
  }, q0, 60000);
  // The wrist's frame (link_6) as the page draws it, and the tool frame the simulation sends:
  // tool0 is 0.15 m along link_6's x (the URDF's tool_mount and tool_tcp).
  const gap = await page.evaluate(() => {
    const view = window.mrs.view;
    const r = view.robots.get('robot_1');
    const wrist = r.visuals.find((v) => v.link === 'link_6');
    // In the cell's frame: the robot's base pose, then the visual's pose on it.
    r.group.updateMatrix();
    const inCell = r.group.matrix.clone().multiply(wrist.holder.matrix);
    const tip = r.tool.position.clone().set(0.15, 0, 0).applyMatrix4(inCell);
    return tip.distanceTo(r.tool.position);
  });
  assert(gap < 1e-6, `the wrist's visual stands where the simulation's tool frame is: ${gap} m apart`);
  await page.screenshot({ path: join(out, 'urdf-visuals-moving.png') });
}, { viewport: { width: 1280, height: 800 } });
