// The time axis ticks of the page's plots (app.js draws them), in a file of its own so that node
// can test them (tests/web/e2e/plot_ticks_test.js). Loaded before app.js as window.hrisimPlotTicks.
'use strict';

(function exportPlotTicks(root) {
  // s: a plot's time axis starts at its first sample, which comes up to a state period after the
  // run's start (50 ms at the viewer's 20 Hz, more on a busy machine). A tick this little before
  // the axis' start is kept, drawn at the axis' edge, so that a run's 0 s is labelled.
  const START_SLACK = 0.25;

  // The times (s) of the ticks of a time axis from tStart to tStart + span: whole multiples of 5 s
  // (10 s for spans over 30 s), from the first at or after tStart - START_SLACK to the last at or
  // before tStart + span (within a rounding error). Each tick is k * step, not a sum of steps.
  function timeTicks(tStart, span) {
    const step = span > 30 ? 10 : 5;
    const first = Math.ceil((tStart - START_SLACK) / step);
    const last = Math.floor((tStart + span) / step + 1e-9);
    const ticks = [];
    for (let k = first; k <= last; ++k) ticks.push(k * step + 0); // + 0 turns -0 into 0
    return ticks;
  }

  const api = { START_SLACK, timeTicks };
  if (typeof module === 'object' && module.exports) module.exports = api;
  else root.hrisimPlotTicks = api;
})(typeof globalThis === 'object' ? globalThis : this);
