// report.html of `rovbench suite run` in headless Chromium (playwright-core): the page is one
// self-contained file, so it is opened from disk and must render its scorecard and every plot
// without a single request beyond the file itself, and without console errors.
//
//   ROVBENCH=/path/to/rovbench [CHROMIUM=/usr/bin/chromium] [ROVBENCH_ARTIFACTS=dir] npm test
//
// The screenshot goes to ROVBENCH_ARTIFACTS (default web/test-artifacts) as suite_report.png.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));
const ROVBENCH = process.env.ROVBENCH;
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const ARTIFACTS = path.resolve(process.env.ROVBENCH_ARTIFACTS || path.join(here, '..', 'test-artifacts'));
const SCENARIOS = ['book_task', 'lost_thruster'];
const PLOTS = ['trajectory', 'depth', 'error', 'heading', 'commands'];
const SUITE_RUN_MS = 120_000;

// No WebGL here: the page is HTML and inline SVG, so the plain software rasteriser is enough.
const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

test('suite report: the scorecard and every plot render from the file alone', { timeout: 200_000 }, async (t) => {
  if (!ROVBENCH) {
    t.skip('ROVBENCH is not set: point it at the rovbench binary to run the suite report test');
    return;
  }
  const outDir = fs.mkdtempSync(path.join(os.tmpdir(), 'rovbench-suite-report-'));
  let browser;
  try {
    const args = ['suite', 'run', '--controller', 'pid-p', '--scenarios', SCENARIOS.join(','), '--out', outDir];
    const run = spawnSync(ROVBENCH, args, { encoding: 'utf8', timeout: SUITE_RUN_MS });
    assert.equal(run.error, undefined, `rovbench ${args.join(' ')}: ${run.error}`);
    assert.equal(run.status, 0, `rovbench ${args.join(' ')} exited ${run.status}\n${run.stdout}${run.stderr}`);
    const report = path.join(outDir, 'report.html');
    assert.ok(fs.existsSync(report), `rovbench ${args.join(' ')} wrote no ${report}`);
    const reportUrl = pathToFileURL(report).href;

    browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: CHROMIUM_ARGS });
    const context = await browser.newContext({ viewport: { width: 1400, height: 900 } });
    // The page's Content-Security-Policy already blocks any load; this route refuses whatever would
    // still leave for the network, and the request log below records both, so that a page needing
    // more than its file fails here rather than renders from a cache or the web.
    const requests = [];
    const refused = [];
    await context.route('**/*', (route) => {
      const url = route.request().url();
      if (url === reportUrl) return route.continue();
      refused.push(url);
      return route.abort('blockedbyclient');
    });
    const page = await context.newPage();
    page.on('request', (req) => requests.push(req.url()));
    const pageErrors = [];
    const consoleErrors = [];
    page.on('pageerror', (err) => pageErrors.push(String(err)));
    // A Content-Security-Policy violation (something the page tried to load) is a console error too.
    page.on('console', (msg) => msg.type() === 'error' && consoleErrors.push(msg.text()));

    const response = await page.goto(reportUrl, { waitUntil: 'load' });
    assert.ok(response === null || response.ok(), `loading ${reportUrl} failed`);

    // One scorecard row per scenario (in the suite's order, which the test does not assume), each
    // as wide as the header and linking to its section.
    const rows = await page.$$eval('#scorecard tbody tr[data-scenario]', (trs) =>
      trs.map((tr) => ({ name: tr.dataset.scenario, cells: tr.cells.length, link: tr.querySelector('a')?.hash })),
    );
    assert.deepEqual(rows.map((r) => r.name).sort(), [...SCENARIOS].sort());
    const headers = await page.$$eval('#scorecard thead th', (ths) => ths.length);
    for (const r of rows) {
      assert.equal(r.cells, headers, `row ${r.name} has ${r.cells} cells for ${headers} headers`);
      assert.equal(r.link, `#scenario-${r.name}`);
    }
    assert.match(await page.textContent('#overall-score'), /^\d+\.\d$/);

    // Each scenario's section: the five plots, or the sentence saying why there are none.
    for (const name of SCENARIOS) {
      const section = await page.$(`section#scenario-${name}`);
      assert.ok(section, `no section for ${name}`);
      const kinds = await section.$$eval('svg.plot', (svgs) => svgs.map((s) => s.dataset.plot));
      const noData = await section.$$eval('p.nodata', (ps) => ps.map((p) => p.textContent));
      if (kinds.length === 0) {
        assert.equal(noData.length, 1, `${name}: neither plots nor a reason`);
        assert.match(noData[0], /^no data \(/);
      } else {
        assert.deepEqual(kinds, PLOTS, `${name}: plots`);
      }
    }
    // The book's task succeeds with the tuned PID-P, so at least its plots are there.
    assert.equal(await page.$$eval('#scenario-book_task svg.plot', (s) => s.length), PLOTS.length);

    // Every plot is laid out with a size, has a title, and draws at least one non-empty polyline
    // inside its own box.
    const plots = await page.$$eval('svg.plot', (svgs) =>
      svgs.map((svg) => {
        const box = svg.getBoundingClientRect();
        const lines = [...svg.querySelectorAll('polyline')];
        const drawn = lines.filter((l) => {
          const b = l.getBoundingClientRect();
          return l.points.numberOfItems >= 2 && b.left >= box.left - 1 && b.right <= box.right + 1 &&
            b.top >= box.top - 1 && b.bottom <= box.bottom + 1;
        });
        return {
          section: svg.closest('section')?.id,
          kind: svg.dataset.plot,
          width: box.width,
          height: box.height,
          title: svg.querySelector(':scope > title')?.textContent ?? '',
          polylines: lines.length,
          drawn: drawn.length,
          ticks: svg.querySelectorAll('.ticks text').length,
          legend: svg.querySelectorAll('.legend text').length,
        };
      }),
    );
    assert.ok(plots.length >= PLOTS.length);
    for (const p of plots) {
      const what = `${p.section} ${p.kind}`;
      assert.ok(p.width > 100 && p.height > 50, `${what}: box ${p.width} x ${p.height}`);
      assert.notEqual(p.title, '', `${what}: no title`);
      assert.ok(p.drawn >= 1, `${what}: ${p.polylines} polylines, none drawn inside the plot`);
      assert.equal(p.drawn, p.polylines, `${what}: a polyline outside its plot`);
      assert.ok(p.ticks >= 4, `${what}: ${p.ticks} tick labels`);
      assert.ok(p.legend >= 1, `${what}: no legend`);
    }

    await page.screenshot({ path: path.join(artifactsDir(), 'suite_report.png'), fullPage: true });

    assert.deepEqual(refused, [], 'the page asked for more than its own file');
    assert.deepEqual(requests, [reportUrl]);
    assert.deepEqual(pageErrors, []);
    assert.deepEqual(consoleErrors, []);
  } finally {
    await browser?.close();
    fs.rmSync(outDir, { recursive: true, force: true });
  }
});

function artifactsDir() {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  return ARTIFACTS;
}
