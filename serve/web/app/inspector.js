// The Selected panel: the object last pressed (its solid, its wireframe, its task; a typed box
// centre places the wireframe) or a robot picked in the scene tree (its joint values); and the
// arrow keys that nudge the selected wireframe. `ctx`: { model, view, refused(id) }.

import { $, el } from './dom.js';

/// The selected object: its kind, where its wireframe and its solid are, its task; the
/// wireframe's box centre can be typed and placed. `rebuild`: a new selection (else only the
/// numbers change, and never under the operator's typing).
export function renderInspector({ model, view, refused }, rebuild = false) {
  const box = $('inspector');
  const id = view.selected;
  const entry = id ? view.objects.get(id) : null;
  if (!entry && model.inspectRobot && view.robots.has(model.inspectRobot)) {
    renderRobotInspector({ model, view }, box, model.inspectRobot, rebuild);
    return;
  }
  if (!entry) {
    if (box.dataset.object !== '') {
      box.dataset.object = '';
      box.replaceChildren(el('p', { class: 'empty' }, 'press a wireframe to select it'));
    }
    return;
  }
  const wire = view.objectCentre(id, 'wire');
  const solid = view.objectCentre(id, 'solid');
  const fixed = (v) => (Math.abs(v) < 5e-4 ? 0 : v).toFixed(3);  // no "-0.000"
  const fmt = (p) => `[${p.map(fixed).join(', ')}]`;
  const task = [...model.tasks.values()].filter((t) => t.objects.includes(id)).pop();
  if (rebuild || box.dataset.object !== id) {
    box.dataset.object = id;
    const field = (axis, i) => el('label', {}, `${axis} `, el('input', { type: 'number', step: '0.001', 'data-axis': axis,
      'aria-label': `${id} wireframe ${axis} (m)`, value: fixed(wire[i]),
      oninput: (e) => { e.target.dataset.edited = '1'; } }));
    const place = () => {
      const p = ['x', 'y', 'z'].map((a) => Number(box.querySelector(`input[data-axis="${a}"]`).value));
      if (p.some((v) => !Number.isFinite(v))) return;
      if (!view.placeWireframe(id, p)) refused(id);
      renderInspector({ model, view, refused }, true);
    };
    box.replaceChildren(
      el('div', {}, el('strong', {}, id), el('span', { class: 'log-line' }, ` ${entry.kind || ''}`)),
      el('div', { class: 'log-line', 'data-field': 'solid' }, ''),
      el('div', { class: 'log-line', 'data-field': 'wire' }, ''),
      el('div', { class: 'log-line', 'data-field': 'task' }, ''),
      el('form', { class: 'pose', onsubmit: (e) => { e.preventDefault(); place(); } },
        field('x', 0), field('y', 1), field('z', 2),
        el('button', { type: 'submit', disabled: !model.canAct }, 'Place')),
      el('div', { class: 'log-line' }, 'Arrow keys move the wireframe 1 cm (with Shift 1 mm).'));
  }
  box.querySelector('[data-field="solid"]').textContent = `solid at ${fmt(solid)} m`;
  box.querySelector('[data-field="wire"]').textContent = `wireframe at ${fmt(wire)} m`;
  box.querySelector('[data-field="task"]').textContent = task ? `task ${task.task} ${task.action}: ${task.state.replaceAll('_', ' ')}` : 'in no task';
  ['x', 'y', 'z'].forEach((a, i) => {
    const input = box.querySelector(`input[data-axis="${a}"]`);
    if (input && document.activeElement !== input && !input.dataset.edited) input.value = fixed(wire[i]);
  });
}

/// A robot in the Selected panel: available or not, what it holds, its tool centre point, and
/// each joint's value (radians and degrees; metres for a prismatic joint) between its limits.
function renderRobotInspector({ model, view }, box, id, rebuild) {
  const r = view.robots.get(id);
  const spec = model.robots.find((q) => q.id === id);
  if (rebuild || box.dataset.object !== 'robot:' + id) {
    box.dataset.object = 'robot:' + id;
    box.replaceChildren(el('div', {}, el('strong', {}, id), el('span', { class: 'log-line' }, ` robot: ${(spec?.capabilities || []).join(', ')}; tools ${(spec?.tools || []).join(', ')}`)),
      el('div', { class: 'log-line', 'data-field': 'state' }, ''),
      el('table', { class: 'joints' }));
  }
  const tool = r.tool.position.toArray().map((v) => (Math.abs(v) < 5e-4 ? 0 : v).toFixed(3));
  box.querySelector('[data-field="state"]').textContent =
    `${r.available ? 'available' : 'out of service'}; tool centre point at [${tool.join(', ')}] m`;
  const kinds = (spec?.segments || []).filter((g) => g.joint !== 'fixed').map((g) => g.joint);
  const deg = (v) => `${(v * 180 / Math.PI).toFixed(1)}°`;
  const rows = (spec?.joints || []).map((j, i) => {
    const v = r.q ? r.q[i] : 0;
    const prismatic = kinds[i] === 'prismatic';
    const value = prismatic ? `${v.toFixed(3)} m` : `${v.toFixed(3)} rad (${deg(v)})`;
    const lim = spec.joint_limits?.[i];
    // Where the joint stands between its limits: a bar, red within 5 % of either end.
    let range = null;
    if (lim && lim[1] > lim[0]) {
      const f = Math.min(1, Math.max(0, (v - lim[0]) / (lim[1] - lim[0])));
      range = el('td', { class: 'log-line' },
        el('span', { class: 'range' + (f < 0.05 || f > 0.95 ? ' near' : '') }, el('span', { style: `left:${(f * 100).toFixed(1)}%` })),
        prismatic ? ` ${lim[0].toFixed(3)} to ${lim[1].toFixed(3)} m` : ` ${deg(lim[0])} to ${deg(lim[1])}`);
    }
    return el('tr', { 'data-joint': j }, el('td', {}, j), el('td', {}, value), range);
  });
  box.querySelector('table.joints').replaceChildren(...rows);
}

// Arrow keys nudge the selected wireframe on the floor, as the screen shows it (Shift: finer).
export function nudgeWithKeys(ctx) {
  const { model, view, refused } = ctx;
  document.addEventListener('keydown', (e) => {
    const arrows = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] };
    if (!arrows[e.key] || e.target.closest?.('input, textarea, select')) return;
    const id = view.selected;
    if (!id || !view.objects.has(id)) return;
    e.preventDefault();
    if (!model.canAct) { refused(id); return; }
    const step = e.shiftKey ? 0.001 : 0.01;
    const d = view.floorStep(arrows[e.key][0] * step, arrows[e.key][1] * step);
    const p = view.objectCentre(id, 'wire').map((v, i) => v + d[i]);
    view.placeWireframe(id, p);
    renderInspector(ctx, true);
  });
}

