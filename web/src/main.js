// Entry point: asks the server which mode it is in, then starts the replay or the live page.
// Any failure before the first frame ends in the error view, never in a blank page.
import './style.css';
import { getJson } from './api.js';
import { showErrorView } from './ui.js';
import { startReplay } from './replay.js';
import { startLive } from './live.js';

// Test hooks (the browser tests rely on these names; see tests/viewer.test.mjs).
const hooks = {
  ready: false,
  mode: null,
  error: null,
  frames: 0,
  time: () => NaN,
  pose: () => null,
  seek: () => {},
  tether: () => null, // replay: { type, parent, visible, points } of the tether line, null without one
  last: () => null,
};
window.rovbench = hooks;

function fail(err, heading) {
  const message = err?.message || String(err); // ApiError messages are written for the user
  hooks.error = message;
  showErrorView(message, heading);
}

/** One requestAnimationFrame loop for the whole page; `frame` returns whether it rendered. */
function runLoop(frame, isReady) {
  const step = (now) => {
    try {
      if (frame(now)) {
        hooks.frames++;
        if (!hooks.ready && isReady()) hooks.ready = true;
      }
    } catch (err) {
      fail(err, 'The viewer stopped');
      throw err;
    }
    if (!hooks.error) requestAnimationFrame(step);
  };
  requestAnimationFrame(step);
}

async function start() {
  const session = await getJson('/api/session');
  hooks.mode = session.mode === 'live' ? 'live' : 'view';
  const title = session.title || 'rovbench';
  document.title = title;
  document.getElementById('title').textContent = title;
  document.getElementById('version').textContent = session.version ? `rovbench ${session.version}` : '';
  document.getElementById('mode-badge').textContent = hooks.mode === 'live' ? 'live' : 'replay';
  document.body.dataset.mode = hooks.mode;

  const vehicle = await getJson('/api/vehicle');
  const page = hooks.mode === 'live' ? startLive(vehicle) : startReplay(vehicle, await getJson('/api/result'));
  Object.assign(hooks, page.hooks);
  document.getElementById('loading').remove();
  runLoop(page.frame, page.isReady);
}

start().catch((err) => fail(err, hooks.mode === 'live' ? 'Cannot start the live view' : 'Cannot show this result'));
