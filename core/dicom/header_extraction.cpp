#include "core/dicom/header_extraction.h"

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcmetinf.h>

#include "core/dicom/character_set.h"
#include "core/dicom/element_values.h"
#include "core/dicom/pixel_layout.h"
#include "core/dicom/plane_geometry.h"
#include "core/dicom/private_elements.h"
#include "core/error/error.h"

namespace divitor::dicom {

namespace {

class TextReader {
 public:
  TextReader(DcmItem& item, TextDecoder& decoder) : item_(item), decoder_(decoder) {}
  std::string text(const DcmTagKey& tag) {
    const auto raw = rawText(item_, tag);
    return raw ? decoder_.toUtf8(*raw) : std::string();
  }
  std::string personName(const DcmTagKey& tag) {
    const auto raw = rawText(item_, tag);
    return raw ? decoder_.toUtf8(*raw, "\\^=") : std::string();
  }

 private:
  DcmItem& item_;
  TextDecoder& decoder_;
};

void readIdentity(DcmDataset& ds, TextReader& t, GenericHeader& h, const std::string& where) {
  h.patient = {t.text(DCM_PatientID), t.personName(DCM_PatientName), t.text(DCM_PatientBirthDate), t.text(DCM_PatientSex)};
  h.study = {t.text(DCM_StudyInstanceUID),  t.text(DCM_StudyID),         t.text(DCM_StudyDate),
             t.text(DCM_StudyTime),         t.text(DCM_StudyDescription), t.text(DCM_AccessionNumber),
             t.personName(DCM_ReferringPhysicianName)};
  h.series.instanceUid = t.text(DCM_SeriesInstanceUID);
  h.series.modality = t.text(DCM_Modality);
  h.series.description = t.text(DCM_SeriesDescription);
  h.series.protocolName = t.text(DCM_ProtocolName);
  h.series.bodyPartExamined = t.text(DCM_BodyPartExamined);
  h.series.date = t.text(DCM_SeriesDate);
  h.series.time = t.text(DCM_SeriesTime);
  if (const auto number = integer(ds, DCM_SeriesNumber, where)) h.series.number = static_cast<int>(*number);
  h.equipment = {t.text(DCM_Manufacturer), t.text(DCM_ManufacturerModelName), t.text(DCM_StationName),
                 t.text(DCM_SoftwareVersions), t.text(DCM_InstitutionName)};
}

Rescale readRescale(DcmItem& item, TextReader& t, const std::string& where) {
  Rescale r;
  const auto slope = firstNumber(item, DCM_RescaleSlope, where);
  const auto intercept = firstNumber(item, DCM_RescaleIntercept, where);
  if (slope && *slope == 0) throwBadInput(where, tagLabel(DCM_RescaleSlope) + ": 0 would erase the image");
  r.present = slope || intercept;
  if (slope) r.slope = *slope;
  if (intercept) r.intercept = *intercept;
  r.type = t.text(DCM_RescaleType);
  return r;
}

Window readWindow(DcmItem& item, const std::string& where) {
  return {firstNumber(item, DCM_WindowCenter, where), firstNumber(item, DCM_WindowWidth, where)};
}

// Values shared by every frame: identity of the instance, encoding, top-level geometry.
InstanceHeader readInstance(DcmFileFormat& file, TextReader& t, const HeaderSource& source,
                            const PixelEncoding& encoding, std::vector<std::string>& warnings) {
  DcmDataset& ds = *file.getDataset();
  InstanceHeader in;
  in.sopInstanceUid = t.text(DCM_SOPInstanceUID);
  in.sopClassUid = t.text(DCM_SOPClassUID);
  // The meta header names the instance too; used only when the dataset does not.
  if (DcmMetaInfo* meta = file.getMetaInfo()) {
    TextDecoder ascii("", warnings);
    TextReader m(*meta, ascii);
    if (in.sopInstanceUid.empty()) in.sopInstanceUid = m.text(DCM_MediaStorageSOPInstanceUID);
    if (in.sopClassUid.empty()) in.sopClassUid = m.text(DCM_MediaStorageSOPClassUID);
  }
  in.transferSyntaxUid = source.transferSyntaxUid;
  in.fileName = source.fileName;
  if (const auto number = integer(ds, DCM_InstanceNumber, source.where)) in.instanceNumber = static_cast<int>(*number);
  in.acquisitionDate = t.text(DCM_AcquisitionDate);
  in.acquisitionTime = t.text(DCM_AcquisitionTime);
  in.contentDate = t.text(DCM_ContentDate);
  in.contentTime = t.text(DCM_ContentTime);
  readPlaneGeometry(ds, in, source.where, warnings);
  in.pixel = encoding;
  in.rescale = readRescale(ds, t, source.where);
  in.window = readWindow(ds, source.where);
  return in;
}

// Enhanced CT: each frame's functional groups override the top-level values.
void applyFunctionalGroups(DcmDataset& ds, InstanceHeader& frame, size_t index, TextDecoder& decoder,
                           const std::string& where, std::vector<std::string>& warnings) {
  DcmItem* shared = sequenceItem(ds, DCM_SharedFunctionalGroupsSequence, 0);
  DcmItem* perFrame = sequenceItem(ds, DCM_PerFrameFunctionalGroupsSequence, index);
  readFunctionalGroupGeometry(perFrame, shared, frame, where, warnings);
  if (DcmItem* pixelValue = functionalGroupMacro(perFrame, shared, DCM_PixelValueTransformationSequence)) {
    TextReader t(*pixelValue, decoder);
    const Rescale r = readRescale(*pixelValue, t, where);
    if (r.present) frame.rescale = r;
  }
  if (DcmItem* voi = functionalGroupMacro(perFrame, shared, DCM_FrameVOILUTSequence)) {
    const Window w = readWindow(*voi, where);
    if (w.center || w.width) frame.window = w;
  }
}

void noteQuirks(const GenericHeader& h, const HeaderSource& source, std::vector<std::string>& warnings) {
  if (source.transferSyntaxDetected)
    warnings.push_back("no-meta-header: " + source.where + ": no (0002,0010) TransferSyntaxUID, read as " +
                       describeTransferSyntax(source.transferSyntaxUid).name);
  const InstanceHeader& first = h.instances.front();
  if (first.pixel.photometric.empty())
    warnings.push_back("no-photometric: " + source.where +
                       ": (0028,0004) PhotometricInterpretation missing, greyscale assumed for decoding");
  if (!first.rescale.present && h.series.modality == "CT")
    warnings.push_back("no-rescale: " + source.where +
                       ": (0028,1052) RescaleIntercept / (0028,1053) RescaleSlope missing, stored values used as HU");
}

}  // namespace

GenericHeader extractHeader(DcmFileFormat& file, const HeaderSource& source, const TransferSyntax& syntax) {
  DcmDataset& ds = *file.getDataset();
  GenericHeader h;
  std::vector<std::string> warnings;
  if (const auto charset = rawText(ds, DCM_SpecificCharacterSet)) h.specificCharacterSet = *charset;
  TextDecoder decoder(h.specificCharacterSet, warnings);
  TextReader t(ds, decoder);
  readIdentity(ds, t, h, source.where);

  const PixelEncoding encoding = readPixelEncoding(ds, source.where);
  const size_t frames = readFrameCount(ds, source.where);
  checkPixelData(ds, encoding, frames, syntax, source.where);

  const InstanceHeader common = readInstance(file, t, source, encoding, warnings);
  const bool enhanced = sequenceLength(ds, DCM_SharedFunctionalGroupsSequence) > 0 ||
                        sequenceLength(ds, DCM_PerFrameFunctionalGroupsSequence) > 0;
  if (enhanced) {
    const unsigned long perFrame = sequenceLength(ds, DCM_PerFrameFunctionalGroupsSequence);
    if (perFrame != 0 && perFrame != frames)
      throwBadInput(source.where, tagLabel(DCM_PerFrameFunctionalGroupsSequence) + ": " + std::to_string(perFrame) +
                                      " items for " + std::to_string(frames) + " frames");
  }
  h.instances.reserve(frames);
  for (size_t i = 0; i < frames; ++i) {
    InstanceHeader frame = common;
    frame.frame = static_cast<int>(i);
    if (enhanced) applyFunctionalGroups(ds, frame, i, decoder, source.where, warnings);
    h.instances.push_back(std::move(frame));
  }
  h.privateElements = readPrivateElements(ds, decoder);
  noteQuirks(h, source, warnings);
  h.warnings = std::move(warnings);
  return h;
}

}  // namespace divitor::dicom
