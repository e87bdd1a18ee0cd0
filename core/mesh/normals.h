#pragma once
// Face and vertex normals of a mesh.
#include <vector>

#include "core/mesh/mesh.h"

namespace divitor {

// Unit normal of a face ((b−a)×(c−a) normalised); zero for a degenerate face.
Vec3 faceNormal(const Mesh& mesh, const Triangle& t);

// Per-vertex unit normals: the area-weighted mean of the normals of the faces around
// each vertex; zero for a vertex no face uses.
std::vector<Vec3> vertexNormals(const Mesh& mesh);

}  // namespace divitor
