#pragma once
// ground-truth.json: everything later stages are scored against, computed from the
// analytic model. Positions are in patient mm (the series' DICOM LPS frame) unless the
// key ends in "Occlusal"; the README's "Phantom" section documents every field.
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>

#include "core/phantom/exam_layout.h"
#include "core/phantom/voxeliser.h"

namespace divitor::phantom {

struct GroundTruthInputs {
  const ExamLayout* layout = nullptr;
  HuValues hu;
  double noiseSigma = 0;
  double surfaceSpacing = 0;
  std::string encoding;     // transfer syntax name, or "acr-nema"
  std::string encodingUid;  // transfer syntax UID (implicit LE for acr-nema)
  std::map<Jaw, std::string> trueSurfaceFile;
  std::map<Jaw, size_t> trueSurfacePoints;
};

std::string groundTruthJson(const GroundTruthInputs& inputs);
void writeGroundTruth(const std::filesystem::path& path, const GroundTruthInputs& inputs);

}  // namespace divitor::phantom
