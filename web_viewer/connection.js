// The viewer page's connection: its token's access (view-only or driving), commands over the
// WebSocket (else POST /api/command), the socket's messages (state, results, errors, binary
// frames), and the fallbacks (MJPEG, polling /api/state) while the socket is down.
import { $, authHeaders, fallback, message, send, setText, TOKEN, view, viewCtx, viewer } from './common.js';
import { onState, showFrameInfo } from './status.js';
import { loadHistory } from './plots.js';
import { endDrag, recentre, requestViewport, startDragTimer } from './picture.js';
import { TELEOP_COMMANDS, teleopDisconnected, teleopRefused, teleopResult } from './teleop.js';

const VIEW_ONLY_TEXT = {
  no_token: 'View only: open the URL that hrisim demo printed (with its ?token=) to drive.',
  wrong_token: 'View only: the token in this address is wrong; open the URL that hrisim demo printed to drive.',
  rate_limited: 'View only: too many wrong tokens from this address; wait a minute, then open the URL that hrisim demo printed.',
};
// The page's controls that change the session (disabled while view-only).
const DRIVE_CONTROLS = ['scenario', 'pause', 'reset', 'reflex-reset', 'paused-resume', 'take-control',
                        'push-link', 'fx', 'fy', 'fz', 'duration', 'push'];

// Whether this page may drive: the server says so in the WebSocket's hello, /api/auth and any
// refusal; view-only disables the controls, the picture's drags and the keys, and shows why.
export function setAccess(canDrive, reason = '') {
  viewer.canDrive = canDrive;
  viewer.viewOnlyReason = canDrive ? '' : reason || 'no_token';
  document.body.classList.toggle('view-only', !canDrive);
  $('view-only-banner').hidden = canDrive;
  if (!canDrive) {
    setText('view-only-text', VIEW_ONLY_TEXT[viewer.viewOnlyReason] || VIEW_ONLY_TEXT.no_token);
    endDrag(false);
    teleopDisconnected();
  }
  // Pause and Take control follow the state as well (a reflex disables them).
  for (const id of DRIVE_CONTROLS) $(id).disabled = !canDrive || id === 'pause' || id === 'take-control';
  if (canDrive) {
    if (viewer.lastState) onState(viewer.lastState);
    requestViewport();
  }
}
export async function loadAccess() {
  try {
    const r = await fetch('/api/auth', { cache: 'no-store', headers: authHeaders() });
    const j = await r.json();
    if (r.status === 429) setAccess(false, 'rate_limited');
    else if (r.ok && typeof j.can_drive === 'boolean') setAccess(j.can_drive, j.reason);
  } catch (e) { /* an older server: it takes every command */ }
}
export const VIEW_ONLY_REASONS = new Set(['no_token', 'wrong_token', 'rate_limited']);

export async function command(obj) {
  if (!viewer.canDrive) return;
  if (send(obj)) return;
  try {
    const r = await fetch('/api/command', { method: 'POST', body: JSON.stringify(obj), headers: authHeaders() });
    const j = await r.json();
    if (VIEW_ONLY_REASONS.has(j.reason)) setAccess(false, j.reason);
    else if (!r.ok) message(j.error || 'command failed', 'error');
    else onResult({ ...j, type: 'result' });
  } catch (e) {
    message('server unreachable', 'error');
  }
}

// ---- WebSocket ----------------------------------------------------------------------------
export function connect() {
  const query = TOKEN ? `?token=${encodeURIComponent(TOKEN)}` : '';
  const ws = new WebSocket(`ws://${location.host}/ws${query}`);
  ws.binaryType = 'arraybuffer';
  viewer.ws = ws;
  ws.onopen = () => {
    viewer.connected = true;
    setBadge(true);
    viewer.viewport = null;
    viewer.sampleSequence = 0;  // a restarted server counts its snapshots from 1 again
    requestViewport();
    loadHistory();
  };
  ws.onclose = () => {
    viewer.connected = false;
    setBadge(false);
    endDrag(false);
    teleopDisconnected();
    setTimeout(connect, 1000);
  };
  ws.onmessage = (ev) => {
    if (typeof ev.data === 'string') onText(ev.data);
    else onFrame(ev.data);
  };
}

function setBadge(on) {
  const b = $('connection');
  b.textContent = on ? 'live' : 'reconnecting';
  b.className = 'badge ' + (on ? 'on' : 'off');
}

// Binary frame: "HRF1", uint32 header size, float64 sim time, float64 capture time,
// uint64 sequence (little-endian), then the JPEG.
function onFrame(buffer) {
  if (buffer.byteLength < 32) return;
  const dv = new DataView(buffer);
  const magic = String.fromCharCode(dv.getUint8(0), dv.getUint8(1), dv.getUint8(2), dv.getUint8(3));
  if (magic !== 'HRF1') return;
  const headerSize = dv.getUint32(4, true);
  const frame = {
    simTime: dv.getFloat64(8, true),
    captureTime: dv.getFloat64(16, true),
    sequence: Number(dv.getBigUint64(24, true)),
  };
  // Frame age at arrival (capture to receipt, same host clock), kept for the status and tests.
  viewer.frameAges.push(Date.now() / 1000 - frame.captureTime);
  if (viewer.frameAges.length > 2000) viewer.frameAges.shift();
  const blob = new Blob([buffer.slice(headerSize)], { type: 'image/jpeg' });
  createImageBitmap(blob).then((bitmap) => {
    if (view.width !== bitmap.width || view.height !== bitmap.height) {
      view.width = bitmap.width;
      view.height = bitmap.height;
    }
    viewCtx.drawImage(bitmap, 0, 0);
    frame.width = bitmap.width;
    frame.height = bitmap.height;
    bitmap.close();
    viewer.framesReceived += 1;
    viewer.lastFrame = frame;
    const now = performance.now();
    viewer.frameTimes.push(now);
    viewer.drawLog.push([now, frame.captureTime]);
    if (viewer.drawLog.length > 3000) viewer.drawLog.shift();
    while (viewer.frameTimes.length && now - viewer.frameTimes[0] > 1000) viewer.frameTimes.shift();
    fallback.hidden = true;
    view.hidden = false;
  }).catch(() => {});
}

function onText(text) {
  let m;
  try {
    m = JSON.parse(text);
  } catch (e) {
    return;
  }
  if (m.type === 'state') onState(m);
  else if (m.type === 'hello') {
    if (typeof m.can_drive === 'boolean') setAccess(m.can_drive, m.reason);
  } else if (m.type === 'error' && VIEW_ONLY_REASONS.has(m.reason)) {
    viewer.lastResult = m;
    setAccess(false, m.reason);
  } else if (m.type === 'error') {
    viewer.lastResult = m;
    message(`${m.cmd ? m.cmd + ': ' : ''}${m.message}`, 'error');
    if (m.cmd === 'drag' && viewer.drag) endDrag(false);
    if (TELEOP_COMMANDS.has(m.cmd)) teleopRefused(m);
  } else if (m.type === 'result') onResult(m);
}

export function onResult(m) {
  viewer.lastResult = m;
  if (m.cmd === 'push') {
    const clamped = m.force_clamped ? ' (force clamped to the limit)' : '';
    if (m.acts_on_resume) message(`push ${m.id} accepted${clamped}; it acts when you resume`, 'warn');
    else message(`push ${m.id} accepted${clamped}`, 'info');
  } else if (m.cmd === 'drag' && m.phase === 'start') startDragTimer(m);
  else if (m.cmd === 'scenario') message(`scenario ${m.name}`, 'info');
  else if (m.cmd === 'pick') recentre(m);
  else if (m.cmd === 'camera' && viewer.camera && m.target) viewer.camera.target = m.target;
  else if (TELEOP_COMMANDS.has(m.cmd)) teleopResult(m);
}

// ---- fallbacks: MJPEG when the socket brings no pictures, polling when it is down ----------
setInterval(async () => {
  showFrameInfo();
  const lastFrameAt = viewer.frameTimes[viewer.frameTimes.length - 1] || 0;
  const stale = performance.now() - lastFrameAt > 2000;
  const available = viewer.lastState && viewer.lastState.frame && viewer.lastState.frame.available;
  if (stale && !viewer.connected && available !== false && fallback.hidden) {
    fallback.src = `/stream.mjpg?${Date.now()}`;
    fallback.hidden = false;
    view.hidden = true;
  }
  if (!viewer.connected) {
    try {
      const r = await fetch('/api/state', { cache: 'no-store' });
      if (r.ok) onState(await r.json());
    } catch (e) { /* server down: keep trying */ }
  }
}, 500);
