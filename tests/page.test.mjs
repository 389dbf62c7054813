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
  check(hi - lo < 0.5, `theta settles: ${(hi - lo).toFixed(3)} deg over the last 2 s of 6`);
  const after = await canvasHash(page);
  check(after !== before, 'canvas pixels changed');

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

  // the server-rendered PNG
  await page.click('#tab-frame');
  await page.waitForFunction(() => {
    const img = document.querySelector('[data-testid=server-frame]');
    return img && !img.hidden && img.complete && img.naturalWidth > 0;
  }, null, { timeout: 10000 });
  const size = await page.$eval('[data-testid=server-frame]', (i) => [i.naturalWidth, i.naturalHeight]);
  check(size[0] === 640 && size[1] === 480, `server frame loaded (${size.join('x')})`);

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
  await page.screenshot({ path: 'build/page-octarm.png', fullPage: true });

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
