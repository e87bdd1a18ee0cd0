#pragma once
// The exam render pipeline run by a renderd worker for one batch file:
// series → volume → contours → arch meshes → cuts → snapshots → NRRD + previews →
// manifest. Everything is written into a folder the caller then publishes atomically
// (exam_publication.h); nothing here knows about jobs, processes or the clock.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/batch/render_batch.h"

namespace divitor::render {

struct PipelineOptions {
  std::filesystem::path archiveRoot;  // relative series directories in the batch resolve against it
  int threads = 1;                    // threads for volume decoding and surface extraction
};

struct StageTime {
  std::string stage;  // e.g. "maxillary/volume", "mandible/surface", "manifest"
  double seconds = 0;
};

struct ArchSummary {
  std::string role;  // maxillary | mandible
  size_t triangles = 0, vertices = 0, components = 0;
  bool closed = false;
  int fallbackSlabs = 0;  // slabs the contour tiler could not resolve (local volumetric method)
};

struct PipelineResult {
  std::vector<ArchSummary> arches;
  std::vector<StageTime> stages;
  std::vector<std::string> files;  // artifact names written (relative to the output folder)
};

// Called as each stage ends, so the daemon can log progress while the exam renders.
using StageObserver = std::function<void(const StageTime&)>;

// @pre outDir exists and is empty. batchFile is the batch's own path (copied to render.xml).
// @throws divitor::Error naming the series folder, file or stage that failed.
PipelineResult renderExam(const batch::RenderBatch& batch, const std::filesystem::path& batchFile,
                          const std::filesystem::path& outDir, const PipelineOptions& options,
                          const StageObserver& observer = {});

}  // namespace divitor::render
