// An H.264 video of `hrisim run video_clip.yaml --video` (3 s at 30 fps, 640x360) plays in headless
// Chromium: the page says it can play avc1 in MP4, loads the metadata (duration within one frame,
// size), plays to the end (currentTime advances, the decoder counts every frame), and a frame
// drawn into a canvas is a picture, not a blank. The file is served over HTTP by a small server
// here (byte ranges, as media elements ask for them), the page from the same origin so the canvas
// may be read back.
// Arguments as run_e2e.sh passes them: HRISIM WEB_ROOT OUT_DIR CHROMIUM (WEB_ROOT unused).
'use strict';

const fs = require('fs');
const http = require('http');
const path = require('path');
const { spawnSync } = require('child_process');
const { chromium } = require('playwright-core');

const [hrisim, , outDir, chromiumPath] = process.argv.slice(2);
const SECONDS = 3, FPS = 30, WIDTH = 640, HEIGHT = 360;

function fail(message) {
  throw new Error(message);
}

// GET / (the page) and GET /clip.mp4 (with Range: bytes=a-b).
function serve(file) {
  const page = '<!doctype html><title>video</title><body style="margin:0;background:#000">' +
    '<video id="v" muted playsinline preload="auto" src="/clip.mp4"></video>' +
    `<canvas id="c" width="${WIDTH}" height="${HEIGHT}"></canvas></body>`;
  const video = fs.readFileSync(file);
  const ranges = [];
  const server = http.createServer((req, res) => {
    if (req.url === '/') {
      res.writeHead(200, { 'Content-Type': 'text/html' });
      res.end(page);
      return;
    }
    if (req.url !== '/clip.mp4') {
      res.writeHead(404);
      res.end();
      return;
    }
    const m = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range || '');
    if (!m) {
      res.writeHead(200, { 'Content-Type': 'video/mp4', 'Content-Length': video.length,
        'Accept-Ranges': 'bytes' });
      res.end(video);
      return;
    }
    let start = m[1] === '' ? video.length - Number(m[2]) : Number(m[1]);
    let end = m[1] !== '' && m[2] !== '' ? Number(m[2]) : video.length - 1;
    start = Math.max(0, start);
    end = Math.min(end, video.length - 1);
    if (start > end) {
      res.writeHead(416, { 'Content-Range': `bytes */${video.length}` });
      res.end();
      return;
    }
    ranges.push(`${start}-${end}`);
    res.writeHead(206, { 'Content-Type': 'video/mp4', 'Accept-Ranges': 'bytes',
      'Content-Range': `bytes ${start}-${end}/${video.length}`, 'Content-Length': end - start + 1 });
    res.end(video.subarray(start, end + 1));
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () =>
    resolve({ server, port: server.address().port, ranges })));
}

async function main() {
  fs.mkdirSync(outDir, { recursive: true });
  const file = path.join(outDir, 'video_browser_test.mp4');
  const made = spawnSync(hrisim, ['run', path.join(__dirname, 'video_clip.yaml'), '--no-figures',
    '--out', path.join(outDir, 'video_clip'), '--video', file, '--force', '--fps', String(FPS),
    '--size', `${WIDTH}x${HEIGHT}`], { encoding: 'utf8' });
  if (made.status === 1 && /no video can be made here/.test(made.stderr)) {
    console.log(`skip: ${made.stderr.trim()}`);
    process.exit(77);
  }
  if (made.status !== 0) fail(`hrisim run --video exited ${made.status}:\n${made.stdout}${made.stderr}`);
  const info = /video: (\d+) frames at (\d+) fps \((\d+)x(\d+)/.exec(made.stdout);
  if (!info) fail(`hrisim run said: ${made.stdout}`);
  const frames = Number(info[1]);
  if (frames !== SECONDS * FPS) fail(`${frames} frames written, not ${SECONDS * FPS}`);
  console.log(`clip: ${made.stdout.trim()}`);

  const { server, port, ranges } = await serve(file);
  const browser = await chromium.launch({
    executablePath: chromiumPath,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--autoplay-policy=no-user-gesture-required'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(`http://127.0.0.1:${port}/`);
    const support = await page.evaluate(() => {
      const v = document.getElementById('v');
      return {
        baseline: v.canPlayType('video/mp4; codecs="avc1.42E01E"'),
        high: v.canPlayType('video/mp4; codecs="avc1.640028"'),
        mp4: v.canPlayType('video/mp4'),
      };
    });
    console.log(`canPlayType: ${JSON.stringify(support)}`);
    if (support.baseline === '') fail('Chromium cannot play H.264 (avc1.42E01E) in MP4');

    const meta = await page.evaluate(() => new Promise((resolve) => {
      const v = document.getElementById('v');
      const done = () => resolve({ duration: v.duration, width: v.videoWidth,
        height: v.videoHeight, error: v.error && `${v.error.code} ${v.error.message}` });
      if (v.readyState >= 1) done();
      v.addEventListener('loadedmetadata', done);
      v.addEventListener('error', done);
      setTimeout(done, 15000);
    }));
    console.log(`metadata: ${JSON.stringify(meta)}`);
    if (meta.error) fail(`the video does not load: ${meta.error}`);
    if (!(Math.abs(meta.duration - frames / FPS) <= 1 / FPS)) {
      fail(`duration ${meta.duration} s, not ${frames / FPS} s within one frame`);
    }
    if (meta.width !== WIDTH || meta.height !== HEIGHT) {
      fail(`video size ${meta.width}x${meta.height}, not ${WIDTH}x${HEIGHT}`);
    }

    // Play: currentTime advances; at 1 s a frame is drawn into the canvas and read back.
    const played = await page.evaluate(() => new Promise((resolve) => {
      const v = document.getElementById('v');
      const c = document.getElementById('c');
      const times = [];
      let picture = null;
      const grab = () => {
        const g = c.getContext('2d', { willReadFrequently: true });
        g.drawImage(v, 0, 0, c.width, c.height);
        const d = g.getImageData(0, 0, c.width, c.height).data;
        let n = 0, sum = 0, square = 0;
        const colours = new Set();
        for (let i = 0; i < d.length; i += 4) {
          const y = 0.2126 * d[i] + 0.7152 * d[i + 1] + 0.0722 * d[i + 2];
          n += 1, sum += y, square += y * y;
          colours.add((d[i] >> 4) * 256 + (d[i + 1] >> 4) * 16 + (d[i + 2] >> 4));
        }
        const mean = sum / n;
        picture = { at: v.currentTime, mean, deviation: Math.sqrt(square / n - mean * mean),
          colours: colours.size };
      };
      const timer = setInterval(() => {
        times.push(v.currentTime);
        if (!picture && v.currentTime > 1.0) grab();
      }, 100);
      const finish = (why) => {
        clearInterval(timer);
        const q = v.getVideoPlaybackQuality();
        resolve({ why, times, picture, ended: v.ended, currentTime: v.currentTime,
          decoded: q.totalVideoFrames, dropped: q.droppedVideoFrames,
          error: v.error && `${v.error.code} ${v.error.message}` });
      };
      v.addEventListener('ended', () => finish('ended'));
      v.addEventListener('error', () => finish('error'));
      setTimeout(() => finish('timeout'), 20000);
      v.play().catch((e) => finish(`play() failed: ${e}`));
    }));
    console.log(`playback: ${played.why}, currentTime ${played.currentTime}, ` +
      `${played.decoded} frames decoded (${played.dropped} dropped), ` +
      `picture ${JSON.stringify(played.picture)}; ranges ${ranges.join(' ')}`);
    await page.locator('#c').screenshot({ path: path.join(outDir, 'video_browser_frame.png') });
    if (played.error) fail(`playback error: ${played.error}`);
    if (played.why !== 'ended') fail(`the video did not play to its end: ${played.why}`);
    const advancing = played.times.filter((t, i) => i > 0 && t > played.times[i - 1]).length;
    if (advancing < 5) fail(`currentTime hardly advanced: ${played.times.join(' ')}`);
    if (!(Math.abs(played.currentTime - frames / FPS) <= 1 / FPS)) {
      fail(`ended at ${played.currentTime} s, not ${frames / FPS} s`);
    }
    // Every frame went through the decoder (late ones may be dropped from display, not decoding).
    if (played.decoded < frames - 1) fail(`${played.decoded} of ${frames} frames decoded`);
    const p = played.picture;
    if (!p) fail('no frame was drawn into the canvas');
    if (!(p.deviation > 10 && p.colours > 20)) fail(`a blank frame: ${JSON.stringify(p)}`);
    if (errors.length) fail(`page errors: ${errors.join('; ')}`);
    console.log('video_browser_test: ok');
  } finally {
    await browser.close();
    server.close();
  }
}

main().catch((e) => {
  console.error(`video_browser_test: ${e.message}`);
  process.exit(1);
});
