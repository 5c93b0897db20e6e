// End-to-end test of the viewer page in headless Chromium: the page loads, frames arrive at the
// size the page asks for, the sim time shown increases, a push from the page's form reaches the
// arbiter, a drag on the picture (the fake frame source picks link_4) bends link 4 while the tool
// stays on its path and fades out on release; messages expire, pause is one toggle with a banner,
// a push while paused says it acts on resume, an invalid field is an error at the field; plots
// have legends, hover readouts, minimum spans and shaded pushes; the camera pans, orbits slowly
// and recentres; space and r; a late visitor gets the plot history; a short scenario finishes and
// restarts (and holds with --no-loop); the layout fits 1280x720 and 1920x1080.
'use strict';

const path = require('path');
const { chromium } = require('playwright-core');

const [serverBin, webRoot, outDir, chromiumPath] = process.argv.slice(2);

const support = require('./e2e_support');

const { fail, state, sleep } = support;
const startServer = (extra = []) => support.startServer(serverBin, webRoot, extra);


async function main() {
  const { child, port } = await startServer();
  const browser = await chromium.launch({
    executablePath: chromiumPath,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    await page.goto(`http://127.0.0.1:${port}/`);
    if ((await page.title()) !== 'hrisim viewer') fail('wrong page title');
    console.log('page loaded');

    // Frames arrive over the WebSocket and are drawn.
    await page.waitForFunction(() => window.hrisimViewer && window.hrisimViewer.framesReceived >= 10,
      null, { timeout: 10000 });
    const seq1 = await page.evaluate(() => window.hrisimViewer.lastFrame.sequence);
    await sleep(300);
    const seq2 = await page.evaluate(() => window.hrisimViewer.lastFrame.sequence);
    if (!(seq2 > seq1)) fail(`frames stopped (${seq1} -> ${seq2})`);
    const pixel = await page.evaluate(() => {
      const c = document.getElementById('view');
      return Array.from(c.getContext('2d').getImageData(c.width - 2, c.height - 2, 1, 1).data);
    });
    if (pixel[0] + pixel[1] + pixel[2] === 0) fail('the picture canvas is black');
    console.log(`frames arrive (sequence ${seq1} -> ${seq2}, pixel ${pixel})`);

    // The status shows the sim time increasing.
    const simText = async () => parseFloat(await page.textContent('#sim-time'));
    const t1 = await simText();
    await sleep(600);
    const t2 = await simText();
    if (!(t2 > t1)) fail(`sim time did not increase (${t1} -> ${t2})`);
    console.log(`sim time ${t1} -> ${t2}`);

    // A push from the form reaches the arbiter.
    const before = await state(port);
    await page.selectOption('#push-link', 'link_3');
    await page.fill('#fy', '15');
    await page.fill('#duration', '0.5');
    await page.click('#push');
    let after = before;
    for (let i = 0; i < 40 && after.push_counters.accepted <= before.push_counters.accepted; ++i) {
      await sleep(50);
      after = await state(port);
    }
    if (!(after.push_counters.accepted > before.push_counters.accepted)) fail('push not accepted');
    await page.waitForFunction(() => /accepted/.test(document.getElementById('message').textContent));
    console.log(`push accepted (${before.push_counters.accepted} -> ${after.push_counters.accepted})`);
    await sleep(800);  // let that push end

    // A drag on the picture pulls link 4 (picked by the fake source) sideways.
    const box = await page.locator('#overlay').boundingBox();
    const x0 = box.x + box.width * 0.5, y0 = box.y + box.height * 0.5;
    const d0 = await state(port);
    await page.mouse.move(x0, y0);
    await page.mouse.down();
    await page.mouse.move(x0 - box.width * 0.12, y0, { steps: 8 });
    await page.waitForFunction(() => window.hrisimViewer.drag && window.hrisimViewer.drag.active);
    await sleep(1500);
    const d1 = await state(port);
    await page.screenshot({ path: path.join(outDir, 'viewer.png'), fullPage: true });
    await page.mouse.up();
    const e4 = Math.abs(d1.joint_error[3]);
    console.log(`drag: joint errors ${d1.joint_error.map((x) => x.toFixed(4))}, ` +
      `joint error norm ${d0.joint_error_norm.toFixed(4)} -> ${d1.joint_error_norm.toFixed(4)}, ` +
      `position error ${(1000 * d1.position_error).toFixed(3)} mm, ` +
      `accepted ${d0.push_counters.accepted} -> ${d1.push_counters.accepted}`);
    if (!(d1.push_counters.accepted >= d0.push_counters.accepted + 8)) fail('drag pushes not renewed');
    if (!(d1.joint_error_norm > d0.joint_error_norm + 0.01)) fail('the drag did not move the arm');
    if (!(e4 > 0.005 || Math.abs(d1.joint_error[2]) > 0.005)) fail('link 4 did not move');
    if (!(d1.position_error < 0.01)) fail('the tool left its path');
    // The page says so at once (its messages go away after 4 s, before a long fade has ended).
    await page.waitForFunction(() => /released link_4/.test(document.getElementById('message').textContent));
    // Released: one push fades out (ViewerOptions: 0.4 to 3 s of sim time), then none acts.
    const d15 = await state(port);
    if (d15.active_pushes > 1) fail(`${d15.active_pushes} pushes right after the release`);
    let d2 = d15;
    for (let i = 0; i < 3000 && d2.active_pushes !== 0 && d2.sim_time < d15.sim_time + 3.5; ++i) {
      await sleep(20);
      d2 = await state(port);
    }
    if (d2.active_pushes !== 0) fail(`drag pushes did not end within 3.5 s of sim time of the release (t = ${d2.sim_time})`);
    console.log('drag released: the fading push ended, the page says "released link_4"');

    await checkFeedback(page, port);
    await checkCamera(page, port);

    // A reflex: the red banner names it, with value and limit; its Reset button resets the session.
    await page.selectOption('#scenario', 'reflex_test');
    await page.waitForFunction(() => !document.getElementById('reflex-banner').hidden,
      null, { timeout: 10000 });
    const bannerText = await page.textContent('#reflex-text');
    if (!/joint velocity on joint 1/.test(bannerText)) fail(`reflex banner says "${bannerText}"`);
    const tripped = await state(port);
    if (tripped.mode !== 'reflex' || tripped.reflex.name !== 'joint_velocity') {
      fail(`state after the reflex: ${JSON.stringify(tripped.reflex)}`);
    }
    const colour = await page.evaluate(
      () => getComputedStyle(document.getElementById('reflex-banner')).backgroundColor);
    await page.screenshot({ path: path.join(outDir, 'viewer_reflex.png') });
    console.log(`reflex banner: "${bannerText}" (${colour})`);
    await sleep(500);
    const held = await state(port);
    await page.click('#reflex-reset');
    let reset = held;
    for (let i = 0; i < 40 && !(reset.sim_time < held.sim_time); ++i) {
      await sleep(20);
      reset = await state(port);
    }
    if (!(reset.sim_time < held.sim_time)) fail('the banner\'s Reset did not reset the session');
    await page.selectOption('#scenario', 'ideal_tracking');
    await page.waitForFunction(() => document.getElementById('reflex-banner').hidden,
      null, { timeout: 10000 });
    console.log(`banner Reset: sim time ${held.sim_time.toFixed(2)} -> ${reset.sim_time.toFixed(2)} s; ` +
      'the banner leaves with the reflex');
    await checkPlots(page, port);
    await checkLateVisitor(browser, port);
    await checkLayout(page);
    await checkLoop(page, port);
    if (errors.length) fail(`page errors: ${errors.join('; ')}`);
    console.log(`screenshot: ${path.join(outDir, 'viewer.png')}`);
  } finally {
    await browser.close();
    child.stdin.end();
    child.kill('SIGTERM');
  }
  await checkNoLoop();
  console.log('PASS');
}

const text = (page, sel) => page.textContent(sel);
const hidden = (page, id) => page.evaluate((i) => document.getElementById(i).hidden, id);

// Pause toggle and banner, a push while paused, expiring messages, field errors.
async function checkFeedback(page, port) {
  await page.click('#pause');
  await page.waitForFunction(() => document.getElementById('mode').textContent === 'paused');
  if ((await text(page, '#pause')) !== 'Resume') fail('the pause button does not offer Resume');
  if (await hidden(page, 'paused-banner')) fail('no banner while paused');
  await page.fill('#fx', '0'); await page.fill('#fy', '5'); await page.fill('#fz', '0');
  await page.fill('#duration', '0.3');
  await page.click('#push');
  await page.waitForFunction(() => /acts when you resume/.test(document.getElementById('message').textContent));
  console.log(`paused: button "Resume", banner shown, push says "${await text(page, '#message')}"`);
  await page.click('#pause');
  await page.waitForFunction(() => document.getElementById('mode').textContent === 'running');
  if ((await text(page, '#pause')) !== 'Pause') fail('the toggle does not offer Pause again');
  if (!(await hidden(page, 'paused-banner'))) fail('the paused banner stayed');
  // Messages expire (4 s).
  const t0 = Date.now();
  await page.waitForFunction(() => document.getElementById('message').textContent === '', null,
    { timeout: 8000 });
  console.log(`resumed; the message expired after ${((Date.now() - t0) / 1000).toFixed(1)} s more`);
  // "abc" is an error at the field, and nothing is sent (every message the page sends is seen).
  let pushesSent = 0;
  const onSocket = (ws) => ws.on('framesent', (f) => {
    if (typeof f.payload === 'string' && /"cmd":"push"/.test(f.payload)) ++pushesSent;
  });
  const onRequest = (r) => { if (r.url().endsWith('/api/push')) ++pushesSent; };  // the fallback
  page.on('websocket', onSocket);
  page.on('request', onRequest);
  const oldSocket = await page.evaluateHandle(() => window.hrisimViewer.ws);
  await page.evaluate(() => window.hrisimViewer.ws.close());  // reconnects: the listener sees it
  await page.waitForFunction((old) => window.hrisimViewer.ws !== old && window.hrisimViewer.connected,
    oldSocket, { timeout: 10000 });
  await page.fill('#fx', 'abc');
  await page.click('#push');
  await sleep(300);
  if (pushesSent !== 0) fail('"abc" was sent as a push');
  const invalid = await page.evaluate(() => document.getElementById('fx').classList.contains('invalid'));
  const fieldText = await text(page, '#force-error');
  if (!invalid || !/force x: 'abc' is not a number/.test(fieldText)) fail(`field error "${fieldText}"`);
  await page.fill('#fx', '0');
  await page.fill('#duration', '9');
  await page.click('#push');
  const durationText = await text(page, '#duration-error');
  if (!/outside \(0, 5\] s/.test(durationText)) fail(`duration error "${durationText}"`);
  await page.fill('#duration', '1');
  await sleep(200);
  if (pushesSent !== 0) fail(`${pushesSent} pushes sent with bad fields`);
  await page.fill('#fy', '1');
  await page.click('#push');  // valid now: exactly one push goes out (the observer sees sends)
  await page.waitForFunction(() => /accepted/.test(document.getElementById('message').textContent));
  if (pushesSent !== 1) fail(`${pushesSent} pushes sent for one valid click`);
  page.off('websocket', onSocket);
  page.off('request', onRequest);
  console.log(`field errors: "${fieldText}", "${durationText}"; no push sent`);
  // Keys: space pauses and resumes, r resets.
  await page.locator('#view-box').click({ position: { x: 5, y: 5 }, button: 'right' });
  await page.keyboard.press('Space');
  await page.waitForFunction(() => document.getElementById('mode').textContent === 'paused');
  await page.keyboard.press('Space');
  await page.waitForFunction(() => document.getElementById('mode').textContent === 'running');
  const beforeReset = await state(port);
  await page.keyboard.press('r');
  let reset = beforeReset;
  for (let i = 0; i < 100 && !(reset.sim_time < beforeReset.sim_time); ++i) {  // a new session
    await sleep(50);
    reset = await state(port);
  }
  if (!(reset.sim_time < beforeReset.sim_time)) fail('r did not reset');
  console.log(`keys: space paused and resumed; r reset ${beforeReset.sim_time.toFixed(2)} -> ${reset.sim_time.toFixed(2)} s`);
}

// Orbit speed, pan and double-click recentre.
async function checkCamera(page, port) {
  const box = await page.locator('#overlay').boundingBox();
  const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  const c0 = (await state(port)).camera;
  await page.mouse.move(cx, cy);
  await page.mouse.down({ button: 'right' });
  await page.mouse.move(cx + 200, cy, { steps: 10 });
  await page.mouse.up({ button: 'right' });
  await sleep(300);
  const c1 = (await state(port)).camera;
  const turned = Math.abs(c1.azimuth - c0.azimuth);
  if (!(Math.abs(turned - 0.8) < 0.05)) fail(`200 px orbit turned ${turned} rad`);
  await page.mouse.move(cx, cy);
  await page.mouse.down({ button: 'middle' });
  await page.mouse.move(cx + 100, cy + 50, { steps: 10 });
  await page.mouse.up({ button: 'middle' });
  await sleep(300);
  const c2 = (await state(port)).camera;
  const panned = Math.hypot(...c2.target.map((v, i) => v - c1.target[i]));
  if (!(panned > 0.05)) fail(`middle-drag moved the target by ${panned} m`);
  if (Math.abs(c2.azimuth - c1.azimuth) > 1e-9) fail('the pan turned the view');
  await page.mouse.dblclick(cx, cy);
  await sleep(400);
  const c3 = (await state(port)).camera;
  const s = await state(port);
  const grabbed = s.link_positions[3]; // the fake source picks link_4, 0.1 m from its origin
  const off = Math.hypot(...c3.target.map((v, i) => v - grabbed[i]));
  if (!(off < 0.2)) fail(`double-click centred on (${c3.target}), link_4 at (${grabbed})`);
  await page.mouse.up();
  await sleep(500);
  console.log(`camera: 200 px orbit ${turned.toFixed(3)} rad; middle-drag 112 px moved the target ` +
    `${(1000 * panned).toFixed(0)} mm; double-click centred the view ${(1000 * off).toFixed(0)} mm from link_4`);
  await page.evaluate(() => window.hrisimViewer.ws.send(JSON.stringify({ cmd: 'camera', reset: true })));
}

// Legends, hover readouts, minimum spans and a shaded push interval.
async function checkPlots(page, port) {
  await page.fill('#fx', '0'); await page.fill('#fy', '10'); await page.fill('#fz', '0');
  await page.fill('#duration', '0.5');
  await page.click('#push');
  await sleep(1200);
  const info = await page.evaluate(() => window.hrisimViewer.plotInfo);
  const legend = await text(page, '#plot-legend');
  for (let j = 1; j <= 7; ++j) if (!legend.includes(`joint ${j}`)) fail(`legend lacks joint ${j}`);
  if (!legend.includes('a push acts')) fail('legend lacks the push shading');
  const spans = { 'plot-pos': 0.5, 'plot-ori': 0.2, 'plot-joint': 0.005, 'plot-gamma': 0.5 };
  for (const [id, min] of Object.entries(spans)) {
    const p = info[id];
    if (!p || !(p.hi - p.lo >= min - 1e-12)) fail(`${id} spans ${p && p.hi - p.lo}, less than ${min}`);
    if (!(p.shaded >= 1)) fail(`${id} shows no push interval`);
  }
  const box = await page.locator('#plot-pos').boundingBox();
  await page.mouse.move(box.x + box.width * 0.8, box.y + box.height / 2);
  await page.waitForFunction(() => {
    const r = document.querySelector('#plot-pos').parentElement.querySelector('.readout');
    return !r.hidden && /t = \d+\.\d\d s/.test(r.textContent) && /mm/.test(r.textContent);
  });
  const readout = await page.evaluate(() =>
    document.querySelector('#plot-pos').parentElement.querySelector('.readout').textContent);
  await page.mouse.move(1, 1);
  console.log(`plots: ranges ${Object.entries(info).map(([k, p]) => `${k} [${p.lo}, ${p.hi}]`).join(', ')}; ` +
    `push shaded; hover "${readout.replace(/\n/g, ' | ')}"`);
}

// A page opened late shows the run so far at once (the server's history).
async function checkLateVisitor(browser, port) {
  const s = await state(port);
  if (s.sim_time < 3) await sleep(1000 * (3 - s.sim_time));
  const late = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  await late.goto(`http://127.0.0.1:${port}/`);
  await late.waitForFunction(() => window.hrisimViewer.historyLoaded, null, { timeout: 5000 });
  const covered = await late.evaluate(() => {
    const x = window.hrisimViewer.samples;
    return [x[0].t, x[x.length - 1].t, x.length];
  });
  const now = (await state(port)).sim_time;
  if (!(covered[0] < now - 2.5)) {
    const h = await (await fetch(`http://127.0.0.1:${port}/api/history`)).json();
    fail(`a late visitor's plots start at ${covered[0]} s (now ${now} s); the server's history ` +
         `holds ${h.t.length} samples from ${h.t[0]} s of ${h.scenario}/${h.restarts}`);
  }
  console.log(`late visitor: plots from ${covered[0].toFixed(2)} to ${covered[1].toFixed(2)} s ` +
    `(${covered[2]} samples) right after loading, at sim time ${now.toFixed(2)} s`);
  await late.close();
}

// The layout at 1280x720 and 1920x1080: picture, status, push form and all four plots in view,
// no horizontal scrolling, and the picture drawn at the size the page shows it.
async function checkLayout(page) {
  for (const [w, h] of [[1280, 720], [1920, 1080]]) {
    await page.setViewportSize({ width: w, height: h });
    await sleep(1200);
    const layout = await page.evaluate(() => {
      const r = (id) => document.getElementById(id).getBoundingClientRect();
      return {
        ids: ['view-box', 'plot-pos', 'plot-ori', 'plot-joint', 'plot-gamma', 'push', 'sim-time']
          .map((id) => [id, r(id).top, r(id).bottom, r(id).left, r(id).right, r(id).width, r(id).height]),
        scrollWidth: document.documentElement.scrollWidth,
        scrollHeight: document.documentElement.scrollHeight,
        viewport: window.hrisimViewer.viewport,
        frame: window.hrisimViewer.lastFrame && [window.hrisimViewer.lastFrame.width, window.hrisimViewer.lastFrame.height],
      };
    });
    for (const [id, top, bottom, left, right, width, height] of layout.ids) {
      if (top < 0 || bottom > h + 0.5 || left < 0 || right > w + 0.5 || width < 10 || height < 10) {
        fail(`${w}x${h}: #${id} at [${left}, ${right}] x [${top}, ${bottom}]`);
      }
    }
    if (layout.scrollWidth > w || layout.scrollHeight > h) {
      fail(`${w}x${h}: the page scrolls (${layout.scrollWidth} x ${layout.scrollHeight})`);
    }
    const view = layout.ids[0];
    if (view[5] < 0.5 * w) fail(`${w}x${h}: the picture is only ${view[5]} px wide`);
    const [vw, vh] = layout.viewport;
    if (Math.abs(vw - Math.round(view[5])) > 2 || Math.abs(vh - Math.round(view[6])) > 2) {
      fail(`${w}x${h}: asked for ${vw}x${vh}, the box is ${view[5]}x${view[6]}`);
    }
    if (!layout.frame || layout.frame[0] !== vw || layout.frame[1] !== vh) {
      fail(`${w}x${h}: frames are ${layout.frame}, asked for ${vw}x${vh}`);
    }
    await page.screenshot({ path: path.join(outDir, `viewer_${w}x${h}.png`) });
    console.log(`layout ${w}x${h}: picture box ${view[5].toFixed(0)}x${view[6].toFixed(0)}, frames ` +
      `${layout.frame[0]}x${layout.frame[1]}, plots and form in view, no scrolling`);
  }
  await page.setViewportSize({ width: 1280, height: 900 });
}

// The picture's box (the view canvas's client rectangle), sampled at every animation frame from
// now on; stopBoxWatch returns the samples' spread.
async function startBoxWatch(page) {
  await page.evaluate(() => {
    const view = document.getElementById('view');
    const w = { first: null, samples: 0, worst: 0, worstBox: null, running: true };
    window.hrisimBoxWatch = w;
    const tick = () => {
      const r = view.getBoundingClientRect();
      const box = [r.left, r.top, r.width, r.height];
      if (!w.first) w.first = box;
      const d = Math.max(...box.map((v, i) => Math.abs(v - w.first[i])));
      if (d > w.worst) { w.worst = d; w.worstBox = box; }
      ++w.samples;
      if (w.running) requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  });
}
async function stopBoxWatch(page) {
  return page.evaluate(() => { window.hrisimBoxWatch.running = false; return window.hrisimBoxWatch; });
}

// A 2 s scenario finishes, the page says so, and it restarts 1 s later; the picture's box neither
// moves nor resizes over the whole loop (banner, messages and all).
async function checkLoop(page, port) {
  await page.selectOption('#scenario', 'loop_test');
  await page.waitForFunction(() => window.hrisimViewer.lastState && window.hrisimViewer.lastState.scenario === 'loop_test'
    && !window.hrisimViewer.lastState.finished, null, { timeout: 10000 });
  await startBoxWatch(page);
  await page.waitForFunction(() => !document.getElementById('finished-banner').hidden, null, { timeout: 10000 });
  const banner = await text(page, '#finished-text');
  const badge = await text(page, '#run-state');
  if (!/Finished loop_test/.test(banner) || !/Restarting/.test(banner) || badge !== 'finished, restarting') {
    fail(`finished: banner "${banner}", badge "${badge}"`);
  }
  await page.waitForFunction(() => /restarting loop_test/.test(document.getElementById('message').textContent),
    null, { timeout: 5000 });
  const s = await state(port);
  if (!(s.restarts >= 1 && s.sim_time < 2.0)) fail(`after the restart: ${s.restarts} restarts, t = ${s.sim_time}`);
  await page.waitForFunction(() => document.getElementById('finished-banner').hidden);
  // Until the restarted run has gone on a while (its "restarting" message shown).
  await page.waitForFunction(() => window.hrisimViewer.lastState.sim_time > 1.0 &&
    document.getElementById('finished-banner').hidden, null, { timeout: 10000 });
  const watch = await stopBoxWatch(page);
  // Half a pixel: the layout rounds to device pixels; a banner or a line of text moves it by 20+.
  if (watch.samples < 10 || watch.worst > 0.5) {
    fail(`the picture's box moved over the loop: ${JSON.stringify(watch.first)} -> ` +
      `${JSON.stringify(watch.worstBox)} (${watch.samples} samples)`);
  }
  console.log(`loop: "${banner}" (badge "${badge}"), then "restarting"; restarts ${s.restarts}, t = ${s.sim_time.toFixed(2)} s; ` +
    `picture box ${watch.first.map((v) => v.toFixed(1)).join(', ')} over ${watch.samples} frames, moved at most ${watch.worst.toFixed(2)} px`);
}

// With --no-loop a finished scenario holds and the page says "finished".
async function checkNoLoop() {
  const { child, port } = await startServer(['loop_test', '--no-loop']);
  const browser = await chromium.launch({
    executablePath: chromiumPath,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
    await page.goto(`http://127.0.0.1:${port}/`);
    await page.waitForFunction(() => !document.getElementById('finished-banner').hidden, null, { timeout: 10000 });
    await sleep(2000);
    const s = await state(port);
    const banner = await text(page, '#finished-text');
    if (s.restarts !== 0 || !s.finished || s.sim_time < 3.5) fail(`--no-loop: ${JSON.stringify([s.restarts, s.finished, s.sim_time])}`);
    if (!/holds its last pose/.test(banner) || (await text(page, '#run-state')) !== 'finished') fail(`--no-loop banner "${banner}"`);
    await page.screenshot({ path: path.join(outDir, 'viewer_finished.png') });
    console.log(`no loop: "${banner}" at t = ${s.sim_time.toFixed(2)} s, no restart`);
  } finally {
    await browser.close();
    child.stdin.end();
    child.kill('SIGTERM');
  }
}

main().catch((e) => {
  console.error(`FAIL: ${e.message}`);
  process.exit(1);
});
