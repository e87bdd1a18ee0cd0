#pragma once
// Writing a phantom exam to a folder:
//   OUT/<folder>/CT0001.dcm ...   one folder per series (maxillary | mandible | both)
//   OUT/ground-truth.json
//   OUT/true-surface.ply          single jaw, or OUT/maxillary-true-surface.ply and
//                                 OUT/mandible-true-surface.ply when both casts are scanned
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/dicom/instance_writer.h"
#include "core/phantom/exam_layout.h"
#include "core/phantom/voxeliser.h"

namespace divitor::phantom {

struct PhantomRequest {
  ExamOptions exam;
  std::filesystem::path out;
  dicom::WriteSyntax syntax = dicom::WriteSyntax::ExplicitLittle;
  bool acrNema = false;
  double noiseSigma = 25;      // HU
  double surfaceSpacing = 0.2; // mm between true-surface samples
  int threads = 0;             // 0: hardware concurrency
};

struct PhantomReport {
  std::vector<std::filesystem::path> seriesFolders;
  std::vector<std::string> warnings;  // e.g. slices too few to cover a cast
  double voxeliseSeconds = 0, writeSeconds = 0, surfaceSeconds = 0;  // wall clock
  double voxeliseCpuSeconds = 0;  // process CPU time (all threads) spent voxelising
  size_t files = 0;
};

// Throws Usage for options out of range, Io when OUT cannot be written.
PhantomReport writePhantom(const PhantomRequest& request);

// Writes one series' slices as FOLDER/CT0001.dcm ... (the instance headers from sliceHeaderOf(k)),
// spread over threads (0: all cores); the first error wins and is rethrown.
// OUT created (Io naming it otherwise) and the DICOM write options of a phantom's series.
dicom::WriteOptions prepareSeriesOutput(const std::filesystem::path& out, dicom::WriteSyntax syntax, bool acrNema,
                                        const std::string& frameOfReferenceUid);

void writeSeriesSlices(const std::filesystem::path& folder, const dicom::GenericHeader& header,
                       const std::function<dicom::InstanceHeader(int)>& sliceHeaderOf, const Volume& volume,
                       const dicom::WriteOptions& options, int threads);

// The headers the series' instances share, and one instance's (exposed for tests).
dicom::GenericHeader seriesHeader(const ExamLayout& layout, const SeriesPlan& plan);
dicom::InstanceHeader sliceHeader(const ExamLayout& layout, const SeriesPlan& plan, int k);

}  // namespace divitor::phantom
