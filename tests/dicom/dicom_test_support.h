#pragma once
// Shared by the DICOM reader tests: reading whole files, decoding every frame, and
// building small synthetic CT datasets with DCMTK to patch into hostile shapes.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/oflog/oflog.h>

#include "core/dicom/instance_file.h"
#include "tests/testing/testing.h"

namespace divitor::dicom::test {

inline std::vector<uint8_t> fileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every frame decoded to HU.
inline std::vector<std::vector<int16_t>> decodeAll(const InstanceFile& file) {
  std::vector<std::vector<int16_t>> frames;
  for (size_t f = 0; f < file.frameCount(); ++f) {
    const auto& p = file.header().instances[f].pixel;
    std::vector<int16_t> hu(static_cast<size_t>(p.rows) * static_cast<size_t>(p.columns));
    file.decodeHu(f, hu);
    frames.push_back(std::move(hu));
  }
  return frames;
}

// DCMTK's own warnings about the hostile files would drown the test output.
inline void quietDcmtk() {
  static const bool once = [] {
    OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
    return true;
  }();
  (void)once;
}

struct SyntheticCt {
  int rows = 4, columns = 3, frames = 1;
  int bitsAllocated = 16, bitsStored = 12, highBit = 11, pixelRepresentation = 0;
  std::string pixelSpacing = "0.5\\0.25";
  std::string position = "-10\\20.5\\-30.25";
  std::string orientation = "1\\0\\0\\0\\1\\0";
  std::string characterSet;               // "" = none
  std::string patientName = "Doe^Jane";   // raw bytes, in characterSet
  std::string slope = "1", intercept = "-1024";
  bool withPixelData = true;
  long pixelBytesOverride = -1;           // != -1: pixel data of this many bytes
};

// A small CT Image Storage dataset; pixel value of (r, c, frame) = r * 100 + c * 10 + frame.
inline std::unique_ptr<DcmFileFormat> makeCt(const SyntheticCt& s) {
  auto file = std::make_unique<DcmFileFormat>();
  DcmDataset* ds = file->getDataset();
  char uid[100];
  if (!s.characterSet.empty()) ds->putAndInsertString(DCM_SpecificCharacterSet, s.characterSet.c_str());
  ds->putAndInsertString(DCM_SOPClassUID, UID_CTImageStorage);
  ds->putAndInsertString(DCM_SOPInstanceUID, dcmGenerateUniqueIdentifier(uid, SITE_INSTANCE_UID_ROOT));
  ds->putAndInsertString(DCM_StudyInstanceUID, "1.2.3.4");
  ds->putAndInsertString(DCM_SeriesInstanceUID, "1.2.3.4.5");
  ds->putAndInsertString(DCM_Modality, "CT");
  ds->putAndInsertOFStringArray(DCM_PatientName, OFString(s.patientName.data(), s.patientName.size()));
  ds->putAndInsertString(DCM_PatientID, "P1");
  ds->putAndInsertString(DCM_Manufacturer, "DIVITOR TEST");
  ds->putAndInsertString(DCM_SeriesNumber, "7");
  ds->putAndInsertString(DCM_InstanceNumber, "3");
  if (!s.position.empty()) ds->putAndInsertOFStringArray(DCM_ImagePositionPatient, s.position.c_str());
  if (!s.orientation.empty()) ds->putAndInsertOFStringArray(DCM_ImageOrientationPatient, s.orientation.c_str());
  if (!s.pixelSpacing.empty()) ds->putAndInsertOFStringArray(DCM_PixelSpacing, s.pixelSpacing.c_str());
  ds->putAndInsertString(DCM_RescaleSlope, s.slope.c_str());
  ds->putAndInsertString(DCM_RescaleIntercept, s.intercept.c_str());
  ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
  ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
  ds->putAndInsertUint16(DCM_Rows, static_cast<Uint16>(s.rows));
  ds->putAndInsertUint16(DCM_Columns, static_cast<Uint16>(s.columns));
  ds->putAndInsertUint16(DCM_BitsAllocated, static_cast<Uint16>(s.bitsAllocated));
  ds->putAndInsertUint16(DCM_BitsStored, static_cast<Uint16>(s.bitsStored));
  ds->putAndInsertUint16(DCM_HighBit, static_cast<Uint16>(s.highBit));
  ds->putAndInsertUint16(DCM_PixelRepresentation, static_cast<Uint16>(s.pixelRepresentation));
  // A private creator and one private element (odd group 0009), to check they are kept.
  ds->putAndInsertString(DcmTag(0x0009, 0x0010, EVR_LO), "DIVITOR_TEST");
  ds->putAndInsertString(DcmTag(0x0009, 0x1001, EVR_LO), "private text");
  if (s.frames != 1) ds->putAndInsertString(DCM_NumberOfFrames, std::to_string(s.frames).c_str());
  if (s.withPixelData) {
    const size_t count = static_cast<size_t>(s.rows) * static_cast<size_t>(s.columns) * static_cast<size_t>(std::max(s.frames, 1));
    if (s.bitsAllocated == 8) {
      std::vector<Uint8> px(s.pixelBytesOverride >= 0 ? static_cast<size_t>(s.pixelBytesOverride) : count);
      for (size_t i = 0; i < px.size(); ++i) px[i] = static_cast<Uint8>(i % 251);
      ds->putAndInsertUint8Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
    } else {
      const size_t words = s.pixelBytesOverride >= 0 ? static_cast<size_t>(s.pixelBytesOverride) / 2
                                                     : count * static_cast<size_t>(s.bitsAllocated / 16);
      std::vector<Uint16> px(words);
      const size_t perFrame = static_cast<size_t>(s.rows) * static_cast<size_t>(s.columns);
      for (size_t i = 0; i < px.size(); ++i) {
        const size_t f = i / perFrame, r = (i % perFrame) / static_cast<size_t>(s.columns), c = i % static_cast<size_t>(s.columns);
        px[i] = static_cast<Uint16>(r * 100 + c * 10 + f);
      }
      ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
    }
  }
  return file;
}

// The Part 10 bytes of a dataset in a transfer syntax.
inline std::vector<uint8_t> encode(DcmFileFormat& file, E_TransferSyntax xfer = EXS_LittleEndianExplicit,
                                   E_FileWriteMode mode = EWM_fileformat) {
  testing::TempDir dir("divitor-dicom-encode");
  const auto path = dir / "x.dcm";
  const OFCondition status = file.saveFile(path.c_str(), xfer, EET_ExplicitLength, EGL_recalcGL, EPD_noChange, 0, 0, mode);
  if (status.bad()) throw std::runtime_error(std::string("saveFile: ") + status.text());
  return fileBytes(path);
}

}  // namespace divitor::dicom::test
