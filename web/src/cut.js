// The virtual cut: a plane through the model in the occlusion frame (standard planes —
// sagittal midline, frontal, occlusal, a tooth's buccolingual — turned and moved freely),
// the arches clipped by it with the cut face capped by a polygon triangulated from the
// section loops, and a 2D panel with each arch's section outline, the occlusal contacts
// in the plane (section.js: the night's cuts.xml definition) and a scale bar.
import * as THREE from 'three';
import { sectionContacts, sectionLoops } from './section.js';

// As the night's cuts (core/render/exam_pipeline.cpp, kContactToleranceMm).
export const CONTACT_TOLERANCE_MM = 0.3;
// Unlit so that the cap is one flat colour on screen (and in the 2D panel).
export const CAP_COLOURS = { maxillary: 0x8e5bd0, mandible: 0x1f9e89 };
const ARCHES = ['maxillary', 'mandible'];
const Z = new THREE.Vector3(0, 0, 1);
// A plane's frame is grabbed within this many pixels of its edges.
const GRAB_PX = 10;

// Loops in 2D: which are outer boundaries and which their holes (by nesting depth).
export function capPolygons(loops) {
  const inside = (uv, u, v) => {
    let odd = false;
    for (let i = 0, n = uv.length / 2, j = n - 1; i < n; j = i++) {
      const ui = uv[2 * i], vi = uv[2 * i + 1], uj = uv[2 * j], vj = uv[2 * j + 1];
      if ((vi > v) !== (vj > v) && u < ((uj - ui) * (v - vi)) / (vj - vi) + ui) odd = !odd;
    }
    return odd;
  };
  const closed = loops.filter((l) => l.closed && l.uv.length >= 6);
  const containers = closed.map((l) => closed.filter((o) => o !== l && inside(o.uv, l.uv[0], l.uv[1])));
  const depth = containers.map((c) => c.length);
  return closed.map((outer, i) => (depth[i] % 2 ? null : {
    outer,
    holes: closed.filter((h, j) => depth[j] === depth[i] + 1 && containers[j].includes(outer)),
  })).filter(Boolean);
}

// A cap's triangles: each outer loop triangulated with its holes (earcut, as three.js's
// shapes); { points: [Vector2], index: [a, b, c, …], area (mm²) }.
export function capTriangles(loops) {
  const points = [], index = [];
  let area = 0;
  const ring = (l) => Array.from({ length: l.uv.length / 2 }, (_, i) => new THREE.Vector2(l.uv[2 * i], l.uv[2 * i + 1]));
  for (const { outer, holes } of capPolygons(loops)) {
    const contour = ring(outer), holeRings = holes.map(ring);
    const base = points.length;
    const faces = THREE.ShapeUtils.triangulateShape(contour, holeRings);  // may drop a repeated last point first
    points.push(...contour, ...holeRings.flat());
    for (const [a, b, c] of faces) {
      const [p, q, r] = [points[base + a], points[base + b], points[base + c]];
      index.push(base + a, base + b, base + c);
      area += Math.abs((q.x - p.x) * (r.y - p.y) - (r.x - p.x) * (q.y - p.y)) / 2;
    }
  }
  return { points, index, area };
}

// The section of an arch's geometry (its file frame) by the plane n·x = d: only the
// triangles whose BVH boxes meet the plane are looked at (the BVH is the picking one,
// indirect, so the triangles keep the order loaded: section.js chains in that order).
function sectionOf(geometry, n, d) {
  if (!geometry.boundsTree) geometry.computeBoundsTree({ indirect: true });
  const bvh = geometry.boundsTree, plane = new THREE.Plane(n, -d);
  const near = [];
  bvh.shapecast({
    intersectsBounds: (box) => plane.intersectsBox(box),
    intersectsRange: (offset, count) => {
      for (let i = offset; i < offset + count; ++i) near.push(bvh.resolveTriangleIndex(i));
      return false;
    },
  });
  const triangles = Uint32Array.from(near).sort();
  const box = geometry.boundingBox;
  const extent = Math.max(...box.min.toArray().map(Math.abs), ...box.max.toArray().map(Math.abs));
  return sectionLoops(geometry.getAttribute('position').array, geometry.index.array, [n.x, n.y, n.z], d, extent, triangles);
}

export class VirtualCut {
  constructor(scene3d, panel) {
    this.scene3d = scene3d;
    this.panel = panel;  // { canvas, summary, contacts, position, positionOut, turn, tilt }: the cut panel's elements
    this.on = false;
    this.capOn = true;
    this.tolerance = CONTACT_TOLERANCE_MM;
    this.preset = 'sagittal';
    this.teeth = [];  // [{ arch, fdi, mesial: [x, y, z], distal: [x, y, z] }] (file frame)
    this.turn = 0;
    this.tilt = 0;
    this.s = 0;
    this.clip = new THREE.Plane();
    this.group = new THREE.Group();
    this.group.visible = false;
    scene3d.scene.add(this.group);
    this.frame = new THREE.LineLoop(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x1060d0 }));
    this.caps = {};
    for (const arch of ARCHES) {
      this.caps[arch] = new THREE.Mesh(new THREE.BufferGeometry(), new THREE.MeshBasicMaterial({
        color: CAP_COLOURS[arch], side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: -1, polygonOffsetUnits: -1,
      }));
      this.group.add(this.caps[arch]);
    }
    this.contactMarks = new THREE.Group();
    this.group.add(this.frame, this.contactMarks);
    this.result = null;
    this.dirty = false;
    this.view = null;  // the 2D panel's { u, v, pxPerMm } (centre in plane coordinates)
    scene3d.beforeRender.push(() => this.prepare());
  }

  // Before each frame: a new set of arches shown chooses the plane again over them; an arch
  // moved (opened, turned) or a changed plane computes the section again.
  prepare() {
    if (!this.on) return;
    if (this.visibleArches().join(' ') !== this.shown) this.choose(this.preset);
    const placed = this.visibleArches().map((a) => this.scene3d.arches[a].group.matrix.elements.join(' ')).join(';');
    if (placed !== this.placed || this.dirty) {
      this.placed = placed;
      this.compute();
    }
  }

  enable(on) {
    this.on = on;
    this.group.visible = on;
    this.scene3d.setClipping(on ? this.clip : null);
    if (on) this.choose(this.preset);
    else this.scene3d.render();
  }

  visibleArches() {
    return ARCHES.filter((a) => this.scene3d.arches[a] && this.scene3d.arches[a].group.visible);
  }

  // Each visible arch's exact box in the occlusion frame (its vertices as placed now).
  boxes() {
    const out = {};
    const p = new THREE.Vector3();
    for (const arch of this.visibleArches()) {
      const a = this.scene3d.arches[arch];
      const pos = a.base.geometry.getAttribute('position').array;
      const box = new THREE.Box3();
      for (let i = 0; i < pos.length; i += 3) box.expandByPoint(p.set(pos[i], pos[i + 1], pos[i + 2]).applyMatrix4(a.group.matrix));
      out[arch] = box;
    }
    return out;
  }

  // A standard plane (sagittal | frontal | occlusal | tooth:ARCH:FDI): its normal, through
  // its reference point; the turn and tilt back to 0.
  choose(preset) {
    this.preset = preset;
    this.shown = this.visibleArches().join(' ');
    const boxes = this.boxes();
    this.box = new THREE.Box3();
    for (const b of Object.values(boxes)) this.box.union(b);
    if (this.box.isEmpty()) return;
    this.centre = this.box.getCenter(new THREE.Vector3());
    const c = this.centre;
    let normal, point = c.clone();
    if (preset === 'frontal') normal = new THREE.Vector3(0, -1, 0);  // the anterior part cut away, seen from the front
    else if (preset === 'occlusal') {
      // Between the arches in occlusion (the maxillary's lowest and the mandible's highest
      // point), or 2 mm into one arch's crowns from its occlusal end.
      const up = boxes.maxillary, low = boxes.mandible;
      normal = new THREE.Vector3(0, 0, up && !low ? -1 : 1);
      point.z = up && low ? (up.min.z + low.max.z) / 2 : up ? up.min.z + 2 : low.max.z - 2;
    } else if (preset.startsWith('tooth:')) {
      const [, arch, fdi] = preset.split(':');
      const t = this.teeth.find((x) => x.arch === arch && String(x.fdi) === fdi);
      if (!t || !this.scene3d.arches[arch]) return this.choose('sagittal');
      // Through the middle of the mesiodistal width, across it, containing the occlusal axis.
      const m = this.scene3d.toWorld(arch, ...t.mesial), d = this.scene3d.toWorld(arch, ...t.distal);
      normal = d.clone().sub(m).projectOnPlane(Z).normalize();
      point = m.add(d).multiplyScalar(0.5);
    } else {
      this.preset = 'sagittal';
      normal = new THREE.Vector3(-1, 0, 0);  // as cuts.xml's mid-sagittal cut: the patient's right half cut away
    }
    this.base = normal;
    this.turn = 0;
    this.tilt = 0;
    this.s = point.sub(c).dot(normal);
    this.panel.turn.value = 0;
    this.panel.tilt.value = 0;
    this.view = null;
    this.changed();
  }

  // The plane's unit normal (pointing to the side cut away) after the turn (about the
  // occlusal axis) and the tilt (about the plane's horizontal line).
  normal() {
    const n = this.base.clone();
    let axis = new THREE.Vector3().crossVectors(Z, n);
    if (axis.lengthSq() < 1e-12) axis = new THREE.Vector3(1, 0, 0);
    n.applyAxisAngle(axis.normalize(), THREE.MathUtils.degToRad(this.tilt));
    return n.applyAxisAngle(Z, THREE.MathUtils.degToRad(this.turn)).normalize();
  }
  // The range of positions that cut the model: the box's extent along the normal.
  range(n = this.normal()) {
    let lo = Infinity, hi = -Infinity;
    for (let k = 0; k < 8; ++k) {
      const corner = new THREE.Vector3(k & 1 ? this.box.max.x : this.box.min.x, k & 2 ? this.box.max.y : this.box.min.y,
        k & 4 ? this.box.max.z : this.box.min.z);
      const x = corner.sub(this.centre).dot(n);
      lo = Math.min(lo, x);
      hi = Math.max(hi, x);
    }
    return [lo, hi];
  }
  // The 2D panel's axes: the cut face seen from the side cut away, as the night's cut
  // snapshot (core/render/model_views.cpp viewOfCut): superior up, anterior up when the
  // plane is horizontal.
  axes(n = this.normal()) {
    const look = n.clone().negate();
    const up = Math.abs(look.z) > 0.9 ? new THREE.Vector3(0, -1, 0) : Z.clone();
    const right = new THREE.Vector3().crossVectors(look, up).normalize();
    return { look, up: new THREE.Vector3().crossVectors(right, look), right };
  }

  set({ position, turn, tilt }) {
    if (turn !== undefined) this.turn = turn;
    if (tilt !== undefined) this.tilt = tilt;
    if (turn !== undefined || tilt !== undefined) this.view = null;  // a new plane: fit the panel again
    if (position !== undefined) this.s = position;
    this.changed();
  }
  flip() {
    this.base.negate();
    this.s = -this.s;
    this.tilt = -this.tilt;
    this.panel.tilt.value = this.tilt;
    this.view = null;
    this.changed();
  }
  setCap(on) {
    this.capOn = on;
    this.changed();
  }
  setTolerance(mm) {
    if (Number.isFinite(mm) && mm >= 0) this.tolerance = mm;
    this.changed();
  }
  // The camera against the normal, looking at the cut face (the 2D panel's orientation).
  face() {
    const { look, up } = this.axes();
    this.scene3d.viewAlong(look.clone().negate(), up);
  }

  changed() {
    if (!this.on || !this.box) return;
    const n = this.normal();
    const [lo, hi] = this.range(n);
    this.s = Math.min(hi, Math.max(lo, this.s));
    Object.assign(this.panel.position, { min: lo.toFixed(1), max: hi.toFixed(1) });
    this.panel.position.value = this.s;
    this.panel.positionOut.textContent = `${this.s.toFixed(1)} mm`;
    const point = this.centre.clone().addScaledVector(n, this.s);
    this.clip.setFromNormalAndCoplanarPoint(n.clone().negate(), point);  // three keeps the positive side
    this.dirty = true;
    this.scene3d.render();
  }

  // The sections, caps and contacts for the plane as it is now (at the next frame).
  compute() {
    const t0 = performance.now();
    this.dirty = false;
    const n = this.normal(), c = this.centre;
    const d = this.centre.dot(n) + this.s;
    const point = c.clone().addScaledVector(n, this.s);
    const { right, up } = this.axes(n);
    const sections = {};
    for (const arch of this.visibleArches()) {
      const a = this.scene3d.arches[arch];
      const m = a.group.matrix;
      // The plane in the arch's file frame (the placement is rigid): n·(R x + t) = d.
      const nLocal = n.clone().applyMatrix3(new THREE.Matrix3().setFromMatrix4(m).transpose()).normalize();
      const t = new THREE.Vector3().setFromMatrixPosition(m);
      const loops = sectionOf(a.base.geometry, nLocal, d - n.dot(t));
      const p = new THREE.Vector3();
      sections[arch] = loops.map((l) => {
        const count = l.points.length / 3, world = new Float64Array(3 * count), uv = new Float64Array(2 * count);
        for (let i = 0; i < count; ++i) {
          p.set(l.points[3 * i], l.points[3 * i + 1], l.points[3 * i + 2]).applyMatrix4(m);
          world.set([p.x, p.y, p.z], 3 * i);
          p.sub(c);
          uv[2 * i] = p.dot(right);
          uv[2 * i + 1] = p.dot(up);
        }
        return { world, uv, closed: l.closed, length: l.length };
      });
    }
    const t1 = performance.now();
    const both = sections.maxillary && sections.mandible;
    const contacts = both ? sectionContacts(sections.maxillary, sections.mandible, this.tolerance) : null;
    const t2 = performance.now();
    const toWorld = ([u, v]) => c.clone().addScaledVector(right, u).addScaledVector(up, v).addScaledVector(n, this.s);
    const capArea = {};
    for (const arch of ARCHES) capArea[arch] = this.buildCap(arch, sections[arch], toWorld);
    const t3 = performance.now();
    this.placeFrame(point, right, up, n);
    this.markContacts(contacts, toWorld);
    this.result = { n, d, point, right, up, sections, contacts, capArea, toWorld };
    if (!this.view) this.fit();
    this.drawPanel();
    const t4 = performance.now();
    this.result.ms = { sections: t1 - t0, contacts: t2 - t1, caps: t3 - t2, panel: t4 - t3, total: t4 - t0 };
    this.listContacts();
  }

  // The cap of one arch (capTriangles) in the plane; its area (mm²).
  buildCap(arch, loops, toWorld) {
    const mesh = this.caps[arch];
    mesh.geometry.dispose();
    mesh.geometry = new THREE.BufferGeometry();
    mesh.visible = this.capOn && !!loops;
    if (!loops || !this.capOn) return 0;
    const { points, index, area } = capTriangles(loops);
    const positions = new Float32Array(3 * points.length);
    points.forEach((q, i) => positions.set(toWorld([q.x, q.y]).toArray(), 3 * i));
    mesh.geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    mesh.geometry.setIndex(index);
    return area;
  }

  // The plane's frame: a rectangle round the model's box, seen where the plane is.
  placeFrame(point, right, up) {
    const [ru, rv] = [right, up].map((axis) => {
      let lo = Infinity, hi = -Infinity;
      for (let k = 0; k < 8; ++k) {
        const corner = new THREE.Vector3(k & 1 ? this.box.max.x : this.box.min.x, k & 2 ? this.box.max.y : this.box.min.y,
          k & 4 ? this.box.max.z : this.box.min.z).sub(point).dot(axis);
        lo = Math.min(lo, corner);
        hi = Math.max(hi, corner);
      }
      const margin = 0.08 * (hi - lo) + 1;
      return [lo - margin, hi + margin];
    });
    this.corners = [[ru[0], rv[0]], [ru[1], rv[0]], [ru[1], rv[1]], [ru[0], rv[1]]]
      .map(([u, v]) => point.clone().addScaledVector(right, u).addScaledVector(up, v));
    this.frame.geometry.dispose();
    this.frame.geometry = new THREE.BufferGeometry().setFromPoints(this.corners);
  }

  markContacts(contacts, toWorld) {
    for (const m of [...this.contactMarks.children]) {
      m.geometry.dispose();
      this.contactMarks.remove(m);
    }
    if (!contacts) return;
    const radius = Math.max(0.2, this.scene3d.mmPerPixel() * 4);
    for (const k of contacts.contacts) {
      const s = new THREE.Mesh(new THREE.SphereGeometry(radius, 12, 8), new THREE.MeshBasicMaterial({ color: 0xe01818, depthTest: false, transparent: true }));
      s.position.copy(toWorld(k.maxillary).add(toWorld(k.mandible)).multiplyScalar(0.5));
      s.renderOrder = 10;
      this.contactMarks.add(s);
    }
  }

  // --- the 2D panel ---

  // The panel's scale and centre: the section as it is now, at least 25 mm across (or the
  // model when the plane misses it); kept while the plane is dragged.
  fit() {
    const canvas = this.sizePanel();
    let u0 = Infinity, v0 = Infinity, u1 = -Infinity, v1 = -Infinity;
    const take = (u, v) => { u0 = Math.min(u0, u); u1 = Math.max(u1, u); v0 = Math.min(v0, v); v1 = Math.max(v1, v); };
    if (this.result) {
      for (const loops of Object.values(this.result.sections)) for (const l of loops) for (let i = 0; i < l.uv.length; i += 2) take(l.uv[i], l.uv[i + 1]);
    }
    if (!Number.isFinite(u0)) {
      const { right, up } = this.axes();
      for (let k = 0; k < 8; ++k) {
        const p = new THREE.Vector3(k & 1 ? this.box.max.x : this.box.min.x, k & 2 ? this.box.max.y : this.box.min.y,
          k & 4 ? this.box.max.z : this.box.min.z).sub(this.centre);
        take(p.dot(right), p.dot(up));
      }
    }
    const span = (lo, hi) => Math.max(hi - lo, 25);
    const pxPerMm = Math.min((0.9 * canvas.width) / span(u0, u1), (0.9 * (canvas.height - 24)) / span(v0, v1));
    this.view = { u: (u0 + u1) / 2, v: (v0 + v1) / 2, pxPerMm };
  }
  zoom(factor, x, y) {
    if (!this.view) return;
    const { u, v } = this.fromPanel(x, y);
    this.view.pxPerMm *= factor;
    const after = this.fromPanel(x, y);
    this.view.u += u - after.u;
    this.view.v += v - after.v;
    this.drawPanel();
  }
  toPanel(u, v) {
    const c = this.panel.canvas;
    return [c.width / 2 + (u - this.view.u) * this.view.pxPerMm, (c.height - 24) / 2 - (v - this.view.v) * this.view.pxPerMm];
  }
  fromPanel(x, y) {
    const c = this.panel.canvas;
    return { u: this.view.u + (x - c.width / 2) / this.view.pxPerMm, v: this.view.v - (y - (c.height - 24) / 2) / this.view.pxPerMm };
  }

  // The panel's drawing buffer at its size on the page, one pixel a CSS pixel.
  sizePanel() {
    const canvas = this.panel.canvas;
    const w = canvas.clientWidth || 360, h = canvas.clientHeight || 300;
    if (canvas.width !== w || canvas.height !== h) Object.assign(canvas, { width: w, height: h });
    return canvas;
  }

  drawPanel() {
    const canvas = this.sizePanel(), w = canvas.width, h = canvas.height;
    if (!this.view) this.fit();
    const g = canvas.getContext('2d');
    g.fillStyle = '#ffffff';
    g.fillRect(0, 0, w, h);
    const r = this.result;
    if (!r) return;
    const css = (hex, alpha = 1) => `rgba(${(hex >> 16) & 255}, ${(hex >> 8) & 255}, ${hex & 255}, ${alpha})`;
    for (const [arch, loops] of Object.entries(r.sections)) {
      g.beginPath();
      for (const l of loops) {
        const n = l.uv.length / 2;
        for (let i = 0; i < n; ++i) {
          const [x, y] = this.toPanel(l.uv[2 * i], l.uv[2 * i + 1]);
          if (i === 0) g.moveTo(x, y);
          else g.lineTo(x, y);
        }
        if (l.closed) g.closePath();
      }
      g.fillStyle = css(CAP_COLOURS[arch], 0.3);
      g.fill('evenodd');
      g.strokeStyle = css(CAP_COLOURS[arch]);
      g.lineWidth = 1.5;
      g.stroke();
    }
    if (r.contacts) {
      const { contacts, closest } = r.contacts;
      if (!contacts.length && Number.isFinite(closest.distance)) {
        // No contact: the closest approach, dashed, with its distance.
        const [a, b] = [this.toPanel(...closest.maxillary), this.toPanel(...closest.mandible)];
        g.setLineDash([4, 3]);
        g.strokeStyle = '#555';
        g.lineWidth = 1;
        g.beginPath();
        g.moveTo(...a);
        g.lineTo(...b);
        g.stroke();
        g.setLineDash([]);
        g.fillStyle = '#333';
        g.font = '12px sans-serif';
        g.fillText(`${closest.distance.toFixed(2)} mm`, (a[0] + b[0]) / 2 + 6, (a[1] + b[1]) / 2);
      }
      g.fillStyle = '#e01818';
      g.font = 'bold 12px sans-serif';
      contacts.forEach((k, i) => {
        const [x, y] = this.toPanel((k.maxillary[0] + k.mandible[0]) / 2, (k.maxillary[1] + k.mandible[1]) / 2);
        g.beginPath();
        g.arc(x, y, 4.5, 0, 2 * Math.PI);
        g.fill();
        g.fillText(String(i + 1), x + 6, y - 6);
      });
    }
    // The scale bar: 1, 2, 5, 10, 20 or 50 mm, about a quarter of the width.
    const mm = [1, 2, 5, 10, 20, 50].find((m) => m * this.view.pxPerMm >= w / 4) || 50;
    const px = mm * this.view.pxPerMm;
    g.fillStyle = '#111';
    g.fillRect(12, h - 14, px, 4);
    g.font = '12px sans-serif';
    g.fillText(`${mm} mm`, 12, h - 18);
    canvas.dataset.pxPerMm = String(this.view.pxPerMm);
    canvas.dataset.scaleMm = String(mm);
  }

  listContacts() {
    const r = this.result, { summary, contacts: list } = this.panel;
    const length = (arch) => (r.sections[arch] || []).reduce((s, l) => s + l.length, 0);
    const parts = Object.keys(r.sections).map((arch) => `${arch} ${length(arch).toFixed(1)} mm`);
    let text = parts.length ? `Section: ${parts.join(', ')}.` : 'No arch shown.';
    list.replaceChildren();
    if (r.contacts) {
      const { contacts, closest } = r.contacts;
      text += ` ${contacts.length} contact${contacts.length === 1 ? '' : 's'} within ${this.tolerance} mm`;
      text += Number.isFinite(closest.distance) ? `; closest approach ${closest.distance.toFixed(2)} mm.` : '.';
      contacts.forEach((k) => {
        const p = r.toWorld(k.maxillary);
        const li = document.createElement('li');
        li.textContent = `${k.distance.toFixed(2)} mm apart over ${k.length.toFixed(2)} mm at (${p.x.toFixed(1)}, ${p.y.toFixed(1)}, ${p.z.toFixed(1)})`;
        list.append(li);
      });
    } else if (parts.length) text += ' Contacts need both arches shown.';
    summary.textContent = text;
  }

  // --- dragging the plane in the 3D view ---

  // Whether a pointer at client (x, y) grabs the plane: near its frame, or anywhere with Shift.
  grabs(x, y, shift) {
    if (!this.on || !this.corners) return false;
    if (shift) return true;
    const p = this.corners.map((c) => this.scene3d.projectWorld(c));
    for (let i = 0; i < 4; ++i) {
      const a = p[i], b = p[(i + 1) % 4];
      const dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
      const t = len2 > 0 ? Math.min(1, Math.max(0, ((x - a.x) * dx + (y - a.y) * dy) / len2)) : 0;
      if (Math.hypot(a.x + t * dx - x, a.y + t * dy - y) <= GRAB_PX) return true;
    }
    return false;
  }
  // A pointer moved by (dx, dy) client pixels while holding the plane: moved along its
  // normal by the drag's share along the normal's picture on screen (a plane facing the
  // camera moves by the vertical drag, up towards the viewer).
  drag(dx, dy) {
    const n = this.normal();
    const q = this.centre.clone().addScaledVector(n, this.s);
    const a = this.scene3d.projectWorld(q), b = this.scene3d.projectWorld(q.clone().add(n));
    const sx = b.x - a.x, sy = b.y - a.y, len2 = sx * sx + sy * sy;
    const mmPerPx = this.scene3d.mmPerPixel();
    const along = len2 * mmPerPx * mmPerPx > 0.09 ? (dx * sx + dy * sy) / len2 : -dy * mmPerPx * Math.sign(this.scene3d.viewDirection().dot(n) || 1);
    this.set({ position: this.s + along });
  }

  // For the browser test and bench/viewer.
  report() {
    const r = this.result;
    if (!this.on || !r) return { on: this.on };
    const v3 = (p) => [p.x, p.y, p.z];
    const sections = {};
    for (const [arch, loops] of Object.entries(r.sections))
      sections[arch] = loops.map((l) => ({ length: l.length, closed: l.closed, points: l.uv.length / 2 }));
    const contact = (k) => ({ distance: k.distance, length: k.length, maxillary: v3(r.toWorld(k.maxillary)), mandible: v3(r.toWorld(k.mandible)) });
    return {
      on: true, preset: this.preset, normal: v3(r.n), point: v3(r.point), position: this.s, range: this.range(), turn: this.turn, tilt: this.tilt,
      sections, capArea: r.capArea, capOn: this.capOn, tolerance: this.tolerance, ms: r.ms,
      contacts: r.contacts ? r.contacts.contacts.map(contact) : null,
      closest: r.contacts && Number.isFinite(r.contacts.closest.distance) ? contact({ ...r.contacts.closest, length: 0 }) : null,
      frame: this.corners.map((c) => this.scene3d.projectWorld(c)),
      panel: { pxPerMm: this.view.pxPerMm, toPanel: r.contacts ? r.contacts.contacts.map((k) => this.toPanel((k.maxillary[0] + k.mandible[0]) / 2, (k.maxillary[1] + k.mandible[1]) / 2)) : [] },
    };
  }
}
