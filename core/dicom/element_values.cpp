#include "core/dicom/element_values.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcelem.h>
#include <dcmtk/dcmdata/dcsequen.h>
#include <dcmtk/dcmdata/dctag.h>

#include "core/error/error.h"

namespace divitor::dicom {

namespace {

std::string trimmed(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> splitValues(const std::string& s) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t end = s.find('\\', start);
    parts.push_back(trimmed(s.substr(start, end == std::string::npos ? std::string::npos : end - start)));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

std::optional<double> parseNumber(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (*begin == '+') ++begin;  // DS allows a leading '+', from_chars does not
  double value = 0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

DcmElement* findElement(DcmItem& item, const DcmTagKey& tag) {
  DcmElement* element = nullptr;
  if (item.findAndGetElement(tag, element, OFFalse).bad()) return nullptr;
  return element;
}


bool isBinaryNumberVr(DcmEVR vr) {
  switch (vr) {
    case EVR_US: case EVR_SS: case EVR_UL: case EVR_SL: case EVR_FL: case EVR_FD: case EVR_xs:
      return true;
    default:
      return false;
  }
}

}  // namespace

bool isStringVr(DcmEVR vr) {
  switch (vr) {
    case EVR_AE: case EVR_AS: case EVR_CS: case EVR_DA: case EVR_DS: case EVR_DT: case EVR_IS:
    case EVR_LO: case EVR_LT: case EVR_PN: case EVR_SH: case EVR_ST: case EVR_TM: case EVR_UC:
    case EVR_UI: case EVR_UR: case EVR_UT:
      return true;
    default:
      return false;
  }
}

std::string tagLabel(const DcmTagKey& tag) {
  char code[16];
  std::snprintf(code, sizeof code, "(%04X,%04X)", tag.getGroup(), tag.getElement());
  DcmTag full(tag);
  const char* name = full.getTagName();
  if (!name || std::string(name) == DcmTag_ERROR_TagName) return code;
  return std::string(code) + " " + name;
}

std::optional<std::string> rawText(DcmItem& item, const DcmTagKey& tag) {
  DcmElement* element = findElement(item, tag);
  if (!element || element->getLength() == 0) return std::nullopt;
  OFString value;
  if (element->getOFStringArray(value).bad()) return std::nullopt;
  std::string text(value.c_str(), value.length());
  // DCMTK strips the standard padding; a stray NUL from a careless writer is cut here.
  if (const auto nul = text.find('\0'); nul != std::string::npos) text.resize(nul);
  text = trimmed(text);
  if (text.empty()) return std::nullopt;
  return text;
}

std::optional<std::vector<double>> numbers(DcmItem& item, const DcmTagKey& tag, const std::string& where) {
  DcmElement* element = findElement(item, tag);
  if (!element || element->getLength() == 0) return std::nullopt;
  const DcmEVR vr = element->getTag().getEVR();
  std::vector<double> values;
  if (isBinaryNumberVr(vr)) {
    const unsigned long count = element->getVM();
    for (unsigned long i = 0; i < count; ++i) {
      Float64 f = 0;
      if (element->getFloat64(f, i).good()) {
        values.push_back(f);
        continue;
      }
      OFString s;
      if (element->getOFString(s, i).bad()) throwBadInput(where, tagLabel(tag) + ": value " + std::to_string(i + 1) + " cannot be read");
      const auto v = parseNumber(s.c_str());
      if (!v) throwBadInput(where, tagLabel(tag) + ": '" + std::string(s.c_str()) + "' is not a number");
      values.push_back(*v);
    }
  } else if (isStringVr(vr) || vr == EVR_UN) {
    const auto text = rawText(item, tag);
    if (!text) return std::nullopt;
    for (const auto& part : splitValues(*text)) {
      const auto v = parseNumber(part);
      if (!v) throwBadInput(where, tagLabel(tag) + ": '" + *text + "' is not a list of finite numbers");
      values.push_back(*v);
    }
  } else {
    throwBadInput(where, tagLabel(tag) + ": has VR " + DcmVR(vr).getVRName() + ", not a number");
  }
  for (double v : values)
    if (!std::isfinite(v)) throwBadInput(where, tagLabel(tag) + ": value is not finite");
  if (values.empty()) return std::nullopt;
  return values;
}

std::optional<double> firstNumber(DcmItem& item, const DcmTagKey& tag, const std::string& where) {
  const auto values = numbers(item, tag, where);
  if (!values) return std::nullopt;
  return values->front();
}

std::optional<long> integer(DcmItem& item, const DcmTagKey& tag, const std::string& where) {
  const auto value = firstNumber(item, tag, where);
  if (!value) return std::nullopt;
  if (*value != std::floor(*value) || std::fabs(*value) > 2147483647.0)
    throwBadInput(where, tagLabel(tag) + ": " + std::to_string(*value) + " is not an integer");
  return static_cast<long>(*value);
}

DcmItem* sequenceItem(DcmItem& item, const DcmTagKey& sequence, unsigned long index) {
  DcmItem* found = nullptr;
  if (item.findAndGetSequenceItem(sequence, found, static_cast<signed long>(index), OFFalse).bad()) return nullptr;
  return found;
}

unsigned long sequenceLength(DcmItem& item, const DcmTagKey& sequence) {
  DcmSequenceOfItems* seq = nullptr;
  if (item.findAndGetSequence(sequence, seq, OFFalse).bad() || !seq) return 0;
  return seq->card();
}

}  // namespace divitor::dicom
