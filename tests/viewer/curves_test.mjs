// The learning-curve arithmetic of the page (viewer/src/curves.js) against values worked out
// by hand: the moving average restarts at each phase, and the 95 % band over seeds is the
// Student-t interval. usage: node curves_test.mjs SOURCE_DIR
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

const { learningCurves, t95 } = await import(pathToFileURL(join(process.argv[2], 'viewer/src/curves.js')).href);
const fails = [];
const near = (a, b, what) => { if (!(Math.abs(a - b) <= 1e-12)) fails.push(`${what}: ${a}, expected ${b}`); };
const trial = (phase, success, err) => ({ phase, success, err });
// Seed A: train S F S, test F F; seed B: train F F S, test S F. Window 2.
const a = { trials: [trial('train', true, 0.1), trial('train', false, 5), trial('train', true, 0.3), trial('test', false, 5), trial('test', false, 5)] };
const b = { trials: [trial('train', false, 5), trial('train', false, 5), trial('train', true, 0.5), trial('test', true, 0.2), trial('test', false, 5)] };
const c = learningCurves([a, b], [{ name: 'train' }, { name: 'test' }], 2);
const [tr, te] = c.phases;
// Per seed, train success MA: A 1, .5, .5; B 0, 0, .5. Mean: .5, .25, .5.
[0.5, 0.25, 0.5, null, null].forEach((v, i) => (v === null ? tr.success.mean[i] === null || fails.push(`train mean ${i} not null`) : near(tr.success.mean[i], v, `train success mean ${i}`)));
// test restarts: A 0, 0; B 1, .5 -> mean .5, .25 at trials 4, 5.
near(te.success.mean[3], 0.5, 'test success mean 3');
near(te.success.mean[4], 0.25, 'test success mean 4');
// Band at train trial 1: values 1 and 0, sd = sqrt(.5), half-width t(1) sd / sqrt 2 = 12.706 * .5.
near(tr.success.hi[0], 0.5 + 12.706 * 0.5, 'train band high 0');
near(tr.success.lo[0], 0.5 - 12.706 * 0.5, 'train band low 0');
// Landing error MA, seed A trial 2: (0.1 + 5) / 2; seed B: 5 -> mean 5.05 / 2 + 2.5.
near(tr.error.mean[1], ((0.1 + 5) / 2 + 5) / 2, 'train error mean 1');
near(t95(1), 12.706, 't95(1)');
near(t95(100), 1.96, 't95(100)');
if (c.seeds !== 2 || c.x.length !== 5 || c.phases.length !== 2) fails.push(`shape: ${c.seeds} seeds, ${c.x.length} x, ${c.phases.length} phases`);
for (const f of fails) console.log(`FAIL curves: ${f}`);
process.exit(fails.length ? 1 : 0);
