// The 3-D view of the cell: floor, locations, objects (solid and, apart from it, the operator's
// wireframe), robots posed from joint values the way the simulation poses them (a capsule
// along each segment of the chain, sim::Workcell::arm_capsules), and the operator's drags.
// World frame as in MRS: metres, z up.

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { Snapper, turnTo, yawOf } from './snap.js';
import { buildVisuals, poseVisuals } from './visuals.js';

const ROBOT_COLOURS = [0xd98b3a, 0x4f8fd9, 0x8f62c9, 0x3aa88f, 0xc9566f, 0x9aa83a];

function pose(target, p) {
  // [x, y, z, qx, qy, qz, qw]
  target.position.set(p[0], p[1], p[2]);
  target.quaternion.set(p[3], p[4], p[5], p[6]);
}

function matrixOf(p) {
  return new THREE.Matrix4().compose(
    new THREE.Vector3(p[0], p[1], p[2]),
    new THREE.Quaternion(p[3], p[4], p[5], p[6]),
    new THREE.Vector3(1, 1, 1));
}

/// Frees what three.js holds on the GPU for `root` and everything under it (geometries,
/// materials, their textures): a removed object's meshes, lines and labels.
function dispose(root) {
  root.traverse((o) => {
    if (o.geometry) o.geometry.dispose();
    const materials = Array.isArray(o.material) ? o.material : o.material ? [o.material] : [];
    for (const m of materials) {
      if (m.map) m.map.dispose();
      m.dispose();
    }
  });
}

/// Where a label goes: a point in the scene graph that moves with what it names. The text is
/// drawn by the page (HTML, at least 12 px), laid out each drawn frame without overlaps.
/// `rank`: who wins a place when labels would overlap (lower first); `below`: under the point.
function labelAnchor(text, colour, rank, below = false) {
  const anchor = new THREE.Object3D();
  anchor.userData.label = { text, colour, rank, below };
  return anchor;
}

/// The frames at the end of every segment of a robot's chain (base frame), from joint values:
/// each is the previous times the segment's origin times its joint's motion.
export function segmentFrames(robot, q) {
  const frames = [];
  let m = new THREE.Matrix4();
  let j = 0;
  const axis = new THREE.Vector3();
  for (const seg of robot.segments) {
    m = m.clone().multiply(matrixOf(seg.origin));
    if (seg.joint !== 'fixed') {
      const v = q && j < q.length ? q[j] : 0;
      axis.set(seg.axis[0], seg.axis[1], seg.axis[2]).normalize();
      const motion = seg.joint === 'revolute'
        ? new THREE.Matrix4().makeRotationAxis(axis, v)
        : new THREE.Matrix4().makeTranslation(axis.x * v, axis.y * v, axis.z * v);
      m.multiply(motion);
      ++j;
    }
    frames.push(m);
  }
  return frames;
}

export class CellView {
  constructor(container, callbacks) {
    this.container = container;
    this.callbacks = callbacks;  // { select(id), drag(id, position), release(id), pick(id), refused(id) }
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.xr.enabled = true;
    container.prepend(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x15181d);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 100);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(2.9, -2.6, 2.3);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0.9, 0.2, 0.2);
    this.controls.update();
    // Drawn only when something changed: the camera, a state frame, the scene, a drag, the size.
    this.dirty = true;
    this.framesDrawn = 0;
    this.controls.addEventListener('change', () => { this.dirty = true; });
    // The cell, in its own frame (z up); in VR it is turned to the headset's y up.
    this.root = new THREE.Group();
    this.scene.add(this.root);
    this.scene.add(new THREE.HemisphereLight(0xdfe8ff, 0x30343a, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);
    const floor = new THREE.Mesh(new THREE.PlaneGeometry(12, 12),
      new THREE.MeshStandardMaterial({ color: 0x2a2e35, roughness: 0.95 }));
    floor.name = 'floor';
    this.root.add(floor);
    const grid = new THREE.GridHelper(12, 48, 0x3a404a, 0x30353d);
    grid.rotation.x = Math.PI / 2;
    grid.position.z = 0.001;
    this.root.add(grid);
    this.robots = new Map();     // id -> { spec, group, capsules, tool, colour }
    this.objects = new Map();    // id -> { solid, wire, pick, label, box }
    this.locations = [];         // { spec, floorZ, mesh }
    this.raycaster = new THREE.Raycaster();
    this.drag = null;            // { id, offset: Vector3, halfHeight, lastSent }
    this.selected = null;
    this.hovered = null;
    this.labelLayer = document.createElement('div');
    this.labelLayer.id = 'labels';
    this.renderer.domElement.after(this.labelLayer);  // under the notices and requests
    this.labelElements = new Map();  // anchor -> its element
    this.canAct = false;
    // Where a dragged wireframe fits (snap.js); the welding spots drawn while a part is dragged.
    this.snapper = new Snapper();
    this.robotDrawing = { visuals: true, capsules: false };  // see drawRobots
    // Wireframes this page placed (a key, a typed pose) whose drag the session has not answered
    // yet: id -> the drag's ref. State frames do not move them back meanwhile.
    this.placing = new Map();
    this.snapMarks = null;
    this.resize();
    window.addEventListener('resize', () => this.resize());
    this.#pointerEvents();
    this.renderer.setAnimationLoop(() => this.#frame());
  }

  resize() {
    this.dirty = true;
    const w = this.container.clientWidth, h = this.container.clientHeight;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / Math.max(1, h);
    this.camera.updateProjectionMatrix();
  }

  /// The scene of a welcome or scene message: locations and robots (built once), objects.
  setScene(scene) {
    this.dirty = true;
    this.snapper.setScene(scene);
    if (this.locations.length === 0) {
      for (const l of scene.locations) this.#addLocation(l);
      this.#frameCell(scene);
    }
    scene.robots.forEach((r, i) => {
      if (!this.robots.has(r.id)) this.#addRobot(r, ROBOT_COLOURS[i % ROBOT_COLOURS.length]);
      this.setAvailable(r.id, r.available);
    });
    for (const o of scene.objects) {
      const size = o.size_m || [0.1, 0.1, 0.1];
      this.#ensureObject(o.id, o.kind, { center: [0, 0, 0], size_m: size });
      const entry = this.objects.get(o.id);
      entry.solid.position.set(...o.solid).sub(new THREE.Vector3(...entry.box.center));
      if (!this.drag || this.drag.id !== o.id) this.moveWireframe(o.id, o.wireframe);
    }
  }

  /// A state frame: joint values of every robot, poses of every object (new composites too).
  setState(frame) {
    this.dirty = true;
    for (const [id, r] of Object.entries(frame.robots)) {
      const robot = this.robots.get(id);
      if (!robot) continue;
      robot.q = r.q;
      if (r.available !== robot.available) this.setAvailable(id, r.available);
      this.#poseRobot(robot);
      pose(robot.tool, r.tool);
    }
    const seen = new Set();
    for (const [id, o] of Object.entries(frame.objects)) {
      seen.add(id);
      const entry = this.#ensureObject(id, o.kind, o.box);
      pose(entry.solid, o.solid);
      if ((!this.drag || this.drag.id !== id) && !this.placing.has(id)) pose(entry.wire, o.wireframe);
    }
    // Parts welded into a composite are no longer objects of their own.
    for (const [id, entry] of this.objects) {
      if (!seen.has(id)) {
        this.root.remove(entry.solid, entry.wire);
        dispose(entry.solid);
        dispose(entry.wire);
        this.objects.delete(id);
      }
    }
  }

  /// A drag by another operator (or this one, confirmed): the wireframe moves at once, turned
  /// to `yaw` (radians) when given. `ref`: the drag message's; while this page's own placement
  /// of the wireframe (placeWireframe) waits for the session, only its answer moves it.
  moveWireframe(id, position, yaw = undefined, ref = undefined) {
    this.dirty = true;
    // `position` is the box centre.
    const entry = this.objects.get(id);
    if (!entry) return;
    if (this.placing.has(id)) {
      if (this.placing.get(id) !== ref) return;
      this.placing.delete(id);
    }
    if (this.drag && this.drag.id === id) return;
    if (typeof yaw === 'number') turnTo(entry.wire.quaternion, yaw);
    entry.wire.position.set(position[0], position[1], position[2])
      .sub(new THREE.Vector3(...entry.box.center).applyQuaternion(entry.wire.quaternion));
  }

  setAvailable(id, available) {
    this.dirty = true;
    const robot = this.robots.get(id);
    if (!robot) return;
    robot.available = available;
    const materials = [...robot.capsules.map((c) => c.mesh.material),
      ...robot.visuals.filter((v) => !v.ownColour).map((v) => v.material)];
    for (const m of materials) {
      m.color.setHex(available ? robot.colour : 0x555a63);
      m.opacity = available ? 1 : 0.45;
      m.transparent = !available;
    }
  }

  select(id) {
    this.selected = id;
    this.#colourWires();
  }

  /// The wireframe under the pointer (null: none), drawn brighter; the cursor says it can be
  /// taken (or, on a watching page, that it cannot). `all`, when given: every wireframe under
  /// the pointer (more than one: callbacks.overlap says which, and Tab chooses among them).
  hover(id, all = null) {
    if (all) {
      this.underPointer = all;
      if (this.pickChoice && !all.includes(this.pickChoice)) this.pickChoice = null;
      if (this.callbacks.overlap) this.callbacks.overlap(all.length > 1 ? all : [], id);
    }
    if (id === this.hovered) return;
    this.hovered = id;
    this.renderer.domElement.style.cursor = id ? (this.canAct ? 'grab' : 'not-allowed') : '';
    this.#colourWires();
  }

  #colourWires() {
    this.dirty = true;
    for (const [oid, entry] of this.objects) {
      const colour = oid === this.selected ? 0xffe066 : oid === this.hovered ? 0xffffff : 0x9fd0ff;
      entry.wire.material.color.setHex(colour);
    }
  }

  /// Where a point of the world is on the page (CSS pixels in the view), or null behind.
  screenOf(p) {
    const v = new THREE.Vector3(p[0], p[1], p[2]).applyMatrix4(this.root.matrixWorld).project(this.camera);
    if (v.z > 1) return null;
    const r = this.renderer.domElement.getBoundingClientRect();
    return { x: r.left + (v.x + 1) / 2 * r.width, y: r.top + (1 - v.y) / 2 * r.height };
  }

  /// The screen rectangle of an object's box (its wireframe's or its solid's), or null when it
  /// is behind the camera.
  screenBox(id, which = 'wire') {
    const entry = this.objects.get(id);
    if (!entry) return null;
    entry[which].updateMatrix();
    const [cx, cy, cz] = entry.box.center;
    const [sx, sy, sz] = entry.box.size_m;
    let box = null;
    for (const dx of [-0.5, 0.5]) {
      for (const dy of [-0.5, 0.5]) {
        for (const dz of [-0.5, 0.5]) {
          const w = new THREE.Vector3(cx + dx * sx, cy + dy * sy, cz + dz * sz).applyMatrix4(entry[which].matrix);
          const p = this.screenOf([w.x, w.y, w.z]);
          if (!p) return null;
          box = box ? { minX: Math.min(box.minX, p.x), maxX: Math.max(box.maxX, p.x), minY: Math.min(box.minY, p.y), maxY: Math.max(box.maxY, p.y) }
            : { minX: p.x, maxX: p.x, minY: p.y, maxY: p.y };
        }
      }
    }
    return box;
  }

  /// A point of the world that stands for `id`: an object's wireframe centre (its solid's when
  /// it has no wireframe), or a robot's tool centre point; null when the view has neither.
  /// `top`: the top of an object's box instead of its centre (a marker there covers nothing
  /// the operator presses).
  anchorOf(id, top = false) {
    if (this.objects.has(id)) {
      const c = this.objectCentre(id, 'wire');
      if (top) c[2] += this.objects.get(id).box.size_m[2] / 2;
      return c;
    }
    const robot = this.robots.get(id);
    if (!robot) return null;
    robot.tool.updateMatrix();
    return robot.tool.position.toArray();
  }

  /// Turns the camera to `id` (an object or a robot) from where it looks now, and comes within
  /// a metre and a half of it.
  focus(id) {
    const p = this.anchorOf(id);
    if (!p) return;
    const target = new THREE.Vector3(...p);
    const offset = this.camera.position.clone().sub(this.controls.target);
    if (offset.length() > 1.5) offset.setLength(1.5);
    this.controls.target.copy(target);
    this.camera.position.copy(target).add(offset);
    this.controls.update();
    this.dirty = true;
  }

  objectCentre(id, which = 'wire') {
    const entry = this.objects.get(id);
    if (!entry) return null;
    entry[which].updateMatrix();
    const c = new THREE.Vector3(...entry.box.center).applyMatrix4(entry[which].matrix);
    return [c.x, c.y, c.z];
  }

  // ---- building

  /// Looks at the whole cell: robots (with their reach), locations and objects.
  #frameCell(scene) {
    const box = new THREE.Box3();
    for (const r of scene.robots) {
      const b = new THREE.Vector3(...r.base);
      box.expandByPoint(b.clone().addScalar(0.5)).expandByPoint(b.clone().addScalar(-0.5));
    }
    for (const l of scene.locations) box.expandByPoint(new THREE.Vector3(...l.center));
    for (const o of scene.objects) box.expandByPoint(new THREE.Vector3(...o.solid));
    if (box.isEmpty()) return;
    this.cellBox = box;
    this.look('default');
  }

  /// The camera to a preset: `default` (the view the page opens with), `top`, `front` (from
  /// -y), `side` (from +x), or `fit` (the present direction, the whole cell in view). Each frames
  /// the cell as the welcome gave it.
  look(preset) {
    const box = this.cellBox;
    if (!box) return;
    const centre = box.getCenter(new THREE.Vector3());
    centre.z = 0.2;
    const size = box.getSize(new THREE.Vector3()).length();
    const fov = (this.camera.fov * Math.PI) / 180;
    // Far enough that a sphere around the cell fits the narrower of the view's two angles.
    const narrow = Math.min(fov, 2 * Math.atan(Math.tan(fov / 2) * this.camera.aspect));
    const distance = (size / 2) / Math.tan(narrow / 2) * 1.05;
    const directions = {
      default: new THREE.Vector3(0.45, -0.75, 0.62),
      top: new THREE.Vector3(0, -1e-3, 1),
      front: new THREE.Vector3(0, -1, 0.08),
      side: new THREE.Vector3(1, 0, 0.08),
      fit: this.camera.position.clone().sub(this.controls.target),
    };
    const dir = (directions[preset] ?? directions.default).normalize();
    // The default view as it always was (its distance from the cell's diagonal alone).
    const d = preset === 'default' ? (size / 2) / Math.tan(fov / 2) * 1.05 : distance;
    this.controls.target.copy(centre);
    this.camera.position.copy(centre).add(dir.multiplyScalar(d));
    this.controls.update();
    this.dirty = true;
  }

  /// Frame axes: the world's at the origin (x red, y green, z blue, 0.3 m), each robot's at its
  /// base and at its tool centre point; `on` shows or hides them.
  showAxes(on) {
    if (!this.axes) {
      this.axes = new THREE.Group();
      this.axes.add(new THREE.AxesHelper(0.3));
      for (const r of this.robots.values()) {
        const a = new THREE.AxesHelper(0.15);
        r.group.add(a);
        r.baseAxes = a;
      }
      this.root.add(this.axes);
    }
    this.axes.visible = on;
    for (const r of this.robots.values()) {
      if (r.baseAxes) r.baseAxes.visible = on;
      r.toolAxes.visible = on;
    }
    this.dirty = true;
  }

  /// Shows or hides a part of the scene: `kind` is `robot`, `solid`, `wire` or `location`, `id`
  /// its name; hidden wireframes cannot be taken either.
  setVisible(kind, id, on) {
    if (kind === 'robot') {
      const r = this.robots.get(id);
      if (r) { r.group.visible = on; r.tool.visible = on; }
    } else if (kind === 'solid' || kind === 'wire') {
      const e = this.objects.get(id);
      if (e) e[kind].visible = on;
      (this.hidden ??= new Set())[on ? 'delete' : 'add'](`${kind}:${id}`);
    } else if (kind === 'location') {
      const l = this.locations.find((q) => q.spec.name === id);
      if (l) for (const o of [l.mesh, l.pad, l.label]) o.visible = on;
    }
    this.dirty = true;
  }

  /// Whether the labels are drawn.
  showLabels(on) {
    this.labelLayer.hidden = !on;
    this.dirty = true;
  }

  #addLocation(l) {
    const [sx, sy, sz] = l.size_m;
    const colour = { welding: 0xe3b35f, pallet: 0x5fbf7a, parking: 0x6fa8ff }[l.kind] ?? 0xaaaaaa;
    const geometry = new THREE.BoxGeometry(sx, sy, sz);
    const mesh = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({
      color: colour, transparent: true, opacity: 0.07, depthWrite: false }));
    mesh.position.set(...l.center);
    const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geometry),
      new THREE.LineBasicMaterial({ color: colour, transparent: true, opacity: 0.5 }));
    mesh.add(edges);
    const floorZ = l.center[2] - sz / 2;
    const pad = new THREE.Mesh(new THREE.PlaneGeometry(sx, sy), new THREE.MeshBasicMaterial({
      color: colour, transparent: true, opacity: 0.22, depthWrite: false }));
    pad.position.set(l.center[0], l.center[1], floorZ + 0.002);
    const label = labelAnchor(l.name, '#' + colour.toString(16).padStart(6, '0'), 2);
    label.position.set(l.center[0], l.center[1], l.center[2] + sz / 2);
    this.root.add(mesh, pad, label);
    this.locations.push({ spec: l, floorZ, mesh, pad, label });
  }

  #addRobot(r, colour) {
    const group = new THREE.Group();
    pose(group, r.base_pose);
    const capsules = [];
    const frames = segmentFrames(r, null);
    for (const c of r.capsules) {
      const a = c.segment === 0 ? new THREE.Vector3() : new THREE.Vector3().setFromMatrixPosition(frames[c.segment - 1]);
      const b = new THREE.Vector3().setFromMatrixPosition(frames[c.segment]);
      const length = a.distanceTo(b);
      const mesh = new THREE.Mesh(
        new THREE.CapsuleGeometry(c.radius_m, Math.max(length - 2 * c.radius_m, 1e-3), 6, 14),
        new THREE.MeshStandardMaterial({ color: colour, roughness: 0.5, metalness: 0.2 }));
      group.add(mesh);
      capsules.push({ segment: c.segment, mesh });
    }
    const plinth = new THREE.Mesh(new THREE.CylinderGeometry(0.12, 0.14, 0.02, 24),
      new THREE.MeshStandardMaterial({ color: 0x444a55 }));
    plinth.rotation.x = Math.PI / 2;
    plinth.position.z = 0.01;
    group.add(plinth);
    group.add(labelAnchor(r.id, '#' + colour.toString(16).padStart(6, '0'), 1, true));
    // The tool centre point: a small ring and its approach axis.
    const tool = new THREE.Group();
    tool.add(new THREE.Mesh(new THREE.TorusGeometry(0.035, 0.006, 8, 24),
      new THREE.MeshBasicMaterial({ color: 0xffffff })));
    const toolAxes = new THREE.AxesHelper(0.07);
    toolAxes.visible = !!this.axes?.visible;  // with the frame axes, on demand
    tool.add(toolAxes);
    this.root.add(group, tool);
    const visuals = buildVisuals(r, colour, group, () => { this.dirty = true; });
    const robot = { spec: r, group, capsules, visuals, tool, toolAxes, colour, q: null, available: r.available };
    this.robots.set(r.id, robot);
    this.#drawRobot(robot);
    this.#poseRobot(robot);
  }

  /// How robots are drawn: from their URDF visuals (`visuals`) and as the capsules the
  /// simulation collides (`capsules`). A robot whose URDF has no visual is drawn as capsules
  /// whatever the choice: the fallback.
  drawRobots({ visuals = this.robotDrawing.visuals, capsules = this.robotDrawing.capsules } = {}) {
    this.robotDrawing = { visuals, capsules };
    for (const r of this.robots.values()) this.#drawRobot(r);
    this.dirty = true;
  }

  #drawRobot(robot) {
    const { visuals, capsules } = this.robotDrawing;
    const drawn = robot.visuals.some((v) => v.state !== 'not served');
    for (const v of robot.visuals) v.holder.visible = visuals;
    for (const c of robot.capsules) c.mesh.visible = capsules || !drawn || !visuals;
  }

  #poseRobot(robot) {
    const frames = segmentFrames(robot.spec, robot.q);
    const up = new THREE.Vector3(0, 1, 0);
    for (const c of robot.capsules) {
      const a = c.segment === 0 ? new THREE.Vector3() : new THREE.Vector3().setFromMatrixPosition(frames[c.segment - 1]);
      const b = new THREE.Vector3().setFromMatrixPosition(frames[c.segment]);
      c.mesh.position.copy(a).add(b).multiplyScalar(0.5);
      const dir = b.clone().sub(a);
      if (dir.lengthSq() > 1e-12) c.mesh.quaternion.setFromUnitVectors(up, dir.normalize());
    }
    poseVisuals(robot.visuals, frames);
  }

  #ensureObject(id, kind, box) {
    let entry = this.objects.get(id);
    const size = box.size_m;
    if (entry && entry.box.size_m.every((v, i) => Math.abs(v - size[i]) < 1e-6)) return entry;
    if (entry) {
      this.root.remove(entry.solid, entry.wire);
      dispose(entry.solid);
      dispose(entry.wire);
    }
    const geometry = new THREE.BoxGeometry(...size);
    geometry.translate(...box.center);
    const colour = kind === 'obstacle' ? 0xb86a50 : kind === 'pallet' ? 0x9a8560 : 0xc3ccd8;
    const solid = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: colour, roughness: 0.75, metalness: 0.05 }));
    solid.name = 'solid:' + id;
    // The wireframe, a hair larger than the solid so that its edges show on it.
    const wire = new THREE.LineSegments(
      new THREE.EdgesGeometry(new THREE.BoxGeometry(size[0] + 0.006, size[1] + 0.006, size[2] + 0.006).translate(...box.center)),
      new THREE.LineBasicMaterial({ color: 0x9fd0ff }));
    wire.name = 'wire:' + id;
    // An invisible box a little larger than the wireframe: what the pointer picks.
    const pick = new THREE.Mesh(new THREE.BoxGeometry(size[0] + 0.02, size[1] + 0.02, size[2] + 0.02).translate(...box.center),
      new THREE.MeshBasicMaterial());
    pick.visible = false;  // the raycaster still meets it
    pick.userData.object = id;
    wire.add(pick);
    const label = labelAnchor(id, '#c9ced8', 3);
    label.userData.label.object = id;
    label.position.set(box.center[0], box.center[1], box.center[2] + size[2] / 2);
    wire.add(label);
    this.root.add(solid, wire);
    entry = { solid, wire, pick, box: { center: box.center, size_m: size }, kind };
    this.objects.set(id, entry);
    // What the operator hid stays hidden when the object is made again.
    for (const k of ['solid', 'wire']) if (this.hidden?.has(`${k}:${id}`)) entry[k].visible = false;
    if (this.selected === id) this.select(id);
    return entry;
  }

  // ---- the operator's hand: mouse (and XR controllers, through the same three calls)

  /// Which object's wireframe a ray is aimed at, if any: of the wireframes it meets, the one
  /// whose centre is nearest the ray in angle (what the hand points at), not the first met: a
  /// part dropped where an obstacle stands is taken by pressing on its centre.
  pickRay(ray) {
    const all = this.picksOf(ray);
    if (all.length === 0) return null;
    // The operator chose another of those under the pointer (Tab): that one, while it is there.
    const chosen = this.pickChoice && all.find((h) => h.id === this.pickChoice);
    const h = chosen ?? all[0];
    return { id: h.id, point: h.point, all: all.map((q) => q.id) };
  }

  /// Every visible wireframe a ray meets, the one whose centre is nearest the ray in angle first.
  picksOf(ray) {
    // The poses of the last frames may not have been rendered yet (a busy machine).
    this.root.updateMatrixWorld(true);
    this.raycaster.ray.copy(ray);
    const picks = [...this.objects.values()].filter((e) => e.wire.visible).map((e) => e.pick);
    const out = [];
    for (const hit of this.raycaster.intersectObjects(picks, false)) {
      const id = hit.object.userData.object;
      if (out.some((q) => q.id === id)) continue;
      const entry = this.objects.get(id);
      const centre = new THREE.Vector3(...entry.box.center).applyMatrix4(entry.wire.matrixWorld);
      const along = centre.clone().sub(ray.origin).dot(ray.direction);
      out.push({ id, point: hit.point, angle: Math.atan2(ray.distanceToPoint(centre), Math.max(along, 1e-6)) });
    }
    return out.sort((a, b) => a.angle - b.angle);
  }

  /// Tab over overlapping wireframes: the next of those under the pointer is the one a press
  /// takes (and is highlighted). False when there is nothing to choose from.
  cyclePick() {
    const all = this.underPointer || [];
    if (all.length < 2) return false;
    const at = all.indexOf(this.hovered);
    this.pickChoice = all[(at + 1) % all.length];
    this.hover(this.pickChoice, all);
    return true;
  }

  /// Where a ray puts a dragged wireframe's box centre: on a location's floor when it meets one
  /// (the nearest), else on the cell's floor; resting there (half its height above).
  dropPoint(worldRay, halfHeight) {
    // In the cell's frame: its floor and locations are planes of constant z there.
    this.root.updateMatrixWorld(true);
    const ray = worldRay.clone().applyMatrix4(this.root.matrixWorld.clone().invert());
    let best = null;
    // The box centre goes where the pointer's ray meets the plane it rests at, so that the
    // wireframe stays under the pointer.
    for (const l of this.locations) {
      const plane = new THREE.Plane(new THREE.Vector3(0, 0, 1), -(l.floorZ + halfHeight));
      const p = ray.intersectPlane(plane, new THREE.Vector3());
      if (!p) continue;
      const [cx, cy] = l.spec.center, [sx, sy] = l.spec.size_m;
      if (Math.abs(p.x - cx) > sx / 2 || Math.abs(p.y - cy) > sy / 2) continue;
      const d = p.distanceTo(ray.origin);
      if (!best || d < best.d) best = { p, d, location: l.spec.name };
    }
    if (!best) {
      const p = ray.intersectPlane(new THREE.Plane(new THREE.Vector3(0, 0, 1), -halfHeight), new THREE.Vector3());
      if (!p) return null;
      best = { p, location: null };
    }
    return best;
  }

  beginDrag(id, ray) {
    this.dirty = true;
    const entry = this.objects.get(id);
    if (!entry || !this.canAct) return false;
    const centre = new THREE.Vector3(...this.objectCentre(id));
    const half = entry.box.size_m[2] / 2;
    const drop = this.dropPoint(ray, half);
    // Keep where the hand took hold of it: the wireframe does not jump to the pointer.
    const offset = drop ? centre.clone().sub(drop.p).setZ(0) : new THREE.Vector3();
    this.root.updateMatrixWorld(true);
    // The other wireframes stand still while this one is dragged: its targets are made once.
    const targets = this.snapper.targets(id, this);
    this.drag = { id, offset, half, lastSent: 0, last: null, snap: null, targets,
      centreOffset: new THREE.Vector3(...entry.box.center) };
    this.#showSpots(id, targets);
    this.select(id);
    this.callbacks.select(id);
    return true;
  }

  /// Puts the wireframe of `id` with its box centre at `p` ([x, y, z]), turned to heading `yaw`
  /// (radians about the vertical; undefined: as it is), as a drag does: select, drag there,
  /// release; no snapping (a typed pose, a nudge, a turn). False when the page may not act.
  placeWireframe(id, p, yaw = undefined) {
    const entry = this.objects.get(id);
    if (!entry || !this.canAct || this.drag) return false;
    this.select(id);
    this.callbacks.select(id);
    if (typeof yaw === 'number') turnTo(entry.wire.quaternion, yaw);
    entry.wire.position.set(...p).sub(new THREE.Vector3(...entry.box.center).applyQuaternion(entry.wire.quaternion));
    this.dirty = true;
    const ref = this.callbacks.drag(id, p, yaw);
    if (ref) this.placing.set(id, ref);
    this.callbacks.release(id);
    return true;
  }

  /// The heading of the wireframe of `id` about the vertical (radians), or null.
  wireYaw(id) {
    const entry = this.objects.get(id);
    return entry ? yawOf(entry.wire.quaternion) : null;
  }

  /// The session refused the message `ref`: a placement waiting for it waits no more.
  refusedRef(ref) {
    for (const [id, r] of this.placing) if (r === ref) this.placing.delete(id);
  }

  /// A step on the floor by the arrow keys, as the operator sees it: `right` metres to the
  /// right on screen, `away` metres away from the camera, along the cell's x or y axis
  /// (whichever the screen direction is nearer), so that steps add up exactly.
  floorStep(right, away) {
    const forward = new THREE.Vector3();
    this.camera.getWorldDirection(forward);
    forward.applyQuaternion(this.root.getWorldQuaternion(new THREE.Quaternion()).invert()).setZ(0);
    if (forward.lengthSq() < 1e-9) forward.set(0, 1, 0);
    forward.normalize();
    const side = new THREE.Vector3(forward.y, -forward.x, 0);  // to the right of forward, z up
    const axis = (v) => (Math.abs(v.x) >= Math.abs(v.y) ? new THREE.Vector3(Math.sign(v.x), 0, 0) : new THREE.Vector3(0, Math.sign(v.y), 0));
    return axis(side).multiplyScalar(right).add(axis(forward).multiplyScalar(away)).toArray();
  }

  /// `free`: no snapping (the operator holds Alt).
  moveDrag(ray, force = false, free = false) {
    this.dirty = true;
    if (!this.drag) return;
    const drop = this.dropPoint(ray, this.drag.half);
    if (!drop) return;
    const p = drop.p.add(this.drag.offset);
    const snap = free ? null : this.snapper.nearest(this.drag.targets, p);
    if (snap) p.set(...snap.centre);
    this.#placeDragged(p, snap, force);
  }

  /// The dragged wireframe's box centre to `p` (Vector3): drawn there at once, sent to the
  /// session (at most 30 a second, unless `force`).
  #placeDragged(p, snap, force) {
    const entry = this.objects.get(this.drag.id);
    if (entry) {
      // Local prediction: the wireframe follows the hand; the session's answer confirms it.
      entry.wire.position.copy(p).sub(this.drag.centreOffset.clone().applyQuaternion(entry.wire.quaternion));
    }
    if ((snap?.text ?? null) !== (this.drag.snap?.text ?? null)) {
      this.drag.snap = snap;
      this.#colourSpots(snap);
      if (this.callbacks.snap) this.callbacks.snap(this.drag.id, snap);
    }
    this.drag.last = [p.x, p.y, p.z];
    const now = performance.now();
    if (force || now - this.drag.lastSent > 33) {
      this.drag.lastSent = now;
      this.callbacks.drag(this.drag.id, this.drag.last);
    }
  }

  endDrag(ray, free = false) {
    this.dirty = true;
    if (!this.drag) return;
    if (ray) this.moveDrag(ray, true, free);
    else if (this.drag.last) this.callbacks.drag(this.drag.id, this.drag.last);
    const id = this.drag.id;
    const snap = this.drag.snap;
    this.drag = null;
    this.#hideSpots();
    if (this.callbacks.snap && snap) this.callbacks.snap(id, null, snap);
    this.callbacks.release(id);
  }

  /// While a part is dragged: its welding spots (moving with it) and those of the parts it could
  /// meet, small; the pair that meets at the snapped pose, large and green.
  #showSpots(id, targets) {
    this.#hideSpots();
    const group = new THREE.Group();
    // A dot of a few pixels whatever the distance: a spot is a point, and a millimetre-sized
    // ball would vanish at the default view.
    const geometry = new THREE.BufferGeometry().setAttribute('position', new THREE.Float32BufferAttribute([0, 0, 0], 3));
    const marks = new Map();  // "object/spot" -> points
    const mark = (parent, key, xyz) => {
      const m = new THREE.Points(geometry, new THREE.PointsMaterial({
        color: 0xff9f43, size: 7, sizeAttenuation: false, depthTest: false }));
      m.renderOrder = 10;
      m.position.set(...xyz);
      parent.add(m);
      marks.set(key, m);
    };
    const entry = this.objects.get(id);
    for (const s of this.snapper.spots.get(id) || []) mark(entry.wire, `${id}/${s.name}`, s.xyz);
    for (const t of targets) {
      if (t.kind === 'weld' && !marks.has(`${t.mate}/${t.mateSpot}`)) mark(group, `${t.mate}/${t.mateSpot}`, t.spotAt);
    }
    this.root.add(group);
    this.snapMarks = { group, geometry, marks, dragged: id };
  }

  #colourSpots(snap) {
    if (!this.snapMarks) return;
    const on = snap && snap.kind === 'weld'
      ? new Set([`${this.snapMarks.dragged}/${snap.spot}`, `${snap.mate}/${snap.mateSpot}`]) : new Set();
    for (const [key, m] of this.snapMarks.marks) {
      m.material.color.setHex(on.has(key) ? 0x5fff8a : 0xff9f43);
      m.material.size = on.has(key) ? 13 : 7;
      m.userData.lit = on.has(key);
    }
    this.dirty = true;
  }

  #hideSpots() {
    if (!this.snapMarks) return;
    for (const m of this.snapMarks.marks.values()) {
      m.parent.remove(m);
      m.material.dispose();
    }
    this.snapMarks.geometry.dispose();
    this.root.remove(this.snapMarks.group);
    this.snapMarks = null;
    this.dirty = true;
  }

  #pointerRay(event) {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((event.clientX - r.left) / r.width) * 2 - 1,
      -((event.clientY - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    return this.raycaster.ray.clone();
  }

  #pointerEvents() {
    const el = this.renderer.domElement;
    el.addEventListener('pointerdown', (e) => {
      if (e.button !== 0) return;
      const ray = this.#pointerRay(e);
      const hit = this.pickRay(ray);
      if (!hit) return;
      if (!this.canAct) {
        // A watching page takes nothing and selects nothing; the press does not orbit either.
        this.controls.enabled = false;
        this.refusedPress = true;
        this.callbacks.refused(hit.id);
        e.preventDefault();
        return;
      }
      this.callbacks.pick(hit.id);
      if (this.beginDrag(hit.id, ray)) {
        this.controls.enabled = false;
        el.setPointerCapture(e.pointerId);
        e.preventDefault();
      }
    });
    el.addEventListener('pointermove', (e) => {
      if (this.drag) {
        this.moveDrag(this.#pointerRay(e), false, e.altKey);
        return;
      }
      if (e.buttons !== 0) return;  // orbiting or panning
      const hit = this.pickRay(this.#pointerRay(e));
      this.hover(hit ? hit.id : null, hit ? hit.all : []);
    });
    el.addEventListener('pointerleave', () => this.hover(null, []));
    const up = (e) => {
      if (this.refusedPress) {
        this.refusedPress = false;
        this.controls.enabled = true;
      }
      if (!this.drag) return;
      this.endDrag(this.#pointerRay(e), e.altKey);
      this.controls.enabled = true;
    };
    el.addEventListener('pointerup', up);
    el.addEventListener('pointercancel', up);
  }

  /// Places each label at its anchor on screen. Of labels that would overlap, the one of the
  /// selected or hovered object wins, then robots, locations and objects, in that order; the
  /// others are hidden (hovering or selecting their object shows them).
  #layoutLabels() {
    const anchors = [];
    this.root.traverseVisible((o) => { if (o.userData.label) anchors.push(o); });
    const live = new Set(anchors);
    for (const [a, e] of this.labelElements) {
      if (!live.has(a)) {
        e.remove();
        this.labelElements.delete(a);
      }
    }
    const view = this.renderer.domElement.getBoundingClientRect();
    const rank = (a) => {
      const l = a.userData.label;
      return l.object && (l.object === this.selected || l.object === this.hovered) ? 0 : l.rank;
    };
    anchors.sort((a, b) => rank(a) - rank(b));
    const placed = [];
    const w = new THREE.Vector3();
    for (const a of anchors) {
      const l = a.userData.label;
      let e = this.labelElements.get(a);
      if (!e) {
        e = document.createElement('div');
        e.className = 'label' + (l.below ? ' below' : '');
        e.textContent = l.text;
        e.style.color = l.colour;
        if (l.object) e.dataset.object = l.object;
        this.labelLayer.append(e);
        this.labelElements.set(a, e);
      }
      a.getWorldPosition(w);
      const v = w.project(this.camera);
      if (v.z > 1 || Math.abs(v.x) > 1 || Math.abs(v.y) > 1) {
        e.hidden = true;
        continue;
      }
      const x = (v.x + 1) / 2 * view.width, y = (1 - v.y) / 2 * view.height;
      e.hidden = false;
      const width = e.offsetWidth, height = e.offsetHeight;
      const box = { x0: x - width / 2, x1: x + width / 2, y0: l.below ? y + 4 : y - height - 4, y1: l.below ? y + 4 + height : y - 4 };
      if (placed.some((p) => box.x0 < p.x1 && p.x0 < box.x1 && box.y0 < p.y1 && p.y0 < box.y1)) {
        e.hidden = true;
        continue;
      }
      placed.push(box);
      e.style.left = `${box.x0}px`;
      e.style.top = `${box.y0}px`;
    }
  }

  #frame() {
    if (this.beforeFrame) this.beforeFrame();  // the newest state frame received, if any
    const presenting = this.renderer.xr.isPresenting;
    if (!this.dirty && !presenting) return;
    this.dirty = false;
    if (this.onXRFrame && presenting) this.onXRFrame();
    this.renderer.render(this.scene, this.camera);
    this.#layoutLabels();
    this.framesDrawn += 1;
    if (this.onFrame) this.onFrame();
  }
}
