#include "core/dicom/private_elements.h"

#include <cstdio>

#include <dcmtk/dcmdata/dcelem.h>
#include <dcmtk/dcmdata/dcsequen.h>
#include <dcmtk/dcmdata/dcvr.h>

#include "core/dicom/element_values.h"

namespace divitor::dicom {

namespace {

std::string keyOf(const DcmTagKey& tag) {
  char key[16];
  std::snprintf(key, sizeof key, "%04X,%04X", tag.getGroup(), tag.getElement());
  return key;
}

std::string hexBytes(const Uint8* data, unsigned long length) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(length * 2);
  for (unsigned long i = 0; i < length; ++i) {
    out.push_back(digits[data[i] >> 4]);
    out.push_back(digits[data[i] & 0x0F]);
  }
  return out;
}

std::string valueOf(DcmObject& object, TextDecoder& text) {
  const DcmEVR vr = object.getTag().getEVR();
  if (vr == EVR_SQ) {
    auto& sequence = static_cast<DcmSequenceOfItems&>(object);
    return "(sequence, " + std::to_string(sequence.card()) + " items)";
  }
  if (!object.isLeaf()) return "";
  auto& element = static_cast<DcmElement&>(object);
  const unsigned long length = element.getLengthField();
  if (length == 0) return "";
  if (length > kPrivateValueCap) return "(" + std::to_string(length) + " bytes, not kept)";
  if (vr == EVR_OB || vr == EVR_UN || vr == EVR_UNKNOWN || vr == EVR_UNKNOWN2B) {
    Uint8* data = nullptr;
    if (element.getUint8Array(data).bad() || !data) return "";
    return hexBytes(data, length);
  }
  OFString value;
  if (element.getOFStringArray(value).bad()) return "";
  const std::string raw(value.c_str(), value.length());
  return isStringVr(vr) ? text.toUtf8(raw, vr == EVR_PN ? "\\^=" : "\\") : withoutControlCharacters(raw);
}

}  // namespace

std::map<std::string, std::string> readPrivateElements(DcmItem& dataset, TextDecoder& text) {
  std::map<std::string, std::string> elements;
  for (unsigned long i = 0; i < dataset.card(); ++i) {
    DcmElement* element = dataset.getElement(i);
    if (!element || !element->getTag().isPrivate()) continue;
    elements[keyOf(element->getTag())] = valueOf(*element, text);
  }
  return elements;
}

}  // namespace divitor::dicom
