#pragma once
// Small synthetic CT series for the ingest tests, written with the project's DICOM writer:
// air everywhere, plaster blocks (1000 HU) in chosen slice ranges of a central square.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/dicom/instance_writer.h"

namespace divitor::ingest::testing {

struct SyntheticSeries {
  std::string patientId = "P1", patientName = "Doe^Jane", studyDate = "20260102";
  std::string studyUid = "1.2.826.0.1.3680043.10.1", seriesUid = "1.2.826.0.1.3680043.10.1.1";
  std::string accession = "ACC1", description = "plaster";
  int size = 32, slices = 20;
  std::vector<std::pair<int, int>> blocks{{2, 8}, {12, 18}};  // slice ranges [first, last) holding plaster
  int fill = 1000;                                            // HU of the plaster
  std::string sopUid(int k) const { return seriesUid + "." + std::to_string(k + 1); }
};

inline dicom::GenericHeader seriesHeader(const SyntheticSeries& s) {
  dicom::GenericHeader h;
  h.patient.id = s.patientId;
  h.patient.name = s.patientName;
  h.study.instanceUid = s.studyUid;
  h.study.date = s.studyDate;
  h.study.accessionNumber = s.accession;
  h.series.instanceUid = s.seriesUid;
  h.series.modality = "CT";
  h.series.description = s.description;
  h.series.number = 1;
  return h;
}

inline dicom::InstanceHeader instanceHeader(const SyntheticSeries& s, int k) {
  dicom::InstanceHeader i;
  i.sopInstanceUid = s.sopUid(k);
  i.sopClassUid = "1.2.840.10008.5.1.4.1.1.2";
  i.instanceNumber = k + 1;
  i.position = Vec3{0, 0, static_cast<double>(k)};
  i.positionSource = dicom::GeometrySource::Standard;
  i.orientation = std::array<double, 6>{1, 0, 0, 0, 1, 0};
  i.orientationSource = dicom::GeometrySource::Standard;
  i.pixelSpacing = std::array<double, 2>{1.0, 1.0};
  i.pixelSpacingSource = dicom::GeometrySource::Standard;
  i.pixel = {s.size, s.size, 16, 16, 15, true, 1, "MONOCHROME2"};
  i.rescale = {1.0, -1024.0, true, "HU"};
  return i;
}

inline std::vector<int16_t> slicePixels(const SyntheticSeries& s, int k) {
  std::vector<int16_t> hu(static_cast<size_t>(s.size * s.size), -1000);
  bool plaster = false;
  for (const auto& [first, last] : s.blocks) plaster = plaster || (k >= first && k < last);
  if (!plaster) return hu;
  for (int y = s.size / 4; y < 3 * s.size / 4; ++y) {
    for (int x = s.size / 4; x < 3 * s.size / 4; ++x) hu[static_cast<size_t>(y * s.size + x)] = static_cast<int16_t>(s.fill);
  }
  return hu;
}

inline std::filesystem::path writeSyntheticInstance(const SyntheticSeries& s, int k, const std::filesystem::path& file) {
  const std::vector<int16_t> hu = slicePixels(s, k);
  dicom::writeInstance(file, seriesHeader(s), instanceHeader(s, k), hu, {});
  return file;
}

// One file per slice in dir, named k.dcm.
inline std::vector<std::filesystem::path> writeSyntheticSeries(const SyntheticSeries& s, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> files;
  for (int k = 0; k < s.slices; ++k) files.push_back(writeSyntheticInstance(s, k, dir / (std::to_string(k) + ".dcm")));
  return files;
}

}  // namespace divitor::ingest::testing
