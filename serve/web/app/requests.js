// Requests in the operator's words: the headline, one sentence saying what happened and what
// the operator can do, made from the request's own fields (its kind, the message its pattern's
// `ask_user` wrote, the robots it names, the answers it accepts); the session's wording of the
// constraint and the search is kept, folded below it.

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
