// Coordinate frames. Everything in the world is modelled in NED (x north, y east, z down) inside
// one root group; only that group's matrix knows about three.js's y-up convention. Keeping the
// conversion in one place means positions and Euler angles from the simulator are used verbatim.
import * as THREE from 'three';

// three (X, Y, Z) = (east, up, south) = (y_ned, -z_ned, -x_ned): a proper rotation (det +1),
// so handedness and the sense of every rotation are preserved.
export const NED_TO_THREE = new THREE.Matrix4().set(
  0, 1, 0, 0,
  0, 0, -1, 0,
  -1, 0, 0, 0,
  0, 0, 0, 1,
);

export function makeNedRoot() {
  const root = new THREE.Group();
  root.name = 'ned-root';
  root.matrixAutoUpdate = false;
  root.matrix.copy(NED_TO_THREE);
  root.matrixWorldNeedsUpdate = true;
  return root;
}

/** A three.js world-space vector for an NED point (for the camera, which lives outside root). */
export function nedToWorld(x, y, z, target = new THREE.Vector3()) {
  return target.set(y, -z, -x);
}

/**
 * Pose of an object whose parent frame is NED: position and ZYX Euler angles. three's Euler order
 * 'ZYX' composes R = Rz(psi) Ry(theta) Rx(phi), which is exactly the NED body-to-earth rotation,
 * so (x, y, z) = (phi, theta, psi).
 */
export function setNedPose(object, pose) {
  object.position.set(pose[0], pose[1], pose[2]);
  object.rotation.set(pose[3], pose[4], pose[5], 'ZYX');
}

const scratchEuler = new THREE.Euler();
const scratchMatrix = new THREE.Matrix4();

/**
 * Reads the pose back from the object's local matrix, i.e. from what is actually rendered rather
 * than from the numbers that were written into it. Angles come back in (-pi, pi].
 */
export function readNedPose(object) {
  object.updateMatrix();
  const m = scratchMatrix.copy(object.matrix);
  const e = m.elements; // column-major: translation in 12..14
  scratchEuler.setFromRotationMatrix(m, 'ZYX');
  return [e[12], e[13], e[14], scratchEuler.x, scratchEuler.y, scratchEuler.z];
}

/** Angle difference b - a wrapped to (-pi, pi]: the short way round. */
export function angleDelta(a, b) {
  let d = (b - a) % (2 * Math.PI);
  if (d > Math.PI) d -= 2 * Math.PI;
  else if (d <= -Math.PI) d += 2 * Math.PI;
  return d;
}

export const RAD2DEG = 180 / Math.PI;
