#pragma once
// PLY (Stanford polygon format): writer (ASCII or binary little-endian, optional normals
// and per-vertex label) and reader (ASCII, binary little- and big-endian).
#include <filesystem>
#include <string>

#include "core/mesh/mesh.h"

namespace divitor {

enum class PlyEncoding { Ascii, BinaryLittleEndian };

struct PlyWriteOptions {
  PlyEncoding encoding = PlyEncoding::BinaryLittleEndian;
  bool normals = false;          // per-vertex nx ny nz (area-weighted, normals.h)
  bool doublePrecision = false;  // x y z (and normals) as double instead of float
  // The mesh's labels (if any) are written as "property int label".
};

// Vertex properties x y z [nx ny nz] [label], face "property list uchar int vertex_indices".
void writePly(const Mesh& mesh, const std::filesystem::path& path, const PlyWriteOptions& options = {});
std::string plyBytes(const Mesh& mesh, const PlyWriteOptions& options = {});
// A vertex-only PLY: x y z [nx ny nz] (normals written when present).
void writePlyPoints(const PointCloud& cloud, const std::filesystem::path& path, const PlyWriteOptions& options = {});
std::string plyPointBytes(const PointCloud& cloud, const PlyWriteOptions& options = {});

struct PlyContent {
  Mesh mesh;                 // vertices, triangles (polygons fan-split), labels when a "label" property exists
  std::vector<Vec3> normals; // when the vertices have nx ny nz
  bool hasFaces = false;     // a face element was declared (even with zero faces)
};

// Reads the vertex element (x, y, z required; nx, ny, nz and label optional) and the face
// element (list "vertex_indices" or "vertex_index", polygons of 3+ corners fan-split);
// other properties and elements are skipped.
// @throws BadInput naming the file and the line (header, ASCII body) or byte offset
//      (binary body): not a PLY, unknown format or type, a declared count larger than the
//      file could hold, truncation, non-finite coordinates, negative or out-of-range
//      indices, a face of fewer than 3 corners; Io when the file cannot be read.
PlyContent readPly(const std::filesystem::path& path);
PlyContent parsePly(std::string_view bytes, const std::string& where);

}  // namespace divitor
