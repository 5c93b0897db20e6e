// A ROS 2 bag written by `hrisim run --record`, read by code hrisim did not write: sql.js (SQLite
// compiled to WebAssembly) for rosbag2's tables and @foxglove/cdr for the payloads. Every message
// decodes, the topics carry their ROS 2 names and types, the joint states equal log.csv of the
// same run (to the log's 9 significant digits), the session message holds the version and the
// scenario, metadata.yaml counts the messages, and an existing folder is refused without --force.
// Then `hrisim demo --record` for about 3 s: joint states and the tool wrench at 100 Hz of wall
// time, all decoded. Both bags are also opened with Foxglove's own reader of rosbag2 SQLite files
// (@foxglove/rosbag2-web): it lists the topics with their types and counts, and decodes every
// message of the standard types (it knows its built-in ROS 2 definitions only, so hrisim's own
// types, whose definitions the bag stores, are decoded in record_replay_e2e.js instead).
// Arguments as run_e2e.sh passes them: HRISIM WEB_ROOT OUT_DIR CHROMIUM (the last two unused here
// but the output folder).
'use strict';

const fs = require('fs');
const path = require('path');
const { spawn, spawnSync } = require('child_process');
const initSqlJs = require('sql.js');
const { CdrReader } = require('@foxglove/cdr');
const { Rosbag2 } = require('@foxglove/rosbag2');
const { SqliteSqljs } = require('@foxglove/rosbag2-web');

const [hrisim, , outDir] = process.argv.slice(2);

function fail(message) {
  throw new Error(message);
}

function run(args) {
  return spawnSync(hrisim, args, { encoding: 'utf8' });
}

// The bag through Foxglove's reader: its topics and counts, and every message of the standard types
// decoded.
async function checkFoxglove(dbPath, expectedCounts) {
  const bag = new Rosbag2([new SqliteSqljs(new Uint8Array(fs.readFileSync(dbPath)))]);
  await bag.open();
  const counts = Object.fromEntries(await bag.messageCounts());
  const types = Object.fromEntries((await bag.readTopics()).map((t) => [t.name, t.type]));
  for (const [topic, n] of Object.entries(expectedCounts)) {
    if (counts[topic] !== n) fail(`Foxglove counts ${counts[topic]} ${topic} messages, not ${n}`);
  }
  const standard = Object.keys(types).filter((t) => !types[t].startsWith('hrisim_msgs/'));
  const decoded = {};
  for await (const m of bag.readMessages({ topics: standard })) {
    if (m.value === undefined || m.value === null) fail(`Foxglove decoded nothing on ${m.topic.name}`);
    decoded[m.topic.name] = (decoded[m.topic.name] || 0) + 1;
  }
  for (const topic of standard) {
    if (decoded[topic] !== counts[topic]) fail(`Foxglove decoded ${decoded[topic]} of ${counts[topic]} on ${topic}`);
  }
  await bag.close();
  console.log(`Foxglove's rosbag2 reader: ${JSON.stringify(types)}; decoded ${JSON.stringify(decoded)}`);
}

// `hrisim demo --record` for about 3 s of wall time, stopped with SIGTERM.
async function checkDemo(SQL, bagDir) {
  const port = String(20000 + Math.floor(Math.random() * 20000));
  const demo = spawn(hrisim, ['demo', 'ideal_tracking', '--no-render', '--port', port, '--domain', '96',
                              '--record', bagDir, '--force'], { stdio: ['ignore', 'pipe', 'inherit'] });
  let output = '';
  demo.stdout.on('data', (d) => { output += d.toString(); });
  for (let i = 0; i < 100 && !/Ctrl-C stops it/.test(output); ++i) await new Promise((r) => setTimeout(r, 100));
  if (!/recording: a ROS 2 bag in/.test(output)) fail(`the demo does not say it records:\n${output}`);
  const started = Date.now();
  await new Promise((r) => setTimeout(r, 3000));
  demo.kill('SIGTERM');
  const code = await new Promise((r) => demo.on('exit', r));
  const seconds = (Date.now() - started) / 1000;
  if (code !== 0) fail(`hrisim demo --record exited ${code}:\n${output}`);
  const dbFile = fs.readdirSync(bagDir).find((f) => f.endsWith('.db3'));
  const db = new SQL.Database(fs.readFileSync(path.join(bagDir, dbFile)));
  const topics = {};
  for (const row of db.exec('SELECT id, name, type FROM topics')[0].values) topics[row[0]] = row[1];
  const counts = {};
  let largestForce = 0;
  for (const [topicId, , data] of db.exec('SELECT topic_id, timestamp, data FROM messages')[0].values) {
    const reader = new CdrReader(data);
    const name = topics[topicId];
    counts[name] = (counts[name] || 0) + 1;
    if (name === '/hrisim/joint_states') {
      reader.int32(); reader.uint32(); reader.string();
      reader.stringArray(reader.sequenceLength());
      for (let k = 0; k < 3; ++k) {
        const v = reader.float64Array(reader.sequenceLength());
        if (v.length !== 7 || !v.every(Number.isFinite)) fail('a joint state with bad values');
      }
    } else if (name === '/hrisim/tool_wrench') {
      reader.int32(); reader.uint32();
      if (reader.string() !== 'world') fail('the tool wrench is not in the world frame');
      const w = [0, 1, 2, 3, 4, 5].map(() => reader.float64());
      if (!w.every(Number.isFinite)) fail('a tool wrench with bad values');
      largestForce = Math.max(largestForce, Math.hypot(w[0], w[1], w[2]));
    } else if (name === '/hrisim/session') {
      reader.string();
    } else {
      continue;  // status and inputs: decoded through their definitions in record_replay_e2e.js
    }
    if (!reader.isAtEnd()) fail(`a ${name} message has bytes left`);
  }
  const joint = counts['/hrisim/joint_states'] || 0;
  console.log(`demo bag: ${JSON.stringify(counts)} in about ${seconds.toFixed(1)} s ` +
    `(${(joint / seconds).toFixed(1)} joint states/s); largest tool force ${largestForce.toFixed(3)} N`);
  // 100 Hz of wall time from the start of the demo (before "Ctrl-C stops it") to its stop.
  if (!(joint > 80 * seconds && joint < 130 * (seconds + 1))) fail(`${joint} joint states in ${seconds} s`);
  if (counts['/hrisim/tool_wrench'] !== joint) fail('not one tool wrench per joint state');
  if (counts['/hrisim/session'] !== 1) fail('no session message');
  if (!(counts['/hrisim/status'] > 0) || !(counts['/hrisim/inputs'] > 0)) fail('no status or inputs');
  await checkFoxglove(path.join(bagDir, dbFile), counts);
}

(async () => {
  const runDir = path.join(outDir, 'bag_run');
  const bagDir = path.join(outDir, 'bag_run_bag');
  let r = run(['run', 'ideal_tracking', '--out', runDir, '--no-figures', '--record', bagDir, '--force']);
  if (r.status !== 0) fail(`hrisim run --record exited ${r.status}: ${r.stderr}`);
  r = run(['run', 'ideal_tracking', '--out', runDir, '--no-figures', '--record', bagDir]);
  if (r.status !== 2 || !/exists already/.test(r.stderr)) {
    fail(`an existing bag folder without --force: exit ${r.status}, "${r.stderr.trim()}"`);
  }

  const SQL = await initSqlJs();
  const files = fs.readdirSync(bagDir);
  const dbFile = files.find((f) => f.endsWith('.db3'));
  if (!dbFile || !files.includes('metadata.yaml')) fail(`bag folder holds ${files}`);
  const db = new SQL.Database(fs.readFileSync(path.join(bagDir, dbFile)));
  const topics = {};
  for (const row of db.exec('SELECT id, name, type, serialization_format FROM topics')[0].values) {
    topics[row[0]] = { name: row[1], type: row[2], format: row[3] };
  }
  const names = Object.values(topics).map((t) => `${t.name} ${t.type} ${t.format}`).sort();
  const expected = ['/hrisim/inputs hrisim_msgs/msg/SessionInput cdr',
                    '/hrisim/joint_states sensor_msgs/msg/JointState cdr', '/hrisim/session std_msgs/msg/String cdr'];
  if (JSON.stringify(names) !== JSON.stringify(expected)) fail(`topics ${JSON.stringify(names)}`);
  // The storage schema rosbag2 of Iron and Jazzy reads definitions from (docs/ROS2.md): the schema
  // table's row, and the run's end played last (ORDER BY timestamp, id), at its last tick.
  const schema = db.exec('SELECT schema_version FROM schema')[0].values;
  if (schema.length !== 1 || schema[0][0] !== 4) fail(`schema table ${JSON.stringify(schema)}`);
  const last = db.exec('SELECT topic_id, timestamp FROM messages ORDER BY timestamp DESC, id DESC LIMIT 1')[0].values[0];
  if (topics[last[0]].name !== '/hrisim/inputs' || last[1] !== 14000000000) {
    fail(`the last message in play order is ${topics[last[0]].name} at ${last[1]} ns`);
  }

  // The log: t and q1..q7, dq1..dq7, tau1..tau7 by time.
  const lines = fs.readFileSync(path.join(runDir, 'log.csv'), 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  const column = (name) => header.indexOf(name);
  const log = new Map();
  for (const line of lines.slice(1)) {
    const v = line.split(',').map(Number);
    log.set(Math.round(v[0] * 1000), v);  // ms
  }

  const rows = db.exec('SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp')[0].values;
  let jointStates = 0, compared = 0, worst = 0, session = null;
  for (const [topicId, timestamp, data] of rows) {
    const reader = new CdrReader(data);
    const topic = topics[topicId].name;
    if (topic === '/hrisim/session') {
      session = reader.string();
      continue;
    }
    if (topic === '/hrisim/inputs') continue;  // the run's end (record_replay_e2e.js decodes inputs)
    const sec = reader.int32(), nanosec = reader.uint32();
    reader.string();  // frame_id
    const jointNames = reader.stringArray(reader.sequenceLength());
    const position = reader.float64Array(reader.sequenceLength());
    const velocity = reader.float64Array(reader.sequenceLength());
    const effort = reader.float64Array(reader.sequenceLength());
    if (!reader.isAtEnd()) fail(`a joint state at ${timestamp} has bytes left`);
    if (BigInt(sec) * 1000000000n + BigInt(nanosec) !== BigInt(timestamp)) {
      fail(`header.stamp ${sec}.${nanosec} against the bag's timestamp ${timestamp}`);
    }
    if (jointNames.join(',') !== 'joint_1,joint_2,joint_3,joint_4,joint_5,joint_6,joint_7') {
      fail(`joint names ${jointNames}`);
    }
    ++jointStates;
    const row = log.get(Math.round(Number(timestamp) / 1e6));
    if (!row) fail(`no log row at ${timestamp} ns`);
    for (let i = 0; i < 7; ++i) {
      for (const [values, name] of [[position, 'q'], [velocity, 'dq'], [effort, 'tau']]) {
        const logged = row[column(`${name}${i + 1}`)];
        const error = Math.abs(values[i] - logged);
        worst = Math.max(worst, error / (1e-12 + Math.abs(logged)));
        if (error > 1e-20 + 1e-8 * Math.abs(logged)) {  // %.9g rounds within 5e-9
          fail(`${name}${i + 1} at ${timestamp} ns: bag ${values[i]}, log ${logged}`);
        }
        ++compared;
      }
    }
  }
  if (!session || !/^hrisim \d+\.\d+\.\d+\n/.test(session) || !/name: ideal_tracking/.test(session)) {
    fail(`the session message is ${JSON.stringify(session && session.slice(0, 80))}`);
  }
  const meta = fs.readFileSync(path.join(bagDir, 'metadata.yaml'), 'utf8');
  if (!/^  version: 6$/m.test(meta) || !/^  custom_data:$/m.test(meta)) fail('metadata.yaml is not version 6 with custom_data');
  const count = Number((meta.match(/^  message_count: (\d+)$/m) || [])[1]);
  if (count !== rows.length) fail(`metadata.yaml counts ${count} messages, the database holds ${rows.length}`);
  // 14 s at 100 Hz, from t = 0: 1401 joint states.
  if (jointStates !== 1401) fail(`${jointStates} joint states for 14 s at 100 Hz`);
  console.log(`bag: ${rows.length} messages (${jointStates} joint states, the session) decoded with ` +
    `sql.js and @foxglove/cdr; ${compared} joint values equal log.csv within its 9 digits ` +
    `(largest relative difference ${worst.toExponential(2)}); metadata.yaml counts ${count}; ` +
    `an existing folder without --force is refused (exit 2)`);
  await SqliteSqljs.Initialize({ wasmBinary: fs.readFileSync(require.resolve('@foxglove/sql.js/dist/sql-wasm.wasm')) });
  await checkFoxglove(path.join(bagDir, dbFile), { '/hrisim/joint_states': 1401, '/hrisim/session': 1 });
  await checkDemo(SQL, path.join(outDir, 'bag_demo'));
  console.log('bag reader: passed');
})().catch((e) => { console.error(e); process.exit(1); });
