#pragma once
// Vendor private elements (odd groups) of a dataset's top level, kept verbatim for
// the generic header: key "GGGG,EEEE" (upper-case hex) → value as text. Text VRs are
// converted to UTF-8 (values backslash-separated as in DICOM), binary numbers are
// written as DCMTK prints them, OB/UN bytes as lower-case hex. A value longer than
// kPrivateValueCap bytes is not kept (it is recorded as "(N bytes, not kept)") so a
// vendor blob neither bloats series.xml nor forces a deferred value off the disk;
// a sequence is recorded as "(sequence, N items)".
#include <map>
#include <string>

#include <dcmtk/dcmdata/dcitem.h>

#include "core/dicom/character_set.h"

namespace divitor::dicom {

inline constexpr unsigned long kPrivateValueCap = 4096;

std::map<std::string, std::string> readPrivateElements(DcmItem& dataset, TextDecoder& text);

}  // namespace divitor::dicom
