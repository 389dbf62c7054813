/* armsim page: one session per tab, its state streamed by Server-Sent Events and drawn
 * on a canvas; sliders post pressures; uPlot draws s and theta over the last seconds. */
'use strict';

const $ = (id) => document.getElementById(id);
const PLOT_WINDOW_S = 10;

let session = null;        // id
let source = null;         // EventSource
let last = null;           // latest state
let view = 'canvas';
let reconnectTimer = null;
let drawQueued = false;
const hist = { t: [], s: [], th: [] };

/* viridis, the same polynomial as the renderer (render/scene.c) */
function viridis(u) {
  const c = [
    [0.2777273272234177, 0.005407344544966578, 0.3340998053353061],
    [0.1050930431085774, 1.404613529898575, 1.384590162594685],
    [-0.3308618287255563, 0.214847559468213, 0.09509516302823659],
    [-4.634230498983486, -5.799100973351585, -19.33244095627987],
    [6.228269936347081, 14.17993336680509, 56.69055260068105],
    [4.776384997670288, -13.74514537774601, -65.35303263337234],
    [-5.435455855934631, 4.645852612178535, 26.3124352495832]];
  u = Math.min(1, Math.max(0, u));
  const rgb = [0, 1, 2].map((k) => {
    let v = c[6][k];
    for (let i = 5; i >= 0; i--) v = c[i][k] + u * v;
    return Math.round(255 * Math.min(1, Math.max(0, v)));
  });
  return `rgb(${rgb[0]},${rgb[1]},${rgb[2]})`;
}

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

async function newSession() {
  const body = {
    preset: $('preset').value,
    modules: Number($('modules').value),
    gravity: $('gravity').checked,
  };
  const old = session;
  const st = await api('POST', '/api/sessions', body);
  session = st.id;
  if (old) api('DELETE', `/api/sessions/${old}`).catch(() => {});
  hist.t.length = hist.s.length = hist.th.length = 0;
  setLimits(st.limits);
  setSliders(st.p1, st.p2);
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

/* 400 slider steps span the range exactly, so End reaches p_max */
function setLimits(lim) {
  const step = (lim.p_max - lim.p_min) / 400;
  for (const id of ['p1', 'p2', 'p1n', 'p2n']) {
    $(id).min = lim.p_min;
    $(id).max = lim.p_max;
    $(id).step = id.endsWith('n') ? 'any' : String(step);
  }
}

function setSliders(p1, p2) {
  $('p1').value = p1; $('p1n').value = p1;
  $('p2').value = p2; $('p2n').value = p2;
}

/* latest values win: at most one request in flight */
async function sendPressures() {
  pending = { p1: Number($('p1').value), p2: Number($('p2').value) };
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

function wireSlider(id) {
  const range = $(id), num = $(id + 'n');
  range.addEventListener('input', () => { num.value = range.value; sendPressures(); });
  num.addEventListener('change', () => {
    const v = Math.min(Number(num.max), Math.max(Number(num.min), Number(num.value)));
    num.value = v;
    range.value = v;
    sendPressures();
  });
}

/* --- state --- */

function fmt(v, d) { return Number.isFinite(v) ? v.toFixed(d) : '–'; }

function onState(st) {
  last = st;
  $('t').textContent = fmt(st.t, 2);
  $('s').textContent = fmt(st.s, 4);
  $('theta').textContent = fmt(st.theta_deg, 2);
  $('tip').textContent = `(${fmt(st.tip[0], 4)}, ${fmt(st.tip[1], 4)}) m`;
  $('rtf').textContent = st.solver.realtime_factor > 0 ? `${Math.round(st.solver.realtime_factor)}x` : '–';
  $('solver').textContent = st.solver.status === 'ok' ? 'ok' : `error: ${st.solver.last_error}`;
  const n = hist.t.length;
  if (n && st.t < hist.t[n - 1]) { hist.t.length = hist.s.length = hist.th.length = 0; } // reset
  hist.t.push(st.t); hist.s.push(st.s); hist.th.push(st.theta_deg);
  while (hist.t.length && hist.t[0] < st.t - PLOT_WINDOW_S) { hist.t.shift(); hist.s.shift(); hist.th.shift(); }
  if (!drawQueued) {
    drawQueued = true;
    requestAnimationFrame(() => { drawQueued = false; draw(); updatePlots(); });
  }
}

/* --- canvas: the server's default framing (render/scene.c), base at the top --- */

function draw() {
  const st = last;
  if (!st || view !== 'canvas') return;
  const cv = $('arm'), g = cv.getContext('2d');
  const W = cv.width, H = cv.height, scale = H / 0.62;
  const X = (x) => W / 2 + x * scale, Y = (z) => (0.09 + z) * scale;
  g.fillStyle = '#f6f7f9';
  g.fillRect(0, 0, W, H);
  g.strokeStyle = '#d0d3d9';
  g.lineWidth = 1;
  for (let x = -0.4; x <= 0.4001; x += 0.05) { g.beginPath(); g.moveTo(X(x), Y(-0.05)); g.lineTo(X(x), Y(0.55)); g.stroke(); }
  for (let z = -0.05; z <= 0.5501; z += 0.05) { g.beginPath(); g.moveTo(X(-0.4), Y(z)); g.lineTo(X(0.4), Y(z)); g.stroke(); }
  const m = st.model, lim = st.limits, D = m.sleeve_diameter, half = m.rod_length / 2;
  // clamp
  g.fillStyle = '#4d4d54';
  g.fillRect(X(-half - D), Y(-0.02), (2 * half + 2 * D) * scale, 0.02 * scale);
  // gravity arrow
  if (m.gravity) {
    g.strokeStyle = g.fillStyle = '#d9731a';
    g.lineWidth = 3;
    g.beginPath(); g.moveTo(X(0), Y(-0.078)); g.lineTo(X(0), Y(-0.048)); g.stroke();
    g.beginPath(); g.moveTo(X(-0.007), Y(-0.048)); g.lineTo(X(0.007), Y(-0.048)); g.lineTo(X(0), Y(-0.026)); g.fill();
  }
  // actuators, coloured by pressure
  const press = [st.p1, st.p2];
  g.lineCap = 'round';
  g.lineJoin = 'round';
  st.actuators.forEach((pts, a) => {
    g.strokeStyle = viridis((press[a] - lim.p_min) / (lim.p_max - lim.p_min));
    g.lineWidth = Math.max(2, D * scale);
    g.beginPath();
    pts.forEach(([x, z], i) => (i ? g.lineTo(X(x), Y(z)) : g.moveTo(X(x), Y(z))));
    g.stroke();
  });
  // rods and masses at the module ends
  const per = (st.centerline.length - 1) / m.modules;
  g.strokeStyle = '#9ea3ad';
  g.lineWidth = Math.max(1.5, 0.3 * D * scale);
  for (let k = 1; k <= m.modules; k++) {
    const i = Math.round(k * per), a = st.actuators[0][i], b = st.actuators[1][i], c = st.centerline[i];
    g.beginPath(); g.moveTo(X(a[0]), Y(a[1])); g.lineTo(X(b[0]), Y(b[1])); g.stroke();
    g.fillStyle = k === m.modules ? '#e31f1a' : '#33383f';
    g.beginPath(); g.arc(X(c[0]), Y(c[1]), Math.max(2.5, 0.45 * D * scale), 0, 2 * Math.PI); g.fill();
  }
  // scale bar and legend
  g.fillStyle = g.strokeStyle = '#1f2126';
  g.lineWidth = 2;
  g.beginPath(); g.moveTo(20, H - 20); g.lineTo(20 + 0.1 * scale, H - 20); g.stroke();
  g.font = '12px system-ui, sans-serif';
  g.fillText('10 cm (grid 5 cm)', 20, H - 28);
  const bx = W - 50, by0 = H * 0.2, by1 = H * 0.8;
  for (let y = by0; y < by1; y++) { g.fillStyle = viridis(1 - (y - by0) / (by1 - by0)); g.fillRect(bx, y, 12, 1); }
  g.fillStyle = '#1f2126';
  g.fillText(`${Math.round(lim.p_max)}`, bx - 4, by0 - 6);
  g.fillText(`${Math.round(lim.p_min)} kPa`, bx - 14, by1 + 16);
  press.forEach((p, a) => {
    const y = by0 + (1 - (p - lim.p_min) / (lim.p_max - lim.p_min)) * (by1 - by0);
    g.fillRect(bx - 4, y - 1, 20, 2);
    g.fillText(String(a + 1), bx + 20, y + 4);
  });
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

let frameTimer = null;

function refreshFrame() {
  if (view !== 'frame' || !session) return;
  const img = $('frame');
  const url = `/api/sessions/${session}/frame.png?width=640&height=480&t=${Date.now()}`;
  img.onload = () => { frameTimer = setTimeout(refreshFrame, 100); };
  img.onerror = () => { frameTimer = setTimeout(refreshFrame, 1000); };
  img.src = url;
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
  $('arm').hidden = v !== 'canvas';
  $('frame').hidden = v !== 'frame';
  $('validation').hidden = v !== 'validation';
  clearTimeout(frameTimer);
  if (v === 'frame') refreshFrame();
  if (v === 'validation') showValidation();
  if (v === 'canvas') draw();
}

/* --- start --- */

function init() {
  wireSlider('p1');
  wireSlider('p2');
  $('reset').onclick = () => session && api('POST', `/api/sessions/${session}/reset`).then(onState).catch((e) => setStatus(e.message, 'lost'));
  $('steady').onclick = () => session && api('POST', `/api/sessions/${session}/equilibrium`).then(onState).catch((e) => setStatus(e.message, 'lost'));
  $('apply').onclick = () => newSession().catch((e) => setStatus(e.message, 'lost'));
  $('tab-canvas').onclick = () => setView('canvas');
  $('tab-frame').onclick = () => setView('frame');
  $('tab-validation').onclick = () => setView('validation');
  $('png').addEventListener('click', () => { if (session) $('png').href = `/api/sessions/${session}/frame.png?width=1280&height=960`; });
  window.addEventListener('pagehide', () => {
    if (session) fetch(`/api/sessions/${session}`, { method: 'DELETE', keepalive: true });
  });
  if (window.uPlot) makePlots();
  newSession().catch((e) => { setStatus(`cannot start a session: ${e.message}`, 'lost'); scheduleReconnect(); });
}

init();
