// Frame age at the browser: headless Debian chromium (playwright-core, no browser download) on the
// live demo page for N seconds; prints p50 and p99 of capture-to-arrival. Loopback only.
// Usage: NODE_PATH=build/web-e2e/node_modules node scripts/browser_frame_age.js URL [seconds], URL
// the address hrisim demo printed (with its ?token= the page also sets the picture size).
const { chromium } = require('playwright-core');

(async () => {
  const url = process.argv[2] || 'http://127.0.0.1:8090/';
  const seconds = Number(process.argv[3] || 20);
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const page = await browser.newPage({ viewport: { width: 1300, height: 900 } });
  await page.goto(url);
  await page.waitForFunction(() => window.hrisimViewer && window.hrisimViewer.framesReceived > 10,
                             null, { timeout: 20000 });
  await page.evaluate(() => { window.hrisimViewer.frameAges.length = 0; });
  await page.waitForTimeout(seconds * 1000);
  const ages = (await page.evaluate(() => window.hrisimViewer.frameAges.slice())).sort((a, b) => a - b);
  const q = (p) => 1e3 * ages[Math.min(ages.length - 1, Math.floor(p * ages.length))];
  console.log(`browser frame age over ${seconds} s: p50 ${q(0.5).toFixed(1)} ms, p99 ` +
              `${q(0.99).toFixed(1)} ms (${ages.length} frames)`);
  await browser.close();
})().catch((e) => { console.error(e); process.exit(1); });
