#!/usr/bin/python3
"""bench/viewer: splits every triangle of a binary PLY (x y z float [label int], faces
'list uchar int') into 4 at its edge midpoints, N times, in place; then rewrites the
exam's manifest.xml entry of that file (size, SHA-256) so that divitor-scp serves it.
Usage: subdivide_ply.py EXAM_DIR NAME TIMES"""
import hashlib, re, struct, sys
from pathlib import Path

exam, name, times = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
path = exam / name
data = path.read_bytes()
end = data.index(b"end_header\n") + len(b"end_header\n")
header = data[:end].decode("latin1")
nv = int(re.search(r"element vertex (\d+)", header).group(1))
nf = int(re.search(r"element face (\d+)", header).group(1))
labelled = "property int label" in header
stride = 16 if labelled else 12
verts = [struct.unpack_from("<fffi" if labelled else "<fff", data, end + i * stride) for i in range(nv)]
off = end + nv * stride
faces = [struct.unpack_from("<3i", data, off + f * 13 + 1) for f in range(nf)]
for _ in range(times):
    mid, out = {}, []
    def m(a, b):
        k = (a, b) if a < b else (b, a)
        if k not in mid:
            va, vb = verts[a], verts[b]
            p = tuple((va[i] + vb[i]) / 2 for i in range(3))
            verts.append(p + ((va[3],) if labelled else ()))
            mid[k] = len(verts) - 1
        return mid[k]
    for a, b, c in faces:
        ab, bc, ca = m(a, b), m(b, c), m(c, a)
        out += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
    faces = out
header = re.sub(r"element vertex \d+", f"element vertex {len(verts)}", header)
header = re.sub(r"element face \d+", f"element face {len(faces)}", header)
body = bytearray(header.encode("latin1"))
fmt = "<fffi" if labelled else "<fff"
for v in verts:
    body += struct.pack(fmt, *v)
for f in faces:
    body += struct.pack("<B3i", 3, *f)
path.write_bytes(body)
manifest = exam / "manifest.xml"
xml = manifest.read_text()
entry = re.compile(r'<file name="%s" size="\d+" sha256="[0-9a-f]{64}"' % re.escape(name))
xml, n = entry.subn(f'<file name="{name}" size="{len(body)}" sha256="{hashlib.sha256(body).hexdigest()}"', xml)
if n != 1:
    sys.exit(f"{manifest}: no entry for {name}")
manifest.write_text(xml)
print(f"{name}: {len(faces)} triangles, {len(body)} bytes")
