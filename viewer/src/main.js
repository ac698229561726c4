// The report's page script. `ttsim report` inlines the run's data as JSON
// (<script id="ttsim-data">) and this bundle after it; everything here is drawn from that data.
// Where the records hold nothing for a section, the section says so.
//
// For tests and for people poking at the page, everything drawn is mirrored in
// window.ttsimReport: chart point counts, map points, and the replay's state and controls.
import uPlot from 'uplot';
import { learningCurves } from './curves.js';
import { drawMaps, primitiveMetricName } from './maps.js';
import { drawUsage } from './usage.js';
import { Replay } from './replay.js';
import { drawHittingMaps, drawAgentUsage, drawCrkr } from './agent.js';

const state = { charts: {}, maps: {}, hitting: null, usage: null, crkr: null, replay: null, errors: [], ready: false };
window.ttsimReport = state;

function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function absent(parent, text) {
  parent.appendChild(el('p', { class: 'absent' }, text));
}

const kPhaseColours = ['#2457a6', '#c0392b', '#27ae60', '#8e44ad', '#d35400', '#16a085'];

// One uPlot chart: x = trial number, one series per phase (mean), with a 95 % band when
// several seeds ran.
function drawCurve(parent, id, title, yLabel, curves, key, scale) {
  const box = el('div', { class: 'chart', id });
  box.appendChild(el('div', { class: 'title' }, title));
  parent.appendChild(box);
  const x = curves.x;
  const data = [x];
  const series = [{ label: 'trial' }];
  const bands = [];
  let points = 0;
  curves.phases.forEach((ph, k) => {
    const colour = kPhaseColours[k % kPhaseColours.length];
    const mean = ph[key].mean.map((v) => (v === null ? null : v * scale));
    points += mean.filter((v) => v !== null).length;
    data.push(mean);
    series.push({ label: ph.name, stroke: colour, width: 2, points: { show: false } });
    if (curves.seeds > 1) {
      const lo = data.length;
      data.push(ph[key].lo.map((v) => (v === null ? null : v * scale)));
      series.push({ label: `${ph.name} 95% CI low`, stroke: colour + '55', width: 1, dash: [4, 4] });
      data.push(ph[key].hi.map((v) => (v === null ? null : v * scale)));
      series.push({ label: `${ph.name} 95% CI high`, stroke: colour + '55', width: 1, dash: [4, 4] });
      bands.push({ series: [lo + 1, lo], fill: colour + '22' });
    }
  });
  const opts = {
    width: 600,
    height: 280,
    series,
    bands,
    scales: { x: { time: false } },
    axes: [{ label: 'trial' }, { label: yLabel }],
    legend: { show: true },
    cursor: { drag: { x: false, y: false } },
  };
  const plot = new uPlot(opts, data, box);
  state.charts[id] = { points, phases: curves.phases.map((p) => p.name), seeds: curves.seeds, plot };
}

function sectionCurves(data) {
  const sec = document.getElementById('curves-body');
  if (!sec) return;
  const runs = data.runs;
  if (!runs.length || !runs.some((r) => r.trials.length)) {
    absent(sec, 'No trial records: this run has no learning curves.');
    return;
  }
  const curves = learningCurves(runs, data.phases, data.curve_window);
  sec.appendChild(el('p', { class: 'note' },
    `Trailing moving average over ${data.curve_window} trials, restarted at each study phase` +
    (curves.seeds > 1 ? `; mean over ${curves.seeds} seeds with a 95 % confidence band (Student t).` :
      '; one seed (no confidence band: run with --seeds for one).')));
  const charts = el('div', { class: 'charts' });
  sec.appendChild(charts);
  drawCurve(charts, 'curve-success', 'Success rate (returned onto the opponent\'s court)', 'success [%]',
    curves, 'success', 100);
  drawCurve(charts, 'curve-error', 'Landing error (distance to the target; a miss counts as the referee\'s missed distance)',
    'landing error [m]', curves, 'error', 1);
}

function main() {
  const node = document.getElementById('ttsim-data');
  const data = JSON.parse(node.textContent);
  state.data = data;
  if (data.kind === 'sweep') {
    for (const id of ['curves-body', 'maps-body', 'usage-body', 'crkr-body', 'replay-body']) {
      absent(document.getElementById(id), 'This folder is a sweep: its runs differ in their settings and are ' +
        'not pooled. Learning curves, maps, primitive usage and replays are in each run\'s own report ' +
        '(ttsim report DIR/runs/<id>).');
    }
    state.ready = true;
    document.body.setAttribute('data-ready', '1');
    return;
  }
  const steps = [
    ['curves', () => sectionCurves(data)],
    ['hitting maps', () => { state.hitting = drawHittingMaps(document.getElementById('maps-body'), data); }],
    ['maps', () => { state.maps = drawMaps(document.getElementById('maps-body'), data, state.hitting ? state.hitting.top : []); }],
    ['usage', () => {
      const body = document.getElementById('usage-body');
      state.usage = drawAgentUsage(body, data, state.charts) ?? drawUsage(body, data);
    }],
    ['crkr', () => { state.crkr = drawCrkr(document.getElementById('crkr-body'), data, state.charts); }],
    ['replay', () => {
      const body = document.getElementById('replay-body');
      if (body) state.replay = new Replay(body, data);
    }],
  ];
  for (const [name, f] of steps) {
    try {
      f();
    } catch (e) {
      state.errors.push(`${name}: ${e.message}`);
      console.error(`ttsim report: ${name}:`, e);
    }
  }
  state.primitiveMetric = primitiveMetricName(data);
  state.ready = true;
  document.body.setAttribute('data-ready', '1');
}

if (document.readyState === 'loading') {
  document.addEventListener('DOMContentLoaded', main);
} else {
  main();
}
