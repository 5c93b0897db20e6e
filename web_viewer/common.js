// What every part of the viewer page shares: element lookup, the page's state (window.hrisimViewer),
// the picture's canvases, the message under the picture, number formatting, canvas sizing, the
// WebSocket send and the token of the page's address.

export const $ = (id) => document.getElementById(id);
// Sets an element's text only when it changes (no layout or repaint for the same text).
export const setText = (id, text) => {
  const el = $(id);
  if (el.textContent !== text) el.textContent = text;
};
export const MESSAGE_SECONDS = 4; // a message disappears after this long
// The token in the page's address, sent with the WebSocket and every POST (a page loaded
// without it drives with the cookie the server set when it was loaded with it, if any).
export const TOKEN = new URLSearchParams(location.search).get('token') || '';
export const authHeaders = () => (TOKEN ? { Authorization: `token ${TOKEN}` } : {});

// What the page knows; exposed for tests as window.hrisimViewer.
export const viewer = {
  ws: null,
  connected: false,
  canDrive: true, // false while the server takes no commands from this page (no valid token)
  viewOnlyReason: '',
  framesReceived: 0,
  lastFrame: null, // {simTime, captureTime, sequence, width, height}
  lastState: null,
  camera: null, // {azimuth, elevation, distance, target}: the server's, then the page's
  cameraLimits: null, // {max_elevation, min_distance, max_distance}, from the server
  drag: null, // {x0, y0, x, y, active, timer}
  orbit: null,
  pan: null,
  samples: [], // {t, pos, ori, joint, gamma[7], tau[7], pushing}
  historyLoaded: false,
  frameTimes: [], // performance.now() of the frames drawn in the last second
  drawLog: [], // [performance.now(), capture time] of the last 3000 frames drawn (frame pacing)
  frameAges: [], // s, capture to arrival of the last frames
  viewport: null, // [width, height] last asked of the server
  restarts: null,
  sampleSequence: 0, // snapshot sequence of the newest plotted sample (states older are stale)
  lastResult: null,
  message: { text: '', kind: '', until: 0 },
  // Teleoperation: whether this page owns the target, the keys held, the gamepad, what was sent.
  teleop: { owned: false, armed: false, pending: false, blocked: false, keys: [], shift: false,
            gamepad: null, stick: [0, 0, 0], streaming: false, twistsSent: 0, lastTwist: null,
            twistTimes: [], clipped: null }, // twistTimes: performance.now() of the last 200 sent
  plotInfo: {}, // per plot: {lo, hi, span, shaded}: the drawn value range and push intervals
};
window.hrisimViewer = viewer;

export const view = $('view');
export const viewCtx = view.getContext('2d');
export const overlay = $('overlay');
const overlayCtx = overlay.getContext('2d');
export const fallback = $('fallback');

// A message under the picture; it expires after `seconds` (0: until replaced or cleared).
let messageTimer = null;
export function message(text, kind = 'warn', seconds = MESSAGE_SECONDS) {
  const el = $('message');
  el.textContent = text || '';
  el.className = `message ${kind}`;
  viewer.message = { text: text || '', kind, until: seconds ? Date.now() + 1000 * seconds : 0 };
  if (messageTimer) clearTimeout(messageTimer);
  messageTimer = seconds && text ? setTimeout(() => message(''), 1000 * seconds) : null;
}

export function send(obj) {
  if (viewer.ws && viewer.ws.readyState === WebSocket.OPEN) {
    viewer.ws.send(JSON.stringify(obj));
    return true;
  }
  return false;
}

export const fmt = (x, digits) => (typeof x === 'number' && isFinite(x) ? x.toFixed(digits) : '–');

export function fitCanvas(canvas) {
  const ratio = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * ratio));
  const h = Math.max(1, Math.round(canvas.clientHeight * ratio));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  return { ctx, w: canvas.clientWidth, h: canvas.clientHeight };
}
