// Binary little-endian PLY as DIVITOR writes it (core/mesh/ply.h): vertex x y z (float or
// double) [nx ny nz] [int label], face "list uchar int vertex_indices" (triangles). Throws
// an Error naming the file for anything else or a truncated body.
const SIZES = { char: 1, uchar: 1, int8: 1, uint8: 1, short: 2, ushort: 2, int16: 2, uint16: 2, int: 4, uint: 4,
  int32: 4, uint32: 4, float: 4, float32: 4, double: 8, float64: 8 };

function readScalar(view, offset, type) {
  switch (type) {
    case 'char': case 'int8': return view.getInt8(offset);
    case 'uchar': case 'uint8': return view.getUint8(offset);
    case 'short': case 'int16': return view.getInt16(offset, true);
    case 'ushort': case 'uint16': return view.getUint16(offset, true);
    case 'int': case 'int32': return view.getInt32(offset, true);
    case 'uint': case 'uint32': return view.getUint32(offset, true);
    case 'float': case 'float32': return view.getFloat32(offset, true);
    case 'double': case 'float64': return view.getFloat64(offset, true);
    default: throw new Error('unknown type ' + type);
  }
}

export function parsePly(buffer, name = 'PLY') {
  const bytes = new Uint8Array(buffer);
  const head = new TextDecoder('latin1').decode(bytes.subarray(0, Math.min(bytes.length, 4096)));
  const end = head.indexOf('end_header\n');
  if (!head.startsWith('ply\n') || end < 0) throw new Error(`${name}: not a PLY file (no header)`);
  const lines = head.slice(0, end).split('\n');
  if (!lines.includes('format binary_little_endian 1.0')) throw new Error(`${name}: not binary little-endian PLY`);
  const elements = [];
  for (const line of lines) {
    const w = line.trim().split(/\s+/);
    if (w[0] === 'element') elements.push({ name: w[1], count: Number(w[2]), props: [] });
    else if (w[0] === 'property') {
      const e = elements[elements.length - 1];
      if (w[1] === 'list') e.props.push({ list: true, countType: w[2], type: w[3], name: w[4] });
      else e.props.push({ type: w[1], name: w[2] });
    }
  }
  const vertex = elements.find((e) => e.name === 'vertex');
  const face = elements.find((e) => e.name === 'face');
  if (!vertex || !face || elements[0] !== vertex) throw new Error(`${name}: needs a vertex then a face element`);
  const view = new DataView(buffer);
  let offset = end + 'end_header\n'.length;
  const n = vertex.count;
  const positions = new Float32Array(n * 3);
  const hasLabel = vertex.props.some((p) => p.name === 'label');
  const labels = hasLabel ? new Int32Array(n) : null;
  const stride = vertex.props.reduce((s, p) => s + SIZES[p.type], 0);
  if (offset + n * stride > buffer.byteLength) throw new Error(`${name}: truncated in the vertices`);
  const fields = [];
  let at = 0;
  for (const p of vertex.props) {
    if (p.list || !SIZES[p.type]) throw new Error(`${name}: unsupported vertex property ${p.name}`);
    fields.push({ name: p.name, type: p.type, at });
    at += SIZES[p.type];
  }
  const common = fields.length >= 3 && fields.slice(0, 3).every((f, k) => f.name === 'xyz'[k] && f.type.startsWith('float') && SIZES[f.type] === 4);
  const labelField = fields.find((f) => f.name === 'label' && SIZES[f.type] === 4 && f.type.startsWith('int'));
  if (common && (fields.length === 3 || (fields.length === 4 && labelField))) {
    // DIVITOR's own layouts (float x y z [int label]): read through one aligned copy.
    const copy = new Uint8Array(n * stride);
    copy.set(bytes.subarray(offset, offset + n * stride));
    const words = stride / 4, f32 = new Float32Array(copy.buffer), i32 = new Int32Array(copy.buffer);
    for (let i = 0; i < n; ++i) {
      positions[3 * i] = f32[i * words];
      positions[3 * i + 1] = f32[i * words + 1];
      positions[3 * i + 2] = f32[i * words + 2];
      if (labels) labels[i] = i32[i * words + 3];
    }
    offset += n * stride;
  } else for (let i = 0; i < n; ++i, offset += stride) {
    for (const f of fields) {
      const v = readScalar(view, offset + f.at, f.type);
      if (f.name === 'x') positions[3 * i] = v;
      else if (f.name === 'y') positions[3 * i + 1] = v;
      else if (f.name === 'z') positions[3 * i + 2] = v;
      else if (f.name === 'label') labels[i] = v;
    }
  }
  const list = face.props[0];
  if (face.props.length !== 1 || !list.list) throw new Error(`${name}: the face element must be one index list`);
  const index = new Uint32Array(face.count * 3);
  const cs = SIZES[list.countType], is = SIZES[list.type];
  if (list.countType.endsWith('char') && cs === 1 && is === 4 && list.type.startsWith('int')) {
    // uchar 3 + int32 x 3, 13 bytes a face (DIVITOR's): no per-value type switch.
    if (offset + face.count * 13 > buffer.byteLength) throw new Error(`${name}: truncated in the faces`);
    for (let f = 0; f < face.count; ++f, offset += 13) {
      if (bytes[offset] !== 3) throw new Error(`${name}: face ${f} has ${bytes[offset]} corners, not 3`);
      for (let c = 0; c < 3; ++c) {
        const v = view.getInt32(offset + 1 + 4 * c, true);
        if (v < 0 || v >= n) throw new Error(`${name}: face ${f} indexes vertex ${v} of ${n}`);
        index[3 * f + c] = v;
      }
    }
    return { positions, index, labels };
  }
  for (let f = 0; f < face.count; ++f) {
    if (offset + cs > buffer.byteLength) throw new Error(`${name}: truncated at face ${f}`);
    const corners = readScalar(view, offset, list.countType);
    offset += cs;
    if (corners !== 3) throw new Error(`${name}: face ${f} has ${corners} corners, not 3`);
    if (offset + 3 * is > buffer.byteLength) throw new Error(`${name}: truncated at face ${f}`);
    for (let c = 0; c < 3; ++c) {
      const v = readScalar(view, offset, list.type);
      if (v < 0 || v >= n) throw new Error(`${name}: face ${f} indexes vertex ${v} of ${n}`);
      index[3 * f + c] = v;
      offset += is;
    }
  }
  return { positions, index, labels };
}
