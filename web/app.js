/* armsim page: one session per tab, its state streamed by Server-Sent Events. Every arm
 * is a chain of sections and the page has one path for all of them: per section a
 * slider and a number box per actuator (named as the server names the pressures: p1, p2
 * for the planar arm, p_J_A otherwise; test ids p1, p-J-A), a bend pad and an extension
 * slider (through the server's section inverse), and its readouts; the arm's readouts
 * and uPlot's s and theta over the last seconds. An arm that bends in its x-z plane
 * (every section of two actuators) is drawn on a canvas from the front of that plane;
 * any other in a 3D view (view3d.js, three.js) that frames the arm, orbits and sends
 * the tip where it is clicked. The server frame tab reloads its PNG off screen (the
 * last good one stays), seen as the arm view sees it. A world (GET /api/worlds) makes the
 * session of its arm, obstacles and pressures; the obstacles in place, the free objects
 * and the contact forces of each state are drawn in either view, and an obstacle dragged
 * there is moved on the server (POST .../obstacles), its refusal shown. Each slider is
 * the command; a bar under it shows the pressure in the chamber (the state's
 * "pressures"; under the ideal supply the same). The follow box sends the tip along a
 * circle or a path drawn on the view (POST .../follow), the target and its path drawn
 * there, the error shown live. */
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

/* A new session: of the world chosen (its arm; the preset, and the modules and gravity
 * where the boxes differ from what the world showed), or of the model box */
async function newSession() {
  const w = $('world').value;
  let body;
  if (w) {
    body = { world: w, preset: $('preset').value };
    if (worldShown && worldShown.name === w) {
      if (Number($('modules').value) !== worldShown.modules) body.modules = Number($('modules').value);
      if ($('gravity').checked !== worldShown.gravity) body.gravity = $('gravity').checked;
    }
  } else {
    body = {
      preset: $('preset').value,
      arm: $('arm-kind').value,
      modules: Number($('modules').value),
      gravity: $('gravity').checked,
    };
  }
  const old = session;
  const st = await api('POST', '/api/sessions', body);
  session = st.id;
  /* the model box shows the session's model (a world's own arm, modules, gravity) */
  $('arm-kind').value = st.model.arm;
  $('modules').value = st.model.sections[0].modules;
  $('gravity').checked = st.model.gravity;
  worldShown = w ? { name: w, modules: st.model.sections[0].modules, gravity: st.model.gravity } : null;
  const wd = worlds.find((x) => x.name === w);
  $('world-desc').textContent = wd ? wd.description : '';
  dragging = null;
  preview = null;
  obstacleMessage('');
  flat = st.model.sections.every((sec) => sec.actuators === 2);
  followPath = null;
  stroke = null;
  setDrawMode(false);
  circleDefaults(st);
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
  worldReadouts(st);
  updateBars(st);
  followReadouts(st);
  const n = hist.t.length;
  if (n && st.t < hist.t[n - 1]) { hist.t.length = hist.s.length = hist.th.length = 0; } // reset
  hist.t.push(st.t); hist.s.push(s); hist.th.push(theta);
  while (hist.t.length && hist.t[0] < st.t - PLOT_WINDOW_S) { hist.t.shift(); hist.s.shift(); hist.th.shift(); }
  requestDraw();
}

/* the views drawn at the next frame (once, however many states came) */
function requestDraw() {
  if (!drawQueued) {
    drawQueued = true;
    requestAnimationFrame(() => {
      drawQueued = false;
      if (flat) draw();
      else if (window.armView3d && last && last.scene) {
        world3d();
        follow3d();
        window.armView3d.update(last.scene.primitives);
        handles3d();
      }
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
  drawWorld(g, st);
  drawFollow(g, st);
  drawLegend(g, st.scene.legend_marks);
}

/* --- the world: obstacles, objects, contact forces ---
 * Everything here is in the arm's base frame (m; x, y, z with z down the hanging arm)
 * as the state gives it; the views' world frame is (X, Y, Z) = (x, -z, y). */

let worlds = [];           // GET /api/worlds
let worldShown = null;     // the world the session was made of: {name, modules, gravity}
let preview = null;        // the obstacles as a drag has them, until the server has answered
let dragging = null;       // {index, orig: [obstacles], from: [x, y, z] (canvas drags)}
let arrowScale = 0;        // m of arrow per N of contact force (1-2-5 steps)

const OBST_COLOR = '#7d8491', OBJ_COLOR = '#c07a3a', ARROW_COLOR = '#d81b60';

async function loadWorlds() {
  try {
    worlds = (await api('GET', '/api/worlds')).worlds;
  } catch (e) {
    worlds = [];
  }
  const sel = $('world');
  sel.replaceChildren(el('option', { value: '', text: 'none' }));
  for (const w of worlds) {
    const o = el('option', { value: w.name, text: w.error ? `${w.name} (does not read)` : `${w.name} (${w.arm})` });
    if (w.error) { o.disabled = true; o.title = w.error; }
    else if (w.description) o.title = w.description;
    sel.append(o);
  }
}

const toWorld = (p) => [p[0], -p[2], p[1]];
const fromWorld = (w) => [w[0], w[2], -w[1]];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const scale = (a, k) => [a[0] * k, a[1] * k, a[2] * k];
const dot3 = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const norm3 = (a) => Math.hypot(a[0], a[1], a[2]);

/* the arm's tip in the base frame (the planar arm's state gives [x, z]) */
function tip3(st) { return st.tip.length === 2 ? [st.tip[0], 0, st.tip[1]] : st.tip.slice(); }

/* the obstacles drawn: a drag's, else the state's */
function shownObstacles(st) { return preview || (st && st.obstacles) || []; }

/* the point of obstacle o nearest p, on its surface */
function surfacePoint(o, p) {
  if (o.type === 'plane') return sub(p, scale(o.normal, dot3(o.normal, sub(p, o.point))));
  let c = o.center;
  if (o.type === 'capsule') {
    const ab = sub(o.b, o.a), L2 = dot3(ab, ab);
    const t = L2 > 0 ? Math.max(0, Math.min(1, dot3(sub(p, o.a), ab) / L2)) : 0;
    c = add(o.a, scale(ab, t));
  }
  const d = sub(p, c), n = norm3(d);
  return n > 0 ? add(c, scale(d, o.radius / n)) : c;
}

/* where an obstacle is taken hold of: a plane where the tip's perpendicular meets it, a
 * sphere at its centre, a capsule at its middle */
function handleOf(o, st) {
  if (o.type === 'plane') return surfacePoint(o, tip3(st));
  if (o.type === 'sphere') return o.center.slice();
  return scale(add(o.a, o.b), 0.5);
}

/* obstacle i of list moved by d (m): a plane along its normal only */
function moved(list, i, d) {
  return list.map((o, k) => {
    if (k !== i) return o;
    if (o.type === 'plane') return { ...o, point: add(o.point, scale(o.normal, dot3(d, o.normal))) };
    if (o.type === 'sphere') return { ...o, center: add(o.center, d) };
    return { ...o, a: add(o.a, d), b: add(o.b, d) };
  });
}

/* a free object as an obstacle-like shape at its pose: a capsule's axis is its body z */
function objectShape(ob) {
  if (ob.type === 'sphere') return { type: 'sphere', center: ob.position, radius: ob.radius };
  const [w, x, y, z] = ob.orientation;
  const axis = [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];
  const h = scale(axis, ob.length / 2);
  return { type: 'capsule', a: sub(ob.position, h), b: add(ob.position, h), radius: ob.radius };
}

/* each contact's force on the arm (fn normal + ft, N), from the obstacle's surface */
function arrows(st) {
  const obst = st.obstacles || [];
  return (st.contacts || []).map((c) => {
    const o = obst[c.obstacle - 1];
    const f = add(scale(c.normal, c.fn), c.ft);
    return { from: o ? surfacePoint(o, c.point) : c.point, force: f };
  });
}

/* the arrows' scale, m per N, in 1-2-5 steps: the longest arrow 20 to 120 mm, changed
 * only when it leaves that band (so that it does not flicker) */
function updateArrowScale(list) {
  const fmax = Math.max(0, ...list.map((a) => norm3(a.force)));
  if (!(fmax > 0)) return arrowScale;
  const len = fmax * arrowScale;
  if (arrowScale > 0 && len >= 0.02 && len <= 0.12) return arrowScale;
  const want = 0.06 / fmax, e = Math.floor(Math.log10(want)), m = want / 10 ** e;
  arrowScale = (m >= 5 ? 5 : m >= 2 ? 2 : 1) * 10 ** e;
  return arrowScale;
}

function scaleText() {
  if (!(arrowScale > 0)) return '–';
  const mm = 1000 * arrowScale;
  return `1 N = ${mm >= 1 ? +mm.toPrecision(3) : mm.toExponential(1)} mm`;
}

function describe(o) {
  const v = (a) => `(${a.map((x) => fmt(x, 3)).join(', ')})`;
  if (o.type === 'plane') return `plane through ${v(o.point)} m, normal ${v(o.normal)}`;
  if (o.type === 'sphere') return `sphere at ${v(o.center)} m, radius ${fmt(o.radius, 3)} m`;
  return `capsule ${v(o.a)} to ${v(o.b)} m, radius ${fmt(o.radius, 3)} m`;
}

let listKey = '';

/* the contact readouts and the obstacle list (rebuilt when the obstacles change) */
function worldReadouts(st) {
  const touching = st.contact_count !== undefined;
  $('contact-count').textContent = touching ? String(st.contact_count) : '–';
  $('contact-force').textContent = touching ? fmt(st.contact_force.reduce((a, b) => a + b, 0), 3) : '–';
  updateArrowScale(arrows(st));
  $('contact-scale').textContent = scaleText();
  const list = shownObstacles(st), key = JSON.stringify(list);
  if (key === listKey) return;
  listKey = key;
  $('obstacle-list').replaceChildren(...list.map((o, i) =>
    el('li', { 'data-testid': 'obstacle', 'data-index': i + 1, 'data-type': o.type, text: `${i + 1}: ${describe(o)}` })));
  $('obstacle-hint').hidden = list.length === 0;
}

/* each obstacle's handle where the view shows it: data-x, data-y (CSS px from the
 * view's top left corner), data-view (canvas or 3d) */
function placeHandles(st, project, view) {
  const items = $('obstacle-list').children, list = shownObstacles(st);
  list.forEach((o, i) => {
    if (!items[i]) return;
    const [x, y] = project(handleOf(o, st));
    items[i].dataset.x = x.toFixed(1);
    items[i].dataset.y = y.toFixed(1);
    items[i].dataset.view = view;
  });
}

function obstacleMessage(text) {
  const m = $('obstacle-message');
  m.textContent = text;
  m.hidden = !text;
}

/* --- moving obstacles: latest wins, at most one request in flight --- */

let obstPending = null, obstInflight = false;

async function sendObstacles(list) {
  obstPending = list;
  if (obstInflight || !session) return;
  obstInflight = true;
  while (obstPending) {
    const body = { obstacles: obstPending };
    obstPending = null;
    try {
      onState(await api('POST', `/api/sessions/${session}/obstacles`, body));
      obstacleMessage('');
    } catch (e) {
      obstacleMessage(`refused: ${e.message}`);
    }
  }
  obstInflight = false;
  if (!dragging) { preview = null; refreshWorld(); }
}

/* the obstacles shown changed (a drag, its end): the list and the views again */
function refreshWorld() {
  if (!last) return;
  worldReadouts(last);
  requestDraw();
}

function dragStart(i) {
  dragging = { index: i, orig: JSON.parse(JSON.stringify(shownObstacles(last))) };
}

function dragMove(d) {
  if (!dragging) return;
  preview = moved(dragging.orig, dragging.index, d);
  sendObstacles(preview);
  refreshWorld();
}

function dragEnd() {
  if (!dragging) return;
  dragging = null;
  if (!obstInflight) { preview = null; refreshWorld(); }
}

/* --- the world on the canvas (the arm's x-z plane from the front) --- */

let hatch = null;

function hatchPattern(g) {
  if (hatch) return hatch;
  const c = document.createElement('canvas');
  c.width = c.height = 8;
  const h = c.getContext('2d');
  h.fillStyle = 'rgba(125, 132, 145, 0.25)';
  h.fillRect(0, 0, 8, 8);
  h.strokeStyle = OBST_COLOR;
  h.lineWidth = 1;
  h.beginPath();
  h.moveTo(0, 8); h.lineTo(8, 0);
  h.moveTo(-2, 2); h.lineTo(2, -2);
  h.moveTo(6, 10); h.lineTo(10, 6);
  h.stroke();
  hatch = g.createPattern(c, 'repeat');
  return hatch;
}

const PLANE_BAND = 0.015;  // m, the hatched band on a plane's solid side

/* base point -> canvas pixel */
const px = (p) => project(toWorld(p));

/* a plane's trace on y = 0: a point on it and its direction in x-z, or null (a plane
 * parallel to the drawing) */
function planeTrace(o) {
  const [nx, ny, nz] = o.normal, l2 = nx * nx + nz * nz;
  if (l2 < 1e-12) return null;
  const k = ny * o.point[1] / l2;
  return { p0: [o.point[0] + k * nx, 0, o.point[2] + k * nz], dir: [-nz, 0, nx], n: [nx / Math.sqrt(l2), 0, nz / Math.sqrt(l2)] };
}

/* a sphere's or capsule's section by y = 0, as circles (x, z, r) along its axis */
function sectionCircles(o) {
  const out = [], a = o.type === 'sphere' ? o.center : o.a, b = o.type === 'sphere' ? o.center : o.b;
  const K = o.type === 'sphere' ? 1 : 24;
  for (let k = 0; k < K; k++) {
    const c = K === 1 ? a : add(a, scale(sub(b, a), k / (K - 1)));
    const r2 = o.radius * o.radius - c[1] * c[1];
    if (r2 > 0) out.push([c[0], c[2], Math.sqrt(r2)]);
  }
  return out;
}

function drawShape(g, o, color, alpha) {
  if (o.type === 'plane') {
    const tr = planeTrace(o);
    if (!tr) return;
    const L = 5, d = scale(tr.dir, L / norm3(tr.dir));
    const a = add(tr.p0, d), b = sub(tr.p0, d), back = scale(tr.n, -PLANE_BAND);
    const pa = px(a), pb = px(b), pc = px(add(b, back)), pd = px(add(a, back));
    g.save();
    g.fillStyle = hatchPattern(g);
    g.beginPath();
    g.moveTo(...pa); g.lineTo(...pb); g.lineTo(...pc); g.lineTo(...pd);
    g.closePath();
    g.fill();
    g.strokeStyle = color;
    g.lineWidth = 2;
    g.beginPath();
    g.moveTo(...pa); g.lineTo(...pb);
    g.stroke();
    g.restore();
    return;
  }
  const circles = sectionCircles(o);
  g.save();
  g.globalAlpha = alpha;
  g.fillStyle = color;
  g.beginPath();
  for (const [x, z, r] of circles) {
    const [cx, cy] = px([x, 0, z]);
    g.moveTo(cx + pixels(toWorld([x, 0, z]), r), cy);
    g.arc(cx, cy, pixels(toWorld([x, 0, z]), r), 0, 2 * Math.PI);
  }
  g.fill();
  g.restore();
  if (!circles.length) { /* clear of the arm's plane: its outline seen from the front, dashed */
    const a = o.type === 'sphere' ? o.center : o.a, b = o.type === 'sphere' ? o.center : o.b;
    g.save();
    g.setLineDash([4, 4]);
    g.strokeStyle = color;
    g.lineWidth = Math.max(1, 2 * pixels(toWorld(a), o.radius));
    g.globalAlpha = 0.4;
    g.beginPath();
    g.moveTo(...px(a)); g.lineTo(...px(b));
    g.stroke();
    g.restore();
  }
}

function drawArrow(g, from, to, color) {
  const [x0, y0] = px(from), [x1, y1] = px(to), len = Math.hypot(x1 - x0, y1 - y0);
  if (len < 1) return;
  const ux = (x1 - x0) / len, uy = (y1 - y0) / len, h = Math.min(8, 0.4 * len);
  g.strokeStyle = g.fillStyle = color;
  g.lineWidth = 2;
  g.beginPath();
  g.moveTo(x0, y0); g.lineTo(x1 - ux * h, y1 - uy * h);
  g.stroke();
  g.beginPath();
  g.moveTo(x1, y1);
  g.lineTo(x1 - ux * h - uy * h / 2, y1 - uy * h + ux * h / 2);
  g.lineTo(x1 - ux * h + uy * h / 2, y1 - uy * h - ux * h / 2);
  g.fill();
}

/* the obstacles (planes as their line, the solid side hatched; spheres and capsules as
 * their sections by the arm's plane), their handles, the objects, the contact arrows */
function drawWorld(g, st) {
  const list = shownObstacles(st);
  list.forEach((o) => drawShape(g, o, OBST_COLOR, 0.45));
  (st.objects || []).forEach((ob) => drawShape(g, objectShape(ob), OBJ_COLOR, 0.85));
  g.save();
  list.forEach((o, i) => {
    const [x, y] = px(handleOf(o, st));
    g.fillStyle = '#fff';
    g.strokeStyle = '#1f2126';
    g.lineWidth = 1.5;
    g.beginPath();
    g.arc(x, y, 5, 0, 2 * Math.PI);
    g.fill();
    g.stroke();
    g.fillStyle = '#1f2126';
    g.font = '11px system-ui, sans-serif';
    g.fillText(String(i + 1), x + 8, y - 6);
  });
  const ar = arrows(st);  /* over the handles */
  for (const a of ar) drawArrow(g, a.from, add(a.from, scale(a.force, arrowScale)), ARROW_COLOR);
  if (list.length || ar.length) {
    g.fillStyle = '#1f2126';
    g.font = '12px system-ui, sans-serif';
    g.fillText(`contact force arrows: ${scaleText()}`, 10, scene.camera.height - 10);
  }
  g.restore();
  const cv = $('arm'), k = cv.clientWidth ? cv.clientWidth / cv.width : 1;
  placeHandles(st, (p) => px(p).map((v) => v * k), 'canvas');
}

/* canvas pixel -> the base point on y = 0 under it (the camera's plane Z = 0) */
function unproject(x, y) {
  const m = scene.camera.view_proj, W = scene.camera.width, H = scene.camera.height;
  const nx = 2 * x / W - 1, ny = 1 - 2 * y / H;
  /* (m0 - nx m3) X + (m4 - nx m7) Y = nx m15 - m12, and the same in y */
  const a = m[0] - nx * m[3], b = m[4] - nx * m[7], c = nx * m[15] - m[12];
  const d = m[1] - ny * m[3], e = m[5] - ny * m[7], f = ny * m[15] - m[13];
  const det = a * e - b * d;
  if (Math.abs(det) < 1e-12) return null;
  return fromWorld([(c * e - b * f) / det, (a * f - c * d) / det, 0]);
}

/* the obstacle under canvas pixel (x, y): its handle, a plane's line or band, a sphere's
 * or capsule's section; -1 for none */
function hitObstacle(st, x, y) {
  const list = shownObstacles(st);
  for (let i = 0; i < list.length; i++) {
    const [hx, hy] = px(handleOf(list[i], st));
    if (Math.hypot(x - hx, y - hy) <= 10) return i;
  }
  const p = unproject(x, y);
  if (!p) return -1;
  for (let i = 0; i < list.length; i++) {
    const o = list[i];
    if (o.type === 'plane') {
      const tr = planeTrace(o);
      if (!tr) continue;
      const s = dot3(sub(p, tr.p0), tr.n), tol = 6 / Math.max(1e-9, pixels(toWorld(p), 1));
      if (s <= tol && s >= -PLANE_BAND - tol) return i;
    } else if (sectionCircles(o).some(([cx, cz, r]) => Math.hypot(p[0] - cx, p[2] - cz) <= r)) {
      return i;
    }
  }
  return -1;
}

function wireCanvasDrag(cv) {
  const at = (e) => {
    const k = cv.width / (cv.clientWidth || cv.width);
    return [e.offsetX * k, e.offsetY * k];
  };
  cv.addEventListener('pointerdown', (e) => {
    if (!last || !scene || !flat) return;
    if (drawMode) { /* a stroke of the path to follow, on the arm's plane */
      const p = unproject(...at(e));
      if (!p) return;
      strokeAt('start', p);
      cv.setPointerCapture(e.pointerId);
      e.preventDefault();
      return;
    }
    const [x, y] = at(e), i = hitObstacle(last, x, y), from = unproject(x, y);
    if (i < 0 || !from) return;
    dragStart(i);
    dragging.from = from;
    cv.setPointerCapture(e.pointerId);
    e.preventDefault();
  });
  cv.addEventListener('pointermove', (e) => {
    if (!last || !scene || !flat) return;
    if (drawMode) {
      const p = stroke && unproject(...at(e));
      if (p) strokeAt('move', p);
      return;
    }
    const [x, y] = at(e);
    if (!dragging) { cv.style.cursor = hitObstacle(last, x, y) >= 0 ? 'grab' : ''; return; }
    const p = unproject(x, y);
    if (p) dragMove(sub(p, dragging.from));
  });
  const up = () => { if (drawMode) { if (stroke) strokeAt('end', null); } else dragEnd(); };
  cv.addEventListener('pointerup', up);
  cv.addEventListener('pointercancel', up);
}

/* --- the world in the 3D view --- */

function world3d() {
  const v = window.armView3d, st = last;
  if (!v || !st) return;
  const list = shownObstacles(st);
  const obst = list.map((o) => {
    if (o.type === 'plane') return { type: 'plane', normal: toWorld(o.normal), handle: toWorld(handleOf(o, st)) };
    if (o.type === 'sphere') return { type: 'sphere', center: toWorld(o.center), radius: o.radius, handle: toWorld(o.center) };
    return { type: 'capsule', a: toWorld(o.a), b: toWorld(o.b), radius: o.radius, handle: toWorld(handleOf(o, st)) };
  });
  const objs = (st.objects || []).map((ob) => {
    const s = objectShape(ob);
    return s.type === 'sphere' ? { type: 'sphere', center: toWorld(s.center), radius: s.radius }
                               : { type: 'capsule', a: toWorld(s.a), b: toWorld(s.b), radius: s.radius };
  });
  const ar = arrows(st).map((a) => ({ from: toWorld(a.from), vec: toWorld(scale(a.force, arrowScale)) }));
  v.setWorld({ obstacles: obst, objects: objs, arrows: ar, colors: { obstacle: OBST_COLOR, object: OBJ_COLOR, arrow: ARROW_COLOR } });
}

/* the handles where the 3D view has just drawn them */
function handles3d() {
  if (window.armView3d && last) placeHandles(last, (p) => window.armView3d.project(toWorld(p)), '3d');
}

/* a drag in the 3D view: obstacle i, by d (m, the view's world frame) */
function drag3d(i, d, phase) {
  if (phase === 'start') dragStart(i);
  else if (phase === 'move') dragMove(fromWorld(d));
  else dragEnd();
}

/* --- the controls: per section, its actuators' sliders, a bend pad, its readouts --- */

let sections = [];         // per section: {actuators, angles}
let pressureIds = [];      // the sliders' ids, in the order of the pressures
let pressureNames = [];    // the model's names of them (p1, p_J_A)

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
  pressureNames = names.slice();
  const step = String((lim.p_max - lim.p_min) / 400);
  let i = 0;
  sections.forEach((sec, j) => {
    const S = j + 1, legend = sections.length > 1 ? `Section ${S} (kPa absolute)` : 'Pressures (kPa absolute)';
    const fs = el('fieldset', { class: 'section' }, el('legend', { text: legend }));
    for (let a = 0; a < sec.actuators; a++, i++) {
      const id = pressureIds[i];
      const range = el('input', { type: 'range', id, 'data-testid': id, min: lim.p_min, max: lim.p_max, step, value: (st.pressures_cmd || st.pressures)[i] }); /* the command */
      const num = el('input', { type: 'number', id: `${id}n`, 'aria-label': `${names[i]} in kPa`, min: lim.p_min, max: lim.p_max, step: 'any', value: range.value });
      /* the pressure in the chamber, across [p_min, p_max] (the slider is the command) */
      const bar = el('div', { class: 'pbar', id: `bar-${id}`, 'data-testid': `pressure-bar-${names[i]}`, role: 'meter',
                              'aria-label': `${names[i]} in the chamber, kPa`, 'aria-valuemin': lim.p_min, 'aria-valuemax': lim.p_max },
                     el('div', { class: 'pbar-fill' }));
      range.addEventListener('input', () => { num.value = range.value; sendPressures(); });
      num.addEventListener('change', () => {
        const v = Math.min(lim.p_max, Math.max(lim.p_min, Number(num.value)));
        num.value = v;
        range.value = v;
        sendPressures();
      });
      fs.append(el('label', { for: id, text: `${names[i]} ` }, el('span', { class: 'hint', text: `actuator ${a + 1}, at ${sec.angles[a]}°` })),
                el('div', { class: 'pair' }, el('div', { class: 'slot' }, range, bar), num));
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
    window.armView3d.dragObstacles(drag3d);
    if (last && last.scene) {
      world3d();
      window.armView3d.update(last.scene.primitives);
      handles3d();
    }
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

/* --- the chambers' pressures: a bar under each slider --- */

/* each bar's fill the chamber's pressure across [p_min, p_max]; data-kpa its value,
 * data-fill its fraction, its title both it and the command */
function updateBars(st) {
  const lim = st.limits, span = lim.p_max - lim.p_min;
  pressureIds.forEach((id, i) => {
    const bar = $(`bar-${id}`);
    if (!bar) return;
    const p = st.pressures[i], c = st.pressures_cmd ? st.pressures_cmd[i] : p;
    const u = Math.max(0, Math.min(1, (p - lim.p_min) / span));
    bar.firstChild.style.width = `${(100 * u).toFixed(2)}%`;
    bar.dataset.kpa = String(p);
    bar.dataset.fill = u.toFixed(5);
    bar.setAttribute('aria-valuenow', p.toFixed(1));
    bar.title = `${pressureNames[i]} in the chamber: ${p.toFixed(1)} kPa (commanded ${c.toFixed(1)} kPa)`;
  });
}

/* --- follow: the tip along a circle, or a path drawn on the view --- */

const FOLLOW_COLOR = '#e08a00';
const DRAW_LEAD_S = 1;     // s at the drawn path's first point, for the tip to get there
const DRAW_MIN_S = 3;      // s, the least a drawn path takes (a quicker stroke is slowed)
const DRAW_MAX_ROWS = 100; // rows sent (the body stays under 4096 bytes)
let followPath = null;     // the rows followed now [[t, x, y, z], ...] (the server's answer)
let followPending = false; // a POST .../follow in flight
let followSeen = false;    // a state has shown followPath's follow active (until then an
                           // older state, inactive, may still come on the stream)
let drawMode = false;
let stroke = null;         // the stroke being drawn: [{t (s), p: [x, y, z]}]

/* a circle in the hanging arm's reach, from its straight length L (the tip's z at t =
 * 0): the planar arm's in its x-z plane a little below the straight tip (gravity and
 * the pressures lengthen it), a spatial arm's horizontal */
function circleDefaults(st) {
  const L = tip3(st)[2];
  $('follow-cx').value = 0;
  $('follow-cy').value = 0;
  $('follow-cz').value = (flat ? 1.13 * L : 1.1515 * L).toFixed(3);
  $('follow-radius').value = Math.max(1, Math.round(flat ? 38 * L : 21.2 * L));
  $('follow-period').value = flat ? 6 : 10;
  $('follow-cy-label').hidden = flat;
}

function circleCenter() {
  return [Number($('follow-cx').value), flat ? 0 : Number($('follow-cy').value), Number($('follow-cz').value)];
}

async function startFollow(body) {
  if (!session) return;
  followPending = true;
  try {
    const f = await api('POST', `/api/sessions/${session}/follow`, body);
    followPath = f.path;
    followSeen = false;
    $('follow-status').textContent = `following a ${f.kind}`;
  } catch (e) {
    $('follow-status').textContent = `refused: ${e.message}`;
  }
  followPending = false;
  requestDraw();
}

function followCircle() {
  const circle = { center: circleCenter(), radius: Number($('follow-radius').value) / 1000, period: Number($('follow-period').value) };
  if (!flat) circle.normal = [0, 0, 1];
  setDrawMode(false);
  return startFollow({ circle });
}

async function followStop() {
  if (!session) return;
  try {
    onState(await api('DELETE', `/api/sessions/${session}/follow`));
  } catch (e) {
    setStatus(e.message, 'lost');
  }
  followPath = null;
  requestDraw();
}

/* drawing: on the canvas in the arm's plane; in the 3D view on the horizontal plane
 * through the circle's centre */
function setDrawMode(on) {
  drawMode = on;
  stroke = null;
  $('follow-draw').setAttribute('aria-pressed', String(on));
  $('arm').style.cursor = on ? 'crosshair' : '';
  if (window.armView3d && !flat)
    window.armView3d.drawPath(on ? { plane: { point: toWorld(circleCenter()), normal: [0, 1, 0] }, fn: strokeAt } : null);
  if (on) $('follow-status').textContent = 'drag on the view to draw the path';
  requestDraw();
}

/* a stroke's points (base frame; the 3D view's come in its world frame) */
function strokeAt(phase, p) {
  const q = p && (flat ? p : fromWorld(p));
  if (phase === 'start') stroke = [{ t: performance.now() / 1000, p: q }];
  else if (phase === 'move' && stroke) {
    const lastP = stroke[stroke.length - 1].p;
    if (norm3(sub(q, lastP)) >= 0.0005) stroke.push({ t: performance.now() / 1000, p: q });
  } else if (phase === 'end') {
    const pts = stroke;
    setDrawMode(false);
    if (pts && pts.length >= 2) startFollow({ path: strokeRows(pts) });
    else $('follow-status').textContent = 'too short a path: draw again';
  }
  requestDraw();
}

/* the stroke as timed rows: its first point held DRAW_LEAD_S, then as drawn (slowed to
 * DRAW_MIN_S at least), at most DRAW_MAX_ROWS, ms and 0.1 mm */
function strokeRows(pts) {
  const every = Math.ceil(pts.length / (DRAW_MAX_ROWS - 2));
  const sel = pts.filter((_, i) => i % every === 0);
  if (sel[sel.length - 1] !== pts[pts.length - 1]) sel.push(pts[pts.length - 1]);
  const t0 = sel[0].t, dur = sel[sel.length - 1].t - t0, k = dur < DRAW_MIN_S ? DRAW_MIN_S / Math.max(dur, 1e-3) : 1;
  const r4 = (p) => p.map((v) => Math.round(v * 1e4) / 1e4);
  const rows = [[0, ...r4(sel[0].p)]];
  for (const q of sel) rows.push([Math.round((DRAW_LEAD_S + (q.t - t0) * k) * 1000) / 1000, ...r4(q.p)]);
  for (let i = 1; i < rows.length; i++)
    if (rows[i][0] <= rows[i - 1][0]) rows[i][0] = Math.round((rows[i - 1][0] + 0.001) * 1000) / 1000;
  return rows;
}

function followReadouts(st) {
  const f = st.follow || { active: false };
  const mm = (v) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : (1000 * v).toFixed(1));
  $('follow-error').textContent = f.active ? mm(f.error_m) : '–';
  $('follow-rms').textContent = f.active ? mm(f.rms_error_m) : '–';
  $('follow-stop').disabled = !f.active;
  if (f.active) {
    $('follow-status').textContent = `following a ${f.kind}` + (f.saturated ? ': out of reach, the commands at their limit' : '') +
      (f.done ? ': done, holding its end' : '');
    setSliders(st.pressures_cmd); /* the sliders show the commands, the controller's now */
    followSeen = true;
  } else if (!followPending) {
    if (followPath && followSeen) followPath = null; /* stopped: a slider, reset, another tab */
    if (!drawMode) $('follow-status').textContent = f.stopped ? f.stopped : 'not following';
  }
}

/* the path (being drawn, or followed: dashed) and the target on the canvas */
function drawFollow(g, st) {
  const path = stroke ? stroke.map((q) => q.p) : followPath ? followPath.map((r) => [r[1], r[2], r[3]]) : null;
  g.save();
  g.strokeStyle = FOLLOW_COLOR;
  g.lineWidth = 2;
  if (path && path.length > 1) {
    g.setLineDash(stroke ? [] : [6, 4]);
    g.beginPath();
    path.forEach((p, i) => { const [x, y] = px(p); if (i) g.lineTo(x, y); else g.moveTo(x, y); });
    g.stroke();
  }
  const f = st.follow;
  if (f && f.active && f.target) {
    const [x, y] = px(f.target);
    g.setLineDash([]);
    g.beginPath();
    g.arc(x, y, 6, 0, 2 * Math.PI);
    g.moveTo(x - 10, y); g.lineTo(x + 10, y);
    g.moveTo(x, y - 10); g.lineTo(x, y + 10);
    g.stroke();
  }
  g.restore();
}

function follow3d() {
  const v = window.armView3d, st = last;
  if (!v || !st || !v.setFollow) return;
  const path = stroke ? stroke.map((q) => q.p) : followPath ? followPath.map((r) => [r[1], r[2], r[3]]) : null;
  const f = st.follow;
  v.setFollow({ path: path && path.map(toWorld), target: f && f.active && f.target ? toWorld(f.target) : null, color: FOLLOW_COLOR });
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
  $('arm-kind').onchange = () => { $('world').value = ''; newSession().catch((e) => setStatus(e.message, 'lost')); };
  $('world').onchange = () => newSession().catch((e) => setStatus(e.message, 'lost'));
  wireCanvasDrag($('arm'));
  $('follow-circle').onclick = () => followCircle();
  $('follow-draw').onclick = () => setDrawMode(!drawMode);
  $('follow-stop').onclick = () => followStop();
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
  loadWorlds().finally(() =>
    newSession().catch((e) => { setStatus(`cannot start a session: ${e.message}`, 'lost'); scheduleReconnect(); }));
}

init();
