// The page in a real headless browser: Playwright (playwright-core from npm) driving
// Debian's Chromium against a real `armsim serve` on an ephemeral port.
// Usage: node tests/page.test.mjs [build/armsim]   (make test runs it)
import { spawn } from 'node:child_process';
import { createInterface } from 'node:readline';
import { mkdirSync } from 'node:fs';
import { chromium } from '../web/node_modules/playwright-core/index.mjs';

const armsim = process.argv[2] || 'build/armsim';
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
let failures = 0, passes = 0;
const check = (ok, what) => {
  console.log(`${ok ? 'PASS' : 'FAIL'} page${exposed ? ' (token)' : ''}: ${what}`);
  if (ok) passes++;
  else failures++;
};

// --exposed: the server listens on every address and needs its token; the page is
// opened through loopback with the URL the server printed (the cookie does the rest)
const exposed = process.argv[3] === '--exposed';
let token = null;

function startServer(port = '0') {
  const args = ['serve', '--port', port, '--quiet'];
  if (exposed) args.push('--host', '0.0.0.0', ...(token ? ['--token', token] : []));
  const proc = spawn(armsim, args, { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    const rl = createInterface({ input: proc.stdout });
    rl.once('line', (line) => {
      const m = /^listening on (http:\/\/\S+)$/.exec(line);
      if (!m) return reject(new Error(`unexpected first line: ${line}`));
      const url = new URL(m[1]);
      if (exposed) {
        token = url.searchParams.get('token');
        if (!token) return reject(new Error(`no token in ${line}`));
        url.hostname = '127.0.0.1';
      }
      resolve({ proc, url: url.href });
    });
    proc.once('exit', (code) => reject(new Error(`armsim serve exited with ${code}`)));
  });
}

const canvasHash = (page) => page.$eval('[data-testid=arm-canvas]', (c) => {
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let h = 0;
  for (let i = 0; i < d.length; i += 4) h = (h * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) >>> 0;
  return h;
});
const number = async (page, id) => parseFloat((await page.textContent(`[data-testid=${id}]`)).replace(/[^0-9.eE+-]/g, ''));

let { proc, url } = await startServer();
// WebGL (the 3D view) through SwiftShader, Chromium's software GL
const browser = await chromium.launch({ executablePath: CHROMIUM, args: ['--headless', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'] });
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url);
  // the stream is live once t advances
  await page.waitForFunction(() => parseFloat(document.querySelector('[data-testid=t]').textContent) > 0.2, null, { timeout: 10000 });
  check(true, 'loads and streams (t advances)');
  const before = await canvasHash(page);
  const theta0 = await number(page, 'theta');
  check(Math.abs(theta0) < 0.5, `starts straight (theta ${theta0} deg)`);

  // p1 to the top of its range with the keyboard, as a user could
  await page.focus('[data-testid=p1]');
  await page.keyboard.press('End');
  const p1 = await page.$eval('[data-testid=p1]', (e) => Number(e.value));
  const p1max = await page.$eval('[data-testid=p1]', (e) => Number(e.max));
  check(p1 === p1max, `p1 slider at the top of its range (${p1} of ${p1max} kPa)`);
  // critically damped (the paper's): the bend settles instead of swinging on; over the
  // last 2 s of a 6 s wait theta's readout moves by less than 0.5 deg (with the struts'
  // dampers alone it swung by +/-6 deg for tens of seconds)
  await page.waitForTimeout(4000);
  let lo = Infinity, hi = -Infinity;
  for (let k = 0; k < 20; k++) {
    const th = await number(page, 'theta');
    lo = Math.min(lo, th);
    hi = Math.max(hi, th);
    await page.waitForTimeout(100);
  }
  const theta = await number(page, 'theta');
  check(theta > 10, `theta clearly positive after p1 up (${theta} deg)`);
  // one path for every arm: the planar arm's section readouts are there too, and its
  // theta is section 1's bend, signed in its plane
  const bendP = await number(page, 'bend-1'), phiP = await number(page, 'phi-1');
  check(Math.abs(bendP - Math.abs(theta)) < 0.5 && Math.abs(phiP) < 1e-6, `the planar arm's section 1: bend ${bendP} deg, direction ${phiP} deg`);
  check(hi - lo < 0.5, `theta settles: ${(hi - lo).toFixed(3)} deg over the last 2 s of 6`);
  const after = await canvasHash(page);
  check(after !== before, 'canvas pixels changed');
  // the other way: p2 up, p1 down bends toward -x, theta negative (signed in the plane)
  await page.focus('[data-testid=p1]');
  await page.keyboard.press('Home');
  await page.focus('[data-testid=p2]');
  await page.keyboard.press('End');
  const thetaNeg = await (await page.waitForFunction(() => {
    const v = parseFloat(document.querySelector('[data-testid=theta]').textContent);
    return v < -10 && v;
  }, null, { timeout: 10000 }).catch(() => null))?.jsonValue();
  check(thetaNeg < -10, `theta clearly negative after p2 up and p1 down (${thetaNeg} deg)`);

  // the canvas draws the renderer's own scene: at a steady state, its features sit where
  // the server's PNG of the same state and size has them
  await page.click('#steady');
  await page.waitForTimeout(500);
  const cmp = await page.evaluate(async () => {
    const cv = document.querySelector('[data-testid=arm-canvas]');
    const W = cv.width, H = cv.height;
    const id = document.querySelector('#csv').href.split('/')[5];
    const sc = await (await fetch(`/api/sessions/${id}/scene?width=${W}&height=${H}`)).json();
    const [lx0, ly0, lx1, ly1] = sc.legend.rect;
    // arm: saturated pixels (the actuators' colours, the arrow), legend left out; tip: its red
    const features = (d) => {
      const f = { arm: [0, 0, 0], tip: [0, 0, 0], box: [W, H, -1, -1] };
      for (let y = 0; y < H; y++)
        for (let x = 0; x < W; x++) {
          if (x >= lx0 - 6 && x < lx1 + 20 && y >= ly0 - 24 && y < ly1 + 24) continue;
          const i = 4 * (y * W + x), r = d[i], g = d[i + 1], b = d[i + 2];
          const mx = Math.max(r, g, b), mn = Math.min(r, g, b);
          if (r > 120 && r > 3 * g && r > 3 * b) { f.tip[0] += x; f.tip[1] += y; f.tip[2]++; }
          else if (mx - mn > 30) {
            f.arm[0] += x; f.arm[1] += y; f.arm[2]++;
            f.box = [Math.min(f.box[0], x), Math.min(f.box[1], y), Math.max(f.box[2], x), Math.max(f.box[3], y)];
          }
        }
      return { arm: [f.arm[0] / f.arm[2], f.arm[1] / f.arm[2], f.arm[2]], tip: [f.tip[0] / f.tip[2], f.tip[1] / f.tip[2], f.tip[2]], box: f.box };
    };
    const canvas = features(cv.getContext('2d').getImageData(0, 0, W, H).data);
    const png = await createImageBitmap(await (await fetch(`/api/sessions/${id}/frame.png?width=${W}&height=${H}`)).blob());
    const off = new OffscreenCanvas(W, H), og = off.getContext('2d');
    og.drawImage(png, 0, 0);
    return { canvas, server: features(og.getImageData(0, 0, W, H).data) };
  });
  const d = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1]);
  const fmtF = (f) => `arm (${f.arm.map((v) => v.toFixed(1))}) tip (${f.tip.map((v) => v.toFixed(1))}) box ${f.box}`;
  console.log(`  canvas: ${fmtF(cmp.canvas)}\n  server: ${fmtF(cmp.server)}`);
  // The canvas strokes flat colours where the renderer shades lit, antialiased tubes, so
  // the two differ by a constant of style, not by noise: measured 0.2 px between the tips,
  // 2 px between the arms' centroids (shaded edges fall below the saturation cut), 5% in
  // area and 3 px at the bounds. The limits are 1.5, 4 px, 15% and 4 px; a bend 2 deg off
  // moves the tip ~5 px, and tubes 50% too thick change the area by ~40%.
  check(cmp.canvas.tip[2] > 10 && d(cmp.canvas.tip, cmp.server.tip) <= 1.5, `canvas tip where the PNG's is (${d(cmp.canvas.tip, cmp.server.tip).toFixed(2)} px)`);
  check(d(cmp.canvas.arm, cmp.server.arm) <= 4, `canvas arm where the PNG's is (${d(cmp.canvas.arm, cmp.server.arm).toFixed(2)} px)`);
  check(Math.abs(cmp.canvas.arm[2] / cmp.server.arm[2] - 1) < 0.15, `canvas arm as large as the PNG's (${cmp.canvas.arm[2]} vs ${cmp.server.arm[2]} px)`);
  check(cmp.canvas.box.every((v, i) => Math.abs(v - cmp.server.box[i]) <= 4), `canvas arm's bounds the PNG's (${cmp.canvas.box} vs ${cmp.server.box})`);

  // the server-rendered PNG; its size is read in the same step as the condition (the page
  // reloads the frame every 100 ms: a second look may see another one)
  await page.click('#tab-frame');
  const size = await (await page.waitForFunction(() => {
    const img = document.querySelector('[data-testid=server-frame]');
    return img && !img.hidden && img.complete && img.naturalWidth > 0 && [img.naturalWidth, img.naturalHeight];
  }, null, { timeout: 10000 })).jsonValue();
  check(size[0] === 640 && size[1] === 480, `server frame loaded (${size.join('x')})`);
  // while it reloads, the frame on screen is always a whole one (a reload loads off
  // screen and takes its place when it has come): 3 s of reads every few ms, at least 4
  // frames shown (the img loading in place had no size for the time of each load)
  const watch = await page.evaluate(async () => {
    const srcs = new Set();
    let reads = 0, empty = 0;
    const t0 = performance.now();
    while ((performance.now() - t0 < 3000 || srcs.size < 4) && performance.now() - t0 < 20000) {
      const i = document.querySelector('[data-testid=server-frame]');
      reads++;
      if (!i || i.hidden || !i.complete || !(i.naturalWidth > 0)) empty++;
      else srcs.add(i.src);
      await new Promise((r) => setTimeout(r, 3));
    }
    return { reads, empty, frames: srcs.size };
  });
  check(watch.frames >= 4 && watch.empty === 0,
        `the frame on screen keeps its size while it reloads (${watch.frames} frames shown, ${watch.empty} of ${watch.reads} reads without one)`);
  // a reload that fails (the server busy: 503) leaves the last good frame on screen, with
  // its size and pixels, says so, and the reloads resume when frames come again
  const failedUrls = [];
  let onFailed = () => {};
  const frameRoute = (u) => u.pathname.endsWith('/frame.png');
  await page.route(frameRoute, async (r) => {
    failedUrls.push(r.request().url());
    await r.fulfill({ status: 503, contentType: 'application/json', body: '{"error": {"status": 503, "message": "render queue full"}}' });
    onFailed();
  });
  // resolves once `n` more reloads have failed (or after 10 s, which the check then sees)
  const moreFailures = (n) => {
    const want = failedUrls.length + n;
    return Promise.race([new Promise((res) => { onFailed = () => { if (failedUrls.length >= want) res(); }; }),
                         new Promise((res) => setTimeout(res, 10000))]);
  };
  await page.waitForFunction(() => !document.querySelector('[data-testid=frame-note]').hidden, null, { timeout: 10000 });
  const frameLook = () => page.$eval('[data-testid=server-frame]', (i) => {
    let h = 0, ink = 0;
    if (i.complete && i.naturalWidth > 0) {
      const o = new OffscreenCanvas(i.naturalWidth, i.naturalHeight), g = o.getContext('2d');
      g.drawImage(i, 0, 0);
      const d = g.getImageData(0, 0, o.width, o.height).data;
      for (let k = 0; k < d.length; k += 4) {
        h = (h * 31 + d[k] + 7 * d[k + 1] + 13 * d[k + 2]) >>> 0;
        ink += Math.max(d[k], d[k + 1], d[k + 2]) - Math.min(d[k], d[k + 1], d[k + 2]) > 30;
      }
    }
    return { src: i.src, size: [i.naturalWidth, i.naturalHeight], shown: !i.hidden && i.getBoundingClientRect().width > 0, h, ink };
  });
  const kept0 = await frameLook(), failed0 = failedUrls.length;
  await moreFailures(2);
  const kept1 = await frameLook();
  const note = await page.textContent('[data-testid=frame-note]');
  check(failedUrls.length >= failed0 + 2 && kept1.src === kept0.src && !failedUrls.includes(kept1.src) &&
        kept1.size[0] === 640 && kept1.size[1] === 480 && kept1.shown && kept1.h === kept0.h && kept1.ink > 200,
        `a failed reload keeps the last good frame (${failedUrls.length} reloads failed; shown ${kept1.size.join('x')}, ${kept1.ink} coloured px, the same pixels: ${kept1.h === kept0.h}; "${note}")`);
  await page.unroute(frameRoute);
  await page.waitForFunction((old) => {
    const i = document.querySelector('[data-testid=server-frame]');
    return i.src !== old && i.complete && i.naturalWidth > 0 && document.querySelector('[data-testid=frame-note]').hidden;
  }, kept1.src, { timeout: 10000 });
  check(true, 'frames come again after the failures, the note gone');

  // the validation view fills its tables
  await page.click('#tab-validation');
  await page.waitForSelector('#validation table', { timeout: 10000 });
  const rows = await page.$$eval('#validation tbody tr', (r) => r.length);
  check(rows >= 14, `validation tables (${rows} rows)`);

  mkdirSync('build', { recursive: true });
  await page.click('#tab-canvas');
  await page.screenshot({ path: 'build/page.png', fullPage: true });

  // Octarm VI: a slider per actuator, the 3D view (three.js, WebGL), each section's readouts
  await page.selectOption('[data-testid=arm-select]', 'octarm');
  await page.waitForSelector('[data-testid=p-3-3]', { timeout: 10000 });
  await page.waitForFunction(() => !document.querySelector('[data-testid=arm-3d]').hidden && window.armView3d, null, { timeout: 10000 });
  const sliders = await page.$$eval('input[type=range][data-testid^=p-]', (l) => l.map((e) => e.dataset.testid));
  check(sliders.length === 9 && sliders[0] === 'p-1-1' && sliders[8] === 'p-3-3', `nine pressure sliders p-S-A (${sliders.join(' ')})`);
  const hash3d = () => page.$eval('[data-testid=arm-3d]', (c) => {
    const o = new OffscreenCanvas(c.width, c.height), g = o.getContext('2d');
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let h = 0, ink = 0;
    for (let i = 0; i < d.length; i += 4) {
      h = (h * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) >>> 0;
      ink += Math.max(d[i], d[i + 1], d[i + 2]) - Math.min(d[i], d[i + 1], d[i + 2]) > 30;
    }
    return [h, ink];
  });
  await page.waitForTimeout(1000);
  const [h0, ink0] = await hash3d();
  check(ink0 > 200, `the 3D view draws the arm (${ink0} coloured px)`);
  const bend0 = await number(page, 'bend-1');
  check(Math.abs(bend0) < 0.5, `section 1 starts straight (bend ${bend0} deg)`);
  await page.focus('[data-testid=p-1-1]');
  await page.keyboard.press('End');
  await page.waitForTimeout(5000);
  const bend1 = await number(page, 'bend-1'), phi1 = await number(page, 'phi-1');
  // Octarm's 1.2 m hang keeps its first section to ~4 deg at p_max; it bends away from
  // actuator 1 (at 90 deg): phi near -90
  check(bend1 > 2, `bend-1 clearly positive after p-1-1 up (${bend1} deg)`);
  check(Math.abs(phi1 + 90) < 30, `phi-1 away from actuator 1 (${phi1} deg)`);
  const [h1] = await hash3d();
  check(h1 !== h0, '3D view changed');
  // click-to-target: a point 3 cm to the right of the tip on the screen
  const tipOf = async () => (await page.textContent('[data-testid=tip]')).match(/-?[0-9.]+/g).map(Number);
  const tip0 = await tipOf();
  const target = await page.evaluate(([t]) => {
    const v = window.armView3d, w = [t[0], -t[2], t[1]], px = v.project([w[0] + 0.03, w[1], w[2]]);
    const hit = v.pick(px[0], px[1], w);
    return { px, model: [hit[0], hit[2], -hit[1]] };
  }, [tip0]);
  const box = await page.$eval('[data-testid=arm-3d]', (c) => { const r = c.getBoundingClientRect(); return [r.left, r.top]; });
  await page.mouse.click(box[0] + target.px[0], box[1] + target.px[1]);
  await page.waitForTimeout(6000);
  const tip1 = await tipOf();
  const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  check(dist(tip1, target.model) < 0.5 * dist(tip0, target.model),
        `click-to-target moves the tip toward the point (${(1e3 * dist(tip0, target.model)).toFixed(1)} -> ${(1e3 * dist(tip1, target.model)).toFixed(1)} mm)`);
  // the server's PNG with the 3D view's camera
  await page.click('#tab-frame');
  await page.waitForFunction(() => /camera=/.test(document.querySelector('[data-testid=server-frame]').src), null, { timeout: 10000 });
  check(true, 'server frame asked for with the 3D view\'s camera');
  await page.click('#tab-canvas');

  // Octarm VI coiled (gravity off, actuator 1 of every section at p_max): the 3D view
  // frames the arm as it is, by default (it fitted the hanging arm above as well)
  const sessionId = () => page.$eval('#csv', (a) => a.href.split('/')[5]);
  const oldId = await sessionId();
  await page.uncheck('#gravity');
  await page.click('#apply');
  await page.waitForFunction((old) => document.querySelector('#csv').href.split('/')[5] !== old &&
    document.querySelector('[data-testid=p-1-1]') && Number(document.querySelector('[data-testid=p-1-1]').value) < 102 &&
    parseFloat(document.querySelector('[data-testid=t]').textContent) > 0.2, oldId, { timeout: 10000 });
  const pressEnd = async (id, key = 'End') => { await page.focus(`[data-testid=${id}]`); await page.keyboard.press(key); };
  const bendsAll = (cmp, deg, sections = [1, 2, 3]) => page.waitForFunction(([c, d, ss]) => ss.every((S) => {
    const b = parseFloat(document.querySelector(`[data-testid=bend-${S}]`).textContent);
    return c === '>' ? b > d : b < d;
  }), [cmp, deg, sections], { timeout: 30000 });
  for (const S of [1, 2, 3]) await pressEnd(`p-${S}-1`);
  await bendsAll('>', 150);
  const bends = await Promise.all([1, 2, 3].map((S) => number(page, `bend-${S}`)));
  // the arm's pixels in the 3D view (saturated: the actuators' colours, the tip; the clamp,
  // plates and grid are grey): their bounding box's share of the view and its centre
  const look3d = (fitFirst = false) => page.$eval('[data-testid=arm-3d]', (c, fitFirst) => {
    if (fitFirst) document.querySelector('[data-testid=view-fit]').click();  // and look before the next state
    const W = c.width, H = c.height, o = new OffscreenCanvas(W, H), g = o.getContext('2d');
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, W, H).data;
    let x0 = W, y0 = H, x1 = -1, y1 = -1, ink = 0;
    for (let y = 0; y < H; y++)
      for (let x = 0; x < W; x++) {
        const i = 4 * (y * W + x);
        if (Math.max(d[i], d[i + 1], d[i + 2]) - Math.min(d[i], d[i + 1], d[i + 2]) <= 30) continue;
        ink++;
        x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
      }
    const o3 = window.armView3d.orbit;
    return { ink, box: [x0, y0, x1, y1], fill: Math.max((x1 - x0 + 1) / W, (y1 - y0 + 1) / H),
             off: [((x0 + x1) / 2 - W / 2) / W, ((y0 + y1) / 2 - H / 2) / H],
             orbit: JSON.stringify([o3.az, o3.el, o3.dist, o3.target]) };
  }, fitFirst);
  const framed = (v) => v.ink > 2000 && v.fill >= 0.6 && Math.abs(v.off[0]) <= 0.06 && Math.abs(v.off[1]) <= 0.06;
  const fmtV = (v) => `box ${v.box}, ${(100 * v.fill).toFixed(0)}% of the view, centre off by (${v.off.map((x) => (100 * x).toFixed(1)).join(', ')})%`;
  // the camera follows the arm with each state (moving or not)
  const coiled = await look3d();
  check(framed(coiled), `the 3D view frames the coiled Octarm (bends ${bends.join(', ')} deg): ${fmtV(coiled)}`);
  // the server's PNG with the 3D view's camera, its target included: the arm in frame
  // (a frame asked for after the tab opened: until it comes the last one stays, here the
  // hanging arm's of the session before)
  // the server's PNG as the tab shows it, asked for after `since`: following the arm, with
  // the 3D view's direction alone (the server frames the arm, clear of its text); held,
  // with its camera as it is. Its coloured pixels' box, and those under the text block
  // (7 lines, 265 px wide at 640x480, in the top left)
  const serverPng = async (since, held) => (await page.waitForFunction(([id, since, held]) => {
    const img = document.querySelector('[data-testid=server-frame]');
    const m = held ? /camera=([-0-9.]+),([-0-9.]+),([0-9.]+),([-0-9.]+),([-0-9.]+),([-0-9.]+)&t=([0-9]+)/.exec(img.src)
                   : /camera=([-0-9.]+),([-0-9.]+)&t=([0-9]+)/.exec(img.src);
    if (!img.complete || !(img.naturalWidth > 0) || !m || !img.src.includes(`/sessions/${id}/`) || Number(m[m.length - 1]) < since) return false;
    const o = window.armView3d.orbit, cam = m.slice(1, m.length - 1).map(Number);
    /* the 3D view's camera as it is now (the URL has 3 and 4 decimals) */
    if (Math.abs(cam[0] - o.az) > 1e-3 || Math.abs(cam[1] - o.el) > 1e-3) return false;
    if (held && (Math.abs(cam[2] - o.dist) > 1e-3 || o.target.some((t, i) => Math.abs(cam[3 + i] - t) > 1e-3))) return false;
    const W = img.naturalWidth, H = img.naturalHeight, c = new OffscreenCanvas(W, H), g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, W, H).data, lx = W - W / 12 - W / 48 - 8;  // the legend bar's left, less its marks
    let x0 = W, y0 = H, x1 = -1, y1 = -1, ink = 0, under = 0;
    for (let y = 0; y < H; y++)
      for (let x = 0; x < lx; x++) {
        const i = 4 * (y * W + x);
        if (Math.max(d[i], d[i + 1], d[i + 2]) - Math.min(d[i], d[i + 1], d[i + 2]) <= 30) continue;
        ink++;
        if (x < 0.4 * W && y < 0.25 * H) under++;
        x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
      }
    return { cam, ink, under, box: [x0, y0, x1, y1], W, H };
  }, [await sessionId(), since, held], { timeout: 10000 })).jsonValue();
  const inFrame = (p) => p.ink > 200 && p.box[0] > 0 && p.box[1] > 0 && p.box[2] < p.W - 1 && p.box[3] < p.H - 1;
  let since = await page.evaluate(() => Date.now());
  await page.click('#tab-frame');
  const png = await serverPng(since, false);
  check(inFrame(png) && png.under === 0 && png.box[3] - png.box[1] > 0.5 * png.H,
        `the server's PNG of the coiled arm frames it clear of its text (camera ${png.cam.join(',')}: box ${png.box}, ${png.ink} coloured px, ${png.under} under the text)`);
  await page.click('#tab-canvas');

  // a zoom (here 6 presses of -) holds the camera, and the arm shrinks in the view
  await page.focus('[data-testid=arm-3d]');
  for (let k = 0; k < 6; k++) await page.keyboard.press('-');
  const zoomed = await look3d();
  const heldBox = await page.isChecked('[data-testid=view-hold]');
  check(heldBox && zoomed.fill < 0.75 * coiled.fill, `zooming holds the camera (view-hold ${heldBox}); the arm ${fmtV(zoomed)}`);
  // held, the camera stays while the arm uncoils (sections 2 and 3 back to p_atm)
  const heldOrbit = zoomed.orbit;
  await pressEnd('p-2-1', 'Home');
  await pressEnd('p-3-1', 'Home');
  await bendsAll('<', 60, [2, 3]);
  const moved = await look3d();
  check(moved.orbit === heldOrbit && moved.box.join() !== zoomed.box.join(),
        `view-hold: the camera stays while the arm uncoils (${moved.orbit === heldOrbit ? 'unchanged' : 'moved'}; the arm ${fmtV(moved)})`);
  // view-fit frames it again, and the camera stays held: a click on it moves the camera;
  // the arm is still uncoiling, and held, the camera is not refitted as it moves: the
  // framing is looked at as the button draws it (clicked in the page, then read at once)
  await page.click('[data-testid=view-fit]');
  const fitOrbit = await page.evaluate(() => JSON.stringify([window.armView3d.orbit.az, window.armView3d.orbit.el, window.armView3d.orbit.dist, window.armView3d.orbit.target]));
  const refit = await look3d(true);
  check(fitOrbit !== heldOrbit && framed(refit) && await page.isChecked('[data-testid=view-hold]'),
        `view-fit frames the arm again (${fmtV(refit)}), still held`);
  // held, the server's PNG is asked for with the view's camera as it is, target included
  // (the arm still uncoils, so where it lies in that frame is not the point)
  since = await page.evaluate(() => Date.now());
  await page.click('#tab-frame');
  const heldPng = await serverPng(since, true);
  check(heldPng.ink > 200, `held, the server's PNG has the view's camera (${heldPng.cam.join(',')}: ${heldPng.ink} coloured px)`);
  await page.click('#tab-canvas');
  // released, the camera follows the arm again: coiled once more, it is framed again
  await page.uncheck('[data-testid=view-hold]');
  await pressEnd('p-2-1');
  await pressEnd('p-3-1');
  await bendsAll('>', 150);
  const recoiled = await look3d();
  check(framed(recoiled) && recoiled.orbit !== refit.orbit, `released, the view follows the arm (${fmtV(recoiled)})`);
  await page.screenshot({ path: 'build/page-octarm.png', fullPage: true });

  // the view stays in sight while the section-3 sliders scroll into reach, on a
  // 1280x800 window and narrower ones (side by side; one column with the view on top)
  for (const [w, h] of [[1280, 800], [1024, 700], [800, 800], [560, 700]]) {
    await page.setViewportSize({ width: w, height: h });
    const seen = [];
    for (const id of ['p-3-1', 'p-3-2', 'p-3-3']) {
      await page.locator(`[data-testid=${id}]`).scrollIntoViewIfNeeded();
      await page.focus(`[data-testid=${id}]`);
      seen.push(await page.evaluate((sid) => {
        const inside = (r) => r.left >= -1 && r.top >= -1 && r.right <= innerWidth + 1 && r.bottom <= innerHeight + 1 && r.width > 0;
        const onTop = (el) => { const r = el.getBoundingClientRect(); return document.elementFromPoint((r.left + r.right) / 2, (r.top + r.bottom) / 2) === el; };
        const v = document.querySelector('[data-testid=arm-3d]'), sl = document.querySelector(`[data-testid=${sid}]`);
        const rv = v.getBoundingClientRect();
        const rs = sl.getBoundingClientRect();
        return { view: inside(rv) && onTop(v) && rv.width >= 200, slider: inside(rs) && onTop(sl),
                 rect: [rv.left, rv.top, rv.right, rv.bottom].map(Math.round), srect: [rs.left, rs.top, rs.right, rs.bottom].map(Math.round) };
      }, id));
    }
    check(seen.every((x) => x.view && x.slider),
          `${w}x${h}: the 3D view stays in sight (${seen[2].rect}) beside the section-3 sliders scrolled into reach (${seen.map((x) => `${x.view ? 'view' : 'NO VIEW'}/${x.slider ? 'slider' : 'NO SLIDER'} ${x.srect}`).join(' ')})`);
    await page.screenshot({ path: `build/page-octarm-${w}x${h}.png` });
  }
  await page.setViewportSize({ width: 1280, height: 900 });

  // Worlds: the selector offers those of GET /api/worlds (and none)
  const worldNames = await page.$$eval('[data-testid=world-select] option', (l) => l.map((o) => o.value));
  check(worldNames[0] === '' && worldNames.includes('wall_octarm') && worldNames.includes('wall_planar'),
        `world-select offers none and the server's worlds (${worldNames.map((w) => w || 'none').join(', ')})`);
  // the Octarm wall: the session starts at the world's pressures (the sliders show them),
  // its wall in the 3D view; then the sliders that bend the arm toward the wall (each
  // section's actuator 2, at 210 deg: away from it is +x, and +y) to their maximum: the
  // tip stays at the wall, x <= 0.03 m less the tube's radius (0.01905 m) plus 3 mm, all
  // the while the arm pushes, and the contacts' readouts are not zero
  const stateNow = () => page.evaluate(async () => {
    const id = document.querySelector('#csv').href.split('/')[5];
    return (await fetch(`/api/sessions/${id}`)).json();
  });
  let old = await sessionId();
  await page.selectOption('[data-testid=world-select]', 'wall_octarm');
  await page.waitForFunction((o) => document.querySelector('#csv').href.split('/')[5] !== o &&
    document.querySelector('[data-testid=p-3-2]') && Number(document.querySelector('[data-testid=p-3-2]').value) > 448 &&
    document.querySelector('[data-testid=obstacle]')?.dataset.view === '3d', old, { timeout: 10000 });
  const worldP = await page.$$eval('input[type=range][data-testid^=p-]', (l) => l.map((e) => Number(e.value)));
  const wantP = [101.325, 101.325, 101.325, 101.325, 101.325, 101.325, 274.7375, 448.15, 101.325];
  check(worldP.length === 9 && worldP.every((v, i) => Math.abs(v - wantP[i]) < 1e-3), `the world's pressures on the sliders (${worldP.join(', ')})`);
  const h3 = await page.$eval('[data-testid=obstacle]', (o) => ({ x: Number(o.dataset.x), y: Number(o.dataset.y), type: o.dataset.type, n: document.querySelectorAll('[data-testid=obstacle]').length }));
  const v3 = await page.$eval('[data-testid=arm-3d]', (c) => [c.clientWidth, c.clientHeight]);
  check(h3.n === 1 && h3.type === 'plane' && h3.x > 0 && h3.x < v3[0] && h3.y > 0 && h3.y < v3[1],
        `the wall drawn in the 3D view, its handle in sight (${h3.x}, ${h3.y} of ${v3.join('x')})`);
  for (const S of [1, 2, 3]) await pressEnd(`p-${S}-2`);
  const wallX = 0.03 - 0.01905;
  await page.waitForFunction(() => Number(document.querySelector('[data-testid=contact-count]').textContent) > 0, null, { timeout: 15000 });
  let maxX = -Infinity;
  for (let k = 0; k < 40; k++) { /* 8 s of pushing */
    maxX = Math.max(maxX, (await tipOf())[0]);
    await page.waitForTimeout(200);
  }
  const pushed = await stateNow();
  const count = await number(page, 'contact-count'), force = await number(page, 'contact-force');
  check(maxX <= wallX + 0.003 && pushed.pressures[1] > 448 && pushed.pressures[4] > 448 && pushed.pressures[7] > 448,
        `the tip stops at the wall however far the sliders go (x at most ${maxX.toFixed(4)} m, the wall less the tube ${wallX.toFixed(4)} m)`);
  check(count > 0 && force > 0 && /1 N = [0-9.]+ mm/.test(await page.textContent('[data-testid=contact-scale]')),
        `contact readouts live: ${count} points, ${force} N, arrows ${await page.textContent('[data-testid=contact-scale]')}`);
  await page.screenshot({ path: 'build/page-wall-octarm.png' });

  // the planar wall on the canvas: its handle dragged 40 px to the right moves the wall
  // there on the server; dragged onto the arm, the server refuses (the message shown) and
  // the wall stays clear of the arm; the arm pressed against the moved wall stops there
  old = await sessionId();
  await page.selectOption('[data-testid=world-select]', 'wall_planar');
  await page.waitForFunction((o) => document.querySelector('#csv').href.split('/')[5] !== o &&
    !document.querySelector('[data-testid=arm-canvas]').hidden && document.querySelector('[data-testid=obstacle]')?.dataset.view === 'canvas' &&
    parseFloat(document.querySelector('[data-testid=t]').textContent) > 0.2, old, { timeout: 10000 });
  const cbox = await page.$eval('[data-testid=arm-canvas]', (c) => { const r = c.getBoundingClientRect(); return [r.left, r.top]; });
  const dragHandle = async (dx) => {
    const h = await page.$eval('[data-testid=obstacle]', (o) => [Number(o.dataset.x), Number(o.dataset.y)]);
    await page.mouse.move(cbox[0] + h[0], cbox[1] + h[1]);
    await page.mouse.down();
    await page.mouse.move(cbox[0] + h[0] + dx, cbox[1] + h[1], { steps: 10 });
    await page.mouse.up();
    await page.waitForTimeout(800);
  };
  const x0 = (await stateNow()).obstacles[0].point[0];
  await dragHandle(40);
  const moved1 = await stateNow(), x1 = moved1.obstacles[0].point[0];
  const listed = await page.textContent('[data-testid=obstacle]');
  check(x0 === 0.05 && x1 > 0.06 && moved1.model.obstacles[0].point[0] === 0.05 && listed.includes(x1.toFixed(3)) &&
        await page.isHidden('[data-testid=obstacle-message]'),
        `dragged 40 px right, the wall moved on the server (${x0} -> ${x1.toFixed(4)} m; "${listed}")`);
  await dragHandle(-250);
  const msg = await page.textContent('[data-testid=obstacle-message]');
  const x2 = (await stateNow()).obstacles[0].point[0];
  check(await page.isVisible('[data-testid=obstacle-message]') && /obstacle 1 overlaps the arm by [0-9.]+ mm/.test(msg) && x2 > 0.01905 && x2 < x1,
        `dragged onto the arm: refused, said ("${msg}"); the wall stays clear of it (${x2.toFixed(4)} m)`);
  await pressEnd('p1');
  await page.waitForFunction(() => Number(document.querySelector('[data-testid=contact-count]').textContent) > 0, null, { timeout: 10000 });
  await page.waitForTimeout(2000);
  const tipP = await tipOf();
  check(tipP[0] <= x2 - 0.01905 + 0.002, `the arm stops at the moved wall (tip x ${tipP[0]} m, the wall less the tube ${(x2 - 0.01905).toFixed(4)} m)`);
  await page.screenshot({ path: 'build/page-wall-planar.png' });

  // --- the chambers' bars and the follow mode, on a planar session of no world ---
  // the bar under each slider: its fill the state's chamber pressure across [p_min,
  // p_max], the slider the command (ideal supply: the two the same)
  const newPlanar = async () => {
    const o = await sessionId();
    await page.selectOption('[data-testid=world-select]', '');
    await page.selectOption('[data-testid=arm-select]', 'planar');
    await page.waitForFunction((o) => document.querySelector('#csv').href.split('/')[5] !== o &&
      !document.querySelector('[data-testid=arm-canvas]').hidden && document.querySelector('[data-testid=pressure-bar-p1]') &&
      parseFloat(document.querySelector('[data-testid=t]').textContent) > 0.2, o, { timeout: 15000 });
  };
  // the bars as drawn and the state they were drawn from, in one look
  const bars = () => page.evaluate(() => ['p1', 'p2'].map((n, i) => {
    const b = document.querySelector(`[data-testid=pressure-bar-${n}]`), lim = last.limits;
    return { kpa: Number(b.dataset.kpa), fill: Number(b.dataset.fill), width: parseFloat(b.firstChild.style.width),
             state: last.pressures[i], cmd: last.pressures_cmd[i], slider: Number(document.querySelector(`[data-testid=${n}]`).value),
             /* a chamber may dip below p_atm as its actuator extends: the bar then empty */
             want: Math.min(1, Math.max(0, (last.pressures[i] - lim.p_min) / (lim.p_max - lim.p_min))), title: b.title };
  }));
  await newPlanar();
  await page.focus('[data-testid=p1]');
  await page.keyboard.press('End');
  await page.waitForFunction(() => Number(document.querySelector('[data-testid=pressure-bar-p1]').dataset.fill) > 0.99, null, { timeout: 10000 });
  const bi = await bars();
  check(bi.every((b) => b.kpa === b.state && Math.abs(b.fill - b.want) < 1e-4 && Math.abs(b.width - 100 * b.want) < 0.01) &&
        bi[0].slider === bi[0].cmd && bi[0].kpa === bi[0].cmd && bi[1].kpa === bi[1].cmd,
        `ideal supply: each bar the chamber's pressure, the slider's command (${bi.map((b) => `${b.kpa} kPa, fill ${b.fill}, slider ${b.slider}`).join('; ')}; "${bi[0].title}")`);
  // the valve supply (the session's params' supply key) through a valve 25 times smaller
  // than the default (C 2e-10 m^3/(s Pa): a fill of about 1 s, slow enough to watch at
  // the stream's rate): the slider keeps the command, the bar shows the chamber's pressure
  // as the state has it, behind the command and filling toward it
  let routed = 0;
  const withValve = async (r) => {
    routed++;
    const body = JSON.parse(r.request().postData() || '{}');
    body.params = { ...(body.params || {}), supply: 'valve', valve_conductance: 2e-10 };
    await r.continue({ postData: JSON.stringify(body) });
  };
  const sessionsRoute = (u) => u.pathname === '/api/sessions';
  await page.route(sessionsRoute, withValve);
  await page.click('#apply');
  await page.waitForFunction((o) => document.querySelector('#csv').href.split('/')[5] !== o &&
    parseFloat(document.querySelector('[data-testid=t]').textContent) > 0.2, await sessionId(), { timeout: 15000 });
  await page.unroute(sessionsRoute);
  const valveSupply = routed === 1;
  await page.focus('[data-testid=p1]');
  await page.keyboard.press('End');
  await page.waitForFunction(() => last.pressures_cmd[0] === Number(document.querySelector('[data-testid=p1]').value), null, { timeout: 10000 });
  const seen = [];
  for (let k = 0; k < 15; k++) { seen.push((await bars())[0]); await page.waitForTimeout(100); }
  const vmax = seen[0].slider;
  const rising = seen.every((b, k) => k === 0 || b.kpa >= seen[k - 1].kpa - 3); /* kPa: the gas spring's ringing as the arm rings */
  check(valveSupply && seen.every((b) => b.slider === vmax && b.cmd === vmax && b.kpa === b.state && Math.abs(b.fill - b.want) < 1e-4) &&
        seen[0].kpa < vmax - 50 && rising && seen[seen.length - 1].kpa > seen[0].kpa + 50,
        `valve supply: the slider stays the command (${vmax} kPa; the state's ${seen.map((b) => b.cmd).join(', ')}), the bar the chamber's pressure (${seen.map((b) => b.kpa.toFixed(1)).join(', ')} kPa; fills ${seen.map((b) => b.fill).join(', ')})`);
  console.log(`  valve supply: the chamber ${seen[seen.length - 1].kpa < vmax - 1 ? 'below' : 'at'} the command after 1.5 s`);

  // follow a circle: the error readout falls below 6 mm (the HTTP test's bound for this
  // circle, the page's default: its RMS from 2 s on 0.8 to 2.6 mm), the target drawn
  await newPlanar();
  const defaults = await page.evaluate(() => ['cx', 'cz', 'radius', 'period'].map((k) => Number(document.querySelector(`[data-testid=follow-${k}]`).value)));
  const h0f = await canvasHash(page);
  await page.click('[data-testid=follow-circle]');
  const errs = [];
  let below = false;
  for (let k = 0; k < 300 && !below; k++) { // 30 s of polls at most; the condition is on the readout
    const v = parseFloat(await page.textContent('[data-testid=follow-error]'));
    if (Number.isFinite(v)) errs.push(v);
    below = errs.length > 5 && v < 6;
    await page.waitForTimeout(100);
  }
  const fstate = (await stateNow()).follow;
  check(below && errs[0] > errs[errs.length - 1] && fstate.active && fstate.kind === 'circle',
        `follow circle (${defaults.join(', ')}): the error readout falls from ${errs[0]} to ${errs[errs.length - 1]} mm (bound 6 mm, ${errs.length} reads)`);
  check(await canvasHash(page) !== h0f && await page.evaluate(() => followPath && followPath.length === 97),
        'the circle and its target drawn on the canvas');
  // the sliders show the controller's commands while it follows
  const sl = await page.evaluate(() => {
    const r = document.querySelector('[data-testid=p1]');
    return [Number(r.value), last.pressures_cmd[0], Number(r.step)];
  });
  check(Math.abs(sl[0] - sl[1]) <= sl[2] / 2 + 1e-9, `the p1 slider shows the controller's command (${sl[0]} for ${sl[1].toFixed(3)} kPa, its step ${sl[2].toFixed(3)})`);
  await page.click('[data-testid=follow-stop]');
  await page.waitForFunction(() => document.querySelector('[data-testid=follow-status]').textContent === 'not following' &&
    document.querySelector('[data-testid=follow-error]').textContent === '–', null, { timeout: 10000 });
  check(!(await stateNow()).follow.active && await page.isDisabled('[data-testid=follow-stop]'), 'follow-stop stops it (the state and the readouts)');

  // draw: a stroke on the canvas, 60 px to the right of the tip's neighbourhood, is
  // sent as timed rows in the arm's plane and followed
  await page.click('[data-testid=follow-draw]');
  const from = await page.evaluate(() => {
    const cv = document.querySelector('[data-testid=arm-canvas]'), r = cv.getBoundingClientRect(), k = cv.clientWidth / cv.width;
    const [x, y] = px([-0.01, 0, 0.445]);
    return [r.left + x * k, r.top + y * k];
  });
  await page.mouse.move(from[0], from[1]);
  await page.mouse.down();
  await page.mouse.move(from[0] + 60, from[1], { steps: 20 });
  await page.mouse.up();
  await page.waitForFunction(() => /following a path/.test(document.querySelector('[data-testid=follow-status]').textContent) &&
    Number.isFinite(parseFloat(document.querySelector('[data-testid=follow-error]').textContent)), null, { timeout: 10000 });
  const drawn = await page.evaluate(async () => {
    const id = document.querySelector('#csv').href.split('/')[5];
    return (await fetch(`/api/sessions/${id}/follow`)).json();
  });
  const rowsOk = drawn.path.length >= 5 && drawn.path.every((r, i) => r[2] === 0 && (i === 0 || r[0] > drawn.path[i - 1][0])) &&
    drawn.path[drawn.path.length - 1][1] > drawn.path[0][1] + 0.005 && drawn.path[drawn.path.length - 1][0] >= 3;
  check(drawn.active && drawn.kind === 'path' && rowsOk,
        `a drawn path followed: ${drawn.path.length} rows over ${drawn.path[drawn.path.length - 1][0]} s, x ${drawn.path[0][1]} to ${drawn.path[drawn.path.length - 1][1]} m`);
  await page.screenshot({ path: 'build/page-follow.png' });
  await page.click('[data-testid=follow-stop]');

  // Octarm VI: its default circle (horizontal, 25 mm, 1.36 m down) in the 3D view, the
  // path and the target drawn there; the error below 5 mm (the HTTP test's bound: its
  // RMS 0.4 to 1.3 mm from 4 s on)
  const oldO = await sessionId();
  await page.selectOption('[data-testid=arm-select]', 'octarm');
  await page.waitForFunction((o) => document.querySelector('#csv').href.split('/')[5] !== o && document.querySelector('[data-testid=p-3-3]') &&
    !document.querySelector('[data-testid=arm-3d]').hidden && window.armView3d, oldO, { timeout: 15000 });
  await page.click('[data-testid=follow-circle]');
  const oerrs = [];
  for (let k = 0; k < 400; k++) { // 40 s of polls at most
    const v = parseFloat(await page.textContent('[data-testid=follow-error]'));
    if (Number.isFinite(v)) oerrs.push(v);
    if (oerrs.length > 5 && v < 5) break;
    await page.waitForTimeout(100);
  }
  const f3 = await page.evaluate(() => window.armView3d.follow);
  check(oerrs.length > 5 && oerrs[oerrs.length - 1] < 5 && oerrs[0] > oerrs[oerrs.length - 1] && f3.points === 97 && f3.target,
        `Octarm VI follows its circle: the error from ${oerrs[0]} to ${oerrs[oerrs.length - 1]} mm; the 3D view draws its ${f3.points} points and the target`);
  await page.screenshot({ path: 'build/page-follow-octarm.png' });
  await page.click('[data-testid=follow-stop]');
  await page.waitForFunction(() => document.querySelector('[data-testid=follow-status]').textContent === 'not following', null, { timeout: 10000 });
  // drawn at the next animation frame after the state
  const dropped = await page.waitForFunction(() => window.armView3d.follow.target === null && window.armView3d.follow.points === 0,
                                             null, { timeout: 10000 }).then(() => true, () => false);
  check(dropped, 'stopped, the 3D view drops the path and the target');

  // the server goes away: "connection lost"; it comes back on the same port: live again,
  // in a new session (the old one died with the server)
  const port = new URL(url).port;
  const down = new Promise((r) => proc.once('exit', r));
  proc.kill('SIGTERM');
  await down;
  await page.waitForFunction(() => /connection lost/.test(document.getElementById('status').textContent), null, { timeout: 10000 });
  check(true, 'shows "connection lost" when the server stops');
  ({ proc } = await startServer(port));
  await page.waitForFunction(() => document.getElementById('status').textContent === 'live', null, { timeout: 15000 });
  await page.waitForFunction(() => parseFloat(document.querySelector('[data-testid=t]').textContent) > 0.2, null, { timeout: 10000 });
  check(true, 'reconnects to a restarted server and streams again');
  check(errors.length === 0, `no page errors${errors.length ? ': ' + errors.join('; ') : ''}`);
} catch (e) {
  check(false, String(e));
} finally {
  await browser.close();
  proc.kill('SIGTERM');
}
console.log(`page${exposed ? '-token' : ''}: ${passes} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
