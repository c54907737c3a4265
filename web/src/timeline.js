// Replay time: the play/pause button, the range slider (one step per sample), the speed choice,
// and the interpolation of a result at any time in between samples.
import { angleDelta } from './frames.js';

/** Index i with t[i] <= time < t[i+1], clamped to the ends (t ascending). */
export function sampleIndex(t, time) {
  if (!(time > t[0])) return 0;
  if (time >= t[t.length - 1]) return t.length - 1;
  let lo = 0;
  let hi = t.length - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[mid] <= time) lo = mid;
    else hi = mid;
  }
  return lo;
}

/**
 * The result at `time`: positions and thrust linearly, angles the short way round (so psi going
 * through +-pi does not spin the ROV the long way for one frame).
 */
export function interpolate(result, time) {
  const { t } = result;
  const i = sampleIndex(t, time);
  const j = Math.min(i + 1, t.length - 1);
  const f = j > i && t[j] > t[i] ? Math.min(Math.max((time - t[i]) / (t[j] - t[i]), 0), 1) : 0;
  const lerp = (s) => s[i] + (s[j] - s[i]) * f;
  const pose = result.eta.map((s, k) => (k < 3 ? lerp(s) : s[i] + angleDelta(s[i], s[j]) * f));
  return { index: i, fraction: f, pose, thrust: result.thrust.map(lerp) };
}

export function createTimeline(result, { onTime }) {
  const play = document.getElementById('play');
  const slider = document.getElementById('timeline');
  const speedSelect = document.getElementById('speed');
  const readout = document.getElementById('time');
  const { t } = result;
  const t0 = t[0];
  const t1 = t[t.length - 1];
  const end = t1.toFixed(2);

  slider.min = '0';
  slider.max = String(t.length - 1);
  slider.step = '1';
  document.getElementById('timeline-bar').hidden = false;

  let time = t0;
  let playing = false;
  let lastFrame = null;

  const show = (newTime, fromSlider = false) => {
    time = Math.min(Math.max(newTime, t0), t1);
    if (!fromSlider) slider.value = String(sampleIndex(t, time));
    readout.textContent = `${time.toFixed(2)} s / ${end} s`;
    onTime(time);
  };

  const setPlaying = (on) => {
    playing = on;
    lastFrame = null;
    play.textContent = on ? '❚❚ Pause' : '▶ Play';
    play.setAttribute('aria-label', on ? 'Pause' : 'Play');
  };

  play.addEventListener('click', () => {
    if (!playing && time >= t1) show(t0); // play again from the start once at the end
    setPlaying(!playing);
  });
  // 'input' fires continuously while dragging, so scrubbing moves everything at once.
  slider.addEventListener('input', () => show(t[Number(slider.value)] ?? t0, true));
  // Arrow keys on the focused slider step a sample; Space toggles playback elsewhere.
  window.addEventListener('keydown', (e) => {
    if (e.code === 'Space' && e.target === document.body) {
      e.preventDefault();
      play.click();
    }
  });

  show(t0);

  return {
    get time() {
      return time;
    },
    seek: (newTime) => show(newTime),
    /** Called once per animation frame with its timestamp (ms). */
    tick(now) {
      if (!playing) return;
      if (lastFrame !== null) {
        // Clamp the step: after a hidden tab returns, rAF's gap would jump the replay ahead.
        const dt = Math.min((now - lastFrame) / 1000, 0.25);
        show(time + dt * Number(speedSelect.value));
        if (time >= t1) setPlaying(false);
      }
      lastFrame = now;
    },
  };
}
