// Unit tests of the frame conventions and the replay interpolation (no browser, no server).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { NED_TO_THREE, angleDelta, nedToWorld, readNedPose, setNedPose } from '../src/frames.js';
import { interpolate, sampleIndex } from '../src/timeline.js';

const close = (a, b, tol, what) => assert.ok(Math.abs(a - b) < tol, `${what}: ${a} vs ${b}`);

test('NED maps to three.js east-up-south, as a proper rotation', () => {
  const map = (x, y, z) => new THREE.Vector3(x, y, z).applyMatrix4(NED_TO_THREE).toArray();
  assert.deepEqual(map(1, 0, 0), [0, 0, -1]); // north is -Z (three's "forward")
  assert.deepEqual(map(0, 1, 0), [1, 0, 0]); // east is +X
  assert.deepEqual(map(0, 0, 1), [0, -1, 0]); // down is -Y
  assert.equal(NED_TO_THREE.determinant(), 1);
  assert.deepEqual(nedToWorld(1, 2, 3).toArray(), map(1, 2, 3));
});

test("Euler 'ZYX' is the NED body-to-earth rotation Rz(psi) Ry(theta) Rx(phi)", () => {
  const [phi, theta, psi] = [0.3, -0.4, 2.5];
  const [c, s] = [Math.cos, Math.sin];
  // Fossen (2011) Eq. 2.18, J1(Theta) = R_zyx, row by row.
  const R = [
    [c(psi) * c(theta), -s(psi) * c(phi) + c(psi) * s(theta) * s(phi), s(psi) * s(phi) + c(psi) * c(phi) * s(theta)],
    [s(psi) * c(theta), c(psi) * c(phi) + s(phi) * s(theta) * s(psi), -c(psi) * s(phi) + s(theta) * s(psi) * c(phi)],
    [-s(theta), c(theta) * s(phi), c(theta) * c(phi)],
  ];
  const m = new THREE.Matrix4().makeRotationFromEuler(new THREE.Euler(phi, theta, psi, 'ZYX')).elements;
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) close(m[4 * j + i], R[i][j], 1e-12, `R(${i},${j})`);
});

test('the pose read back from the object matrix is the pose written', () => {
  const object = new THREE.Group();
  const pose = [1.5, -2.25, 7, 0.2, -0.3, -3.0];
  setNedPose(object, pose);
  readNedPose(object).forEach((v, k) => close(v, pose[k], 1e-12, `pose[${k}]`));
  setNedPose(object, [0, 0, 0, 0, 0, 4]); // outside (-pi, pi]: comes back wrapped
  close(readNedPose(object)[5], 4 - 2 * Math.PI, 1e-12, 'wrapped psi');
});

test('angles interpolate the short way round', () => {
  close(angleDelta(3.1, -3.1), 2 * Math.PI - 6.2, 1e-12, 'across pi');
  close(angleDelta(-3.1, 3.1), -(2 * Math.PI - 6.2), 1e-12, 'back across pi');
  const result = {
    t: [0, 1, 2],
    eta: [[0, 1, 3], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [3.1, -3.1, 0]],
    thrust: [[0, 10, 10]],
  };
  const mid = interpolate(result, 0.5);
  assert.equal(mid.index, 0);
  close(mid.pose[0], 0.5, 1e-12, 'x');
  close(Math.abs(mid.pose[5]), Math.PI, 1e-9, 'psi passes through pi, not 0');
  close(mid.thrust[0], 5, 1e-12, 'thrust');
  assert.equal(sampleIndex(result.t, -1), 0);
  assert.equal(sampleIndex(result.t, 1), 1);
  assert.equal(sampleIndex(result.t, 9), 2);
  assert.deepEqual(interpolate(result, 2).pose.slice(0, 1), [3]);
});
