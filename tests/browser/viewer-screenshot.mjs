#!/usr/bin/env node
// Headless check that a Rerun web viewer at URL actually shows data.
//
// usage: node viewer-screenshot.mjs URL OUT.png --colors R,G,B[;R,G,B...]
//                                   [--min-pixels N] [--timeout SECONDS]
//
// The viewer gives no DOM signal that a recording has arrived and been drawn
// (it is one wgpu canvas), so we poll screenshots and count pixels near each
// series colour. We decode the page screenshot rather than read the canvas
// back: readPixels on a WebGL/WebGPU canvas is empty unless the app keeps its
// drawing buffer, while the screenshot is what a person would see.
// Prints one JSON line {"pixels": {...}, "seconds": s, "ok": bool}; exits 0
// when every colour reached --min-pixels, else 1. OUT.png is written either
// way so a failure can be looked at.
import { parseArgs } from 'node:util';
import { writeFileSync } from 'node:fs';
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';

const { values: opt, positionals: [url, out] } = parseArgs({
  allowPositionals: true,
  options: {
    colors: { type: 'string' },
    // 1000 clears what shows with no data: the welcome screen (~130 px near
    // SMC-BLF blue) and Chromium's connection-error page (~400).
    'min-pixels': { type: 'string', default: '1000' },
    timeout: { type: 'string', default: '240' },
  },
});
if (!url || !out || !opt.colors) {
  console.error('usage: node viewer-screenshot.mjs URL OUT.png --colors R,G,B[;R,G,B...] [--min-pixels N] [--timeout SECONDS]');
  process.exit(2);
}
const colors = opt.colors.split(';').map((c) => c.split(',').map(Number));
const minPixels = Number(opt['min-pixels']);
const timeoutMs = Number(opt.timeout) * 1000;
// Per channel. 25 keeps anti-aliased line pixels but excludes the viewer UI's
// own selection blue (24,106,221), which is within 40 of SMC-BLF's 55,126,220
// and fills ~4000 pixels of the empty welcome screen.
const TOLERANCE = 25;
const POLL_MS = 5000;

// Pixels within TOLERANCE of each colour, keyed "R,G,B".
function countColors(pngBuffer) {
  const { data } = PNG.sync.read(pngBuffer);
  const counts = colors.map(() => 0);
  for (let i = 0; i < data.length; i += 4) {
    colors.forEach(([r, g, b], k) => {
      if (Math.abs(data[i] - r) <= TOLERANCE && Math.abs(data[i + 1] - g) <= TOLERANCE
          && Math.abs(data[i + 2] - b) <= TOLERANCE) counts[k]++;
    });
  }
  return Object.fromEntries(colors.map((c, k) => [c.join(','), counts[k]]));
}

const start = Date.now();
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium', // Debian's build; Playwright's own browser download is unavailable
  headless: true,
  args: [
    '--no-sandbox', // running as root in a container
    // No GPU here: render WebGL/WebGPU on the CPU with SwiftShader.
    '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
    // Keep Chromium from phoning home (no network but loopback here).
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--no-first-run', '--disable-quic',
  ],
});
let shot, pixels, ok = false;
try {
  const page = await browser.newPage({ viewport: { width: 1600, height: 900 } });
  page.on('pageerror', (e) => console.error('pageerror:', e.message));
  // Done when every colour is above the minimum and the counts held still for
  // one poll (the plots finished streaming in and the layout settled).
  let loaded = false, previous = null;
  while (true) {
    // A server started just before us may not answer yet: retry each poll
    // (Chromium's error page is what gets screenshotted meanwhile).
    loaded ||= await page.goto(url, { timeout: timeoutMs })
      .then(() => true, (e) => { console.error('goto:', e.message.split('\n')[0]); return false; });
    shot = await page.screenshot();
    pixels = countColors(shot);
    console.error(`${((Date.now() - start) / 1000).toFixed(0)}s`, JSON.stringify(pixels)); // progress for logs
    const enough = Object.values(pixels).every((n) => n >= minPixels);
    const stable = JSON.stringify(pixels) === JSON.stringify(previous);
    if (enough && stable) { ok = true; break; }
    if (Date.now() - start + POLL_MS > timeoutMs) { ok = enough; break; }
    previous = pixels;
    await page.waitForTimeout(POLL_MS);
  }
} finally {
  if (shot) writeFileSync(out, shot);
  await browser.close();
}
console.log(JSON.stringify({ pixels, seconds: Math.round((Date.now() - start) / 100) / 10, ok }));
process.exit(ok ? 0 : 1);
