#pragma once
// The pipeline's teeth stage: each arch's teeth by the numbered grid (core/ortho), written
// as one STL per tooth and a labelled PLY, with teeth/teeth.xml saying what was found and
// teeth/tooth-grid.render.xml, this exam's batch file holding the grid used, which the lab
// can correct and drop back into spool/pending to re-render the exam.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <pugixml.hpp>

#include "core/batch/render_batch.h"
#include "core/ortho/tooth_segmentation.h"
#include "core/render/arch_volumes.h"
#include "core/render/stage_cache.h"

namespace divitor::render {

struct ArchTeeth {
  batch::Arch arch = batch::Arch::Maxillary;
  bool attempted = false;
  ortho::TeethResult result;  // empty teeth when it failed
  std::string failure;        // why the automatic proposal found no teeth ("" when it worked)
};

// A grid given in the batch file for this arch is the lab's word: its errors fail the job
// (BadInput naming the key image and cell). Without one, the automatic proposal is tried;
// when it fails (an edentulous cast, a cast too unusual) the arch goes on without teeth and
// `failure` says why, so the arches, cuts and pictures are still delivered.
ArchTeeth segmentArchTeeth(const ArchVolume& arch, const batch::RenderBatch& batch, int threads);

// The teeth stage's entries in the stage cache (stage_cache.h). `keyOf` turns the stage's
// settings (every input of segmentArchTeeth but the voxels, as canonical text: the arch's
// grid as the segmentation sees it, or "proposed", and the threshold) into its key.
using TeethKey = std::function<std::string(std::string_view settings)>;

// The arch's teeth as an earlier render of the same inputs made them, or nullopt. A grid
// the lab gives that is the very grid an earlier proposal used and wrote
// (teeth/tooth-grid.render.xml: numbers round-trip exactly) reuses that render's teeth,
// now as given: the segmentation of a grid does not depend on where the grid came from.
std::optional<ArchTeeth> findArchTeeth(const StageCache& cache, const std::string& exam, const ArchVolume& arch,
                                       const batch::RenderBatch& batch, const TeethKey& keyOf);
// Stores what segmentArchTeeth made of (arch, batch). @pre teeth.attempted. @throws Io naming the file.
void storeArchTeeth(const StageCache& cache, const std::string& exam, const ArchVolume& arch,
                    const batch::RenderBatch& batch, const TeethKey& keyOf, const ArchTeeth& teeth);

// teeth/<arch>/tooth-<FDI>.stl and teeth/<arch>-teeth.ply (vertex label = FDI).
void writeArchTeeth(const ArchTeeth& teeth, const std::filesystem::path& outDir, std::vector<std::string>& files);

// teeth/teeth.xml (per arch: grid given or proposed, each tooth's slices, triangles, closed,
// re-anchoring, the grid numbers with no plaster, or the failure) and
// teeth/tooth-grid.render.xml (the batch with every arch's grid used, slices in the
// series' own numbering).
void writeTeethRecords(const std::vector<ArchTeeth>& arches, const std::vector<ArchVolume>& volumes,
                       const batch::RenderBatch& batch, const std::filesystem::path& outDir, std::vector<std::string>& files);

}  // namespace divitor::render
