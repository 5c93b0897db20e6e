// hrisim viewer page: the live picture and state over the WebSocket /ws (falls back to
// /stream.mjpg and polling /api/state), plots of the current run (up to 60 s, with the history
// from /api/history for a late visitor), drags, camera moves, keys and commands, and
// teleoperation of the tool (keys, a gamepad) with the tool wrench shown over the picture.
// Commands carry the token of the page's address (?token=, else the server's cookie); without a
// valid one the page is view-only: it shows everything, its controls are disabled.
'use strict';

(() => {
  const $ = (id) => document.getElementById(id);
  // Sets an element's text only when it changes (no layout or repaint for the same text).
  const setText = (id, text) => {
    const el = $(id);
    if (el.textContent !== text) el.textContent = text;
  };
  const PLOT_SECONDS = 60; // longest span the plots show
  const PLOT_MIN_SPAN = 10; // s: a young run is drawn on at least this span
  const MESSAGE_SECONDS = 4; // a message disappears after this long
  const ORBIT_RAD_PER_PX = 0.004; // 200 px turn the view by 0.8 rad
  const MAX_PICTURE = [1920, 1080];
  const MIN_PICTURE = [160, 120];
  const JOINT_COLOURS = ['#5cc8ff', '#ffb454', '#7bd88f', '#ff6b6b', '#c792ea', '#f78c6c', '#e6e6e6'];
  // Teleoperation: the commands, a held key's speed, the twist rate (each twist holds 0.1 s on
  // the server), the gamepad's deadzone and the force at which the wrench arrow is full length.
  const TELEOP_COMMANDS = new Set(['take_control', 'target', 'twist', 'release']);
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
  // The token in the page's address, sent with the WebSocket and every POST (a page loaded
  // without it drives with the cookie the server set when it was loaded with it, if any).
  const TOKEN = new URLSearchParams(location.search).get('token') || '';
  const authHeaders = () => (TOKEN ? { Authorization: `token ${TOKEN}` } : {});
  const VIEW_ONLY_TEXT = {
    no_token: 'View only: open the URL that hrisim demo printed (with its ?token=) to drive.',
    wrong_token: 'View only: the token in this address is wrong; open the URL that hrisim demo printed to drive.',
    rate_limited: 'View only: too many wrong tokens from this address; wait a minute, then open the URL that hrisim demo printed.',
  };
  // The page's controls that change the session (disabled while view-only).
  const DRIVE_CONTROLS = ['scenario', 'pause', 'reset', 'reflex-reset', 'paused-resume', 'take-control',
                          'push-link', 'fx', 'fy', 'fz', 'duration', 'push'];

  // What the page knows; exposed for tests as window.hrisimViewer.
  const viewer = {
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

  const view = $('view');
  const viewCtx = view.getContext('2d');
  const overlay = $('overlay');
  const overlayCtx = overlay.getContext('2d');
  const fallback = $('fallback');

  // A message under the picture; it expires after `seconds` (0: until replaced or cleared).
  let messageTimer = null;
  function message(text, kind = 'warn', seconds = MESSAGE_SECONDS) {
    const el = $('message');
    el.textContent = text || '';
    el.className = `message ${kind}`;
    viewer.message = { text: text || '', kind, until: seconds ? Date.now() + 1000 * seconds : 0 };
    if (messageTimer) clearTimeout(messageTimer);
    messageTimer = seconds && text ? setTimeout(() => message(''), 1000 * seconds) : null;
  }

  // Whether this page may drive: the server says so in the WebSocket's hello, /api/auth and any
  // refusal; view-only disables the controls, the picture's drags and the keys, and shows why.
  function setAccess(canDrive, reason = '') {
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
  async function loadAccess() {
    try {
      const r = await fetch('/api/auth', { cache: 'no-store', headers: authHeaders() });
      const j = await r.json();
      if (r.status === 429) setAccess(false, 'rate_limited');
      else if (r.ok && typeof j.can_drive === 'boolean') setAccess(j.can_drive, j.reason);
    } catch (e) { /* an older server: it takes every command */ }
  }
  const VIEW_ONLY_REASONS = new Set(['no_token', 'wrong_token', 'rate_limited']);

  function send(obj) {
    if (viewer.ws && viewer.ws.readyState === WebSocket.OPEN) {
      viewer.ws.send(JSON.stringify(obj));
      return true;
    }
    return false;
  }

  async function command(obj) {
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
  function connect() {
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

  function onResult(m) {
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

  // ---- state, status and plots ----------------------------------------------------------------
  const fmt = (x, digits) => (typeof x === 'number' && isFinite(x) ? x.toFixed(digits) : '–');

  // The red banner while a reflex holds the arm: which reflex, its value and limit, and Reset.
  const reflexUnits = {
    joint_position: [1, 'rad'], joint_velocity: [1, 'rad/s'], task_position_error: [1000, 'mm'],
    task_orientation_error: [180 / Math.PI, '°'], torque_saturation: [1000, 'ms'], non_finite: [1, ''],
  };
  function showReflex(r) {
    const banner = $('reflex-banner');
    if (!r) { banner.hidden = true; return; }
    const [scale, unit] = reflexUnits[r.name] || [1, ''];
    const joint = r.joint ? ` on joint ${r.joint}` : '';
    const value = r.value === null ? 'not a number' : `${fmt(scale * r.value, 3)} ${unit}`;
    const limit = r.name === 'non_finite' ? '' : ` (limit ${fmt(scale * r.limit, 3)} ${unit})`;
    $('reflex-text').textContent =
      `Reflex ${r.name.replace(/_/g, ' ')}${joint} at ${fmt(r.t, 2)} s: ${value}${limit}. The arm is stopped.`;
    banner.hidden = false;
  }

  // Mode, pause toggle, the paused and finished banners, and the "restarting" notice.
  let restartingUntil = 0;
  function showRunState(s) {
    const paused = s.mode === 'paused';
    const pause = $('pause');
    pause.textContent = paused ? 'Resume' : 'Pause';
    pause.disabled = s.mode === 'reflex' || !viewer.canDrive;
    $('paused-banner').hidden = !paused;
    if (viewer.restarts !== null && s.restarts > viewer.restarts) {
      restartingUntil = Date.now() + 3000;
      message(`restarting ${s.scenario} from the beginning`, 'info', 3);
    }
    viewer.restarts = s.restarts ?? 0;
    const finished = !!s.finished && s.mode !== 'reflex';
    $('finished-banner').hidden = !finished;
    if (finished) {
      $('finished-text').textContent = s.loop
        ? `Finished ${s.scenario} (${fmt(s.duration, 1)} s). Restarting it in a moment.`
        : `Finished ${s.scenario} (${fmt(s.duration, 1)} s). The arm holds its last pose; Reset runs it again.`;
    }
    let label = s.mode || 'starting';
    if (finished) label = s.loop ? 'finished, restarting' : 'finished';
    if (Date.now() < restartingUntil && !finished && s.mode === 'running') label = 'restarting';
    const badge = $('run-state');
    badge.textContent = label;
    badge.className = `badge run ${finished ? 'finished' : s.mode || ''}`;
  }

  function onState(s) {
    viewer.lastState = s;
    if (!viewer.camera && s.camera) viewer.camera = { ...s.camera };
    if (s.camera_limits) viewer.cameraLimits = s.camera_limits;
    fillScenarios(s);
    setText('sim-time', String(`${fmt(s.sim_time, 2)} s`));
    setText('rtf', String(fmt(s.realtime_factor, 2)));
    setText('mode', String(s.mode || '–'));
    showReflex(s.reflex);
    showRunState(s);
    setText('pos-err', String(`${fmt(1000 * s.position_error, 3)} mm`));
    setText('ori-err', String(`${fmt((180 / Math.PI) * s.orientation_error, 3)}°`));
    setText('joint-err', String(`${fmt(s.joint_error_norm, 4)} rad`));
    const c = s.push_counters || {};
    setText('active', String(s.active_pushes ?? '–'));
    setText('accepted', String(`${c.accepted ?? '–'} / ${c.applied ?? '–'}`));
    setText('clamped', String(c.force_clamped ?? '–'));
    setText('rejected', String(c.rejected_total ?? '–'));
    if (c.rejected) {
      $('rejected').title = Object.entries(c.rejected).filter(([, n]) => n > 0)
        .map(([k, n]) => `${k}: ${n}`).join('\n') || 'none';
    }
    setText('renderer', String(s.renderer_status || '–'));
    showFrameInfo();
    const noPicture = !(s.frame && s.frame.available);
    $('no-picture').hidden = !noPicture;
    setText('no-picture-why', String(s.renderer_status || 'renderer off'));
    showTeleop(s);
    showWrench(s);
    addSample(s);
  }

  // Frames per second over the last second and the median age of the last 30 frames.
  function showFrameInfo() {
    const fps = viewer.frameTimes.length;
    const ages = viewer.frameAges.slice(-30).sort((a, b) => a - b);
    const age = ages.length ? 1000 * ages[Math.floor(ages.length / 2)] : NaN;
    const size = viewer.lastFrame ? `${viewer.lastFrame.width}×${viewer.lastFrame.height}` : '';
    const text = viewer.lastFrame ? `${fps} fps · age ${fmt(age, 0)} ms · ${size}` : 'no frames yet';
    setText('frame-info', String(text));
    setText('fps', String(viewer.lastFrame ? `${fps} fps, age ${fmt(age, 0)} ms` : '–'));
  }

  function sampleOf(s) {
    return {
      t: s.sim_time,
      pos: 1000 * s.position_error,
      ori: (180 / Math.PI) * s.orientation_error,
      joint: s.joint_error_norm,
      gamma: s.gamma || [],
      tau: (s.tau_ext || []).map((x) => -x),
      pushing: (s.active_pushes || 0) > 0,
    };
  }

  let runKey = null; // scenario and restart count of the samples held
  function addSample(s) {
    // A state composed before the history the page loaded is older than its samples: skip it
    // (sequence numbers grow across resets and scenario changes; going back in time is a new run).
    if (typeof s.sequence === 'number') {
      if (s.sequence <= viewer.sampleSequence) return;
      viewer.sampleSequence = s.sequence;
    }
    const samples = viewer.samples;
    const key = `${s.scenario}/${s.restarts ?? 0}`;
    if (key !== runKey || (samples.length && s.sim_time < samples[samples.length - 1].t)) {
      samples.length = 0; // a new run: reset, restart or another scenario
      runKey = key;
    }
    if (!samples.length || s.sim_time > samples[samples.length - 1].t) samples.push(sampleOf(s));
    while (samples.length && s.sim_time - samples[0].t > PLOT_SECONDS) samples.shift();
    drawPlots();
  }

  // The last 60 s of the current run, for a page that opens late or reconnects.
  async function loadHistory() {
    try {
      const r = await fetch('/api/history', { cache: 'no-store' });
      if (!r.ok) return;
      const h = await r.json();
      const key = `${h.scenario}/${h.restarts}`;
      if (runKey !== null && key !== runKey) return; // the run changed meanwhile
      const old = h.t.map((t, i) => ({
        t,
        pos: 1000 * h.position_error[i],
        ori: (180 / Math.PI) * h.orientation_error[i],
        joint: h.joint_error_norm[i],
        gamma: h.gamma[i],
        tau: h.tau_ext[i].map((x) => -x),
        pushing: h.pushing[i],
      }));
      const first = viewer.samples.length ? viewer.samples[0].t : Infinity;
      viewer.samples = old.filter((x) => x.t < first).concat(viewer.samples);
      runKey = key;
      viewer.sampleSequence = Math.max(viewer.sampleSequence, h.sequence || 0);
      viewer.historyLoaded = true;
      drawPlots();
    } catch (e) { /* the live samples keep coming */ }
  }

  function fillScenarios(s) {
    const select = $('scenario');
    const names = s.scenarios || [];
    if (select.options.length !== names.length) {
      select.innerHTML = '';
      for (const n of names) select.add(new Option(n, n));
    }
    if (s.scenario && document.activeElement !== select) select.value = s.scenario;
  }

  function fitCanvas(canvas) {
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

  const tickLabel = (v, step) => {
    if (v === 0) return '0';
    const digits = Math.max(0, Math.min(4, -Math.floor(Math.log10(step) + 1e-9)));
    return Math.abs(v) >= 1e4 ? v.toExponential(1) : v.toFixed(digits);
  };
  function niceStep(span) {
    const raw = span / 4, p = 10 ** Math.floor(Math.log10(raw)), m = raw / p;
    return p * (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10);
  }

  // The plots: id, series and the smallest value span drawn (so that noise is not magnified).
  const PLOTS = [
    { id: 'plot-pos', unit: 'mm', minSpan: 0.5, floor0: true, digits: 3,
      series: () => [{ key: 'pos', colour: JOINT_COLOURS[0], label: 'position error' }] },
    { id: 'plot-ori', unit: '°', minSpan: 0.2, floor0: true, digits: 3,
      series: () => [{ key: 'ori', colour: JOINT_COLOURS[1], label: 'orientation error' }] },
    { id: 'plot-joint', unit: 'rad', minSpan: 0.005, floor0: true, digits: 4,
      series: () => [{ key: 'joint', colour: JOINT_COLOURS[2], label: '|q_d − q|' }] },
    { id: 'plot-gamma', unit: 'N·m', minSpan: 0.5, floor0: false, digits: 3,
      series: () => JOINT_COLOURS.flatMap((colour, j) => [
        { key: 'gamma', index: j, colour, label: `γ${j + 1}` },
        { key: 'tau', index: j, colour, dash: true, label: `−τext${j + 1}` }]) },
  ];
  const valueOf = (sample, s) => (s.index === undefined ? sample[s.key] : sample[s.key][s.index]);

  function timeSpan() {
    const samples = viewer.samples;
    const tEnd = samples.length ? samples[samples.length - 1].t : 0;
    const tFirst = samples.length ? samples[0].t : 0;
    const span = Math.min(PLOT_SECONDS, Math.max(PLOT_MIN_SPAN, tEnd - tFirst));
    const tStart = Math.max(0, Math.min(tFirst, tEnd - span));
    return { tStart, span };
  }

  function plot(spec, hoverT) {
    const canvas = $(spec.id);
    const { ctx, w, h } = fitCanvas(canvas);
    const samples = viewer.samples;
    const series = spec.series();
    ctx.clearRect(0, 0, w, h);
    const left = 46, right = 8, top = 6, bottom = 16;
    const { tStart, span } = timeSpan();
    let lo = Infinity, hi = -Infinity;
    for (const s of series) {
      for (const x of samples) {
        const v = valueOf(x, s);
        if (isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      }
    }
    if (!isFinite(lo)) { lo = 0; hi = spec.minSpan; }
    if (spec.floor0) lo = Math.min(0, lo);
    if (hi - lo < spec.minSpan) {
      const mid = spec.floor0 && lo >= 0 ? spec.minSpan / 2 : 0.5 * (hi + lo);
      lo = spec.floor0 && lo >= 0 ? 0 : mid - spec.minSpan / 2;
      hi = lo + spec.minSpan;
    }
    const step = niceStep(hi - lo);
    lo = Math.floor(lo / step) * step;
    hi = Math.ceil(hi / step) * step;
    const X = (t) => left + ((t - tStart) / span) * (w - left - right);
    const Y = (v) => top + (1 - (v - lo) / (hi - lo)) * (h - top - bottom);
    // Push intervals, shaded as in the offline figures.
    ctx.fillStyle = '#ffb45426';
    let shaded = 0;
    for (let i = 0; i < samples.length; ++i) {
      if (!samples[i].pushing) continue;
      let k = i;
      while (k + 1 < samples.length && samples[k + 1].pushing) ++k;
      const x0 = X(samples[i].t), x1 = X(samples[Math.min(k + 1, samples.length - 1)].t);
      ctx.fillRect(x0, top, Math.max(1, x1 - x0), h - top - bottom);
      ++shaded;
      i = k;
    }
    viewer.plotInfo[spec.id] = { lo, hi, span, shaded };
    ctx.strokeStyle = '#2c3440';
    ctx.fillStyle = '#8a94a6';
    ctx.lineWidth = 1;
    ctx.font = '10px system-ui, sans-serif';
    ctx.textAlign = 'right';
    ctx.textBaseline = 'middle';
    for (let v = lo; v <= hi + step / 2; v += step) {
      const y = Y(v);
      ctx.beginPath(); ctx.moveTo(left, y); ctx.lineTo(w - right, y); ctx.stroke();
      ctx.fillText(tickLabel(Math.abs(v) < step / 1e6 ? 0 : v, step), left - 4, y);
    }
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    // A tick just before the axis' start (a run's 0 s) is drawn at its edge (plot_ticks.js).
    for (const t of window.hrisimPlotTicks.timeTicks(tStart, span)) {
      const x = X(Math.max(t, tStart));
      ctx.beginPath(); ctx.moveTo(x, top); ctx.lineTo(x, h - bottom); ctx.stroke();
      ctx.fillText(`${t} s`, x, h - bottom + 3);
    }
    // Each series drawn through at most two points per pixel column (its extremes there), so a
    // long history costs no more to draw than the plot is wide.
    const columns = Math.max(1, Math.round(w - left - right));
    const perColumn = samples.length / columns;
    for (const s of series) {
      ctx.strokeStyle = s.colour;
      ctx.lineWidth = 1.5;
      ctx.setLineDash(s.dash ? [4, 3] : []);
      ctx.beginPath();
      let started = false;
      const point = (x) => {
        const v = valueOf(x, s);
        if (!isFinite(v)) return;
        if (started) ctx.lineTo(X(x.t), Y(v)); else { ctx.moveTo(X(x.t), Y(v)); started = true; }
      };
      if (perColumn <= 2) {
        for (const x of samples) point(x);
      } else {
        for (let c = 0; c < columns; ++c) {
          const i0 = Math.floor(c * perColumn), i1 = Math.min(samples.length, Math.floor((c + 1) * perColumn));
          let lo = i0, hi = i0;
          for (let i = i0; i < i1; ++i) {
            const v = valueOf(samples[i], s);
            if (v < valueOf(samples[lo], s)) lo = i;
            if (v > valueOf(samples[hi], s)) hi = i;
          }
          point(samples[Math.min(lo, hi)]);
          if (hi !== lo) point(samples[Math.max(lo, hi)]);
        }
      }
      ctx.stroke();
    }
    ctx.setLineDash([]);
    const readout = canvas.parentElement.querySelector('.readout');
    if (hoverT === undefined || !samples.length) { readout.hidden = true; return; }
    // The sample nearest the pointer: a vertical line and its values.
    let best = samples[0];
    for (const x of samples) if (Math.abs(x.t - hoverT) < Math.abs(best.t - hoverT)) best = x;
    ctx.strokeStyle = '#d8dee9';
    ctx.beginPath(); ctx.moveTo(X(best.t), top); ctx.lineTo(X(best.t), h - bottom); ctx.stroke();
    const lines = [`t = ${best.t.toFixed(2)} s${best.pushing ? ', push acting' : ''}`];
    if (series.length === 1) lines.push(`${fmt(valueOf(best, series[0]), spec.digits)} ${spec.unit}`);
    else {
      for (let j = 0; j < 7; ++j) {
        lines.push(`j${j + 1} γ ${fmt(best.gamma[j], spec.digits)}  −τ ${fmt(best.tau[j], spec.digits)}`);
      }
    }
    readout.textContent = lines.join('\n');
    readout.hidden = false;
  }

  // The plots are redrawn at most 10 times a second (the state comes at 20 Hz): the page's CPU goes
  // to the picture first.
  const PLOT_PERIOD_MS = 100;
  const hover = {}; // plot id -> sim time under the pointer
  let plotPending = false, lastPlot = 0;
  function drawPlots() {
    if (plotPending) return;
    plotPending = true;
    const wait = Math.max(0, lastPlot + PLOT_PERIOD_MS - performance.now());
    setTimeout(() => requestAnimationFrame(() => {
      plotPending = false;
      lastPlot = performance.now();
      for (const spec of PLOTS) plot(spec, hover[spec.id]);
    }), wait);
  }
  for (const spec of PLOTS) {
    const canvas = $(spec.id);
    canvas.addEventListener('pointermove', (ev) => {
      const rect = canvas.getBoundingClientRect();
      const { tStart, span } = timeSpan();
      hover[spec.id] = tStart + ((ev.clientX - rect.left - 46) / (rect.width - 54)) * span;
      drawPlots();
    });
    canvas.addEventListener('pointerleave', () => { delete hover[spec.id]; drawPlots(); });
  }
  $('plot-legend').innerHTML = JOINT_COLOURS.map((c, j) =>
    `<span class="key"><span class="line" style="background:${c}"></span>joint ${j + 1}</span>`).join('') +
    '<span class="key"><span class="shade"></span>a push acts</span>' +
    '<span class="key">hover a plot for values</span>';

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
  function requestViewport() {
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

  function drawArrow() {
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

  function startDragTimer(result) {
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

  function endDrag(notify = true) {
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
  function recentre(result) {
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

  // ---- buttons, keys and the push form --------------------------------------------------------
  function togglePause() {
    const s = viewer.lastState;
    if (!s || s.mode === 'reflex') return;
    command({ cmd: s.mode === 'paused' ? 'resume' : 'pause' });
  }
  $('pause').addEventListener('click', togglePause);
  $('paused-resume').addEventListener('click', () => command({ cmd: 'resume' }));
  // Reset and another scenario give the scenario back its script: this page lets go of control.
  const reset = () => { disarm(); command({ cmd: 'reset' }); };
  $('reset').addEventListener('click', reset);
  $('reflex-reset').addEventListener('click', reset);
  $('scenario').addEventListener('change', (ev) => {
    disarm();
    command({ cmd: 'scenario', name: ev.target.value });
  });
  document.addEventListener('keydown', (ev) => {
    const tag = (ev.target && ev.target.tagName) || '';
    if (/^(INPUT|SELECT|TEXTAREA)$/.test(tag) || ev.ctrlKey || ev.metaKey || ev.altKey) return;
    if (!viewer.canDrive) return;
    if (teleopKeyDown(ev)) return;
    if (ev.key === ' ') {
      ev.preventDefault();
      togglePause();
    } else if (ev.key === 'r' || ev.key === 'R') {
      reset();
      message('reset', 'info', 2);
    }
  });

  // A number typed in a field, or an error naming it.
  const NUMBER = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;
  function readField(id, name, check) {
    const input = $(id);
    const text = input.value.trim();
    let error = '';
    const value = NUMBER.test(text) ? Number(text) : NaN;
    if (!isFinite(value)) error = `${name}: '${text}' is not a number`;
    else if (check) error = check(value);
    input.classList.toggle('invalid', !!error);
    input.setAttribute('aria-invalid', error ? 'true' : 'false');
    return { value, error };
  }
  function readPushForm() {
    const fx = readField('fx', 'force x'), fy = readField('fy', 'force y'), fz = readField('fz', 'force z');
    const duration = readField('duration', 'duration',
      (v) => (v > 0 && v <= 5 ? '' : `duration: ${v} s is outside (0, 5] s`));
    const forceError = fx.error || fy.error || fz.error;
    $('force-error').textContent = forceError;
    $('duration-error').textContent = duration.error;
    if (forceError || duration.error) return null;
    return { link: $('push-link').value, point: [0, 0, 0], force: [fx.value, fy.value, fz.value],
             duration: duration.value };
  }
  for (const id of ['fx', 'fy', 'fz', 'duration']) $(id).addEventListener('input', () => {
    if ($(id).classList.contains('invalid')) readPushForm();
  });
  $('push-form').addEventListener('submit', async (ev) => {
    ev.preventDefault();
    if (!viewer.canDrive) return;
    const push = readPushForm();
    if (!push) {
      message('push not sent: correct the field marked in red', 'error');
      return;
    }
    if (send({ cmd: 'push', ...push })) return;
    try {
      const r = await fetch('/api/push', { method: 'POST', body: JSON.stringify(push), headers: authHeaders() });
      const j = await r.json();
      if (r.ok) onResult({ ...j, cmd: 'push', type: 'result' });
      else if (VIEW_ONLY_REASONS.has(j.reason)) setAccess(false, j.reason);
      else message(j.error, 'error');
    } catch (e) {
      message('server unreachable', 'error');
    }
  });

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
  function disarm() {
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

  function teleopResult(m) {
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
  function teleopRefused(m) {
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

  function teleopDisconnected() {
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
  function showTeleop(s) {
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
  function teleopKeyDown(ev) {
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
  function showWrench(s) {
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
  window.addEventListener('resize', () => { drawPlots(); drawArrow(); requestViewport(); });
  new ResizeObserver(() => requestViewport()).observe($('view-box'));

  loadAccess();
  connect();
})();
