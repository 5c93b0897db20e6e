// Helpers shared by the browser tests against the test viewer server (viewer_e2e_server).
'use strict';

const { spawn } = require('child_process');

function fail(message) {
  throw new Error(message);
}

// Starts SERVER WEB_ROOT 0 [EXTRA...] and resolves with the child and the port it printed.
function startServer(serverBin, webRoot, extra = []) {
  return new Promise((resolve, reject) => {
    const child = spawn(serverBin, [webRoot, '0', ...extra], { stdio: ['pipe', 'pipe', 'inherit'] });
    let buffer = '';
    const timer = setTimeout(() => reject(new Error('server did not start')), 15000);
    child.stdout.on('data', (data) => {
      buffer += data.toString();
      const m = buffer.match(/PORT (\d+)/);
      if (m) {
        clearTimeout(timer);
        resolve({ child, port: Number(m[1]) });
      }
    });
    child.on('exit', (code) => reject(new Error(`server exited with ${code}`)));
  });
}

// GET /api/state as JSON.
async function state(port) {
  const r = await fetch(`http://127.0.0.1:${port}/api/state`);
  if (!r.ok) fail(`/api/state gave ${r.status}`);
  return r.json();
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

module.exports = { fail, startServer, state, sleep };
