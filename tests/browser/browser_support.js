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

// Runs the varen CLI; throws with its output when it exits non-zero.
function runVaren(args, options = {}) {
  const result = childProcess.spawnSync(varen, args, Object.assign({encoding: 'utf8'}, options));
  if (result.status !== 0) {
    throw new Error('varen ' + args.join(' ') + ' exited ' + result.status + ':\n' + result.stdout + result.stderr);
  }
  return result.stdout;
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

module.exports = {build, varen, examples, launchBrowser, offlinePage, drawnPixels, runVaren, temporaryFolder,
                  seconds, requireExampleData};
