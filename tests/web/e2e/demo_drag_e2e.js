// End-to-end test of `hrisim demo` with the real EGL renderer, in headless Chromium: frames arrive,
// and a mouse drag on the elbow in the picture (picked by the renderer) moves link 4 while the tool
// error stays small. Keeps a screenshot. Args: HRISIM_BINARY WEB_ROOT(unused) OUT_DIR CHROMIUM.
'use strict';

const { spawn } = require('child_process');
const path = require('path');
const { chromium } = require('playwright-core');

const [hrisim, , outDir, chromiumPath] = process.argv.slice(2);
const scenario = path.join(__dirname, 'demo_hold.yaml');
const port = 18000 + (process.pid % 1000);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function fail(message) {
  throw new Error(message);
}

async function state() {
  const r = await fetch(`http://127.0.0.1:${port}/api/state`);
  if (!r.ok) fail(`/api/state gave ${r.status}`);
  return r.json();
}

// Pixel of a world point for the renderer's default camera (render::Camera: target (0.4, 0, 0.3),
// distance 1.9, azimuth -1.0, elevation 0.45, vertical field of view 45 degrees), 640 x 480.
function project(p) {
  const target = [0.4, 0.0, 0.3], d = 1.9, az = -1.0, el = 0.45, fov = (45 * Math.PI) / 180;
  const eye = [target[0] + d * Math.cos(el) * Math.cos(az), target[1] + d * Math.cos(el) * Math.sin(az),
               target[2] + d * Math.sin(el)];
  const sub = (a, b) => a.map((v, i) => v - b[i]);
  const dot = (a, b) => a.reduce((s, v, i) => s + v * b[i], 0);
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => a.map((v) => v / Math.hypot(...a));
  const forward = norm(sub(target, eye));
  const right = norm(cross(forward, [0, 0, 1]));
  const up = cross(right, forward);
  const rel = sub(p, eye);
  const depth = dot(rel, forward), f = 1 / Math.tan(fov / 2), aspect = 640 / 480;
  const x = (f / aspect) * dot(rel, right) / depth, y = f * dot(rel, up) / depth;
  return [(x + 1) * 0.5 * 640, (1 - y) * 0.5 * 480];
}

(async () => {
  const demo = spawn(hrisim, ['demo', scenario, '--port', String(port), '--domain', '94'],
                     { stdio: ['ignore', 'pipe', 'inherit'] });
  let output = '';
  demo.stdout.on('data', (d) => { output += d.toString(); });
  let browser;
  try {
    for (let i = 0; i < 100 && !/Ctrl-C stops it/.test(output); ++i) await sleep(100);
    if (!/renderer: EGL headless/.test(output)) fail(`demo has no renderer:\n${output}`);
    browser = await chromium.launch({
      executablePath: chromiumPath,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
             '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });
    const page = await browser.newPage({ viewport: { width: 1300, height: 950 } });
    await page.goto(`http://127.0.0.1:${port}/`);
    await page.waitForFunction(() => window.hrisimViewer && window.hrisimViewer.framesReceived > 5,
                               null, { timeout: 20000 });
    await sleep(1500);  // settle
    const before = await state();
    const elbow = before.link_positions[3];
    const [px, py] = project(elbow);
    const box = await page.locator('#overlay').boundingBox();
    const sx = box.x + (px / 640) * box.width, sy = box.y + (py / 480) * box.height;
    console.log(`elbow at (${elbow.map((v) => v.toFixed(3))}) -> pixel (${px.toFixed(0)}, ` +
                `${py.toFixed(0)}) -> page (${sx.toFixed(0)}, ${sy.toFixed(0)})`);
    await page.mouse.move(sx, sy);
    await page.mouse.down();
    let largest = 0, worstTool = 0;
    for (let k = 1; k <= 20; ++k) {  // drag the elbow up in the picture for 2 s
      await page.mouse.move(sx, sy - 4 * k);
      await sleep(100);
      const s = await state();
      const moved = Math.hypot(...s.link_positions[3].map((v, i) => v - elbow[i]));
      largest = Math.max(largest, moved);
      worstTool = Math.max(worstTool, s.position_error);
    }
    await page.screenshot({ path: path.join(outDir, 'demo_drag.png') });
    await page.mouse.up();
    const after = await state();
    console.log(`link_4 moved by up to ${(1e3 * largest).toFixed(1)} mm; largest planar tool error ` +
                `${(1e3 * worstTool).toFixed(3)} mm; pushes accepted ${before.push_counters.accepted} -> ` +
                `${after.push_counters.accepted}`);
    if (after.push_counters.accepted <= before.push_counters.accepted) fail('the drag pushed nothing');
    if (largest < 0.01) fail(`link_4 moved only ${largest} m`);
    // The drag is a push on the elbow while the tool holds its pose (x, y, orientation).
    if (worstTool > 0.005) fail(`tool error ${worstTool} m`);
    console.log('demo drag e2e: passed');
  } finally {
    if (browser) await browser.close();
    demo.kill('SIGTERM');
  }
})().catch((e) => { console.error(e); process.exit(1); });
