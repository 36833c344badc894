// The plan tree in the operator's words: each node as an action ("robot_2 moves metal_part_1 to
// welding_location"), made from its pattern's name and its bindings, which stay folded below.

import { el } from './dom.js';

/// The name of the location whose box holds the point `p` ([x, y, z]), else null.
function locationAt(p, locations) {
  const l = locations.find((q) => q.center.every((c, i) => Math.abs(p[i] - c) <= q.size_m[i] / 2 + 1e-6));
  return l ? l.name : null;
}

const point = (text) => {
  const m = /^\[([-\d.e]+), ([-\d.e]+), ([-\d.e]+)\]$/.exec(String(text ?? '').trim());
  return m ? [Number(m[1]), Number(m[2]), Number(m[3])] : null;
};

/// "AGENT VERBs OBJECTS [into COMPOSITE] [on PALLET | to WHERE]": the verb is the first word of
/// the pattern's name (move_object: moves; weld_objects: welds; place_on_pallet: places).
export function actionOf(node, locations) {
  const b = node.bindings || {};
  const verb = node.pattern.split('_')[0];
  const objects = Object.keys(b).filter((k) => /^\?(compound_)?object(_\d+)?$/.test(k)).sort().map((k) => b[k]);
  // A node the planner found no way for has no bindings: its pattern's name is all there is.
  if (!b['?agent'] && objects.length === 0) return node.pattern.replaceAll('_', ' ');
  let words = `${b['?agent'] || 'a robot'} ${verb}s ${objects.join(' and ')}`;
  if (b['?composite']) words += ` into ${b['?composite']}`;
  if (b['?pallet']) {
    words += ` on ${b['?pallet']}`;
  } else if (b['?goal_position']) {
    const p = point(b['?goal_position']);
    const where = p ? locationAt(p, locations) : null;
    words += where ? ` to ${where}` : ` to ${b['?goal_position']}`;
  }
  return words;
}

/// A node of the tree and its children, as list items.
export function treeNode(n, locations) {
  const bindings = Object.entries(n.bindings).map(([k, v]) => `${k}=${v}`);
  return el('li', { 'data-pattern': n.pattern, 'data-level': n.level, 'data-cause': n.cause,
    'data-agent': n.bindings['?agent'], 'data-object': n.bindings['?object'] || n.bindings['?compound_object'] },
    el('span', { class: 'action' }, `${n.order}. ${actionOf(n, locations)}`),
    el('span', { class: 'log-line' }, n.cause ? ` (${n.pattern}, so that ${n.cause} holds)` : ` (${n.pattern})`),
    bindings.length ? el('details', { class: 'bindings' }, el('summary', {}, 'bindings'),
      el('div', { class: 'log-line' }, bindings.join('  '))) : null,
    n.children.length ? el('ul', {}, ...n.children.map((c) => treeNode(c, locations))) : null);
}
