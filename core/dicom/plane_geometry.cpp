#include "core/dicom/plane_geometry.h"

#include <cmath>

#include <dcmtk/dcmdata/dcdeftag.h>

#include "core/dicom/element_values.h"
#include "core/error/error.h"

namespace divitor::dicom {

namespace {

// Retired ACR-NEMA tags, not all in DCMTK's dictionary under these names.
const DcmTagKey kImagePositionRetired(0x0020, 0x0030);
const DcmTagKey kImageOrientationRetired(0x0020, 0x0035);
const DcmTagKey kLocationRetired(0x0020, 0x0050);

// Values with exactly `count` entries, or nullopt with a warning when the count is wrong.
std::optional<std::vector<double>> valuesWithCount(DcmItem& item, const DcmTagKey& tag, size_t count,
                                                   const std::string& where, std::vector<std::string>& warnings) {
  auto values = numbers(item, tag, where);
  if (!values) return std::nullopt;
  if (values->size() != count) {
    warnings.push_back("invalid-vm: " + where + ": " + tagLabel(tag) + " has " + std::to_string(values->size()) +
                       " values, " + std::to_string(count) + " expected: ignored");
    return std::nullopt;
  }
  return values;
}

std::optional<Vec3> readPosition(DcmItem& item, const DcmTagKey& tag, const std::string& where,
                                 std::vector<std::string>& warnings) {
  const auto v = valuesWithCount(item, tag, 3, where, warnings);
  if (!v) return std::nullopt;
  return Vec3{(*v)[0], (*v)[1], (*v)[2]};
}

// Direction cosines must be two orthogonal unit vectors; a loose tolerance, since
// scanners write 6-8 significant digits.
std::optional<std::array<double, 6>> readOrientation(DcmItem& item, const DcmTagKey& tag, const std::string& where,
                                                     std::vector<std::string>& warnings) {
  const auto v = valuesWithCount(item, tag, 6, where, warnings);
  if (!v) return std::nullopt;
  const Vec3 row{(*v)[0], (*v)[1], (*v)[2]};
  const Vec3 column{(*v)[3], (*v)[4], (*v)[5]};
  constexpr double kTolerance = 1e-2;
  if (std::fabs(norm(row) - 1) > kTolerance || std::fabs(norm(column) - 1) > kTolerance)
    throwBadInput(where, tagLabel(tag) + ": direction cosines are not unit vectors");
  if (std::fabs(dot(row, column)) > kTolerance)
    throwBadInput(where, tagLabel(tag) + ": row and column directions are not orthogonal");
  return std::array<double, 6>{(*v)[0], (*v)[1], (*v)[2], (*v)[3], (*v)[4], (*v)[5]};
}

std::optional<std::array<double, 2>> readSpacing(DcmItem& item, const DcmTagKey& tag, const std::string& where,
                                                 std::vector<std::string>& warnings) {
  const auto v = valuesWithCount(item, tag, 2, where, warnings);
  if (!v) return std::nullopt;
  for (double s : *v)
    if (!(s > 0)) throwBadInput(where, tagLabel(tag) + ": spacing " + std::to_string(s) + " is not positive");
  return std::array<double, 2>{(*v)[0], (*v)[1]};
}

template <typename T, typename Reader>
bool take(DcmItem* item, const DcmTagKey& tag, std::optional<T>& value, GeometrySource& source,
          GeometrySource meaning, const std::string& where, std::vector<std::string>& warnings, Reader read) {
  if (!item) return false;
  auto found = read(*item, tag, where, warnings);
  if (!found) return false;
  value = *found;
  source = meaning;
  return true;
}

}  // namespace

void readPlaneGeometry(DcmItem& dataset, InstanceHeader& out, const std::string& where,
                       std::vector<std::string>& warnings) {
  if (!take(&dataset, DCM_ImagePositionPatient, out.position, out.positionSource, GeometrySource::Standard, where,
            warnings, readPosition))
    take(&dataset, kImagePositionRetired, out.position, out.positionSource, GeometrySource::RetiredAcrNema, where,
         warnings, readPosition);
  if (!take(&dataset, DCM_ImageOrientationPatient, out.orientation, out.orientationSource, GeometrySource::Standard,
            where, warnings, readOrientation))
    take(&dataset, kImageOrientationRetired, out.orientation, out.orientationSource, GeometrySource::RetiredAcrNema,
         where, warnings, readOrientation);
  if (!take(&dataset, DCM_PixelSpacing, out.pixelSpacing, out.pixelSpacingSource, GeometrySource::Standard, where,
            warnings, readSpacing))
    take(&dataset, DCM_ImagerPixelSpacing, out.pixelSpacing, out.pixelSpacingSource,
         GeometrySource::ImagerPixelSpacing, where, warnings, readSpacing);

  out.sliceLocation = firstNumber(dataset, DCM_SliceLocation, where);
  if (!out.sliceLocation) out.sliceLocation = firstNumber(dataset, kLocationRetired, where);
  // Only a location along the normal: the position stays unknown, the source says why.
  if (!out.position && out.sliceLocation) out.positionSource = GeometrySource::SliceLocation;
  out.sliceThickness = firstNumber(dataset, DCM_SliceThickness, where);
  out.gantryTilt = firstNumber(dataset, DCM_GantryDetectorTilt, where);
}

DcmItem* functionalGroupMacro(DcmItem* perFrame, DcmItem* shared, const DcmTagKey& macro) {
  if (perFrame)
    if (DcmItem* item = sequenceItem(*perFrame, macro, 0)) return item;
  if (shared) return sequenceItem(*shared, macro, 0);
  return nullptr;
}

void readFunctionalGroupGeometry(DcmItem* perFrame, DcmItem* shared, InstanceHeader& out, const std::string& where,
                                 std::vector<std::string>& warnings) {
  const auto fg = GeometrySource::FunctionalGroups;
  take(functionalGroupMacro(perFrame, shared, DCM_PlanePositionSequence), DCM_ImagePositionPatient, out.position,
       out.positionSource, fg, where, warnings, readPosition);
  take(functionalGroupMacro(perFrame, shared, DCM_PlaneOrientationSequence), DCM_ImageOrientationPatient,
       out.orientation, out.orientationSource, fg, where, warnings, readOrientation);
  if (DcmItem* measures = functionalGroupMacro(perFrame, shared, DCM_PixelMeasuresSequence)) {
    take(measures, DCM_PixelSpacing, out.pixelSpacing, out.pixelSpacingSource, fg, where, warnings, readSpacing);
    if (auto thickness = firstNumber(*measures, DCM_SliceThickness, where)) out.sliceThickness = thickness;
  }
  if (DcmItem* ct = functionalGroupMacro(perFrame, shared, DCM_CTAcquisitionDetailsSequence))
    if (auto tilt = firstNumber(*ct, DCM_GantryDetectorTilt, where)) out.gantryTilt = tilt;
}

}  // namespace divitor::dicom
