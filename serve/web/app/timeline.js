// The timeline of the shown task's plan: a lane per robot with its steps (done, failed, running,
// still to come), a time axis in simulated seconds, a cursor at now, and what a step is on hover.

import { el } from './dom.js';

/// A step of 1, 2 or 5 times a power of ten giving about `n` ticks over `span` seconds.
function tickStep(span, n = 6) {
  const raw = span / n;
  const p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((k) => k * p).find((s) => s >= raw) ?? 10 * p;
}

/// The wheel over `box` zooms its time axis about the pointer (down: in), a double click shows
/// the whole plan again; wired once.
function wheelZoom(box) {
  if (box.dataset.wheel) return;
  box.dataset.wheel = '1';
  box.addEventListener('wheel', (e) => {
    const track = box.querySelector('.track.axis');
    if (!track || !box.shown) return;
    e.preventDefault();
    const r = track.getBoundingClientRect();
    const [a, b] = box.shown;
    const at = a + Math.min(1, Math.max(0, (e.clientX - r.left) / r.width)) * (b - a);
    const k = e.deltaY > 0 ? 1.25 : 0.8;
    const width = Math.max(0.2, (b - a) * k);
    const from = at - (at - a) * (width / (b - a));
    box.zoom = [from, from + width];
    box.dataset.key = '';
    box.dispatchEvent(new Event('zoom'));
  }, { passive: false });
  box.addEventListener('dblclick', () => {
    box.zoom = null;
    box.dataset.key = '';
    box.dispatchEvent(new Event('zoom'));
  });
}

/// Draws the timeline into `box`. `plan`: the task's latest plan message; `execution`: its
/// latest execution message (if any); `steps`: the step messages seen; `timeS`: simulated now;
/// `info`: the element that says what the step under the pointer is.
export function renderTimeline(box, { plan: p, execution: x, steps: seen, timeS }, info) {
  if (!p) {
    box.replaceChildren();
    box.dataset.key = '';
    return;
  }
  const steps = p.plan.steps;
  if (steps.length === 0) {
    if (box.dataset.key !== 'none') box.replaceChildren(el('p', { class: 'empty' }, 'this plan has no steps'));
    box.dataset.key = 'none';
    return;
  }
  // The steps ended of this task's latest execution (a repair's plan reuses the step ids): from
  // its `execution` once it has ended (what a page that joined later knows), else as they come.
  const ended = [...seen.values()].filter((s) => s.task === p.task);
  const latest = Math.max(0, ...ended.map((s) => s.plan));
  const over = x && x.attempt === p.attempt;  // this plan's execution has ended
  const done = over
    ? new Map(x.steps.map((s) => [s.id, { ...s, step: s.id }]))
    : new Map(ended.filter((s) => s.plan === latest).map((s) => [s.step, s]));
  const all0 = Math.min(...steps.map((s) => s.estimated_start_s), ...[...done.values()].map((s) => s.start_s));
  const all1 = Math.max(...steps.map((s) => s.estimated_end_s), ...[...done.values()].map((s) => s.end_s), all0 + 1);
  wheelZoom(box);
  // The operator's zoom (the wheel over the timeline; a double click shows it all again).
  const z = box.zoom;
  const t0 = z ? Math.max(all0, z[0]) : all0;
  const t1 = z ? Math.min(all1, z[1]) : all1;
  box.shown = [t0, t1];
  const robots = [...new Set(steps.map((s) => s.robot))].sort();
  const span = t1 - t0;
  const at = (t) => `${((t - t0) / span) * 100}%`;
  // Drawn again only when a step or the scale changed; otherwise only the cursor moves (the
  // bars under the pointer stay the same elements).
  const key = JSON.stringify([p.task, p.attempt, t0, t1, box.clientWidth,
    [...done.values()].map((s) => [s.step, s.ok, s.start_s, s.end_s]), over]);
  if (box.dataset.key === key) {
    for (const n of box.querySelectorAll('.now')) {
      n.hidden = !(timeS >= t0 && timeS <= t1);
      n.style.left = at(timeS);
    }
    return;
  }
  box.dataset.key = key;
  box.replaceChildren();
  // The axis: simulated seconds, ticks at round values.
  const axis = el('div', { class: 'track axis' });
  const step = tickStep(span);
  for (let t = Math.ceil(t0 / step) * step; t <= t1 + 1e-9; t += step) {
    axis.append(el('span', { class: 'tick', style: `left:${at(t)}` }, `${+t.toFixed(3)} s`));
  }
  box.append(el('div', { class: 'lane axis-lane' }, el('span', { class: 'name' }, 'time'), axis));
  // Bars narrower than this many pixels carry no text (their name is on hover).
  const trackPx = Math.max(1, box.clientWidth - 64);
  for (const robot of robots) {
    const track = el('div', { class: 'track' });
    // A robot's steps in the plan's order (ids are names, "s10" after "s9": never compared).
    const own = steps.filter((q) => q.robot === robot);
    for (const [i, s] of own.entries()) {
      const d = done.get(s.id);
      const start = d ? d.start_s : s.estimated_start_s;
      const end = d ? d.end_s : s.estimated_end_s;
      // Running: its robot has finished the steps before it and it has not ended.
      const running = !d && !over && [...done.values()].some((q) => q.robot === robot) &&
        own.slice(0, i).every((q) => done.has(q.id));
      const cls = d ? (d.ok ? 'done' : 'failed') : running ? 'running' : '';
      const state = d ? (d.ok ? 'done' : `failed: ${d.reason}`) : running ? 'running' : 'to come';
      const width = Math.max(0.5, ((end - start) / span) * 100);
      const text = `${s.id}: ${robot} ${s.primitive}${s.object ? ' ' + s.object : ''}, ` +
        `${start.toFixed(1)}-${end.toFixed(1)} s${d ? '' : ' (estimated)'}, ${state}`;
      track.append(el('div', {
        class: 'bar ' + cls, 'data-step': s.id, title: text,
        style: `left:${at(start)};width:${width}%`,
        onmouseenter: () => { info.textContent = text; },
      }, (width / 100) * trackPx >= 40 ? s.primitive.replaceAll('_', ' ') : ''));
    }
    track.append(el('div', { class: 'now', style: `left:${at(timeS)}`, hidden: !(timeS >= t0 && timeS <= t1) }));
    box.append(el('div', { class: 'lane', 'data-robot': robot }, el('span', { class: 'name' }, robot), track));
  }
}
