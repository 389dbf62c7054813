/* armsim page: the spatial arm in 3D with three.js (WebGL), from the scene the server
 * streams (the renderer's primitives, in its world frame: X right, Y up, Z toward the
 * default camera; m). The camera is the renderer's orbit camera (azimuth, elevation,
 * distance about a target, vertical field of view), so the server's PNG can be asked for
 * with the same one (frame.png?camera=az,el,dist). app.js drives it through
 * window.armView3d. */
import * as THREE from '/vendor/three.module.min.js';

let renderer = null, scene = null, camera = null, staticGroup = null, movingGroup = null, light = null;
const orbit = { az: 30, el: 20, dist: 3, target: [0, -0.5, 0], fov: 30 };
let onOrbit = () => {}, onPick = () => {};

function material(color) { return new THREE.MeshLambertMaterial({ color }); }

/* one primitive of the scene document as a mesh */
function mesh(q) {
  if (q.kind === 'tube') {
    const pts = q.points.map((p) => new THREE.Vector3(p[0], p[1], p[2]));
    if (pts.length < 2) return null;
    const curve = pts.length === 2 ? new THREE.LineCurve3(pts[0], pts[1]) : new THREE.CatmullRomCurve3(pts);
    const g = new THREE.TubeGeometry(curve, Math.max(1, 2 * (pts.length - 1)), q.radius, 12, false);
    return new THREE.Mesh(g, material(q.color));
  }
  if (q.kind === 'sphere') {
    const m = new THREE.Mesh(new THREE.SphereGeometry(q.radius, 16, 12), material(q.color));
    m.position.set(q.center[0], q.center[1], q.center[2]);
    return m;
  }
  if (q.kind === 'box') {
    const size = [0, 1, 2].map((i) => Math.max(1e-4, Math.abs(q.hi[i] - q.lo[i])));
    const m = new THREE.Mesh(new THREE.BoxGeometry(size[0], size[1], size[2]), material(q.color));
    m.position.set((q.lo[0] + q.hi[0]) / 2, (q.lo[1] + q.hi[1]) / 2, (q.lo[2] + q.hi[2]) / 2);
    return m;
  }
  if (q.kind === 'cone') {
    const b = new THREE.Vector3(...q.base), a = new THREE.Vector3(...q.apex), axis = a.clone().sub(b);
    const m = new THREE.Mesh(new THREE.ConeGeometry(q.radius, axis.length(), 16), material(q.color));
    m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.clone().normalize());
    m.position.copy(b.clone().add(a).multiplyScalar(0.5));
    return m;
  }
  return null;
}

function fill(group, primitives) {
  for (const c of group.children.slice()) {
    group.remove(c);
    c.geometry.dispose();
    c.material.dispose();
  }
  for (const q of primitives) {
    const m = mesh(q);
    if (m) group.add(m);
  }
}

/* the renderer's camera: eye = target - dist f, f = (-sin az cos el, -sin el, -cos az cos el) */
function place() {
  const az = orbit.az * Math.PI / 180, el = orbit.el * Math.PI / 180;
  const f = [-Math.sin(az) * Math.cos(el), -Math.sin(el), -Math.cos(az) * Math.cos(el)];
  camera.position.set(...orbit.target.map((t, i) => t - orbit.dist * f[i]));
  camera.up.set(0, 1, 0);
  camera.lookAt(...orbit.target);
  light.position.copy(camera.position);
}

function render() {
  if (!renderer) return;
  place();
  renderer.render(scene, camera);
}

function setOrbit(az, el, dist) {
  orbit.az = ((az + 540) % 360) - 180;
  orbit.el = Math.max(-89, Math.min(89, el));
  orbit.dist = Math.max(0.05, Math.min(100, dist));
  render();
  onOrbit(orbit);
}

/* the world point under pixel (x, y) on the plane through `through`, facing the camera */
function pick(x, y, through) {
  const w = renderer.domElement.clientWidth || renderer.domElement.width;
  const h = renderer.domElement.clientHeight || renderer.domElement.height;
  const ray = new THREE.Raycaster();
  ray.setFromCamera(new THREE.Vector2(2 * x / w - 1, 1 - 2 * y / h), camera);
  const normal = camera.getWorldDirection(new THREE.Vector3()).negate();
  const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(normal, new THREE.Vector3(...through));
  const hit = new THREE.Vector3();
  return ray.ray.intersectPlane(plane, hit) ? [hit.x, hit.y, hit.z] : null;
}

function wire(canvas) {
  let down = null;
  canvas.addEventListener('pointerdown', (e) => { down = { x: e.offsetX, y: e.offsetY, az: orbit.az, el: orbit.el, moved: false }; });
  canvas.addEventListener('pointermove', (e) => {
    if (!down) return;
    const dx = e.offsetX - down.x, dy = e.offsetY - down.y;
    if (Math.hypot(dx, dy) > 4) down.moved = true;
    if (down.moved) setOrbit(down.az - 0.4 * dx, down.el + 0.4 * dy, orbit.dist);
  });
  canvas.addEventListener('pointerup', (e) => {
    if (down && !down.moved) onPick(e.offsetX, e.offsetY);
    down = null;
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    setOrbit(orbit.az, orbit.el, orbit.dist * (e.deltaY > 0 ? 1.1 : 1 / 1.1));
  }, { passive: false });
  canvas.addEventListener('keydown', (e) => {
    const k = { ArrowLeft: [-5, 0, 1], ArrowRight: [5, 0, 1], ArrowUp: [0, 5, 1], ArrowDown: [0, -5, 1],
                '+': [0, 0, 1 / 1.1], '=': [0, 0, 1 / 1.1], '-': [0, 0, 1.1] }[e.key];
    if (!k) return;
    e.preventDefault();
    setOrbit(orbit.az + k[0], orbit.el + k[1], orbit.dist * k[2]);
  });
}

window.armView3d = {
  /* the canvas; callbacks for a changed orbit and a click (canvas pixels) */
  init(canvas, orbitChanged, picked) {
    onOrbit = orbitChanged;
    onPick = picked;
    if (renderer) return true;
    try {
      renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      renderer = null;
      return false;
    }
    scene = new THREE.Scene();
    camera = new THREE.PerspectiveCamera(orbit.fov, canvas.width / canvas.height, 0.01, 200);
    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    light = new THREE.DirectionalLight(0xffffff, 0.9);
    scene.add(light);
    staticGroup = new THREE.Group();
    movingGroup = new THREE.Group();
    scene.add(staticGroup, movingGroup);
    wire(canvas);
    return true;
  },
  /* the scene's static part (GET .../scene): background, camera, clamp and arrow */
  setScene(doc) {
    if (!renderer) return;
    scene.background = new THREE.Color(doc.background);
    const c = doc.camera;
    Object.assign(orbit, { az: c.azimuth_deg, el: c.elevation_deg, dist: c.distance_m, target: c.target, fov: c.fov_deg });
    camera.fov = c.fov_deg;
    camera.aspect = c.width / c.height;
    camera.updateProjectionMatrix();
    fill(staticGroup, doc.primitives);
    render();
    onOrbit(orbit);
  },
  /* what moves, with every state */
  update(primitives) {
    if (!renderer) return;
    fill(movingGroup, primitives);
    render();
  },
  orbit,
  pick,
  /* the canvas pixel of a world point */
  project(p) {
    const v = new THREE.Vector3(p[0], p[1], p[2]).project(camera);
    const c = renderer.domElement;
    return [(v.x + 1) / 2 * (c.clientWidth || c.width), (1 - v.y) / 2 * (c.clientHeight || c.height)];
  },
};
window.dispatchEvent(new Event('armview3d'));
