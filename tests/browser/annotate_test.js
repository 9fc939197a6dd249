// `varen annotate` in a real browser (chromium headless, software WebGL) on the example
// prototype scan: the page loads offline and draws every point, a click on a known scan point
// places the landmark there, the shipped landmarks clicked at their projected positions and saved
// give a file `varen fit` accepts with the same fit as the shipped file, and the server refuses a
// missing token, a path outside the annotated scans and an unknown landmark name (shown in the page).
'use strict';

const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');
const support = require('./browser_support');

// How far the fit from the clicked landmarks may differ from the fit from the shipped ones (mm):
// the shipped landmarks carry 5 mm RMS of annotation noise, so both fits are equally good guesses.
const kFitAgreementMm = 1.0;
// How much farther than the nearest scan point a clicked landmark may land from the shipped point
// it aims at (mm): a click takes the scan point under the cursor, one of the points around it.
const kClickSlackMm = 6;
// How much larger the clicked fit's vertex error against the true mesh may be than the shipped
// fit's (mm): the foot and tail tips lie on surface the scanner did not see (the nearest scan
// point is 24-29 mm away), so a click, which can only take a scan point, puts them that far off.
const kVertexErrorAgreementMm = 2.0;

function plyVertexCount(file) {
  const header = fs.readFileSync(file).subarray(0, 4096).toString('latin1');
  return Number(/element vertex (\d+)/.exec(header)[1]);
}

// The x, y, z of a binary PLY whose vertices are three floats (what `varen fit` and the simulator write).
function plyVertices(file) {
  const bytes = fs.readFileSync(file);
  const end = bytes.indexOf('end_header\n') + 'end_header\n'.length;
  const header = bytes.subarray(0, end).toString('latin1');
  assert.ok(/element vertex \d+\nproperty float x\nproperty float y\nproperty float z\nelement/.test(header), file);
  const count = Number(/element vertex (\d+)/.exec(header)[1]);
  return new Float32Array(bytes.buffer.slice(bytes.byteOffset + end, bytes.byteOffset + end + 12 * count));
}

// Mean distance between corresponding vertices of two meshes of one topology, in mm (metres in the files).
function meanVertexErrorMm(a, b) {
  assert.equal(a.length, b.length);
  let sum = 0;
  for (let i = 0; i < a.length; i += 3) sum += Math.hypot(a[i] - b[i], a[i + 1] - b[i + 1], a[i + 2] - b[i + 2]);
  return (1000 * sum) / (a.length / 3);
}

async function checkRefusals(base, token, scan) {
  const refused = async (url, init, status, words) => {
    const response = await fetch(url, init);
    assert.equal(response.status, status, url);
    const body = await response.json();
    for (const word of words) assert.ok(body.error.includes(word), body.error);
  };
  await refused(base + '/api/session', {}, 403, ['token']);
  const wrong = (token[0] === '0' ? '1' : '0') + token.slice(1);
  await refused(base + '/?token=' + wrong, {}, 403, ['token']);
  await refused(base + '/api/scan?' + new URLSearchParams({token: token, scan: '/etc/passwd'}), {}, 403,
                ['/etc/passwd', 'not one of the annotated scans']);
  await refused(base + '/api/scan?' + new URLSearchParams({token: token, scan: path.join(path.dirname(scan), '..', 'x.ply')}),
                {}, 403, ['not one of the annotated scans']);
  await refused(base + '/../../etc/passwd?token=' + token, {}, 404, ['not served']);
  await refused(base + '/api/landmarks?' + new URLSearchParams({token: token, scan: scan}),
                {method: 'POST', body: JSON.stringify({units: 'mm', landmarks: {hoof_of_doom: [0, 0, 0]}})}, 400,
                ['hoof_of_doom', 'not a landmark']);
  console.log('ok - missing or wrong token, a path outside the scans and an unknown landmark are refused');
}

function fitMetrics(folder, scan, landmarks, out) {
  support.runVaren(['fit', scan, '--landmarks', landmarks, '--out', out, '--threads', '1']);
  const stem = path.basename(scan, '.ply');
  return JSON.parse(fs.readFileSync(path.join(out, stem + '.metrics.json'), 'utf8'));
}

async function main() {
  support.requireExampleData();
  const started = process.hrtime.bigint();
  const folder = support.temporaryFolder('varen-annotate');
  const shipped = path.join(support.examples, 'horse_000', 'prototype');
  const scan = path.join(folder, 'scan.ply');
  fs.copyFileSync(path.join(shipped, 'scan.ply'), scan);
  const shippedFile = path.join(shipped, 'scan.landmarks.json');
  const shippedLandmarks = JSON.parse(fs.readFileSync(shippedFile, 'utf8'));
  const toMm = shippedLandmarks.units === 'mm' ? 1 : 1000;

  const server = await support.startAnnotate([scan]);
  const base = server.url.replace(/\/\?token=.*/, '');
  const token = server.url.replace(/.*token=/, '');
  const browser = await support.launchBrowser();
  try {
    await checkRefusals(base, token, scan);

    const page = await support.offlinePage(browser, (url) => url.startsWith(base + '/'));
    const opened = process.hrtime.bigint();
    await page.goto(server.url);
    await page.waitForFunction(() => window.annotate && window.annotate.loadedMs !== null, {timeout: 20000});
    console.log('ok - page open and drawn in ' + support.seconds(opened).toFixed(2) + ' s');
    const points = await page.evaluate(() => window.annotate.points.length / 3);
    assert.equal(points, plyVertexCount(scan));
    assert.ok((await page.$eval('#status', (e) => e.textContent)).startsWith(points + ' points'));
    const pixels = await support.drawnPixels(page, await page.$('#canvas'));
    assert.ok(pixels.drawn > 0.02 * pixels.total, 'the point cloud is not drawn: ' + JSON.stringify(pixels));
    console.log('ok - ' + points + ' points, ' + pixels.drawn + ' of ' + pixels.total + ' canvas pixels drawn');
    assert.ok((await page.$eval('#missing', (e) => e.textContent)).startsWith('Missing (13)'));

    // A known scan point: the highest (an ear tip), which nothing hides from above.
    const known = await page.evaluate(() => {
      const p = window.annotate.points;
      let best = 0;
      for (let i = 0; i < p.length; i += 3) if (p[i + 1] > p[best + 1]) best = i;
      let spacing = Infinity;
      for (let i = 0; i < p.length; i += 3) {
        const d = Math.hypot(p[i] - p[best], p[i + 1] - p[best + 1], p[i + 2] - p[best + 2]);
        if (i !== best && d < spacing) spacing = d;
      }
      return {point: [p[best], p[best + 1], p[best + 2]], spacing: spacing};
    });
    await page.click('tr[data-name="lear_tip"]');
    await support.clickScanPoint(page, known.point, known.spacing);
    const placed = await page.evaluate(() => window.annotate.placed[0].lear_tip);
    const offset = Math.hypot(...placed.map((c, i) => c - known.point[i]));
    assert.ok(offset <= known.spacing, 'the click placed lear_tip ' + offset + ' mm from the clicked point (spacing ' +
                                           known.spacing + ' mm)');
    console.log('ok - a click on a scan point places the landmark ' + offset.toFixed(2) + ' mm from it');

    // Every shipped landmark, clicked where it is drawn.
    for (const [name, point] of Object.entries(shippedLandmarks.landmarks)) {
      await page.click('tr[data-name="' + name + '"]');
      await support.clickScanPoint(page, point.map((c) => c * toMm), kClickSlackMm);
    }
    assert.equal(await page.$eval('#missing', (e) => e.textContent), 'All 13 landmarks placed.');
    assert.deepEqual(await page.evaluate(() => [...window.annotate.unsaved]), [0]);
    await page.click('#save');
    await page.waitForFunction(() => document.getElementById('message').textContent.startsWith('Saved'));
    assert.equal(await page.evaluate(() => window.annotate.unsaved.size), 0);
    const written = path.join(folder, 'scan.landmarks.json');
    const saved = JSON.parse(fs.readFileSync(written, 'utf8'));
    assert.equal(saved.units, 'mm');
    let worst = 0;
    for (const [name, point] of Object.entries(shippedLandmarks.landmarks)) {
      const off = Math.hypot(...saved.landmarks[name].map((c, i) => c - point[i] * toMm));
      worst = Math.max(worst, off);
      if (process.env.VAREN_VERBOSE) console.log('  ' + name + ': ' + off.toFixed(1) + ' mm');
    }
    console.log('ok - 13 landmarks clicked and saved to ' + written + '; farthest from the shipped one: ' +
                worst.toFixed(1) + ' mm');

    // An unknown name posted by the page: refused, the error shown, the file kept as it was.
    const before = fs.readFileSync(written, 'utf8');
    await page.evaluate(() => (window.annotate.placed[0].hoof_of_doom = [0, 0, 0]));
    await page.click('#save');
    await page.waitForFunction(() => document.getElementById('error').textContent.includes('hoof_of_doom'));
    assert.ok((await page.$eval('#error', (e) => e.textContent)).includes('not a landmark'));
    assert.equal(fs.readFileSync(written, 'utf8'), before);
    console.log('ok - an unknown landmark name is refused and the error shown in the page');
    assert.deepEqual(page.refusedRequests, []);
    assert.deepEqual(page.pageErrors, []);

    // The saved file against the shipped one, each fitted by `varen fit` on the cleaned scan.
    const cleaned = path.join(folder, 'prototype.ply');
    support.runVaren(['clean', scan, '--out', cleaned, '--units', 'mm']);
    const clicked = fitMetrics(folder, cleaned, written, path.join(folder, 'fit-clicked'));
    const reference = fitMetrics(folder, cleaned, shippedFile, path.join(folder, 'fit-shipped'));
    const report = (m) => 'scan-to-mesh ' + m.scan_to_mesh_mm.mean.toFixed(3) + ' mm, mesh-to-scan ' +
                          m.mesh_to_scan_mm.mean.toFixed(3) + ' mm';
    console.log('ok - varen fit accepts the saved file: clicked ' + report(clicked) + '; shipped ' + report(reference));
    assert.ok(Math.abs(clicked.scan_to_mesh_mm.mean - reference.scan_to_mesh_mm.mean) < kFitAgreementMm);
    assert.ok(Math.abs(clicked.mesh_to_scan_mm.mean - reference.mesh_to_scan_mm.mean) < kFitAgreementMm);
    // Both fits against the simulated horse's true mesh (the model's topology), and each other.
    const truth = plyVertices(path.join(support.examples, 'ground-truth', 'horse_000', 'prototype', 'scan.mesh.ply'));
    const clickedMesh = plyVertices(path.join(folder, 'fit-clicked', 'prototype.ply'));
    const shippedMesh = plyVertices(path.join(folder, 'fit-shipped', 'prototype.ply'));
    const clickedError = meanVertexErrorMm(clickedMesh, truth), shippedError = meanVertexErrorMm(shippedMesh, truth);
    console.log('ok - vertex error against the true mesh: clicked ' + clickedError.toFixed(2) + ' mm, shipped ' +
                shippedError.toFixed(2) + ' mm; between the two fits ' +
                meanVertexErrorMm(clickedMesh, shippedMesh).toFixed(2) + ' mm');
    assert.ok(clickedError < shippedError + kVertexErrorAgreementMm);
  } finally {
    await browser.close();
    server.child.kill();
  }
  fs.rmSync(folder, {recursive: true, force: true});
  console.log('annotate browser test passed in ' + support.seconds(started).toFixed(1) + ' s');
}

main().catch((error) => {
  console.error('FAILED: ' + (error.stack || error));
  process.exit(1);
});
