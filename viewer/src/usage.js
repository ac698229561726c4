// Primitive usage and pruning. Both need a learning agent: usage is counted from the trial
// metric "<agent>.primitive", pruning from a metric "<agent>.pruned" (primitives whose gating
// weight went to zero). Neither exists yet for most runs; the page then says so.
import { primitiveMetricName } from './maps.js';
import { phaseOrder } from './curves.js';

function p(parent, cls, text) {
  const e = document.createElement('p');
  e.className = cls;
  e.textContent = text;
  parent.appendChild(e);
}

export function drawUsage(parent, data) {
  const out = { metric: null, rows: 0, pruned: null };
  if (!parent) return out;
  const metric = primitiveMetricName(data);
  out.metric = metric;
  if (!metric) {
    p(parent, 'absent', 'Primitive usage: no trial records a primitive id (no metric named "<agent>.primitive"); ' +
      'no learning agent has run, so there is no usage to show.');
  } else {
    const counts = new Map();
    const phases = phaseOrder(data.runs, data.phases);
    for (const r of data.runs) {
      for (const t of r.trials) {
        if (t.metrics[metric] === undefined) continue;
        const id = t.metrics[metric];
        if (!counts.has(id)) counts.set(id, new Map());
        const m = counts.get(id);
        m.set(t.phase, (m.get(t.phase) ?? 0) + 1);
      }
    }
    const table = document.createElement('table');
    table.id = 'usage-table';
    const head = table.insertRow();
    for (const h of ['primitive', ...phases.map((ph) => `trials in "${ph}"`)]) {
      const th = document.createElement('th');
      th.textContent = h;
      head.appendChild(th);
    }
    for (const id of [...counts.keys()].sort((a, b) => a - b)) {
      const row = table.insertRow();
      row.insertCell().textContent = String(id);
      for (const ph of phases) {
        const c = row.insertCell();
        c.className = 'num';
        c.textContent = String(counts.get(id).get(ph) ?? 0);
      }
      ++out.rows;
    }
    parent.appendChild(table);
  }
  let pruned = null;
  for (const r of data.runs) for (const t of r.trials) {
    for (const [k, v] of Object.entries(t.metrics)) if (/\.pruned$/.test(k)) pruned = v;
  }
  out.pruned = pruned;
  if (pruned === null) {
    p(parent, 'absent', 'Pruning: no trial records a metric named "<agent>.pruned"; nothing to show ' +
      '(the paper reports ≈27 % of 300 primitives pruned after 1000 trials, §3.3.1).');
  } else {
    p(parent, 'note', `Primitives pruned at the end of the run: ${pruned}.`);
  }
  return out;
}
