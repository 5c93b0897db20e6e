// The page's time axis ticks (web_viewer/plot_ticks.js) in node, no browser:
// node plot_ticks_test.js WEB_ROOT. A run's 0 s is a tick whenever the axis starts at most
// START_SLACK after it (the first sample of a run comes a state period after its start), and only
// then; ticks are whole multiples of the step (no rounding drift, no -0), the last one at the
// axis' end included.
'use strict';

const assert = require('node:assert/strict');
const path = require('node:path');

const webRoot = process.argv[2];
if (!webRoot) {
  console.error('usage: node plot_ticks_test.js WEB_ROOT');
  process.exit(2);
}
const { START_SLACK, timeTicks } = require(path.join(path.resolve(webRoot), 'plot_ticks.js'));

let passed = 0, failed = 0;
function check(name, fn) {
  try {
    fn();
    ++passed;
    console.log(`ok: ${name}`);
  } catch (e) {
    ++failed;
    console.log(`FAILED: ${name}\n${e.message}`);
  }
}

check('the slack is a few state periods (20 Hz), well under a tick step', () => {
  assert.ok(START_SLACK >= 0.1 && START_SLACK <= 0.5, `START_SLACK = ${START_SLACK}`);
});

check('a young run: 0 to 10 s', () => {
  assert.deepEqual(timeTicks(0, 10), [0, 5, 10]);
});

check('a run over 10 s whose first sample came 50 ms after its start keeps 0 s', () => {
  // The axis starts at the first sample: 0.05 s. Ticks from the first multiple at or after the
  // start would begin at 5 s.
  assert.deepEqual(timeTicks(0.05, 20), [0, 5, 10, 15, 20]);
  assert.deepEqual(timeTicks(0.05, 14.95), [0, 5, 10, 15]);
});

check('0 s kept up to the slack, on 10 s steps too', () => {
  assert.deepEqual(timeTicks(START_SLACK, 40), [0, 10, 20, 30, 40]);
  assert.deepEqual(timeTicks(START_SLACK * 0.999, 12), [0, 5, 10]);
});

check('no 0 s once the axis starts later than the slack', () => {
  assert.deepEqual(timeTicks(START_SLACK + 0.01, 20), [5, 10, 15, 20]);
  assert.deepEqual(timeTicks(2, 10), [5, 10]);
});

check('a 60 s window that slid past the run\'s start', () => {
  assert.deepEqual(timeTicks(55.1, 60), [60, 70, 80, 90, 100, 110]);
  assert.deepEqual(timeTicks(50.2, 60), [50, 60, 70, 80, 90, 100, 110]);
});

check('floating-point starts and ends', () => {
  const start = 0.1 + 0.2 - 0.3; // 5.6e-17, not 0
  assert.deepEqual(timeTicks(start, 10), [0, 5, 10]);
  // An end a rounding error short of 10 s keeps its tick; one a hundredth short does not.
  assert.deepEqual(timeTicks(5, 5 - 4e-15), [5, 10]);
  assert.deepEqual(timeTicks(5, 4.99), [5]);
  const ticks = timeTicks(1e-12, 60);
  assert.deepEqual(ticks, [0, 10, 20, 30, 40, 50, 60]);
  for (const t of timeTicks(0.07, 600)) assert.ok(Number.isInteger(t / 10), `tick ${t}`);
});

check('0 s is +0, so its label reads "0 s"', () => {
  const [t] = timeTicks(0.1, 10);
  assert.ok(Object.is(t, 0), `first tick ${Object.is(t, -0) ? '-0' : t}`);
  assert.equal(`${t} s`, '0 s');
});

console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
