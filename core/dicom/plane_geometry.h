#pragma once
// Where an image lies in patient space: position, orientation and pixel spacing of
// one frame, from the standard tags, their retired ACR-NEMA predecessors, Imager
// Pixel Spacing, Slice Location, or Enhanced CT functional groups. Each value
// records its source (GeometrySource); a value no tag gives stays std::nullopt.
#include <string>
#include <vector>

#include <dcmtk/dcmdata/dcitem.h>

#include "core/dicom/generic_header.h"

namespace divitor::dicom {

// Standard tags first, then the fallbacks, in the dataset (or item) given.
// Throws BadInput naming the tag for non-finite or non-positive spacing, orientation
// vectors that are not orthonormal, and numbers that do not parse; a wrong number of
// values is a warning and the value is treated as absent.
void readPlaneGeometry(DcmItem& dataset, InstanceHeader& out, const std::string& where,
                       std::vector<std::string>& warnings);

// Enhanced CT: the frame's own functional groups (perFrame, may be null), then the
// shared ones (shared, may be null); values neither gives keep what readPlaneGeometry
// found at the top level.
void readFunctionalGroupGeometry(DcmItem* perFrame, DcmItem* shared, InstanceHeader& out, const std::string& where,
                                 std::vector<std::string>& warnings);

// The macro item (e.g. PlanePositionSequence's item) of a frame: per-frame first, then shared.
DcmItem* functionalGroupMacro(DcmItem* perFrame, DcmItem* shared, const DcmTagKey& macro);

}  // namespace divitor::dicom
