// Timings of `varen annotate` on a 300k-point scan in chromium headless with software WebGL
// (docs/BENCHMARKS.md, "Annotation page"): the example prototype scan, every point repeated five
// times with 1 mm of jitter, opened in the page (from navigation to the points drawn), rotated,
// and picked. Run by hand: tests/browser/run.sh build annotate_bench.js
'use strict';

const childProcess = require('node:child_process');
const fs = require('node:fs');
const path = require('node:path');
const support = require('./browser_support');

const kCopies = 5;
const kRotationFrames = 120;

function readPlyPoints(file) {
  const bytes = fs.readFileSync(file);
  const end = bytes.indexOf('end_header\n') + 'end_header\n'.length;
  const count = Number(/element vertex (\d+)/.exec(bytes.subarray(0, end).toString('latin1'))[1]);
  return new Float32Array(bytes.buffer.slice(bytes.byteOffset + end, bytes.byteOffset + end + 12 * count));
}

// A deterministic jitter in [-1, 1] mm, so every run times the same scan.
function jitter(i) {
  const x = Math.sin(i * 12.9898) * 43758.5453;
  return 2 * (x - Math.floor(x)) - 1;
}

function writeDenseScan(source, file) {
  const points = readPlyPoints(source);
  const count = (points.length / 3) * kCopies;
  const dense = new Float32Array(3 * count);
  for (let i = 0; i < dense.length; ++i) dense[i] = points[i % points.length] + (i < points.length ? 0 : jitter(i));
  const header = 'ply\nformat binary_little_endian 1.0\ncomment varen (units: millimetres)\nelement vertex ' + count +
                 '\nproperty float x\nproperty float y\nproperty float z\nend_header\n';
  fs.writeFileSync(file, Buffer.concat([Buffer.from(header, 'latin1'), Buffer.from(dense.buffer)]));
  return count;
}

async function main() {
  support.requireExampleData();
  const folder = support.temporaryFolder('varen-annotate-bench');
  const scan = path.join(folder, 'dense.ply');
  const count = writeDenseScan(path.join(support.examples, 'horse_000', 'prototype', 'scan.ply'), scan);
  const started = process.hrtime.bigint();
  const child = childProcess.spawn(support.varen, ['annotate', scan, '--port', '0']);
  const url = await new Promise((resolve, reject) => {
    let output = '';
    child.stdout.on('data', (data) => {
      output += data;
      const found = /open (http:\S+)/.exec(output);
      if (found) resolve(found[1]);
    });
    child.on('exit', (code) => reject(new Error('varen annotate exited ' + code + ': ' + output)));
  });
  const serverSeconds = support.seconds(started);
  const browser = await support.launchBrowser();
  try {
    const page = await support.offlinePage(browser, (u) => u.startsWith(url.replace(/\/\?token=.*/, '/')));
    const opened = process.hrtime.bigint();
    await page.goto(url);
    await page.waitForFunction(() => window.annotate && window.annotate.loadedMs !== null, {timeout: 60000});
    const openSeconds = support.seconds(opened);
    // Where the opening went: the scan's transfer against the rest (parsing, upload, first draw).
    const transfer = await page.evaluate(() => {
      const scan = performance.getEntriesByType('resource').find((e) => e.name.includes('/api/scan'));
      return {start: scan.startTime, duration: scan.duration, drawn: window.annotate.loadedMs};
    });
    // Again in the same browser, whose GPU process (SwiftShader) is now running, as when a person
    // opens the next scan.
    const reopened = process.hrtime.bigint();
    await page.reload();
    await page.waitForFunction(() => window.annotate && window.annotate.loadedMs !== null, {timeout: 60000});
    const reopenSeconds = support.seconds(reopened);
    const figures = await page.evaluate((frames) => {
      const viewer = window.annotate.viewer;
      viewer.measureRotation(5);  // shaders compiled, buffers resident
      const fps = viewer.measureRotation(frames);
      const movingFps = viewer.measureRotation(frames, true);
      const rect = viewer.canvas.getBoundingClientRect();
      const pickStarted = performance.now();
      for (let i = 0; i < 10; ++i) viewer.pick(rect.width / 2, rect.height / 2);
      return {fps: fps, movingFps: movingFps, movingPoints: VarenSceneViewer.kMovingPoints, pickMs: (performance.now() - pickStarted) / 10, width: viewer.canvas.width,
              height: viewer.canvas.height};
    }, kRotationFrames);
    console.log('points: ' + count);
    console.log('server ready (scan and model read): ' + serverSeconds.toFixed(2) + ' s');
    console.log('page open to points drawn: ' + openSeconds.toFixed(2) + ' s (scan requested at ' +
                (transfer.start / 1000).toFixed(2) + ' s, transferred in ' + (transfer.duration / 1000).toFixed(2) +
                ' s, drawn at ' + (transfer.drawn / 1000).toFixed(2) + ' s after navigation)');
    console.log('page opened again in the same browser: ' + reopenSeconds.toFixed(2) + ' s');
    console.log('rotation: ' + figures.fps.toFixed(1) + ' frames/s over ' + kRotationFrames + ' frames at ' +
                figures.width + 'x' + figures.height + '; ' + figures.movingFps.toFixed(1) +
                ' frames/s while dragging (' + figures.movingPoints + ' of the points)');
    console.log('pick (screen-space nearest point): ' + figures.pickMs.toFixed(1) + ' ms');
  } finally {
    await browser.close();
    child.kill();
    fs.rmSync(folder, {recursive: true, force: true});
  }
}

main().catch((error) => {
  console.error('FAILED: ' + (error.stack || error));
  process.exit(1);
});
