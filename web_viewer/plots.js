// The viewer page's plots of the current run (up to 60 s; the history from /api/history for a page
// opened late): samples, axes and ticks, the series, push shading and the hover readout.
import { $, fitCanvas, fmt, viewer } from './common.js';

const PLOT_SECONDS = 60; // longest span the plots show
const PLOT_MIN_SPAN = 10; // s: a young run is drawn on at least this span
const JOINT_COLOURS = ['#5cc8ff', '#ffb454', '#7bd88f', '#ff6b6b', '#c792ea', '#f78c6c', '#e6e6e6'];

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
export function addSample(s) {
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
export async function loadHistory() {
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
export function drawPlots() {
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
