// Robots drawn from their URDF visuals (the welcome's `visuals` of each robot): boxes,
// cylinders and spheres as the URDF gives them, meshes (STL, COLLADA) through three.js's
// loaders from where `mrs serve` serves them (`files/...`, under the scenario's folder). Each
// visual is posed in its link's frame: the end frame of its segment of the chain (the base for
// segment -1) times its origin. The simulation collides capsules, not these (scene.js draws the
// capsules; the scene tree toggles both).

import * as THREE from 'three';

function matrixOf(p) {
  return new THREE.Matrix4().compose(new THREE.Vector3(p[0], p[1], p[2]),
    new THREE.Quaternion(p[3], p[4], p[5], p[6]), new THREE.Vector3(1, 1, 1));
}

// Each loader once, when a mesh first needs it.
const loaders = {};
function loaderFor(url) {
  const stl = /\.stl$/i.test(url);
  const key = stl ? 'stl' : 'dae';
  if (!loaders[key]) {
    loaders[key] = stl
      ? import('three/addons/loaders/STLLoader.js').then((m) => new m.STLLoader())
      : import('three/addons/loaders/ColladaLoader.js').then((m) => new m.ColladaLoader());
  }
  return { kind: key, loader: loaders[key] };
}

/// The visuals of robot `spec`, added to `group` (the robot's base frame): [{ segment, origin,
/// holder, shape, url, state }]. `state`: 'drawn', 'loading', 'not served' (a mesh without a
/// url) or 'failed: why'. `changed()` is called when a mesh has come.
export function buildVisuals(spec, colour, group, changed) {
  const out = [];
  for (const v of spec.visuals || []) {
    const holder = new THREE.Group();
    holder.matrixAutoUpdate = false;
    const rgba = v.rgba;
    const material = new THREE.MeshStandardMaterial({ color: rgba ? new THREE.Color(rgba[0], rgba[1], rgba[2]) : colour,
      roughness: 0.55, metalness: 0.2, transparent: !!rgba && rgba[3] < 1, opacity: rgba ? rgba[3] : 1 });
    const entry = { segment: v.segment, link: v.link, origin: matrixOf(v.origin), holder, shape: v.shape,
      url: v.url ?? null, state: 'drawn', material, ownColour: !!rgba };
    let geometry = null;
    if (v.shape === 'box') geometry = new THREE.BoxGeometry(...v.size_m);
    else if (v.shape === 'sphere') geometry = new THREE.SphereGeometry(v.radius_m, 24, 16);
    else if (v.shape === 'cylinder') {
      // URDF's cylinder stands along z, three.js's along y.
      geometry = new THREE.CylinderGeometry(v.radius_m, v.radius_m, v.length_m, 24).rotateX(Math.PI / 2);
    }
    if (geometry) holder.add(new THREE.Mesh(geometry, material));
    else if (v.shape === 'mesh') loadMesh(entry, v, changed);
    holder.userData.visual = entry;
    group.add(holder);
    out.push(entry);
  }
  return out;
}

function loadMesh(entry, v, changed) {
  if (!entry.url) {
    entry.state = 'not served';
    return;
  }
  entry.state = 'loading';
  const { kind, loader } = loaderFor(entry.url);
  loader.then((l) => l.loadAsync(entry.url)).then((result) => {
    let object;
    if (kind === 'stl') {
      result.computeVertexNormals();
      object = new THREE.Mesh(result, entry.material);
    } else {
      object = result.scene;
      // The loader turns a Z-up file to three.js's Y-up; the cell is Z-up, as URDF meshes are.
      object.rotation.set(0, 0, 0);
    }
    // The URDF's scale on top of the file's own (a COLLADA file's unit: the loader scales the
    // scene by it).
    object.scale.multiply(new THREE.Vector3(...(v.scale || [1, 1, 1])));
    entry.holder.add(object);
    entry.state = 'drawn';
    changed();
  }).catch((e) => {
    entry.state = `failed: ${e?.message || e}`;
    changed();
  });
}

/// Poses each visual from the segment frames (scene.js segmentFrames, in the base frame).
export function poseVisuals(visuals, frames) {
  for (const v of visuals) {
    const link = v.segment < 0 ? new THREE.Matrix4() : frames[v.segment];
    if (!link) continue;
    v.holder.matrix.multiplyMatrices(link, v.origin);
    v.holder.matrixWorldNeedsUpdate = true;
  }
}
