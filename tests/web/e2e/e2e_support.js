// Helpers shared by the browser tests: the test viewer server (viewer_e2e_server), the state, the
// camera's projection and the picture's place on the page.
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

// The viewer's address that `hrisim demo` printed ("viewer: http://...?token=..."), and its token
// as the header of commands sent from the test itself.
function demoViewer(output) {
  const m = output.match(/viewer: (http:\/\/\S+)/);
  if (!m) fail(`the demo printed no viewer address:\n${output}`);
  const token = new URL(m[1]).searchParams.get('token') || '';
  return { url: m[1], headers: token ? { Authorization: `token ${token}` } : {} };
}

const sub = (a, b) => a.map((v, i) => v - b[i]);
const dot = (a, b) => a.reduce((s, v, i) => s + v * b[i], 0);
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a) => a.map((v) => v / Math.hypot(...a));

// Pixel (x right, y down) of a world point for the state's camera (view::Camera) in a W x H picture.
function project(p, camera, W, H) {
  const { target, distance: d, azimuth: az, elevation: el, fov_y: fov } = camera;
  const eye = [target[0] + d * Math.cos(el) * Math.cos(az), target[1] + d * Math.cos(el) * Math.sin(az),
               target[2] + d * Math.sin(el)];
  const forward = unit(sub(target, eye));
  const right = unit(cross(forward, [0, 0, 1]));
  const up = cross(right, forward);
  const rel = sub(p, eye);
  const depth = dot(rel, forward), f = 1 / Math.tan(fov / 2), aspect = W / H;
  const x = (f / aspect) * dot(rel, right) / depth, y = f * dot(rel, up) / depth;
  return [(x + 1) * 0.5 * W, (1 - y) * 0.5 * H];
}

// Page coordinates of a picture pixel (the picture is letterboxed in #overlay).
async function pageOf(page, px, py, W, H) {
  const ob = await page.locator('#overlay').boundingBox();
  const pr = await page.evaluate(() => {
    const o = document.getElementById('overlay').getBoundingClientRect();
    const v = document.getElementById('view');
    const aspect = v.width / v.height;
    let w = o.width, h = o.height;
    if (w / h > aspect) w = h * aspect; else h = w / aspect;
    return { x0: (o.width - w) / 2, y0: (o.height - h) / 2, w, h };
  });
  return [ob.x + pr.x0 + (px / W) * pr.w, ob.y + pr.y0 + (py / H) * pr.h];
}


module.exports = { fail, startServer, state, sleep, project, pageOf, demoViewer };
