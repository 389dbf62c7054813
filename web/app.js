/* armsim page: one session per tab, its state streamed by Server-Sent Events. Every arm
 * is a chain of sections and the page has one path for all of them: per section a
 * slider and a number box per actuator (named as the server names the pressures: p1, p2
 * for the planar arm, p_J_A otherwise; test ids p1, p-J-A), a bend pad and an extension
 * slider (through the server's section inverse), and its readouts; the arm's readouts
 * and uPlot's s and theta over the last seconds. An arm that bends in its x-z plane
 * (every section of two actuators) is drawn on a canvas from the front of that plane;
 * any other in a 3D view (view3d.js, three.js) that frames the arm, orbits and sends
 * the tip where it is clicked. The server frame tab reloads its PNG off screen (the
 * last good one stays), seen as the arm view sees it. */
'use strict';

const $ = (id) => document.getElementById(id);
const PLOT_WINDOW_S = 10;

let session = null;        // id
let source = null;         // EventSource
let last = null;           // latest state
let view = 'canvas';
let reconnectTimer = null;
let drawQueued = false;
let scene = null;          // the scene's static part for the canvas (GET .../scene)
const hist = { t: [], s: [], th: [] };

function setStatus(text, kind) {
  const el = $('status');
  el.textContent = text;
  el.className = 'status ' + (kind || '');
}

async function api(method, path, body) {
  const opts = { method, headers: {} };
  if (body !== undefined) {
    opts.headers['Content-Type'] = 'application/json';
    opts.body = JSON.stringify(body);
  }
  const r = await fetch(path, opts);
  const text = await r.text();
  let doc = null;
  try { doc = text ? JSON.parse(text) : null; } catch (e) { doc = null; }
  if (!r.ok) {
    const err = new Error(doc && doc.error ? doc.error.message : `${r.status} ${r.statusText}`);
    err.status = r.status;
    throw err;
  }
  return doc;
}

/* --- session and stream --- */

let flat = true;           // the arm bends in its x-z plane: drawn on the canvas, from the front

async function newSession() {
  const body = {
    preset: $('preset').value,
    arm: $('arm-kind').value,
    modules: Number($('modules').value),
    gravity: $('gravity').checked,
  };
  const old = session;
  const st = await api('POST', '/api/sessions', body);
  session = st.id;
  flat = st.model.sections.every((sec) => sec.actuators === 2);
  if (old) api('DELETE', `/api/sessions/${old}`).catch(() => {});
  hist.t.length = hist.s.length = hist.th.length = 0;
  const cv = flat ? $('arm') : $('arm3d');
  scene = await api('GET', `/api/sessions/${session}/scene?width=${cv.width}&height=${cv.height}`);
  document.documentElement.style.setProperty('--bg', scene.background);
  buildControls(st);
  if (!flat) start3d();
  setView(view);
  onState(st);
  $('csv').href = `/api/sessions/${session}/trajectory.csv`;
  connect();
}

function connect() {
  if (source) source.close();
  source = new EventSource(`/api/sessions/${session}/events`);
  source.onopen = () => setStatus('live', 'ok');
  source.onmessage = (e) => {
    onState(JSON.parse(e.data));
  };
  source.onerror = () => {
    setStatus('connection lost, reconnecting…', 'lost');
    source.close();
    source = null;
    scheduleReconnect();
  };
}

/* back when the server answers again; a restarted server has forgotten the session */
function scheduleReconnect() {
  if (reconnectTimer) return;
  reconnectTimer = setTimeout(async () => {
    reconnectTimer = null;
    try {
      await api('GET', '/api/health');
    } catch (e) {
      scheduleReconnect();
      return;
    }
    try {
      await api('GET', `/api/sessions/${session}`);
      connect();
    } catch (e) {
      if (e.status === 404) {
        try { await newSession(); } catch (e2) { scheduleReconnect(); }
      } else {
        scheduleReconnect();
      }
    }
  }, 1000);
}

/* --- pressures --- */

let pending = null;
let inflight = false;

/* latest values win: at most one request in flight */
async function sendPressures() {
  pending = { pressures: sliderPressures() };
  if (inflight || !session) return;
  inflight = true;
  while (pending) {
    const body = pending;
    pending = null;
    try {
      await api('POST', `/api/sessions/${session}/pressures`, body);
    } catch (e) {
      setStatus(e.message, 'lost');
    }
  }
  inflight = false;
}

/* --- state --- */

function fmt(v, d) { return Number.isFinite(v) ? v.toFixed(d) : '–'; }

/* The arm's readouts for every arm: its length (the sections' sum), its first section's
 * bend (signed in its plane for a two-actuator section: the planar arm's theta), the
 * tip (the view's axes); each section's bend, direction and length */
function onState(st) {
  last = st;
  let s = 0;
  st.sections.forEach((sec, j) => {
    s += sec.s;
    const S = j + 1;
    if (!$(`bend-${S}`)) return;
    $(`bend-${S}`).textContent = fmt(sec.theta_deg, 2);
    $(`phi-${S}`).textContent = fmt(sec.phi_deg, 1);
    $(`length-${S}`).textContent = fmt(sec.s, 4);
    drawPad(j, sec);
  });
  const first = st.sections[0], inPlane = st.model.sections[0].actuators === 2;
  const theta = first.theta_deg * (inPlane && Math.cos(first.phi_deg * Math.PI / 180) < 0 ? -1 : 1);
  $('t').textContent = fmt(st.t, 2);
  $('s').textContent = fmt(s, 4);
  $('theta').textContent = fmt(theta, 2);
  $('tip').textContent = `(${st.tip.map((v) => fmt(v, 4)).join(', ')}) m`;
  $('rtf').textContent = st.solver.realtime_factor > 0 ? `${Math.round(st.solver.realtime_factor)}x` : '–';
  $('solver').textContent = st.solver.status === 'ok' ? 'ok' : `error: ${st.solver.last_error}`;
  const n = hist.t.length;
  if (n && st.t < hist.t[n - 1]) { hist.t.length = hist.s.length = hist.th.length = 0; } // reset
  hist.t.push(st.t); hist.s.push(s); hist.th.push(theta);
  while (hist.t.length && hist.t[0] < st.t - PLOT_WINDOW_S) { hist.t.shift(); hist.s.shift(); hist.th.shift(); }
  if (!drawQueued) {
    drawQueued = true;
    requestAnimationFrame(() => {
      drawQueued = false;
      if (flat) draw();
      else if (window.armView3d && last && last.scene) window.armView3d.update(last.scene.primitives);
      updatePlots();
    });
  }
}

/* --- canvas: another backend of the renderer's scene (render/scene.c) ---
 * The server sends the scene's primitives, coloured and sized as the renderer draws
 * them, and the camera's matrix for this canvas; this draws them flat, in the order
 * they come (the renderer's painter order: grid, clamp, arrow, then the arm). */

/* world point (m) -> canvas pixel, through the camera's column-major view_proj */
function project(p) {
  const m = scene.camera.view_proj, W = scene.camera.width, H = scene.camera.height;
  const x = m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12];
  const y = m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13];
  const w = m[3] * p[0] + m[7] * p[1] + m[11] * p[2] + m[15];
  return [(x / w + 1) / 2 * W, (1 - y / w) / 2 * H];
}

/* a world length r (m) at p, in pixels */
function pixels(p, r) {
  const a = project(p), b = project([p[0] + r, p[1], p[2]]);
  return Math.hypot(b[0] - a[0], b[1] - a[1]);
}

function drawPrimitive(g, q) {
  g.fillStyle = g.strokeStyle = q.color;
  if (q.kind === 'box') {
    const a = project(q.lo), b = project(q.hi);
    const x0 = Math.min(a[0], b[0]), y0 = Math.min(a[1], b[1]);
    g.fillRect(x0, y0, Math.max(1, Math.abs(b[0] - a[0])), Math.max(1, Math.abs(b[1] - a[1])));
  } else if (q.kind === 'tube') {
    g.lineWidth = Math.max(1, 2 * pixels(q.points[0], q.radius));
    g.beginPath();
    q.points.forEach((p, i) => { const [x, y] = project(p); if (i) g.lineTo(x, y); else g.moveTo(x, y); });
    g.stroke();
  } else if (q.kind === 'sphere') {
    const [x, y] = project(q.center);
    g.beginPath();
    g.arc(x, y, Math.max(1, pixels(q.center, q.radius)), 0, 2 * Math.PI);
    g.fill();
  } else if (q.kind === 'cone') {
    const b = project(q.base), t = project(q.apex), r = pixels(q.base, q.radius);
    const len = Math.hypot(t[0] - b[0], t[1] - b[1]) || 1, nx = -(t[1] - b[1]) / len, ny = (t[0] - b[0]) / len;
    g.beginPath();
    g.moveTo(b[0] + nx * r, b[1] + ny * r);
    g.lineTo(b[0] - nx * r, b[1] - ny * r);
    g.lineTo(t[0], t[1]);
    g.fill();
  }
}

/* the pressure colour bar where the renderer puts it, the actuators' marks on it */
function drawLegend(g, marks) {
  const L = scene.legend, [x0, y0, x1, y1] = L.rect, n = L.stops.length - 1;
  const grad = g.createLinearGradient(0, y1 - 1, 0, y0);
  L.stops.forEach((c, k) => grad.addColorStop(k / n, c));
  g.fillStyle = grad;
  g.fillRect(x0, y0, x1 - x0, y1 - y0);
  g.fillStyle = '#1f2126';
  g.font = '12px system-ui, sans-serif';
  g.textAlign = 'center';
  g.fillText(`${Math.round(L.p_max)}`, (x0 + x1) / 2, y0 - 6);
  g.fillText(`${Math.round(L.p_min)} kPa`, (x0 + x1) / 2, y1 + 16);
  g.textAlign = 'start';
  marks.forEach((u, a) => { /* numbered, as the renderer does, for an arm of two */
    const y = y0 + Math.round((1 - u) * (y1 - y0 - 1));
    g.fillRect(x0 - 3, y, x1 - x0 + 6, 2);
    if (marks.length === 2) g.fillText(String(a + 1), x1 + 5, y + 4);
  });
}

function draw() {
  const st = last;
  if (!st || !scene || !st.scene || view !== 'canvas' || !flat) return;
  const cv = $('arm'), g = cv.getContext('2d');
  g.fillStyle = scene.background;
  g.fillRect(0, 0, cv.width, cv.height);
  g.lineCap = 'round';
  g.lineJoin = 'round';
  for (const q of scene.primitives) drawPrimitive(g, q);
  for (const q of st.scene.primitives) drawPrimitive(g, q);
  drawLegend(g, st.scene.legend_marks);
}

/* --- the controls: per section, its actuators' sliders, a bend pad, its readouts --- */

let sections = [];         // per section: {actuators, angles}
let pressureIds = [];      // the sliders' ids, in the order of the pressures

function el(tag, attrs, ...kids) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const k of kids) e.append(k);
  return e;
}

/* per section: a slider and a number box per actuator (400 slider steps span the range
 * exactly, so End reaches p_max), a bend pad and an extension slider (through the
 * section inverse), and its readouts */
function buildControls(st) {
  const box = $('pressure-controls'), lim = st.limits, names = st.model.pressure_names;
  box.replaceChildren();
  sections = st.model.sections.map((sec) => ({ actuators: sec.actuators, angles: sec.actuator_angles_deg }));
  pressureIds = names.map((n) => n.replace(/_/g, '-'));
  const step = String((lim.p_max - lim.p_min) / 400);
  let i = 0;
  sections.forEach((sec, j) => {
    const S = j + 1, legend = sections.length > 1 ? `Section ${S} (kPa absolute)` : 'Pressures (kPa absolute)';
    const fs = el('fieldset', { class: 'section' }, el('legend', { text: legend }));
    for (let a = 0; a < sec.actuators; a++, i++) {
      const id = pressureIds[i];
      const range = el('input', { type: 'range', id, 'data-testid': id, min: lim.p_min, max: lim.p_max, step, value: st.pressures[i] });
      const num = el('input', { type: 'number', id: `${id}n`, 'aria-label': `${names[i]} in kPa`, min: lim.p_min, max: lim.p_max, step: 'any', value: range.value });
      range.addEventListener('input', () => { num.value = range.value; sendPressures(); });
      num.addEventListener('change', () => {
        const v = Math.min(lim.p_max, Math.max(lim.p_min, Number(num.value)));
        num.value = v;
        range.value = v;
        sendPressures();
      });
      fs.append(el('label', { for: id, text: `${names[i]} ` }, el('span', { class: 'hint', text: `actuator ${a + 1}, at ${sec.angles[a]}°` })),
                el('div', { class: 'pair' }, range, num));
    }
    const pad = el('canvas', { id: `bendpad-${S}`, 'data-testid': `bendpad-${S}`, width: 120, height: 120, class: 'bendpad',
                              'aria-label': `section ${S}: drag for the bend (direction and size)` });
    const ext = el('input', { type: 'range', id: `extension-${S}`, 'data-testid': `extension-${S}`, min: st.sections[j].s, max: (st.sections[j].s * 1.25).toFixed(4), step: 'any', value: st.sections[j].s });
    wirePad(pad, ext, j);
    fs.append(el('div', { class: 'bendbox' }, pad, el('label', { for: ext.id, text: 'extension, m ' }, ext)));
    fs.append(el('dl', { class: 'readouts' },
      el('dt', { text: 'bend' }), el('dd', {}, el('span', { id: `bend-${S}`, 'data-testid': `bend-${S}`, text: '–' }), ' deg'),
      el('dt', { text: 'direction' }), el('dd', {}, el('span', { id: `phi-${S}`, 'data-testid': `phi-${S}`, text: '–' }), ' deg'),
      el('dt', { text: 'length' }), el('dd', {}, el('span', { id: `length-${S}`, 'data-testid': `length-${S}`, text: '–' }), ' m')));
    box.append(fs);
  });
}

function sliderPressures() { return pressureIds.map((id) => Number($(id).value)); }

function setSliders(p) {
  pressureIds.forEach((id, i) => {
    $(id).value = p[i];
    $(`${id}n`).value = Number(p[i]).toFixed(3);
  });
}

/* the inverse on the server; its pressures are applied there and shown here */
async function inverse(body) {
  try {
    const r = await api('POST', `/api/sessions/${session}/inverse`, body);
    setSliders(r.pressures);
    setStatus(r.reachable ? 'live' : 'out of reach: the nearest the arm gets', r.reachable ? 'ok' : 'lost');
  } catch (e) {
    setStatus(e.message, 'lost');
  }
}

const PAD_MAX_DEG = 90;  // the pad's edge

/* the pad: its centre straight, the direction of a point the bend's (x right, y up),
 * its distance the bend up to 90 deg; drawn with the section's bend now */
function wirePad(pad, ext, j) {
  let busy = false, down = false;
  const send = async (e) => {
    if (busy) return;
    const r = pad.width / 2, dx = e.offsetX - r, dy = r - e.offsetY;
    const th = Math.min(1, Math.hypot(dx, dy) / r) * PAD_MAX_DEG * Math.PI / 180, s = Number(ext.value);
    busy = true;
    await inverse({ section: j + 1, s, kappa: th / s, phi_deg: Math.atan2(dy, dx) * 180 / Math.PI });
    busy = false;
  };
  pad.addEventListener('pointerdown', (e) => { down = true; send(e); });
  pad.addEventListener('pointermove', (e) => { if (down) send(e); });
  window.addEventListener('pointerup', () => { down = false; });
  ext.addEventListener('change', () => {
    const st = last && last.sections && last.sections[j];
    if (st) inverse({ section: j + 1, s: Number(ext.value), kappa: st.theta_deg * Math.PI / 180 / Number(ext.value), phi_deg: st.phi_deg });
  });
}

function drawPad(j, sec) {
  const pad = $(`bendpad-${j + 1}`);
  if (!pad) return;
  const g = pad.getContext('2d'), r = pad.width / 2;
  g.clearRect(0, 0, pad.width, pad.height);
  g.strokeStyle = '#c8ccd4';
  g.beginPath();
  g.arc(r, r, r - 1, 0, 2 * Math.PI);
  g.moveTo(0, r); g.lineTo(2 * r, r); g.moveTo(r, 0); g.lineTo(r, 2 * r);
  g.stroke();
  const f = Math.min(1, sec.theta_deg / PAD_MAX_DEG) * (r - 4), phi = sec.phi_deg * Math.PI / 180;
  g.fillStyle = '#e0301e';
  g.beginPath();
  g.arc(r + f * Math.cos(phi), r - f * Math.sin(phi), 4, 0, 2 * Math.PI);
  g.fill();
}

/* the 3D view, once view3d.js (a module, loaded after this script) is there */
function start3d() {
  const go = () => {
    const ok = window.armView3d.init($('arm3d'), () => { if (view === 'frame') refreshFrame(); }, pickTip,
                                     (held) => { $('view-hold').checked = held; });
    if (!ok) { setStatus('no WebGL here: the 3D view is off; the server frame tab still works', 'lost'); return; }
    window.armView3d.setScene(scene);
    if (last && last.scene) window.armView3d.update(last.scene.primitives);
  };
  if (window.armView3d) go();
  else window.addEventListener('armview3d', go, { once: true });
}

/* a click in the 3D view: the point on the plane through the tip, facing the camera,
 * to the arm inverse (world X, Y, Z -> the arm's x = X, y = Z, z = -Y) */
function pickTip(x, y) {
  if (!last || !last.scene) return;
  const tipWorld = [last.tip[0], -last.tip[2], last.tip[1]];
  const w = window.armView3d.pick(x, y, tipWorld);
  if (w) inverse({ tip: [w[0], w[2], -w[1]] });
}

/* --- plots (uPlot) --- */

let plotS = null, plotTh = null, lastPlot = 0;

function makePlots() {
  const mk = (label, unit) => new uPlot({
    width: 380, height: 180, title: `${label} (${unit})`,
    scales: { x: { time: false } },
    series: [{ label: 't (s)' }, { label, stroke: '#21918c', width: 2 }],
    axes: [{ label: 't (s)' }, {}],
  }, [[], []], $('plots'));
  plotS = mk('s', 'm');
  plotTh = mk('θ', 'deg');
}

function updatePlots() {
  const now = performance.now();
  if (!plotS || now - lastPlot < 100) return;
  lastPlot = now;
  plotS.setData([hist.t.slice(), hist.s.slice()]);
  plotTh.setData([hist.t.slice(), hist.th.slice()]);
}

/* --- views --- */

/* The server frame reloads every 100 ms after the last one arrived (1 s after one
 * failed). Each frame loads into an off-screen Image and takes the visible one's place
 * only once it has loaded and decoded, so the page never shows a half-loaded or broken
 * frame: while a reload is in flight, and after one failed, the last good frame stays
 * (with its natural size), and a note says a reload failed. One load at a time; a
 * camera change during one asks for another right after it. */
let frameTimer = null;
let frameLoading = null;   // the Image in flight
let frameAgain = false;    // something changed while it loaded: load again at once

function frameUrl() {
  /* seen as the arm view sees it: the canvas draws the scene's own camera (the server's
   * default); the 3D view, following the arm, its direction (the server frames the arm
   * as it is, clear of the frame's text), and held, its camera as it is, target included */
  const v3 = !flat && window.armView3d, c = v3 ? v3.orbit : null;
  const dir = c ? [c.az, c.el].map((v) => v.toFixed(3)).join(',') : '';
  const cam = !c ? '' : !v3.held ? `&camera=${dir}`
    : `&camera=${dir},${c.dist.toFixed(4)},${c.target.map((v) => v.toFixed(4)).join(',')}`;
  return `/api/sessions/${session}/frame.png?width=640&height=480${cam}&t=${Date.now()}`;
}

function refreshFrame() {
  clearTimeout(frameTimer);
  frameTimer = null;
  if (view !== 'frame' || !session) return;
  if (frameLoading) { frameAgain = true; return; }
  const url = frameUrl(), next = new Image();
  frameLoading = next;
  /* a frame that does not come within 10 s is given up (and counts as failed) */
  const watchdog = setTimeout(() => { done(false); next.src = ''; }, 10000);
  const done = (ok) => {
    if (frameLoading !== next) return;
    clearTimeout(watchdog);
    frameLoading = null;
    if (ok) showFrame(next, url);
    const note = $('frame-note');
    note.hidden = ok || view !== 'frame';
    note.textContent = ok ? '' : 'a frame failed to load: showing the last good one, retrying';
    const again = frameAgain;
    frameAgain = false;
    if (view !== 'frame') return;
    if (again) refreshFrame();
    else frameTimer = setTimeout(refreshFrame, ok ? 100 : 1000);
  };
  next.src = url;
  next.decode().then(() => done(true), () => done(false));
}

/* the loaded frame in the visible one's place, as that element (id, test id, size) */
function showFrame(next, url) {
  const cur = $('frame');
  for (const a of ['id', 'data-testid', 'alt', 'width', 'height']) next.setAttribute(a, cur.getAttribute(a));
  next.hidden = cur.hidden;
  cur.replaceWith(next);
  $('png').href = url;
}

async function showValidation() {
  const el = $('validation');
  if (el.dataset.loaded) return;
  try {
    const v = await api('GET', '/api/validation');
    const f = (x, d) => (x === null || x === undefined ? '–' : Number(x).toFixed(d));
    let html = `<p>${v.preset} preset, ${v.modules} modules: steady states against the paper's prototype (Tables II and III) and the paper's own model.</p>`;
    html += '<table><thead><tr><th>table</th><th>p1 kPa</th><th>p2 kPa</th><th>s meas</th><th>s paper</th><th>s ours</th><th>θ meas</th><th>θ paper</th><th>θ ours</th></tr></thead><tbody>';
    for (const r of v.rows) {
      html += `<tr><td>${r.gravity ? 'II' : 'III'}</td><td>${f(r.p1, 1)}</td><td>${f(r.p2, 1)}</td><td>${f(r.s_measured, 3)}</td><td>${f(r.s_paper, 3)}</td><td>${f(r.s_model, 3)}</td><td>${f(r.theta_measured, 1)}</td><td>${f(r.theta_paper, 1)}</td><td>${f(r.theta_model, 1)}</td></tr>`;
    }
    html += '</tbody></table><table><thead><tr><th>RMS</th><th>s paper mm</th><th>θ paper deg</th><th>s ours mm</th><th>θ ours deg</th></tr></thead><tbody>';
    for (const [name, t] of [['Table II (gravity)', v.summary.table2], ['Table III (no gravity)', v.summary.table3]]) {
      html += `<tr><td>${name}</td><td>${f(t.rms_s_paper_mm, 2)}</td><td>${f(t.rms_theta_paper_deg, 2)}</td><td>${f(t.rms_s_model_mm, 2)}</td><td>${f(t.rms_theta_model_deg, 2)}</td></tr>`;
    }
    el.innerHTML = html + '</tbody></table>';
    el.dataset.loaded = '1';
  } catch (e) {
    el.textContent = `validation unavailable: ${e.message}`;
  }
}

function setView(v) {
  view = v;
  for (const [name, id] of [['canvas', 'tab-canvas'], ['frame', 'tab-frame'], ['validation', 'tab-validation']])
    $(id).setAttribute('aria-selected', String(name === v));
  $('arm').hidden = v !== 'canvas' || !flat;
  $('arm3d').hidden = v !== 'canvas' || flat;
  $('frame').hidden = v !== 'frame';
  $('frame-note').hidden = v !== 'frame' || !$('frame-note').textContent;
  $('validation').hidden = v !== 'validation';
  $('view-camera').hidden = flat || v === 'validation';
  clearTimeout(frameTimer);
  if (v === 'frame') refreshFrame();
  if (v === 'validation') showValidation();
  if (v === 'canvas') draw();
}

/* --- start --- */

function init() {
  $('reset').onclick = () => session && api('POST', `/api/sessions/${session}/reset`).then(onState).catch((e) => setStatus(e.message, 'lost'));
  $('steady').onclick = () => session && api('POST', `/api/sessions/${session}/equilibrium`).then(onState).catch((e) => setStatus(e.message, 'lost'));
  $('apply').onclick = () => newSession().catch((e) => setStatus(e.message, 'lost'));
  $('arm-kind').onchange = () => newSession().catch((e) => setStatus(e.message, 'lost'));
  $('tab-canvas').onclick = () => setView('canvas');
  $('tab-frame').onclick = () => setView('frame');
  $('tab-validation').onclick = () => setView('validation');
  $('view-fit').onclick = () => window.armView3d && window.armView3d.fit();
  $('view-hold').onchange = () => window.armView3d && window.armView3d.hold($('view-hold').checked);
  $('png').addEventListener('click', () => { if (session) $('png').href = `/api/sessions/${session}/frame.png?width=1280&height=960`; });
  window.addEventListener('pagehide', () => {
    if (session) fetch(`/api/sessions/${session}`, { method: 'DELETE', keepalive: true });
  });
  if (window.uPlot) makePlots();
  newSession().catch((e) => { setStatus(`cannot start a session: ${e.message}`, 'lost'); scheduleReconnect(); });
}

init();
