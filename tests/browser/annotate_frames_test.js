// `varen annotate --frames` in a real browser on a tiny `varen register` run: only the flagged
// frame is offered, with its registration, a clicked landmark is saved as the frame's entry of the
// dataset's sequence landmarks.json (the other frame's entry untouched, number for number), and the
// command it prints re-runs exactly that frame.
'use strict';

const assert = require('node:assert/strict');
const childProcess = require('node:child_process');
const fs = require('node:fs');
const path = require('node:path');
const support = require('./browser_support');

async function main() {
  support.requireExampleData();
  const started = process.hrtime.bigint();
  const folder = support.temporaryFolder('varen-annotate-frames');
  const dataset = support.tinyDataset(folder);
  const out = path.join(folder, 'out');
  support.runVaren(['register', dataset, '--out', out, '--jobs', '1', '--threads', '2']);
  // The run flagged nothing on these clean frames: flag the second as `register` flags a frame.
  const sequence = path.join(out, 'horse_000', 'sequences', 'walk');
  const metricsFile = path.join(sequence, 'frame_000001', 'metrics.json');
  const metrics = JSON.parse(fs.readFileSync(metricsFile, 'utf8'));
  metrics.flags.push({name: 'missing_part', reason: 'no head'});
  fs.writeFileSync(metricsFile, JSON.stringify(metrics));

  const landmarksFile = path.join(dataset, 'horse_000', 'sequences', 'walk', 'landmarks.json');
  const original = JSON.parse(fs.readFileSync(landmarksFile, 'utf8'));
  const server = await support.startAnnotate(['--frames', sequence]);
  const browser = await support.launchBrowser();
  try {
    const printed = server.output();
    assert.ok(printed.includes('1 of 2 frames to annotate'), printed);
    const resume = /after saving, re-run those frames with:\n {2}(.*)\n/.exec(printed);
    assert.ok(resume && resume[1].endsWith('--resume'), printed);

    const page = await support.offlinePage(browser, (url) => url.startsWith(server.url.replace(/\/\?token=.*/, '/')));
    await page.goto(server.url);
    await page.waitForFunction(() => window.annotate && window.annotate.loadedMs !== null, {timeout: 20000});
    assert.equal(await page.$$eval('#scan option', (options) => options.length), 1);
    assert.ok((await page.$eval('#item-note', (e) => e.textContent)).includes('frame_000001'));
    assert.ok((await page.$eval('#item-note', (e) => e.textContent)).includes('missing_part: no head'));
    // The registration is drawn: with the scan hidden, the mesh still covers the horse.
    assert.equal(await page.$eval('#show-mesh', (e) => e.disabled), false);
    await page.click('#show-points');
    const mesh = await support.drawnPixels(page, await page.$('#canvas'));
    assert.ok(mesh.drawn > 0.02 * mesh.total, 'no registration drawn: ' + JSON.stringify(mesh));
    await page.click('#show-points');
    console.log('ok - only the flagged frame is offered, its registration drawn (' + mesh.drawn + ' pixels)');

    const top = await page.evaluate(() => {
      const p = window.annotate.points;
      let best = 0;
      for (let i = 0; i < p.length; i += 3) if (p[i + 1] > p[best + 1]) best = i;
      return [p[best], p[best + 1], p[best + 2]];
    });
    // frame_000001 has no landmarks yet (frame_000000 has its 13).
    assert.ok((await page.$eval('#missing', (e) => e.textContent)).startsWith('Missing (13)'));
    await page.click('tr[data-name="lear_tip"]');
    await support.clickScanPoint(page, top, 1e-3);
    await page.click('#save');
    await page.waitForFunction(() => document.getElementById('message').textContent.startsWith('Saved'));
    const saved = JSON.parse(fs.readFileSync(landmarksFile, 'utf8'));
    assert.deepEqual(Object.keys(saved.frames).sort(), ['frame_000000', 'frame_000001']);
    assert.deepEqual(saved.frames.frame_000000, original.frames.frame_000000, 'another frame\'s entry changed');
    const unit = saved.units === 'mm' ? 1 : 1000;
    const ear = saved.frames.frame_000001.lear_tip.map((c) => c * unit);
    assert.ok(Math.hypot(...ear.map((c, i) => c - top[i])) < 1e-3, 'saved ' + ear + ' for ' + top);
    console.log('ok - the landmark is saved as frame_000001 of ' + landmarksFile);
    assert.deepEqual(page.refusedRequests, []);
    assert.deepEqual(page.pageErrors, []);
  } finally {
    await browser.close();
    server.child.kill();
  }

  const resumed = childProcess.spawnSync('bash', ['-c', /after saving, re-run those frames with:\n {2}(.*)\n/.exec(
                                                           server.output())[1]], {encoding: 'utf8'});
  assert.equal(resumed.status, 0, resumed.stdout + resumed.stderr);
  const recomputed = JSON.parse(fs.readFileSync(path.join(out, 'summary.json'), 'utf8')).recomputed;
  assert.deepEqual(recomputed, [{item: 'horse_000/walk/frame_000001', reason: 'landmarks changed'}]);
  console.log('ok - the printed command re-runs only frame_000001 (landmarks changed)');
  fs.rmSync(folder, {recursive: true, force: true});
  console.log('annotate --frames browser test passed in ' + support.seconds(started).toFixed(1) + ' s');
}

main().catch((error) => {
  console.error('FAILED: ' + (error.stack || error));
  process.exit(1);
});
