// Opens one report.html from a file:// URL in headless Chromium and checks it against the run
// folder it was made from (trials.csv, result.json, and the log as dumped by viewer_log_dump).
//
// usage: node report_test.mjs VIEWER_DIR CHROMIUM SHOT_DIR CASE KIND RUN_DIR DUMP_JSON [CASE ...]
//   KIND: run | seeds | primitive | sweep. DUMP_JSON: viewer_log_dump output of the (first) run's
//   log, or "-". One browser serves every case, each in a fresh page. Prints one line per failed
//   check; exit 0 if all passed.
import { createRequire } from 'node:module';
import { existsSync, readFileSync, readdirSync, mkdtempSync, rmSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { tmpdir } from 'node:os';
import { pathToFileURL } from 'node:url';

const [viewerDir, chromium, shotDir, ...caseArgs] = process.argv.slice(2);
const require = createRequire(join(resolve(viewerDir), 'node_modules', 'x.js'));
const { chromium: pw } = require('playwright-core');

const failures = [];

// trials.csv: rows, and how many have a serve / return landing point.
function csvFacts(dir) {
  const lines = readFileSync(join(dir, 'trials.csv'), 'utf8').trim().split('\n');
  const head = lines[0].split(',');
  const rows = lines.slice(1).map((l) => l.split(','));
  const col = (name) => head.indexOf(name);
  return {
    rows: rows.length,
    serve: rows.filter((r) => r[col('serve_landing_x_m')] !== '').length,
    ret: rows.filter((r) => r[col('return_landing_x_m')] !== '').length,
    phases: [...new Set(rows.map((r) => r[col('phase')]))],
  };
}

const userDir = mkdtempSync(join(tmpdir(), 'ttsim-viewer-chromium-'));
// A fresh, empty profile for every run (launchPersistentContext passes it as --user-data-dir).
const browser = await pw.launchPersistentContext(userDir, {
  executablePath: chromium,
  viewport: { width: 1300, height: 900 },
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    // WebGL on the CPU (SwiftShader): the replay is drawn even without a GPU.
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
// The learning agent's sections against the log's AgentTrialRecords (viewer_log_dump): each
// Fig. 10 map has one point per trial of its group with a hitting point, split by dominant
// primitive; the legend names the six most dominant; the usage table counts per phase; the
// pruning chart and summary; the CrKR curves.
async function checkAgent(page, st, dump, check) {
  const withHit = dump.trials.filter((t) => t.agent && t.agent.hit && t.agent.dominant !== null);
  const phases = [...new Set(dump.trials.map((t) => t.phase))];
  const groups = phases.length >= 2
    ? { before: withHit.filter((t) => t.phase === phases[0]), after: withHit.filter((t) => t.phase === phases[phases.length - 1]) }
    : null;
  const h = await page.evaluate(() => ({
    hitting: window.ttsimReport.hitting,
    dom: Object.fromEntries([...document.querySelectorAll('.hit-map')].map((b) => [b.id,
      [...b.querySelectorAll('circle.pt-hit')].map((c) => ({ p: Number(c.dataset.primitive), fill: c.getAttribute('fill') }))])),
    legend: [...document.querySelectorAll('#hitmap-legend span')].map((e) => e.textContent),
    usage: [...document.querySelectorAll('#usage-table tr')].slice(1).map((r) => ({ id: Number(r.dataset.primitive), cells: [...r.cells].map((c) => c.textContent) })),
    usageHead: [...document.querySelectorAll('#usage-table tr:first-child th')].map((e) => e.textContent),
    pruned: document.querySelector('#pruned-summary') ? document.querySelector('#pruned-summary').textContent : '',
    active: window.ttsimReport.charts['chart-active'] ? window.ttsimReport.charts['chart-active'].points : null,
    cost: window.ttsimReport.charts['chart-crkr-cost'] ? window.ttsimReport.charts['chart-crkr-cost'].points : null,
    hit: window.ttsimReport.charts['chart-crkr-hit'] ? window.ttsimReport.charts['chart-crkr-hit'].points : null,
  }));
  check(groups, 'agent: the fixture run should have two phases');
  if (!groups) return;
  if (!dump.trials.some((t) => t.agent && t.agent.dominant !== null)) {
    // CrKR alone: no primitives to map or count.
    check(h.hitting && h.hitting.panels.length === 0, 'agent maps: drawn without a dominant primitive');
    check(st.absent.some((t) => t.startsWith('The agent records no dominant primitive')), 'agent maps: absence not stated');
    check(st.absent.some((t) => t.startsWith('Primitive usage: no trial records')), 'usage: absence not stated');
  } else {
    await checkPrimitives(h, dump, phases, groups, withHit, check);
  }
  checkCrkr(h, st, dump, check);
}

async function checkPrimitives(h, dump, phases, groups, withHit, check) {
  check(h.hitting && h.hitting.split === 'phase', `agent maps: split ${h.hitting && h.hitting.split}, expected by phase`);
  // The six most dominant, from the log.
  const counts = new Map();
  for (const t of withHit) counts.set(t.agent.dominant, (counts.get(t.agent.dominant) ?? 0) + 1);
  const top = [...counts.entries()].sort((a, b) => b[1] - a[1] || a[0] - b[0]).slice(0, 6).map(([id]) => id);
  check(JSON.stringify(h.hitting.top) === JSON.stringify(top), `agent maps: top primitives ${h.hitting.top}, the log's are ${top}`);
  check(counts.size > 6, `agent maps: the fixture should have more than 6 dominant primitives (has ${counts.size})`);
  for (const [id, trials] of Object.entries(groups)) {
    const pts = h.dom[`hitmap-${id}`] ?? [];
    check(pts.length === trials.length, `agent map ${id}: ${pts.length} points, the log has ${trials.length} hitting points`);
    check(trials.length > 0, `agent map ${id}: no hitting points in the log to check`);
    const want = {}, got = {};
    for (const t of trials) want[t.agent.dominant] = (want[t.agent.dominant] ?? 0) + 1;
    for (const p of pts) got[p.p] = (got[p.p] ?? 0) + 1;
    check(JSON.stringify(Object.entries(got).sort()) === JSON.stringify(Object.entries(want).sort()),
      `agent map ${id}: points per primitive ${JSON.stringify(got)}, the log has ${JSON.stringify(want)}`);
    const grey = pts.filter((p) => !top.includes(p.p));
    check(grey.every((p) => p.fill === '#b0b0b0') && pts.filter((p) => top.includes(p.p)).every((p) => p.fill !== '#b0b0b0'),
      `agent map ${id}: primitives outside the top 6 must be grey and only they`);
  }
  check(h.legend.length === top.length + 1 && h.legend[top.length].includes(`${counts.size - top.length} other`),
    `agent maps: legend ${JSON.stringify(h.legend)}`);
  // Usage: per primitive and phase, the number of trials it dominated.
  const usePhases = phases.filter((ph) => dump.trials.some((t) => t.agent && t.phase === ph));
  check(JSON.stringify(h.usageHead) === JSON.stringify(['primitive', ...usePhases.map((p) => `trials in "${p}"`), 'all']),
    `usage: header ${JSON.stringify(h.usageHead)}`);
  const dominated = dump.trials.filter((t) => t.agent && t.agent.dominant !== null);
  const ids = new Set(dominated.map((t) => t.agent.dominant));
  check(h.usage.length === ids.size, `usage: ${h.usage.length} rows, the log has ${ids.size} dominant primitives`);
  for (const row of h.usage) {
    usePhases.forEach((ph, k) => {
      const n = dominated.filter((t) => t.agent.dominant === row.id && t.phase === ph).length;
      check(Number(row.cells[1 + k]) === n, `usage: primitive ${row.id} in "${ph}": ${row.cells[1 + k]}, the log has ${n}`);
    });
    const all = dominated.filter((t) => t.agent.dominant === row.id).length;
    check(Number(row.cells[1 + usePhases.length]) === all, `usage: primitive ${row.id} overall: ${row.cells[1 + usePhases.length]}, the log has ${all}`);
  }
  // Pruning.
  const withActive = dump.trials.filter((t) => t.agent && t.agent.active !== null);
  check(h.active === withActive.length, `pruning chart: ${h.active} points, the log has ${withActive.length}`);
  const last = withActive[withActive.length - 1];
  if (last) {
    const pct = (100 * (last.agent.library_size - last.agent.active) / last.agent.library_size).toFixed(1);
    check(h.pruned.includes(`${last.agent.active} of ${last.agent.library_size} primitives active`) && h.pruned.includes(`(${pct} %)`),
      `pruning: summary "${h.pruned}", the log ends with ${last.agent.active} of ${last.agent.library_size} (${pct} %)`);
    const events = dump.trials.reduce((a, t) => a + (t.agent ? t.agent.pruned_now : 0), 0);
    check(h.pruned.includes(`${events} pruning event`), `pruning: summary "${h.pruned}", the log has ${events} pruning events`);
  }
}

function checkCrkr(h, st, dump, check) {
  const withCost = dump.trials.filter((t) => t.agent && (t.agent.distance_m !== null || t.agent.crkr_cost !== null));
  if (withCost.length) {
    check(h.cost === withCost.length, `CrKR cost chart: ${h.cost} points, the log has ${withCost.length}`);
    check(h.hit === dump.trials.filter((t) => t.agent).length, `CrKR hit-rate chart: ${h.hit} points`);
  } else {
    check(h.cost === null && st.absent.some((t) => t.startsWith('No trial records a CrKR cost')), 'CrKR: no cost in the log, but the page draws one or does not say so');
  }
}

async function runCase(caseName, kind, runDir, dumpPath) {
  const started = Date.now();
  const caseFailures = [];
  const check = (cond, what) => { if (!cond) caseFailures.push(`${caseName}: ${what}`); };
  const page = await browser.newPage();
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));
  const requests = [];
  page.on('request', (r) => { if (!/^(file|data|blob):/.test(r.url())) requests.push(r.url()); });
  await page.goto(pathToFileURL(join(runDir, 'report.html')).href, { waitUntil: 'load' });
  await page.waitForFunction(() => window.ttsimReport && window.ttsimReport.ready, null, { timeout: 10000 });
  const st = await page.evaluate(() => ({
    errors: window.ttsimReport.errors,
    charts: Object.fromEntries(Object.entries(window.ttsimReport.charts).map(([k, v]) => [k, { points: v.points, seeds: v.seeds, series: v.plot.series.length }])),
    maps: window.ttsimReport.maps,
    usage: window.ttsimReport.usage,
    hasReplay: !!(window.ttsimReport.replay && window.ttsimReport.replay.entries.length),
    webgl: !!(window.ttsimReport.replay && window.ttsimReport.replay.webgl),
    serveDots: document.querySelectorAll('#maps-body circle.pt-serve').length,
    returnDots: document.querySelectorAll('#maps-body rect.pt-return').length,
    absent: [...document.querySelectorAll('.absent')].map((e) => e.textContent),
    options: document.querySelectorAll('#replay-trial option').length,
    plots: [...document.querySelectorAll('.study-plot')].map((e) => ({ file: e.dataset.file, shapes: e.querySelectorAll('svg *').length })),
    csvTables: [...document.querySelectorAll('table.csv')].map((e) => ({ file: e.dataset.file, rows: Number(e.dataset.rows) })),
    paper: document.querySelector('#paper-table') ? document.querySelector('#paper-table').textContent : '',
    armRate: window.ttsimReport.data.arm ? window.ttsimReport.data.arm.control_rate_hz : null,
  }));
  check(st.errors.length === 0, `page script errors: ${st.errors.join('; ')}`);

  if (kind === 'run' || kind === 'seeds') {
    const dirs = kind === 'seeds'
      ? readdirSync(runDir).filter((d) => /^seed-\d+$/.test(d)).sort().map((d) => join(runDir, d))
      : [runDir];
    const facts = dirs.map(csvFacts);
    const trials = Math.max(...facts.map((f) => f.rows));
    for (const id of ['curve-success', 'curve-error']) {
      const c = st.charts[id];
      check(c, `chart ${id} missing`);
      if (!c) continue;
      check(c.points === trials, `chart ${id}: ${c.points} points, trials.csv has ${trials} trials`);
      check(c.seeds === dirs.length, `chart ${id}: ${c.seeds} seeds, folder has ${dirs.length}`);
      // x, then per phase the mean (+ two band edges with several seeds).
      const perPhase = dirs.length > 1 ? 3 : 1;
      check(c.series === 1 + perPhase * facts[0].phases.length,
        `chart ${id}: ${c.series} series for ${facts[0].phases.length} phase(s) and ${dirs.length} seed(s)`);
    }
    const serve = facts.reduce((a, f) => a + f.serve, 0);
    const ret = facts.reduce((a, f) => a + f.ret, 0);
    check(st.serveDots === serve, `map: ${st.serveDots} serve points, trials.csv has ${serve} serve landings`);
    check(st.returnDots === ret, `map: ${st.returnDots} return points, trials.csv has ${ret} return landings`);
    // Colouring by primitive once the records carry "<agent>.primitive" (from the log itself).
    const dump0 = JSON.parse(readFileSync(dumpPath, 'utf8'));
    const primName = [...new Set(dump0.trials.flatMap((t) => Object.keys(t.metric)))].find((n) => /\.primitive$/.test(n));
    const agentTrials = dump0.trials.filter((t) => t.agent);
    const dominated = agentTrials.some((t) => t.agent.dominant !== null);
    check(st.maps.colourBy === (primName || dominated ? 'primitive' : 'outcome'),
      `map: coloured by ${st.maps.colourBy}, the log has ${primName ?? 'no primitive metric'} and ${agentTrials.length} agent records`);
    if (agentTrials.length) {
      await checkAgent(page, st, dump0, check);
    } else {
      check(st.absent.some((t) => t.startsWith('No trial has a learning agent\'s record')), 'hitting maps: absence not stated');
      check(st.absent.some((t) => t.startsWith('No trial records a CrKR cost')), 'CrKR: absence not stated');
    }
    if (primName && kind === 'run' && !agentTrials.length) {
      const ids = new Set(dump0.trials.map((t) => t.metric[primName]).filter((v) => v !== undefined));
      check(st.usage.rows === ids.size, `usage: ${st.usage.rows} primitives in the table, the log has ${ids.size}`);
      const counted = await page.evaluate(() => [...document.querySelectorAll('#usage-table tr')].slice(1)
        .reduce((a, r) => a + [...r.cells].slice(1).reduce((b, c) => b + Number(c.textContent), 0), 0));
      check(counted === dump0.trials.length, `usage: counts add up to ${counted}, the log has ${dump0.trials.length} trials`);
    }
    if (st.maps.colourBy === 'outcome' && !agentTrials.length) {
      check(st.absent.some((t) => t.includes('Fig. 10') && t.includes('<agent>.primitive')),
        'map: the page does not say that the primitive data is absent');
      check(st.absent.some((t) => t.startsWith('Primitive usage: no trial records')), 'usage: absence not stated');
    }
    check(st.paper.includes('—'), 'paper table: expected "—" for a scenario the paper has no numbers for');

    // The replay: one option per traced trial of the log; the ball at each contact's exact
    // time is at the recorded contact position.
    const dump = JSON.parse(readFileSync(dumpPath, 'utf8'));
    const traced = dump.trials.filter((t) => t.traced);
    const expectOptions = kind === 'seeds' ? null : traced.length;
    if (expectOptions !== null) check(st.options === expectOptions, `replay: ${st.options} trials to choose, log has ${expectOptions} traced`);
    check(st.hasReplay === traced.length > 0, 'replay: presence does not match the log');
    check(st.webgl, 'replay: WebGL did not start, the 3-D view is not drawn');
    let contactsChecked = 0;
    let racketChecked = 0;
    let armChecked = 0, armSynchronous = 0;
    if (kind === 'run') {
      for (let k = 0; k < traced.length; ++k) {
        const tr = traced[k];
        await page.selectOption('#replay-trial', String(k));
        const res = await page.evaluate((contacts) => {
          const r = window.ttsimReport.replay;
          return { trial: r.entry.trace.trial, at: contacts.map((c) => { r.setTime(c.t); return { t: r.t, p: r.ballMeshPosition(), readout: document.getElementById('replay-readout').textContent, racket: r.racket, racketVisible: r.webgl ? r.racketMesh.visible : !!r.racket }; }) };
        }, tr.contact);
        check(res.trial === tr.i, `replay option ${k}: shows trial ${res.trial}, expected ${tr.i}`);
        // The arm: at every racket sample with joint angles, the drawn chain (arm.js, from the DH
        // table in the page's data) ends where arm::DhChain in C++ puts the racket centre for the
        // same angles (viewer_log_dump). Where the angles belong to the sample's instant (the
        // samples on the arm's control grid; see the note below), that end is the recorded
        // racket centre.
        const withQ = tr.racket.filter((r) => r.length === 7);
        if (withQ.length) {
          const drawn = await page.evaluate((ts) => {
            const r = window.ttsimReport.replay;
            return ts.map((t) => { r.setTime(t); return r.arm ? { centre: r.arm.centre, links: r.linkMeshes.filter((m) => m.visible).length } : null; });
          }, withQ.map((r) => r[0]));
          const rate = st.armRate;
          withQ.forEach((rs, j) => {
            const got = drawn[j];
            if (!got) { check(false, `trial ${tr.i}: no arm drawn at racket sample t=${rs[0]}`); return; }
            const dCpp = Math.hypot(got.centre[0] - rs[4], got.centre[1] - rs[5], got.centre[2] - rs[6]);
            check(dCpp <= 1e-9, `trial ${tr.i} t=${rs[0]}: chain end (${got.centre}) differs from arm::DhChain's (${rs.slice(4)}) by ${dCpp} m`);
            check(got.links >= 4, `trial ${tr.i} t=${rs[0]}: only ${got.links} links drawn`);
            ++armChecked;
            // Joint angles are those of the arm's last control tick (Tracer::sampleRacket), so
            // they belong to the sample's instant when it lies on the control grid.
            const ticks = rs[0] * rate;
            if (Math.abs(ticks - Math.round(ticks)) < 1e-6) {
              const dRec = Math.hypot(got.centre[0] - rs[1], got.centre[1] - rs[2], got.centre[2] - rs[3]);
              check(dRec <= 1e-3, `trial ${tr.i} t=${rs[0]}: chain end (${got.centre}) is ${dRec} m from the recorded racket centre (${rs.slice(1, 4)})`);
              ++armSynchronous;
            }
          });
        }
        tr.contact.forEach((c, j) => {
          const got = res.at[j];
          const d = Math.hypot(got.p[0] - c.p[0], got.p[1] - c.p[1], got.p[2] - c.p[2]);
          check(got.t === c.t && d <= 1e-12, `trial ${tr.i} contact ${j} (${c.surface} @ ${c.t} s): ball at (${got.p}) at t=${got.t}, recorded (${c.p}), off by ${d} m`);
          check(got.readout.includes(`at contact with ${c.surface}`), `trial ${tr.i} contact ${j}: read-out does not name the contact`);
          if (c.surface === 'RACKET' && tr.racket.length) {
            // The recorded racket sample at the contact time, from the log.
            const rs = tr.racket.find((r) => r[0] === c.t);
            check(rs && got.racket && got.racketVisible &&
              Math.hypot(got.racket.p[0] - rs[1], got.racket.p[1] - rs[2], got.racket.p[2] - rs[3]) <= 1e-12 &&
              // the ball touches the racket disc (radius 0.08 m) at that instant
              Math.hypot(got.racket.p[0] - got.p[0], got.racket.p[1] - got.p[1], got.racket.p[2] - got.p[2]) <= 0.08 + 0.02 + 1e-6,
              `trial ${tr.i}: racket (${got.racket && got.racket.p}) not with the ball (${got.p}) at the racket contact, recorded racket ${rs}`);
            ++racketChecked;
          }
          ++contactsChecked;
        });
      }
      check(contactsChecked > 0, 'replay: the log has no contacts to check');
      const racketContacts = traced.reduce((a, t) => a + (t.racket.length ? t.contact.filter((c) => c.surface === 'RACKET').length : 0), 0);
      check(racketChecked === racketContacts, `replay: ${racketChecked} racket contacts checked of ${racketContacts}`);
      const withQ = traced.reduce((a, t) => a + t.racket.filter((r) => r.length === 7).length, 0);
      check(armChecked === withQ, `replay: arm checked at ${armChecked} of ${withQ} racket samples with joint angles`);
      if (withQ) check(armSynchronous > 0, 'replay: no racket sample on the arm\'s control grid to check the chain against');
      // Play advances frames and time; scrubbing moves to the slider's time.
      await page.selectOption('#replay-trial', '0');
      const t0 = await page.evaluate(() => window.ttsimReport.replay.t);
      await page.click('#replay-play');
      await page.waitForFunction(() => window.ttsimReport.replay.frame >= 10, null, { timeout: 10000 });
      await page.click('#replay-play');
      const played = await page.evaluate(() => ({ t: window.ttsimReport.replay.t, frame: window.ttsimReport.replay.frame, playing: window.ttsimReport.replay.playing }));
      check(played.frame >= 10 && played.t > t0 && !played.playing, `replay: play/pause did not advance (${JSON.stringify(played)})`);
      await page.$eval('#replay-scrub', (e) => { e.value = '500'; e.dispatchEvent(new Event('input')); });
      const scrub = await page.evaluate(() => { const r = window.ttsimReport.replay; return { t: r.t, mid: r.t0 + 0.5 * (r.t1 - r.t0) }; });
      check(Math.abs(scrub.t - scrub.mid) < 1e-9, `replay: scrub to the middle gave t=${scrub.t}, expected ${scrub.mid}`);
      // Screenshot of the replay at the first contact of the first traced trial.
      // (The racket contact if it has one: the arm is then mid-stroke.)
      const first = traced[0].contact.find((c) => c.surface === 'RACKET') ?? traced[0].contact[0];
      if (first) await page.evaluate((t) => window.ttsimReport.replay.setTime(t), first.t);
    }
    if (st.hasReplay) {
      // Draw the scene for the screenshot (the page's loop would at its next frame).
      await page.evaluate(() => window.ttsimReport.replay.draw3d());
    }
    await page.locator('#replay').screenshot({ path: join(shotDir, `${caseName}-replay.png`) });
    await page.locator('#curves').screenshot({ path: join(shotDir, `${caseName}-curves.png`) });
    await page.locator('#maps').screenshot({ path: join(shotDir, `${caseName}-maps.png`) });
    if (agentTrials.length) {
      await page.locator('#usage').screenshot({ path: join(shotDir, `${caseName}-usage.png`) });
      await page.locator('#crkr').screenshot({ path: join(shotDir, `${caseName}-crkr.png`) });
    }
    if (!caseFailures.length) console.log(`${caseName}: ${trials} trials x ${dirs.length} seed(s), ${serve} map points, ${contactsChecked} contacts checked, ${racketChecked} with the racket, arm at ${armChecked} samples (${armSynchronous} on the control grid)`);
  } else if (kind === 'primitive') {
    const result = JSON.parse(readFileSync(join(runDir, 'result.json'), 'utf8'));
    const svgs = result.file.filter((f) => f.endsWith('.svg'));
    const csvs = result.file.filter((f) => f.endsWith('.csv'));
    check(st.plots.length === svgs.length, `study: ${st.plots.length} plots embedded, result.json lists ${svgs.length} SVGs`);
    for (const p of st.plots) check(svgs.includes(p.file) && p.shapes > 10, `study plot ${p.file}: missing or empty (${p.shapes} shapes)`);
    check(st.csvTables.length === csvs.length, `study: ${st.csvTables.length} tables, result.json lists ${csvs.length} CSVs`);
    for (const t of st.csvTables) {
      const n = readFileSync(join(runDir, t.file), 'utf8').trim().split('\n').length - 1;
      check(t.rows === n, `study table ${t.file}: says ${t.rows} rows, the file has ${n}`);
    }
    check(Object.keys(st.charts).length === 0, 'study: a primitive study has no learning curves');
    check(st.absent.some((t) => t.startsWith('No trial records: this run has no learning curves')), 'study: curves absence not stated');
    check(st.absent.some((t) => t.startsWith('No trial records: nothing to replay')), 'study: replay absence not stated');
    check(!st.paper.includes('no numbers'), 'study: the paper\'s numbers for this study are missing');
    await page.locator('#studies').screenshot({ path: join(shotDir, `${caseName}-studies.png`) });
    await page.locator('#paper').screenshot({ path: join(shotDir, `${caseName}-paper.png`) });
    if (!caseFailures.length) console.log(`${caseName}: ${svgs.length} plots, ${csvs.length} tables`);
  }
  if (kind === 'sweep') {
    const n = readFileSync(join(runDir, 'merged.csv'), 'utf8').trim().split('\n').length - 1;
    const t = st.csvTables.find((x) => x.file === 'merged.csv');
    check(t && t.rows === n, `sweep: merged table ${t ? t.rows : 'missing'} rows, merged.csv has ${n}`);
    const shown = await page.evaluate(() => document.querySelectorAll('table.csv[data-file="merged.csv"] tr').length - 1);
    check(shown === n, `sweep: ${shown} rows drawn of ${n}`);
    check(st.absent.filter((x) => x.startsWith('This folder is a sweep')).length === 5, 'sweep: sections do not say why they are empty');
    check(Object.keys(st.charts).length === 0 && !st.hasReplay, 'sweep: pooled curves or replay drawn');
    if (!caseFailures.length) console.log(`${caseName}: ${n} merged rows`);
  }
  await page.screenshot({ path: join(shotDir, `${caseName}-page.png`), fullPage: true });
  check(consoleErrors.length === 0, `console errors: ${consoleErrors.join(' | ')}`);
  check(requests.length === 0, `network requests at view time: ${requests.join(', ')}`);
  await page.close();
  console.log(`${caseName}: ${((Date.now() - started) / 1000).toFixed(1)} s`);
  failures.push(...caseFailures);
}

try {
  for (let i = 0; i + 3 < caseArgs.length; i += 4) {
    try {
      await runCase(caseArgs[i], caseArgs[i + 1], caseArgs[i + 2], caseArgs[i + 3]);
    } catch (e) {
      failures.push(`${caseArgs[i]}: ${e.message}`);
    }
  }
} finally {
  await browser.close();
  rmSync(userDir, { recursive: true, force: true });
}
for (const f of failures) console.log(`FAIL ${f}`);
process.exit(failures.length ? 1 : 0);
