// The operator's page: one WebSocket to `mrs serve` carrying the operator protocol
// (docs/operator-protocol.md), the 3-D view (scene.js), and the panels: requests, tasks, the
// selected task's plan and explanation, a timeline per robot, the event log.

import { CellView } from './scene.js';
import { enableXR } from './xr.js';
import { headline, markerObject } from './requests.js';
import { renderTimeline as renderTimelineOf } from './timeline.js';
import { $, el } from './dom.js';
import { treeNode } from './plan.js';
import { renderTree } from './tree.js';

const params = new URLSearchParams(location.search);
const token = params.get('token') || '';
const operatorName = params.get('operator') || sessionStorage.getItem('mrs-operator') ||
  'operator_' + Math.random().toString(36).slice(2, 6);
sessionStorage.setItem('mrs-operator', operatorName);

// What the page knows, kept from the session's messages.
const model = {
  connected: false,
  canAct: false,
  operator: operatorName,
  timeS: 0,
  tasks: new Map(),      // task -> { task, action, objects, state, detail }
  plans: new Map(),      // task -> the latest plan message
  executions: new Map(), // task -> the latest execution message
  steps: new Map(),      // "task/plan/step" -> step message
  requests: new Map(),   // id -> request (open ones)
  selectedTask: null,
  pinnedTask: false,  // the operator chose the task shown; otherwise the newest is shown
  robots: [],
  parts: new Map(),  // composite id -> the objects it was welded from (from state frames)
  log: [],
  counts: { state: 0, applied: 0, messages: 0 },
  ended: null,
};

let ws = null;
let refs = 0;
function send(message) {
  if (!ws || ws.readyState !== WebSocket.OPEN) return null;
  const ref = 'p' + (++refs);
  ws.send(JSON.stringify({ ...message, ref }));
  return ref;
}

const view = new CellView($('view'), {
  pick: (id) => selectObject(id),
  refused: (id) => refused(id),
  select: (id) => send({ type: 'select', object: id }),
  drag: (id, position) => send({ type: 'drag', object: id, position }),
  release: (id) => send({ type: 'release', object: id }),
  snap: (id, snap, dropped) => showSnap(id, snap, dropped),
});
enableXR(view, $('xr'));

function connect() {
  const scheme = location.protocol === 'https:' ? 'wss:' : 'ws:';
  ws = new WebSocket(`${scheme}//${location.host}/ws${token ? '?token=' + encodeURIComponent(token) : ''}`);
  ws.addEventListener('open', () => {
    model.connected = true;
    send({ type: 'hello', operator: model.operator });
    status();
  });
  ws.addEventListener('message', (e) => {
    let m;
    try { m = JSON.parse(e.data); } catch { return; }
    handle(m);
  });
  ws.addEventListener('close', (e) => {
    model.connected = false;
    status(e.reason || (model.ended ? 'the session ended' : 'disconnected'));
    if (!model.ended) setTimeout(connect, 2000);
  });
}

// State frames are applied once per drawn frame, the newest only: a page that falls behind
// skips frames instead of working off a backlog of old positions.
let newestState = null;
view.beforeFrame = () => {
  if (!newestState) return;
  const m = newestState;
  newestState = null;
  model.counts.applied++;
  model.timeS = m.time_s;
  for (const [id, o] of Object.entries(m.objects)) if (o.parts?.length) model.parts.set(id, o.parts);
  view.setState(m);
};

let messageTime = 0;
let replayWall = null;  // while a history is replayed: when its message was sent

function handle(m) {
  if (window.mrs.onMessage) window.mrs.onMessage(m);  // a test's or a console's look at each message
  if (m.type === 'state') {
    model.counts.state++;
    newestState = m;
    return;
  }
  model.counts.messages++;
  // The log's stamp: the message's own simulated time, else the newest the page has.
  messageTime = typeof m.time_s === 'number' ? m.time_s : model.timeS;
  switch (m.type) {
    case 'history':
      // What was said before this page opened (the server keeps the last `kept`): the log,
      // tasks, plans and steps as they came; the welcome that follows has the cell as it is.
      // After a reconnection it replaces what the page had, so that nothing is written twice.
      model.log.length = 0;
      $('log').replaceChildren();
      model.steps.clear();
      for (const h of m.messages) {
        replayWall = new Date(h.at_unix_s * 1000);
        handle(h.message);
      }
      replayWall = null;
      messageTime = model.timeS;
      addLog('task', `above: what happened before this page opened, ${m.messages.length} message(s) (the server keeps the last ${m.kept})`);
      break;
    case 'connected':
      model.canAct = m.can_act;
      model.told = true;  // whether this page may act
      view.canAct = m.can_act;
      status();
      break;
    case 'welcome':
    case 'scene':
      if (m.type === 'welcome' && typeof m.approval === 'boolean') $('approval').checked = m.approval;
      model.robots = m.robots;
      view.setScene(m);
      for (const t of m.tasks || []) model.tasks.set(t.task, t);
      for (const p of m.plans || []) model.plans.set(p.task, p);
      for (const x of m.executions || []) model.executions.set(x.task, x);
      model.requests.clear();
      for (const r of m.open_requests || []) model.requests.set(r.id, r);
      if (!model.pinnedTask && model.tasks.size) model.selectedTask = Math.max(...model.tasks.keys());
      renderAll();
      break;
    case 'event':
      if (m.kind === 'drag') view.moveWireframe(m.object, m.position);
      addLog('event', `${m.operator} ${m.kind}s ${m.object}`, `${m.operator}/${m.kind}/${m.object}`);
      break;
    case 'event_rejected':
      addLog('rejected', `${m.operator}'s ${m.event} of ${m.object} was rejected: ${m.reason}`);
      break;
    case 'task': {
      const known = model.tasks.get(m.task);
      model.tasks.set(m.task, { ...(known || {}), ...m });
      // A new task is shown unless the operator chose one (a merged drag is no task to show).
      if (model.selectedTask === null || (!known && !model.pinnedTask && m.state !== 'merged')) {
        model.selectedTask = m.task;
        renderPlan();
        renderTimeline();
      }
      // A request's text is logged once, with the request (its id here).
      const detail = (m.detail || '').replace(/^(request \d+):[\s\S]*$/, '$1');
      addLog('task', `task ${m.task} ${m.action} (${m.objects.join(', ')}): ${m.state}${detail ? ' - ' + detail : ''}`);
      renderTasks();
      break;
    }
    case 'plan':
      model.plans.set(m.task, m);
      if (model.selectedTask === null || model.selectedTask === m.task) {
        model.selectedTask = m.task;
        renderPlan();
      }
      renderTimeline();
      break;
    case 'step':
      model.steps.set(`${m.task}/${m.plan}/${m.step}`, m);
      if (!m.ok) addLog('error', `step ${m.step} of ${m.robot} failed: ${m.reason}`);
      renderTimeline();
      break;
    case 'execution':
      model.executions.set(m.task, m);
      if (m.composites.length) addLog('task', `welded: ${m.composites.map((c) => c.id).join(', ')}`);
      renderTimeline();
      break;
    case 'request_opened':
      model.requests.set(m.request.id, m.request);
      addLog('error', `request ${m.request.id} for task ${m.request.task}: ${headlineOf(m.request)}`);
      renderRequests();
      break;
    case 'request_closed':
      model.requests.delete(m.request);
      addLog('task', `request ${m.request} closed: ${m.how}`);
      renderRequests();
      break;
    case 'reply':
      addLog('event', `${m.command}: ${m.detail || 'taken'}`);
      break;
    case 'error':
      addLog('error', m.error);
      break;
    case 'reloaded':
      addLog('task', `reload ${m.reload} in force`);
      break;
    case 'end':
      model.ended = m;
      addLog('task', `the session ended: exit code ${m.exit_code}, ${m.tasks_done} task(s) done`);
      status();
      break;
  }
}

function status(note) {
  const c = $('connection');
  c.textContent = model.connected ? 'live' : (note || 'disconnected');
  c.className = model.connected ? 'ok' : 'bad';
  $('who').textContent = `${model.operator}${model.canAct ? '' : ' (watching: no token)'}`;
  for (const b of ['interrupt', 'reload', 'approval']) $(b).disabled = !model.canAct;
  $('watching').hidden = model.canAct || !model.told;
  if (model.told && !model.canAct) $('hint').textContent = 'Drag empty space to orbit, right-drag to pan, wheel to zoom.';
}

/// A line in the event log; a line with the same `key` as the last one replaces it (a drag is
/// many messages, one line).
function addLog(kind, text, key = null) {
  const log = $('log');
  // Simulated time stands still while nothing moves (operator actions between tasks share a
  // stamp), so the wall-clock time of day is written beside it.
  const now = replayWall || new Date();
  const wall = [now.getHours(), now.getMinutes(), now.getSeconds()].map((v) => String(v).padStart(2, '0')).join(':');
  const line = `${wall} t=${messageTime.toFixed(1)}s ${text}`;
  const last = model.log[model.log.length - 1];
  if (key && last && last.key === key && log.firstChild) {
    log.firstChild.textContent = line;
    return;
  }
  model.log.push({ kind, text, key, t: messageTime, wall });
  if (model.log.length > 300) model.log.shift();
  log.prepend(el('div', { class: 'log-line ' + kind }, line));
  while (log.childElementCount > 300) log.lastChild.remove();
}

/// A press on a part in a page that may not act: the notice says so, louder for a moment.
let refusedTimer = null;
function refused(id) {
  const n = $('watching');
  n.hidden = false;
  n.classList.add('refused');
  n.dataset.refused = String(Number(n.dataset.refused || 0) + 1);
  n.textContent = `This page watches only: ${id} was not moved. Open the address with its token to act.`;
  clearTimeout(refusedTimer);
  refusedTimer = setTimeout(() => n.classList.remove('refused'), 2500);
}

/// What the dragged part snaps to, while it is dragged (and, once dropped, where it went).
function showSnap(id, snap, dropped) {
  const n = $('snap');
  if (dropped) {
    n.hidden = true;
    addLog('event', `${id} snapped: ${dropped.text}`);
    return;
  }
  n.hidden = !snap;
  if (snap) n.textContent = `Snaps: ${snap.text}. Hold Alt to place it freely.`;
}

// The snapping distance: ?snap_cm=N, or the toolbar's field (0: no snapping).
{
  const field = $('snap-cm');
  const given = Number(params.get('snap_cm'));
  if (params.has('snap_cm') && Number.isFinite(given) && given >= 0) field.value = String(given);
  const apply = () => {
    const v = Number(field.value);
    view.snapper.distanceM = Number.isFinite(v) && v > 0 ? v / 100 : 0;
  };
  field.addEventListener('change', apply);
  apply();
}

function selectObject(id) {
  model.inspectRobot = null;
  view.select(id);
  renderInspector(true);
  for (const t of model.tasks.values()) {
    if (t.objects.includes(id) || t.objects.some((o) => (model.parts.get(id) ?? []).includes(o))) {
      model.selectedTask = t.task;
    }
  }
  renderTasks();
  renderPlan();
}

// ---- panels

/// The selected object: its kind, where its wireframe and its solid are, its task; the
/// wireframe's box centre can be typed and placed. `rebuild`: a new selection (else only the
/// numbers change, and never under the operator's typing).
function renderInspector(rebuild = false) {
  const box = $('inspector');
  const id = view.selected;
  const entry = id ? view.objects.get(id) : null;
  if (!entry && model.inspectRobot && view.robots.has(model.inspectRobot)) {
    renderRobotInspector(box, model.inspectRobot, rebuild);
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
      renderInspector(true);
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
/// each joint's value (radians and degrees; metres for a prismatic joint).
function renderRobotInspector(box, id, rebuild) {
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
  const rows = (spec?.joints || []).map((j, i) => {
    const v = r.q ? r.q[i] : 0;
    const value = kinds[i] === 'prismatic' ? `${v.toFixed(3)} m` : `${v.toFixed(3)} rad (${(v * 180 / Math.PI).toFixed(1)}°)`;
    return el('tr', { 'data-joint': j }, el('td', {}, j), el('td', {}, value));
  });
  box.querySelector('table.joints').replaceChildren(...rows);
}

// Arrow keys nudge the selected wireframe on the floor, as the screen shows it (Shift: finer).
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
  renderInspector(true);
});

function renderAll() {
  renderRequests();
  renderTasks();
  renderPlan();
  renderTimeline();
}

function renderTasks() {
  const box = $('tasks');
  box.replaceChildren();
  if (model.tasks.size === 0) box.append(el('p', { class: 'empty' }, 'none yet: drag a part'));
  for (const t of [...model.tasks.values()].sort((a, b) => a.task - b.task)) {
    box.append(el('div', {
      class: 'task' + (t.task === model.selectedTask ? ' selected' : ''),
      'data-task': t.task,
      'data-state': t.state,
      onclick: () => { model.selectedTask = t.task; model.pinnedTask = true; renderTasks(); renderPlan(); renderTimeline(); },
    }, el('span', { class: 'state ' + t.state }, t.state.replaceAll('_', ' ')),
    `#${t.task} ${t.action}`, el('div', { class: 'log-line' }, t.objects.join(', '))));
  }
}

function renderPlan() {
  const box = $('plan');
  box.replaceChildren();
  const p = model.plans.get(model.selectedTask);
  $('plan-title').textContent = p ? `task ${p.task}, attempt ${p.attempt}${p.origin ? ' (' + p.origin + ')' : ''}` : '';
  if (!p) {
    box.append(el('p', { class: 'empty' }, model.selectedTask ? 'not planned yet' : 'select a task'));
    return;
  }
  const plan = p.plan;
  box.append(el('div', { class: 'log-line' },
    `${plan.status}, estimated makespan ${plan.estimated_makespan_s.toFixed(1)} s, ${plan.steps.length} steps` +
    (p.repairs ? `; repairs: ${p.repairs}` : '')));
  box.append(el('ul', { id: 'plan-tree' }, treeNode(plan.tree, view.locations.map((l) => l.spec))));
  const checks = el('details', {}, el('summary', {}, `explanation (${plan.explanation.length} checks)`));
  for (const e of plan.explanation) {
    checks.append(el('div', { class: 'check' },
      el('span', { class: e.holds ? 'held' : 'failed' }, e.holds ? 'holds ' : 'fails '),
      `${e.pattern} ${e.constraint}`,
      e.detail ? el('span', { class: 'log-line' }, ` ${e.detail}`) : null,
      e.rule ? el('span', { class: 'log-line' }, ` rule ${e.rule} -> ${e.solution}`) : null));
  }
  box.append(checks);
  if (plan.failure) box.append(el('div', { class: 'bad' }, plan.failure));
}

function renderTimeline() {
  renderTimelineOf($('timeline'), { plan: model.plans.get(model.selectedTask),
    execution: model.executions.get(model.selectedTask), steps: model.steps, timeS: model.timeS }, $('timeline-info'));
}

// ---- requests: in the panel, and a marker at the object they concern

function answers(r) {
  const buttons = [];
  const act = (m) => () => send(m);
  const disabled = !model.canAct;
  for (const a of r.accepts) {
    if (a === 'retry') buttons.push(el('button', { disabled, 'data-answer': 'retry', onclick: act({ type: 'retry', request: r.id }) }, 'Retry'));
    if (a === 'robot_available') {
      // Offer the robots that are out (and, failing that, those the request names).
      const out = [...view.robots].filter(([, q]) => !q.available).map(([id]) => id);
      const named = r.objects.filter((o) => model.robots.some((q) => q.id === o));
      for (const robot of (out.length ? out : named)) {
        buttons.push(el('button', { disabled, 'data-answer': 'robot_available', 'data-robot': robot,
          onclick: act({ type: 'robot_available', robot, request: r.id }) }, `${robot} available`));
      }
    }
    if (a === 'bypass' && r.bypassable) {
      buttons.push(el('button', { disabled, onclick: act({ type: 'bypass', request: r.id, constraint: r.constraint }) }, `Bypass ${r.constraint}`));
    }
    if (a === 'cancel') buttons.push(el('button', { disabled, onclick: act({ type: 'cancel', request: r.id }) }, 'Cancel task'));
    if (a === 'reject') buttons.push(el('button', { disabled, onclick: act({ type: 'reject', request: r.id, replan: true }) }, 'Reject, plan again'));
  }
  const proposals = (r.proposals || []).map((p) => el('div', { class: 'proposal' },
    `#${p.rank}: ${p.makespan_s.toFixed(1)} s, ${p.robots.join(', ')}, ${p.steps} steps`,
    p.differences && p.differences.length ? el('div', { class: 'log-line' }, p.differences.join('; ')) : null,
    el('div', {}, el('button', { class: 'primary', disabled, 'data-answer': 'approve', 'data-rank': p.rank,
      onclick: act({ type: 'approve', request: r.id, alternative: p.rank }) }, `Approve #${p.rank}`))));
  return { buttons, proposals };
}

/// A request in the requests panel: its headline, the answers, and the session's details
/// (constraint, search, chain) folded below.
function requestCard(r) {
  const { buttons, proposals } = answers(r);
  const details = el('details', { class: 'details' }, el('summary', {}, 'details'),
    el('div', { class: 'log-line' }, `${r.kind.replaceAll('_', ' ')}, task ${r.task} ${r.action}` +
      (r.pattern ? `, pattern ${r.pattern}` : '') + (r.constraint ? `, constraint ${r.constraint}` : '') +
      (r.variable ? `, variable ${r.variable}` : '')),
    el('div', { class: 'message' }, r.message),
    r.chain && r.chain.length ? el('div', { class: 'log-line' }, `repairs that led here: ${r.chain.join(' > ')}`) : null);
  return el('div', { class: 'request', 'data-request': r.id, 'data-kind': r.kind },
    el('div', { class: 'headline' }, el('strong', {}, `${r.id}. `), headlineOf(r)),
    ...proposals,
    el('div', { class: 'answers' }, ...buttons),
    details);
}

const headlineOf = (r) => headline(r, view.robots);

function renderRequests() {
  const box = $('requests');
  box.replaceChildren();
  if (model.requests.size === 0) box.append(el('p', { class: 'empty' }, 'none open'));
  for (const r of model.requests.values()) box.append(requestCard(r));
  // In the view, a small marker at what each request is about; a click there looks at it.
  const layer = $('markers');
  layer.replaceChildren();
  for (const r of model.requests.values()) {
    const id = markerObject(r, view.robots, view.objects);
    if (!id) continue;
    layer.append(el('button', { class: 'marker', 'data-request': r.id, 'data-object': id,
      title: `request ${r.id}: ${headlineOf(r)} (click to look at ${id})`,
      onclick: () => view.focus(id) }, `! ${r.id}`));
  }
  placeMarkers();
}

/// Each request's marker stands just above the object it is about (a robot: its tool).
function placeMarkers() {
  const box = $('view').getBoundingClientRect();
  for (const m of $('markers').children) {
    const p = view.anchorOf(m.dataset.object, true);
    const s = p ? view.screenOf(p) : null;
    m.hidden = !s;
    if (!s) continue;
    m.style.left = `${s.x - box.left}px`;
    m.style.top = `${s.y - box.top}px`;
  }
}

view.onFrame = () => {
  placeMarkers();
  $('clock').textContent = `t = ${model.timeS.toFixed(1)} s`;
};
setInterval(() => { renderTimeline(); renderInspector(); renderTree($('tree'), view, pickInTree); }, 250);

/// A name clicked in the scene tree: the object is selected (a robot is shown in the Selected
/// panel), and the camera turns to it.
function pickInTree(kind, id) {
  if (kind === 'robot') {
    model.inspectRobot = id;
    view.select(null);
    renderInspector(true);
  } else {
    model.inspectRobot = null;
    selectObject(id);
  }
  view.focus(id);
}

for (const b of document.querySelectorAll('#camera button')) b.addEventListener('click', () => view.look(b.dataset.look));

$('interrupt').addEventListener('click', () => {
  const t = model.tasks.get(model.selectedTask);
  if (t) send({ type: 'interrupt', task: t.task, then: 'ask' });
});
$('reload').addEventListener('click', () => send({ type: 'reload' }));
$('approval').addEventListener('change', (e) => send({ type: 'approval', on: e.target.checked }));

// For tests and for the curious: what the page knows, and where things are on screen.
window.mrs = {
  model,
  view,
  screenOf: (p) => view.screenOf(p),
  objectScreen: (id, which = 'wire') => {
    const c = view.objectCentre(id, which);
    return c ? view.screenOf(c) : null;
  },
  locationScreen: (name, offset = [0, 0, 0]) => {
    const l = view.locations.find((q) => q.spec.name === name);
    if (!l) return null;
    const [x, y] = l.spec.center;
    return view.screenOf([x + offset[0], y + offset[1], l.floorZ + offset[2]]);
  },
};

status();
connect();
