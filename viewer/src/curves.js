// Learning curves: per study phase, a trailing moving average of success and landing error
// over the trials of that phase; over several seeds, their mean and a 95 % Student-t band.

// Two-sided 95 % quantiles of Student's t for 1..30 degrees of freedom (then 1.96).
const kT95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201,
  2.179, 2.16, 2.145, 2.131, 2.12, 2.11, 2.101, 2.093, 2.086, 2.08, 2.074, 2.069, 2.064, 2.06,
  2.056, 2.052, 2.048, 2.045, 2.042];
export function t95(dof) {
  return dof >= 1 && dof <= kT95.length ? kT95[dof - 1] : 1.96;
}

// Trailing moving average restarted at each phase: value at trial k of a phase is the mean
// of that phase's trials max(0, k-w+1)..k.
function movingAverage(values, w) {
  const out = [];
  let sum = 0;
  for (let k = 0; k < values.length; ++k) {
    sum += values[k];
    if (k >= w) sum -= values[k - w];
    out.push(sum / Math.min(k + 1, w));
  }
  return out;
}

export function phaseOrder(runs, phases) {
  const names = phases.map((p) => p.name);
  for (const r of runs) for (const t of r.trials) if (!names.includes(t.phase)) names.push(t.phase);
  return names;
}

export function learningCurves(runs, phases, w) {
  const n = Math.max(...runs.map((r) => r.trials.length));
  const x = Array.from({ length: n }, (_, i) => i + 1);
  const seeds = runs.length;
  const out = { x, seeds, phases: [] };
  for (const name of phaseOrder(runs, phases)) {
    const per = { success: [], error: [] };
    for (const r of runs) {
      const idx = [];
      r.trials.forEach((t, i) => { if (t.phase === name) idx.push(i); });
      for (const key of ['success', 'error']) {
        const vals = idx.map((i) => (key === 'success' ? (r.trials[i].success ? 1 : 0) : r.trials[i].err));
        const ma = movingAverage(vals, w);
        const row = new Array(n).fill(null);
        idx.forEach((i, k) => { row[i] = ma[k]; });
        per[key].push(row);
      }
    }
    const ph = { name };
    for (const key of ['success', 'error']) {
      const mean = [], lo = [], hi = [];
      for (let i = 0; i < n; ++i) {
        const v = per[key].map((row) => row[i]).filter((a) => a !== null);
        if (!v.length) { mean.push(null); lo.push(null); hi.push(null); continue; }
        const m = v.reduce((a, b) => a + b, 0) / v.length;
        mean.push(m);
        if (v.length > 1) {
          const sd = Math.sqrt(v.reduce((a, b) => a + (b - m) * (b - m), 0) / (v.length - 1));
          const h = t95(v.length - 1) * sd / Math.sqrt(v.length);
          lo.push(m - h);
          hi.push(m + h);
        } else {
          lo.push(m);
          hi.push(m);
        }
      }
      ph[key] = { mean, lo, hi };
    }
    if (ph.success.mean.some((v) => v !== null)) out.phases.push(ph);
  }
  return out;
}
