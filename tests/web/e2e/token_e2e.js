// The page against a test server with a token (viewer_e2e_server --token), in headless Chromium.
// Without the token the page shows the picture, the state and the plots, its controls are
// disabled and the view-only banner says why; neither the space key, a drag on the picture, a
// command on its socket nor a POST changes the session. Opened with ?token=, the banner is gone
// and Pause pauses the session (the server's state says so), Resume resumes it; reloaded without
// the query the page still drives (the cookie the server set); a wrong token is named on the
// banner. Screenshot token_view_only.png.
'use strict';

const path = require('path');
const { chromium } = require('playwright-core');

const [serverBin, webRoot, outDir, chromiumPath] = process.argv.slice(2);
const support = require('./e2e_support');

const { fail, state, sleep } = support;
const TOKEN = 'e2e-token_0123456789abcdef';
const CONTROLS = ['scenario', 'pause', 'reset', 'take-control', 'push-link', 'fx', 'fy', 'fz', 'duration', 'push'];

// Polls the server's state every 50 ms until `test` holds (5 s: ten times what a command takes
// under load).
async function waitState(port, test, what) {
  let s = await state(port);
  for (let i = 0; i < 100 && !test(s); ++i) {
    await sleep(50);
    s = await state(port);
  }
  if (!test(s)) fail(`${what}: mode ${s.mode}`);
  return s;
}

const disabled = (page) => page.evaluate((ids) => ids.filter((id) => document.getElementById(id).disabled), CONTROLS);

async function openPage(browser, url) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => {
    const v = window.hrisimViewer;
    return v && v.connected && v.framesReceived >= 5 && v.lastState && v.samples.length >= 5;
  }, null, { timeout: 10000 });
  return { context, page, errors };
}

async function main() {
  const { child, port } = await support.startServer(serverBin, webRoot, ['ideal_tracking', '--token', TOKEN]);
  const browser = await chromium.launch({
    executablePath: chromiumPath,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const base = `http://127.0.0.1:${port}/`;
  try {
    // 1. Without the token: everything shows, nothing drives.
    const viewer = await openPage(browser, base);
    let page = viewer.page;
    await page.waitForFunction(() => !document.getElementById('view-only-banner').hidden, null, { timeout: 5000 });
    const banner = await page.textContent('#view-only-banner');
    if (!/view only/i.test(banner) || !/token/.test(banner)) fail(`banner: "${banner}"`);
    const access = await page.evaluate(() => [window.hrisimViewer.canDrive, window.hrisimViewer.viewOnlyReason]);
    if (access[0] !== false || access[1] !== 'no_token') fail(`access without the token: ${access}`);
    const off = await disabled(page);
    if (off.length !== CONTROLS.length) fail(`controls enabled without the token: ${CONTROLS.filter((c) => !off.includes(c))}`);
    const t1 = parseFloat(await page.textContent('#sim-time'));
    await sleep(600);
    const t2 = parseFloat(await page.textContent('#sim-time'));
    if (!(t2 > t1)) fail(`view only: sim time shown did not advance (${t1} -> ${t2})`);
    console.log(`view only: banner "${banner.trim()}", ${off.length} controls disabled, sim time ${t1} -> ${t2} s, ` +
      `${await page.evaluate(() => window.hrisimViewer.framesReceived)} frames`);

    const before = await state(port);
    await page.keyboard.press(' ');  // pause, were the page driving
    const box = await page.locator('#overlay').boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width / 2 + 60, box.y + box.height / 2, { steps: 5 });
    await sleep(300);
    await page.mouse.up();
    // A command on the page's own socket gets an error naming the reason.
    await page.evaluate(() => { window.hrisimViewer.lastResult = null; window.hrisimViewer.ws.send('{"cmd":"pause"}'); });
    await page.waitForFunction(() => {
      const r = window.hrisimViewer.lastResult;
      return r && r.type === 'error' && r.cmd === 'pause';
    }, null, { timeout: 5000 });
    const refused = await page.evaluate(() => window.hrisimViewer.lastResult);
    if (refused.reason !== 'no_token') fail(`socket command without the token: ${JSON.stringify(refused)}`);
    const post = await fetch(`${base}api/command`, { method: 'POST', body: '{"cmd":"pause"}' });
    const postBody = await post.json();
    if (post.status !== 403 || postBody.reason !== 'no_token') fail(`POST without the token: ${post.status} ${JSON.stringify(postBody)}`);
    await sleep(500);
    const after = await state(port);
    if (after.mode !== 'running' || after.push_counters.accepted !== before.push_counters.accepted) {
      fail(`view only changed the session: mode ${after.mode}, pushes ${before.push_counters.accepted} -> ${after.push_counters.accepted}`);
    }
    await page.screenshot({ path: path.join(outDir, 'token_view_only.png') });
    console.log(`view only: space, a drag, a socket command ("${refused.message}") and a POST (403) changed nothing`);
    if (viewer.errors.length) fail(`page errors: ${viewer.errors.join('; ')}`);

    // 2. With the token in the address: Pause and Resume work.
    const driver = await openPage(browser, `${base}?token=${TOKEN}`);
    page = driver.page;
    const drive = async (label) => {
      await page.waitForFunction(() => window.hrisimViewer.canDrive && document.getElementById('view-only-banner').hidden &&
        !document.getElementById('pause').disabled, null, { timeout: 5000 });
      const still = await disabled(page);
      if (still.length) fail(`${label}: controls still disabled: ${still}`);
      await page.click('#pause');
      await waitState(port, (s) => s.mode === 'paused', `${label}: Pause`);
      await page.waitForFunction(() => !document.getElementById('paused-banner').hidden, null, { timeout: 5000 });
      await page.click('#pause');
      await waitState(port, (s) => s.mode === 'running', `${label}: Resume`);
      console.log(`${label}: Pause paused the session, Resume resumed it`);
    };
    await drive('with ?token');

    // 3. Reloaded without the query: the cookie carries the token.
    await page.goto(base);
    await page.waitForFunction(() => window.hrisimViewer && window.hrisimViewer.connected, null, { timeout: 10000 });
    await drive('reloaded without ?token');
    if (driver.errors.length) fail(`page errors: ${driver.errors.join('; ')}`);

    // 4. A wrong token is named.
    const wrong = await openPage(browser, `${base}?token=wrong-token-0000000000`);
    await wrong.page.waitForFunction(() => window.hrisimViewer.viewOnlyReason === 'wrong_token', null, { timeout: 5000 });
    const wrongBanner = await wrong.page.textContent('#view-only-banner');
    if (!/wrong/.test(wrongBanner)) fail(`wrong token banner: "${wrongBanner}"`);
    console.log(`wrong token: "${wrongBanner.trim()}"`);
    console.log('token e2e: passed');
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
