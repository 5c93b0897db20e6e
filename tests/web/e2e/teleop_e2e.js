// End-to-end test of teleoperation from the viewer page in headless Chromium: Take control makes
// this page the owner (the state's teleop.active and you_own), ArrowUp held moves the tool 50 mm
// in +x through twists of 0.1 m/s (and hardly in y and z), the tool comes to rest once the key is
// let go (the reference's at_rest, then 0.2 s of sim time), every twist sent is finite, the tool wrench is shown as a number, the page keeps control
// while it sends nothing, Release gives it up; another source (POST /api/target) owning the target
// is shown, a key then gets a "busy" message, a clipped target shows its clip message; Reset gives
// the scenario back its script; the layout still fits 1280x720.
// Arguments as run_e2e.sh passes them: SERVER WEB_ROOT OUT_DIR CHROMIUM.
'use strict';

const path = require('path');
const { chromium } = require('playwright-core');

const [serverBin, webRoot, outDir, chromiumPath] = process.argv.slice(2);

const support = require('./e2e_support');

const { fail, state, sleep } = support;
const startServer = (extra = []) => support.startServer(serverBin, webRoot, extra);

async function postTarget(port, position) {
  const r = await fetch(`http://127.0.0.1:${port}/api/target`, {
    method: 'POST', body: JSON.stringify({ position, client_id: 'e2e' }),
  });
  return { status: r.status, body: await r.json() };
}

const sub = (a, b) => a.map((v, i) => v - b[i]);
const norm = (v) => Math.hypot(...v);
const mm = (x) => (1000 * x).toFixed(1);

// The state the page holds (the WebSocket's: it says whether this page owns the target, in
// teleop.you_own or beside it).
const pageState = (page) => page.evaluate(() => window.hrisimViewer.lastState);
const youOwn = (s) => (typeof s.teleop.you_own === 'boolean' ? s.teleop.you_own : s.you_own) === true;

async function main() {
  const { child, port } = await startServer(['ideal_tracking']);
  const browser = await chromium.launch({
    executablePath: chromiumPath,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    // Every teleoperation command the page sends, with the time it went.
    const sent = [];
    page.on('websocket', (ws) => ws.on('framesent', (f) => {
      if (typeof f.payload !== 'string') return;
      let m;
      try { m = JSON.parse(f.payload); } catch (e) { return; }
      if (['take_control', 'twist', 'target', 'release'].includes(m.cmd)) sent.push({ at: Date.now(), m });
    }));
    // A gamepad the test moves (the Gamepad API returns it; the page polls it once told of it).
    await page.addInitScript(() => {
      window.fakePad = { id: 'test pad (fake)', index: 0, connected: true, axes: [0, 0, 0, 0],
                         buttons: [], mapping: 'standard', timestamp: 0 };
      navigator.getGamepads = () => [window.fakePad];
    });
    await page.goto(`http://127.0.0.1:${port}/`);
    if ((await page.title()) !== 'hrisim viewer') fail('wrong page title');
    await page.waitForFunction(() => window.hrisimViewer && window.hrisimViewer.connected &&
      window.hrisimViewer.lastState && window.hrisimViewer.lastState.teleop, null, { timeout: 15000 });
    const s0 = await pageState(page);
    if (s0.teleop.active) fail('teleoperation active before anyone took control');
    const ownerBefore = await page.textContent('#teleop-owner');
    if (ownerBefore !== 'script') fail(`the owner shown before taking control is "${ownerBefore}"`);
    const resetTitle = await page.getAttribute('#reset', 'title');
    if (!/script/.test(resetTitle)) fail(`the Reset button's title "${resetTitle}" does not mention the script`);
    console.log(`page loaded: teleop inactive, target owner shown "${ownerBefore}"`);

    // Take control: this page's connection owns the target.
    await page.click('#take-control');
    await page.waitForFunction(() => {
      const s = window.hrisimViewer.lastState, t = s.teleop;
      return t.active && (typeof t.you_own === 'boolean' ? t.you_own : s.you_own) === true;
    }, null, { timeout: 5000 });
    const owned = await pageState(page);
    await page.waitForFunction(() => document.getElementById('teleop-owner').textContent === 'you');
    const buttonText = await page.textContent('#take-control');
    if (buttonText !== 'Release') fail(`the button says "${buttonText}" while this page owns the target`);
    console.log(`take control: active ${owned.teleop.active}, you_own ${youOwn(owned)}, ` +
      `owner ${owned.teleop.owner} (${owned.teleop.owner_source}); the page shows "you", the button "Release"`);

    // Wait for the tool to settle where teleoperation took it over.
    let p0 = null;
    for (let i = 0; i < 40; ++i) {
      const a = (await state(port)).tool_position;
      await sleep(100);
      const b = (await state(port)).tool_position;
      if (norm(sub(b, a)) < 2e-4) { p0 = b; break; }
    }
    if (!p0) fail('the tool did not settle after take_control');

    // ArrowUp held until the tool has moved 50 mm in +x (at 0.1 m/s about 0.5 s), waited for up to
    // 10 s. A twist holds 0.1 s, at 0.1 m/s at most 10 mm of motion, and the reference brakes
    // within 5 mm once the last one runs out: 50 mm take at least 4 twists, whatever the timers.
    await page.locator('#view-box').click({ position: { x: 5, y: 300 }, button: 'right' }); // page focus
    const twistsBefore = sent.filter((x) => x.m.cmd === 'twist').length;
    const down = Date.now();
    await page.keyboard.down('ArrowUp');
    let pHeld = p0;
    while (Date.now() - down < 10000 && pHeld[0] - p0[0] < 0.05) {
      await sleep(20);
      pHeld = (await state(port)).tool_position;
    }
    await page.keyboard.up('ArrowUp');
    const up = Date.now();
    // At rest: the reference rests (teleop.at_rest), waited for up to 10 s; then the tool moves
    // less than 1 mm over 0.2 s of sim time (waited for up to 2 s).
    let s1 = await state(port);
    while (!(s1.teleop && s1.teleop.at_rest) && Date.now() - up < 10000) {
      await sleep(20);
      s1 = await state(port);
    }
    const p1 = s1.tool_position;
    let s2 = s1;
    while (s2.sim_time < s1.sim_time + 0.2 && Date.now() - up < 12000) {
      await sleep(20);
      s2 = await state(port);
    }
    const p2 = s2.tool_position;
    const d = sub(p1, p0);
    const rest = norm(sub(p2, p1));
    const twists = sent.slice().filter((x) => x.m.cmd === 'twist').slice(twistsBefore);
    const held = twists.filter((x) => x.at >= down && x.at <= up + 20 && norm(x.m.linear) > 0);
    const rate = held.length / ((up - down) / 1000);
    // The page's own send times (the WebSocket events reach this script later, in bunches).
    const times = await page.evaluate(() => window.hrisimViewer.teleop.twistTimes);
    const heldTimes = times.slice(-(twists.length)).slice(0, held.length);
    const gaps = heldTimes.slice(1).map((t, i) => t - heldTimes[i]);
    const maxGap = gaps.length ? Math.round(Math.max(...gaps)) : Infinity;
    const last = twists[twists.length - 1];
    console.log(`keyboard: ArrowUp held ${((up - down) / 1000).toFixed(2)} s moved the tool dx ${mm(d[0])} mm, ` +
      `dy ${mm(d[1])} mm, dz ${mm(d[2])} mm; ${held.length} twists while held (${rate.toFixed(1)} Hz, longest gap ` +
      `${maxGap} ms), speed ${held.length ? norm(held[0].m.linear) : NaN} m/s; the last twist ` +
      `${last ? JSON.stringify(last.m.linear) : 'none'}`);
    console.log(`rest: at_rest ${s1.teleop && s1.teleop.at_rest}; moved ${(1000 * rest).toFixed(3)} mm from ` +
      `sim time ${s1.sim_time.toFixed(3)} to ${s2.sim_time.toFixed(3)} s`);
    if (!(d[0] >= 0.05)) fail(`the tool moved ${mm(d[0])} mm in +x, less than 50 mm in 10 s`);
    if (!(Math.abs(d[1]) < 0.02 && Math.abs(d[2]) < 0.02)) fail(`the tool moved ${mm(d[1])} mm in y, ${mm(d[2])} mm in z`);
    if (!(s1.teleop && s1.teleop.at_rest)) fail('the reference did not come to rest within 10 s of the key going up');
    if (!(s2.sim_time >= s1.sim_time + 0.2)) fail('the sim time did not advance 0.2 s');
    if (!(rest < 1e-3)) fail(`the tool is not at rest: ${(1000 * rest).toFixed(3)} mm in 0.2 s of sim time`);
    // The twists' rate and gaps are the page's timers on a loaded machine: printed above, not
    // asserted. What each twist says is the page's: +x at 0.1 m/s.
    if (held.length < 4) fail(`${held.length} twists while the key was held, for 50 mm`);
    for (const { m } of held) {
      if (!(Math.abs(m.linear[0] - 0.1) < 1e-9 && m.linear[1] === 0 && m.linear[2] === 0)) {
        fail(`a twist while ArrowUp was held: ${JSON.stringify(m.linear)}`);
      }
    }
    for (const { m } of sent) {
      const values = [].concat(m.linear || [], m.angular || [], m.position || [], m.orientation || []);
      if (!values.every((x) => typeof x === 'number' && isFinite(x))) fail(`not finite: ${JSON.stringify(m)}`);
    }
    const firstTake = sent.findIndex((x) => x.m.cmd === 'take_control');
    const firstTwist = sent.findIndex((x) => x.m.cmd === 'twist');
    if (firstTake < 0 || firstTake > firstTwist) fail('a twist went before take_control');
    console.log(`sent: ${sent.length} teleoperation commands, all finite; take_control first`);

    // The gamepad: the left stick pulled back 60 % drives the tool along -x (inwards, away from the
    // workspace's edge the keys drove it to), held until the tool has moved 50 mm (waited for up
    // to 10 s). The stick maps to (0.6 - 0.15) / 0.85 of 0.25 m/s: 0.132 m/s, in every twist.
    await page.evaluate(() => window.dispatchEvent(new Event('gamepadconnected')));
    await page.waitForFunction(() => /test pad/.test(document.getElementById('gamepad').textContent));
    const g0 = (await state(port)).tool_position;
    const padTwistsBefore = sent.filter((x) => x.m.cmd === 'twist').length;
    await page.evaluate(() => { window.fakePad.axes = [0, 0.6, 0, 0]; });
    const stick = Date.now();
    let gHeld = g0;
    while (Date.now() - stick < 10000 && g0[0] - gHeld[0] < 0.05) {
      await sleep(20);
      gHeld = (await state(port)).tool_position;
    }
    await page.evaluate(() => { window.fakePad.axes = [0, 0, 0, 0]; });
    const padTwists = sent.filter((x) => x.m.cmd === 'twist').slice(padTwistsBefore)
      .filter((x) => norm(x.m.linear) > 0);
    let g = await state(port);
    while (!(g.teleop && g.teleop.at_rest) && Date.now() - stick < 20000) {
      await sleep(20);
      g = await state(port);
    }
    const gd = sub(g.tool_position, g0);
    const speed = (0.6 - 0.15) / 0.85 * 0.25;
    console.log(`gamepad: "${await page.textContent('#gamepad')}"; the left stick 60 % back ` +
      `${((Date.now() - stick) / 1000).toFixed(2)} s moved the tool dx ${mm(gd[0])} mm, dy ${mm(gd[1])} mm, ` +
      `dz ${mm(gd[2])} mm; ${padTwists.length} twists, the first ${padTwists.length ? JSON.stringify(padTwists[0].m.linear) : 'none'}`);
    if (!(gd[0] <= -0.05)) fail(`the gamepad moved the tool ${mm(gd[0])} mm in x, not 50 mm in -x in 10 s`);
    if (!(Math.abs(gd[1]) < 0.01 && Math.abs(gd[2]) < 0.01)) fail('the gamepad moved the tool off -x');
    if (padTwists.length < 1) fail('the gamepad sent no twist');
    for (const { m } of padTwists) {
      if (!(Math.abs(m.linear[0] + speed) < 1e-9 && m.linear[1] === 0 && m.linear[2] === 0)) {
        fail(`a gamepad twist ${JSON.stringify(m.linear)}, not ${(-speed).toFixed(4)} m/s along x`);
      }
    }

    // The tool wrench is shown as a number (N) beside its arrow.
    const wrench = await page.textContent('#wrench-force');
    const torque = await page.textContent('#wrench-torque');
    const force = parseFloat(wrench);
    if (!isFinite(force) || !/N$/.test(wrench)) fail(`the wrench shows "${wrench}"`);
    const arrow = await page.evaluate(() => !!document.getElementById('wrench-line'));
    if (!arrow) fail('no wrench arrow');
    const counts = await page.textContent('#teleop-counts');
    if (!/busy \d+ · dropped \d+ · clipped \d+/.test(counts)) fail(`the counters show "${counts}"`);
    // A 20 N push on the tool along +y: the number and the arrow show it.
    const push = await fetch(`http://127.0.0.1:${port}/api/push`, {
      method: 'POST', body: JSON.stringify({ link: 'tool', point: [0, 0, 0], force: [0, 20, 0], duration: 0.8 }),
    });
    if (!push.ok) fail(`POST /api/push gave ${push.status}`);
    await sleep(500);
    const pushed = await page.evaluate(() => ({
      force: document.getElementById('wrench-force').textContent,
      x2: Number(document.getElementById('wrench-line').getAttribute('x2')),
      y2: Number(document.getElementById('wrench-line').getAttribute('y2')),
      wrench: window.hrisimViewer.lastState.tool_wrench.force,
    }));
    const pushedForce = parseFloat(pushed.force);
    const arrowLength = Math.hypot(pushed.x2, pushed.y2);
    console.log(`wrench: |F| "${wrench}", |tau| "${torque}" without a push; counters "${counts}"; ` +
      `a 20 N push on the tool along +y: |F| "${pushed.force}" (state ${pushed.wrench.map((x) => x.toFixed(1))} N), ` +
      `arrow (${pushed.x2}, ${pushed.y2}) px of 20 px at 50 N`);
    if (!(pushedForce > 10 && pushedForce < 30)) fail(`a 20 N push shows |F| "${pushed.force}"`);
    if (!(arrowLength > 1.5)) fail(`the wrench arrow is ${arrowLength} px long for ${pushed.force}`);  // 5.2 px measured
    await sleep(800);  // the push ends

    // The layout at 1280x720 still fits: picture, bar, wrench, push form; no scrolling.
    const layout = await page.evaluate(() => {
      const r = (id) => document.getElementById(id).getBoundingClientRect();
      return {
        ids: ['view-box', 'take-control', 'teleop-owner', 'wrench-force', 'push', 'plot-gamma']
          .map((id) => [id, r(id).top, r(id).bottom, r(id).left, r(id).right]),
        scroll: [document.documentElement.scrollWidth, document.documentElement.scrollHeight],
      };
    });
    for (const [id, top, bottom, left, right] of layout.ids) {
      if (top < 0 || bottom > 720.5 || left < 0 || right > 1280.5) fail(`#${id} at [${left}, ${right}] x [${top}, ${bottom}]`);
    }
    if (layout.scroll[0] > 1280 || layout.scroll[1] > 720) fail(`the page scrolls (${layout.scroll})`);
    await page.screenshot({ path: path.join(outDir, 'teleop.png') });

    // The page keeps control while idle (the server lets an owner go 0.5 s after its last sample):
    // another source is refused.
    const idle = (Date.now() - up) / 1000;
    const kept = await pageState(page);
    if (!youOwn(kept)) fail(`the page lost control ${idle.toFixed(1)} s after the last twist`);
    const refused = await postTarget(port, p2);
    if (refused.status !== 409 || !/^busy/.test(refused.body.error)) {
      fail(`POST /api/target while the page owns the target: ${refused.status} ${JSON.stringify(refused.body)}`);
    }
    await page.waitForFunction(() => /busy [1-9]/.test(document.getElementById('teleop-counts').textContent));
    console.log(`kept: you_own ${youOwn(kept)} ${idle.toFixed(1)} s after the last twist; POST /api/target ` +
      `refused (${refused.status} "${refused.body.error}"); the page shows "${await page.textContent('#teleop-counts')}"`);

    // Release: nobody owns the target; the page offers Take control again.
    await page.click('#take-control');
    await page.waitForFunction(() => {
      const s = window.hrisimViewer.lastState, t = s.teleop;
      return (typeof t.you_own === 'boolean' ? t.you_own : s.you_own) === false;
    }, null, { timeout: 5000 });
    await page.waitForFunction(() => document.getElementById('take-control').textContent === 'Take control');
    const released = await pageState(page);
    console.log(`release: you_own ${youOwn(released)}, owner "${released.teleop.owner}", ` +
      `page shows "${await page.textContent('#teleop-owner')}"`);

    // The teleoperation bar shows every word of its owner text, without an ellipsis.
    await page.waitForFunction(() => document.getElementById('teleop-owner').textContent.startsWith('none'));
    const ownerBox = await page.evaluate(() => {
      const el = document.getElementById('teleop-owner');
      return { text: el.textContent, scroll: el.scrollWidth, client: el.clientWidth };
    });
    if (ownerBox.scroll > ownerBox.client) {
      fail(`the owner "${ownerBox.text}" is cut off: ${ownerBox.scroll} px in ${ownerBox.client} px`);
    }
    console.log(`owner text "${ownerBox.text}": ${ownerBox.scroll} px in ${ownerBox.client} px`);

    await sleep(800);  // no keep-alive after a release
    if (youOwn(await pageState(page))) fail('the page took control again after Release');

    // Another source owns the target: the page names it, and a key gets "busy".
    let sending = true;
    const sender = (async () => {
      while (sending) {
        const r = await postTarget(port, p2);
        if (r.status !== 202) fail(`POST /api/target after the release: ${r.status} ${JSON.stringify(r.body)}`);
        await sleep(100);
      }
    })();
    try {
      await page.waitForFunction(() => document.getElementById('teleop-owner').textContent === 'http/e2e',
        null, { timeout: 3000 });
      await page.keyboard.press('ArrowUp');
      await page.waitForFunction(() => /busy: http\/e2e/.test(document.getElementById('message').textContent),
        null, { timeout: 3000 });
      const busyText = await page.textContent('#message');
      if (youOwn(await pageState(page))) fail('the page owns the target beside http/e2e');
      // A target beyond the workspace (below the floor) is moved into it, and the page says why.
      const clip = await postTarget(port, [p2[0], p2[1], -0.2]);
      if (clip.status !== 202 || !clip.body.clipped) fail(`a target below the floor: ${JSON.stringify(clip.body)}`);
      await page.waitForFunction(() => document.getElementById('teleop-clip').textContent !== '', null, { timeout: 3000 });
      console.log(`other owner: the page shows "${await page.textContent('#teleop-owner')}", a key got ` +
        `"${busyText}"; clipped target: "${await page.textContent('#teleop-clip')}"`);
    } finally {
      sending = false;
      await sender;
    }

    // Reset gives the scenario back its script.
    await page.click('#reset');
    await page.waitForFunction(() => !window.hrisimViewer.lastState.teleop.active, null, { timeout: 10000 });
    await page.waitForFunction(() => document.getElementById('teleop-owner').textContent === 'script');
    console.log('reset: teleop inactive, the page shows "script"');
    if (errors.length) fail(`page errors: ${errors.join('; ')}`);
  } finally {
    await browser.close();
    child.stdin.end();
    child.kill('SIGTERM');
  }
  console.log('PASS');
}

main().catch((e) => {
  console.error(`FAIL: ${e.message}`);
  process.exit(1);
});
