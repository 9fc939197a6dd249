// What the browser tests share: chromium headless with software WebGL and no network, a check
// that a page never asks for anything outside its own origin, the count of drawn pixels of a
// screenshot, running the varen CLI, and a temporary folder.
'use strict';

const assert = require('node:assert/strict');
const childProcess = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const puppeteer = require('puppeteer-core');

const build = path.resolve(process.argv[2] || 'build');
const varen = path.join(build, 'varen');
const examples = path.join(build, 'examples', 'horses');

async function launchBrowser() {
  return puppeteer.launch({
    executablePath: process.env.VAREN_CHROMIUM,
    headless: true,
    // SwiftShader: WebGL on the CPU, as on a machine without a GPU.
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--window-size=1200,800'],
    defaultViewport: {width: 1200, height: 800},
  });
}

// A page whose requests are all checked by `allowed(url)`; the refused ones are aborted and
// collected in page.refusedRequests, so a test can assert that a page loads nothing from outside.
async function offlinePage(browser, allowed) {
  const page = await browser.newPage();
  page.refusedRequests = [];
  page.pageErrors = [];
  page.on('pageerror', (error) => page.pageErrors.push(error.message));
  page.on('console', (m) => process.env.VAREN_VERBOSE && console.log('page: ' + m.text()));
  await page.setRequestInterception(true);
  page.on('request', (request) => {
    // data: URLs are the page's own bytes (and how drawnPixels decodes a screenshot).
    if (request.url().startsWith('data:') || allowed(request.url())) return request.continue();
    page.refusedRequests.push(request.url());
    return request.abort();
  });
  return page;
}

// The pixels of `element` (an ElementHandle) darker than light grey in a PNG screenshot, decoded by
// the browser itself: drawing on a white background, not counting a light border.
async function drawnPixels(page, element) {
  const png = await element.screenshot({encoding: 'base64'});
  return page.evaluate(async (data) => {
    const image = new Image();
    image.src = 'data:image/png;base64,' + data;
    await image.decode();
    const canvas = document.createElement('canvas');
    canvas.width = image.width;
    canvas.height = image.height;
    const context = canvas.getContext('2d');
    context.drawImage(image, 0, 0);
    const pixels = context.getImageData(0, 0, image.width, image.height).data;
    let drawn = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      if (pixels[i] < 220 || pixels[i + 1] < 220 || pixels[i + 2] < 220) ++drawn;
    }
    return {drawn: drawn, total: image.width * image.height};
  }, png);
}

// On the annotation page (window.annotate): turns the view until the scan point drawn where `point` projects is at most `slack` (scan units)
// farther from it than its nearest scan point, as a person rotates the scan until the landmark
// shows, then clicks there with the mouse. Views are tried from outside the scan at the point,
// then all around, from above and level.
async function clickScanPoint(page, point, slack) {
  const target = await page.evaluate((p, slack) => {
    const viewer = window.annotate.viewer, points = window.annotate.points;
    let nearest = Infinity;
    for (let i = 0; i < points.length; i += 3)
      nearest = Math.min(nearest, Math.hypot(points[i] - p[0], points[i + 1] - p[1], points[i + 2] - p[2]));
    const tolerance = nearest + slack;
    const rect = viewer.canvas.getBoundingClientRect();
    const dx = p[0] - viewer.center[0], dz = p[2] - viewer.center[2];
    const outward = Math.atan2(dx, dz);
    for (const elevation of [0.5, 0.0, 1.0]) {
      for (let turn = 0; turn < 12; ++turn) {
        const azimuth = outward + (turn % 2 === 0 ? 1 : -1) * Math.ceil(turn / 2) * Math.PI / 6;
        viewer.lookFrom([Math.sin(azimuth), elevation, Math.cos(azimuth)]);
        // Whole pixels, where the mouse will click.
        const projected = viewer.project(p), at = {x: Math.round(projected.x), y: Math.round(projected.y)};
        if (at.x < 0 || at.y < 0 || at.x >= rect.width || at.y >= rect.height) continue;
        const i = viewer.pick(at.x, at.y);
        if (i >= 0 && Math.hypot(points[3 * i] - p[0], points[3 * i + 1] - p[1], points[3 * i + 2] - p[2]) < tolerance)
          return at;
      }
    }
    return null;
  }, point, slack);
  assert.ok(target, 'no view shows the scan point nearest to ' + point);
  const box = await (await page.$('#canvas')).boundingBox();
  await page.mouse.click(box.x + target.x, box.y + target.y);
}

// Runs the varen CLI; throws with its output when it exits non-zero.
function runVaren(args, options = {}) {
  const result = childProcess.spawnSync(varen, args, Object.assign({encoding: 'utf8'}, options));
  if (result.status !== 0) {
    throw new Error('varen ' + args.join(' ') + ' exited ' + result.status + ':\n' + result.stdout + result.stderr);
  }
  return result.stdout;
}

// Starts `varen annotate` and resolves with {child, url} once it prints its URL.
function startAnnotate(args) {
  return new Promise((resolve, reject) => {
    const child = childProcess.spawn(varen, ['annotate', ...args, '--port', '0']);
    let output = '';
    const timer = setTimeout(() => reject(new Error('varen annotate printed no URL:\n' + output)), 20000);
    child.stdout.on('data', (data) => {
      output += data;
      const found = /open (http:\/\/127\.0\.0\.1:\d+\/\?token=[0-9a-f]+)/.exec(output);
      if (found) {
        clearTimeout(timer);
        resolve({child: child, url: found[1], output: () => output});
      }
    });
    child.stderr.on('data', (data) => (output += data));
    child.on('exit', (code) => reject(new Error('varen annotate exited ' + code + ':\n' + output)));
  });
}

// A dataset of one horse in the batch layout, from the example data: its prototype (scan and
// landmarks) and the first two frames of its sequence with the first one's landmarks, under
// `folder`/dataset.
function tinyDataset(folder) {
  const horse = path.join(examples, 'horse_000');
  const dataset = path.join(folder, 'dataset');
  const prototype = path.join(dataset, 'horse_000', 'prototype');
  const sequence = path.join(dataset, 'horse_000', 'sequences', 'walk');
  fs.mkdirSync(prototype, {recursive: true});
  fs.mkdirSync(sequence, {recursive: true});
  for (const name of ['scan.ply', 'scan.landmarks.json']) {
    fs.copyFileSync(path.join(horse, 'prototype', name), path.join(prototype, name));
  }
  const frames = path.join(horse, 'sequences', fs.readdirSync(path.join(horse, 'sequences'))[0]);
  for (const name of ['frame_000000.ply', 'frame_000001.ply']) {
    fs.copyFileSync(path.join(frames, name), path.join(sequence, name));
  }
  // The sequence's landmarks of the first frame, the one the example annotates (JSON numbers
  // survive the round trip exactly).
  const landmarks = JSON.parse(fs.readFileSync(path.join(frames, 'landmarks.json'), 'utf8'));
  fs.writeFileSync(path.join(sequence, 'landmarks.json'),
                   JSON.stringify({units: landmarks.units, frames: {frame_000000: landmarks.frames.frame_000000}}));
  return dataset;
}

function temporaryFolder(name) {
  return fs.mkdtempSync(path.join(os.tmpdir(), name + '-'));
}

// Seconds since `started` (a process.hrtime.bigint()), for the timings the tests print.
function seconds(started) {
  return Number(process.hrtime.bigint() - started) / 1e9;
}

function requireExampleData() {
  assert.ok(fs.existsSync(path.join(examples, 'horse_000', 'prototype', 'scan.ply')),
            'no example data in ' + examples + ' (tools/scripts/make-example-data.sh ' + build + ')');
}

module.exports = {build, varen, examples, launchBrowser, offlinePage, drawnPixels, clickScanPoint, runVaren, startAnnotate,
                  tinyDataset, temporaryFolder, seconds, requireExampleData};
