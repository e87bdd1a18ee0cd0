#pragma once
// The render batch file <exam>.render.xml (config/render-batch.xsd): what renderd needs
// to rebuild one exam. Written by the SCP when an exam has both arches, or by hand;
// parsing validates everything and names the line and attribute that is wrong.
//
//   <render-batch version="1">
//     <exam code="A1234" clinic="North"/>
//     <series role="maxillary" series-uid="1.2.3" study-uid="1.2" directory="dicom/1.2/1.2.3"
//             header="dicom/1.2/1.2.3/series.xml" instances="300"/>
//     <series role="mandible" .../>
//     <preprocessing brightness="0" contrast="1" smoothing="0.5">
//       <rotation x="0" y="0" z="0"/>
//     </preprocessing>
//     <segmentation threshold="auto"/>            <!-- or threshold="-300" (HU) -->
//     <reference-marks detect="auto">
//       <mark role="maxillary" slice="12" column="100.5" row="200"/>
//     </reference-marks>
//     <tooth-grid>
//       <key-image role="maxillary" slice="40">
//         <cell fdi="11" column="200" row="100" width="30" height="40"/>
//       </key-image>
//     </tooth-grid>
//     <outputs><output name="arch-stl"/> ...</outputs>  <!-- absent: every output -->
//   </render-batch>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/batch/arch.h"

namespace divitor::batch {

inline constexpr int kRenderBatchVersion = 1;

struct BatchSeries {
  Arch role = Arch::Maxillary;
  std::string seriesUid, studyUid;  // valid DICOM UIDs (digits and dots, <= 64 chars)
  // Folder of the series' instances and its series.xml: absolute, or relative to the
  // archive root (renderd resolves them). header may be empty (renderd re-reads the files).
  std::string directory, header;
  std::optional<int> instances;  // expected instance count (a check), >= 1 when given
  friend bool operator==(const BatchSeries&, const BatchSeries&) = default;
};

struct Rotation {
  double x = 0, y = 0, z = 0;  // degrees about the patient axes, applied x then y then z; each in [-360, 360]
  friend bool operator==(const Rotation&, const Rotation&) = default;
};

struct Preprocessing {
  double brightness = 0;  // HU added to every voxel, in [-2000, 2000]
  double contrast = 1;    // gain about 0 HU, in (0, 10]
  double smoothing = 0;   // Gaussian sigma in mm, in [0, 10]; 0: none
  Rotation rotation;
  friend bool operator==(const Preprocessing&, const Preprocessing&) = default;
};

struct Segmentation {
  std::optional<double> thresholdHu;  // nullopt: "auto" (chosen from the histogram); else in [-1024, 3071]
  friend bool operator==(const Segmentation&, const Segmentation&) = default;
};

// A needle reference mark placed by hand: overrides detection for its series.
struct ReferenceMark {
  Arch role = Arch::Maxillary;  // names a series of the batch
  int slice = 0;                // slice index in the assembled volume, >= 0
  double column = 0, row = 0;   // in-plane position in pixels (column = i, row = j), >= 0
  friend bool operator==(const ReferenceMark&, const ReferenceMark&) = default;
};

struct ReferenceMarks {
  bool detect = true;  // "auto": find the marks in series without manual ones; "off": none
  std::vector<ReferenceMark> manual;  // at most 2 per series (the two needles)
  friend bool operator==(const ReferenceMarks&, const ReferenceMarks&) = default;
};

// One tooth's cell on a key image (FDI two-digit number, quadrant 1-4 permanent, 5-8 deciduous).
struct ToothCell {
  int fdi = 11;
  double column = 0, row = 0, width = 1, height = 1;  // pixels; width, height > 0
  friend bool operator==(const ToothCell&, const ToothCell&) = default;
};

struct KeyImage {
  Arch role = Arch::Maxillary;  // names a series of the batch
  int slice = 0;
  std::vector<ToothCell> cells;  // FDI numbers unique within a key image, of the role's jaw
  friend bool operator==(const KeyImage&, const KeyImage&) = default;
};

enum class Output {
  ArchStl,        // "arch-stl": binary STL per arch
  ArchPly,        // "arch-ply"
  OccludedModel,  // "occluded-model": both arches in occlusion
  ToothMeshes,    // "tooth-meshes": one mesh per FDI tooth (needs a tooth grid)
  Measurements,   // "measurements": measurements.xml
  Cuts,           // "cuts": plane cuts
  Snapshots,      // "snapshots": snapshot PNGs
  Volume,         // "volume": NRRD light volume
  Previews,       // "previews": PNG slice previews
};
const char* outputName(Output output);
std::optional<Output> outputFromName(std::string_view name);
std::vector<Output> allOutputs();  // in enum order

struct RenderBatch {
  int version = kRenderBatchVersion;
  std::string examCode;  // isValidExamCode
  std::string clinic;    // may be empty (no receipt yet)
  std::vector<BatchSeries> series;  // one "both", or one "maxillary" + one "mandible" (or just one of them)
  Preprocessing preprocessing;
  Segmentation segmentation;
  ReferenceMarks referenceMarks;
  std::vector<KeyImage> toothGrid;  // empty: no tooth grid
  std::vector<Output> outputs = allOutputs();  // unique, non-empty; written in enum order
  friend bool operator==(const RenderBatch&, const RenderBatch&) = default;
};

// Throws BadInput "WHERE: <element attr=...>: what" on the first semantic error
// (ranges, roles, duplicates, FDI numbers); used by both the writer and the parser.
void validateRenderBatch(const RenderBatch& batch, const std::string& where);

// Validates, then serialises (UTF-8, indented, outputs in enum order).
std::string renderBatchToXml(const RenderBatch& batch);
// Validates, then writes atomically (temporary file, fsync, rename, fsync of the folder).
void writeRenderBatchFile(const RenderBatch& batch, const std::filesystem::path& path);

// Parses and validates. Every error is BadInput "WHERE:LINE: <element attr=...>: what".
// Refuses DTDs/entity declarations, more than 1 MiB, deeper than 16 elements, unknown
// elements or attributes, and versions other than kRenderBatchVersion.
RenderBatch parseRenderBatch(std::string_view xml, const std::string& where);
RenderBatch readRenderBatchFile(const std::filesystem::path& path);

}  // namespace divitor::batch
