// The hitting-manifold map (the paper's Fig. 10): a top view of the table with, per study
// phase, where each serve landed on the robot's court and where each return landed.
// The paper colours the hitting points by the dominant primitive; that needs a learning agent
// that records "<agent>.primitive" in its trial metrics. Until one does, the points are
// coloured by the referee's outcome and the page says so.
import { phaseOrder } from './curves.js';
import { primitiveColour } from './agent.js';

const NS = 'http://www.w3.org/2000/svg';
export const kOutcomeColours = {
  RETURNED_ON: '#27ae60', RETURNED_OUT: '#e67e22', RETURNED_NET: '#8e44ad',
  NOT_RETURNED: '#c0392b', SERVE_FAULT: '#7f8c8d', TIMEOUT: '#34495e', OUTCOME_UNSPECIFIED: '#bdc3c7',
};
const kPrimitiveColours = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b',
  '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];

export function primitiveMetricName(data) {
  for (const r of data.runs) {
    for (const t of r.trials) {
      for (const name of Object.keys(t.metrics)) if (/\.primitive$/.test(name)) return name;
    }
  }
  return null;
}

function svg(tag, attrs) {
  const e = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}

function note(parent, cls, text) {
  const p = document.createElement('p');
  p.className = cls;
  p.textContent = text;
  parent.appendChild(p);
}

// top: the most dominant primitives (agent.js), so both maps colour a primitive alike.
export function drawMaps(parent, data, top = []) {
  const out = { colourBy: null, panels: [] };
  if (!parent) return out;
  const h = document.createElement('h3');
  h.textContent = 'Where the serves and the returns landed (table seen from above)';
  parent.appendChild(h);
  const all = data.runs.flatMap((r) => r.trials);
  if (!all.length) {
    note(parent, 'absent', 'No trial records: there is no hitting-manifold map for this run.');
    return out;
  }
  const metric = primitiveMetricName(data);
  const agent = all.some((t) => t.agent && t.agent.dominant !== null);
  out.colourBy = metric || agent ? 'primitive' : 'outcome';
  if (agent) {
    note(parent, 'note', 'Points coloured by the trial\'s dominant primitive (its agent record).');
  } else if (metric) {
    note(parent, 'note', `Points coloured by the primitive id in the trial metric "${metric}".`);
  } else {
    note(parent, 'absent',
      'No learning agent has run: no trial records a primitive id (a metric named "<agent>.primitive"), ' +
      'and no trial has a learning agent\'s record (TrialRecord.agent). The paper\'s Fig. 10 (hitting manifold of the dominant primitives ' +
      'before and after training) cannot be drawn from this run. Shown instead: where each serve landed on ' +
      'the robot\'s court (circles) and where each return landed (squares), coloured by the referee\'s outcome.');
  }
  const g = data.geometry;
  const L = g.table_length_m, W = g.table_width_m, d = g.table_distance_m;
  // Seen from above, from behind the robot: world -y (towards the opponent) up, so world +x
  // points left (z towards the viewer); the robot is at the bottom.
  const pad = 0.25, scale = 150;
  const x0 = -W / 2 - pad, x1 = W / 2 + pad, y0 = -(d + L) - pad, y1 = -d + pad;
  const px = (x) => ((x1 - x) * scale).toFixed(2);
  const py = (y) => ((y - y0) * scale).toFixed(2);  // y0 (far end) at the top
  const wrap = document.createElement('div');
  wrap.className = 'maps';
  parent.appendChild(wrap);
  const usedKeys = new Set();
  const colourOf = (t) => {
    if (agent) {
      const id = t.agent ? t.agent.dominant : null;
      if (id === null || id === undefined) return ['no primitive', '#000000'];
      return top.includes(id) ? [`primitive ${id}`, primitiveColour(id, top)] : ['other primitives', primitiveColour(id, top)];
    }
    if (metric) {
      const id = t.metrics[metric];
      if (id === undefined) return ['none', '#bbbbbb'];
      return [`primitive ${id}`, kPrimitiveColours[Math.abs(Math.round(id)) % kPrimitiveColours.length]];
    }
    return [t.outcome, kOutcomeColours[t.outcome] ?? '#000000'];
  };
  for (const phase of phaseOrder(data.runs, data.phases)) {
    const trials = all.filter((t) => t.phase === phase);
    if (!trials.length) continue;
    const box = document.createElement('div');
    box.className = 'map';
    box.id = `map-${phase}`;
    const title = document.createElement('div');
    title.className = 'title';
    title.textContent = `phase "${phase}" (${trials.length} trials` + (data.runs.length > 1 ? ` over ${data.runs.length} seeds)` : ')');
    box.appendChild(title);
    const s = svg('svg', { width: ((x1 - x0) * scale).toFixed(0), height: ((y1 - y0) * scale).toFixed(0),
      viewBox: `0 0 ${((x1 - x0) * scale).toFixed(2)} ${((y1 - y0) * scale).toFixed(2)}`, 'data-phase': phase });
    s.appendChild(svg('rect', { x: px(W / 2), y: py(-(d + L)), width: (W * scale).toFixed(2),
      height: (L * scale).toFixed(2), fill: '#1f5f9e', stroke: '#ffffff', 'stroke-width': 2 }));
    s.appendChild(svg('line', { x1: px(0), y1: py(-(d + L)), x2: px(0), y2: py(-d), stroke: '#ffffff', 'stroke-width': 1 }));
    s.appendChild(svg('line', { x1: px(-W / 2 - g.net_overhang_m), y1: py(-(d + L / 2)),
      x2: px(W / 2 + g.net_overhang_m), y2: py(-(d + L / 2)), stroke: '#222222', 'stroke-width': 3 }));
    if (g.bounce_area) {
      const a = g.bounce_area;
      s.appendChild(svg('rect', { x: px(a.center_x_m + a.width_x_m / 2), y: py(a.center_y_m - a.depth_y_m / 2),
        width: (a.width_x_m * scale).toFixed(2), height: (a.depth_y_m * scale).toFixed(2),
        fill: 'none', stroke: '#f1c40f', 'stroke-dasharray': '6 4', 'stroke-width': 1.5 }));
    }
    let nServe = 0, nRet = 0;
    for (const t of trials) {
      const [key, colour] = colourOf(t);
      usedKeys.add(`${key}|${colour}`);
      if (t.serve) {
        const c = svg('circle', { cx: px(t.serve[0]), cy: py(t.serve[1]), r: 4, fill: colour,
          stroke: '#ffffff', 'stroke-width': 0.8, class: 'pt-serve', 'data-trial': t.i });
        c.appendChild(svg('title', {})).textContent = `trial ${t.i}: serve landed (${t.serve[0].toFixed(3)}, ${t.serve[1].toFixed(3)}) m, ${t.outcome}`;
        s.appendChild(c);
        ++nServe;
      }
      if (t.ret) {
        const r = svg('rect', { x: (px(t.ret[0]) - 3.5).toFixed(2), y: (py(t.ret[1]) - 3.5).toFixed(2),
          width: 7, height: 7, fill: colour, stroke: '#000000', 'stroke-width': 0.6, class: 'pt-return', 'data-trial': t.i });
        s.appendChild(r);
        ++nRet;
      }
    }
    const lab = svg('text', { x: 6, y: 14, 'font-size': 11, fill: '#333333' });
    lab.textContent = 'opponent';
    s.appendChild(lab);
    const lab2 = svg('text', { x: 6, y: ((y1 - y0) * scale - 6).toFixed(2), 'font-size': 11, fill: '#333333' });
    lab2.textContent = 'robot';
    s.appendChild(lab2);
    const axes = svg('text', { x: ((x1 - x0) * scale - 6).toFixed(2), y: ((y1 - y0) * scale - 6).toFixed(2),
      'font-size': 11, fill: '#333333', 'text-anchor': 'end' });
    axes.textContent = 'view from above: \u2190 +x, \u2191 \u2212y';
    s.appendChild(axes);
    box.appendChild(s);
    wrap.appendChild(box);
    out.panels.push({ phase, serve: nServe, ret: nRet });
  }
  const legend = document.createElement('div');
  legend.className = 'legend';
  const rank = (k) => { const m = /^primitive (\d+)\|/.exec(k); return m ? top.indexOf(Number(m[1])) : 99; };
  for (const k of [...usedKeys].sort((a, b) => rank(a) - rank(b) || a.localeCompare(b))) {
    const [key, colour] = k.split('|');
    const span = document.createElement('span');
    const i = document.createElement('i');
    i.style.background = colour;
    span.appendChild(i);
    span.appendChild(document.createTextNode(key));
    legend.appendChild(span);
  }
  const ba = document.createElement('span');
  ba.textContent = '(yellow dashed: the launcher\'s bounce area)';
  legend.appendChild(ba);
  parent.appendChild(legend);
  return out;
}
