#include "core/dicom/transfer_syntax.h"

#include <mutex>

#include <dcmtk/dcmdata/dccodec.h>
#include <dcmtk/dcmdata/dcrledrg.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <dcmtk/dcmjpeg/djdecode.h>
#include <dcmtk/dcmjpls/djdecode.h>

namespace divitor::dicom {

void registerDcmtkDecoders() {
  static std::once_flag once;
  // Registered for the life of the process: DCMTK's codec list is global and
  // read-locked by every decode, so it is never torn down while a reader may run.
  std::call_once(once, [] {
    DJDecoderRegistration::registerCodecs();
    DJLSDecoderRegistration::registerCodecs();
    DcmRLEDecoderRegistration::registerCodecs();
  });
}

TransferSyntax describeTransferSyntax(const std::string& uid) {
  TransferSyntax syntax;
  syntax.uid = uid;
  const DcmXfer xfer(uid.c_str());
  if (xfer.getXfer() == EXS_Unknown) {
    syntax.name = "unknown transfer syntax";
    return syntax;
  }
  syntax.name = xfer.getXferName();
  if (!xfer.isEncapsulated()) {
    syntax.codec = PixelCodec::Native;
  } else if (xfer.getXfer() == EXS_JPEG2000LosslessOnly || xfer.getXfer() == EXS_JPEG2000) {
    syntax.codec = PixelCodec::Jpeg2000;
  } else if (xfer.getXfer() == EXS_RLELossless) {
    syntax.codec = PixelCodec::Rle;
  } else {
    registerDcmtkDecoders();
    if (DcmCodecList::canChangeCoding(xfer.getXfer(), EXS_LittleEndianExplicit)) syntax.codec = PixelCodec::Dcmtk;
  }
  return syntax;
}

std::string transferSyntaxLabel(const TransferSyntax& syntax) {
  return (syntax.uid.empty() ? std::string("(no UID)") : syntax.uid) + " (" + syntax.name + ")";
}

}  // namespace divitor::dicom
