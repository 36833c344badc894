// Requests in the operator's words, in the requests panel and as a small marker in the view:
// the headline, one sentence saying what happened and what the operator can do, made from the
// request's own fields (its kind, the message its pattern's `ask_user` wrote, the robots it
// names, the answers it accepts); the session's wording of the constraint and the search is
// kept, folded below it.

import { $, el } from './dom.js';

// A sentence starts with a capital, unless it starts with a name (robot_3 stays robot_3).
const sentence = (s) => {
  const t = s.trim().replace(/[.;:,\s]+$/, '');
  return !t || /^\S*[_\d]/.test(t) ? t : t[0].toUpperCase() + t.slice(1);
};

/// What the operator can do, from the answers the request accepts, as the end of a sentence.
function whatToDo(r, { outRobots, told }) {
  const ways = [];
  if (r.accepts.includes('robot_available') && outRobots.length) {
    ways.push(outRobots.length === 1 ? 'mark it available' : 'mark them available');
  } else if (r.accepts.includes('retry')) {
    // The pattern's sentence may say already what to change (`told`).
    ways.push(told ? 'then press Retry' : 'change the cell and press Retry');
  }
  if (r.accepts.includes('bypass') && r.bypassable) ways.push(`bypass ${r.constraint}`);
  if (r.accepts.includes('approve')) ways.push('approve one of the plans');
  if (r.accepts.includes('reject')) ways.push('reject it');
  if (r.accepts.includes('cancel')) ways.push('cancel the task');
  if (ways.length === 0) return '';
  const last = ways.pop();
  return ways.length ? `${ways.join(', ')}, or ${last}` : last;
}

/// The headline of request `r`. `robots`: id -> { available } as the view has them now.
export function headline(r, robots) {
  const named = r.objects.filter((o) => robots.has(o));
  const outRobots = named.filter((o) => !robots.get(o).available);
  const task = `task ${r.task} (${r.action})`;
  // The message is "WHAT [(THE CHECK'S DETAIL)] [[THE SEARCH]]": the pattern's words come first.
  const first = (r.message || '').split('\n')[0].replace(/\s*\[[^\]]*\]\s*$/, '').replace(/\s*\([^()]*\)\s*$/, '');
  let what;
  let told = false;
  if (r.kind === 'approval') {
    const n = (r.proposals || []).length;
    what = `The plan for ${task} waits for your approval (${n} plan${n === 1 ? '' : 's'} ranked below)`;
  } else if (r.kind === 'interrupted') {
    what = `${sentence(task)} was interrupted; its robots keep what they hold`;
  } else if (outRobots.length) {
    what = `${outRobots.join(' and ')} ${outRobots.length === 1 ? 'is' : 'are'} out of service`;
  } else if (r.kind === 'execution_failed') {
    what = `${sentence(task)} failed while executing: ${first || 'a step failed'}`;
  } else if (first && !/ finds no value of /.test(first)) {
    // The pattern's own sentence for the operator (its `ask_user`).
    what = sentence(first);
    told = /;/.test(first);
  } else {
    what = `${sentence(task)} cannot be planned: ${r.constraint || 'a constraint'} holds for no choice`;
  }
  const todo = whatToDo(r, { outRobots, told });
  return `${sentence(what)}. ${todo ? sentence(todo) + '.' : ''}`.trim();
}

/// The object a request is about, where its marker stands in the view: a robot that is out,
/// else the first of its objects the view shows.
export function markerObject(r, robots, objects) {
  const out = r.objects.find((o) => robots.has(o) && !robots.get(o).available);
  if (out) return out;
  return r.objects.find((o) => objects.has(o)) ?? r.objects.find((o) => robots.has(o)) ?? null;
}

function answers({ model, view, send }, r) {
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
function requestCard(ctx, r) {
  const { buttons, proposals } = answers(ctx, r);
  const details = el('details', { class: 'details' }, el('summary', {}, 'details'),
    el('div', { class: 'log-line' }, `${r.kind.replaceAll('_', ' ')}, task ${r.task} ${r.action}` +
      (r.pattern ? `, pattern ${r.pattern}` : '') + (r.constraint ? `, constraint ${r.constraint}` : '') +
      (r.variable ? `, variable ${r.variable}` : '')),
    el('div', { class: 'message' }, r.message),
    r.chain && r.chain.length ? el('div', { class: 'log-line' }, `repairs that led here: ${r.chain.join(' > ')}`) : null);
  return el('div', { class: 'request', 'data-request': r.id, 'data-kind': r.kind },
    el('div', { class: 'headline' }, el('strong', {}, `${r.id}. `), headline(r, ctx.view.robots)),
    ...proposals,
    el('div', { class: 'answers' }, ...buttons),
    details);
}

export function renderRequests(ctx) {
  const { model, view } = ctx;
  const box = $('requests');
  box.replaceChildren();
  if (model.requests.size === 0) box.append(el('p', { class: 'empty' }, 'none open'));
  for (const r of model.requests.values()) box.append(requestCard(ctx, r));
  // In the view, a small marker at what each request is about; a click there looks at it.
  const layer = $('markers');
  layer.replaceChildren();
  for (const r of model.requests.values()) {
    const id = markerObject(r, view.robots, view.objects);
    if (!id) continue;
    layer.append(el('button', { class: 'marker', 'data-request': r.id, 'data-object': id,
      title: `request ${r.id}: ${headline(r, view.robots)} (click to look at ${id})`,
      onclick: () => view.focus(id) }, `! ${r.id}`));
  }
  placeMarkers(view);
}

/// Each request's marker stands just above the object it is about (a robot: its tool).
export function placeMarkers(view) {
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
