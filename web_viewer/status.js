// The viewer page's state display: the status panel, the scenario selector, the reflex, paused and
// finished banners, the run's badge and the picture's frame rate and age.
import { $, fmt, message, setText, viewer } from './common.js';
import { addSample } from './plots.js';
import { showTeleop, showWrench } from './teleop.js';

// ---- state and status ----------------------------------------------------------------------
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

export function onState(s) {
  viewer.lastState = s;
  if (!viewer.camera && s.camera) viewer.camera = { ...s.camera };
  if (s.camera_limits) viewer.cameraLimits = s.camera_limits;
  fillScenarios(s);
  setText('sim-time', String(`${fmt(s.sim_time, 2)} s`));
  setText('rtf', String(fmt(s.realtime_factor, 2)));
  setText('mode', String(s.mode || '–'));
  // The law that runs (the one status's field); a silent external controller shows as its reflex.
  setText('controller', String((s.status && s.status.controller) || '–'));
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
export function showFrameInfo() {
  const fps = viewer.frameTimes.length;
  const ages = viewer.frameAges.slice(-30).sort((a, b) => a - b);
  const age = ages.length ? 1000 * ages[Math.floor(ages.length / 2)] : NaN;
  const size = viewer.lastFrame ? `${viewer.lastFrame.width}×${viewer.lastFrame.height}` : '';
  const text = viewer.lastFrame ? `${fps} fps · age ${fmt(age, 0)} ms · ${size}` : 'no frames yet';
  setText('frame-info', String(text));
  setText('fps', String(viewer.lastFrame ? `${fps} fps, age ${fmt(age, 0)} ms` : '–'));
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
