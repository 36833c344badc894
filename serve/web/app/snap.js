// Snapping a dragged wireframe to where it fits, from the scenario's own data (the welcome):
// - a weld: a welding spot of the dragged part on a welding spot of another object's wireframe
//   (the same process), the two boxes touching, not overlapping. The spots then meet exactly,
//   well within the `Aligned` constraint's `weld_contact_m`;
// - a location: the dragged box resting on the location's floor at its centre.
// The dragged part keeps its orientation; a target within `distanceM` of where the hand would put
// the box centre wins, the nearest first.

import * as THREE from 'three';

/// Box centres and spots in the cell's frame (metres, z up). `view`: the CellView, for the
/// wireframes' poses and boxes and the locations.
export class Snapper {
  constructor() {
    this.spots = new Map();   // object id -> [{ name, xyz, process }] in the object's frame
    this.contactM = 0.01;     // the welcome's weld_contact_m
    this.distanceM = 0.04;    // how near a target must be to snap (0: never)
  }

  setScene(scene) {
    for (const o of scene.objects) this.spots.set(o.id, o.welding_spots || []);
    if (typeof scene.weld_contact_m === 'number') this.contactM = scene.weld_contact_m;
  }

  /// Every pose the object `id` would fit at, as { centre: [x, y, z] (box centre), kind,
  /// mate, spot, mateSpot, spotAt: [x, y, z], text }.
  targets(id, view) {
    const entry = view.objects.get(id);
    if (!entry) return [];
    const out = [];
    const q = entry.wire.quaternion;
    const boxCentre = new THREE.Vector3(...entry.box.center);
    const half = halfExtents(entry.box.size_m, q);
    for (const s of this.spots.get(id) || []) {
      // The spot from the box centre, turned as the wireframe stands.
      const d = new THREE.Vector3(...s.xyz).sub(boxCentre).applyQuaternion(q);
      for (const [other, o] of view.objects) {
        if (other === id || !o.wire.visible) continue;  // a hidden wireframe is no mate
        o.wire.updateMatrix();
        const oCentre = new THREE.Vector3(...o.box.center).applyMatrix4(o.wire.matrix);
        const oHalf = halfExtents(o.box.size_m, o.wire.quaternion);
        for (const t of this.spots.get(other) || []) {
          if (t.process !== s.process) continue;
          const at = new THREE.Vector3(...t.xyz).applyMatrix4(o.wire.matrix);
          const centre = at.clone().sub(d);
          // Touching, not inside one another (a millimetre of overlap allowed for rounding).
          const overlap = [0, 1, 2].every((k) =>
            Math.abs(centre.getComponent(k) - oCentre.getComponent(k)) < half[k] + oHalf[k] - 0.001);
          if (overlap) continue;
          out.push({ centre: centre.toArray(), kind: 'weld', mate: other, spot: s.name, mateSpot: t.name,
            spotAt: at.toArray(), text: `${s.name} of ${id} meets ${t.name} of ${other}` });
        }
      }
    }
    for (const l of view.locations) {
      const [cx, cy] = l.spec.center;
      out.push({ centre: [cx, cy, l.floorZ + half[2]], kind: 'location', mate: l.spec.name,
        text: `${id} at the centre of ${l.spec.name}` });
    }
    return out;
  }

  /// The target to snap to for a box centre `p` (Vector3), or null: the nearest within the
  /// snapping distance.
  nearest(targets, p) {
    if (!(this.distanceM > 0)) return null;
    let best = null;
    for (const t of targets) {
      const d = Math.hypot(t.centre[0] - p.x, t.centre[1] - p.y, t.centre[2] - p.z);
      if (d <= this.distanceM && (!best || d < best.d)) best = { ...t, d };
    }
    return best;
  }
}

/// Half the extents, along the cell's axes, of a box of `size` turned by `q`.
function halfExtents(size, q) {
  const m = new THREE.Matrix3().setFromMatrix4(new THREE.Matrix4().makeRotationFromQuaternion(q));
  const e = m.elements;  // column-major
  return [0, 1, 2].map((row) =>
    (Math.abs(e[row]) * size[0] + Math.abs(e[row + 3]) * size[1] + Math.abs(e[row + 6]) * size[2]) / 2);
}

/// The heading of an orientation `q` (a THREE.Quaternion, in the cell's frame) about the cell's
/// vertical axis, radians in [-pi, pi]: the angle of its x axis seen from above; for an x axis
/// standing vertical, the angle of its y axis less a quarter turn (core::yaw_of, the session's).
export function yawOf(q) {
  const x = new THREE.Vector3(1, 0, 0).applyQuaternion(q);
  if (Math.hypot(x.x, x.y) > 1e-9) return Math.atan2(x.y, x.x);
  const y = new THREE.Vector3(0, 1, 0).applyQuaternion(q);
  return normalAngle(Math.atan2(y.y, y.x) - Math.PI / 2);
}

/// Turns `q` in place about the cell's vertical axis until its heading is `yaw` (its tilt kept:
/// core::with_yaw).
export function turnTo(q, yaw) {
  const turn = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 0, 1), normalAngle(yaw - yawOf(q)));
  return q.premultiply(turn);
}

/// An angle in radians brought into [-pi, pi].
export function normalAngle(a) {
  return a - 2 * Math.PI * Math.round(a / (2 * Math.PI));
}
