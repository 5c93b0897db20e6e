// End-to-end test of `hrisim demo` with the real EGL renderer, in headless Chromium. The page asks
// for its own picture size and the frames come at it; the table is darker in the arm's shadow than
// in the open; with the default anti-aliasing (the FXAA pass) the arm's silhouettes show
// intermediate colours on far more edge crossings than with `--msaa 0` (none; both runs at JPEG quality 100, so the JPEG adds no blur to speak of);
// a mouse drag on the elbow in the picture (picked by the renderer) moves link 4 while the tool
// error stays small, and after the release the tool stays within 3 mm and 1 degree; on the elbow
// and on the wrist, letting go jolts the tool less than grabbing did. The pointer moves at fixed
// sim times. The status shows the law that runs (the paper's, then `--controller
// cartesian_impedance`). Keeps screenshots. Args: HRISIM_BINARY WEB_ROOT(unused) OUT_DIR CHROMIUM.
'use strict';

const { spawn } = require('child_process');
const path = require('path');
const { chromium } = require('playwright-core');
const { project, pageOf, demoViewer } = require('./e2e_support');

const [hrisim, , outDir, chromiumPath] = process.argv.slice(2);
const scenario = path.join(__dirname, 'demo_hold.yaml');
const port = 18000 + (process.pid % 1000);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
// The renderer's light (render::RenderOptions::light_direction: towards the light, world frame).
const LIGHT = [0.520, 0.242, 0.819];
let viewer = null; // the running demo's address with its token, and the token as a header

function fail(message) {
  throw new Error(message);
}

async function state() {
  const r = await fetch(`http://127.0.0.1:${port}/api/state`);
  if (!r.ok) fail(`/api/state gave ${r.status}`);
  return r.json();
}

async function startDemo(extra) {
  const demo = spawn(hrisim, ['demo', scenario, '--port', String(port), '--domain', '94', ...extra],
                     { stdio: ['ignore', 'pipe', 'inherit'] });
  let output = '';
  demo.stdout.on('data', (d) => { output += d.toString(); });
  for (let i = 0; i < 100 && !/Ctrl-C stops it/.test(output); ++i) await sleep(100);
  if (!/renderer: EGL headless/.test(output)) {
    demo.kill('SIGTERM');
    fail(`demo has no renderer:\n${output}`);
  }
  viewer = demoViewer(output);
  return demo;
}

// The page's status names the law that runs, as /api/state does.
async function checkController(page, law) {
  await page.waitForFunction((l) => document.getElementById('controller').textContent === l, law,
                             { timeout: 10000 }).catch(() => {});
  const shown = await page.evaluate(() => document.getElementById('controller').textContent);
  const served = (await state()).status.controller;
  console.log(`controller: the page shows '${shown}', /api/state says '${served}'`);
  if (shown !== law || served !== law) fail(`the page shows controller '${shown}', expected '${law}'`);
}

async function openPage(browser) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  await page.goto(viewer.url);
  // Frames at the size the page asked for.
  await page.waitForFunction(() => {
    const v = window.hrisimViewer;
    return v && v.viewport && v.lastFrame && v.framesReceived > 5 &&
      v.lastFrame.width === v.viewport[0] && v.lastFrame.height === v.viewport[1];
  }, null, { timeout: 30000 });
  await sleep(1000);
  return page;
}

// Luma of the picture canvas: median over a (2r+1)^2 patch around (x, y).
async function luma(page, points, r = 3) {
  return page.evaluate(([pts, rr]) => {
    const c = document.getElementById('view');
    const ctx = c.getContext('2d');
    return pts.map(([x, y]) => {
      const d = ctx.getImageData(Math.round(x) - rr, Math.round(y) - rr, 2 * rr + 1, 2 * rr + 1).data;
      const values = [];
      for (let i = 0; i < d.length; i += 4) values.push(0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2]);
      values.sort((a, b) => a - b);
      return values[values.length >> 1];
    });
  }, [points, r]);
}

// The fraction of strong horizontal luma steps (over 3 pixels) inside `box` whose middle pixel is
// a blend (in the middle half of the step): about zero for hard edges, large with anti-aliasing.
async function edgeBlendFraction(page, box) {
  return page.evaluate(([x0, y0, x1, y1]) => {
    const c = document.getElementById('view');
    const w = Math.round(x1 - x0), h = Math.round(y1 - y0);
    const d = c.getContext('2d').getImageData(Math.round(x0), Math.round(y0), w, h).data;
    const Y = (i) => 0.299 * d[4 * i] + 0.587 * d[4 * i + 1] + 0.114 * d[4 * i + 2];
    let steps = 0, blended = 0;
    for (let y = 0; y < h; ++y) {
      for (let x = 1; x + 1 < w; ++x) {
        const a = Y(y * w + x - 1), m = Y(y * w + x), b = Y(y * w + x + 1);
        const lo = Math.min(a, b), hi = Math.max(a, b);
        if (hi - lo < 60) continue;
        // Count one step once: the middle pixel must be the one nearest the step's centre.
        ++steps;
        if (m > lo + 0.25 * (hi - lo) && m < hi - 0.25 * (hi - lo)) ++blended;
      }
    }
    return { steps, blended, fraction: steps ? blended / steps : 0 };
  }, box);
}

function armBox(s, W, H) {
  const pts = [...s.link_positions, s.tool_position].map((p) => project(p, s.camera, W, H));
  const xs = pts.map((p) => p[0]), ys = pts.map((p) => p[1]);
  return [Math.max(0, Math.min(...xs) - 40), Math.max(0, Math.min(...ys) - 40),
          Math.min(W, Math.max(...xs) + 40), Math.min(H, Math.max(...ys) + 40)];
}

// The gizmo: Take control, grab the y arrow drawn by the renderer at the target and drag it along
// its picture direction; the target moves along world y only and the tool follows it.
async function checkGizmo(page, W, H) {
  await page.click('#take-control');
  for (let i = 0; i < 50 && !(await state()).teleop.active; ++i) await sleep(100);
  await sleep(500);  // a frame with the gizmo
  const s = await state();
  if (!s.teleop.active) fail('Take control did not start teleoperation');
  const centre = s.teleop.target ?? s.desired_position;
  const grab = [centre[0], centre[1] + 0.11, centre[2]];  // the y arrow's head (0.105 to 0.135 m)
  const [gx, gy] = project(grab, s.camera, W, H);
  const [ex, ey] = project([centre[0], centre[1] + 0.15, centre[2]], s.camera, W, H);
  // Through POST /api/command: a pick on the page's socket would recentre its view.
  const hit = await (await fetch(`http://127.0.0.1:${port}/api/command`, {
    method: 'POST', body: JSON.stringify({ cmd: 'pick', u: gx / W, v: gy / H }), headers: viewer.headers,
  })).json();
  console.log(`gizmo: the y arrow at pixel (${gx.toFixed(0)}, ${gy.toFixed(0)}) picks ${JSON.stringify(hit.link)}`);
  if (hit.link !== 'gizmo:move_y') fail(`the y arrow's pixel picks ${JSON.stringify(hit)}`);
  const [sx, sy] = await pageOf(page, gx, gy, W, H);
  const dir = [ex - gx, ey - gy], len = Math.hypot(...dir);
  await page.mouse.move(sx, sy);
  await page.mouse.down();
  for (let k = 1; k <= 10; ++k) {  // 40 px along the arrow's direction in the picture
    await page.mouse.move(sx + (4 * k * dir[0]) / len, sy + (4 * k * dir[1]) / len);
    await sleep(50);
  }
  await sleep(200);
  await page.screenshot({ path: path.join(outDir, 'demo_gizmo.png') });
  const during = await page.textContent('#message');
  await page.mouse.up();
  await sleep(1500);
  const after = await state();
  console.log(`gizmo: the page said "${during}" while dragging`);
  if (after.push_counters.accepted !== s.push_counters.accepted) fail('the gizmo drag pushed the arm');
  const target = after.teleop.target;
  if (!target) fail(`no target after the gizmo drag: ${JSON.stringify(after.teleop)}`);
  const moved = target.map((v, i) => v - centre[i]);
  const toolOff = Math.hypot(...after.tool_position.map((v, i) => v - target[i]));
  console.log(`gizmo drag: the target moved by (${moved.map((v) => (1e3 * v).toFixed(1))}) mm; ` +
              `the tool is ${(1e3 * toolOff).toFixed(2)} mm from it 1.5 s later; owner ${after.teleop.owner}`);
  if (!(moved[1] > 0.01)) fail(`the target moved ${moved[1]} m along y`);
  if (Math.abs(moved[0]) > 1e-6 || Math.abs(moved[2]) > 1e-6) fail('the y arrow moved the target off its axis');
  if (toolOff > 0.005) fail(`the tool is ${toolOff} m from the target`);
  if (after.reflex) fail(`reflex ${JSON.stringify(after.reflex)}`);
}

async function pick(page, u, v) {
  return page.evaluate(([uu, vv]) => new Promise((resolve) => {
    const ws = window.hrisimViewer.ws;
    const onMessage = (ev) => {
      if (typeof ev.data !== 'string') return;
      const m = JSON.parse(ev.data);
      if (m.type === 'result' && m.cmd === 'pick') {
        ws.removeEventListener('message', onMessage);
        resolve(m);
      }
    };
    ws.addEventListener('message', onMessage);
    ws.send(JSON.stringify({ cmd: 'pick', u: uu, v: vv }));
  }), [u, v]);
}

// Polls the state until the sim time reaches t (s), keeping the largest tool errors seen on the
// way in `track` (when given); 30 s of wall time at most.
async function waitSim(t, track) {
  const end = Date.now() + 30000;
  for (;;) {
    const s = await state();
    if (track) track(s);
    if (s.sim_time >= t) return s;
    if (Date.now() > end) fail(`the sim time stays at ${s.sim_time} s, short of ${t} s`);
    await sleep(5);
  }
}

// Reset (t = 0) and the first second of the hold.
async function resetAndSettle() {
  const r = await fetch(`http://127.0.0.1:${port}/api/command`,
                        { method: 'POST', body: JSON.stringify({ cmd: 'reset' }), headers: viewer.headers });
  if (!r.ok) fail(`reset gave ${r.status}`);
  for (let i = 0; i < 100 && (await state()).sim_time > 0.5; ++i) await sleep(20);
  await waitSim((await state()).sim_time + 1.0);
}

// Drags the origin of link_positions[index] (up in the picture, or along [dx, dy]): the grab moves
// the pointer 16 px
// every 0.1 s of sim time for 0.5 s (80 px), the hold keeps it there until 2.1 s, then it lets go
// and watches until 3.5 s after the release (the longest fade is 3 s). The grab's errors are the
// largest in the first second, the hold's in the rest of the drag, the release's after it.
async function dragAndRelease(page, index, W, H, [dx, dy] = [0, -1]) {
  const before = await state();
  const point = before.link_positions[index];
  const [px, py] = project(point, before.camera, W, H);
  // Through POST /api/command: a pick on the page's socket would recentre its view.
  const hit = await (await fetch(`http://127.0.0.1:${port}/api/command`, {
    method: 'POST', body: JSON.stringify({ cmd: 'pick', u: px / W, v: py / H }), headers: viewer.headers,
  })).json();
  const [sx, sy] = await pageOf(page, px, py, W, H);
  await page.mouse.move(sx, sy);
  await page.mouse.down();
  const t0 = (await state()).sim_time;
  const d = { link: hit.link, largest: 0, grabPos: 0, grabOri: 0, heldPos: 0, heldOri: 0, afterPos: 0, afterOri: 0, afterPeak: 0 };
  const during = (s) => {
    d.largest = Math.max(d.largest, Math.hypot(...s.link_positions[index].map((v, i) => v - point[i])));
    if (s.sim_time < t0 + 1.0) {
      d.grabPos = Math.max(d.grabPos, s.position_error);
      d.grabOri = Math.max(d.grabOri, s.orientation_error);
    } else {
      d.heldPos = Math.max(d.heldPos, s.position_error);
      d.heldOri = Math.max(d.heldOri, s.orientation_error);
    }
  };
  for (let k = 1; k <= 5; ++k) {
    await waitSim(t0 + 0.1 * k, during);
    await page.mouse.move(sx + 16 * k * dx, sy + 16 * k * dy);
  }
  await waitSim(t0 + 2.1, during);
  if (index === 3) await page.screenshot({ path: path.join(outDir, 'demo_drag.png') });
  const held = await state();
  const tr = held.sim_time, acceptedBefore = held.push_counters.accepted;
  d.force = held.pushes.length ? Math.hypot(...held.pushes[0].force_world) : 0;
  await page.mouse.up();
  let fadeEnd = null;
  const after = await waitSim(tr + 3.5, (s) => {
    if (s.position_error > d.afterPos) d.afterPeak = s.sim_time - tr;
    d.afterPos = Math.max(d.afterPos, s.position_error);
    d.afterOri = Math.max(d.afterOri, s.orientation_error);
    if (fadeEnd === null && s.active_pushes === 0) fadeEnd = s.sim_time;
  });
  const deg = (r) => (r * 180 / Math.PI).toFixed(3);
  console.log(`drag ${hit.link} at (${point.map((v) => v.toFixed(3))}) -> pixel (${px.toFixed(0)}, ${py.toFixed(0)}): ` +
              `moved by up to ${(1e3 * d.largest).toFixed(1)} mm; tool error on the grab ${(1e3 * d.grabPos).toFixed(3)} mm ` +
              `${deg(d.grabOri)} deg, held ${(1e3 * d.heldPos).toFixed(3)} mm ${deg(d.heldOri)} deg, after the release ${(1e3 * d.afterPos).toFixed(3)} mm ` +
              `(${d.afterPeak.toFixed(2)} s after it) ` +
              `${deg(d.afterOri)} deg; ${d.force.toFixed(1)} N (${held.pushes.length ? held.pushes[0].force_world.map((v) => v.toFixed(1)) : ''}) at the release, joint error (${held.joint_error.map((v) => v.toFixed(2))}), faded out ${fadeEnd === null ? 'never' : (fadeEnd - tr).toFixed(2) + ' s'} later; ` +
              `pushes accepted ${before.push_counters.accepted} -> ${acceptedBefore}`);
  if (!(acceptedBefore > before.push_counters.accepted)) fail(`the drag of ${hit.link} pushed nothing`);
  if (after.active_pushes !== 0) fail(`a push outlived the drag of ${hit.link}`);
  return d;
}

async function checkShadow(page, s, W, H) {
  // Shadows of points along the upper arm and forearm, on the table top (z = 0).
  const L = s.link_positions;
  const casters = [];
  for (const [a, b] of [[L[2], L[4]], [L[4], L[5]]]) {
    for (const f of [0.3, 0.5, 0.7]) casters.push(a.map((v, i) => v + f * (b[i] - v)));
  }
  const shadows = casters.map((p) => [p[0] - (p[2] / LIGHT[2]) * LIGHT[0], p[1] - (p[2] / LIGHT[2]) * LIGHT[1], 0]);
  const shadowPx = shadows.map((p) => project(p, s.camera, W, H));
  // Open table in front of the arm (x >= 0.75 m: every shadow falls towards -x, -y from the arm,
  // whose points all lie at x <= 0.6 m), at grid cell centres, inside the picture and not robot.
  const openPx = [];
  for (let x = 0.75; x <= 1.1; x += 0.1) {
    for (let y = -0.55; y <= 0.55; y += 0.1) {
      const [u, v] = project([x, y, 0], s.camera, W, H);
      if (u < 10 || v < 10 || u > W - 10 || v > H - 10) continue;
      if (!(await pick(page, u / W, v / H)).hit) openPx.push([u, v]);
    }
  }
  if (openPx.length < 3) fail(`only ${openPx.length} open table points in the picture`);
  const visible = [];
  for (const [x, y] of shadowPx) {
    if (x < 5 || y < 5 || x > W - 5 || y > H - 5) continue;
    if (!(await pick(page, x / W, y / H)).hit) visible.push([x, y]);  // table, not the robot
  }
  if (visible.length < 2) fail(`only ${visible.length} shadow points are visible table: ${JSON.stringify(shadowPx)}`);
  const inShadow = await luma(page, visible);
  const inOpen = await luma(page, openPx);
  inOpen.sort((a, b) => a - b);
  const darkest = Math.max(...inShadow), open0 = inOpen[inOpen.length >> 1];  // the median
  console.log(`shadow: table luma ${inShadow.map((v) => v.toFixed(0))} in the arm's shadow at ` +
              `${JSON.stringify(visible.map((p) => p.map(Math.round)))}, luma ${inOpen[0].toFixed(0)} to ${inOpen[inOpen.length - 1].toFixed(0)} at ${inOpen.length} open table points`);
  if (!(darkest < 0.85 * open0)) fail(`the shadow (luma ${darkest}) is not darker than the open table (${open0})`);
  return { inShadow, inOpen };
}

(async () => {
  let browser, demo;
  try {
    browser = await chromium.launch({
      executablePath: chromiumPath,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
             '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });
    // Run 1: the defaults (1 sample, the FXAA pass, planar shadows), JPEG quality 100.
    demo = await startDemo(['--jpeg-quality', '100']);
    let page = await openPage(browser);
    const s0 = await state();
    const W = (await page.evaluate(() => window.hrisimViewer.lastFrame.width));
    const H = (await page.evaluate(() => window.hrisimViewer.lastFrame.height));
    console.log(`picture ${W}x${H}, asked for by the page's ${await page.evaluate(() => window.hrisimViewer.viewport.join('x'))} view box`);
    await page.screenshot({ path: path.join(outDir, 'demo_view.png') });
    await checkController(page, 'null_space_compliance');
    await checkShadow(page, s0, W, H);
    const box = armBox(s0, W, H);
    const aaOn = await edgeBlendFraction(page, box);

    // The drags: the elbow, then the wrist, each grabbed, held and released at fixed sim times.
    // HRISIM_DRAG_RUNS=N repeats them N times (after a reset each) and prints every figure: the
    // spread that the bounds below are set from (docs/TESTING.md).
    const runs = Number(process.env.HRISIM_DRAG_RUNS || 1);
    for (let run = 0; run < runs; ++run) {
      if (run > 0) await resetAndSettle();
      const elbow = await dragAndRelease(page, 3, W, H);
      if (elbow.link !== 'link_4') fail(`the elbow's pixel picks ${elbow.link}`);
      // The drag is a push on the elbow while the tool holds its pose (x, y, orientation). The
      // bounds are 3 times the worst of 11 drags on a loaded machine (docs/TESTING.md).
      if (elbow.largest < 0.01) fail(`link_4 moved only ${elbow.largest} m`);
      const elbowDrag = Math.max(elbow.grabPos, elbow.heldPos);
      if (elbowDrag > 0.0075) fail(`tool error ${elbowDrag} m while dragging the elbow`);
      if (elbow.afterPos > 0.003 || elbow.afterOri > Math.PI / 180) {
        fail(`after the elbow's release: ${elbow.afterPos} m, ${elbow.afterOri} rad`);
      }
      const wrist = await dragAndRelease(page, 6, W, H, [-1, 0]);  // sideways: against the task
      if (!/^link_[67]$|^tool$/.test(wrist.link)) fail(`the wrist's pixel picks ${wrist.link}`);
      for (const d of [elbow, wrist]) {
        // Letting go jolts the tool no more than the drag did, grabbed or held (net/viewer: the
        // fade's slope). An abrupt release gave 14.7 mm against 9.9 mm on the grab and 0.2 mm held.
        const dragPos = Math.max(d.grabPos, d.heldPos), dragOri = Math.max(d.grabOri, d.heldOri);
        if (!(d.afterPos <= dragPos)) fail(`${d.link}: the release jolts ${d.afterPos} m, the drag ${dragPos} m`);
        if (!(d.afterOri <= dragOri)) fail(`${d.link}: the release turns ${d.afterOri} rad, the drag ${dragOri} rad`);
      }
    }
    await page.close();
    demo.kill('SIGTERM');
    await new Promise((r) => demo.on('exit', r));

    // Run 2: no anti-aliasing (--msaa 0), the same pose and picture size.
    demo = await startDemo(['--jpeg-quality', '100', '--msaa', '0', '--controller',
                            'cartesian_impedance']);
    page = await openPage(browser);
    await checkController(page, 'cartesian_impedance');
    const s1 = await state();
    const aaOff = await edgeBlendFraction(page, armBox(s1, W, H));
    await page.screenshot({ path: path.join(outDir, 'demo_view_no_aa.png') });
    await checkGizmo(page, W, H);
    console.log(`silhouettes: ${aaOn.blended} of ${aaOn.steps} strong steps blended by default ` +
                `(${(100 * aaOn.fraction).toFixed(1)}%), ${aaOff.blended} of ${aaOff.steps} with --msaa 0 ` +
                `(${(100 * aaOff.fraction).toFixed(1)}%)`);
    if (!(aaOn.fraction > 0.25 && aaOn.fraction > 3 * aaOff.fraction)) fail('the anti-aliasing does not show at the edges');
    console.log(`screenshots: ${path.join(outDir, 'demo_view.png')}, demo_drag.png, demo_view_no_aa.png`);
    console.log('demo drag e2e: passed');
  } finally {
    if (browser) await browser.close();
    if (demo) demo.kill('SIGTERM');
  }
})().catch((e) => { console.error(e); process.exit(1); });
