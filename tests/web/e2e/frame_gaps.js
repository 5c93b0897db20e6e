// Frame pacing as a viewer sees it: `hrisim demo` (case 1, Bullet, real renderer) with one page in
// headless Chromium at each window size; the page logs when it draws each frame and its age
// (capture to arrival). Prints the gaps between drawn frames (p50, p99, max), frames skipped
// (gaps longer than 1.5 periods), frames per second, frame ages, the picture size and the
// session's tick lateness, and writes them to OUT_DIR/frame_gaps.json. A measurement, not a test:
// it exits 0 whatever the figures. Args: HRISIM_BINARY WEB_ROOT(unused) OUT_DIR CHROMIUM
// [SECONDS] (default 20 s per size); HRISIM_FRAME_GAP_SIZES=1280x720,... picks the window sizes,
// HRISIM_DEMO_ARGS adds arguments to `hrisim demo` (e.g. "--msaa 4").
'use strict';

const { spawn } = require('child_process');
const fs = require('fs');
const path = require('path');
const { chromium } = require('playwright-core');
const { demoViewer } = require('./e2e_support');

const [hrisim, , outDir, chromiumPath, secondsArg] = process.argv.slice(2);
const seconds = Number(secondsArg || process.env.HRISIM_FRAME_GAP_SECONDS || 20);
const port = 19000 + (process.pid % 1000);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const quantile = (sorted, q) => sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];

(async () => {
  const extra = (process.env.HRISIM_DEMO_ARGS || '').split(' ').filter((a) => a);
  const demo = spawn(hrisim, ['demo', '--port', String(port), '--domain', '95', ...extra],
                     { stdio: ['ignore', 'pipe', 'inherit'] });
  let output = '';
  demo.stdout.on('data', (d) => { output += d.toString(); });
  let browser;
  const results = [];
  fs.mkdirSync(outDir, { recursive: true });
  try {
    for (let i = 0; i < 150 && !/Ctrl-C stops it/.test(output); ++i) await sleep(100);
    if (!/renderer: EGL headless/.test(output)) throw new Error(`demo has no renderer:\n${output}`);
    browser = await chromium.launch({
      executablePath: chromiumPath,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
             '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });
    const sizes = (process.env.HRISIM_FRAME_GAP_SIZES || '1280x720,1920x1080').split(',')
      .map((t) => t.split('x').map(Number));
    for (const [w, h] of sizes) {
      const page = await browser.newPage({ viewport: { width: w, height: h } });
      await page.goto(demoViewer(output).url);  // with the token, so that the page sets its size
      await page.waitForFunction(() => window.hrisimViewer && window.hrisimViewer.framesReceived > 30,
                                 null, { timeout: 30000 });
      await sleep(2000);  // the picture size settles
      await page.evaluate(() => {
        window.hrisimViewer.drawLog.length = 0;
        window.hrisimViewer.frameAges.length = 0;
      });
      const status0 = await (await fetch(`http://127.0.0.1:${port}/api/status`)).json();
      await sleep(1000 * seconds);
      const m = await page.evaluate(() => ({
        drawn: window.hrisimViewer.drawLog.slice(),
        ages: window.hrisimViewer.frameAges.slice(),
        frame: [window.hrisimViewer.lastFrame.width, window.hrisimViewer.lastFrame.height],
      }));
      const status1 = await (await fetch(`http://127.0.0.1:${port}/api/status`)).json();
      await page.screenshot({ path: path.join(outDir, `frame_gaps_${w}x${h}.png`) });
      await page.close();
      const gaps = m.drawn.slice(1).map(([t], i) => t - m.drawn[i][0]).sort((a, b) => a - b);
      // The same frames' capture times: the gaps the renderer made, before the network and page.
      const made = m.drawn.slice(1).map(([, c], i) => 1000 * (c - m.drawn[i][1])).sort((a, b) => a - b);
      const ages = m.ages.map((a) => 1000 * a).sort((a, b) => a - b);
      const period = 1000 / 30;
      const r = {
        demo_args: extra.join(' '),
        window: `${w}x${h}`,
        picture: `${m.frame[0]}x${m.frame[1]}`,
        seconds,
        frames: m.drawn.length,
        fps: m.drawn.length / seconds,
        gap_p50_ms: quantile(gaps, 0.5),
        gap_p99_ms: quantile(gaps, 0.99),
        gap_max_ms: gaps[gaps.length - 1],
        capture_gap_p50_ms: quantile(made, 0.5),
        capture_gap_p99_ms: quantile(made, 0.99),
        capture_gap_max_ms: made[made.length - 1],
        skipped: gaps.reduce((n, g) => n + (g > 1.5 * period ? Math.round(g / period) - 1 : 0), 0),
        age_p50_ms: quantile(ages, 0.5),
        age_p99_ms: quantile(ages, 0.99),
        realtime_factor: status1.realtime_factor,
        tick_lateness_p99_ms: 1000 * status1.lateness.p99,
        tick_lateness_max_ms: 1000 * status1.lateness.max,
        sim_seconds: status1.sim_time - status0.sim_time,
      };
      results.push(r);
      console.log(`${r.window} (picture ${r.picture}): ${r.frames} frames in ${seconds} s (${r.fps.toFixed(1)} fps); ` +
        `gap p50 ${r.gap_p50_ms.toFixed(1)} ms, p99 ${r.gap_p99_ms.toFixed(1)} ms, max ${r.gap_max_ms.toFixed(1)} ms; ` +
        `${r.skipped} frames skipped; at capture p50 ${r.capture_gap_p50_ms.toFixed(1)}, p99 ${r.capture_gap_p99_ms.toFixed(1)}, ` +
        `max ${r.capture_gap_max_ms.toFixed(1)} ms; age p50 ${r.age_p50_ms.toFixed(1)} ms, p99 ${r.age_p99_ms.toFixed(1)} ms; ` +
        `real-time factor ${r.realtime_factor.toFixed(3)}, tick lateness p99 ${r.tick_lateness_p99_ms.toFixed(3)} ms`);
    }
    fs.writeFileSync(path.join(outDir, 'frame_gaps.json'), JSON.stringify(results, null, 1));
  } finally {
    if (browser) await browser.close();
    demo.kill('SIGTERM');
  }
})().catch((e) => { console.error(e); process.exit(1); });
