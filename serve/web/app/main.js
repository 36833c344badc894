// The operator's page: one WebSocket to `mrs serve` carrying the operator protocol
// (docs/operator-protocol.md), what the page knows from its messages (the model), the event log,
// the tasks and plan panels, and the wiring of the page's modules: the 3-D view and its drags
// (scene.js, snap.js, xr.js), requests (requests.js), the Selected panel and the keys
// (inspector.js), the plan tree's words (plan.js), the timeline (timeline.js), the scene tree
// (tree.js).

import { CellView } from './scene.js';
import { enableXR } from './xr.js';
import { headline, placeMarkers as placeMarkersOf, renderRequests as renderRequestsOf } from './requests.js';
import { renderTimeline as renderTimelineOf } from './timeline.js';
import { $, el } from './dom.js';
import { treeNode } from './plan.js';
import { renderTree } from './tree.js';
import { nudgeWithKeys, renderInspector as renderInspectorOf } from './inspector.js';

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
  netStates: new Map(),  // object -> { net, state }: where it is in its task net (object_state)
  selectedTask: null,
  pinnedTask: false,  // the operator chose the task shown; otherwise the newest is shown
  inspectRobot: null,  // the robot the Selected panel shows (picked in the scene tree), if any
  robots: [],
  parts: new Map(),  // composite id -> the objects it was welded from (from state frames)
  log: [],
  counts: { state: 0, applied: 0, messages: 0 },
  // How old each drawn state was, from its frame's arrival to its drawing (ms; the last 10,000):
  // the page's lag behind the newest frame, which bench/bench_page.mjs reads.
  displayLagMs: [],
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
  drag: (id, position, yaw) => send({ type: 'drag', object: id, position, ...(typeof yaw === 'number' ? { yaw_rad: yaw } : {}) }),
  release: (id) => send({ type: 'release', object: id }),
  snap: (id, snap, dropped) => showSnap(id, snap, dropped),
  overlap: (all, id) => showOverlap(all, id),
});

/// Where wireframes overlap under the pointer: which are there, which a press takes, and that
/// Tab takes the next.
function showOverlap(all, id) {
  const n = $('picks');
  n.hidden = all.length < 2;
  if (all.length < 2) return;
  n.replaceChildren('Here: ', ...all.flatMap((o, i) => [i ? ', ' : '', o === id ? el('strong', {}, o) : o]),
    '. A press takes the one in bold; Tab: the next.');
}

document.addEventListener('keydown', (e) => {
  // Only while the pointer is over overlapping wireframes: Tab moves the focus otherwise.
  if (e.key !== 'Tab' || e.target.closest?.('input, textarea, select')) return;
  if (view.cyclePick()) e.preventDefault();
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
let drawnArrival = null;  // when the state being drawn arrived (performance.now())
view.beforeFrame = () => {
  if (!newestState) return;
  const m = newestState;
  newestState = null;
  drawnArrival = m.arrivedMs;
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
    m.arrivedMs = performance.now();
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
      model.netStates.clear();
      for (const o of m.object_states || []) model.netStates.set(o.object, o);
      if (!model.pinnedTask && model.tasks.size) model.selectedTask = Math.max(...model.tasks.keys());
      renderAll();
      break;
    case 'event':
      if (m.kind === 'drag') view.moveWireframe(m.object, m.position, m.yaw_rad, m.operator === model.operator ? m.ref : undefined);
      addLog('event', `${m.operator} ${m.kind}s ${m.object}`, `${m.operator}/${m.kind}/${m.object}`);
      break;
    case 'object_state':
      for (const g of m.gone || []) model.netStates.delete(g);
      model.netStates.set(m.object, m);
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
      if (m.ref) view.refusedRef(m.ref);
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

$('timeline').addEventListener('zoom', () => renderTimeline());

const inspectorContext = () => ({ model, view, refused });
const renderInspector = (rebuild = false) => renderInspectorOf(inspectorContext(), rebuild);
nudgeWithKeys(inspectorContext());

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

const requestContext = () => ({ model, view, send });
const headlineOf = (r) => headline(r, view.robots);
const renderRequests = () => renderRequestsOf(requestContext());
const placeMarkers = () => placeMarkersOf(view);

view.onFrame = () => {
  if (drawnArrival !== null) {
    model.displayLagMs.push(performance.now() - drawnArrival);
    if (model.displayLagMs.length > 10000) model.displayLagMs.shift();
    drawnArrival = null;
  }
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
