// Live mode: the ROV follows the simulator's streamed state while the pilot flies it from the
// keyboard or a gamepad. The page only forwards the axes; what they mean (thruster commands or
// set-point motion) is the server's business.
import * as THREE from 'three';
import { createScene } from './scene.js';
import { createRov } from './rov.js';
import { createPlots, plotGroups } from './plots.js';
import { createLiveLink } from './socket.js';
import { createPilotInput } from './input.js';
import { readNedPose } from './frames.js';
import { bindCameraButton, showMessage, showPose } from './ui.js';

const TRAIL_POINTS = 10_000;
const PLOT_PERIOD_MS = 100; // live plots redraw at most ~10 Hz: setData rebuilds every path
// The axes the keys and sticks drive; roll and pitch stay 0 (self-righting vehicle).
const SHOWN_AXES = [
  [0, 'surge'],
  [1, 'sway'],
  [2, 'heave'],
  [5, 'yaw'],
];

function showAxes(axes) {
  document.getElementById('axes').replaceChildren(
    ...SHOWN_AXES.map(([i, name]) => {
      const span = document.createElement('span');
      span.className = axes[i] !== 0 ? 'axis active' : 'axis';
      span.textContent = `${name} ${axes[i] < 0 ? '−' : '+'}${Math.abs(axes[i]).toFixed(2)}`;
      return span;
    }),
  );
}

export function startLive(vehicle) {
  document.getElementById('live-bar').hidden = false;
  const world = createScene(document.getElementById('view'));
  const rov = createRov(vehicle);
  world.addRov(rov);
  world.frameRov();
  bindCameraButton(world);
  const trail = world.makeTrail(TRAIL_POINTS);

  // The seabed starts under a 10 m square and grows with the explored volume.
  const explored = new THREE.Box3(new THREE.Vector3(-5, -5, 0), new THREE.Vector3(5, 5, 0));
  world.setSeabed(explored);

  const makePlots = (thrusters) =>
    createPlots(document.getElementById('plots'), plotGroups({ thrusters, reference: true }), { live: true });
  let thrusters = vehicle.thrusters?.length ?? 0;
  let plots = makePlots(thrusters);

  let last = null;
  let firstState = false;
  let plotsDirty = false;
  let lastPlot = 0;
  const point = new THREE.Vector3();

  const status = document.getElementById('status');
  const setStatus = (connected) => {
    status.textContent = connected ? 'connected' : 'disconnected';
    status.className = `status ${connected ? 'connected' : 'disconnected'}`;
  };

  const link = createLiveLink({
    onStatus: setStatus,
    onServerError: (text) => showMessage(text),
    onHello(hello) {
      const what = hello.mode === 'controller' ? `controller ${hello.controller ?? ''}` : 'manual';
      const rate = Number.isFinite(hello.rate) ? ` · ${hello.rate}× real time` : '';
      document.getElementById('live-info').textContent = `${what}${rate}`;
      document.getElementById('subtitle').textContent = what;
      if (Number.isInteger(hello.thrusters) && hello.thrusters !== thrusters) {
        thrusters = hello.thrusters;
        plots = makePlots(thrusters);
      }
      world.setSetpoint(hello.setpoint ?? null);
    },
    onState(state) {
      if (!Array.isArray(state.eta) || state.eta.length < 6) return;
      if (last && state.t < last.t) trail.show(0); // reset: a new run starts at t = 0
      last = state;
      rov.setPose(state.eta);
      rov.setThrust(state.thrust);
      trail.push(state.eta[0], state.eta[1], state.eta[2]);
      world.setSetpoint(state.setpoint ?? null);
      explored.expandByPoint(point.set(state.eta[0], state.eta[1], state.eta[2]));
      world.setSeabed(explored);
      showPose(state.t, state.eta);
      plots.pushLive(state);
      plotsDirty = true;
      firstState = true;
      world.invalidate();
    },
  });

  const input = createPilotInput((axes) => {
    link.setAxes(axes);
    showAxes(axes);
  });
  showAxes(input.axes);
  document.getElementById('reset').addEventListener('click', (e) => {
    link.reset();
    e.currentTarget.blur(); // keep Space/keys from re-pressing the button
  });

  return {
    frame(now) {
      input.poll();
      if (plotsDirty && now - lastPlot >= PLOT_PERIOD_MS) {
        plots.flushLive();
        plotsDirty = false;
        lastPlot = now;
      }
      return world.render();
    },
    isReady: () => firstState,
    hooks: {
      time: () => (last ? last.t : NaN),
      pose: () => readNedPose(rov.object),
      seek: () => {},
      last: () => last,
    },
  };
}
