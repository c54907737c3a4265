// The open-frame ROV, built from /api/vehicle in body coordinates (x forward, y starboard,
// z down). The group's parent is the NED root, so its pose is the simulator's eta as it stands.
import * as THREE from 'three';
import { setNedPose } from './frames.js';

const UP = new THREE.Vector3(0, 1, 0); // axis of three's cylinder and cone geometries
const POSITIVE = new THREE.Color(0x35e07a);
const NEGATIVE = new THREE.Color(0xff4fa3);

// Thrust arrows use the square root of |thrust| / max: the benchmark's open-loop runs push 2 % of
// full thrust, which a linear arrow would draw a few millimetres long. Sign: colour and direction.
const arrowLength = (ratio, full) => full * Math.sqrt(Math.min(Math.abs(ratio), 1));

function frameBox(vehicle) {
  const f = vehicle.frame_m;
  if (f && Array.isArray(f.min) && Array.isArray(f.max)) {
    return new THREE.Box3(new THREE.Vector3(...f.min), new THREE.Vector3(...f.max));
  }
  // No frame given: enclose the thrusters with a margin, so something sensible is still drawn.
  const box = new THREE.Box3();
  for (const t of vehicle.thrusters ?? []) box.expandByPoint(new THREE.Vector3(...t.position_m));
  if (box.isEmpty()) box.set(new THREE.Vector3(-0.5, -0.35, -0.3), new THREE.Vector3(0.5, 0.35, 0.3));
  return box.expandByScalar(0.08);
}

function bar(from, to, thickness, material) {
  const length = from.distanceTo(to);
  const mesh = new THREE.Mesh(new THREE.BoxGeometry(thickness, length, thickness), material);
  mesh.position.copy(from).add(to).multiplyScalar(0.5);
  mesh.quaternion.setFromUnitVectors(UP, to.clone().sub(from).normalize());
  return mesh;
}

function frameBars(box, thickness, material) {
  const group = new THREE.Group();
  const { min, max } = box;
  const corner = (i) => new THREE.Vector3(i & 1 ? max.x : min.x, i & 2 ? max.y : min.y, i & 4 ? max.z : min.z);
  // The 12 edges of the box: pairs of corners that differ in exactly one coordinate bit.
  for (let a = 0; a < 8; a++) {
    for (const bit of [1, 2, 4]) {
      if (!(a & bit)) group.add(bar(corner(a), corner(a | bit), thickness, material));
    }
  }
  return group;
}

/** An arrow of unit length along +y whose shaft and head are scaled separately. */
function makeArrow(radius, material) {
  const group = new THREE.Group();
  const shaft = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, 1, 10), material);
  const head = new THREE.Mesh(new THREE.ConeGeometry(radius * 2.6, 1, 14), material);
  group.add(shaft, head);
  group.userData = { shaft, head };
  return group;
}

function setArrow(arrow, length, headMax) {
  const { shaft, head } = arrow.userData;
  const headLength = Math.min(headMax, 0.45 * length);
  const shaftLength = Math.max(length - headLength, 1e-6);
  shaft.scale.set(1, shaftLength, 1);
  shaft.position.y = shaftLength / 2;
  head.scale.set(1, Math.max(headLength, 1e-6), 1);
  head.position.y = shaftLength + headLength / 2;
}

export function createRov(vehicle) {
  const group = new THREE.Group();
  group.name = 'rov';
  const box = frameBox(vehicle);
  const size = box.getSize(new THREE.Vector3());
  const span = Math.max(size.x, size.y, size.z);
  const thickness = Math.max(0.02, 0.035 * span);

  const frameMaterial = new THREE.MeshStandardMaterial({ color: 0x2b2f36, metalness: 0.6, roughness: 0.45 });
  group.add(frameBars(box, thickness, frameMaterial));

  // Syntactic foam on top (towards -z, up): the buoyancy that puts r_B above r_G.
  const foamDepth = 0.3 * size.z;
  const foam = new THREE.Mesh(
    new THREE.BoxGeometry(size.x - thickness, size.y - thickness, foamDepth),
    new THREE.MeshStandardMaterial({ color: 0xf2c12e, roughness: 0.8 }),
  );
  foam.position.set((box.min.x + box.max.x) / 2, (box.min.y + box.max.y) / 2, box.min.z + foamDepth / 2);
  group.add(foam);

  // A camera dome at the bow, so the heading reads at a glance.
  const dome = new THREE.Mesh(
    new THREE.SphereGeometry(0.09 * span, 20, 12),
    new THREE.MeshStandardMaterial({ color: 0x9fd8ff, metalness: 0.2, roughness: 0.1, transparent: true, opacity: 0.75 }),
  );
  dome.position.set(box.max.x, (box.min.y + box.max.y) / 2, (box.min.z + box.max.z) / 2 + 0.1 * size.z);
  group.add(dome);

  // Centres of buoyancy (blue) and gravity (white), when given.
  const dot = (p, color) => {
    const m = new THREE.Mesh(new THREE.SphereGeometry(0.03 * span, 12, 8), new THREE.MeshBasicMaterial({ color, depthTest: false }));
    m.position.set(...p);
    m.renderOrder = 2;
    return m;
  };
  if (Array.isArray(vehicle.r_b_m)) group.add(dot(vehicle.r_b_m, 0x3d8bff));
  if (Array.isArray(vehicle.r_g_m)) group.add(dot(vehicle.r_g_m, 0xffffff));

  // Thrusters: a short cylinder along the thrust direction, and an arrow for the current thrust.
  const thrusterMaterial = new THREE.MeshStandardMaterial({ color: 0x555c66, metalness: 0.5, roughness: 0.4 });
  const thrusterRadius = 0.05 * span;
  const arrowFull = 0.8 * span;
  const arrows = [];
  for (const t of vehicle.thrusters ?? []) {
    const dir = new THREE.Vector3(...t.direction).normalize();
    const body = new THREE.Mesh(new THREE.CylinderGeometry(thrusterRadius, thrusterRadius, 2.4 * thrusterRadius, 16), thrusterMaterial);
    body.position.set(...t.position_m);
    body.quaternion.setFromUnitVectors(UP, dir);
    body.name = t.name;
    group.add(body);

    const material = new THREE.MeshBasicMaterial({ color: POSITIVE.clone() });
    const arrow = makeArrow(0.012 * span + 0.004, material);
    arrow.position.set(...t.position_m);
    arrow.visible = false;
    group.add(arrow);
    arrows.push({ arrow, material, dir, max: t.max_thrust_N > 0 ? t.max_thrust_N : 1 });
  }

  // Body axes: red forward, green starboard, blue down (three's AxesHelper colours x, y, z).
  const axes = new THREE.AxesHelper(0.45 * span);
  axes.material.depthTest = false;
  axes.renderOrder = 3;
  group.add(axes);

  const flipped = new THREE.Vector3();
  return {
    object: group,
    span,
    setPose(pose) {
      setNedPose(group, pose);
    },
    /** thrust[i] in newtons; arrows point along the force the thruster exerts on the vehicle. */
    setThrust(thrust) {
      arrows.forEach((a, i) => {
        const f = thrust?.[i] ?? 0;
        const ratio = f / a.max;
        const length = arrowLength(ratio, arrowFull);
        a.arrow.visible = length > 0.01 * arrowFull;
        if (!a.arrow.visible) return;
        flipped.copy(a.dir).multiplyScalar(Math.sign(ratio));
        a.arrow.quaternion.setFromUnitVectors(UP, flipped);
        setArrow(a.arrow, length, 0.15 * arrowFull);
        a.material.color.copy(ratio >= 0 ? POSITIVE : NEGATIVE);
      });
    },
  };
}
