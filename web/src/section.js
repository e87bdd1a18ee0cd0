// The section of a mesh by a plane and the occlusal contacts of two sections, as the night's
// cuts compute them (core/mesh/plane_cut.cpp, core/ortho/section_contacts.cpp), so that the
// viewer and cuts.xml agree on the same plane: per-vertex signed distances, one crossing
// point per edge (a vertex on the plane is its own crossing and counts as above), segments
// chained into loops; a contact is a run of consecutive maxillary section points whose
// nearest mandible section point is within the tolerance.

// positions: Float32Array x y z; index: Uint32Array of triangles; the plane n·x = d with n
// unit and pointing to the side cut away; extent: the largest coordinate's magnitude;
// triangles: the numbers, ascending, of the triangles that may meet the plane (all when
// omitted). Returns [{ points: Float64Array x y z …, closed, length }] (mm), closed loops
// without their first point repeated, open chains where the mesh has a hole.
export function sectionLoops(positions, index, [nx, ny, nz], d, extent = positions.reduce((m, x) => Math.max(m, Math.abs(x)), 0),
  triangles = null) {
  const nv = positions.length / 3;
  // Within rounding distance of the plane is on it (no zero-length segment beside a vertex).
  const snap = 1e-10 * (extent + Math.abs(d));
  const distance = (v) => {
    const e = nx * positions[3 * v] + ny * positions[3 * v + 1] + nz * positions[3 * v + 2] - d;
    return Math.abs(e) <= snap ? 0 : e;
  };
  const dist = new Float64Array(nv).fill(NaN);  // vertex → signed distance, once looked at
  const at = (v) => {
    const e = dist[v];
    return e === e ? e : (dist[v] = distance(v));
  };

  const ids = new Map();  // crossing key → point number
  const xyz = [];
  const crossing = (u, w) => {  // u below, w above or on the plane
    const du = at(u), dw = at(w);
    const key = dw === 0 ? -1 - w : Math.min(u, w) * nv + Math.max(u, w);
    let id = ids.get(key);
    if (id !== undefined) return id;
    id = xyz.length / 3;
    ids.set(key, id);
    if (dw === 0) xyz.push(positions[3 * w], positions[3 * w + 1], positions[3 * w + 2]);
    else {
      const t = du / (du - dw);
      for (let c = 0; c < 3; ++c) xyz.push(positions[3 * u + c] + (positions[3 * w + c] - positions[3 * u + c]) * t);
    }
    return id;
  };
  // Directed segments along the kept part's boundary; a segment and its reverse cancel (an
  // edge in the plane between two kept faces).
  const SHIFT = 2 ** 26;
  const segments = new Map();
  const addSegment = (from, to) => {
    if (from === to) return;
    const reverse = to * SHIFT + from;
    const r = segments.get(reverse);
    if (r !== undefined) {
      if (r === 1) segments.delete(reverse);
      else segments.set(reverse, r - 1);
      return;
    }
    const key = from * SHIFT + to;
    segments.set(key, (segments.get(key) || 0) + 1);
  };
  const count = triangles ? triangles.length : index.length / 3;
  for (let m = 0; m < count; ++m) {
    const t = 3 * (triangles ? triangles[m] : m);
    const a = index[t], b = index[t + 1], c = index[t + 2];
    const ba = at(a) < 0, bb = at(b) < 0, bc = at(c) < 0;
    const n = ba + bb + bc;
    if (n === 0 || n === 3) continue;
    // The lone vertex first (the one below for n = 1, the one above for n = 2), order kept.
    let i = a, j = b, k = c;
    if ((n === 1) !== ba) {
      if ((n === 1) === bb) { i = b; j = c; k = a; } else { i = c; j = a; k = b; }
    }
    if (n === 1) addSegment(crossing(i, j), crossing(i, k));
    else addSegment(crossing(k, i), crossing(j, i));
  }
  return chain(segments, SHIFT, xyz);
}

// In the order plane_cut.cpp chains them (crossing points numbered in the same order, the
// smallest first), so that a loop starts where the night's does: a closed loop wholly in
// contact is then one run from the same first point, of the same length.
function chain(segments, SHIFT, xyz) {
  const next = new Map();  // from → [to …], ascending
  const incoming = new Set();
  for (const [key, count] of segments) {
    const from = Math.floor(key / SHIFT), to = key - from * SHIFT;
    if (!next.has(from)) next.set(from, []);
    for (let c = 0; c < count; ++c) next.get(from).push(to);
    incoming.add(to);
  }
  for (const outs of next.values()) outs.sort((p, q) => p - q);
  const starts = [...next.keys()].sort((p, q) => p - q);
  const loops = [];
  const walk = (start) => {
    const chainIds = [start];
    let at = start, closed = true;
    for (;;) {
      const outs = next.get(at);
      if (!outs) { closed = false; break; }
      const to = outs.shift();
      if (!outs.length) next.delete(at);
      at = to;
      if (at === start) break;
      chainIds.push(at);
    }
    const points = new Float64Array(3 * chainIds.length);
    chainIds.forEach((id, m) => points.set(xyz.slice(3 * id, 3 * id + 3), 3 * m));
    let length = 0;
    const count = chainIds.length;
    for (let m = 0; m + 1 < count; ++m) length += distance3(points, m, m + 1);
    if (closed && count > 1) length += distance3(points, count - 1, 0);
    loops.push({ points, closed, length });
  };
  // Open chains first, from their starts (no incoming segment); then the loops.
  for (const from of starts) if (!incoming.has(from) && next.has(from)) walk(from);
  for (const from of starts) while (next.has(from)) walk(from);
  return loops;
}

const distance3 = (p, a, b) => Math.hypot(p[3 * a] - p[3 * b], p[3 * a + 1] - p[3 * b + 1], p[3 * a + 2] - p[3 * b + 2]);

// The contacts of two sets of loops in one plane, in 2D plane coordinates: maxillary and
// mandible are [{ uv: Float64Array u v …, closed }]. Returns { contacts: [{ loop, at,
// maxillary: [u, v], mandible: [u, v], distance, length }], closest: { maxillary, mandible,
// distance } } (distance Infinity when either side has no section), as
// core/ortho/section_contacts.cpp: each run of consecutive maxillary points within
// `tolerance` of the mandible's section is one contact, at its closest pair.
export function sectionContacts(maxillary, mandible, tolerance) {
  const grid = new SegmentGrid(mandible, maxillary, tolerance);
  const out = { contacts: [], closest: { distance: Infinity, maxillary: null, mandible: null } };
  const nearest = { distance: Infinity, u: 0, v: 0 };
  for (const [loopNumber, loop] of maxillary.entries()) {
    const n = loop.uv.length / 2;
    const near = new Float64Array(n), nu = new Float64Array(n), nvv = new Float64Array(n);
    for (let i = 0; i < n; ++i) {
      const u = loop.uv[2 * i], v = loop.uv[2 * i + 1];
      grid.nearest(u, v, Math.max(tolerance, out.closest.distance), nearest);
      near[i] = nearest.distance;
      nu[i] = nearest.u;
      nvv[i] = nearest.v;
      if (nearest.distance < out.closest.distance)
        out.closest = { distance: nearest.distance, maxillary: [u, v], mandible: [nearest.u, nearest.v] };
    }
    const inside = (i) => near[i] <= tolerance;
    let start = 0;  // a closed loop's run may wrap: begin after it
    if (loop.closed && ![...near].every((x) => x <= tolerance)) while (inside(start)) ++start;
    for (let k = 0; k < n;) {
      const i = (start + k) % n;
      if (!inside(i)) { ++k; continue; }
      const c = { loop: loopNumber, at: i, distance: Infinity, length: 0, maxillary: null, mandible: null };
      let prev = i;
      for (; k < n && inside((start + k) % n); ++k) {
        const j = (start + k) % n;
        if (j !== prev) c.length += Math.hypot(loop.uv[2 * j] - loop.uv[2 * prev], loop.uv[2 * j + 1] - loop.uv[2 * prev + 1]);
        prev = j;
        if (near[j] < c.distance) {
          c.distance = near[j];
          c.at = j;
          c.maxillary = [loop.uv[2 * j], loop.uv[2 * j + 1]];
          c.mandible = [nu[j], nvv[j]];
        }
      }
      out.contacts.push(c);
    }
  }
  return out;
}

// The mandible's section segments (closing segments included, a one-point loop as a point)
// in a uniform grid over both sections' extent, for exact nearest-point queries.
class SegmentGrid {
  constructor(loops, others, tolerance) {
    const seg = [];
    for (const loop of loops) {
      const n = loop.uv.length / 2, p = loop.uv;
      const count = n === 1 ? 1 : loop.closed ? n : n - 1;
      for (let i = 0; i < count; ++i) {
        const j = n === 1 ? 0 : (i + 1) % n;
        seg.push(p[2 * i], p[2 * i + 1], p[2 * j], p[2 * j + 1]);
      }
    }
    this.seg = Float64Array.from(seg);
    let u0 = Infinity, v0 = Infinity, u1 = -Infinity, v1 = -Infinity;
    for (const set of [loops, others]) for (const loop of set) for (let i = 0; i < loop.uv.length; i += 2) {
      u0 = Math.min(u0, loop.uv[i]); u1 = Math.max(u1, loop.uv[i]);
      v0 = Math.min(v0, loop.uv[i + 1]); v1 = Math.max(v1, loop.uv[i + 1]);
    }
    this.empty = this.seg.length === 0;
    if (this.empty) return;
    // Cells about a hundredth of the extent, not below the tolerance: few cells per query.
    this.h = Math.max(tolerance, Math.hypot(u1 - u0, v1 - v0) / 100, 1e-3);
    this.u0 = u0; this.v0 = v0;
    this.nu = Math.max(1, Math.ceil((u1 - u0) / this.h) + 1);
    this.nv = Math.max(1, Math.ceil((v1 - v0) / this.h) + 1);
    const cellsOf = (s, visit) => {
      const a = this.cell(Math.min(this.seg[s], this.seg[s + 2]), Math.min(this.seg[s + 1], this.seg[s + 3]));
      const b = this.cell(Math.max(this.seg[s], this.seg[s + 2]), Math.max(this.seg[s + 1], this.seg[s + 3]));
      for (let cv = a[1]; cv <= b[1]; ++cv) for (let cu = a[0]; cu <= b[0]; ++cu) visit(cv * this.nu + cu);
    };
    const counts = new Int32Array(this.nu * this.nv + 1);
    for (let s = 0; s < this.seg.length; s += 4) cellsOf(s, (c) => ++counts[c + 1]);
    for (let c = 0; c < this.nu * this.nv; ++c) counts[c + 1] += counts[c];
    this.start = counts.slice();
    this.items = new Int32Array(counts[this.nu * this.nv]);
    const fill = counts.slice();
    for (let s = 0; s < this.seg.length; s += 4) cellsOf(s, (c) => (this.items[fill[c]++] = s));
  }

  cell(u, v) {
    return [Math.min(this.nu - 1, Math.max(0, Math.floor((u - this.u0) / this.h))),
      Math.min(this.nv - 1, Math.max(0, Math.floor((v - this.v0) / this.h)))];
  }

  // The nearest segment point to (u, v) into out { distance, u, v }: exact when it is
  // within `enough`; otherwise out.distance is only known to exceed `enough` (the search
  // stops there: such a point is neither in a contact nor the closest approach).
  nearest(u, v, enough, out) {
    out.distance = Infinity;
    if (this.empty) return;
    const [cu, cv] = this.cell(u, v);
    const maxRing = Math.max(this.nu, this.nv);
    for (let ring = 0; ring <= maxRing; ++ring) {
      for (let dv = -ring; dv <= ring; ++dv) {
        const y = cv + dv;
        if (y < 0 || y >= this.nv) continue;
        const edge = Math.abs(dv) === ring;
        for (let du = -ring; du <= ring; du += edge ? 1 : 2 * ring) {
          const x = cu + du;
          if (x >= 0 && x < this.nu) this.visit(y * this.nu + x, u, v, out);
        }
      }
      // Every segment not yet seen is at least ring·h away (the point is inside the grid).
      const unseen = ring * this.h;
      if (out.distance <= unseen || unseen > enough) return;
    }
  }

  visit(c, u, v, out) {
    const s = this.seg;
    for (let k = this.start[c]; k < this.start[c + 1]; ++k) {
      const i = this.items[k];
      const ax = s[i], ay = s[i + 1], dx = s[i + 2] - ax, dy = s[i + 3] - ay;
      const len2 = dx * dx + dy * dy;
      const t = len2 > 0 ? Math.min(1, Math.max(0, ((u - ax) * dx + (v - ay) * dy) / len2)) : 0;
      const qx = ax + t * dx, qy = ay + t * dy;
      const d = Math.hypot(qx - u, qy - v);
      if (d < out.distance) { out.distance = d; out.u = qx; out.v = qy; }
    }
  }
}
