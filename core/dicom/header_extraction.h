#pragma once
// Normalising one parsed DICOM dataset into a GenericHeader: identity (patient,
// study, series, equipment) as UTF-8, and one InstanceHeader per frame with its
// geometry, pixel encoding, rescale and window. Pixel data is checked for size but
// not read. Every tag that is present but unusable throws BadInput naming it; every
// fallback or quirk becomes a named warning in GenericHeader::warnings.
#include <string>

#include <dcmtk/dcmdata/dcfilefo.h>

#include "core/dicom/generic_header.h"
#include "core/dicom/transfer_syntax.h"

namespace divitor::dicom {

struct HeaderSource {
  std::string where;     // path or buffer name, for messages
  std::string fileName;  // basename recorded in InstanceHeader::fileName ("" for buffers)
  std::string transferSyntaxUid;
  bool transferSyntaxDetected = false;  // no meta header: DCMTK sniffed the encoding
};

GenericHeader extractHeader(DcmFileFormat& file, const HeaderSource& source, const TransferSyntax& syntax);

}  // namespace divitor::dicom
