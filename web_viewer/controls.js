// The viewer page's buttons, keys and push form: pause and resume, reset, the scenario selector,
// space and r, and the push form's checked fields.
import { $, authHeaders, message, send, viewer } from './common.js';
import { command, onResult, setAccess, VIEW_ONLY_REASONS } from './connection.js';
import { disarm, teleopKeyDown } from './teleop.js';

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
