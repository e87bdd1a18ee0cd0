#pragma once
// The measurements an exam's manifest carries: every <measurement> of the measurements.xml
// the pipeline wrote (README "Measurements"), with its arch, tooth, unit and value as
// written there, or absent with the reason. Read back from the file, so the manifest and
// the query's exam-manifest answer say exactly what measurements.xml says.
#include <filesystem>
#include <vector>

#include "core/protocol/messages.h"

namespace divitor::render {

// In document order: each <arch>'s values, then the <exam>'s (Bolton, arch "both").
// @throws BadInput naming the file when it is not a divitor-measurements document or a
//         <measurement> lacks its name, or holds both or neither of value and absent.
std::vector<protocol::Measurement> readManifestMeasurements(const std::filesystem::path& measurementsXml);

}  // namespace divitor::render
