// The 3D world: renderer, camera, water, NED axes, seabed, paths and markers. All world objects
// live under the NED root group (see frames.js); only the camera and lights sit outside it.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { makeNedRoot, nedToWorld, setNedPose } from './frames.js';

const WATER = 0x0b3650;

function textSprite(text, color, height) {
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = 64;
  const g = canvas.getContext('2d');
  g.font = 'bold 48px system-ui, sans-serif';
  g.textAlign = 'center';
  g.textBaseline = 'middle';
  g.lineWidth = 6;
  g.strokeStyle = 'rgba(0,0,0,0.6)';
  g.strokeText(text, 32, 34);
  g.fillStyle = color;
  g.fillText(text, 32, 34);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false }));
  sprite.scale.set(height, height, 1);
  sprite.renderOrder = 5;
  return sprite;
}

function nedAxes(length) {
  const group = new THREE.Group();
  const axes = [
    ['N', [1, 0, 0], '#ff6b6b'],
    ['E', [0, 1, 0], '#6bff8e'],
    ['D', [0, 0, 1], '#6bb8ff'],
  ];
  for (const [label, dir, color] of axes) {
    const v = new THREE.Vector3(...dir);
    group.add(new THREE.ArrowHelper(v, new THREE.Vector3(), length, color, 0.15 * length, 0.07 * length));
    const sprite = textSprite(label, color, 0.22 * length);
    sprite.position.copy(v).multiplyScalar(1.15 * length);
    group.add(sprite);
  }
  return group;
}

/** A line over a fixed-capacity buffer: either a window onto a whole path, or a growing trail. */
class PathLine {
  constructor(capacity, material) {
    this.capacity = capacity;
    this.count = 0;
    this.positions = new Float32Array(capacity * 3);
    this.geometry = new THREE.BufferGeometry();
    this.attribute = new THREE.BufferAttribute(this.positions, 3).setUsage(THREE.DynamicDrawUsage);
    this.geometry.setAttribute('position', this.attribute);
    this.geometry.setDrawRange(0, 0);
    this.line = new THREE.Line(this.geometry, material);
    this.line.frustumCulled = false; // the bounding sphere would go stale as the trail grows
  }

  setAll(xyz) {
    this.positions.set(xyz.subarray(0, this.capacity * 3));
    this.attribute.needsUpdate = true;
    this.show(xyz.length / 3);
  }

  show(count) {
    this.count = Math.max(0, Math.min(count, this.capacity));
    this.geometry.setDrawRange(0, this.count);
  }

  /** Appends a point, dropping the oldest once full (live mode). */
  push(x, y, z) {
    if (this.count === this.capacity) {
      this.positions.copyWithin(0, 3);
      this.count--;
    }
    const i = this.count * 3;
    this.positions[i] = x;
    this.positions[i + 1] = y;
    this.positions[i + 2] = z;
    this.attribute.needsUpdate = true;
    this.show(this.count + 1);
  }
}

function marker(color, span) {
  const group = new THREE.Group();
  const sphere = new THREE.Mesh(
    new THREE.SphereGeometry(0.18 * span, 20, 14),
    new THREE.MeshBasicMaterial({ color, transparent: true, opacity: 0.35, depthWrite: false }),
  );
  const ring = new THREE.Mesh(new THREE.TorusGeometry(0.26 * span, 0.012 * span, 8, 40), new THREE.MeshBasicMaterial({ color }));
  // Torus lies in its local xy plane: in NED that is the horizontal plane, as a set-point ring should be.
  const heading = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.5 * span, color, 0.12 * span, 0.07 * span);
  group.add(sphere, ring, heading);
  return group;
}

export function createScene(container) {
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  container.prepend(renderer.domElement);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(WATER);
  scene.fog = new THREE.Fog(WATER, 10, 60);
  scene.add(new THREE.HemisphereLight(0xbfe6ff, 0x1a2a22, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(3, 10, 4); // from above: light comes down through the water
  scene.add(sun);

  const root = makeNedRoot();
  scene.add(root);

  const camera = new THREE.PerspectiveCamera(50, 1, 0.02, 5000);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = true;
  controls.dampingFactor = 0.15;

  let dirty = true;
  controls.addEventListener('change', () => (dirty = true));

  const axes = nedAxes(1.5); // longer than the vehicle, so the labels clear it at the origin
  root.add(axes);

  const seabed = new THREE.Group();
  root.add(seabed);

  const world = {
    renderer,
    scene,
    root,
    camera,
    controls,
    follow: true,
    rov: null,
    span: 1,
    fullPath: null,
    trail: null,
    setpoint: null,
  };

  const rovWorld = new THREE.Vector3();
  const lastRovWorld = new THREE.Vector3();
  const rovWorldPosition = () => {
    root.updateMatrixWorld();
    return world.rov.object.getWorldPosition(rovWorld);
  };

  world.addRov = (rov) => {
    world.rov = rov;
    world.span = rov.span;
    root.add(rov.object);
  };

  /** Puts the camera behind, to port of and above the ROV (NED offset), looking at it. */
  world.frameRov = () => {
    const p = rovWorldPosition();
    const s = Math.max(world.span, 0.5);
    controls.target.copy(p);
    camera.position.copy(p).add(nedToWorld(-4.2 * s, -3.0 * s, -2.2 * s));
    lastRovWorld.copy(p);
    controls.update();
    dirty = true;
  };

  /**
   * Seabed grid 2 m below the deepest point, covering the horizontal extent with a margin.
   * Called again in live mode as the ROV explores, so it only ever grows and sinks.
   */
  let seabedKey = '';
  world.setSeabed = (box) => {
    const margin = 5;
    const cx = Math.round((box.min.x + box.max.x) / 2);
    const cy = Math.round((box.min.y + box.max.y) / 2);
    const half = Math.ceil(Math.max(box.max.x - box.min.x, box.max.y - box.min.y) / 2 + margin);
    const size = 2 * half;
    const depth = Math.ceil(box.max.z + 2);
    const key = `${cx},${cy},${size},${depth}`;
    if (key === seabedKey) return;
    seabedKey = key;
    seabed.clear();
    const cell = size <= 100 ? 1 : size <= 1000 ? 10 : 100;
    const grid = new THREE.GridHelper(size, Math.round(size / cell), 0x6fa8b8, 0x3d6b78);
    grid.rotation.x = Math.PI / 2; // three's grid lies in its local xz plane; turn it into NED's xy plane
    grid.position.set(cx, cy, depth);
    const sand = new THREE.Mesh(
      new THREE.PlaneGeometry(size, size),
      new THREE.MeshStandardMaterial({ color: 0x6b6348, roughness: 1, side: THREE.DoubleSide }),
    );
    sand.position.set(cx, cy, depth + 0.02); // just below the grid lines, so they never z-fight
    seabed.add(sand, grid);
    dirty = true;
  };

  world.setFullPath = (xyz) => {
    const full = new PathLine(xyz.length / 3, new THREE.LineBasicMaterial({ color: 0x9fd3e6, transparent: true, opacity: 0.3 }));
    full.setAll(xyz);
    root.add(full.line);
    world.fullPath = full;
  };

  world.makeTrail = (capacity) => {
    world.trail = new PathLine(capacity, new THREE.LineBasicMaterial({ color: 0xffd36b }));
    root.add(world.trail.line);
    return world.trail;
  };

  world.setReference = (xyz) => {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(xyz, 3));
    const dash = 0.08 * world.span;
    const line = new THREE.Line(geometry, new THREE.LineDashedMaterial({ color: 0xff8a5c, dashSize: dash, gapSize: dash }));
    line.computeLineDistances();
    root.add(line);
  };

  /**
   * A run's tether: a line through its K nodes (NED, numbered from the anchor) that ends at the
   * vehicle's origin. It lives under root like the ROV, so its points go through the same NED to
   * three.js matrix as the vehicle's position and the last segment meets the drawn vehicle.
   */
  world.makeTether = (nodes) => {
    const positions = new Float32Array((nodes + 1) * 3);
    const geometry = new THREE.BufferGeometry();
    const attribute = new THREE.BufferAttribute(positions, 3).setUsage(THREE.DynamicDrawUsage);
    geometry.setAttribute('position', attribute);
    // White: the trail, the reference and the targets already take the yellows and oranges.
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0xf4f4f4 }));
    line.name = 'tether';
    line.frustumCulled = false; // it moves every frame: a bounding sphere computed once would go stale
    line.visible = false; // until the first sample is set
    root.add(line);
    return {
      line,
      /** Nodes linearly between samples a and b ([K][3] each) at fraction f, then `end` (NED). */
      set(a, b, f, end) {
        for (let k = 0; k < nodes; k++) {
          for (let c = 0; c < 3; c++) positions[3 * k + c] = a[k][c] + (b[k][c] - a[k][c]) * f;
        }
        positions.set(end.slice(0, 3), 3 * nodes);
        attribute.needsUpdate = true;
        line.visible = true;
        dirty = true;
      },
      /** The drawn points, read back from the line's buffer (NED), for the tests. */
      points: () => Array.from({ length: nodes + 1 }, (_, i) => Array.from(positions.subarray(3 * i, 3 * i + 3))),
    };
  };

  world.setTargets = (targets) => {
    for (const t of targets) {
      const m = marker(0xff8a5c, world.span);
      setNedPose(m, [t[0], t[1], t[2], 0, 0, t[5] ?? 0]); // heading only: a tilted ring reads badly
      root.add(m);
    }
  };

  /** The live set-point: one marker, moved or hidden. */
  world.setSetpoint = (pose) => {
    if (!world.setpoint) {
      world.setpoint = marker(0x7cf0ff, world.span);
      root.add(world.setpoint);
    }
    world.setpoint.visible = Array.isArray(pose);
    if (world.setpoint.visible) setNedPose(world.setpoint, [pose[0], pose[1], pose[2], 0, 0, pose[5] ?? 0]);
    dirty = true;
  };

  world.toggleFollow = () => {
    world.follow = !world.follow;
    return world.follow;
  };

  world.invalidate = () => (dirty = true);

  const resize = () => {
    const { clientWidth: w, clientHeight: h } = container;
    if (w === 0 || h === 0) return;
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    dirty = true;
  };
  new ResizeObserver(resize).observe(container);
  resize();

  /** Renders if anything changed since the last frame; returns whether it did. */
  world.render = () => {
    if (world.rov) {
      const p = rovWorldPosition();
      if (world.follow && !p.equals(lastRovWorld)) {
        // Follow = carry the camera and its orbit centre along with the ROV, keeping the offset,
        // so the user can still orbit and zoom while it moves.
        const delta = p.clone().sub(lastRovWorld);
        camera.position.add(delta);
        controls.target.add(delta);
      }
      lastRovWorld.copy(p);
    }
    controls.update();
    if (!dirty) return false;
    dirty = false;
    // Fog scaled to the viewing distance: the ROV stays clear, the far seabed fades to water.
    const d = camera.position.distanceTo(controls.target);
    scene.fog.near = 1.5 * d;
    scene.fog.far = 6 * d + 20 * world.span;
    renderer.render(scene, camera);
    return true;
  };

  return world;
}
