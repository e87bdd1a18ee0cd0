// The 3D view: both arches in the occlusion frame (each arch's file frame moved by its
// occlusion.xml transform), an orthographic camera (so that a scale bar is true
// everywhere), orbit controls for mouse and touch, standard views, per-arch opacity and
// displacement, per-tooth visibility, BVH-accelerated picking for the ruler and the hover.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { acceleratedRaycast, computeBoundsTree, disposeBoundsTree } from 'three-mesh-bvh';

THREE.BufferGeometry.prototype.computeBoundsTree = computeBoundsTree;
THREE.BufferGeometry.prototype.disposeBoundsTree = disposeBoundsTree;
THREE.Mesh.prototype.raycast = acceleratedRaycast;

export const ARCHES = ['maxillary', 'mandible'];

// Each FDI tooth its own colour: the hue walks round the arch, quadrants apart in lightness.
export function toothColour(fdi) {
  const quadrant = Math.floor(fdi / 10), position = fdi % 10;
  const hue = ((position - 1) / 8 + (quadrant % 2 ? 0 : 0.5 / 8)) % 1;
  return new THREE.Color().setHSL(hue, 0.65, quadrant <= 2 ? 0.55 : 0.45);
}

// Area-weighted vertex normals as BufferGeometry.computeVertexNormals makes them, over the
// typed arrays (a third of its time: no Vector3 per corner on 100k triangles).
function vertexNormals(p, index) {
  const n = new Float32Array(p.length);
  for (let t = 0; t < index.length; t += 3) {
    const a = 3 * index[t], b = 3 * index[t + 1], c = 3 * index[t + 2];
    const ux = p[c] - p[b], uy = p[c + 1] - p[b + 1], uz = p[c + 2] - p[b + 2];
    const vx = p[a] - p[b], vy = p[a + 1] - p[b + 1], vz = p[a + 2] - p[b + 2];
    const x = uy * vz - uz * vy, y = uz * vx - ux * vz, z = ux * vy - uy * vx;
    for (const v of [a, b, c]) {
      n[v] += x;
      n[v + 1] += y;
      n[v + 2] += z;
    }
  }
  for (let v = 0; v < n.length; v += 3) {
    const length = Math.hypot(n[v], n[v + 1], n[v + 2]) || 1;
    n[v] /= length;
    n[v + 1] /= length;
    n[v + 2] /= length;
  }
  return n;
}

function geometryOf(positions, index) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  g.setIndex(new THREE.BufferAttribute(index, 1));
  g.setAttribute('normal', new THREE.BufferAttribute(vertexNormals(positions, index), 3));
  g.computeBoundingBox();
  return g;  // its BVH is built on the first pick: the first frame does not wait for it
}

// The labelled teeth as ONE geometry (one buffer, one draw list, one BVH): its triangles
// sorted by FDI label into one group per tooth, each group its own material (colour,
// visibility). Returns the geometry and the FDI numbers in group order.
function teethGeometry(ply) {
  const { index, labels } = ply;
  const byTooth = new Map();
  for (let t = 0; t < index.length; t += 3) {
    const fdi = labels[index[t]];
    if (fdi <= 0) continue;
    if (!byTooth.has(fdi)) byTooth.set(fdi, []);
    byTooth.get(fdi).push(t);
  }
  const fdis = [...byTooth.keys()].sort((p, q) => p - q);
  const sorted = new Uint32Array(3 * fdis.reduce((n, f) => n + byTooth.get(f).length, 0));
  const groups = [];
  let at = 0;
  fdis.forEach((fdi, material) => {
    const start = at;
    for (const t of byTooth.get(fdi)) sorted.set(index.subarray(t, t + 3), (at += 3) - 3);
    groups.push([start, at - start, material]);
  });
  const g = geometryOf(ply.positions, sorted);
  for (const [start, count, material] of groups) g.addGroup(start, count, material);
  return { geometry: g, fdis };
}

// Whether WebGL here is drawn in software: the browser refuses a context that must not
// have a "major performance caveat", or names a software renderer (Chromium started with
// SwiftShader allowed does not refuse it).
function softwareRendering() {
  const probe = document.createElement('canvas');
  const gl = probe.getContext('webgl2', { failIfMajorPerformanceCaveat: true });
  if (!gl) return true;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const renderer = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /SwiftShader|llvmpipe|softpipe|Software|Basic Render/i.test(renderer);
}

const archMaterial = (arch) => new THREE.MeshStandardMaterial({
  color: arch === 'maxillary' ? 0xe8dcc4 : 0xd8d0c0, roughness: 0.7, metalness: 0,
  polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,  // the teeth drawn over it win
});
const toothMaterial = (fdi) => new THREE.MeshStandardMaterial({ color: toothColour(fdi), roughness: 0.5 });

export const identityMatrix = () => new THREE.Matrix4();

// rows "a b c d; e f g h; i j k l" (occlusion.xml) as a Matrix4.
export function matrixFromRows(rows) {
  const v = rows.split(';').map((r) => r.trim().split(/\s+/).map(Number));
  if (v.length !== 3 || v.some((r) => r.length !== 4 || r.some((x) => !Number.isFinite(x))))
    throw new Error('occlusion.xml: a transform is not 3 rows of 4 numbers');
  return new THREE.Matrix4().set(...v[0], ...v[1], ...v[2], 0, 0, 0, 1);
}

export class Scene3D {
  constructor(canvas) {
    this.canvas = canvas;
    // Multisampling costs a software renderer (SwiftShader, llvmpipe: a PC or VM without a
    // GPU) three times the frame; a GPU does it for nothing.
    this.software = softwareRendering();
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: !this.software, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1);
    this.renderer.setClearColor(0xf4f4f0, 1);
    this.renderer.localClippingEnabled = true;  // the virtual cut clips the arches' materials only
    this.scene = new THREE.Scene();
    this.camera = new THREE.OrthographicCamera(-1, 1, 1, -1, -10000, 10000);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x666666, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 1.4);
    this.camera.add(key);
    key.position.set(0.3, 0.5, 1);
    this.scene.add(this.camera);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = false;
    this.controls.addEventListener('change', () => this.render());
    this.arches = {};
    this.markers = new THREE.Group();
    this.scene.add(this.markers);
    this.show = 'both';
    this.frames = 0;
    this.clipPlane = null;
    this.beforeRender = [];  // run before each frame (the cut's sections follow the arches)
    new ResizeObserver(() => this.resize()).observe(canvas);
  }

  // arches: { maxillary: { ply, teeth: ply|null, occlusion: Matrix4 }, mandible: ... }
  setModel(arches, phases = {}) {
    const t0 = performance.now();
    for (const name of ARCHES) {
      const a = arches[name];
      if (!a) continue;
      const group = new THREE.Group();
      group.matrixAutoUpdate = false;
      const base = new THREE.Mesh(geometryOf(a.ply.positions, a.ply.index), archMaterial(name));
      base.userData = { arch: name };
      group.add(base);
      const teeth = new Map();  // FDI → its material
      let teethMesh = null;
      if (a.teeth && a.teeth.labels) {
        const { geometry, fdis } = teethGeometry(a.teeth);
        const materials = fdis.map(toothMaterial);
        fdis.forEach((fdi, i) => teeth.set(fdi, materials[i]));
        teethMesh = new THREE.Mesh(geometry, materials);
        teethMesh.userData = { arch: name, labels: a.teeth.labels, teeth };
        group.add(teethMesh);
      }
      this.scene.add(group);
      const box = new THREE.Box3().setFromBufferAttribute(base.geometry.getAttribute('position'));
      this.arches[name] = { group, base, teeth, teethMesh, occlusion: a.occlusion, box, open: 0, turn: 0, opacity: 1 };
      this.place(name);
    }
    phases.geometry = performance.now() - t0;
    this.resize();
    this.view('occlusal');
  }

  // The arch's group: occlusion transform, then opened along the occlusal axis (z of the
  // occlusion frame) and turned about a left-right hinge through its posterior end.
  place(name) {
    const a = this.arches[name];
    const sign = name === 'maxillary' ? 1 : -1;
    const posterior = a.box.max.y;
    const hinge = new THREE.Matrix4().makeTranslation(0, posterior, 0)
      .multiply(new THREE.Matrix4().makeRotationX(THREE.MathUtils.degToRad(a.turn * sign)))
      .multiply(new THREE.Matrix4().makeTranslation(0, -posterior, 0));
    const open = new THREE.Matrix4().makeTranslation(0, 0, sign * a.open);
    a.group.matrix.copy(open).multiply(hinge).multiply(a.occlusion);
    a.group.matrixWorldNeedsUpdate = true;
    this.render();
  }
  move(name, { open, turn }) {
    const a = this.arches[name];
    if (!a) return;
    if (open !== undefined) a.open = open;
    if (turn !== undefined) a.turn = turn;
    this.place(name);
  }
  setOpacity(name, value) {
    const a = this.arches[name];
    if (!a) return;
    a.opacity = value;
    for (const material of [a.base.material, ...a.teeth.values()]) {
      material.opacity = value;
      material.transparent = value < 0.999;  // opaque otherwise: markers are drawn after the transparent
      material.depthWrite = value >= 0.999;
      material.needsUpdate = true;
    }
    this.render();
  }
  setTooth(name, fdi, visible) {
    const material = this.arches[name]?.teeth.get(fdi);
    if (material) material.visible = visible;
    this.render();
  }
  setShow(show) {
    this.show = show;
    for (const name of ARCHES) if (this.arches[name]) this.arches[name].group.visible = show === 'both' || show === name;
    this.view(this.lastView || 'occlusal');
  }

  visibleBox() {
    const box = new THREE.Box3();
    for (const name of ARCHES) {
      const a = this.arches[name];
      if (a && a.group.visible) box.union(a.box.clone().applyMatrix4(a.group.matrix));
    }
    return box;
  }

  // occlusal (towards the teeth of the arch shown; from above for both), frontal, left, right.
  view(name) {
    this.lastView = name;
    const dirs = {
      occlusal: [new THREE.Vector3(0, 0, this.show === 'maxillary' ? -1 : 1), new THREE.Vector3(0, -1, 0)],
      frontal: [new THREE.Vector3(0, -1, 0), new THREE.Vector3(0, 0, 1)],
      left: [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 0, 1)],
      right: [new THREE.Vector3(-1, 0, 0), new THREE.Vector3(0, 0, 1)],
    };
    this.viewAlong(...(dirs[name] || dirs.occlusal));
  }
  // The camera on the side `dir` of the visible model, looking at its centre, `up` up.
  viewAlong(dir, up) {
    const box = this.visibleBox();
    if (box.isEmpty()) return;
    const centre = box.getCenter(new THREE.Vector3());
    const radius = box.getSize(new THREE.Vector3()).length() / 2;
    this.camera.up.copy(up);
    this.camera.position.copy(centre).addScaledVector(dir, radius * 4);
    this.camera.zoom = 1;
    this.halfHeight = radius * 1.05;
    this.resize();
    this.controls.target.copy(centre);
    this.camera.lookAt(centre);
    this.controls.update();
    this.render();
  }
  reset() {
    for (const name of ARCHES) if (this.arches[name]) { this.move(name, { open: 0, turn: 0 }); this.setOpacity(name, 1); }
    for (const a of Object.values(this.arches)) for (const material of a.teeth.values()) material.visible = true;
    this.view('occlusal');
  }

  resize() {
    const w = this.canvas.clientWidth || 800, h = this.canvas.clientHeight || 600;
    this.renderer.setSize(w, h, false);
    const half = this.halfHeight || 50;
    this.camera.top = half;
    this.camera.bottom = -half;
    this.camera.left = -half * (w / h);
    this.camera.right = half * (w / h);
    this.camera.updateProjectionMatrix();
    this.render();
  }
  // Millimetres per pixel of the canvas (orthographic: the same everywhere).
  mmPerPixel() {
    return (this.camera.top - this.camera.bottom) / this.camera.zoom / this.renderer.domElement.height;
  }

  // Renders at the next animation frame, once however many changes asked for it (a
  // software-rendered frame of a big model costs tens of milliseconds).
  render() {
    if (this.pending || this.preparing) return;
    this.pending = requestAnimationFrame(() => this.renderNow());
  }
  renderNow() {
    if (this.pending) cancelAnimationFrame(this.pending);
    this.pending = 0;
    this.preparing = true;
    try {
      for (const prepare of this.beforeRender) prepare();
    } finally {
      this.preparing = false;
    }
    this.renderer.render(this.scene, this.camera);
    this.frames += 1;
  }

  // Turns the camera by deg about its up axis through the target and renders at once.
  orbit(deg) {
    const offset = this.camera.position.clone().sub(this.controls.target);
    offset.applyAxisAngle(this.camera.up.clone().normalize(), THREE.MathUtils.degToRad(deg));
    this.camera.position.copy(this.controls.target).add(offset);
    this.camera.lookAt(this.controls.target);
    this.renderNow();
    const gl = this.renderer.getContext();
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));  // waits for the frame
  }

  // The arches' materials clipped by this THREE.Plane (its negative side hidden), or by none.
  setClipping(plane) {
    this.clipPlane = plane;
    for (const a of Object.values(this.arches))
      for (const material of [a.base.material, ...a.teeth.values()]) {
        material.clippingPlanes = plane ? [plane] : null;
        material.needsUpdate = true;
      }
    this.render();
  }
  viewDirection() {
    return this.camera.getWorldDirection(new THREE.Vector3());
  }

  // The first surface under client point (x, y): { point (occlusion frame), arch, fdi } or null.
  pick(clientX, clientY) {
    this.scene.updateMatrixWorld();  // the camera or an arch may have moved since the last frame
    const rect = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const targets = [];
    for (const a of Object.values(this.arches)) {
      if (!a.group.visible) continue;
      // Indirect: the arch's BVH leaves its triangles in the order loaded, the order the
      // cut chains its sections in (section.js, as the night's cuts).
      if (!a.base.geometry.boundsTree) a.base.geometry.computeBoundsTree({ indirect: true });
      if (a.teethMesh && !a.teethMesh.geometry.boundsTree) a.teethMesh.geometry.computeBoundsTree();
      targets.push(a.base, ...(a.teethMesh ? [a.teethMesh] : []));
    }
    // Every hit (a raycast ignores a hidden group's material), nearest first; a hidden
    // tooth's hits are dropped.
    const fdiOf = (h) => (h.object.userData.labels ? h.object.userData.labels[h.face.a] : 0);
    const hits = ray.intersectObjects(targets, false)
      .filter((h) => !h.object.userData.teeth || h.object.userData.teeth.get(fdiOf(h))?.visible)
      .filter((h) => !this.clipPlane || this.clipPlane.distanceToPoint(h.point) >= 0);  // not what the cut hides
    if (!hits.length) return null;
    // A tooth coincides with its arch's surface: prefer it at the same depth.
    const first = hits[0];
    const tooth = hits.find((h) => fdiOf(h) > 0 && h.distance - first.distance < 0.05);
    const hit = tooth || first;
    return { point: hit.point.clone(), arch: hit.object.userData.arch, fdi: fdiOf(hit) };
  }

  // A point of an arch's file frame (PLY, measurements.xml) in client pixels.
  project(arch, x, y, z) {
    this.scene.updateMatrixWorld();
    const a = this.arches[arch];
    const p = new THREE.Vector3(x, y, z).applyMatrix4(a.group.matrix).project(this.camera);
    const rect = this.canvas.getBoundingClientRect();
    return { x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height };
  }
  // A point of the occlusion frame in client pixels.
  projectWorld(point) {
    this.camera.updateMatrixWorld();
    const p = point.clone().project(this.camera);
    const rect = this.canvas.getBoundingClientRect();
    return { x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height };
  }
  toWorld(arch, x, y, z) {
    return new THREE.Vector3(x, y, z).applyMatrix4(this.arches[arch].group.matrix);
  }

  clearMarkers() {
    for (const m of [...this.markers.children]) {
      m.geometry.dispose();
      this.markers.remove(m);
    }
    this.render();
  }
  // Red spheres (and a line between consecutive pairs) at these occlusion-frame points.
  mark(points, { line = false, colour = 0xd01010 } = {}) {
    const radius = Math.max(0.25, this.mmPerPixel() * 4);
    for (const p of points) {
      const s = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 12), new THREE.MeshBasicMaterial({ color: colour, depthTest: false, transparent: true }));
      s.position.copy(p);
      s.renderOrder = 10;
      this.markers.add(s);
    }
    if (line && points.length >= 2) {
      const l = new THREE.Line(new THREE.BufferGeometry().setFromPoints(points), new THREE.LineBasicMaterial({ color: colour, depthTest: false, transparent: true }));
      l.renderOrder = 10;
      this.markers.add(l);
    }
    this.render();
  }
}
