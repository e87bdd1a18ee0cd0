#pragma once
// STL: binary writer; reader for binary and ASCII STL.
#include <filesystem>

#include "core/mesh/mesh.h"

namespace divitor {

// Binary STL (80-byte header, float32 little-endian, facet normals from the geometry).
// Coordinates are rounded to float. Labels are not stored.
void writeStl(const Mesh& mesh, const std::filesystem::path& path);
std::string stlBytes(const Mesh& mesh);

// Reads binary or ASCII STL; the facets' corners are welded where bit-identical (the
// stored facet normals are ignored). Binary when the size is exactly 84 + 50·count,
// otherwise ASCII when the file starts with "solid".
// @throws BadInput naming the file and the byte offset (binary) or line (ASCII) for a
//      truncated file, a count that does not match the size, non-finite coordinates,
//      or broken ASCII syntax; Io when the file cannot be read.
Mesh readStl(const std::filesystem::path& path);
Mesh parseStl(std::string_view bytes, const std::string& where);

}  // namespace divitor
