// View mode: a whole result file on the timeline, with the 3D scene and the plots kept at the
// same time.
import * as THREE from 'three';
import { checkResult } from './api.js';
import { createScene } from './scene.js';
import { createRov } from './rov.js';
import { createPlots, plotGroups } from './plots.js';
import { createTimeline, interpolate } from './timeline.js';
import { readNedPose } from './frames.js';
import { bindCameraButton, showPose } from './ui.js';

function xyzOf(series) {
  const n = series[0].length;
  const out = new Float32Array(n * 3);
  for (let i = 0; i < n; i++) {
    out[3 * i] = series[0][i];
    out[3 * i + 1] = series[1][i];
    out[3 * i + 2] = series[2][i];
  }
  return out;
}

function extent(...pointSets) {
  const box = new THREE.Box3();
  const p = new THREE.Vector3();
  for (const xyz of pointSets) {
    for (let i = 0; i < xyz.length; i += 3) {
      if (Number.isFinite(xyz[i]) && Number.isFinite(xyz[i + 1]) && Number.isFinite(xyz[i + 2])) {
        box.expandByPoint(p.set(xyz[i], xyz[i + 1], xyz[i + 2]));
      }
    }
  }
  return box.isEmpty() ? new THREE.Box3(new THREE.Vector3(), new THREE.Vector3()) : box;
}

export function startReplay(vehicle, rawResult) {
  const result = checkResult(rawResult);
  const subtitle = [result.source, result.kind].filter(Boolean).join(' · ');
  document.getElementById('subtitle').textContent = subtitle;

  const world = createScene(document.getElementById('view'));
  const rov = createRov(vehicle);
  world.addRov(rov);

  const path = xyzOf(result.eta);
  world.setFullPath(path);
  const trail = world.makeTrail(result.t.length);
  trail.setAll(path);
  const reference = result.reference ? xyzOf(result.reference) : new Float32Array(0);
  if (reference.length) world.setReference(reference);
  const targets = new Float32Array(result.targets.flatMap((p) => p.slice(0, 3)));
  world.setTargets(result.targets);
  // A tether sags below the vehicle: the seabed goes below its nodes too.
  const tetherNodes = result.tether ? new Float32Array(result.tether.flat(2)) : new Float32Array(0);
  world.setSeabed(extent(path, reference, targets, tetherNodes));
  // Only a run that has a tether gets the line; others draw exactly as before.
  const tether = result.tether ? world.makeTether(result.tether[0].length) : null;

  const plots = createPlots(
    document.getElementById('plots'),
    plotGroups({ names: result.names, thrusters: result.u.length, reference: Boolean(result.reference) }),
    { onSeek: (t) => timeline.seek(t) },
  );
  plots.setResult(result);

  const applyTime = (t) => {
    const s = interpolate(result, t);
    rov.setPose(s.pose);
    rov.setThrust(s.thrust);
    if (tether) {
      // The same samples and fraction as the pose, so the last segment ends on the drawn vehicle.
      const j = Math.min(s.index + 1, result.t.length - 1);
      tether.set(result.tether[s.index], result.tether[j], s.fraction, s.pose);
    }
    trail.show(s.index + 1);
    showPose(t, s.pose);
    plots.setTime(t);
    world.invalidate();
  };
  const timeline = createTimeline(result, { onTime: applyTime });
  world.frameRov();
  bindCameraButton(world);

  return {
    frame(now) {
      timeline.tick(now);
      return world.render();
    },
    isReady: () => true,
    hooks: {
      time: () => timeline.time,
      pose: () => readNedPose(rov.object),
      seek: (t) => timeline.seek(t),
      tether: () =>
        tether && {
          type: tether.line.type,
          parent: tether.line.parent?.name,
          visible: tether.line.visible,
          points: tether.points(),
        },
    },
  };
}
