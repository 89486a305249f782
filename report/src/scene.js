// The 3D replay: robot, environment and people as the run saw them, the active pairs between their
// witness points, the robot's link frames and a ground grid. World frame, z up, metres.
import {
  AmbientLight,
  AxesHelper,
  Box3,
  BoxGeometry,
  Color,
  CylinderGeometry,
  DirectionalLight,
  DynamicDrawUsage,
  Fog,
  GridHelper,
  Group,
  HemisphereLight,
  InstancedMesh,
  Matrix4,
  Mesh,
  MeshBasicMaterial,
  MeshStandardMaterial,
  PerspectiveCamera,
  Quaternion,
  Scene,
  SphereGeometry,
  Vector3,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { ConvexGeometry } from 'three/examples/jsm/geometries/ConvexGeometry.js';
import { riskColor } from './util.js';

export const BACKGROUND = 0x1b1f26;
const ROBOT_COLORS = [0xd4dbe6, 0x8ea7c6];
const ENVIRONMENT_COLOR = 0x9c8f78;
const HUMAN_COLOR = 0xe8b08f;
const POINT_MIN_RADIUS = 0.012;
const PAIR_RADIUS = 0.0035;
const WITNESS_RADIUS = 0.009;

const Y_AXIS = new Vector3(0, 1, 0);
const _a = new Vector3();
const _b = new Vector3();
const _d = new Vector3();
const _q = new Quaternion();
const _m = new Matrix4();
const _s = new Vector3();
const _e = new Vector3();
const _c = new Color();

// Unit geometries shared by every body, scaled per mesh.
const SPHERE = new SphereGeometry(1, 32, 16);
const CAP_TOP = new SphereGeometry(1, 32, 8, 0, Math.PI * 2, 0, Math.PI / 2);
const CAP_BOTTOM = new SphereGeometry(1, 32, 8, 0, Math.PI * 2, Math.PI / 2, Math.PI / 2);
const CYLINDER = new CylinderGeometry(1, 1, 1, 32, 1, true);

function material(group, index) {
  if (group === 'robot') {
    return new MeshStandardMaterial({ color: ROBOT_COLORS[index % 2], metalness: 0.15, roughness: 0.55 });
  }
  if (group === 'human') {
    return new MeshStandardMaterial({
      color: HUMAN_COLOR, metalness: 0, roughness: 0.8, transparent: true, opacity: 0.55, depthWrite: false,
    });
  }
  return new MeshStandardMaterial({
    color: ENVIRONMENT_COLOR, metalness: 0.05, roughness: 0.7, transparent: true, opacity: 0.7, depthWrite: false,
  });
}

// One drawn body: an Object3D and an update(frame data) that poses it.
function makeBody(body, mat) {
  const r = Math.max(0, Number(body.radius) || 0);
  switch (body.kind) {
    case 'capsule': {
      const group = new Group();
      const cyl = new Mesh(CYLINDER, mat);
      const top = new Mesh(CAP_TOP, mat);
      const bottom = new Mesh(CAP_BOTTOM, mat);
      top.scale.setScalar(r);
      bottom.scale.setScalar(r);
      group.add(cyl, top, bottom);
      return {
        object: group,
        pose(a, b) {
          _d.subVectors(b, a);
          const len = _d.length();
          group.position.addVectors(a, b).multiplyScalar(0.5);
          if (len > 1e-9) group.quaternion.setFromUnitVectors(Y_AXIS, _d.multiplyScalar(1 / len));
          cyl.visible = len > 1e-6;
          cyl.scale.set(r, Math.max(len, 1e-6), r);
          top.position.set(0, len / 2, 0);
          bottom.position.set(0, -len / 2, 0);
        },
      };
    }
    case 'sphere':
    case 'point': {
      const mesh = new Mesh(SPHERE, mat);
      mesh.scale.setScalar(body.kind === 'point' ? Math.max(r, POINT_MIN_RADIUS) : Math.max(r, 1e-4));
      return { object: mesh, pose(a) { mesh.position.copy(a); } };
    }
    case 'box': {
      const h = body.half || [0.05, 0.05, 0.05];
      const mesh = new Mesh(new BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]), mat);
      return { object: mesh, pose(a, b, q) { mesh.position.copy(a); mesh.quaternion.copy(q); } };
    }
    case 'convex': {
      const pts = (body.vertices || []).map((v) => new Vector3(v[0], v[1], v[2]));
      let geometry;
      try {
        geometry = pts.length >= 4 ? new ConvexGeometry(pts) : null;
        if (geometry && !geometry.getAttribute('position').count) geometry = null;
      } catch (e) {
        geometry = null;
      }
      let object;
      if (geometry) {
        object = new Mesh(geometry, mat);
      } else {
        // Too few (or coplanar) vertices for a hull: draw them as points.
        object = new Group();
        for (const p of pts) {
          const m = new Mesh(SPHERE, mat);
          m.scale.setScalar(POINT_MIN_RADIUS);
          m.position.copy(p);
          object.add(m);
        }
      }
      return { object, pose(a, b, q) { object.position.copy(a); object.quaternion.copy(q); } };
    }
    default: {
      const mesh = new Mesh(SPHERE, mat);
      mesh.scale.setScalar(Math.max(r, POINT_MIN_RADIUS));
      return { object: mesh, pose(a) { mesh.position.copy(a); } };
    }
  }
}

// The radius of a body around its points a, b, used to frame the camera.
function extentOf(body) {
  const r = Math.max(0, Number(body.radius) || 0);
  if (body.kind === 'box' && body.half) return Math.hypot(...body.half);
  if (body.kind === 'convex' && body.vertices) {
    return body.vertices.reduce((m, v) => Math.max(m, Math.hypot(v[0], v[1], v[2])), 0) + r;
  }
  if (body.kind === 'point') return Math.max(r, POINT_MIN_RADIUS);
  return r;
}

export class Replay {
  constructor(container, data) {
    this.data = data;
    this.frames = data.frames || {};
    this.bodies = data.bodies || [];
    this.links = data.links || [];
    this.nFrames = (this.frames.t || []).length;
    this.frame = -1;
    this.dirty = true;

    const renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true, alpha: false });
    renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    renderer.setClearColor(BACKGROUND, 1);
    renderer.domElement.className = 'rs-canvas';
    container.append(renderer.domElement);
    this.renderer = renderer;
    this.container = container;

    const scene = new Scene();
    scene.background = new Color(BACKGROUND);
    this.scene = scene;

    const camera = new PerspectiveCamera(45, 1, 0.01, 100);
    camera.up.set(0, 0, 1);
    this.camera = camera;

    const hemi = new HemisphereLight(0xffffff, 0x3a3f47, 1.6);
    hemi.position.set(0, 0, 1);
    const key = new DirectionalLight(0xffffff, 1.8);
    key.position.set(2.5, -3, 5);
    const fill = new DirectionalLight(0xffffff, 0.6);
    fill.position.set(-3, 2, 1.5);
    scene.add(hemi, key, fill, new AmbientLight(0xffffff, 0.25));

    // Layers that the toggles switch.
    this.layers = {
      robot: new Group(), environment: new Group(), human: new Group(), links: new Group(), pairs: new Group(), grid: new Group(),
    };
    for (const g of Object.values(this.layers)) scene.add(g);

    this.drawn = this.bodies.map((body, i) => {
      const group = body.group === 'robot' || body.group === 'human' ? body.group : 'environment';
      const d = makeBody(body, material(group, i));
      d.object.name = body.name || `body ${i}`;
      this.layers[group].add(d.object);
      return d;
    });

    this.axes = this.links.map((name) => {
      const ax = new AxesHelper(0.07);
      ax.name = name;
      this.layers.links.add(ax);
      return ax;
    });

    // Active pairs: a thin cylinder between the witness points and a dot at each end, coloured by r₊.
    const offsets = this.frames.pair_offsets || [];
    let maxPairs = 1;
    for (let k = 0; k + 1 < offsets.length; ++k) maxPairs = Math.max(maxPairs, offsets[k + 1] - offsets[k]);
    this.pairLines = new InstancedMesh(new CylinderGeometry(1, 1, 1, 8, 1, true), new MeshBasicMaterial(), maxPairs);
    this.pairDots = new InstancedMesh(SPHERE, new MeshBasicMaterial(), 2 * maxPairs);
    for (const m of [this.pairLines, this.pairDots]) {
      m.instanceMatrix.setUsage(DynamicDrawUsage);
      m.frustumCulled = false;
      m.count = 0;
      this.layers.pairs.add(m);
    }
    this.pairCount = 0;
    // Pairs are coloured on an absolute scale: by r = (d̄ − d)/d̄, 0 at the buffer's edge, 1 at contact (and
    // beyond: penetration is always the alarm colour), whatever the run's largest risk.
    this.pairBuffers = (data.pairs || []).map((p) => (Number.isFinite(p.buffer) && p.buffer > 0 ? p.buffer : null));

    this.buildGrid();

    this.controls = new OrbitControls(camera, renderer.domElement);
    this.controls.addEventListener('change', () => { this.dirty = true; });

    this.resize();
    this.setFrame(0);
    this.frameRobot();
    if (typeof ResizeObserver !== 'undefined') {
      this.observer = new ResizeObserver(() => { this.resize(); this.render(); });
      this.observer.observe(container);
    }
  }

  buildGrid() {
    // Size the grid to the scene seen over the whole run (at least 4 m across).
    // Only visible bodies count: a body that has not appeared yet may be parked anywhere.
    let extent = 2;
    const a = this.frames.a || [];
    const vis = this.frames.visible;
    for (let i = 0; i + 2 < a.length; i += 3) {
      if (vis && vis[i / 3] === 0) continue;
      if (Number.isFinite(a[i]) && Number.isFinite(a[i + 1])) extent = Math.max(extent, Math.abs(a[i]), Math.abs(a[i + 1]));
    }
    const size = Math.min(40, 2 * Math.ceil(extent + 0.5));
    const grid = new GridHelper(size, size * 10, 0x6a7382, 0x3a414c);
    grid.rotation.x = Math.PI / 2; // GridHelper lies in x-z; the world's ground is x-y.
    this.layers.grid.add(grid);
    const world = new AxesHelper(0.25);
    this.layers.grid.add(world);
  }

  vec(name, k, i, out) {
    const arr = this.frames[name];
    const B = this.bodies.length;
    const o = (k * B + i) * 3;
    return out.set(arr[o], arr[o + 1], arr[o + 2]);
  }

  setFrame(k) {
    if (this.nFrames === 0) return;
    k = Math.max(0, Math.min(this.nFrames - 1, k | 0));
    if (k === this.frame) return;
    this.frame = k;
    const f = this.frames;
    const B = this.bodies.length;
    for (let i = 0; i < B; ++i) {
      const d = this.drawn[i];
      const vis = !f.visible || f.visible[k * B + i] !== 0;
      d.object.visible = vis;
      if (!vis) continue;
      this.vec('a', k, i, _a);
      if (f.b) this.vec('b', k, i, _b);
      else _b.copy(_a);
      const qo = (k * B + i) * 4;
      if (f.q) _q.set(f.q[qo + 1], f.q[qo + 2], f.q[qo + 3], f.q[qo]).normalize();
      else _q.identity();
      d.pose(_a, _b, _q);
    }
    const L = this.links.length;
    const lp = f.link_pose;
    for (let j = 0; j < L && lp; ++j) {
      const o = (k * L + j) * 7;
      this.axes[j].position.set(lp[o], lp[o + 1], lp[o + 2]);
      this.axes[j].quaternion.set(lp[o + 4], lp[o + 5], lp[o + 6], lp[o + 3]).normalize();
    }
    this.updatePairs(k);
    this.dirty = true;
  }

  /** r = (d̄ − d)/d̄ of pair sample p (its risk before shaping: 1 at contact), or r₊ when unknown. */
  pairRatio(p) {
    const f = this.frames;
    const index = f.pair_index ? f.pair_index[p] : -1;
    const buffer = index >= 0 ? this.pairBuffers[index] : null;
    const d = f.pair_distance ? f.pair_distance[p] : null;
    if (buffer !== null && buffer !== undefined && Number.isFinite(d)) return (buffer - d) / buffer;
    return f.pair_data[7 * p + 6];
  }

  updatePairs(k) {
    const off = this.frames.pair_offsets;
    const pd = this.frames.pair_data;
    let n = 0;
    if (off && pd && k + 1 < off.length) {
      for (let p = off[k]; p < off[k + 1]; ++p) {
        const o = p * 7;
        _a.set(pd[o], pd[o + 1], pd[o + 2]);
        _b.set(pd[o + 3], pd[o + 4], pd[o + 5]);
        const [r, g, b] = riskColor(this.pairRatio(p));
        _c.setRGB(r, g, b);
        _d.subVectors(_b, _a);
        const len = _d.length();
        if (len > 1e-9) _q.setFromUnitVectors(Y_AXIS, _d.multiplyScalar(1 / len));
        else _q.identity();
        _m.compose(_s.addVectors(_a, _b).multiplyScalar(0.5), _q, _e.set(PAIR_RADIUS, Math.max(len, 1e-6), PAIR_RADIUS));
        this.pairLines.setMatrixAt(n, _m);
        this.pairLines.setColorAt(n, _c);
        _q.identity();
        _s.setScalar(WITNESS_RADIUS);
        this.pairDots.setMatrixAt(2 * n, _m.compose(_a, _q, _s));
        this.pairDots.setColorAt(2 * n, _c);
        this.pairDots.setMatrixAt(2 * n + 1, _m.compose(_b, _q, _s));
        this.pairDots.setColorAt(2 * n + 1, _c);
        ++n;
      }
    }
    this.pairCount = n;
    this.pairLines.count = n;
    this.pairDots.count = 2 * n;
    for (const m of [this.pairLines, this.pairDots]) {
      m.instanceMatrix.needsUpdate = true;
      if (m.instanceColor) m.instanceColor.needsUpdate = true;
    }
  }

  /**
   * Points the camera at the robot: the space its bodies sweep over the run, and the witness points of
   * its active pairs (where it meets the others). Falls back to every body when the run has no robot.
   */
  frameRobot() {
    const box = new Box3();
    const f = this.frames;
    const B = this.bodies.length;
    const grow = (p, r) => {
      box.expandByPoint(_s.set(p.x - r, p.y - r, p.z - r));
      box.expandByPoint(_s.set(p.x + r, p.y + r, p.z + r));
    };
    const stride = Math.max(1, Math.floor(this.nFrames / 60));
    if (this.nFrames > 0) {
      for (const onlyRobot of [true, false]) {
        for (let k = 0; k < this.nFrames; k += stride) {
          for (let i = 0; i < B; ++i) {
            const body = this.bodies[i];
            if (onlyRobot && body.group !== 'robot') continue;
            if (f.visible && f.visible[k * B + i] === 0) continue;
            const r = extentOf(body);
            grow(this.vec('a', k, i, _a), r);
            if (f.b) grow(this.vec('b', k, i, _b), r);
          }
        }
        if (!box.isEmpty()) break;
      }
      // The others where they come near the robot (a reaching arm, not the legs under it).
      const near = box.clone().expandByScalar(0.35);
      const reach = new Box3();
      for (let k = 0; k < this.nFrames && !box.isEmpty(); k += stride) {
        for (let i = 0; i < B; ++i) {
          if (this.bodies[i].group === 'robot' || (f.visible && f.visible[k * B + i] === 0)) continue;
          for (const end of f.b ? ['a', 'b'] : ['a']) {
            this.vec(end, k, i, _a);
            if (near.containsPoint(_a)) reach.expandByPoint(_a);
          }
        }
      }
      if (!reach.isEmpty()) box.union(reach);
      const pd = f.pair_data || [];
      for (let o = 0; o + 6 < pd.length; o += 7 * stride) {
        grow(_a.set(pd[o], pd[o + 1], pd[o + 2]), 0);
        grow(_a.set(pd[o + 3], pd[o + 4], pd[o + 5]), 0);
      }
    }
    if (box.isEmpty()) box.set(new Vector3(-0.5, -0.5, 0), new Vector3(0.5, 0.5, 1));
    const center = box.getCenter(new Vector3());
    const radius = Math.max(0.1, 0.5 * box.getSize(new Vector3()).length());
    const fov = (this.camera.fov * Math.PI) / 180;
    const fit = Math.min(1, this.camera.aspect);
    const dist = (1.15 * radius) / Math.sin(fov / 2) / fit;
    // Look across the line from the robot to the others (people, obstacles), so that they stand side by
    // side in the view rather than one hiding the other; from the -y side when that is a choice.
    const dir = new Vector3(1.1, -1.5, 0.8);
    const others = new Vector3();
    let count = 0;
    for (let k = 0; k < this.nFrames; k += stride) {
      for (let i = 0; i < B; ++i) {
        if (this.bodies[i].group === 'robot' || (f.visible && f.visible[k * B + i] === 0)) continue;
        others.add(this.vec('a', k, i, _a));
        ++count;
      }
    }
    if (count > 0) {
      others.multiplyScalar(1 / count).sub(center);
      others.z = 0;
      if (others.length() > 0.05) {
        others.normalize();
        dir.set(-others.y, others.x, 0);
        if (dir.y > 0 || (dir.y === 0 && dir.x < 0)) dir.negate();
        dir.addScaledVector(others, -0.25).setZ(0.55);
      }
    }
    dir.normalize();
    this.camera.position.copy(center).addScaledVector(dir, dist);
    // The grid fades out beyond the scene (grazing lines far away are only noise).
    this.scene.fog = new Fog(BACKGROUND, 1.5 * dist, 4 * dist);
    this.camera.near = Math.max(0.001, dist / 200);
    this.camera.far = dist * 200;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(center);
    this.controls.update();
    this.dirty = true;
  }

  setLayer(name, on) {
    if (this.layers[name]) {
      this.layers[name].visible = on;
      this.dirty = true;
    }
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.dirty = false;
  }
}
