#pragma once
// Wavefront OBJ: writer (v and f lines, exact decimal coordinates) and a reader for the
// geometry part (v, f; texture/normal indices and other statements ignored).
#include <filesystem>
#include <string>

#include "core/mesh/mesh.h"

namespace divitor {

void writeObj(const Mesh& mesh, const std::filesystem::path& path);
std::string objBytes(const Mesh& mesh);

// Faces of 3+ corners (fan-split); "f 1/2/3" forms and negative (relative) indices accepted.
// @throws BadInput "FILE:LINE: ..." for a malformed number, non-finite coordinate, an
//      index of 0 or out of range, a face of fewer than 3 corners.
Mesh readObj(const std::filesystem::path& path);
Mesh parseObj(std::string_view text, const std::string& where);

}  // namespace divitor
