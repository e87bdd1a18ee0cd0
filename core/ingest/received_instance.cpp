#include "core/ingest/received_instance.h"

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcxfer.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <vector>

#include "core/dicom/character_set.h"
#include "core/error/error.h"
#include "core/ingest/deep_stack_call.h"

namespace divitor::ingest {

namespace fs = std::filesystem;

namespace {

std::string text(DcmItem& item, const DcmTagKey& tag) {
  OFString value;
  if (item.findAndGetOFStringArray(tag, value).bad()) return {};
  return value.c_str();
}

// Preamble (128) + "DICM" + the meta group, whose length (0002,0000) DCMTK always writes.
std::uint64_t metaHeaderEnd(DcmMetaInfo& meta, const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::array<char, 132> head{};
  if (!in.read(head.data(), head.size()) || std::string_view(head.data() + 128, 4) != "DICM") return 0;
  Uint32 groupLength = 0;
  if (meta.findAndGetUint32(DCM_FileMetaInformationGroupLength, groupLength).bad()) {
    throwBadInput(file.string(), "(0002,0000) FileMetaInformationGroupLength: missing in the meta header");
  }
  return 132 + 12 + std::uint64_t{groupLength};  // the group length element itself: explicit VR UL, 12 bytes
}

// A UID as its element holds it: a NUL inside (which DCMTK's strings stop at) is refused,
// so that "1.2.3.4\0/../y" is not taken for 1.2.3.4 while the element keeps the rest.
std::string uid(DcmItem& item, const DcmTagKey& tag, const fs::path& file, const char* name) {
  const char* value = nullptr;
  Uint32 length = 0;
  if (item.findAndGetString(tag, value, length).bad() || value == nullptr) return {};
  std::string s(value, length);
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ')) s.pop_back();  // the padding PS3.5 allows
  if (s.find('\0') != std::string::npos) {
    char where[16];
    std::snprintf(where, sizeof where, "(%04X,%04X)", tag.getGroup(), tag.getElement());
    throwBadInput(file.string(), std::string(where) + " " + name + ": holds a NUL byte");
  }
  return s;
}

ReceivedInstance parse(const fs::path& file) {
  DcmFileFormat format;
  // Values longer than 4 KiB (the pixel data) stay on disk: the parse still walks the
  // whole file, so a truncated dataset is refused, but reads only the header values.
  const OFCondition cond = format.loadFile(file.c_str(), EXS_Unknown, EGL_noChange, 4096, ERM_autoDetect);
  if (cond.bad()) throwBadInput(file.string(), std::string("not a readable DICOM dataset: ") + cond.text());
  DcmDataset& ds = *format.getDataset();
  DcmMetaInfo& meta = *format.getMetaInfo();

  ReceivedInstance r;
  r.sopClassUid = uid(ds, DCM_SOPClassUID, file, "SOPClassUID");
  r.sopInstanceUid = uid(ds, DCM_SOPInstanceUID, file, "SOPInstanceUID");
  r.studyUid = uid(ds, DCM_StudyInstanceUID, file, "StudyInstanceUID");
  r.seriesUid = uid(ds, DCM_SeriesInstanceUID, file, "SeriesInstanceUID");
  r.transferSyntaxUid = text(meta, DCM_TransferSyntaxUID);
  if (r.transferSyntaxUid.empty()) r.transferSyntaxUid = DcmXfer(ds.getOriginalXfer()).getXferID();
  if (r.sopInstanceUid.empty()) throwBadInput(file.string(), "(0008,0018) SOPInstanceUID: missing");
  if (r.studyUid.empty()) throwBadInput(file.string(), "(0020,000D) StudyInstanceUID: missing");
  if (r.seriesUid.empty()) throwBadInput(file.string(), "(0020,000E) SeriesInstanceUID: missing");

  std::vector<std::string> warnings;
  dicom::TextDecoder decoder(text(ds, DCM_SpecificCharacterSet), warnings);
  r.patientId = decoder.toUtf8(text(ds, DCM_PatientID));
  r.patientName = decoder.toUtf8(text(ds, DCM_PatientName), "\\^=");
  r.patientBirthDate = text(ds, DCM_PatientBirthDate);
  r.patientSex = text(ds, DCM_PatientSex);
  r.studyDate = text(ds, DCM_StudyDate);
  r.studyTime = text(ds, DCM_StudyTime);
  r.accessionNumber = decoder.toUtf8(text(ds, DCM_AccessionNumber));
  r.studyDescription = decoder.toUtf8(text(ds, DCM_StudyDescription));
  r.modality = text(ds, DCM_Modality);
  r.seriesDescription = decoder.toUtf8(text(ds, DCM_SeriesDescription));
  r.protocolName = decoder.toUtf8(text(ds, DCM_ProtocolName));
  r.bodyPartExamined = text(ds, DCM_BodyPartExamined);
  Sint32 number = 0;
  if (ds.findAndGetSint32(DCM_SeriesNumber, number).good()) r.seriesNumber = static_cast<int>(number);
  r.datasetOffset = metaHeaderEnd(meta, file);
  return r;
}

}  // namespace

ReceivedInstance readReceivedInstance(const fs::path& file, const DatasetLimits& limits) {
  checkDatasetBounds(file, limits);
  ReceivedInstance r;
  callOnStack(parserStackBytes(limits), [&] { r = parse(file); });
  return r;
}

}  // namespace divitor::ingest
