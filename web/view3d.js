/* armsim page: the arm in 3D with three.js (WebGL), from the scene the server streams
 * (the renderer's primitives, in its world frame: X right, Y up, Z toward the default
 * camera; m). The camera is the renderer's orbit camera (azimuth, elevation, distance
 * about a target, vertical field of view), so the server's PNG can be asked for with the
 * same one (frame.png?camera=az,el,dist,tx,ty,tz). By default the camera is fitted to the
 * arm's current extent (its target and distance, at the orbit's azimuth and elevation)
 * with every state; held, it stays where it is. The world (obstacles, free objects,
 * contact force arrows) is drawn over the scene; an obstacle's handle (a plane's) or body
 * (a sphere's, a capsule's) dragged moves it, on the plane through the grip that faces
 * the camera. app.js drives it through window.armView3d. */
import * as THREE from '/vendor/three.module.min.js';

let renderer = null, scene = null, camera = null, staticGroup = null, movingGroup = null, light = null;
let worldGroup = null, obstacleKey = '', objectKey = '';
let grips = [];            // per obstacle: the meshes a drag takes it by
let onDrag = () => {};
const orbit = { az: 30, el: 20, dist: 3, target: [0, -0.5, 0], fov: 30 };
let onOrbit = () => {}, onPick = () => {}, onHold = () => {};
let held = false;          // the camera held: no automatic fit
let samples = [];          // the arm's extent: [x, y, z, r] per point of the moving primitives

/* the arm spans this fraction of the view's half-size in its tighter direction */
const FILL = 0.8;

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

/* the points of the moving primitives, each with its radius: the arm's extent */
function extent(primitives) {
  const out = [];
  for (const q of primitives) {
    if (q.kind === 'tube') for (const p of q.points) out.push([p[0], p[1], p[2], q.radius]);
    else if (q.kind === 'sphere') out.push([...q.center, q.radius]);
    else if (q.kind === 'box') {
      for (let k = 0; k < 8; k++) out.push([(k & 1 ? q.hi : q.lo)[0], (k & 2 ? q.hi : q.lo)[1], (k & 4 ? q.hi : q.lo)[2], 0]);
    } else if (q.kind === 'cone') out.push([...q.base, q.radius], [...q.apex, 0]);
  }
  return out.filter((p) => p.every(Number.isFinite));
}

const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

/* the renderer's camera axes: f = (-sin az cos el, -sin el, -cos az cos el) from the eye
 * to the target, r = f x up, u = r x f; eye = target - dist f */
function axes(az_deg, el_deg) {
  const az = az_deg * Math.PI / 180, el = el_deg * Math.PI / 180;
  const f = [-Math.sin(az) * Math.cos(el), -Math.sin(el), -Math.cos(az) * Math.cos(el)];
  const rl = Math.hypot(f[2], f[0]);
  const r = [-f[2] / rl, 0, f[0] / rl];
  const u = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]];
  return { f, r, u };
}

function aspect() { return camera ? camera.aspect : 4 / 3; }

/* the least distance from a target (c, camera-axis coordinates) at which every point of
 * P (the same, with its radius) is within FILL of the view's half-size (tan of half the
 * field, vertical tv and horizontal th) and in front of the near plane (0.05 d) */
function reach(P, c, tv, th) {
  let d = 1e-3;
  for (const [x, y, z, rad] of P) {
    const depth = z - c[2];
    d = Math.max(d, (Math.abs(x - c[0]) + rad) / (FILL * th) - depth, (Math.abs(y - c[1]) + rad) / (FILL * tv) - depth,
                 (rad - depth) / 0.9);
  }
  return d;
}

/* the target and distance that frame the points at the orbit's azimuth and elevation:
 * every point (with its radius) within FILL of the view's half-size, the points'
 * projected extent centred (a few rounds: the perspective moves the centre) */
function fitted(pts) {
  const { f, r, u } = axes(orbit.az, orbit.el);
  const tv = Math.tan(orbit.fov * Math.PI / 360), th = tv * aspect();
  const P = pts.map((p) => [dot(p, r), dot(p, u), dot(p, f), p[3]]);  // camera-axis coordinates
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of P)
    for (let i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], p[i] - p[3]); hi[i] = Math.max(hi[i], p[i] + p[3]); }
  const c = [0, 1, 2].map((i) => (lo[i] + hi[i]) / 2);
  let d = 0;
  for (let round = 0; round < 4; round++) {
    d = reach(P, c, tv, th);
    /* the projected extent, in units of the view's half-size, and its centre's shift */
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const [x, y, z, rad] of P) {
      const w = d + z - c[2];
      x0 = Math.min(x0, (x - rad - c[0]) / (w * th)); x1 = Math.max(x1, (x + rad - c[0]) / (w * th));
      y0 = Math.min(y0, (y - rad - c[1]) / (w * tv)); y1 = Math.max(y1, (y + rad - c[1]) / (w * tv));
    }
    c[0] += (x0 + x1) / 2 * d * th;
    c[1] += (y0 + y1) / 2 * d * tv;
  }
  const target = [0, 1, 2].map((i) => c[0] * r[i] + c[1] * u[i] + c[2] * f[i]);
  return { target, dist: Math.max(0.05, Math.min(100, d)) };
}

/* the camera to the arm's current extent; false when there is no arm yet */
function fitNow() {
  if (!samples.length) return false;
  const fit = fitted(samples);
  orbit.target = fit.target;
  orbit.dist = fit.dist;
  return true;
}

function place() {
  const { f } = axes(orbit.az, orbit.el);
  camera.position.set(...orbit.target.map((t, i) => t - orbit.dist * f[i]));
  camera.up.set(0, 1, 0);
  camera.lookAt(...orbit.target);
  /* as the renderer: near and far from the distance */
  camera.near = Math.max(0.005, orbit.dist * 0.05);
  camera.far = orbit.dist * 10 + 2;
  camera.updateProjectionMatrix();
  light.position.copy(camera.position);
}

function render() {
  if (!renderer) return;
  place();
  renderer.render(scene, camera);
}

/* a user's orbit: drag and arrow keys turn it (refitted unless held), the wheel and +/-
 * zoom it (which holds the camera: the user chose that distance) */
function setOrbit(az, el, dist) {
  orbit.az = ((az + 540) % 360) - 180;
  orbit.el = Math.max(-89, Math.min(89, el));
  if (dist !== orbit.dist) setHold(true);
  orbit.dist = Math.max(0.05, Math.min(100, dist));
  if (!held) fitNow();
  render();
  onOrbit(orbit);
}

function setHold(h) {
  h = !!h;
  if (h === held) return;
  held = h;
  if (!held && fitNow()) { render(); onOrbit(orbit); }
  onHold(held);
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

/* the obstacle whose grip is under pixel (x, y): {index, point} or null */
function gripAt(x, y) {
  if (!grips.length) return null;
  const w = renderer.domElement.clientWidth || renderer.domElement.width;
  const h = renderer.domElement.clientHeight || renderer.domElement.height;
  const ray = new THREE.Raycaster();
  ray.setFromCamera(new THREE.Vector2(2 * x / w - 1, 1 - 2 * y / h), camera);
  const hit = ray.intersectObjects(grips.flat(), false)[0];
  return hit ? { index: hit.object.userData.obstacle, point: [hit.point.x, hit.point.y, hit.point.z] } : null;
}

/* the world point under pixel (x, y) on the plane through `point` square to `normal` */
function pickOnPlane(x, y, point, normal) {
  const w = renderer.domElement.clientWidth || renderer.domElement.width;
  const h = renderer.domElement.clientHeight || renderer.domElement.height;
  const ray = new THREE.Raycaster();
  ray.setFromCamera(new THREE.Vector2(2 * x / w - 1, 1 - 2 * y / h), camera);
  const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(new THREE.Vector3(...normal).normalize(), new THREE.Vector3(...point));
  const hit = new THREE.Vector3();
  return ray.ray.intersectPlane(plane, hit) ? [hit.x, hit.y, hit.z] : null;
}

/* drawing a path (the follow mode): null, or {plane: {point, normal}, fn(phase, point)} */
let drawing = null, stroking = false;

function wire(canvas) {
  let down = null, drag = null;
  canvas.addEventListener('pointerdown', (e) => {
    if (drawing) { /* a stroke on the drawing's plane, instead of an orbit */
      const p = pickOnPlane(e.offsetX, e.offsetY, drawing.plane.point, drawing.plane.normal);
      if (!p) return;
      stroking = true;
      canvas.setPointerCapture(e.pointerId);
      drawing.fn('start', p);
      return;
    }
    const g = gripAt(e.offsetX, e.offsetY);
    if (g) {
      drag = g;
      canvas.setPointerCapture(e.pointerId);
      onDrag(g.index, [0, 0, 0], 'start');
      return;
    }
    down = { x: e.offsetX, y: e.offsetY, az: orbit.az, el: orbit.el, moved: false };
  });
  canvas.addEventListener('pointermove', (e) => {
    if (drawing) {
      const p = stroking && pickOnPlane(e.offsetX, e.offsetY, drawing.plane.point, drawing.plane.normal);
      if (p) drawing.fn('move', p);
      return;
    }
    if (drag) {
      const p = pick(e.offsetX, e.offsetY, drag.point);
      if (p) onDrag(drag.index, [p[0] - drag.point[0], p[1] - drag.point[1], p[2] - drag.point[2]], 'move');
      return;
    }
    if (!down) {
      canvas.style.cursor = gripAt(e.offsetX, e.offsetY) ? 'move' : '';
      return;
    }
    const dx = e.offsetX - down.x, dy = e.offsetY - down.y;
    if (Math.hypot(dx, dy) > 4) down.moved = true;
    if (down.moved) setOrbit(down.az - 0.4 * dx, down.el + 0.4 * dy, orbit.dist);
  });
  canvas.addEventListener('pointerup', (e) => {
    if (drawing) {
      if (stroking) drawing.fn('end', null);
      stroking = false;
      return;
    }
    if (drag) {
      onDrag(drag.index, null, 'end');
      drag = null;
      return;
    }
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

/* --- the world: obstacles, objects, contact force arrows --- */

const PLANE_SIZE = 1.2;    // m, the square a plane is drawn as, centred on its handle
const HANDLE_RADIUS = 0.012;
let obstacleGroup = null, objectGroup = null, arrowGroup = null;
const arrowPool = [];

function clear(group) {
  for (const c of group.children.slice()) {
    group.remove(c);
    c.traverse((o) => { if (o.geometry) o.geometry.dispose(); if (o.material) o.material.dispose(); });
  }
}

/* a capsule (or a sphere, a = b) between a and b */
function capsuleMesh(a, b, radius, mat) {
  const A = new THREE.Vector3(...a), B = new THREE.Vector3(...b), axis = B.clone().sub(A), len = axis.length();
  const m = new THREE.Mesh(len > 1e-9 ? new THREE.CapsuleGeometry(radius, len, 6, 16) : new THREE.SphereGeometry(radius, 20, 14), mat);
  if (len > 1e-9) m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.normalize());
  m.position.copy(A.add(B).multiplyScalar(0.5));
  return m;
}

function glass(color) {
  return new THREE.MeshLambertMaterial({ color, transparent: true, opacity: 0.28, side: THREE.DoubleSide, depthWrite: false });
}

function buildWorld(w) {
  if (!obstacleGroup) {
    obstacleGroup = new THREE.Group();
    objectGroup = new THREE.Group();
    arrowGroup = new THREE.Group();
    worldGroup.add(obstacleGroup, objectGroup, arrowGroup);
  }
  const colors = w.colors || {};
  /* obstacles: made again when they change; a plane's square follows its handle */
  const key = JSON.stringify(w.obstacles.map((o) => ({ ...o, handle: o.type === 'plane' ? null : o.handle })));
  if (key !== obstacleKey) {
    obstacleKey = key;
    clear(obstacleGroup);
    grips = w.obstacles.map((o, i) => {
      const body = o.type === 'plane'
        ? new THREE.Mesh(new THREE.PlaneGeometry(PLANE_SIZE, PLANE_SIZE), glass(colors.obstacle))
        : o.type === 'sphere' ? capsuleMesh(o.center, o.center, o.radius, glass(colors.obstacle))
                              : capsuleMesh(o.a, o.b, o.radius, glass(colors.obstacle));
      body.renderOrder = 1;
      if (o.type === 'plane') {
        body.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), new THREE.Vector3(...o.normal).normalize());
        body.add(new THREE.LineSegments(new THREE.EdgesGeometry(body.geometry), new THREE.LineBasicMaterial({ color: colors.obstacle })));
      }
      const handle = new THREE.Mesh(new THREE.SphereGeometry(HANDLE_RADIUS, 16, 12), new THREE.MeshLambertMaterial({ color: '#1f2126' }));
      body.userData = { obstacle: i, plane: o.type === 'plane' };
      handle.userData = { obstacle: i, handle: true };
      obstacleGroup.add(body, handle);
      return o.type === 'plane' ? [handle] : [handle, body];
    });
  }
  w.obstacles.forEach((o, i) => {
    for (const m of obstacleGroup.children)
      if (m.userData.obstacle === i && (m.userData.handle || m.userData.plane)) m.position.set(...o.handle);
  });
  /* objects: made again when their kinds change, placed with each state */
  const okey = JSON.stringify(w.objects.map((o) => [o.type, o.radius, o.type === 'capsule' ? Math.hypot(o.a[0] - o.b[0], o.a[1] - o.b[1], o.a[2] - o.b[2]).toFixed(6) : 0]));
  if (okey !== objectKey) {
    objectKey = okey;
    clear(objectGroup);
    for (const o of w.objects) {
      const mat = new THREE.MeshLambertMaterial({ color: colors.object });
      objectGroup.add(o.type === 'sphere' ? capsuleMesh(o.center, o.center, o.radius, mat) : capsuleMesh(o.a, o.b, o.radius, mat));
    }
  }
  w.objects.forEach((o, i) => {
    const m = objectGroup.children[i];
    if (!m) return;
    if (o.type === 'sphere') { m.position.set(...o.center); return; }
    const A = new THREE.Vector3(...o.a), B = new THREE.Vector3(...o.b);
    m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), B.clone().sub(A).normalize());
    m.position.copy(A.add(B).multiplyScalar(0.5));
  });
  /* arrows: a pool, shown as many as there are */
  while (arrowPool.length < w.arrows.length) {
    const a = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, colors.arrow || 0xd81b60);
    /* drawn over everything: an arrow starts at the obstacle's surface, often inside the arm's tube */
    for (const part of [a.line, a.cone]) { part.material.depthTest = false; part.renderOrder = 3; }
    arrowPool.push(a);
    arrowGroup.add(a);
  }
  arrowPool.forEach((a, i) => {
    const v = w.arrows[i];
    const len = v ? Math.hypot(...v.vec) : 0;
    a.visible = len > 1e-5;
    if (!a.visible) return;
    a.position.set(...v.from);
    a.setDirection(new THREE.Vector3(...v.vec).normalize());
    a.setLength(len, Math.min(0.4 * len, 0.02), Math.min(0.25 * len, 0.01));
  });
}

/* --- the follow mode: the target's path and the target --- */

let followGroup = null, followLine = null, followDot = null, followKey = '';

function buildFollow(f) {
  if (!followGroup) {
    followGroup = new THREE.Group();
    worldGroup.add(followGroup);
    followDot = new THREE.Mesh(new THREE.SphereGeometry(0.008, 16, 12),
                               new THREE.MeshBasicMaterial({ color: f.color || '#e08a00', depthTest: false }));
    followDot.renderOrder = 4;
    followGroup.add(followDot);
  }
  const key = JSON.stringify(f.path || []);
  if (key !== followKey) {
    followKey = key;
    if (followLine) {
      followGroup.remove(followLine);
      followLine.geometry.dispose();
      followLine.material.dispose();
      followLine = null;
    }
    if (f.path && f.path.length > 1) {
      const g = new THREE.BufferGeometry().setFromPoints(f.path.map((p) => new THREE.Vector3(...p)));
      followLine = new THREE.Line(g, new THREE.LineBasicMaterial({ color: f.color || '#e08a00', depthTest: false }));
      followLine.renderOrder = 4;
      followGroup.add(followLine);
    }
  }
  followDot.visible = !!f.target;
  if (f.target) followDot.position.set(...f.target);
}

window.armView3d = {
  /* the canvas; callbacks for a changed orbit (by the user, a fit or the scene), a
   * click (canvas pixels) and a changed hold (a zoom holds the camera) */
  init(canvas, orbitChanged, picked, holdChanged) {
    onOrbit = orbitChanged;
    onPick = picked;
    onHold = holdChanged || (() => {});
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
    worldGroup = new THREE.Group();
    scene.add(staticGroup, movingGroup, worldGroup);
    wire(canvas);
    return true;
  },
  /* the scene's static part (GET .../scene): background, camera, clamp and arrow; a new
   * session starts from the server's camera (unless held), then the fit takes over */
  setScene(doc) {
    if (!renderer) return;
    scene.background = new THREE.Color(doc.background);
    const c = doc.camera;
    /* held, the camera stays as it is, also across sessions */
    if (!held) Object.assign(orbit, { az: c.azimuth_deg, el: c.elevation_deg, dist: c.distance_m, target: c.target.slice() });
    orbit.fov = c.fov_deg;
    samples = [];
    camera.fov = c.fov_deg;
    camera.aspect = c.width / c.height;
    camera.updateProjectionMatrix();
    fill(staticGroup, doc.primitives);
    render();
    onOrbit(orbit);
  },
  /* what moves, with every state; the camera follows the arm's extent unless held */
  update(primitives) {
    if (!renderer) return;
    fill(movingGroup, primitives);
    samples = extent(primitives);
    if (!held) fitNow();  // follow the arm
    render();
  },
  /* the world with each state (before update draws it), in the scene's frame (m): obstacles [{type: plane,
   * normal, handle (where the plane is drawn and taken hold of) | sphere, center, radius
   * | capsule, a, b, radius; handle}], objects [{sphere | capsule ...}], arrows [{from,
   * vec}] (vec: the force times the page's scale), colors {obstacle, object, arrow} */
  setWorld(w) {
    if (renderer) buildWorld(w);  /* drawn with the next update or render */
  },
  /* the follow mode's drawing, in the scene's frame (m): {path: [[X, Y, Z], ...] | null,
   * target: [X, Y, Z] | null, color}; drawn with the next update or render */
  setFollow(f) {
    if (renderer) buildFollow(f);
  },
  /* what the follow drawing shows: the path's points (0: none) and the target, or null */
  get follow() {
    return { points: followLine ? followLine.geometry.attributes.position.count : 0,
             target: followDot && followDot.visible ? followDot.position.toArray() : null };
  },
  /* drawing a path: {plane: {point, normal} (the scene's frame), fn(phase 'start' |
   * 'move' | 'end', point | null)} takes the view's pointer (no orbit, no pick) until
   * null */
  drawPath(d) {
    drawing = d || null;
    stroking = false;
    if (renderer) renderer.domElement.style.cursor = drawing ? 'crosshair' : '';
  },
  /* fn(index, delta (m, this frame) | null, 'start' | 'move' | 'end') for obstacle drags */
  dragObstacles(fn) { onDrag = fn || (() => {}); },
  /* fit the camera to the arm now (held or not) */
  fit() {
    if (!renderer || !fitNow()) return;
    render();
    onOrbit(orbit);
  },
  /* hold the camera (no automatic fit), or let it follow the arm again */
  hold: setHold,
  get held() { return held; },
  orbit,
  pick,
  /* the canvas pixel of a world point */
  project(p) {
    if (!renderer) return [NaN, NaN];
    const v = new THREE.Vector3(p[0], p[1], p[2]).project(camera);
    const c = renderer.domElement;
    return [(v.x + 1) / 2 * (c.clientWidth || c.width), (1 - v.y) / 2 * (c.clientHeight || c.height)];
  },
};
window.dispatchEvent(new Event('armview3d'));
