#pragma once
// What the store needs to know about a received file before it is placed in the archive:
// its UIDs (which become path parts) and the patient/study/series fields the index keeps.
// Read with DCMTK leaving long values (pixel data) on disk, so that it costs little per instance.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "core/ingest/dataset_bounds.h"

namespace divitor::ingest {

struct ReceivedInstance {
  std::string sopClassUid, sopInstanceUid, studyUid, seriesUid, transferSyntaxUid;
  std::string patientId, patientName, patientBirthDate, patientSex;  // name in UTF-8
  std::string studyDate, studyTime, accessionNumber, studyDescription;
  std::string modality, seriesDescription, protocolName, bodyPartExamined;
  std::optional<int> seriesNumber;
  // Byte offset of the dataset after the Part 10 preamble and meta header (0 for a bare
  // dataset): duplicates are compared on the dataset only, whatever AE sent them.
  std::uint64_t datasetOffset = 0;
};

// The dataset's shape is checked against limits first (checkDatasetBounds), then DCMTK
// parses it on a thread whose stack is sized for limits.maxDepth (parserStackBytes).
// Throws BadInput "FILE: ..." when the file exceeds a limit, is not a parsable DICOM
// dataset, or lacks SOP Instance, Study or Series Instance UID, or when one of those holds
// a NUL (DCMTK's string would end there); the UIDs' alphabet is not validated here.
ReceivedInstance readReceivedInstance(const std::filesystem::path& file, const DatasetLimits& limits = {});

}  // namespace divitor::ingest
