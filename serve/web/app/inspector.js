// The Selected panel: the object last pressed (its solid, its wireframe, its task, its state in
// its task net; a typed box centre and yaw place the wireframe) or a robot picked in the scene
// tree (its joint values); and the keys that nudge and turn the selected wireframe. `ctx`:
// { model, view, refused(id) }.

import { $, el } from './dom.js';
import { normalAngle } from './snap.js';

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
  const yaw = degrees(view.wireYaw(id));
  const task = [...model.tasks.values()].filter((t) => t.objects.includes(id)).pop();
  if (rebuild || box.dataset.object !== id) {
    box.dataset.object = id;
    const input = (axis, label, value, step) => el('input', { type: 'number', step, 'data-axis': axis,
      'aria-label': label, value, oninput: (e) => { e.target.dataset.edited = '1'; } });
    const field = (axis, i) => el('label', {}, `${axis} `, input(axis, `${id} wireframe ${axis} (m)`, fixed(wire[i]), '0.001'));
    const place = () => {
      const p = ['x', 'y', 'z'].map((a) => Number(box.querySelector(`input[data-axis="${a}"]`).value));
      const turn = box.querySelector('input[data-axis="yaw"]');
      const deg = turn.value.trim() === '' ? NaN : Number(turn.value);
      const note = box.querySelector('[data-field="pose-error"]');
      // A pose the session would refuse is not sent: the panel says why.
      const bad = p.some((v) => !Number.isFinite(v)) ? 'x, y and z must be numbers (metres)'
        : !Number.isFinite(deg) ? 'the yaw must be a number (degrees)' : '';
      note.textContent = bad;
      note.hidden = !bad;
      if (bad) return;
      if (!view.placeWireframe(id, p, normalAngle(deg * Math.PI / 180))) refused(id);
      renderInspector({ model, view, refused }, true);
    };
    box.replaceChildren(
      el('div', {}, el('strong', {}, id), el('span', { class: 'log-line' }, ` ${entry.kind || ''}`)),
      el('div', { class: 'log-line', 'data-field': 'solid' }, ''),
      el('div', { class: 'log-line', 'data-field': 'wire' }, ''),
      el('div', { class: 'log-line', 'data-field': 'task' }, ''),
      el('div', { class: 'log-line', 'data-field': 'net' }, ''),
      el('form', { class: 'pose', onsubmit: (e) => { e.preventDefault(); place(); } },
        field('x', 0), field('y', 1), field('z', 2),
        el('label', {}, 'yaw ', input('yaw', `${id} wireframe yaw (°)`, yaw.toFixed(1), '0.1')),
        el('button', { type: 'submit', disabled: !model.canAct }, 'Place')),
      el('div', { class: 'log-line bad', 'data-field': 'pose-error', hidden: true }, ''),
      el('div', { class: 'log-line' }, 'Arrow keys move the wireframe 1 cm (with Shift 1 mm). ' +
        'R turns it 5° anticlockwise seen from above, Shift+R clockwise (with Alt 1°).'));
  }
  box.querySelector('[data-field="solid"]').textContent = `solid at ${fmt(solid)} m`;
  box.querySelector('[data-field="wire"]').textContent = `wireframe at ${fmt(wire)} m, yaw ${yaw.toFixed(1)}°`;
  const net = model.netStates.get(id);
  box.querySelector('[data-field="net"]').textContent = net
    ? `in its task net ${net.net}: ${net.state}` : 'in no task net';
  box.querySelector('[data-field="task"]').textContent = task ? `task ${task.task} ${task.action}: ${task.state.replaceAll('_', ' ')}` : 'in no task';
  [...wire.map(fixed), yaw.toFixed(1)].forEach((v, i) => {
    const input = box.querySelector(`input[data-axis="${['x', 'y', 'z', 'yaw'][i]}"]`);
    if (input && document.activeElement !== input && !input.dataset.edited) input.value = v;
  });
}

/// Radians as degrees in (-180, 180], no "-0.0".
function degrees(rad) {
  let d = (rad ?? 0) * 180 / Math.PI;
  if (d <= -180 + 5e-3) d += 360;
  return Math.abs(d) < 0.05 ? 0 : d;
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

// Arrow keys nudge the selected wireframe on the floor, as the screen shows it (Shift: finer);
// R turns it about the vertical, 5° anticlockwise seen from above (Shift: clockwise; Alt: 1°).
export function nudgeWithKeys(ctx) {
  const { model, view, refused } = ctx;
  document.addEventListener('keydown', (e) => {
    const arrows = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] };
    const turn = e.code === 'KeyR' && !e.ctrlKey && !e.metaKey;  // Ctrl+R reloads the page
    if ((!arrows[e.key] && !turn) || e.target.closest?.('input, textarea, select')) return;
    const id = view.selected;
    if (!id || !view.objects.has(id)) return;
    e.preventDefault();
    if (!model.canAct) { refused(id); return; }
    if (turn) {
      const step = (e.altKey ? 1 : 5) * (e.shiftKey ? -1 : 1) * Math.PI / 180;
      // Whole steps from where it stands: five presses of 1° and one of 5° land alike.
      const deg = Math.round(view.wireYaw(id) * 180 / Math.PI * 10) / 10;
      view.placeWireframe(id, view.objectCentre(id, 'wire'), normalAngle(deg * Math.PI / 180 + step));
      renderInspector(ctx, true);
      return;
    }
    const step = e.shiftKey ? 0.001 : 0.01;
    const d = view.floorStep(arrows[e.key][0] * step, arrows[e.key][1] * step);
    const p = view.objectCentre(id, 'wire').map((v, i) => v + d[i]);
    view.placeWireframe(id, p);
    renderInspector(ctx, true);
  });
}

