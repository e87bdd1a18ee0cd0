#pragma once
// A folder of tooth meshes, the input of `divitor measure` and the output of the tooth
// segmentation verb: one closed mesh per tooth, named tooth-<FDI>.stl (binary or ASCII
// STL; .ply and .obj are read too), in the arch's patient frame. Other files are ignored.
#include <filesystem>
#include <optional>
#include <vector>

#include "core/batch/arch.h"
#include "core/ortho/tooth_mesh.h"

namespace divitor::ortho {

struct ToothFolder {
  batch::Arch arch = batch::Arch::Maxillary;
  std::vector<ToothMesh> teeth;  // by FDI number
};

// "tooth-16.stl" → 16; nullopt for a name that is not tooth-<two digits>.<stl|ply|obj>.
std::optional<int> toothFileNumber(const std::string& fileName);

// arch: the jaw the folder must hold, or nullopt to infer it from the FDI numbers.
// @throws BadInput naming the folder or file: no such folder, no tooth files, a name
//   whose number is no permanent tooth (11-18, 21-28, 31-38, 41-48), a tooth twice
//   (tooth-16.stl beside tooth-16.ply), a tooth of the other jaw (or of both jaws when
//   inferring), an unreadable or unusable mesh (checkToothMesh); Io when unreadable.
ToothFolder readToothFolder(const std::filesystem::path& dir, std::optional<batch::Arch> arch);

}  // namespace divitor::ortho
