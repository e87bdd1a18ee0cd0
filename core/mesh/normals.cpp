#include "core/mesh/normals.h"

namespace divitor {

Vec3 faceNormal(const Mesh& mesh, const Triangle& t) {
  const Vec3 a = mesh.vertices[t[0]];
  return normalized(cross(mesh.vertices[t[1]] - a, mesh.vertices[t[2]] - a));
}

std::vector<Vec3> vertexNormals(const Mesh& mesh) {
  std::vector<Vec3> n(mesh.vertices.size());
  for (const Triangle& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[t[0]];
    const Vec3 weighted = cross(mesh.vertices[t[1]] - a, mesh.vertices[t[2]] - a);  // length = 2 × area
    for (uint32_t i : t) n[i] += weighted;
  }
  for (Vec3& v : n) v = normalized(v);
  return n;
}

}  // namespace divitor
