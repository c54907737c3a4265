// Stacked uPlot time plots with one synced cursor, a line at the current time on every plot,
// click-to-seek and (in replay) linked x zoom. The same group description drives the replay of
// a whole result and the scrolling window of a live run.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { RAD2DEG } from './frames.js';

const XYZ = ['#ff6b6b', '#6bff8e', '#6bb8ff']; // the colours of the N, E, D axes in the 3D view
const PALETTE = ['#ff6b6b', '#ffb86b', '#f2e35c', '#6bff8e', '#6bd6ff', '#b38bff', '#ff8bd8', '#d0d0d0'];
const LIVE_WINDOW_S = 30;
const CURSOR_REDRAW_MS = 33; // the cursor line follows playback at ~30 Hz; paths are not rebuilt

/**
 * The plot groups. Each series names where its samples live: `key` is a field of the result
 * (arrays) or of a live state message (numbers), with `ref` standing for the result's
 * "reference" and the live "setpoint".
 */
export function plotGroups({ names = {}, thrusters = 0, reference = false }) {
  const etaNames = names?.eta?.length === 6 ? names.eta : ['x', 'y', 'z', 'phi', 'theta', 'psi'];
  const nuNames = names?.nu?.length === 6 ? names.nu : ['u', 'v', 'w', 'p', 'q', 'r'];
  const uNames = names?.u?.length === thrusters ? names.u : Array.from({ length: thrusters }, (_, i) => `u${i + 1}`);
  const triple = (key, offset, labels, scale) =>
    [0, 1, 2].map((i) => ({ key, i: offset + i, label: labels[offset + i], color: XYZ[i], scale }));
  const refs = (offset, scale) =>
    reference
      ? [0, 1, 2].map((i) => ({ key: 'ref', i: offset + i, label: `${etaNames[offset + i]}_d`, color: XYZ[i], scale, dash: [6, 4] }))
      : [];
  const groups = [
    { title: 'position [m]', series: [...triple('eta', 0, etaNames, 1), ...refs(0, 1)] },
    { title: 'attitude [deg]', series: [...triple('eta', 3, etaNames, RAD2DEG), ...refs(3, RAD2DEG)] },
    { title: 'linear velocity [m/s]', series: triple('nu', 0, nuNames, 1) },
    { title: 'angular velocity [deg/s]', series: triple('nu', 3, nuNames, RAD2DEG) },
    {
      title: 'thruster commands [V]',
      series: uNames.map((label, i) => ({ key: 'u', i, label, color: PALETTE[i % PALETTE.length], scale: 1 })),
    },
  ];
  return groups.filter((g) => g.series.length > 0); // an experiment record may carry no commands
}

const AXIS_STYLE = {
  stroke: '#9fb3c8',
  grid: { stroke: 'rgba(255,255,255,0.07)' },
  ticks: { stroke: 'rgba(255,255,255,0.15)' },
};

// One fixed width for every y axis, so the stacked plots share one time axis on screen (the
// cursor lines line up); wide enough for labels like "-0.025" or "-100".
const Y_AXIS_WIDTH = 58;

const fieldOf = (source, key, live) => (key === 'ref' ? (live ? source.setpoint : source.reference) : source[key]);

function scaled(array, scale) {
  if (scale === 1) return array;
  const out = new Float64Array(array.length);
  for (let i = 0; i < array.length; i++) out[i] = array[i] * scale;
  return out;
}

export function createPlots(container, groups, { live = false, onSeek = () => {} } = {}) {
  container.replaceChildren();
  let cursorTime = NaN;
  let plots = [];
  let syncingScale = false;

  const cursorHook = (u) => {
    if (!Number.isFinite(cursorTime)) return;
    const x = Math.round(u.valToPos(cursorTime, 'x', true));
    const { left, top, width, height } = u.bbox;
    if (x < left || x > left + width) return;
    const ctx = u.ctx;
    ctx.save();
    ctx.setLineDash([]); // the context still carries the last series' dash pattern
    ctx.strokeStyle = 'rgba(255,255,255,0.85)';
    ctx.lineWidth = Math.max(1, uPlot.pxRatio);
    ctx.beginPath();
    ctx.moveTo(x + 0.5, top);
    ctx.lineTo(x + 0.5, top + height);
    ctx.stroke();
    ctx.restore();
  };

  // Replay: a drag zooms time on every plot at once. Live: the window scrolls by itself.
  const linkZoom = (u, key) => {
    if (key !== 'x' || syncingScale || live) return;
    syncingScale = true;
    const { min, max } = u.scales.x;
    for (const other of plots) if (other !== u) other.setScale('x', { min, max });
    syncingScale = false;
  };

  const liveRange = (u, min, max) => (max - min >= LIVE_WINDOW_S ? [max - LIVE_WINDOW_S, max] : [min, min + LIVE_WINDOW_S]);

  for (const group of groups) {
    const box = document.createElement('div');
    box.className = 'plot';
    const title = document.createElement('div');
    title.className = 'plot-title';
    title.textContent = group.title;
    box.append(title);
    container.append(box);
    const options = {
      width: 300,
      height: 120,
      scales: { x: live ? { time: false, range: liveRange } : { time: false } },
      cursor: { sync: { key: 'rovbench' }, drag: { x: !live, y: false }, points: { size: 5 } },
      legend: { live: true },
      axes: [
        { ...AXIS_STYLE, size: 28 },
        { ...AXIS_STYLE, size: Y_AXIS_WIDTH },
      ],
      series: [
        { label: 't [s]', value: (u, v) => (v == null ? '–' : v.toFixed(2)) },
        ...group.series.map((s) => ({
          label: s.label,
          stroke: s.color,
          width: s.dash ? 1 : 1.5,
          dash: s.dash,
          value: (u, v) => (v == null ? '–' : v.toPrecision(4)),
        })),
      ],
      hooks: { draw: [cursorHook], setScale: [linkZoom] },
    };
    const empty = [[], ...group.series.map(() => [])];
    const u = new uPlot(options, empty, box);
    // A click (not the end of a zoom drag) seeks to the time under the pointer.
    let downX = 0;
    u.over.addEventListener('mousedown', (e) => (downX = e.clientX));
    u.over.addEventListener('click', (e) => {
      if (Math.abs(e.clientX - downX) > 3) return;
      const t = u.posToVal(e.offsetX, 'x');
      if (Number.isFinite(t)) onSeek(t);
    });
    plots.push(u);
  }

  const resize = () => {
    const width = container.clientWidth;
    const each = Math.floor(container.clientHeight / plots.length);
    if (width <= 0 || each <= 0) return;
    for (const u of plots) {
      const chrome = u.root.parentElement.querySelector('.plot-title').offsetHeight + u.root.querySelector('.u-legend').offsetHeight;
      u.setSize({ width, height: Math.max(60, each - chrome - 6) });
    }
  };
  new ResizeObserver(resize).observe(container);

  let lastRedraw = 0;
  let pending = false;
  const redrawCursor = () => {
    pending = false;
    lastRedraw = performance.now();
    for (const u of plots) u.redraw(false);
  };

  const live_ = {
    t: [],
    columns: groups.map((g) => g.series.map(() => [])),
  };

  return {
    /** Replay: all samples at once (angles converted once here, not on every draw). */
    setResult(result) {
      groups.forEach((g, k) => {
        const data = [result.t, ...g.series.map((s) => scaled(fieldOf(result, s.key, false)[s.i], s.scale))];
        plots[k].setData(data);
      });
      resize();
    },

    /** Moves the time line; redraws at most every CURSOR_REDRAW_MS, but always draws the last one. */
    setTime(t) {
      if (t === cursorTime) return;
      cursorTime = t;
      if (pending) return;
      const wait = CURSOR_REDRAW_MS - (performance.now() - lastRedraw);
      if (wait <= 0) redrawCursor();
      else {
        pending = true;
        setTimeout(redrawCursor, wait);
      }
    },

    /** Live: appends one state message; call flushLive() to draw (the caller throttles it). */
    pushLive(state) {
      const { t } = live_;
      if (t.length && state.t < t[t.length - 1]) this.clearLive(); // the server restarted the run
      t.push(state.t);
      groups.forEach((g, k) =>
        g.series.forEach((s, j) => {
          const v = fieldOf(state, s.key, true)?.[s.i];
          live_.columns[k][j].push(Number.isFinite(v) ? v * s.scale : null);
        }),
      );
      // Keep a little more than the window so the left edge never shows a gap.
      const cut = t.findIndex((x) => x >= state.t - LIVE_WINDOW_S - 1);
      if (cut > 0) {
        t.splice(0, cut);
        for (const cols of live_.columns) for (const c of cols) c.splice(0, cut);
      }
      cursorTime = state.t;
    },

    clearLive() {
      live_.t.length = 0;
      for (const cols of live_.columns) for (const c of cols) c.length = 0;
    },

    flushLive() {
      groups.forEach((g, k) => plots[k].setData([live_.t, ...live_.columns[k]]));
    },

    resize,
  };
}
