#pragma once
// The generic header: one normalised record per series, whatever the source file
// (DICOM 3 Part 10, ACR-NEMA / "DICOM 2" datasets, any byte order or VR encoding,
// vendor quirks). Serialised as series.xml (see series_xml.h). A value the file did
// not give is std::nullopt or an empty string: never invented.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/vec.h"

namespace divitor::dicom {

struct PatientInfo {
  std::string id, name, birthDate, sex;  // name in UTF-8, DICOM PN form ("Family^Given")
  friend bool operator==(const PatientInfo&, const PatientInfo&) = default;
};

struct StudyInfo {
  std::string instanceUid, id, date, time, description, accessionNumber, referringPhysician;
  friend bool operator==(const StudyInfo&, const StudyInfo&) = default;
};

struct SeriesInfo {
  std::string instanceUid, modality, description, protocolName, bodyPartExamined, date, time;
  std::optional<int> number;
  friend bool operator==(const SeriesInfo&, const SeriesInfo&) = default;
};

struct EquipmentInfo {
  std::string manufacturer, model, stationName, softwareVersions, institutionName;
  friend bool operator==(const EquipmentInfo&, const EquipmentInfo&) = default;
};

struct PixelEncoding {
  int rows = 0, columns = 0;
  int bitsAllocated = 0, bitsStored = 0, highBit = 0;
  bool isSigned = false;  // PixelRepresentation 1
  int samplesPerPixel = 1;
  std::string photometric;  // e.g. MONOCHROME2
  friend bool operator==(const PixelEncoding&, const PixelEncoding&) = default;
};

struct Rescale {
  double slope = 1.0, intercept = 0.0;
  bool present = false;  // false: the file had no RescaleSlope/Intercept (identity assumed for CT, noted)
  std::string type;      // RescaleType, e.g. HU
  friend bool operator==(const Rescale&, const Rescale&) = default;
};

struct Window {
  std::optional<double> center, width;
  friend bool operator==(const Window&, const Window&) = default;
};

// Where a geometry value came from, so that a fallback is never silent.
enum class GeometrySource {
  Missing,
  Standard,          // ImagePositionPatient / ImageOrientationPatient / PixelSpacing
  RetiredAcrNema,    // ImagePosition (0020,0030) / ImageOrientation (0020,0035)
  ImagerPixelSpacing,
  FunctionalGroups,  // Enhanced CT per-frame or shared functional groups
  SliceLocation,     // position only known along the normal
};

// One image: a single-frame instance, or one frame of an Enhanced CT instance.
struct InstanceHeader {
  std::string sopInstanceUid, sopClassUid, transferSyntaxUid;
  std::string fileName;       // as found on disk (basename), empty for memory buffers
  int frame = 0;              // frame index inside the instance (0 for single-frame)
  std::optional<int> instanceNumber;
  std::string acquisitionDate, acquisitionTime, contentDate, contentTime;

  std::optional<Vec3> position;                 // centre of the first voxel, patient mm
  GeometrySource positionSource = GeometrySource::Missing;
  std::optional<std::array<double, 6>> orientation;  // row cosines, then column cosines
  GeometrySource orientationSource = GeometrySource::Missing;
  std::optional<std::array<double, 2>> pixelSpacing;  // row spacing (between rows), column spacing
  GeometrySource pixelSpacingSource = GeometrySource::Missing;
  std::optional<double> sliceLocation, sliceThickness, gantryTilt;

  PixelEncoding pixel;
  Rescale rescale;
  Window window;
  friend bool operator==(const InstanceHeader&, const InstanceHeader&) = default;
};

// Series geometry as assembled from the instances (filled by the series assembler).
struct SeriesGeometry {
  bool valid = false;
  std::array<int, 3> size{0, 0, 0};  // columns, rows, slices
  Vec3 spacing{};                    // mm: column step, row step, slice step (from positions)
  Vec3 origin{};
  std::array<Vec3, 3> axes{};        // row direction, column direction, slice direction
  std::optional<double> gantryTilt;  // degrees between the slice stack and the image normal
  friend bool operator==(const SeriesGeometry&, const SeriesGeometry&) = default;
};

// What the lab's node adds: not in the DICOM file.
struct Management {
  std::string examCode, clinic, receivedTime, callingAe, arch;  // arch: maxillary | mandible | both | ""
  friend bool operator==(const Management&, const Management&) = default;
};

struct GenericHeader {
  std::string specificCharacterSet;  // as found; all text fields here are UTF-8
  PatientInfo patient;
  StudyInfo study;
  SeriesInfo series;
  EquipmentInfo equipment;
  SeriesGeometry geometry;
  std::vector<InstanceHeader> instances;  // in the order of the volume's slices once assembled
  // Vendor private elements kept verbatim: key "gggg,eeee" (hex, upper case) → value as text
  // (binary values hex-encoded), from the first instance.
  std::map<std::string, std::string> privateElements;
  Management management;
  std::vector<std::string> warnings;  // named warnings, e.g. "uneven-spacing: ..."
  friend bool operator==(const GenericHeader&, const GenericHeader&) = default;
};

const char* geometrySourceName(GeometrySource source);
GeometrySource geometrySourceFromName(const std::string& name);  // throws BadInput on an unknown name

}  // namespace divitor::dicom
