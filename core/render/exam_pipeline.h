#pragma once
// The exam render pipeline run by a renderd worker for one batch file, as named stages
// over plain data (README "Render daemon", Pipeline, lists them with what each needs):
// per series its volume → per arch marks, surface, validate, teeth, meshes, cuts, snapshots,
// volume-files, preview → occlusion (computed once) → occluded-model → measurements →
// teeth-records → records → manifest. Each stage ends done, skipped (a stage it needs did
// not finish) or failed with the reason; a stage failing on its input (BadInput,
// Unsupported) leaves the stages that do not need it running, and the exam is a partial
// one: its manifest lists each missing output with the stage and reason. Any other
// failure (memory, I/O, a bug) ends the render, to be retried. Everything is written into
// a folder the caller then publishes atomically (exam_publication.h); nothing here knows
// about jobs, processes or the clock.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/batch/render_batch.h"
#include "core/protocol/messages.h"

namespace divitor::render {

// A failure injected into one stage, for the tests (renderd reads DIVITOR_RENDER_FAULT).
struct StageFault {
  std::string stage;       // e.g. "mandible/surface"; "" = none
  bool transient = false;  // an I/O error (the attempt fails and is retried) instead of bad input
};

struct PipelineOptions {
  std::filesystem::path archiveRoot;  // relative series directories in the batch resolve against it
  int threads = 1;                    // threads for volume decoding and surface extraction
  // Folder of the surfaces and teeth of earlier renders (stage_cache.h), reused when their
  // inputs did not change; empty: every stage is computed.
  std::filesystem::path stageCache;
  StageFault fault;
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
  bool surfaceReused = false;  // taken from the stage cache (an earlier render of the same inputs)
};

enum class StageStatus { Done, Skipped, Failed };
const char* stageStatusName(StageStatus status);  // done | skipped | failed

struct StageOutcome {
  std::string stage;
  StageStatus status = StageStatus::Done;
  std::string reason;  // failed: the error; skipped: "needs <stage>"
  std::string cause;   // failed or skipped: the stage whose failure it comes from
};

struct PipelineResult {
  std::vector<ArchSummary> arches;
  std::vector<StageTime> stages;
  std::vector<StageOutcome> outcomes;            // every stage that was due, in order
  std::vector<protocol::MissingOutput> missing;  // as in manifest.xml; empty for a complete exam
  std::vector<std::string> files;                // artifact names written (relative to the output folder)
  std::vector<std::string> teethReused;          // the arches whose teeth came from the stage cache
};

// "missing occluded-model (maxillary/marks: ...)": what the lab must look at; "" when complete.
std::string attentionOf(const std::vector<protocol::MissingOutput>& missing);

// Called as each stage ends, so the daemon can log progress while the exam renders.
using StageObserver = std::function<void(const StageTime&)>;

// @pre outDir exists and is empty. batchFile is the batch's own path (copied to render.xml).
// @throws divitor::Error naming the series folder or file when no arch's volume can be
//         loaded (nothing to publish), and for any failure that is not the input's.
PipelineResult renderExam(const batch::RenderBatch& batch, const std::filesystem::path& batchFile,
                          const std::filesystem::path& outDir, const PipelineOptions& options,
                          const StageObserver& observer = {});

}  // namespace divitor::render
