#pragma once
// The pipeline's occlusion stage: the needle mark of each arch (detected, or the batch
// file's manual mark), the occlusion correction between them, and its record
// occlusion.xml (the marks, dist_Z, V_err, R and both transforms), so a clinic can see
// what the model was corrected by.
#include <filesystem>

#include "core/batch/render_batch.h"
#include "core/ortho/occlusion.h"
#include "core/ortho/reference_marks.h"
#include "core/render/arch_volumes.h"

namespace divitor::render {

// The mark of the cast an arch volume shows. Manual marks count slices in their series'
// volume; for an arch split out of a both-jaws series they are moved by its first slice.
// @throws BadInput naming the series folder when the mark is missing or implausible.
ortho::NeedleMark archReferenceMark(const ArchVolume& arch, const batch::ReferenceMarks& marks);

// Writes occlusion.xml atomically.
void writeOcclusionXml(const ortho::NeedleMark& maxillary, const ortho::NeedleMark& mandible,
                       const ortho::OcclusionCorrection& correction, const std::string& examCode,
                       const std::filesystem::path& path);

}  // namespace divitor::render
