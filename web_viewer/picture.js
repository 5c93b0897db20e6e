// The viewer page's picture: the size the page asks it at, drags that push (the arrow drawn over
// it), camera orbit, pan, zoom and recentring.
import { $, fitCanvas, message, overlay, send, view, viewer } from './common.js';

const ORBIT_RAD_PER_PX = 0.004; // 200 px turn the view by 0.8 rad
const MAX_PICTURE = [1920, 1080];
const MIN_PICTURE = [160, 120];

// ---- the picture's size: what the page shows it at, up to 1920 x 1080 ---------------------
function wantedViewport() {
  const box = $('view-box').getBoundingClientRect();
  const ratio = window.devicePixelRatio || 1;
  let w = box.width * ratio, h = box.height * ratio;
  const down = Math.min(1, MAX_PICTURE[0] / w, MAX_PICTURE[1] / h);
  w *= down; h *= down;
  const up = Math.max(1, MIN_PICTURE[0] / w, MIN_PICTURE[1] / h);
  w = Math.min(MAX_PICTURE[0], Math.round(w * up));
  h = Math.min(MAX_PICTURE[1], Math.round(h * up));
  return [w, h];
}
let viewportTimer = null;
export function requestViewport() {
  if (!viewer.canDrive) return; // the picture's size is the drivers' to set
  if (viewportTimer) clearTimeout(viewportTimer);
  viewportTimer = setTimeout(() => {
    viewportTimer = null;
    const [w, h] = wantedViewport();
    const v = viewer.viewport;
    if (v && Math.abs(v[0] - w) <= 2 && Math.abs(v[1] - h) <= 2) return;
    if (send({ cmd: 'viewport', width: w, height: h })) viewer.viewport = [w, h];
  }, 150);
}

// ---- picture interaction: drags push, right/shift-drag orbits, middle/ctrl-drag pans -------
function pictureRect() {
  // The drawn picture inside the overlay (object-fit: contain leaves bars).
  const rect = overlay.getBoundingClientRect();
  const aspect = view.width / view.height;
  let w = rect.width, h = rect.height;
  if (w / h > aspect) w = h * aspect; else h = w / aspect;
  return { x0: rect.left + (rect.width - w) / 2, y0: rect.top + (rect.height - h) / 2, w, h, rect };
}
function imageCoords(ev) {
  const p = pictureRect();
  return { u: (ev.clientX - p.x0) / p.w, v: (ev.clientY - p.y0) / p.h,
           px: ev.clientX - p.rect.left, py: ev.clientY - p.rect.top };
}

export function drawArrow() {
  const { ctx, w, h } = fitCanvas(overlay);
  ctx.clearRect(0, 0, w, h);
  const d = viewer.drag;
  if (!d || !d.active) return;
  const dx = d.x - d.x0, dy = d.y - d.y0;
  const len = Math.hypot(dx, dy);
  ctx.strokeStyle = '#ff6b6b';
  ctx.fillStyle = '#ff6b6b';
  ctx.lineWidth = 3;
  ctx.beginPath(); ctx.arc(d.x0, d.y0, 5, 0, 2 * Math.PI); ctx.fill();
  if (len < 2) return;
  ctx.beginPath(); ctx.moveTo(d.x0, d.y0); ctx.lineTo(d.x, d.y); ctx.stroke();
  const a = Math.atan2(dy, dx), head = Math.min(14, len / 2);
  ctx.beginPath();
  ctx.moveTo(d.x, d.y);
  ctx.lineTo(d.x - head * Math.cos(a - 0.45), d.y - head * Math.sin(a - 0.45));
  ctx.lineTo(d.x - head * Math.cos(a + 0.45), d.y - head * Math.sin(a + 0.45));
  ctx.closePath();
  ctx.fill();
}

export function startDragTimer(result) {
  const d = viewer.drag;
  if (!d) return;
  d.active = true;
  // A grabbed gizmo handle moves or turns the target (the server took control for this page).
  d.link = result.gizmo ? `the target (${result.gizmo.replace('_', ' ')})` : result.link;
  overlay.classList.add('dragging');
  message(result.gizmo ? `moving ${d.link}` : `dragging ${result.link}`, 'info', 0);
  const renew = () => send({ cmd: 'drag', phase: 'move', u: d.u, v: d.v });
  renew();
  d.timer = setInterval(renew, 100); // each drag push lasts 0.5 s: renew while dragging
  drawArrow();
}

export function endDrag(notify = true) {
  const d = viewer.drag;
  if (!d) return;
  if (d.timer) clearInterval(d.timer);
  viewer.drag = null;
  overlay.classList.remove('dragging');
  if (notify) send({ cmd: 'drag', phase: 'end' });
  if (d.active) message(`released ${d.link}`, 'info', 2);
  drawArrow();
}

let cameraPending = null;
function sendCamera() {
  if (viewer.message.kind === 'error') message(''); // a stale pick error goes with the view
  if (cameraPending) return;
  cameraPending = setTimeout(() => {
    cameraPending = null;
    const { azimuth, elevation, distance, target } = viewer.camera;
    send({ cmd: 'camera', azimuth, elevation, distance, target });
  }, 40);
}

// Double-click: the clicked point of the robot becomes the centre of the view; elsewhere the
// default view comes back.
export function recentre(result) {
  if (!viewer.camera) return;
  if (result.hit) {
    viewer.camera.target = result.point_world;
    message(`view centred on ${result.link}`, 'info', 2);
    sendCamera();
  } else {
    send({ cmd: 'camera', reset: true });
    viewer.camera = null; // the next state brings the default view
    message('default view', 'info', 2);
  }
}

function panBy(dx, dy) {
  const c = viewer.camera;
  if (!c || !c.target) return;
  const fov = (viewer.lastState && viewer.lastState.camera && viewer.lastState.camera.fov_y) || 0.785;
  const metresPerPixel = (2 * c.distance * Math.tan(fov / 2)) / Math.max(1, pictureRect().h);
  const az = c.azimuth, el = c.elevation;
  const right = [-Math.sin(az), Math.cos(az), 0];
  const up = [-Math.sin(el) * Math.cos(az), -Math.sin(el) * Math.sin(az), Math.cos(el)];
  c.target = c.target.map((v, i) => v - metresPerPixel * (dx * right[i] - dy * up[i]));
  sendCamera();
}

overlay.addEventListener('contextmenu', (ev) => ev.preventDefault());
overlay.addEventListener('pointerdown', (ev) => {
  if (!viewer.canDrive) return; // the camera is shared: view-only pages leave it alone
  overlay.setPointerCapture(ev.pointerId);
  const p = imageCoords(ev);
  if (ev.button === 1 || (ev.button === 0 && (ev.ctrlKey || ev.metaKey))) {
    ev.preventDefault();
    viewer.pan = { x: ev.clientX, y: ev.clientY };
    return;
  }
  if (ev.button === 2 || ev.shiftKey) {
    viewer.orbit = { x: ev.clientX, y: ev.clientY };
    return;
  }
  if (ev.button !== 0) return;
  endDrag();
  viewer.drag = { x0: p.px, y0: p.py, x: p.px, y: p.py, u: p.u, v: p.v, active: false, timer: null };
  send({ cmd: 'drag', phase: 'start', u: p.u, v: p.v, aspect: view.width / view.height });
});
overlay.addEventListener('pointermove', (ev) => {
  if (viewer.pan) {
    panBy(ev.clientX - viewer.pan.x, ev.clientY - viewer.pan.y);
    viewer.pan = { x: ev.clientX, y: ev.clientY };
    return;
  }
  if (viewer.orbit) {
    const c = viewer.camera, limits = viewer.cameraLimits;
    if (!c || !limits) return; // no state from the server yet
    c.azimuth -= ORBIT_RAD_PER_PX * (ev.clientX - viewer.orbit.x);
    c.elevation = Math.max(-limits.max_elevation,
      Math.min(limits.max_elevation, c.elevation + ORBIT_RAD_PER_PX * (ev.clientY - viewer.orbit.y)));
    viewer.orbit = { x: ev.clientX, y: ev.clientY };
    sendCamera();
    return;
  }
  const d = viewer.drag;
  if (!d) return;
  const p = imageCoords(ev);
  d.x = p.px; d.y = p.py; d.u = p.u; d.v = p.v;
  drawArrow();
});
const release = () => {
  viewer.orbit = null;
  viewer.pan = null;
  endDrag();
};
overlay.addEventListener('pointerup', release);
overlay.addEventListener('pointercancel', release);
overlay.addEventListener('dblclick', (ev) => {
  if (!viewer.canDrive) return;
  const p = imageCoords(ev);
  send({ cmd: 'pick', u: p.u, v: p.v });
});
overlay.addEventListener('auxclick', (ev) => ev.preventDefault());
overlay.addEventListener('wheel', (ev) => {
  if (!viewer.canDrive) return;
  ev.preventDefault();
  const c = viewer.camera, limits = viewer.cameraLimits;
  if (!c || !limits) return;
  c.distance = Math.max(limits.min_distance,
    Math.min(limits.max_distance, c.distance * Math.exp(0.001 * ev.deltaY)));
  sendCamera();
}, { passive: false });
