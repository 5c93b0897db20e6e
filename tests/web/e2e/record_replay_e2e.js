// A live demo recorded and replayed: `hrisim demo case1 --record` on the Bullet plant with the
// real renderer, a mouse drag on the elbow in headless Chromium, DDS pushes from `hrisim push`, a
// 50 Hz DDS twist stream from a teleoperation client that is then killed, a pause and a resume
// from the page's socket, and a reset. The bag is decoded by code hrisim did not write (sql.js for
// rosbag2's tables, @foxglove/rosmsg and @foxglove/rosmsg2-serialization for the payloads, driven
// by the message definitions stored in the bag). `hrisim replay` reruns it bit-identically (the
// recording's trajectory hash), writes a scenario of the first recorded session that `hrisim run`
// reproduces with the same hash and whose expect block passes, and refuses an existing output
// folder without --force. Prints the bag's size per minute.
// Arguments: HRISIM WEB_ROOT(unused) OUT_DIR CHROMIUM TELEOP_CLIENT.
'use strict';

const fs = require('fs');
const path = require('path');
const { spawn, spawnSync } = require('child_process');
const { chromium } = require('playwright-core');
const initSqlJs = require('sql.js');
const { parse } = require('@foxglove/rosmsg');
const { MessageReader } = require('@foxglove/rosmsg2-serialization');
const { fail, state, sleep, project, pageOf, demoViewer } = require('./e2e_support');

const [hrisim, , outDir, chromiumPath, teleopClient] = process.argv.slice(2);
const port = 21000 + (process.pid % 1000);
const domain = '95';
const bagDir = path.join(outDir, 'record_replay_bag');
const replayDir = path.join(outDir, 'record_replay_out');
const scenarioFile = path.join(outDir, 'record_replay_scenario.yaml');

let viewer = null; // the demo's address with its token, and the token as a header

async function command(body) {
  const r = await fetch(`http://127.0.0.1:${port}/api/command`,
                        { method: 'POST', body: JSON.stringify(body), headers: viewer.headers });
  const j = await r.json();
  if (!r.ok || j.ok === false) fail(`${JSON.stringify(body)}: ${r.status} ${JSON.stringify(j)}`);
  return j;
}

function hrisimSync(args) {
  const r = spawnSync(hrisim, args, { encoding: 'utf8' });
  console.log(`$ hrisim ${args.join(' ')}\n${(r.stdout + r.stderr).trim()}`);
  return r;
}

// Every message of the bag, decoded through the definitions the bag stores.
async function decodeBag() {
  const SQL = await initSqlJs();
  const dbFile = fs.readdirSync(bagDir).find((f) => f.endsWith('.db3'));
  const db = new SQL.Database(fs.readFileSync(path.join(bagDir, dbFile)));
  const readers = {};
  for (const [type, encoding, text] of
       db.exec('SELECT topic_type, encoding, encoded_message_definition FROM message_definitions')[0].values) {
    if (encoding !== 'ros2msg') fail(`${type}: definition encoding ${encoding}`);
    readers[type] = new MessageReader(parse(text, { ros2: true }));
  }
  const topics = {};
  for (const [id, name, type, format] of db.exec('SELECT id, name, type, serialization_format FROM topics')[0].values) {
    if (format !== 'cdr') fail(`${name}: serialization ${format}`);
    if (!readers[type]) fail(`${name}: no definition of ${type} in the bag`);
    topics[id] = { name, type };
  }
  const byTopic = {};
  for (const [topicId, timestamp, data] of db.exec('SELECT topic_id, timestamp, data FROM messages ORDER BY id')[0].values) {
    const t = topics[topicId];
    (byTopic[t.name] = byTopic[t.name] || []).push({ timestamp, message: readers[t.type].readMessage(data) });
  }
  return { byTopic, bytes: fs.statSync(path.join(bagDir, dbFile)).size };
}

(async () => {
  let browser, demo, teleop;
  try {
    fs.rmSync(bagDir, { recursive: true, force: true });
    fs.rmSync(replayDir, { recursive: true, force: true });
    fs.rmSync(scenarioFile, { force: true });
    const spawned = Date.now();  // before the recording's start
    demo = spawn(hrisim, ['demo', 'case1', '--port', String(port), '--domain', domain, '--msaa', '1',
                          '--record', bagDir], { stdio: ['ignore', 'pipe', 'inherit'] });
    let output = '';
    demo.stdout.on('data', (d) => { output += d.toString(); });
    for (let i = 0; i < 150 && !/Ctrl-C stops it/.test(output); ++i) await sleep(100);
    if (!/renderer: EGL headless/.test(output)) {
      console.log(`skip: the demo has no renderer:\n${output}`);
      process.exitCode = 77;
      return;
    }
    viewer = demoViewer(output);
    const started = Date.now();
    browser = await chromium.launch({
      executablePath: chromiumPath,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
             '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });
    const page = await browser.newPage({ viewport: { width: 960, height: 540 } });
    await page.goto(viewer.url);
    await page.waitForFunction(() => {
      const v = window.hrisimViewer;
      return v && v.lastFrame && v.framesReceived > 3 && v.viewport &&
        v.lastFrame.width === v.viewport[0];
    }, null, { timeout: 30000 });
    const W = await page.evaluate(() => window.hrisimViewer.lastFrame.width);
    const H = await page.evaluate(() => window.hrisimViewer.lastFrame.height);
    if ((await state(port)).recording !== `recording ${bagDir}`) fail(`state.recording: ${(await state(port)).recording}`);

    // 1. A page drag on the elbow.
    const before = await state(port);
    const [px, py] = project(before.link_positions[3], before.camera, W, H);
    const [sx, sy] = await pageOf(page, px, py, W, H);
    await page.mouse.move(sx, sy);
    await page.mouse.down();
    for (let k = 1; k <= 10; ++k) {
      await page.mouse.move(sx, sy - 4 * k);
      await sleep(100);
    }
    await page.mouse.up();
    await sleep(500);
    const dragged = (await state(port)).push_counters.accepted - before.push_counters.accepted;
    if (dragged < 1) fail('the drag pushed nothing');

    // 2. DDS pushes.
    for (const [link, force] of [['link_6', ['0', '0', '10']], ['link_3', ['0', '-8', '0']]]) {
      const r = hrisimSync(['push', '--link', link, '--force', ...force, '--duration', '0.4', '--domain', domain]);
      if (r.status !== 0) fail(`hrisim push exited ${r.status}`);
    }

    // 3. A DDS twist stream at 50 Hz (x at 30 mm/s), until the session has taken 25 of its twists
    // (half a second at 50 Hz; waited for up to 10 s), then its client killed.
    const acceptedBefore = (await state(port)).teleop.accepted;
    teleop = spawn(teleopClient, [domain, '0.03', '0', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
    let teleopOut = '';
    teleop.stdout.on('data', (d) => { teleopOut += d.toString(); });
    for (let i = 0; i < 100 && !/owner/.test(teleopOut); ++i) await sleep(100);
    if (!/owner/.test(teleopOut)) fail(`the teleoperation client never owned the target: ${teleopOut}`);
    let acceptedAt = acceptedBefore;
    const streaming = Date.now();
    while (acceptedAt - acceptedBefore < 25 && Date.now() - streaming < 10000) {
      await sleep(20);
      acceptedAt = (await state(port)).teleop.accepted;
    }
    const twistsTaken = acceptedAt - acceptedBefore;
    if (twistsTaken < 25) fail(`the session took ${twistsTaken} twists of the stream in 10 s`);
    teleop.kill('SIGKILL');
    teleop = null;
    for (let i = 0; i < 30 && (await state(port)).teleop.owner; ++i) await sleep(100);

    // 4. Pause and resume from the page's socket, then a reset and one more push.
    await page.evaluate(() => window.hrisimViewer.ws.send(JSON.stringify({ cmd: 'pause' })));
    await sleep(300);
    await page.evaluate(() => window.hrisimViewer.ws.send(JSON.stringify({ cmd: 'resume' })));
    await sleep(300);
    await command({ cmd: 'reset' });
    await sleep(800);
    if (hrisimSync(['push', '--link', 'link_4', '--force', '0', '6', '0', '--duration', '0.3',
                    '--domain', domain]).status !== 0) fail('hrisim push after the reset');
    await sleep(500);
    const last = await state(port);
    await browser.close();
    browser = null;
    demo.kill('SIGINT');
    const code = await new Promise((r) => demo.on('exit', r));
    demo = null;
    const seconds = (Date.now() - started) / 1000;  // within the recording
    const recorded = (Date.now() - spawned) / 1000;  // the recording and more
    if (code !== 0) fail(`hrisim demo exited ${code}:\n${output}`);
    if (last.reflex) fail(`a reflex stopped the arm: ${JSON.stringify(last.reflex)}`);

    // The bag, decoded by the outside reader through its own definitions.
    const { byTopic, bytes } = await decodeBag();
    const counts = Object.fromEntries(Object.entries(byTopic).map(([k, v]) => [k, v.length]));
    const kinds = {};
    for (const { message } of byTopic['/hrisim/inputs']) kinds[message.kind] = (kinds[message.kind] || 0) + 1;
    console.log(`bag: ${JSON.stringify(counts)}; inputs ${JSON.stringify(kinds)}; ${bytes} bytes in ` +
                `${seconds.toFixed(1)} s: ${(bytes / seconds * 600 / 1e6).toFixed(1)} MB per 10 minutes`);
    for (const kind of ['push', 'end_client', 'twist', 'teleop_stop', 'pause', 'resume', 'swap', 'end']) {
      if (!kinds[kind]) fail(`no ${kind} input recorded`);
    }
    if (kinds.push < dragged + 3) fail(`${kinds.push} pushes recorded, ${dragged} dragged + 3 from DDS`);
    // Every twist the session took is recorded (the state counted them while the stream ran).
    if (kinds.twist < twistsTaken) fail(`${kinds.twist} twists recorded, ${twistsTaken} taken by the session`);
    // The status (20 Hz) and the joint states (100 Hz of wall time) are recorded all along: more
    // than a tenth of their rate over the time the test saw the recording run (a loaded machine's
    // late timers cannot fail that, a stream that is not recorded does), and no more than their
    // rate allows over the time from before the recording's start to after its end.
    const status = byTopic['/hrisim/status'];
    const joints = counts['/hrisim/joint_states'];
    console.log(`recorded over ${seconds.toFixed(1)} to ${recorded.toFixed(1)} s: ${status.length} status ` +
                `messages (${(status.length / seconds).toFixed(1)} a second), ${joints} joint states ` +
                `(${(joints / seconds).toFixed(1)} a second), ${kinds.twist} twists of ${twistsTaken} taken`);
    if (!(status.length > 2 * seconds)) fail(`${status.length} status messages in ${seconds} s at 20 Hz`);
    if (!(status.length <= 20 * recorded + 10)) fail(`${status.length} status messages in ${recorded} s at 20 Hz`);
    if (!status.some((s) => s.message.teleop_live)) fail('no status shows the teleoperation');
    if (!(joints > 10 * seconds)) fail(`${joints} joint states in ${seconds} s at 100 Hz`);
    if (!(joints <= 100 * recorded + 20)) fail(`${joints} joint states in ${recorded} s at 100 Hz`);
    const end = byTopic['/hrisim/inputs'].at(-1).message;
    if (end.kind !== 'end') fail(`the last input is ${end.kind}`);

    // Replay: bit-identical, with the outputs of hrisim run, and a scenario of the first session.
    let r = hrisimSync(['replay', bagDir, '--out', replayDir, '--no-figures', '--to-scenario', scenarioFile]);
    if (r.status !== 0 || !/identical to the recording/.test(r.stdout)) fail(`hrisim replay exited ${r.status}`);
    const replay = JSON.parse(fs.readFileSync(path.join(replayDir, 'replay.json'), 'utf8'));
    if (replay.trajectory_hash !== end.trajectory_hash || !replay.identical || replay.segments !== 2) {
      fail(`replay.json ${JSON.stringify(replay)} against the recorded hash ${end.trajectory_hash}`);
    }
    const first = JSON.parse(fs.readFileSync(path.join(replayDir, '1-case1', 'summary.json'), 'utf8'));
    for (const f of ['log.csv', 'summary.json']) {
      if (!fs.existsSync(path.join(replayDir, '2-case1', f))) fail(`no ${f} for the second session`);
    }
    const runDir = path.join(outDir, 'record_replay_run');
    fs.rmSync(runDir, { recursive: true, force: true });
    r = hrisimSync(['run', scenarioFile, '--out', runDir, '--no-figures']);
    if (r.status !== 0) fail(`hrisim run of the written scenario exited ${r.status}`);
    const run = JSON.parse(fs.readFileSync(path.join(runDir, 'summary.json'), 'utf8'));
    console.log(`replay: ${replay.ticks} ticks in ${replay.segments} sessions in ${replay.wall_time_s.toFixed(2)} s, ` +
                `trajectory_hash ${replay.trajectory_hash} = recorded ${end.trajectory_hash}; the first session's ` +
                `scenario run: hash ${run.trajectory_hash}, replayed ${first.trajectory_hash}, ${run.control_ticks} ticks`);
    if (run.trajectory_hash !== first.trajectory_hash) fail('the written scenario does not reproduce the session');
    r = hrisimSync(['replay', bagDir, '--out', replayDir]);
    if (r.status !== 2 || !/exists already/.test(r.stderr)) fail(`an existing --out: exit ${r.status}`);
    // A video of the replay: a frame every 0.1 s of the recorded sim time, both sessions.
    const video = path.join(outDir, 'record_replay.mp4');
    r = hrisimSync(['replay', bagDir, '--out', `${replayDir}_video`, '--force', '--no-figures', '--video', video,
                    '--force', '--fps', '10', '--size', '320x180']);
    const frames = Number((/video: (\d+) frames/.exec(r.stdout) || [])[1]);
    const expected = Math.round(replay.ticks * 0.002 * 10);
    if (r.status !== 0 || frames !== expected || !(fs.statSync(video).size > 1000)) {
      fail(`the replay's video: exit ${r.status}, ${frames} frames for ${expected}`);
    }
    console.log('record and replay e2e: passed');
  } finally {
    if (teleop) teleop.kill('SIGKILL');
    if (browser) await browser.close();
    if (demo) demo.kill('SIGTERM');
  }
})().catch((e) => { console.error(e); process.exit(1); });
