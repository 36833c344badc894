// The scene tree: robots, objects (solid and wireframe apart), locations, labels and frame
// axes, each with a visibility toggle; a click on a name selects it and turns the camera to it.

import { el } from './dom.js';

/// Draws the tree into `box` for what `view` has now. `pick(kind, id)`: a name was clicked.
export function renderTree(box, view, pick) {
  const key = JSON.stringify([[...view.robots.keys()], [...view.objects.keys()], view.locations.map((l) => l.spec.name)]);
  if (box.dataset.key === key) return;
  box.dataset.key = key;
  const toggle = (label, on, set, extra = {}) => el('label', { class: 'toggle', ...extra },
    el('input', { type: 'checkbox', checked: on, onchange: (e) => set(e.target.checked) }), ` ${label}`);
  const name = (kind, id) => el('button', { class: 'link', 'data-name': id, onclick: () => pick(kind, id) }, id);
  const rows = [];
  rows.push(el('div', { class: 'tree-group' }, 'Robots'));
  for (const [id, r] of view.robots) {
    rows.push(el('div', { class: 'tree-row', 'data-kind': 'robot', 'data-id': id },
      toggle('', r.group.visible, (on) => view.setVisible('robot', id, on), { title: `show ${id}`, 'aria-label': `show ${id}` }),
      name('robot', id)));
  }
  rows.push(el('div', { class: 'tree-group' }, 'Objects'));
  for (const [id, o] of view.objects) {
    rows.push(el('div', { class: 'tree-row', 'data-kind': 'object', 'data-id': id }, name('object', id),
      toggle('solid', o.solid.visible, (on) => view.setVisible('solid', id, on), { 'aria-label': `show ${id} solid` }),
      toggle('wireframe', o.wire.visible, (on) => view.setVisible('wire', id, on), { 'aria-label': `show ${id} wireframe` })));
  }
  rows.push(el('div', { class: 'tree-group' }, 'Locations'));
  for (const l of view.locations) {
    rows.push(el('div', { class: 'tree-row', 'data-kind': 'location', 'data-id': l.spec.name },
      toggle('', l.mesh.visible, (on) => view.setVisible('location', l.spec.name, on), { 'aria-label': `show ${l.spec.name}` }),
      el('span', {}, `${l.spec.name} (${l.spec.kind})`)));
  }
  rows.push(el('div', { class: 'tree-group' }, 'Drawn'));
  rows.push(el('div', { class: 'tree-row' },
    toggle('labels', !view.labelLayer.hidden, (on) => view.showLabels(on), { 'aria-label': 'show labels' }),
    toggle('frame axes (world, robot bases and tools)', !!view.axes?.visible, (on) => view.showAxes(on), { 'aria-label': 'show frame axes' })));
  // Robots: from their URDF visuals, or as the capsules the simulation collides (always for a
  // robot whose URDF draws nothing).
  const visuals = [...view.robots.values()].flatMap((r) => r.visuals);
  rows.push(el('div', { class: 'tree-row' },
    toggle('robots from their URDF visuals', view.robotDrawing.visuals, (on) => view.drawRobots({ visuals: on }), { 'aria-label': 'draw robots from their URDF visuals' }),
    toggle('robots as capsules (what the simulation checks)', view.robotDrawing.capsules, (on) => view.drawRobots({ capsules: on }), { 'aria-label': 'draw robots as capsules' })));
  const unserved = visuals.filter((v) => v.state === 'not served').length;
  rows.push(el('div', { class: 'log-line', 'data-field': 'visuals' }, visuals.length
    ? `${visuals.length} URDF visual(s)` + (unserved ? `; ${unserved} mesh(es) not drawn: not under the scenario's folder` : '')
    : 'no URDF visuals: robots drawn as capsules'));
  box.replaceChildren(...rows);
}
