// The viewer page's teleoperation: Take control, arrow keys and a gamepad drive the tool through
// 20 Hz twists while the page holds control; the owner and counters, and the tool wrench over the
// picture.
import { $, fmt, message, MESSAGE_SECONDS, send, setText, viewer } from './common.js';

// Teleoperation: the commands, a held key's speed, the twist rate (each twist holds 0.1 s on
// the server), the gamepad's deadzone and the force at which the wrench arrow is full length.
export const TELEOP_COMMANDS = new Set(['take_control', 'target', 'twist', 'release']);
const KEY_SPEED = 0.1; // m/s, half with Shift
const TWIST_PERIOD_MS = 50; // 20 Hz
const STICK_DEADZONE = 0.15;
const DEFAULT_LINEAR_LIMIT = 0.25; // m/s, until the server's limits arrive
const WRENCH_FULL_SCALE = 50; // N
// World direction of each key: x forward and back, y left and right, z up and down.
const TELEOP_KEYS = {
  ArrowUp: [1, 0, 0], ArrowDown: [-1, 0, 0], ArrowLeft: [0, 1, 0], ArrowRight: [0, -1, 0],
  PageUp: [0, 0, 1], PageDown: [0, 0, -1],
};

// ---- teleoperation: Take control, keys and a gamepad drive the tool; the tool wrench -------
const teleop = viewer.teleop;
let twistTimer = null, takeTimer = null, clipTimer = null, gamepadLoop = null;
let ownedAt = 0; // Date.now() of the last take_control reply
const OWNED_GRACE_MS = 500; // a state composed before that reply may still say "not yours"
// The server lets an owner go 0.5 s after its last sample: while this page holds control
// (Take control or a key, until Release, Reset, a refusal or the window losing focus) and sends
// no twists, take_control goes every 250 ms to keep it.
const KEEP_PERIOD_MS = 250;
const finite3 = (v) => Array.isArray(v) && v.length === 3 && v.every((x) => typeof x === 'number' && isFinite(x));
const teleopState = () => (viewer.lastState && viewer.lastState.teleop) || null;
function linearLimit() {
  const t = teleopState();
  const v = t && t.limits && t.limits.linear_velocity;
  return typeof v === 'number' && isFinite(v) && v > 0 ? v : DEFAULT_LINEAR_LIMIT;
}
const sticking = () => teleop.stick.some((c) => c !== 0);
const driving = () => teleop.keys.length > 0 || sticking();

function takeControl(keep = false) {
  if ((teleop.owned && !keep) || teleop.pending || !viewer.canDrive) return;
  if (!teleopState()) {
    message('take control: this server offers no teleoperation', 'error');
    teleop.blocked = true;
    return;
  }
  if (!send({ cmd: 'take_control' })) {
    message('take control: not connected', 'error');
    teleop.blocked = true;
    return;
  }
  teleop.pending = true;
  clearTimeout(takeTimer);
  takeTimer = setTimeout(() => { teleop.pending = false; }, 2000); // no reply: ask again later
}

function keepControl() {
  if (teleop.armed && teleop.owned && viewer.connected && !twistTimer && !document.hidden) {
    takeControl(true);
  }
}
setInterval(keepControl, KEEP_PERIOD_MS);
// This page stops holding control (the server lets it go 0.5 s after its last sample).
export function disarm() {
  teleop.armed = false;
  teleop.keys = [];
}

function releaseControl() {
  stopTwists(true);
  disarm();
  if (send({ cmd: 'release' })) {
    teleop.owned = false;
    ownedAt = 0;
  } else message('release: not connected', 'error');
}

// The velocity wanted now: the keys held (0.1 m/s, half with Shift, in whichever direction they
// add up to) plus the sticks, at most the server's linear velocity limit.
function wantedLinear() {
  let v = [0, 0, 0];
  for (const key of teleop.keys) TELEOP_KEYS[key].forEach((c, i) => { v[i] += c; });
  const n = Math.hypot(...v);
  if (n > 0) v = v.map((c) => (c * KEY_SPEED * (teleop.shift ? 0.5 : 1)) / n);
  v = v.map((c, i) => c + teleop.stick[i]);
  const speed = Math.hypot(...v), limit = linearLimit();
  if (speed > limit) v = v.map((c) => (c * limit) / speed);
  return v.map((c) => (c === 0 ? 0 : c)); // no -0
}

function sendTwist(linear) {
  if (!finite3(linear)) {
    message('twist not sent: the velocity is not a number', 'error');
    return false;
  }
  if (!send({ cmd: 'twist', linear, angular: [0, 0, 0], frame: 'world' })) return false;
  teleop.twistsSent += 1;
  teleop.lastTwist = linear;
  teleop.twistTimes.push(performance.now());
  if (teleop.twistTimes.length > 200) teleop.twistTimes.shift();
  return true;
}

// Every 50 ms while a key or a stick is held: take control first, then the twist.
function twistTick() {
  if (!driving()) {
    stopTwists(true);
    return;
  }
  if (teleop.blocked) return; // refused: nothing more until every key and stick is let go
  if (!teleop.owned) {
    takeControl();
    return;
  }
  if (sendTwist(wantedLinear())) teleop.streaming = true;
}
function startTwists() {
  if (!twistTimer) twistTimer = setInterval(twistTick, TWIST_PERIOD_MS);
  twistTick();
}
function stopTwists(zero) {
  if (twistTimer) clearInterval(twistTimer);
  twistTimer = null;
  if (zero && teleop.streaming && teleop.owned) sendTwist([0, 0, 0]); // come to rest now
  teleop.streaming = false;
  teleop.blocked = false;
}

export function teleopResult(m) {
  if (m.cmd === 'take_control') {
    clearTimeout(takeTimer);
    const renewed = teleop.owned && teleop.armed;
    teleop.pending = false;
    teleop.owned = true;
    teleop.armed = true;
    ownedAt = Date.now();
    if (!renewed) {
      message('you have control: arrows move x and y, PgUp/PgDn z; Reset gives the scenario its script back', 'info');
    }
    if (driving() && twistTimer) { // the key that asked for control moves the tool at once
      clearInterval(twistTimer);
      twistTimer = setInterval(twistTick, TWIST_PERIOD_MS);
      twistTick();
    }
  } else if (m.cmd === 'release') {
    teleop.owned = false;
    ownedAt = 0;
    message('control released; the tool holds its target (Reset gives the scenario its script back)', 'info');
  } else if (m.cmd === 'target') {
    if (m.clipped) {
      showClip(m.message || 'target moved into the workspace');
      message(`target moved: ${m.message || 'into the workspace'}`, 'warn');
    } else message('target accepted', 'info', 2);
  } else if (m.cmd === 'twist' && m.clipped && m.message) showClip(m.message);
}

// A teleoperation command refused (another owner, a reflex, a bad value): the page stops
// sending until every key and stick is let go (the message says why).
export function teleopRefused(m) {
  if (m.cmd === 'take_control' || m.cmd === 'twist' || m.cmd === 'target') {
    clearTimeout(takeTimer);
    teleop.pending = false;
    if (m.cmd !== 'target') {
      teleop.owned = false;
      teleop.armed = false;
      ownedAt = 0;
      teleop.streaming = false;
      if (driving()) teleop.blocked = true;
    }
  }
}

export function teleopDisconnected() {
  clearTimeout(takeTimer);
  teleop.pending = false;
  teleop.owned = false;
  teleop.armed = false;
  teleop.streaming = false;
  teleop.keys = [];
  if (twistTimer) clearInterval(twistTimer);
  twistTimer = null;
}

function showClip(text) {
  setText('teleop-clip', String(text));
  $('teleop-clip').title = String(text);
  clearTimeout(clipTimer);
  clipTimer = setTimeout(() => setText('teleop-clip', ''), 1000 * MESSAGE_SECONDS);
}

// Who owns the target, the counters, the clip message and the button.
export function showTeleop(s) {
  const t = s.teleop;
  const button = $('take-control');
  const owner = $('teleop-owner');
  if (!t) {
    button.disabled = true;
    setText('teleop-owner', 'no teleoperation here');
    setText('teleop-counts', '');
    return;
  }
  // Whether this connection owns the target (WebSocket state only; in teleop or beside it).
  const you = (typeof t.you_own === 'boolean' ? t.you_own : s.you_own) === true;
  const settled = Date.now() - ownedAt > OWNED_GRACE_MS;
  if (you) teleop.owned = true;
  else if (teleop.owned && settled) {
    teleop.owned = false; // taken over, timed out, reset or released elsewhere
    teleop.streaming = false;
  }
  // Reset or another scenario gave the script back, or another source took over: let go.
  if (teleop.armed && settled && (!t.active || (t.owner && !you))) disarm();
  let who = 'script', kind = '';
  if (t.active) {
    if (teleop.owned && (you || !t.owner)) { who = 'you'; kind = 'you'; }
    else if (!t.owner) who = 'none: target held';
    else if (t.owner_source === 'local') who = 'script';
    else { who = t.owner; kind = 'other'; }
  }
  setText('teleop-owner', who);
  if (owner.className !== kind) owner.className = kind;
  const target = finite3(t.target) ? `target (${t.target.map((x) => x.toFixed(3)).join(', ')}) m` : 'no target';
  owner.title = t.active ? `${target}${t.at_rest ? ', at rest' : ', moving'}` : 'the scenario runs its script';
  setText('teleop-counts', `busy ${t.busy ?? '–'} · dropped ${t.dropped ?? '–'} · clipped ${t.clipped ?? '–'}`);
  if (typeof t.clipped === 'number') {
    if (teleop.clipped !== null && t.clipped > teleop.clipped && t.message) showClip(t.message);
    teleop.clipped = t.clipped;
  }
  button.disabled = s.mode === 'reflex' || !viewer.canDrive;
  const mine = who === 'you';
  setText('take-control', mine ? 'Release' : 'Take control');
  button.classList.toggle('owned', mine);
}

$('take-control').addEventListener('click', (ev) => {
  ev.currentTarget.blur(); // the keys go to the page, not to the button
  teleop.blocked = false;
  if (teleop.owned) releaseControl();
  else takeControl(); // its reply makes this page hold control
});

// Keys (from the page, not while typing in a field): true when the key is a teleoperation key.
export function teleopKeyDown(ev) {
  if (ev.key === 'Shift') teleop.shift = true;
  const dir = TELEOP_KEYS[ev.key];
  if (!dir) return false;
  ev.preventDefault(); // no scrolling
  teleop.shift = ev.shiftKey;
  if (!teleop.keys.includes(ev.key)) teleop.keys.push(ev.key);
  if (!twistTimer) startTwists();
  return true;
}
document.addEventListener('keyup', (ev) => {
  if (ev.key === 'Shift') teleop.shift = false;
  if (!TELEOP_KEYS[ev.key]) return;
  teleop.shift = ev.shiftKey;
  teleop.keys = teleop.keys.filter((k) => k !== ev.key);
  if (!driving()) stopTwists(true);
});
const letGo = () => {
  teleop.keys = [];
  teleop.shift = false;
  teleop.armed = false; // an unattended page does not keep the target from others
  if (!sticking()) stopTwists(true);
};
window.addEventListener('blur', letGo); // a key released elsewhere sends no keyup here
document.addEventListener('visibilitychange', () => { if (document.hidden) letGo(); });

// The gamepad, polled every animation frame while one is connected: left stick forward/back is
// world x, left/right is y, the right stick's vertical is z; full stick is the server's limit.
function stickAxis(pad, i) {
  const a = pad.axes[i];
  if (typeof a !== 'number' || !isFinite(a)) return 0;
  const m = Math.abs(a);
  return m <= STICK_DEADZONE ? 0 : Math.sign(a) * Math.min(1, (m - STICK_DEADZONE) / (1 - STICK_DEADZONE));
}
function pollGamepad() {
  gamepadLoop = null;
  const pads = navigator.getGamepads ? Array.from(navigator.getGamepads()) : [];
  const pad = pads.find((p) => p && p.connected && p.axes && p.axes.length >= 2) || null;
  const id = pad ? pad.id : null;
  if (id !== teleop.gamepad) {
    teleop.gamepad = id;
    $('gamepad').hidden = !id;
    setText('gamepad', id ? `gamepad: ${id}` : '');
  }
  const was = sticking();
  if (pad) {
    const limit = linearLimit();
    const z = pad.axes.length >= 4 ? -stickAxis(pad, 3) : 0;
    teleop.stick = [-stickAxis(pad, 1) * limit, -stickAxis(pad, 0) * limit, z * limit];
  } else teleop.stick = [0, 0, 0];
  if (sticking() && !twistTimer) startTwists();
  else if (was && !driving()) stopTwists(true);
  if (pad) gamepadLoop = requestAnimationFrame(pollGamepad);
}
const watchGamepads = () => { if (!gamepadLoop) gamepadLoop = requestAnimationFrame(pollGamepad); };
window.addEventListener('gamepadconnected', watchGamepads);
window.addEventListener('gamepaddisconnected', watchGamepads);
watchGamepads();

// The tool wrench: |F| and |tau|, and the force as an arrow in the current view (the page's
// orbit: azimuth from +x towards +y, elevation above x-y), full length at 50 N.
export function showWrench(s) {
  const w = s.tool_wrench;
  const f = w && finite3(w.force) ? w.force : null;
  const tau = w && finite3(w.torque) ? w.torque : null;
  setText('wrench-force', f ? `${fmt(Math.hypot(...f), 1)} N` : '–');
  setText('wrench-torque', tau ? `${fmt(Math.hypot(...tau), 2)} N·m` : '–');
  let sx = 0, sy = 0;
  const cam = viewer.camera || s.camera;
  if (f && cam && isFinite(cam.azimuth) && isFinite(cam.elevation)) {
    const az = cam.azimuth, el = cam.elevation;
    const right = [-Math.sin(az), Math.cos(az), 0];
    const up = [-Math.sin(el) * Math.cos(az), -Math.sin(el) * Math.sin(az), Math.cos(el)];
    sx = f[0] * right[0] + f[1] * right[1];
    sy = f[0] * up[0] + f[1] * up[1] + f[2] * up[2];
  } else if (f) {
    sx = f[0]; sy = f[1]; // no camera yet: seen from above, x to the right
  }
  const magnitude = f ? Math.hypot(...f) : 0;
  const radius = 20; // of the 48 px picture
  const scale = (radius / WRENCH_FULL_SCALE) * (magnitude > WRENCH_FULL_SCALE ? WRENCH_FULL_SCALE / magnitude : 1);
  const x = sx * scale, y = -sy * scale, len = Math.hypot(x, y);
  const line = $('wrench-line'), head = $('wrench-head');
  line.setAttribute('x2', x.toFixed(2));
  line.setAttribute('y2', y.toFixed(2));
  if (len < 3) {
    head.setAttribute('points', '0,0 0,0 0,0');
    return;
  }
  const a = Math.atan2(y, x), h = Math.min(7, len / 2);
  const p = (r, b) => `${(x - r * Math.cos(b)).toFixed(2)},${(y - r * Math.sin(b)).toFixed(2)}`;
  head.setAttribute('points', `${x.toFixed(2)},${y.toFixed(2)} ${p(h, a - 0.45)} ${p(h, a + 0.45)}`);
}
