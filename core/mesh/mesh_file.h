#pragma once
// Mesh files by extension: .stl, .ply, .obj.
#include <filesystem>
#include <variant>

#include "core/mesh/mesh.h"
#include "core/mesh/ply.h"

namespace divitor {

// A surface or, for a PLY without faces, a point sample.
using SurfaceData = std::variant<Mesh, PointCloud>;

// .stl → Mesh; .obj → Mesh; .ply → Mesh when it has faces (at least one), else PointCloud.
// @throws Unsupported for another extension; the readers' BadInput/Io otherwise.
SurfaceData readSurfaceFile(const std::filesystem::path& path);
// As readSurfaceFile, but a point cloud is a BadInput.
Mesh readMeshFile(const std::filesystem::path& path);
// Writes by extension: .stl binary, .ply binary little-endian (with labels if present), .obj.
void writeMeshFile(const Mesh& mesh, const std::filesystem::path& path, const PlyWriteOptions& plyOptions = {});

}  // namespace divitor
