#include "core/dicom/instance_writer.h"

#include <openjpeg.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <system_error>

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcpixel.h>
#include <dcmtk/dcmdata/dcpixseq.h>
#include <dcmtk/dcmdata/dcpxitem.h>
#include <dcmtk/dcmdata/dcrleerg.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmjpeg/djencode.h>
#include <dcmtk/dcmjpeg/djrplol.h>
#include <dcmtk/dcmjpls/djencode.h>
#include <dcmtk/dcmjpls/djrparam.h>

#include "core/error/error.h"

namespace divitor::dicom {

namespace {

struct SyntaxRow {
  WriteSyntax syntax;
  const char* name;
  const char* uid;
  E_TransferSyntax xfer;
};
const SyntaxRow kSyntaxes[] = {
    {WriteSyntax::ImplicitLittle, "implicit-le", UID_LittleEndianImplicitTransferSyntax, EXS_LittleEndianImplicit},
    {WriteSyntax::ExplicitLittle, "explicit-le", UID_LittleEndianExplicitTransferSyntax, EXS_LittleEndianExplicit},
    {WriteSyntax::ExplicitBig, "explicit-be", UID_BigEndianExplicitTransferSyntax, EXS_BigEndianExplicit},
    {WriteSyntax::Deflated, "deflate", UID_DeflatedExplicitVRLittleEndianTransferSyntax, EXS_DeflatedLittleEndianExplicit},
    {WriteSyntax::Rle, "rle", UID_RLELosslessTransferSyntax, EXS_RLELossless},
    {WriteSyntax::JpegLossless, "jpeg-lossless", UID_JPEGProcess14SV1TransferSyntax, EXS_JPEGProcess14SV1},
    {WriteSyntax::JpegLossless57, "jpeg-lossless-57", UID_JPEGProcess14TransferSyntax, EXS_JPEGProcess14},
    {WriteSyntax::JpegLs, "jpeg-ls", UID_JPEGLSLosslessTransferSyntax, EXS_JPEGLSLossless},
    {WriteSyntax::Jpeg2000, "jpeg2000", UID_JPEG2000LosslessOnlyTransferSyntax, EXS_JPEG2000LosslessOnly},
};

const SyntaxRow& rowOf(WriteSyntax syntax) {
  for (const auto& r : kSyntaxes)
    if (r.syntax == syntax) return r;
  return kSyntaxes[1];
}

// DCMTK's codec registry is global; registering once is enough for every thread.
void registerEncoders() {
  static std::once_flag once;
  std::call_once(once, [] {
    DcmRLEEncoderRegistration::registerCodecs();
    DJEncoderRegistration::registerCodecs();
    DJLSEncoderRegistration::registerCodecs();
  });
}

// DS values hold at most 16 characters: the most precise %g form that fits.
std::string formatDs(double v) {
  if (v == 0 || std::fabs(v) < 1e-9) return "0";
  char buf[64];
  for (int precision = 12; precision > 1; --precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strlen(buf) <= 16) return buf;
  }
  std::snprintf(buf, sizeof buf, "%.1g", v);
  return buf;
}

std::string formatDsList(std::initializer_list<double> values) {
  std::string out;
  for (double v : values) {
    if (!out.empty()) out += '\\';
    out += formatDs(v);
  }
  return out;
}

bool isAscii(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) < 0x80; });
}

class DatasetFiller {
 public:
  DatasetFiller(DcmDataset& ds, const std::string& where) : ds_(ds), where_(where) {}
  // Type 1/3 text: written only when known.
  void optional(const DcmTagKey& tag, const std::string& value) {
    if (!value.empty()) required(tag, value);
  }
  // Type 2 text: present even when empty.
  void required(const DcmTagKey& tag, const std::string& value) {
    check(ds_.putAndInsertString(tag, value.c_str()), tag);
  }
  void u16(const DcmTagKey& tag, int value) { check(ds_.putAndInsertUint16(tag, static_cast<Uint16>(value)), tag); }
  void check(const OFCondition& cond, const DcmTagKey& tag) {
    if (cond.bad()) throwInternal(tag.toString().c_str() + std::string(": ") + cond.text());
  }
  [[noreturn]] void throwInternal(const std::string& what) {
    throw Error(ErrorKind::Internal, where_, "DCMTK refused " + what);
  }

 private:
  DcmDataset& ds_;
  const std::string& where_;
};

void fillSeriesParts(DatasetFiller& f, const GenericHeader& h) {
  const std::string texts[] = {h.patient.name, h.study.description, h.series.description, h.series.protocolName,
                               h.equipment.institutionName, h.equipment.stationName, h.study.referringPhysician};
  if (!std::all_of(std::begin(texts), std::end(texts), isAscii)) f.required(DCM_SpecificCharacterSet, "ISO_IR 192");
  f.required(DCM_PatientName, h.patient.name);
  f.required(DCM_PatientID, h.patient.id);
  f.required(DCM_PatientBirthDate, h.patient.birthDate);
  f.required(DCM_PatientSex, h.patient.sex);
  f.required(DCM_StudyInstanceUID, h.study.instanceUid);
  f.required(DCM_StudyID, h.study.id);
  f.required(DCM_StudyDate, h.study.date);
  f.required(DCM_StudyTime, h.study.time);
  f.optional(DCM_StudyDescription, h.study.description);
  f.required(DCM_AccessionNumber, h.study.accessionNumber);
  f.required(DCM_ReferringPhysicianName, h.study.referringPhysician);
  f.required(DCM_SeriesInstanceUID, h.series.instanceUid);
  f.required(DCM_Modality, h.series.modality.empty() ? "CT" : h.series.modality);
  f.optional(DCM_SeriesDescription, h.series.description);
  f.optional(DCM_ProtocolName, h.series.protocolName);
  f.optional(DCM_BodyPartExamined, h.series.bodyPartExamined);
  f.optional(DCM_SeriesDate, h.series.date);
  f.optional(DCM_SeriesTime, h.series.time);
  f.required(DCM_SeriesNumber, h.series.number ? std::to_string(*h.series.number) : "");
  f.required(DCM_Manufacturer, h.equipment.manufacturer);
  f.optional(DCM_ManufacturerModelName, h.equipment.model);
  f.optional(DCM_StationName, h.equipment.stationName);
  f.optional(DCM_SoftwareVersions, h.equipment.softwareVersions);
  f.optional(DCM_InstitutionName, h.equipment.institutionName);
}

void fillInstanceParts(DatasetFiller& f, const InstanceHeader& in, const WriteOptions& options) {
  f.required(DCM_SOPClassUID, in.sopClassUid.empty() ? UID_CTImageStorage : in.sopClassUid);
  f.required(DCM_SOPInstanceUID, in.sopInstanceUid);
  f.required(DCM_ImageType, "ORIGINAL\\PRIMARY\\AXIAL");
  f.required(DCM_InstanceNumber, in.instanceNumber ? std::to_string(*in.instanceNumber) : "");
  f.optional(DCM_AcquisitionDate, in.acquisitionDate);
  f.optional(DCM_AcquisitionTime, in.acquisitionTime);
  f.optional(DCM_ContentDate, in.contentDate);
  f.optional(DCM_ContentTime, in.contentTime);
  f.optional(DCM_FrameOfReferenceUID, options.frameOfReferenceUid);
  if (in.position)
    f.required(options.acrNema ? DCM_RETIRED_ImagePosition : DCM_ImagePositionPatient,
               formatDsList({in.position->x, in.position->y, in.position->z}));
  if (in.orientation) {
    const auto& o = *in.orientation;
    f.required(options.acrNema ? DCM_RETIRED_ImageOrientation : DCM_ImageOrientationPatient,
               formatDsList({o[0], o[1], o[2], o[3], o[4], o[5]}));
  }
  if (in.pixelSpacing) f.required(DCM_PixelSpacing, formatDsList({(*in.pixelSpacing)[0], (*in.pixelSpacing)[1]}));
  if (in.sliceThickness) f.required(DCM_SliceThickness, formatDs(*in.sliceThickness));
  if (in.sliceLocation) f.required(DCM_SliceLocation, formatDs(*in.sliceLocation));
  if (in.gantryTilt) f.required(DCM_GantryDetectorTilt, formatDs(*in.gantryTilt));
  const PixelEncoding& p = in.pixel;
  f.u16(DCM_Rows, p.rows);
  f.u16(DCM_Columns, p.columns);
  f.u16(DCM_SamplesPerPixel, 1);
  f.required(DCM_PhotometricInterpretation, p.photometric.empty() ? "MONOCHROME2" : p.photometric);
  f.u16(DCM_BitsAllocated, 16);
  f.u16(DCM_BitsStored, p.bitsStored);
  f.u16(DCM_HighBit, p.highBit);
  f.u16(DCM_PixelRepresentation, p.isSigned ? 1 : 0);
  f.required(DCM_RescaleIntercept, formatDs(in.rescale.intercept));
  f.required(DCM_RescaleSlope, formatDs(in.rescale.slope));
  f.optional(DCM_RescaleType, in.rescale.type);
  if (in.window.center && in.window.width) {
    f.required(DCM_WindowCenter, formatDs(*in.window.center));
    f.required(DCM_WindowWidth, formatDs(*in.window.width));
  }
}

void checkPreconditions(const InstanceHeader& in, size_t pixelCount, const std::string& where) {
  const PixelEncoding& p = in.pixel;
  if (p.rows <= 0 || p.columns <= 0 || p.rows > 65535 || p.columns > 65535)
    throwBadInput(where, "(0028,0010) Rows / (0028,0011) Columns: " + std::to_string(p.rows) + "x" +
                             std::to_string(p.columns) + " is not a valid image size");
  if (static_cast<size_t>(p.rows) * static_cast<size_t>(p.columns) != pixelCount)
    throwBadInput(where, "pixel count " + std::to_string(pixelCount) + " does not match rows x columns");
  if (p.bitsAllocated != 16 || p.samplesPerPixel != 1)
    throwUnsupported(where, "only 16-bit single-sample pixels are written");
  if (p.bitsStored < 2 || p.bitsStored > 16 || p.highBit != p.bitsStored - 1)
    throwBadInput(where, "(0028,0101) BitsStored " + std::to_string(p.bitsStored) + " / (0028,0102) HighBit " +
                             std::to_string(p.highBit) + " are not a valid pair");
  if (!(in.rescale.slope != 0) || !std::isfinite(in.rescale.slope) || !std::isfinite(in.rescale.intercept))
    throwBadInput(where, "(0028,1053) RescaleSlope must be finite and non-zero");
}

// HU → stored values through the inverse rescale; every value must fit bitsStored.
std::vector<Uint16> storedValues(const InstanceHeader& in, std::span<const int16_t> hu, const std::string& where) {
  const PixelEncoding& p = in.pixel;
  const long lo = p.isSigned ? -(1L << (p.bitsStored - 1)) : 0;
  const long hi = p.isSigned ? (1L << (p.bitsStored - 1)) - 1 : (1L << p.bitsStored) - 1;
  const unsigned long mask = (1UL << p.bitsStored) - 1;
  std::vector<Uint16> out(hu.size());
  for (size_t i = 0; i < hu.size(); ++i) {
    const long s = std::lround((hu[i] - in.rescale.intercept) / in.rescale.slope);
    if (s < lo || s > hi)
      throwBadInput(where, "HU " + std::to_string(hu[i]) + " maps to stored value " + std::to_string(s) +
                               " outside the " + std::to_string(p.bitsStored) + "-bit range");
    // Signed values are written two's complement within bitsStored, sign-extended to 16 bits.
    const unsigned long u = static_cast<unsigned long>(s) & mask;
    out[i] = static_cast<Uint16>(p.isSigned && s < 0 ? (u | (~mask & 0xFFFFUL)) : u);
  }
  return out;
}

// OpenJPEG writes its codestream through callbacks; this keeps it in memory.
struct MemoryStream {
  std::vector<uint8_t> bytes;
  size_t position = 0;
};

OPJ_SIZE_T memoryWrite(void* buffer, OPJ_SIZE_T n, void* user) {
  auto* m = static_cast<MemoryStream*>(user);
  if (m->position + n > m->bytes.size()) m->bytes.resize(m->position + n);
  std::memcpy(m->bytes.data() + m->position, buffer, n);
  m->position += n;
  return n;
}
OPJ_OFF_T memorySkip(OPJ_OFF_T n, void* user) {
  auto* m = static_cast<MemoryStream*>(user);
  if (n < 0 && static_cast<size_t>(-n) > m->position) return -1;
  m->position = static_cast<size_t>(static_cast<OPJ_OFF_T>(m->position) + n);
  if (m->position > m->bytes.size()) m->bytes.resize(m->position);
  return n;
}
OPJ_BOOL memorySeek(OPJ_OFF_T pos, void* user) {
  auto* m = static_cast<MemoryStream*>(user);
  if (pos < 0) return OPJ_FALSE;
  m->position = static_cast<size_t>(pos);
  if (m->position > m->bytes.size()) m->bytes.resize(m->position);
  return OPJ_TRUE;
}

// Lossless JPEG 2000 (reversible 5/3 wavelet, one layer, no rate limit) J2K codestream.
std::vector<uint8_t> encodeJpeg2000(const PixelEncoding& p, const std::vector<Uint16>& stored, const std::string& where) {
  opj_cparameters_t params;
  opj_set_default_encoder_parameters(&params);
  params.tcp_numlayers = 1;
  params.tcp_rates[0] = 0;
  params.cp_disto_alloc = 1;
  params.irreversible = 0;
  while (params.numresolution > 1 && (std::min(p.rows, p.columns) >> (params.numresolution - 1)) < 1)
    --params.numresolution;

  opj_image_cmptparm_t cmpt;
  std::memset(&cmpt, 0, sizeof cmpt);
  cmpt.dx = cmpt.dy = 1;
  cmpt.w = static_cast<OPJ_UINT32>(p.columns);
  cmpt.h = static_cast<OPJ_UINT32>(p.rows);
  cmpt.prec = static_cast<OPJ_UINT32>(p.bitsStored);
  cmpt.sgnd = p.isSigned ? 1 : 0;
  std::unique_ptr<opj_image_t, void (*)(opj_image_t*)> image(opj_image_create(1, &cmpt, OPJ_CLRSPC_GRAY),
                                                              opj_image_destroy);
  if (!image) throw Error(ErrorKind::Internal, where, "OpenJPEG could not allocate the image");
  image->x0 = image->y0 = 0;
  image->x1 = cmpt.w;
  image->y1 = cmpt.h;
  for (size_t i = 0; i < stored.size(); ++i)
    image->comps[0].data[i] = p.isSigned ? static_cast<OPJ_INT32>(static_cast<int16_t>(stored[i])) : stored[i];

  std::unique_ptr<opj_codec_t, void (*)(opj_codec_t*)> codec(opj_create_compress(OPJ_CODEC_J2K), opj_destroy_codec);
  MemoryStream out;
  std::unique_ptr<opj_stream_t, void (*)(opj_stream_t*)> stream(opj_stream_create(OPJ_J2K_STREAM_CHUNK_SIZE, OPJ_FALSE),
                                                                 opj_stream_destroy);
  if (!codec || !stream) throw Error(ErrorKind::Internal, where, "OpenJPEG could not create the encoder");
  opj_stream_set_write_function(stream.get(), memoryWrite);
  opj_stream_set_skip_function(stream.get(), memorySkip);
  opj_stream_set_seek_function(stream.get(), memorySeek);
  opj_stream_set_user_data(stream.get(), &out, nullptr);
  const bool ok = opj_setup_encoder(codec.get(), &params, image.get()) &&
                  opj_start_compress(codec.get(), image.get(), stream.get()) && opj_encode(codec.get(), stream.get()) &&
                  opj_end_compress(codec.get(), stream.get());
  if (!ok) throw Error(ErrorKind::Internal, where, "OpenJPEG failed to encode the frame");
  return out.bytes;
}

// One frame as an encapsulated pixel sequence: empty basic offset table, one fragment
// padded to even length as Part 5 requires.
void putEncapsulatedFrame(DcmDataset& ds, std::vector<uint8_t> frame, E_TransferSyntax xfer, const std::string& where) {
  if (frame.size() % 2) frame.push_back(0);
  auto* sequence = new DcmPixelSequence(DcmTag(DCM_PixelData, EVR_OB));
  sequence->insert(new DcmPixelItem(DcmTag(DCM_Item, EVR_OB)));
  auto* fragment = new DcmPixelItem(DcmTag(DCM_Item, EVR_OB));
  if (fragment->putUint8Array(frame.data(), static_cast<unsigned long>(frame.size())).bad()) {
    delete fragment;
    delete sequence;
    throw Error(ErrorKind::Internal, where, "DCMTK refused the JPEG 2000 fragment");
  }
  sequence->insert(fragment);
  auto* pixelData = new DcmPixelData(DCM_PixelData);
  pixelData->setVR(EVR_OB);
  pixelData->putOriginalRepresentation(xfer, nullptr, sequence);
  if (ds.insert(pixelData, true).bad()) {
    delete pixelData;
    throw Error(ErrorKind::Internal, where, "DCMTK refused the pixel data");
  }
}

void putNativePixels(DcmDataset& ds, const std::vector<Uint16>& stored, const std::string& where) {
  auto* pixelData = new DcmPixelData(DCM_PixelData);
  pixelData->setVR(EVR_OW);
  if (pixelData->putUint16Array(stored.data(), static_cast<unsigned long>(stored.size())).bad() ||
      ds.insert(pixelData, true).bad()) {
    delete pixelData;
    throw Error(ErrorKind::Internal, where, "DCMTK refused the pixel data");
  }
}

// DCMTK's JPEG-LS encoder pads an odd-length frame with an uninitialised byte after the
// EOI marker: zero it, so that one seed always gives the same bytes.
void zeroPaddingAfterEndOfImage(DcmDataset& ds, E_TransferSyntax xfer) {
  DcmElement* element = nullptr;
  if (ds.findAndGetElement(DCM_PixelData, element).bad()) return;
  auto* pixelData = dynamic_cast<DcmPixelData*>(element);
  if (!pixelData) return;
  E_TransferSyntax current = EXS_Unknown;
  const DcmRepresentationParameter* param = nullptr;
  pixelData->getCurrentRepresentationKey(current, param);
  DcmPixelSequence* sequence = nullptr;
  if (current != xfer || pixelData->getEncapsulatedRepresentation(xfer, param, sequence).bad() || !sequence) return;
  for (unsigned long i = 1; i < sequence->card(); ++i) {
    DcmPixelItem* item = nullptr;
    Uint8* bytes = nullptr;
    if (sequence->getItem(item, i).bad() || item->getUint8Array(bytes).bad() || !bytes) continue;
    const Uint32 n = item->getLength();
    if (n >= 3 && bytes[n - 3] == 0xFF && bytes[n - 2] == 0xD9) bytes[n - 1] = 0;
  }
}

// Compresses the native pixel data with DCMTK's registered encoders.
void compressWithDcmtk(DcmDataset& ds, WriteSyntax syntax, E_TransferSyntax xfer, const std::string& where) {
  registerEncoders();
  OFCondition cond;
  if (syntax == WriteSyntax::JpegLossless57) {
    DJ_RPLossless param(6, 0);
    cond = ds.chooseRepresentation(xfer, &param);
  } else if (syntax == WriteSyntax::JpegLossless) {
    DJ_RPLossless param(1, 0);
    cond = ds.chooseRepresentation(xfer, &param);
  } else if (syntax == WriteSyntax::JpegLs) {
    DJLSRepresentationParameter param(0, OFTrue);
    cond = ds.chooseRepresentation(xfer, &param);
  } else {
    cond = ds.chooseRepresentation(xfer, nullptr);
  }
  if (cond.bad() || !ds.canWriteXfer(xfer))
    throw Error(ErrorKind::Internal, where,
                std::string("DCMTK could not encode the pixel data as ") + rowOf(syntax).uid + ": " + cond.text());
  zeroPaddingAfterEndOfImage(ds, xfer);
}

std::filesystem::path temporaryPath(const std::filesystem::path& path) {
  auto tmp = path;
  tmp.replace_filename("." + path.filename().string() + ".tmp");
  return tmp;
}

}  // namespace

const char* writeSyntaxName(WriteSyntax syntax) { return rowOf(syntax).name; }
const char* writeSyntaxUid(WriteSyntax syntax) { return rowOf(syntax).uid; }

std::vector<std::string> writeSyntaxNames() {
  std::vector<std::string> names;
  for (const auto& r : kSyntaxes) names.emplace_back(r.name);
  return names;
}

WriteSyntax writeSyntaxFromName(const std::string& name) {
  for (const auto& r : kSyntaxes)
    if (name == r.name) return r.syntax;
  std::string valid;
  for (const auto& n : writeSyntaxNames()) valid += (valid.empty() ? "" : ", ") + n;
  throwUsage("unknown transfer syntax '" + name + "' (valid: " + valid + ")");
}

void writeInstance(const std::filesystem::path& path, const GenericHeader& series, const InstanceHeader& instance,
                   std::span<const int16_t> hu, const WriteOptions& options) {
  const std::string where = path.string();
  checkPreconditions(instance, hu.size(), where);
  const std::vector<Uint16> stored = storedValues(instance, hu, where);

  DcmFileFormat file;
  DcmDataset& ds = *file.getDataset();
  DatasetFiller filler(ds, where);
  fillSeriesParts(filler, series);
  fillInstanceParts(filler, instance, options);

  const SyntaxRow& row = rowOf(options.acrNema ? WriteSyntax::ImplicitLittle : options.syntax);
  if (!options.acrNema && row.syntax == WriteSyntax::Jpeg2000) {
    putEncapsulatedFrame(ds, encodeJpeg2000(instance.pixel, stored, where), row.xfer, where);
  } else {
    putNativePixels(ds, stored, where);
    if (!options.acrNema && DcmXfer(row.xfer).isEncapsulated()) compressWithDcmtk(ds, row.syntax, row.xfer, where);
  }

  const auto tmp = temporaryPath(path);
  const OFCondition cond =
      options.acrNema ? ds.saveFile(tmp.c_str(), EXS_LittleEndianImplicit, EET_ExplicitLength)
                      : file.saveFile(tmp.c_str(), row.xfer, EET_ExplicitLength, EGL_recalcGL, EPD_noChange, 0, 0,
                                      EWM_createNewMeta);
  if (cond.bad()) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throwIo(where, std::string("cannot write: ") + cond.text());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throwIo(where, "cannot rename the temporary file into place");
  }
}

}  // namespace divitor::dicom
