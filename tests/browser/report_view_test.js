// The 3D views of `varen report` in a real browser (chromium headless, software WebGL): a tiny
// `varen register` run (one horse, its prototype and two frames of the example data) is reported,
// the page opens from file:// with every request outside the file refused, and each view of the
// worst and median frames draws its scan and its heat-mapped registration, each toggle changing it.
'use strict';

const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');
const support = require('./browser_support');

async function main() {
  support.requireExampleData();
  const started = process.hrtime.bigint();
  const folder = support.temporaryFolder('varen-report-view');
  const out = path.join(folder, 'out');
  support.runVaren(['register', support.tinyDataset(folder), '--out', out, '--jobs', '1', '--threads', '2']);
  support.runVaren(['report', out]);
  const report = path.join(out, 'report.html');
  console.log('ok - tiny run reported in ' + support.seconds(started).toFixed(1) + ' s (' +
              (fs.statSync(report).size / 1e6).toFixed(2) + ' MB)');

  const browser = await support.launchBrowser();
  try {
    const page = await support.offlinePage(browser, (url) => url === 'file://' + report);
    await page.goto('file://' + report);
    const views = await page.$$('div.view3d');
    assert.ok(views.length >= 1 && views.length <= 2, views.length + ' views for one sequence');
    for (const [i, view] of views.entries()) {
      await view.scrollIntoView();
      await page.waitForFunction((v) => v.viewer, {}, view);
      // The canvas is made anew whenever the view comes back on screen: look it up each time, once
      // the view is open again.
      // A loaded machine may screenshot a view before its first frame is on the canvas: read it
      // until two readings a quarter second apart agree.
      const drawn = async () => {
        await view.scrollIntoView();
        await page.waitForFunction((v) => v.viewer, {}, view);
        let last = await support.drawnPixels(page, await view.$('canvas'));
        for (let attempt = 0; attempt < 20; ++attempt) {
          await new Promise((resolve) => setTimeout(resolve, 250));
          const now = await support.drawnPixels(page, await view.$('canvas'));
          if (now.drawn === last.drawn) return now;
          last = now;
        }
        return last;
      };
      if (process.env.VAREN_VERBOSE) await (await view.$('canvas')).screenshot({path: '/tmp/varen-view-' + i + '.png'});
      const both = await drawn();
      assert.ok(both.drawn > 0.05 * both.total, 'view ' + i + ' is blank: ' + JSON.stringify(both));
      // The mesh hides most points behind it: without it, the points alone draw a different picture.
      await (await view.$('input.show-mesh')).click();
      const points = await drawn();
      await (await view.$('input.show-points')).click();
      const none = await drawn();
      if (process.env.VAREN_VERBOSE) await (await view.$('canvas')).screenshot({path: '/tmp/varen-view-none-' + i + '.png'});
      await (await view.$('input.show-mesh')).click();
      const mesh = await drawn();
      assert.ok(points.drawn > 0.02 * points.total && points.drawn !== both.drawn, 'scan alone: ' + points.drawn);
      assert.ok(none.drawn < 0.001 * none.total, 'nothing shown, yet ' + none.drawn + ' pixels drawn');
      assert.ok(mesh.drawn > 0.02 * mesh.total, 'mesh alone: ' + mesh.drawn);
      console.log('ok - view ' + i + ': ' + both.drawn + ' pixels drawn with scan and mesh, ' + points.drawn +
                  ' scan only, ' + mesh.drawn + ' mesh only');
    }
    assert.equal(await page.$$eval('figure img', (images) => images.length), views.length, 'still pictures kept');
    assert.deepEqual(page.refusedRequests, []);
    assert.deepEqual(page.pageErrors, []);
  } finally {
    await browser.close();
  }
  fs.rmSync(folder, {recursive: true, force: true});
  console.log('report view browser test passed in ' + support.seconds(started).toFixed(1) + ' s');
}

main().catch((error) => {
  console.error('FAILED: ' + (error.stack || error));
  process.exit(1);
});
