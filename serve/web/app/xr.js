// "Enter VR" where the browser offers WebXR: the cell is turned to the headset's y-up frame,
// and a controller's ray takes hold of a wireframe, drags and lets go through the view's own
// beginDrag / moveDrag / endDrag, the mouse's path.

import * as THREE from 'three';

/// The "Enter VR" button: a session that fails to start (no headset, refused, taken) says why
/// beside the button instead of failing unseen.
function vrButton(renderer, slot) {
  const button = document.createElement('button');
  button.id = 'enter-vr';
  button.textContent = 'Enter VR';
  const why = document.createElement('span');
  why.id = 'xr-error';
  why.className = 'bad';
  why.hidden = true;
  button.addEventListener('click', async () => {
    why.hidden = true;
    if (renderer.xr.isPresenting) {
      renderer.xr.getSession().end();
      return;
    }
    try {
      const session = await navigator.xr.requestSession('immersive-vr',
        { optionalFeatures: ['local-floor', 'bounded-floor'] });
      await renderer.xr.setSession(session);
      button.textContent = 'Exit VR';
      session.addEventListener('end', () => { button.textContent = 'Enter VR'; });
    } catch (e) {
      why.textContent = `VR did not start: ${e && e.message ? e.message : String(e)}`;
      why.hidden = false;
    }
  });
  slot.append(button, why);
}

export function enableXR(view, slot) {
  if (!('xr' in navigator)) return;
  navigator.xr.isSessionSupported('immersive-vr').then((ok) => {
    if (ok) vrButton(view.renderer, slot);
  }).catch(() => {});

  const renderer = view.renderer;
  renderer.xr.addEventListener('sessionstart', () => {
    // MRS is z up, WebXR y up; stand the operator a metre from the cell.
    view.root.rotation.x = -Math.PI / 2;
    view.root.position.set(-0.8, 0, -1.2);
  });
  renderer.xr.addEventListener('sessionend', () => {
    view.root.rotation.x = 0;
    view.root.position.set(0, 0, 0);
  });

  const rayOf = (controller) => {
    const m = controller.matrixWorld;
    const origin = new THREE.Vector3().setFromMatrixPosition(m);
    const dir = new THREE.Vector3(0, 0, -1).transformDirection(m);
    return new THREE.Ray(origin, dir);
  };
  for (let i = 0; i < 2; ++i) {
    const controller = renderer.xr.getController(i);
    const line = new THREE.Line(
      new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3(0, 0, -4)]),
      new THREE.LineBasicMaterial({ color: 0xffffff }));
    controller.add(line);
    view.scene.add(controller);
    controller.addEventListener('selectstart', () => {
      const hit = view.pickRay(rayOf(controller));
      if (hit && view.beginDrag(hit.id, rayOf(controller))) controller.userData.dragging = true;
    });
    controller.addEventListener('selectend', () => {
      if (!controller.userData.dragging) return;
      controller.userData.dragging = false;
      view.endDrag(rayOf(controller));
    });
    const previous = view.onXRFrame;
    view.onXRFrame = () => {
      if (previous) previous();
      if (controller.userData.dragging) view.moveDrag(rayOf(controller));
    };
  }
}
