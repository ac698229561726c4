// 3-D replay of one recorded trial: table, net and floor from the run's canonical scenario,
// the ball along its recorded trace with every contact marked, and the racket when the trace
// has racket samples. When those samples carry the joint angles, the arm is drawn as its link
// chain (arm.js, from the DH table in the report's data) ending in the racket. World frame as in the engine: origin at the robot base, z up, -y towards
// the opponent (three.js is told z is up, so positions are used as recorded).
//
// The ball's position at time t is a cubic Hermite interpolation between recorded keys: the
// 120 Hz samples (position and velocity) and the contacts at their exact times (position, with
// the incoming velocity on the segment that ends there and the outgoing one on the segment
// that starts there). At a contact time the ball is therefore exactly at the recorded contact.
import {
  AmbientLight, BoxGeometry, BufferGeometry, Color, CylinderGeometry, DirectionalLight,
  Float32BufferAttribute, Line, LineBasicMaterial, Mesh, MeshLambertMaterial, PerspectiveCamera,
  PlaneGeometry, Scene, SphereGeometry, Vector3, WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { ArmChain } from './arm.js';

// Contact markers, by the surface hit (messages.proto Surface).
export const kSurfaceColours = {
  TABLE_ROBOT_SIDE: 0xf1c40f, TABLE_OPPONENT_SIDE: 0x2ecc71, NET: 0x9b59b6, FLOOR: 0x8b5a2b, RACKET: 0xe74c3c,
};

function hermite(k0, k1, t) {
  const h = k1.t - k0.t;
  if (h <= 0) return k1.p.slice();
  const s = (t - k0.t) / h;
  const s2 = s * s, s3 = s2 * s;
  const h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  return [0, 1, 2].map((j) => h00 * k0.p[j] + h10 * h * k0.vOut[j] + h01 * k1.p[j] + h11 * h * k1.vIn[j]);
}

// Keys of one trace, sorted by time; a contact replaces a sample at the same instant.
export function ballKeys(trace) {
  const keys = trace.ball.map((b) => ({ t: b[0], p: [b[1], b[2], b[3]], vIn: [b[4], b[5], b[6]], vOut: [b[4], b[5], b[6]], contact: null }));
  for (const c of trace.contact) {
    const k = { t: c.t, p: c.p.slice(), vIn: c.v_in.slice(), vOut: c.v_out.slice(), contact: c };
    const same = keys.findIndex((x) => x.t === c.t && !x.contact);
    if (same >= 0) keys.splice(same, 1, k); else keys.push(k);
  }
  keys.sort((a, b) => a.t - b.t);
  return keys;
}

function findSegment(keys, t) {
  let lo = 0, hi = keys.length - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (keys[mid].t <= t) lo = mid; else hi = mid;
  }
  return lo;
}

export function ballAt(keys, t) {
  if (!keys.length) return null;
  if (t <= keys[0].t) return keys[0].p.slice();
  if (t >= keys[keys.length - 1].t) return keys[keys.length - 1].p.slice();
  const i = findSegment(keys, t);
  if (keys[i].t === t) return keys[i].p.slice();
  return hermite(keys[i], keys[i + 1], t);
}

function racketAt(samples, t) {
  if (!samples.length) return null;
  if (t <= samples[0][0]) return samples[0];
  if (t >= samples[samples.length - 1][0]) return samples[samples.length - 1];
  let lo = 0, hi = samples.length - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (samples[mid][0] <= t) lo = mid; else hi = mid;
  }
  const a = samples[lo], b = samples[hi];
  const s = (t - a[0]) / (b[0] - a[0]);
  return a.map((v, j) => v + s * (b[j] - v));
}

function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

export class Replay {
  constructor(parent, data) {
    this.data = data;
    this.entries = [];
    data.runs.forEach((r, ri) => {
      for (const tr of r.traces) {
        const rec = r.trials.find((t) => t.i === tr.trial);
        this.entries.push({ run: ri, seed: r.seed, trace: tr, record: rec });
      }
    });
    this.trial = -1;
    this.t = 0;
    this.t0 = 0;
    this.t1 = 0;
    this.frame = 0;
    this.playing = false;
    this.speed = 0.25;
    this.ball = null;
    this.racket = null;
    this.arm = null;  // the drawn chain at t: { q, points, centre, normal }
    this.chain = data.arm ? new ArmChain(data.arm) : null;
    this.webgl = false;
    if (!this.entries.length) {
      parent.appendChild(el('p', { class: 'absent' }, data.runs.some((r) => r.trials.length)
        ? 'No trial of this run has a trace (recording.trace_rate_hz is 0 in its scenario): nothing to replay.'
        : 'No trial records: nothing to replay.'));
      return;
    }
    this.buildControls(parent);
    this.buildScene(parent);
    this.setTrial(0);
    // The 3-D view is drawn at most once a frame, after whatever changed the replay's time
    // (scrubbing, playing, or a script calling setTime many times).
    const loop = (now) => {
      this.tick(now);
      if (this.dirty) this.draw3d();
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  buildControls(parent) {
    const c = el('div', { class: 'controls' });
    this.select = el('select', { id: 'replay-trial' });
    this.entries.forEach((e, k) => {
      const label = (this.data.runs.length > 1 ? `seed ${e.seed}, ` : '') +
        `trial ${e.trace.trial}` + (e.record ? ` (${e.record.phase}, ${e.record.outcome})` : '');
      this.select.appendChild(el('option', { value: String(k) }, label));
    });
    this.select.addEventListener('change', () => this.setTrial(Number(this.select.value)));
    this.playButton = el('button', { id: 'replay-play', type: 'button' }, 'Play');
    this.playButton.addEventListener('click', () => (this.playing ? this.pause() : this.play()));
    this.slider = el('input', { id: 'replay-scrub', type: 'range', min: '0', max: '1000', step: '1', value: '0' });
    this.slider.addEventListener('input', () => {
      this.pause();
      this.setTime(this.t0 + (Number(this.slider.value) / 1000) * (this.t1 - this.t0));
    });
    this.speedSelect = el('select', { id: 'replay-speed' });
    for (const s of [0.1, 0.25, 0.5, 1]) {
      const o = el('option', { value: String(s) }, `${s}×`);
      if (s === this.speed) o.selected = true;
      this.speedSelect.appendChild(o);
    }
    this.speedSelect.addEventListener('change', () => { this.speed = Number(this.speedSelect.value); });
    c.append(el('label', { for: 'replay-trial' }, 'trial'), this.select, this.playButton, this.slider,
      el('label', { for: 'replay-speed' }, 'speed'), this.speedSelect);
    parent.appendChild(c);
    this.view = el('div', { id: 'replay-view' });
    parent.appendChild(this.view);
    this.readout = el('div', { id: 'replay-readout' });
    parent.appendChild(this.readout);
    const legend = el('div', { class: 'legend' });
    for (const [name, colour] of Object.entries(kSurfaceColours)) {
      const span = el('span');
      const i = el('i');
      i.style.background = '#' + colour.toString(16).padStart(6, '0');
      span.append(i, document.createTextNode(`contact: ${name}`));
      legend.appendChild(span);
    }
    legend.appendChild(el('span', {}, 'orange: ball and its recorded path; red: racket and its path; grey: the arm\'s links ' +
      '(from the DH table and the recorded joint angles), hanging from the base (world origin). Drag to orbit, wheel to zoom.'));
    parent.appendChild(legend);
  }

  buildScene() {
    const g = this.data.geometry;
    const topZ = g.table_height_m - g.base_height_m;
    const floorZ = -g.base_height_m;
    const L = g.table_length_m, W = g.table_width_m, d = g.table_distance_m;
    const width = 900, height = 520;
    try {
      this.renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      this.view.appendChild(el('p', { class: 'absent' },
        'WebGL is not available in this browser, so the 3-D view is not drawn; the controls and the ' +
        'read-out below still follow the recorded trial.'));
      return;
    }
    this.webgl = true;
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(width, height);
    this.view.appendChild(this.renderer.domElement);
    const scene = new Scene();
    scene.background = new Color(0xeef2f6);
    this.scene = scene;
    const cam = new PerspectiveCamera(45, width / height, 0.05, 50);
    cam.up.set(0, 0, 1);
    // From behind the robot's right shoulder, so the arm is near and the whole flight in view.
    cam.position.set(2.9, 1.1, 0.35);
    this.camera = cam;
    this.controls = new OrbitControls(cam, this.renderer.domElement);
    this.controls.target.set(0, -(d + L / 2) + 0.6, topZ + 0.1);
    this.controls.update();
    this.controls.addEventListener('change', () => { this.dirty = true; });
    scene.add(new AmbientLight(0xffffff, 0.75));
    const sun = new DirectionalLight(0xffffff, 1.2);
    sun.position.set(1, 2, 4);
    scene.add(sun);

    const floor = new Mesh(new PlaneGeometry(8, 10), new MeshLambertMaterial({ color: 0xcfd6de }));
    floor.position.set(0, -(d + L / 2), floorZ);
    scene.add(floor);
    const thick = 0.03;
    const table = new Mesh(new BoxGeometry(W, L, thick), new MeshLambertMaterial({ color: 0x1f5f9e }));
    table.position.set(0, -(d + L / 2), topZ - thick / 2);
    scene.add(table);
    const lines = new LineBasicMaterial({ color: 0xffffff });
    const z = topZ + 0.001;
    const outline = [[-W / 2, -d], [W / 2, -d], [W / 2, -d - L], [-W / 2, -d - L], [-W / 2, -d]];
    scene.add(new Line(new BufferGeometry().setFromPoints(outline.map(([x, y]) => new Vector3(x, y, z))), lines));
    scene.add(new Line(new BufferGeometry().setFromPoints([new Vector3(0, -d, z), new Vector3(0, -d - L, z)]), lines));
    for (const sx of [-1, 1]) for (const sy of [0.1, 0.9]) {
      const leg = new Mesh(new BoxGeometry(0.05, 0.05, g.table_height_m - thick), new MeshLambertMaterial({ color: 0x444444 }));
      leg.position.set(sx * (W / 2 - 0.1), -d - sy * L, floorZ + (g.table_height_m - thick) / 2);
      scene.add(leg);
    }
    const netW = W + 2 * g.net_overhang_m;
    const net = new Mesh(new BoxGeometry(netW, 0.004, g.net_height_m),
      new MeshLambertMaterial({ color: 0x222222, transparent: true, opacity: 0.55 }));
    net.position.set(0, -(d + L / 2), topZ + g.net_height_m / 2);
    scene.add(net);
    // The WAM hangs from the base at the origin: draw the mount so the frame is visible.
    const mount = new Mesh(new BoxGeometry(0.2, 0.2, 0.08), new MeshLambertMaterial({ color: 0x7f8c8d }));
    mount.position.set(0, 0, 0.04);
    scene.add(mount);

    this.ballMesh = new Mesh(new SphereGeometry(g.ball_radius_m * 1.5, 20, 14), new MeshLambertMaterial({ color: 0xff8c00 }));
    scene.add(this.ballMesh);
    this.racketMesh = new Mesh(new CylinderGeometry(0.08, 0.08, 0.01, 32), new MeshLambertMaterial({ color: 0xc0392b }));
    this.racketMesh.visible = false;
    scene.add(this.racketMesh);
    // The arm: one cylinder per non-degenerate segment of the chain, a sphere at each joint.
    this.linkMeshes = [];
    this.jointMeshes = [];
    if (this.chain) {
      const linkMat = new MeshLambertMaterial({ color: 0x8a939c });
      const jointMat = new MeshLambertMaterial({ color: 0x3d4852 });
      for (let i = 0; i < 9; ++i) {
        const m = new Mesh(new CylinderGeometry(0.035, 0.035, 1, 16), linkMat);
        m.visible = false;
        scene.add(m);
        this.linkMeshes.push(m);
      }
      for (let i = 0; i < 9; ++i) {
        const m = new Mesh(new SphereGeometry(0.045, 16, 10), jointMat);
        m.visible = false;
        scene.add(m);
        this.jointMeshes.push(m);
      }
    }
    this.trialObjects = [];
  }

  setTrial(k) {
    const e = this.entries[k];
    this.trial = k;
    this.entry = e;
    this.keys = ballKeys(e.trace);
    this.contacts = e.trace.contact;
    this.racketSamples = e.trace.racket;
    this.t0 = this.keys.length ? this.keys[0].t : 0;
    this.t1 = this.keys.length ? this.keys[this.keys.length - 1].t : 0;
    if (this.racketSamples.length) {
      this.t0 = Math.min(this.t0, this.racketSamples[0][0]);
      this.t1 = Math.max(this.t1, this.racketSamples[this.racketSamples.length - 1][0]);
    }
    if (this.select) this.select.value = String(k);
    if (this.webgl) {
      for (const o of this.trialObjects) this.scene.remove(o);
      this.trialObjects = [];
      // The flight path, densely sampled from the same interpolation as the ball.
      const pts = [];
      const n = Math.max(2, Math.ceil((this.t1 - this.t0) * 600));
      for (let i = 0; i <= n; ++i) {
        const p = ballAt(this.keys, this.t0 + (i / n) * (this.t1 - this.t0));
        pts.push(new Vector3(p[0], p[1], p[2]));
      }
      const path = new Line(new BufferGeometry().setFromPoints(pts), new LineBasicMaterial({ color: 0xff8c00 }));
      this.trialObjects.push(path);
      for (const c of this.contacts) {
        const m = new Mesh(new CylinderGeometry(0.045, 0.045, 0.004, 24),
          new MeshLambertMaterial({ color: kSurfaceColours[c.surface] ?? 0x00aa00 }));
        // A flat disc on the surface (cylinder axis along z) marks where the ball touched it.
        m.rotation.x = Math.PI / 2;
        m.position.set(c.p[0], c.p[1], c.p[2]);
        this.trialObjects.push(m);
      }
      if (this.racketSamples.length) {
        const rp = this.racketSamples.flatMap((s) => [s[1], s[2], s[3]]);
        const geo = new BufferGeometry();
        geo.setAttribute('position', new Float32BufferAttribute(rp, 3));
        this.trialObjects.push(new Line(geo, new LineBasicMaterial({ color: 0xc0392b })));
      }
      for (const o of this.trialObjects) this.scene.add(o);
    }
    this.pause();
    this.setTime(this.t0);
  }

  setTime(t) {
    this.t = Math.min(Math.max(t, this.t0), this.t1);
    this.ball = ballAt(this.keys, this.t);
    const r = racketAt(this.racketSamples, this.t);
    this.racket = r ? { p: [r[1], r[2], r[3]], n: [r[4], r[5], r[6]] } : null;
    // The joint angles, interpolated like the racket between samples (exact at a sample).
    this.arm = null;
    if (r && r.length >= 14 && this.chain) {
      const q = r.slice(7, 14);
      this.arm = { q, ...this.chain.pose(q) };
    }
    if (this.slider && this.t1 > this.t0) {
      this.slider.value = String(Math.round(((this.t - this.t0) / (this.t1 - this.t0)) * 1000));
    }
    this.render();
  }

  play() {
    if (this.t >= this.t1) this.setTime(this.t0);
    this.playing = true;
    this.lastNow = null;
    if (this.playButton) this.playButton.textContent = 'Pause';
  }

  pause() {
    this.playing = false;
    if (this.playButton) this.playButton.textContent = 'Play';
  }

  tick(now) {
    if (!this.playing) return;
    if (this.lastNow !== null) {
      const dt = Math.min((now - this.lastNow) / 1000, 0.1) * this.speed;
      this.setTime(this.t + dt);
      ++this.frame;
      if (this.t >= this.t1) this.pause();
    }
    this.lastNow = now;
  }

  render() {
    const b = this.ball;
    const near = this.contacts.find((c) => Math.abs(c.t - this.t) < 1e-9);
    this.readout.textContent =
      `t = ${this.t.toFixed(4)} s of [${this.t0.toFixed(3)}, ${this.t1.toFixed(3)}] s   frame ${this.frame}\n` +
      `ball (world) = (${b[0].toFixed(4)}, ${b[1].toFixed(4)}, ${b[2].toFixed(4)}) m` +
      (near ? `   at contact with ${near.surface}` : '') + '\n' +
      `contacts: ${this.contacts.map((c) => `${c.surface} @ ${c.t.toFixed(4)} s`).join(', ') || 'none'}\n` +
      (this.racket ? `racket = (${this.racket.p.map((v) => v.toFixed(4)).join(', ')}) m`
        : 'racket: not in this trace (no arm in the run)') +
      (this.arm ? `\nq = (${this.arm.q.map((v) => v.toFixed(3)).join(', ')}) rad` : this.racket ? '\narm: this trace has no joint angles, only the racket is drawn' : '');
    this.view.setAttribute('data-t', String(this.t));
    if (!this.webgl) return;
    this.ballMesh.position.set(b[0], b[1], b[2]);
    this.dirty = true;
    if (this.racket) {
      this.racketMesh.visible = true;
      this.racketMesh.position.set(...this.racket.p);
      const n = new Vector3(...this.racket.n);
      if (n.lengthSq() > 0) this.racketMesh.quaternion.setFromUnitVectors(new Vector3(0, 1, 0), n.normalize());
    } else {
      this.racketMesh.visible = false;
    }
    this.drawArm();
  }

  // Draws the scene now (the animation loop does it once a frame when something changed).
  draw3d() {
    this.dirty = false;
    if (this.webgl) this.renderer.render(this.scene, this.camera);
  }

  drawArm() {
    const pts = this.arm ? this.arm.points : [];
    let k = 0;
    for (let i = 0; i + 1 < pts.length && k < this.linkMeshes.length; ++i) {
      const a = new Vector3(...pts[i]), b = new Vector3(...pts[i + 1]);
      const len = a.distanceTo(b);
      if (len < 1e-6) continue;  // coincident DH origins
      const m = this.linkMeshes[k++];
      m.visible = true;
      m.position.copy(a).add(b).multiplyScalar(0.5);
      m.scale.set(1, len, 1);
      m.quaternion.setFromUnitVectors(new Vector3(0, 1, 0), b.sub(a).normalize());
    }
    for (; k < this.linkMeshes.length; ++k) this.linkMeshes[k].visible = false;
    // Joints: the shoulder and the link origins (not the base nor the racket centre).
    this.jointMeshes.forEach((m, i) => {
      const p = pts[i + 1];
      m.visible = !!p && i + 2 < pts.length;
      if (m.visible) m.position.set(...p);
    });
  }

  // Ball position as drawn (the mesh), for tests.
  ballMeshPosition() {
    return this.webgl ? [this.ballMesh.position.x, this.ballMesh.position.y, this.ballMesh.position.z] : this.ball;
  }
}
