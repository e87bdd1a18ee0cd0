#include "core/mesh/mesh_file.h"

#include <algorithm>
#include <cctype>

#include "core/error/error.h"
#include "core/mesh/obj.h"
#include "core/mesh/stl.h"

namespace divitor {

namespace {
std::string lowerExtension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}
}  // namespace

SurfaceData readSurfaceFile(const std::filesystem::path& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".stl") return readStl(path);
  if (ext == ".obj") return readObj(path);
  if (ext == ".ply") {
    PlyContent c = readPly(path);
    if (!c.mesh.triangles.empty()) return std::move(c.mesh);
    return PointCloud{std::move(c.mesh.vertices), std::move(c.normals)};
  }
  throwUnsupported(path.string(), "unknown mesh file type '" + ext + "' (expected .stl, .ply or .obj)");
}

Mesh readMeshFile(const std::filesystem::path& path) {
  SurfaceData d = readSurfaceFile(path);
  if (auto* m = std::get_if<Mesh>(&d)) return std::move(*m);
  throwBadInput(path.string(), "is a point cloud (no faces), a mesh is needed");
}

void writeMeshFile(const Mesh& mesh, const std::filesystem::path& path, const PlyWriteOptions& plyOptions) {
  const std::string ext = lowerExtension(path);
  if (ext == ".stl") return writeStl(mesh, path);
  if (ext == ".ply") return writePly(mesh, path, plyOptions);
  if (ext == ".obj") return writeObj(mesh, path);
  throwUnsupported(path.string(), "unknown mesh file type '" + ext + "' (expected .stl, .ply or .obj)");
}

}  // namespace divitor
