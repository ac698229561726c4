// The learning agent's sections, drawn from the per-trial AgentTrialRecord (log.proto
// TrialRecord.agent, in the page's data as trial.agent) that the MoMP and CrKR agents write:
//   - the hitting manifold of the paper's Fig. 10: the planned hitting points on the virtual
//     hitting plane (hit_position_m x and z, seen from the robot), coloured by the dominant
//     primitive, before training and after;
//   - primitive usage (how often each primitive dominated, per phase) and pruning (active
//     primitives over trials, the pruned fraction at the end);
//   - CrKR: the cost and the hit rate over trials.
// Everything drawn is mirrored in the returned objects (window.ttsimReport.hitting, .usage,
// .charts) for the browser tests.
import uPlot from 'uplot';
import { phaseOrder } from './curves.js';

const NS = 'http://www.w3.org/2000/svg';
// How many primitives get their own colour on the maps; the rest are grey.
export const kTopPrimitives = 6;
const kTopColours = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b'];
const kOtherColour = '#b0b0b0';

/// The colour of primitive `id` on every map, given the most dominant ones (`top`).
export function primitiveColour(id, top) {
  const k = top.indexOf(id);
  return k >= 0 ? kTopColours[k] : kOtherColour;
}

function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function svg(tag, attrs) {
  const e = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}

/// Every trial that has an agent record, with its run (seed) and position in that run.
export function agentTrials(data) {
  const out = [];
  data.runs.forEach((r, ri) => r.trials.forEach((t, k) => {
    if (t.agent) out.push({ run: ri, seed: r.seed, k, t, a: t.agent });
  }));
  return out;
}

/// The primitives that dominated most often (count descending, then id), at most n.
export function topPrimitives(trials, n = kTopPrimitives) {
  const counts = new Map();
  for (const { a } of trials) {
    if (a.dominant === null || a.dominant === undefined) continue;
    counts.set(a.dominant, (counts.get(a.dominant) ?? 0) + 1);
  }
  return [...counts.entries()].sort((x, y) => y[1] - x[1] || x[0] - y[0]).slice(0, n).map(([id, c]) => ({ id, count: c }));
}

/// "Before" and "after" training: the first and last study phase that has hitting points; in
/// a one-phase run, its first and last quarter of trials (by trial index).
export function beforeAfter(data, trials) {
  const withHit = trials.filter((x) => x.a.hit && x.a.dominant !== null && x.a.dominant !== undefined);
  const phases = phaseOrder(data.runs, data.phases).filter((ph) => withHit.some((x) => x.t.phase === ph));
  if (phases.length >= 2) {
    const first = phases[0], last = phases[phases.length - 1];
    return {
      split: 'phase',
      groups: [
        { id: 'before', label: `before training: phase "${first}"`, trials: withHit.filter((x) => x.t.phase === first) },
        { id: 'after', label: `after training: phase "${last}"`, trials: withHit.filter((x) => x.t.phase === last) },
      ],
    };
  }
  const n = Math.max(...data.runs.map((r) => r.trials.length), 0);
  const q = Math.max(1, Math.floor(n / 4));
  return {
    split: 'trials',
    groups: [
      { id: 'before', label: `before training: trials 1–${q}`, trials: withHit.filter((x) => x.k < q) },
      { id: 'after', label: `after training: trials ${n - q + 1}–${n}`, trials: withHit.filter((x) => x.k >= n - q) },
    ],
  };
}

export function drawHittingMaps(parent, data) {
  const out = { panels: [], top: [], split: null };
  if (!parent) return out;
  const trials = agentTrials(data);
  const head = el('h3', {}, 'Hitting points of the dominant primitives, before and after training');
  parent.appendChild(head);
  if (!trials.length) {
    parent.appendChild(el('p', { class: 'absent' },
      'No trial has a learning agent\'s record (TrialRecord.agent): no hitting points to draw. A MoMP or CrKR ' +
      'agent writes them; the analytic player does not.'));
    return out;
  }
  if (!trials.some((x) => x.a.dominant !== null && x.a.dominant !== undefined)) {
    parent.appendChild(el('p', { class: 'absent' },
      'The agent records no dominant primitive (a CrKR agent generalises one stroke, it mixes no library): ' +
      'there is no map of the dominant primitives to draw.'));
    return out;
  }
  const top = topPrimitives(trials.filter((x) => x.a.hit));
  out.top = top.map((p) => p.id);
  const colourOf = (id) => primitiveColour(id, out.top);
  const ba = beforeAfter(data, trials);
  out.split = ba.split;
  parent.appendChild(el('p', { class: 'note' },
    'Each point is a trial\'s planned hitting point on the virtual hitting plane (hit_position_m, x and z), seen from ' +
    `the robot; its colour is the trial's dominant primitive (largest mixture coefficient). The ${out.top.length} ` +
    'primitives that dominated most often have their own colours, the others are grey. ' +
    (ba.split === 'phase' ? 'Before: the first study phase; after: the last.' : 'This run has one study phase: before is its first quarter of trials, after its last.')));
  // One scale for both panels: the extent of every hitting point, and the table top's edge.
  const g = data.geometry;
  const topZ = g.table_height_m - g.base_height_m;
  const all = trials.filter((x) => x.a.hit).map((x) => x.a.hit);
  let xmin = Math.min(-g.table_width_m / 2, ...all.map((p) => p[0]));
  let xmax = Math.max(g.table_width_m / 2, ...all.map((p) => p[0]));
  let zmin = Math.min(topZ, ...all.map((p) => p[2]));
  let zmax = Math.max(topZ + 0.3, ...all.map((p) => p[2]));
  const padX = 0.1 * (xmax - xmin) + 0.05, padZ = 0.1 * (zmax - zmin) + 0.05;
  xmin -= padX; xmax += padX; zmin -= padZ; zmax += padZ;
  const scale = Math.min(360 / (xmax - xmin), 300 / (zmax - zmin));
  const Wpx = (xmax - xmin) * scale, Hpx = (zmax - zmin) * scale;
  // Seen from the robot (looking along -y, z up), world +x is to the left.
  const sx = (x) => ((xmax - x) * scale).toFixed(2);
  const sz = (z) => ((zmax - z) * scale).toFixed(2);
  const wrap = el('div', { class: 'maps' });
  parent.appendChild(wrap);
  for (const grp of ba.groups) {
    const box = el('div', { class: 'map hit-map', id: `hitmap-${grp.id}` });
    box.appendChild(el('div', { class: 'title' }, `${grp.label} (${grp.trials.length} hitting points` +
      (data.runs.length > 1 ? ` over ${data.runs.length} seeds)` : ')')));
    box.appendChild(el('div', { class: 'note' }, 'seen from the robot: +x to the left, +z up [m]'));
    const s = svg('svg', { width: Wpx.toFixed(0), height: Hpx.toFixed(0), viewBox: `0 0 ${Wpx.toFixed(2)} ${Hpx.toFixed(2)}`, 'data-group': grp.id });
    s.appendChild(svg('rect', { x: 0, y: 0, width: Wpx.toFixed(2), height: Hpx.toFixed(2), fill: '#fbfcfd', stroke: '#d6dbe3' }));
    // The table top's height across its width, for reference.
    s.appendChild(svg('line', { x1: sx(g.table_width_m / 2), y1: sz(topZ), x2: sx(-g.table_width_m / 2), y2: sz(topZ), stroke: '#1f5f9e', 'stroke-width': 3 }));
    const tl = svg('text', { x: (Number(sx(g.table_width_m / 2)) + 2).toFixed(2), y: (Number(sz(topZ)) - 4).toFixed(2), 'font-size': 10, fill: '#1f5f9e' });
    tl.textContent = 'table top (height, across its width)';
    s.appendChild(tl);
    const by = {};
    // Grey first, so the coloured points stay on top.
    const ordered = [...grp.trials].sort((p, q) => (out.top.includes(p.a.dominant) ? 1 : 0) - (out.top.includes(q.a.dominant) ? 1 : 0));
    for (const x of ordered) {
      const id = x.a.dominant;
      by[id] = (by[id] ?? 0) + 1;
      const c = svg('circle', { cx: sx(x.a.hit[0]), cy: sz(x.a.hit[2]), r: 4, fill: colourOf(id), 'fill-opacity': 0.85,
        stroke: '#ffffff', 'stroke-width': 0.6, class: 'pt-hit', 'data-primitive': id, 'data-trial': x.t.i });
      c.appendChild(svg('title', {})).textContent =
        `trial ${x.t.i}: primitive ${id}, hit at (${x.a.hit.map((v) => v.toFixed(3)).join(', ')}) m`;
      s.appendChild(c);
    }
    // Ticks every 0.25 m.
    for (let v = Math.ceil(xmin / 0.25) * 0.25; v <= xmax; v += 0.25) {
      const t = svg('text', { x: sx(v), y: 11, 'font-size': 9, fill: '#777777', 'text-anchor': 'middle' });
      t.textContent = `x ${v.toFixed(2)}`;
      s.appendChild(t);
    }
    for (let v = Math.ceil(zmin / 0.25) * 0.25; v <= zmax; v += 0.25) {
      const t = svg('text', { x: 3, y: sz(v), 'font-size': 9, fill: '#777777' });
      t.textContent = `z ${v.toFixed(2)}`;
      s.appendChild(t);
    }
    box.appendChild(s);
    wrap.appendChild(box);
    out.panels.push({ id: grp.id, label: grp.label, points: grp.trials.length, byPrimitive: by });
  }
  const legend = el('div', { class: 'legend', id: 'hitmap-legend' });
  top.forEach((p, k) => {
    const span = el('span');
    const i = el('i');
    i.style.background = kTopColours[k];
    span.append(i, document.createTextNode(`primitive ${p.id} (dominant in ${p.count} trial${p.count === 1 ? '' : 's'})`));
    legend.appendChild(span);
  });
  const others = new Set(trials.filter((x) => x.a.hit && x.a.dominant !== null && !out.top.includes(x.a.dominant)).map((x) => x.a.dominant));
  if (others.size) {
    const span = el('span');
    const i = el('i');
    i.style.background = kOtherColour;
    span.append(i, document.createTextNode(`${others.size} other primitive${others.size > 1 ? 's' : ''}`));
    legend.appendChild(span);
  }
  parent.appendChild(legend);
  return out;
}

// A small uPlot line chart; returns what the tests read (points: non-null values of the
// first series).
function lineChart(parent, id, title, xLabel, yLabel, x, series) {
  const box = el('div', { class: 'chart', id });
  box.appendChild(el('div', { class: 'title' }, title));
  parent.appendChild(box);
  const opts = {
    width: 600,
    height: 260,
    series: [{ label: xLabel }, ...series.map((s) => {
      const o = { label: s.label, stroke: s.colour, width: s.width ?? 2, points: { show: !!s.points, size: 4, fill: s.colour } };
      if (s.points) o.paths = () => null;  // dots only
      return o;
    })],
    scales: { x: { time: false } },
    axes: [{ label: xLabel }, { label: yLabel }],
    legend: { show: true },
    cursor: { drag: { x: false, y: false } },
  };
  const plot = new uPlot(opts, [x, ...series.map((s) => s.values)], box);
  return { points: series[0].values.filter((v) => v !== null && v !== undefined).length, series: series.length + 1, plot };
}

function trailingMean(values, w) {
  const out = [];
  for (let k = 0; k < values.length; ++k) {
    const win = values.slice(Math.max(0, k - w + 1), k + 1).filter((v) => v !== null);
    out.push(win.length ? win.reduce((a, b) => a + b, 0) / win.length : null);
  }
  return out;
}

/// Primitive usage (per phase) and pruning from the agent records. Returns null when no trial
/// has one (the page then falls back to the "<agent>.primitive" metric, usage.js).
export function drawAgentUsage(parent, data, charts) {
  const trials = agentTrials(data);
  // Without a dominant primitive in any record (CrKR alone) the metric-based section says so.
  if (!parent || !trials.some((x) => x.a.dominant !== null && x.a.dominant !== undefined)) return null;
  const out = { source: 'agent', rows: 0, counts: {}, phases: [], pruned: null, prunedFraction: null, active: null };
  const phases = phaseOrder(data.runs, data.phases).filter((ph) => trials.some((x) => x.t.phase === ph));
  out.phases = phases;
  parent.appendChild(el('h3', {}, 'How often each primitive dominated'));
  const counts = new Map();
  for (const { t, a } of trials) {
    if (a.dominant === null || a.dominant === undefined) continue;
    if (!counts.has(a.dominant)) counts.set(a.dominant, new Map());
    const m = counts.get(a.dominant);
    m.set(t.phase, (m.get(t.phase) ?? 0) + 1);
  }
  const table = el('table', { id: 'usage-table' });
  const head = table.insertRow();
  for (const h of ['primitive', ...phases.map((ph) => `trials in "${ph}"`), 'all']) head.appendChild(el('th', {}, h));
  const ids = [...counts.keys()].sort((x, y) => {
    const tx = [...counts.get(x).values()].reduce((a, b) => a + b, 0), ty = [...counts.get(y).values()].reduce((a, b) => a + b, 0);
    return ty - tx || x - y;
  });
  for (const id of ids) {
    const row = table.insertRow();
    row.dataset.primitive = String(id);
    row.insertCell().textContent = String(id);
    let sum = 0;
    out.counts[id] = {};
    for (const ph of phases) {
      const n = counts.get(id).get(ph) ?? 0;
      out.counts[id][ph] = n;
      sum += n;
      const c = row.insertCell();
      c.className = 'num';
      c.textContent = String(n);
    }
    const c = row.insertCell();
    c.className = 'num';
    c.textContent = String(sum);
    ++out.rows;
  }
  const noDominant = trials.filter((x) => x.a.dominant === null || x.a.dominant === undefined).length;
  parent.appendChild(el('p', { class: 'note' },
    `From ${trials.length} agent records${data.runs.length > 1 ? ` over ${data.runs.length} seeds` : ''}, most used first` +
    (noDominant ? `; ${noDominant} trial(s) ran no primitive (refused or not executed) and are not counted.` : '.')));
  parent.appendChild(table);

  // Pruning: active primitives after each trial.
  parent.appendChild(el('h3', {}, 'Pruning'));
  const withActive = trials.filter((x) => x.a.active !== null && x.a.active !== undefined);
  if (!withActive.length) {
    parent.appendChild(el('p', { class: 'absent' }, 'The agent records no active_primitives: it does not prune (CrKR alone has no library).'));
    return out;
  }
  const n = Math.max(...data.runs.map((r) => r.trials.length));
  const x = Array.from({ length: n }, (_, i) => i + 1);
  const series = data.runs.map((r, ri) => ({
    label: data.runs.length > 1 ? `seed ${r.seed}` : 'active primitives',
    colour: ['#2457a6', '#c0392b', '#27ae60', '#8e44ad', '#d35400', '#16a085'][ri % 6],
    values: x.map((_, k) => (r.trials[k] && r.trials[k].agent && r.trials[k].agent.active !== null ? r.trials[k].agent.active : null)),
  }));
  const chartsBox = el('div', { class: 'charts' });
  parent.appendChild(chartsBox);
  charts['chart-active'] = lineChart(chartsBox, 'chart-active', 'Active primitives after each trial (library size minus pruned)',
    'trial', 'active primitives', x, series);
  out.active = withActive.length;
  // The end of each run: its last record with a library size.
  const ends = data.runs.map((r) => [...r.trials].reverse().find((t) => t.agent && t.agent.active !== null && t.agent.library_size !== null)).filter(Boolean);
  if (ends.length) {
    const frac = ends.map((t) => (t.agent.library_size - t.agent.active) / t.agent.library_size);
    out.prunedFraction = frac.reduce((a, b) => a + b, 0) / frac.length;
    out.pruned = ends.map((t) => t.agent.library_size - t.agent.active);
    const prunedIds = trials.flatMap((x) => x.a.pruned_now).length;
    const e0 = ends[0].agent;
    parent.appendChild(el('p', { id: 'pruned-summary' },
      (ends.length === 1
        ? `At the end: ${e0.active} of ${e0.library_size} primitives active, ${e0.library_size - e0.active} pruned ` +
          `(${(100 * out.prunedFraction).toFixed(1)} %).`
        : `At the end, pruned fraction ${(100 * out.prunedFraction).toFixed(1)} % (mean over ${ends.length} seeds).`) +
      ` ${prunedIds} pruning event(s) recorded (pruned_now). The paper pruned ≈27 % of 300 primitives in 1000 trials (§3.3.1).`));
  }
  return out;
}

/// CrKR's cost (ball_racket_distance_m, or crkr_cost when that is what it recorded) and the
/// hit rate (a trial is a hit when the ball was returned: outcome RETURNED_*), per trial.
export function drawCrkr(parent, data, charts) {
  const out = { points: 0, hits: 0 };
  if (!parent) return out;
  const trials = agentTrials(data);
  const has = trials.some((x) => x.a.distance_m !== null || x.a.crkr_cost !== null);
  if (!has) {
    parent.appendChild(el('p', { class: 'absent' },
      'No trial records a CrKR cost (ball_racket_distance_m or crkr_cost): no CrKR learning curve.'));
    return out;
  }
  const useDistance = trials.some((x) => x.a.distance_m !== null);
  const key = useDistance ? 'distance_m' : 'crkr_cost';
  const n = Math.max(...data.runs.map((r) => r.trials.length));
  const x = Array.from({ length: n }, (_, i) => i + 1);
  const w = data.curve_window;
  // Mean over seeds per trial index.
  const meanAt = (f) => x.map((_, k) => {
    const v = data.runs.map((r) => (r.trials[k] ? f(r.trials[k]) : null)).filter((u) => u !== null && u !== undefined);
    return v.length ? v.reduce((a, b) => a + b, 0) / v.length : null;
  });
  const cost = meanAt((t) => (t.agent ? t.agent[key] : null));
  const hit = meanAt((t) => (t.agent ? (/^RETURNED_/.test(t.outcome) ? 1 : 0) : null));
  out.hits = data.runs.reduce((a, r) => a + r.trials.filter((t) => t.agent && /^RETURNED_/.test(t.outcome)).length, 0);
  parent.appendChild(el('p', { class: 'note' },
    `Cost: ${useDistance ? 'the ball–racket distance at the planned hitting time (ball_racket_distance_m, §3.2)' : 'crkr_cost'}` +
    `, per trial and as a trailing mean over ${w} trials. Hit rate: the share of the last ${w} trials whose ball was returned.` +
    (data.runs.length > 1 ? ` Means over ${data.runs.length} seeds.` : '')));
  const box = el('div', { class: 'charts' });
  parent.appendChild(box);
  charts['chart-crkr-cost'] = lineChart(box, 'chart-crkr-cost', 'CrKR cost', 'trial', useDistance ? 'distance [m]' : 'cost', x, [
    { label: 'per trial', colour: '#7f8c8d', values: cost, points: true },
    { label: `mean of ${w}`, colour: '#c0392b', values: trailingMean(cost, w) },
  ]);
  charts['chart-crkr-hit'] = lineChart(box, 'chart-crkr-hit', 'Hit rate (ball returned)', 'trial', 'hit rate [%]', x, [
    { label: `last ${w} trials`, colour: '#2457a6', values: trailingMean(hit, w).map((v) => (v === null ? null : 100 * v)) },
  ]);
  out.points = charts['chart-crkr-cost'].points;
  return out;
}
