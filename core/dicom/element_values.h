#pragma once
// Typed reads of DICOM element values with the validation the normaliser needs: a
// value that is absent or empty is std::nullopt; a value that is present but cannot
// be what its tag says (a DS that is not a number, a US with the wrong VR) throws
// BadInput "WHERE: (gggg,eeee) Keyword: ...". Numbers are parsed here, not by DCMTK,
// so that exponent forms ("-01.024000E+03") pass and garbage ("1A") is refused.
#include <optional>
#include <string>
#include <vector>

#include <dcmtk/dcmdata/dcitem.h>
#include <dcmtk/dcmdata/dctagkey.h>
#include <dcmtk/dcmdata/dcvr.h>

namespace divitor::dicom {

// Whether elements of this VR hold text (the string VRs: AE AS CS DA DS DT IS LO LT PN SH
// ST TM UC UI UR UT).
bool isStringVr(DcmEVR vr);

// "(0028,0010) Rows" for error messages and warnings.
std::string tagLabel(const DcmTagKey& tag);

// The raw text of a string element (all values, backslash-separated), without
// DCMTK's padding; nullopt when absent or empty. Not yet converted to UTF-8.
std::optional<std::string> rawText(DcmItem& item, const DcmTagKey& tag);

// All values of a DS/IS/FD/FL element as doubles; each must be a finite number.
std::optional<std::vector<double>> numbers(DcmItem& item, const DcmTagKey& tag, const std::string& where);
// The first value only (e.g. a two-valued WindowCenter).
std::optional<double> firstNumber(DcmItem& item, const DcmTagKey& tag, const std::string& where);

// An IS value or a US/SS/UL/SL element as an integer (first value).
std::optional<long> integer(DcmItem& item, const DcmTagKey& tag, const std::string& where);

// An item of a sequence, nullptr when the sequence or the item is absent.
DcmItem* sequenceItem(DcmItem& item, const DcmTagKey& sequence, unsigned long index);
// The number of items, 0 when absent.
unsigned long sequenceLength(DcmItem& item, const DcmTagKey& sequence);

}  // namespace divitor::dicom
