// End-to-end tests of the browser page against the real `rovbench view|live` server, in headless
// Chromium driven by playwright-core.
//
//   ROVBENCH=/path/to/rovbench [CHROMIUM=/usr/bin/chromium] [ROVBENCH_ARTIFACTS=dir] npm test
//
// The page must have been built into the directory the binary serves (the C++ build does that).
// Screenshots go to ROVBENCH_ARTIFACTS (default web/test-artifacts).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));
const ROVBENCH = process.env.ROVBENCH;
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const ARTIFACTS = path.resolve(process.env.ROVBENCH_ARTIFACTS || path.join(here, '..', 'test-artifacts'));
const SERVER_START_MS = 20_000;
const READY_MS = 20_000;

if (!ROVBENCH) throw new Error('set ROVBENCH to the path of the rovbench binary');
fs.mkdirSync(ARTIFACTS, { recursive: true });

const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  // WebGL without a GPU: ANGLE on the SwiftShader software Vulkan device. Chromium would fall back
  // to it by itself today, but that fallback is deprecated; asking for it keeps the tests stable.
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
];

let browser;
let workDir;
const servers = new Set();

before(async () => {
  workDir = fs.mkdtempSync(path.join(os.tmpdir(), 'rovbench-web-test-'));
  browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: CHROMIUM_ARGS });
  const page = await browser.newPage();
  const webgl = await page.evaluate(() => Boolean(document.createElement('canvas').getContext('webgl2')));
  await page.close();
  assert.ok(webgl, `WebGL2 is not available in ${CHROMIUM} with ${CHROMIUM_ARGS.join(' ')}`);
});

after(async () => {
  await browser?.close();
  for (const s of servers) s.kill('SIGKILL');
  if (workDir) fs.rmSync(workDir, { recursive: true, force: true });
});

// A server still running when the test process dies for any reason must not outlive it.
process.on('exit', () => {
  for (const s of servers) s.kill('SIGKILL');
});

/** Starts `rovbench ARGS...` and resolves with its URL once it prints the "serving" line. */
function startServer(args) {
  return new Promise((resolve, reject) => {
    const proc = spawn(ROVBENCH, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    servers.add(proc);
    let stdout = '';
    let stderr = '';
    const timer = setTimeout(() => {
      stop();
      reject(new Error(`rovbench ${args.join(' ')} printed no URL within ${SERVER_START_MS} ms\n${stdout}${stderr}`));
    }, SERVER_START_MS);
    const stop = async () => {
      clearTimeout(timer);
      if (proc.exitCode === null && proc.signalCode === null) {
        const exited = new Promise((r) => proc.once('exit', r));
        proc.kill('SIGTERM');
        const killer = setTimeout(() => proc.kill('SIGKILL'), 3000);
        await exited;
        clearTimeout(killer);
      }
      servers.delete(proc);
    };
    proc.stdout.on('data', (chunk) => {
      stdout += chunk;
      const m = stdout.match(/rovbench: serving (http:\/\/\S+?\/)/);
      if (m) {
        clearTimeout(timer);
        resolve({ url: m[1], proc, stop });
      }
    });
    proc.stderr.on('data', (chunk) => (stderr += chunk));
    proc.once('exit', (code, signal) => {
      clearTimeout(timer);
      reject(new Error(`rovbench ${args.join(' ')} exited (${code ?? signal}) before serving\n${stdout}${stderr}`));
    });
    proc.once('error', reject);
  });
}

/** Runs `body(server)` with a server that is stopped afterwards, pass or fail. */
async function withServer(args, body) {
  const server = await startServer(args);
  try {
    return await body(server);
  } finally {
    await server.stop();
  }
}

/** A page that records uncaught exceptions and console errors, for the test to assert on. */
async function openPage() {
  const page = await browser.newPage({ viewport: { width: 1400, height: 850 } });
  const problems = { pageErrors: [], consoleErrors: [] };
  page.on('pageerror', (err) => problems.pageErrors.push(String(err)));
  page.on('console', (msg) => msg.type() === 'error' && problems.consoleErrors.push(msg.text()));
  return { page, problems };
}

const waitReady = (page) =>
  page.waitForFunction(() => window.rovbench && (window.rovbench.ready || window.rovbench.error), null, { timeout: READY_MS });

const shot = (page, name) => page.screenshot({ path: path.join(ARTIFACTS, `${name}.png`) });

/** A short closed-loop run (pid-p to x = y = 2 m) written by the binary itself. */
function closedLoopCsv(name = 'closed_loop.csv', duration = 20) {
  const file = path.join(workDir, name);
  if (!fs.existsSync(file)) execFileSync(ROVBENCH, ['control', '--duration', String(duration), '--out', file, '--quiet']);
  return file;
}

/** Runs `action` and waits until the page has rendered a frame after it (the page renders on change). */
async function afterFrame(page, action) {
  const frames = await page.evaluate(() => window.rovbench.frames);
  await action();
  await page.waitForFunction((n) => window.rovbench.frames > n, frames, { timeout: 5000 });
}

const wrap = (a) => Math.atan2(Math.sin(a), Math.cos(a));

test('replay: a closed-loop result is drawn', { timeout: 40_000 }, async () => {
  await withServer(['view', closedLoopCsv(), '--port', '0'], async ({ url }) => {
    const { page, problems } = await openPage();
    await page.goto(url);
    await waitReady(page);
    assert.equal(await page.evaluate(() => window.rovbench.error), null);
    assert.equal(await page.evaluate(() => window.rovbench.mode), 'view');
    assert.equal(await page.locator('#error').count(), 0);
    assert.equal(await page.locator('#plots canvas').count() >= 5, true, 'the five time plots exist');

    // Not blank: copy the WebGL canvas into a 2D one and look at its pixels. A cleared canvas
    // (background colour only) has 1 colour and 0 variance; the drawn scene has hundreds of
    // colours (grid, ROV, fog, lines). Thresholds: > 50 colours, luminance std > 8 (0..255).
    const stats = await page.evaluate(() => {
      const gl = document.querySelector('#view canvas');
      const c = document.createElement('canvas');
      c.width = gl.width;
      c.height = gl.height;
      const g = c.getContext('2d');
      g.drawImage(gl, 0, 0);
      const { data } = g.getImageData(0, 0, c.width, c.height);
      const colours = new Set();
      let sum = 0;
      let sum2 = 0;
      const n = data.length / 4;
      for (let i = 0; i < data.length; i += 4) {
        colours.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
        const y = 0.2126 * data[i] + 0.7152 * data[i + 1] + 0.0722 * data[i + 2];
        sum += y;
        sum2 += y * y;
      }
      return { colours: colours.size, std: Math.sqrt(sum2 / n - (sum / n) ** 2), width: c.width, height: c.height };
    });
    assert.ok(stats.width > 100 && stats.height > 100, `canvas is ${stats.width}x${stats.height}`);
    assert.ok(stats.colours > 50, `only ${stats.colours} distinct colours: the 3D view looks blank`);
    assert.ok(stats.std > 8, `luminance std ${stats.std.toFixed(2)}: the 3D view looks blank`);
    assert.equal(await page.evaluate(() => window.rovbench.tether()), null, 'no tether line without tether columns');
    await shot(page, 'replay');
    assert.deepEqual(problems.pageErrors, []);
    assert.deepEqual(problems.consoleErrors, []);
    await page.close();
  });
});

test('timeline: scrubbing moves the ROV to the data', { timeout: 40_000 }, async () => {
  await withServer(['view', closedLoopCsv(), '--port', '0'], async ({ url }) => {
    const result = await (await fetch(new URL('api/result', url))).json();
    const { page, problems } = await openPage();
    await page.goto(url);
    await waitReady(page);

    const n = result.t.length;
    const poses = [];
    for (const [k, index] of [Math.floor(n * 0.2), Math.floor(n * 0.7)].entries()) {
      // The real control: set the slider and fire 'input', as a drag does.
      await afterFrame(page, () =>
        page.$eval(
          '#timeline',
          (el, v) => {
            el.value = v;
            el.dispatchEvent(new Event('input', { bubbles: true }));
          },
          String(index),
        ),
      );
      const time = await page.evaluate(() => window.rovbench.time());
      const pose = await page.evaluate(() => window.rovbench.pose());
      assert.equal(time, result.t[index], 'one slider step is one sample');
      // Tolerance 1e-4 m and 1e-4 rad: three.js keeps doubles, the GPU float32, far below this.
      for (let j = 0; j < 6; j++) {
        const want = result.eta[j][index];
        const diff = j < 3 ? pose[j] - want : wrap(pose[j] - want); // angles read back in (-pi, pi]
        assert.ok(Math.abs(diff) < 1e-4, `sample ${index}, eta[${j}]: drawn ${pose[j]}, data ${want}`);
      }
      assert.match(await page.locator('#time').textContent(), new RegExp(`^${result.t[index].toFixed(2)} s`));
      poses.push(pose);
      await shot(page, `timeline-${k + 1}`);
    }
    // The two times are 10 s apart in a 2 m manoeuvre: the positions differ by far more than 1 cm.
    const moved = Math.hypot(poses[1][0] - poses[0][0], poses[1][1] - poses[0][1], poses[1][2] - poses[0][2]);
    assert.ok(moved > 0.01, `the ROV moved only ${moved} m between the two times`);

    // Play from the start at 2x for about a second, then pause: time advances by ~2 s of the 20 s run.
    // A busy machine renders this page (software WebGL) at a few frames per second, and each frame
    // moves the replay by at most 0.25 s of wall time times the speed; a click there takes several
    // frames too (Chromium handles the mouse move, down and up between frames). At 10x a slow run
    // reached the end before the pause click landed, and that click started it again from 0. At 2x
    // the end is 40 frames or more away, so only > 0.5 s and < the end are asserted.
    await page.$eval('#timeline', (el) => {
      el.value = '0';
      el.dispatchEvent(new Event('input', { bubbles: true }));
    });
    await page.selectOption('#speed', '2');
    await page.click('#play');
    await page.waitForTimeout(1000);
    await page.click('#play');
    const played = await page.evaluate(() => window.rovbench.time());
    assert.equal(await page.getAttribute('#play', 'aria-label'), 'Play', 'the second click paused');
    assert.ok(played > 0.5 && played < result.t[n - 1], `playback reached t = ${played} s after 1 s at 2x`);
    await page.waitForTimeout(200);
    assert.equal(await page.evaluate(() => window.rovbench.time()), played, 'pause stops the clock');

    assert.deepEqual(problems.pageErrors, []);
    assert.deepEqual(problems.consoleErrors, []);
    await page.close();
  });
});

/**
 * The closed-loop run with what a tethered plant with thruster models adds: K = 3 tether nodes
 * (positions and velocities) on a sagging line from an anchor to the vehicle, and F1_N..Fn_N.
 */
function tetherCsv() {
  const file = path.join(workDir, 'tether_run.csv');
  const lines = fs.readFileSync(closedLoopCsv(), 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  const col = (name) => header.indexOf(name);
  const thrusters = header.filter((h) => /^u\d+$/.test(h)).length;
  const K = 3;
  const anchor = [-5, 1, -3];
  const extra = [];
  for (let k = 1; k <= K; k++) for (const c of ['x', 'y', 'z', 'vx', 'vy', 'vz']) extra.push(`tether${k}_${c}`);
  for (let i = 1; i <= thrusters; i++) extra.push(`F${i}_N`);
  const rows = lines.slice(1).map((line) => {
    const cells = line.split(',');
    const rov = ['x', 'y', 'z'].map((c) => Number(cells[col(c)]));
    const more = [];
    for (let k = 1; k <= K; k++) {
      const s = k / (K + 1);
      const p = anchor.map((a, c) => a + (rov[c] - a) * s);
      p[2] += 0.5 * Math.sin(Math.PI * s); // sag
      more.push(...p, 0, 0, 0);
    }
    for (let i = 1; i <= thrusters; i++) more.push(0.3 * Number(cells[col(`u${i}`)]));
    return [...cells, ...more.map(String)].join(',');
  });
  fs.writeFileSync(file, [[...header, ...extra].join(','), ...rows].join('\n') + '\n');
  return { file, K };
}

test('replay: a run with tether columns draws the tether to the vehicle', { timeout: 40_000 }, async () => {
  const { file, K } = tetherCsv();
  await withServer(['view', file, '--port', '0'], async ({ url }) => {
    const result = await (await fetch(new URL('api/result', url))).json();
    const n = result.t.length;
    assert.equal(result.tether.length, n, 'one tether entry per sample');
    assert.equal(result.tether[0].length, K, 'K nodes per sample');
    const { page, problems } = await openPage();
    await page.goto(url);
    await waitReady(page);
    assert.equal(await page.evaluate(() => window.rovbench.error), null);

    const index = Math.floor(n * 0.6);
    await afterFrame(page, () => page.evaluate((t) => window.rovbench.seek(t), result.t[index]));
    const tether = await page.evaluate(() => window.rovbench.tether());
    const pose = await page.evaluate(() => window.rovbench.pose());
    assert.equal(tether.type, 'Line');
    assert.equal(tether.parent, 'ned-root', 'in the NED root, as the ROV is');
    assert.ok(tether.visible);
    assert.equal(tether.points.length, K + 1, 'the K nodes, then the vehicle');
    // Float32 buffer and 7-digit JSON: 1e-4 m, as for the pose.
    for (let k = 0; k < K; k++) {
      for (let c = 0; c < 3; c++) {
        const want = result.tether[index][k][c];
        assert.ok(Math.abs(tether.points[k][c] - want) < 1e-4, `node ${k + 1}[${c}]: drawn ${tether.points[k][c]}, data ${want}`);
      }
    }
    for (let c = 0; c < 3; c++) {
      assert.ok(Math.abs(tether.points[K][c] - pose[c]) < 1e-4, `the line ends at the drawn ROV (${c})`);
    }
    await shot(page, 'replay-tether');
    assert.deepEqual(problems.pageErrors, []);
    assert.deepEqual(problems.consoleErrors, []);
    await page.close();
  });
});

test('error page: a malformed result names the file and line', { timeout: 40_000 }, async () => {
  const good = fs.readFileSync(closedLoopCsv(), 'utf8').split('\n');
  const bad = path.join(workDir, 'broken_run.csv');
  const badLine = 5; // 1-based line in the file: header, then data rows
  const cells = good[badLine - 1].split(',');
  cells[1] = 'not-a-number'; // the x column
  good[badLine - 1] = cells.join(',');
  fs.writeFileSync(bad, good.slice(0, 20).join('\n') + '\n');

  // The server starts anyway and answers /api/result with a 4xx naming the file and line.
  const server = await startServer(['view', bad, '--port', '0']);
  try {
    const response = await fetch(new URL('api/result', server.url));
    assert.ok(response.status >= 400 && response.status < 500, `GET /api/result gave ${response.status}`);
    const { error } = await response.json();
    assert.match(error, /broken_run\.csv/, 'the server names the file');
    assert.match(error, new RegExp(`\\b${badLine}\\b`), 'the server names the line');

    const { page, problems } = await openPage();
    await page.goto(server.url);
    await page.waitForSelector('#error', { state: 'visible', timeout: READY_MS });
    const text = await page.locator('#error').textContent();
    assert.ok(text.includes(error), `#error shows the server's message: ${text}`);
    assert.match(text, /Cannot show this result/);
    assert.equal(await page.locator('#error').getAttribute('role'), 'alert');
    assert.equal(await page.evaluate(() => window.rovbench.ready), false);
    await shot(page, 'error');
    assert.deepEqual(problems.pageErrors, []);
    await page.close();

    // A network failure on the result gets the same error view, not a blank page.
    const second = await openPage();
    await second.page.route('**/api/result', (route) => route.abort('connectionrefused'));
    await second.page.goto(server.url);
    await second.page.waitForSelector('#error', { state: 'visible', timeout: READY_MS });
    assert.match(await second.page.locator('#error').textContent(), /Cannot reach the rovbench server/);
    assert.deepEqual(second.problems.pageErrors, []);
    await second.page.close();
  } finally {
    await server.stop();
  }
});

test('live: the keyboard flies the ROV and the simulator outlives a page', { timeout: 40_000 }, async () => {
  await withServer(['live', '--port', '0'], async ({ url, proc }) => {
    const { page, problems } = await openPage();
    await page.goto(url);
    await waitReady(page);
    assert.equal(await page.evaluate(() => window.rovbench.mode), 'live');
    await page.waitForSelector('#status:text("connected")');
    assert.ok(await page.locator('#timeline-bar').isHidden(), 'no timeline in live mode');

    const state = () => page.evaluate(() => window.rovbench.last());
    const hold = async (key, ms) => {
      await page.keyboard.down(key);
      await page.waitForTimeout(ms);
      await page.keyboard.up(key);
      await page.waitForTimeout(150); // let the last states of the push arrive
    };

    const s0 = await state();
    await hold('w', 1500);
    const s1 = await state();
    // Full surge for 1.5 s moves the 75 kg benchmark ROV tens of centimetres north; > 5 cm asserted.
    assert.ok(s1.eta[0] - s0.eta[0] > 0.05, `x went from ${s0.eta[0]} to ${s1.eta[0]}`);
    assert.ok(s1.nu[0] > s0.nu[0], `u went from ${s0.nu[0]} to ${s1.nu[0]}`);

    await hold('d', 1500);
    const s2 = await state();
    // Sway to starboard: east grows; > 2 cm asserted (sway has more drag and added mass than surge).
    assert.ok(s2.eta[1] - s1.eta[1] > 0.02, `y went from ${s1.eta[1]} to ${s2.eta[1]}`);
    // The drawn ROV and the last streamed state, read in one evaluation (the stream moves on between
    // two): the page poses the ROV on every state, so they agree to the replay test's 1e-4 m, far
    // below the > 5 cm surge and > 2 cm sway above, which a drawing frozen anywhere earlier misses.
    const { pose, latest } = await page.evaluate(() => ({ pose: window.rovbench.pose(), latest: window.rovbench.last() }));
    for (let c = 0; c < 3; c++) {
      assert.ok(Math.abs(pose[c] - latest.eta[c]) < 1e-4, `the drawn ROV follows the stream (${c}): drawn ${pose[c]}, state ${latest.eta[c]}`);
    }
    assert.ok(latest.eta[0] - s0.eta[0] > 0.05 && latest.eta[1] - s1.eta[1] > 0.02, 'still where the moves took it');
    await shot(page, 'live');
    assert.deepEqual(problems.pageErrors, []);
    assert.deepEqual(problems.consoleErrors, []);
    await page.close();

    // A second page after the first one closed: the server is still up and still streaming.
    await new Promise((r) => setTimeout(r, 300));
    assert.equal(proc.exitCode, null, 'rovbench live exited when its page closed');
    const second = await openPage();
    await second.page.goto(url);
    await waitReady(second.page);
    const ta = await second.page.evaluate(() => window.rovbench.last().t);
    await second.page.waitForTimeout(600);
    const tb = await second.page.evaluate(() => window.rovbench.last().t);
    assert.ok(tb > ta, `states stopped on the second page (t ${ta} then ${tb})`);
    assert.deepEqual(second.problems.pageErrors, []);
    await second.page.close();
  });
});
