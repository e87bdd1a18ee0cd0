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

function geometryOf(ply, triangleFilter) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(ply.positions, 3));
  let index = ply.index;
  if (triangleFilter) {
    const kept = [];
    for (let t = 0; t < index.length; t += 3) if (triangleFilter(index[t])) kept.push(index[t], index[t + 1], index[t + 2]);
    index = new Uint32Array(kept);
  }
  g.setIndex(new THREE.BufferAttribute(index, 1));
  g.computeVertexNormals();
  g.computeBoundingBox();
  g.computeBoundsTree();
  return g;
}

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
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1);
    this.renderer.setClearColor(0xf4f4f0, 1);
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
    new ResizeObserver(() => this.resize()).observe(canvas);
  }

  // arches: { maxillary: { ply, teeth: ply|null, occlusion: Matrix4 }, mandible: ... }
  setModel(arches) {
    for (const name of ARCHES) {
      const a = arches[name];
      if (!a) continue;
      const group = new THREE.Group();
      group.matrixAutoUpdate = false;
      const base = new THREE.Mesh(geometryOf(a.ply), new THREE.MeshStandardMaterial({
        color: name === 'maxillary' ? 0xe8dcc4 : 0xd8d0c0, roughness: 0.7, metalness: 0,
        polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
      }));
      base.userData = { arch: name };
      group.add(base);
      const teeth = new Map();
      if (a.teeth && a.teeth.labels) {
        const labels = a.teeth.labels;
        for (const fdi of [...new Set(labels)].filter((l) => l > 0).sort((p, q) => p - q)) {
          const mesh = new THREE.Mesh(geometryOf(a.teeth, (v) => labels[v] === fdi),
            new THREE.MeshStandardMaterial({ color: toothColour(fdi), roughness: 0.5 }));
          mesh.userData = { arch: name, fdi };
          teeth.set(fdi, mesh);
          group.add(mesh);
        }
      }
      this.scene.add(group);
      const box = new THREE.Box3().setFromBufferAttribute(base.geometry.getAttribute('position'));
      this.arches[name] = { group, base, teeth, occlusion: a.occlusion, box, open: 0, turn: 0, opacity: 1 };
      this.place(name);
    }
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
    for (const m of [a.base, ...a.teeth.values()]) {
      m.material.opacity = value;
      m.material.transparent = value < 0.999;  // opaque otherwise: markers are drawn after the transparent
      m.material.depthWrite = value >= 0.999;
      m.material.needsUpdate = true;
    }
    this.render();
  }
  setTooth(name, fdi, visible) {
    const m = this.arches[name]?.teeth.get(fdi);
    if (m) m.visible = visible;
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
    const box = this.visibleBox();
    if (box.isEmpty()) return;
    const centre = box.getCenter(new THREE.Vector3());
    const radius = box.getSize(new THREE.Vector3()).length() / 2;
    const dirs = {
      occlusal: [new THREE.Vector3(0, 0, this.show === 'maxillary' ? -1 : 1), new THREE.Vector3(0, -1, 0)],
      frontal: [new THREE.Vector3(0, -1, 0), new THREE.Vector3(0, 0, 1)],
      left: [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 0, 1)],
      right: [new THREE.Vector3(-1, 0, 0), new THREE.Vector3(0, 0, 1)],
    };
    const [dir, up] = dirs[name] || dirs.occlusal;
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
    for (const a of Object.values(this.arches)) for (const m of a.teeth.values()) m.visible = true;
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
    if (this.pending) return;
    this.pending = requestAnimationFrame(() => this.renderNow());
  }
  renderNow() {
    if (this.pending) cancelAnimationFrame(this.pending);
    this.pending = 0;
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

  // The first surface under client point (x, y): { point (occlusion frame), arch, fdi } or null.
  pick(clientX, clientY) {
    const rect = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.firstHitOnly = true;
    ray.setFromCamera(ndc, this.camera);
    const targets = [];
    for (const a of Object.values(this.arches)) if (a.group.visible) targets.push(a.base, ...[...a.teeth.values()].filter((m) => m.visible));
    const hits = ray.intersectObjects(targets, false);
    if (!hits.length) return null;
    // A tooth coincides with its arch's surface: prefer it at the same depth.
    const first = hits[0];
    const tooth = hits.find((h) => h.object.userData.fdi && h.distance - first.distance < 0.05);
    const hit = tooth || first;
    return { point: hit.point.clone(), arch: hit.object.userData.arch, fdi: hit.object.userData.fdi || 0 };
  }

  // A point of an arch's file frame (PLY, measurements.xml) in client pixels.
  project(arch, x, y, z) {
    const a = this.arches[arch];
    const p = new THREE.Vector3(x, y, z).applyMatrix4(a.group.matrix).project(this.camera);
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
