#include "core/dicom/character_set.h"

#include <dcmtk/dcmdata/dcspchrs.h>

namespace divitor::dicom {

bool isValidUtf8(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t extra = 0;
    unsigned min = 0;
    unsigned code = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1, min = 0x80, code = c & 0x1Fu;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2, min = 0x800, code = c & 0x0Fu;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3, min = 0x10000, code = c & 0x07u;
    } else {
      return false;
    }
    if (i + extra >= s.size()) return false;
    for (size_t k = 1; k <= extra; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return false;
      code = (code << 6) | (cc & 0x3Fu);
    }
    if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return false;
    i += extra + 1;
  }
  return true;
}

std::string latin1ToUtf8(const std::string& s) {
  std::string out;
  out.reserve(s.size() * 2);
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x80) {
      out.push_back(ch);
    } else {
      out.push_back(static_cast<char>(0xC0 | (c >> 6)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    }
  }
  return out;
}

std::string withoutControlCharacters(std::string s) {
  std::erase_if(s, [](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return (c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F;
  });
  return s;
}

namespace {
bool isUtf8Charset(const std::string& cs) { return cs == "ISO_IR 192"; }
bool isAscii(const std::string& s) {
  for (char ch : s)
    if (static_cast<unsigned char>(ch) >= 0x80 || ch == 0x1B) return false;
  return true;
}
}  // namespace

TextDecoder::TextDecoder(const std::string& specificCharacterSet, std::vector<std::string>& warnings)
    : warnings_(warnings) {
  if (specificCharacterSet.empty() || isUtf8Charset(specificCharacterSet)) return;
  auto converter = std::make_unique<DcmSpecificCharacterSet>();
  const OFCondition status = converter->selectCharacterSet(specificCharacterSet.c_str());
  if (status.good()) {
    converter_ = std::move(converter);
  } else {
    warnings_.push_back("character-set: (0008,0005) SpecificCharacterSet '" + specificCharacterSet +
                        "' cannot be converted (" + status.text() + "); text read as ISO 8859-1");
    warnedFallback_ = true;
  }
}

TextDecoder::~TextDecoder() = default;

std::string TextDecoder::toUtf8(const std::string& raw, const char* delimiters) {
  if (isAscii(raw)) return withoutControlCharacters(raw);
  if (converter_) {
    OFString converted;
    if (converter_->convertString(OFString(raw.data(), raw.size()), converted, delimiters).good()) {
      std::string text(converted.c_str(), converted.length());
      if (isValidUtf8(text)) return withoutControlCharacters(text);
    }
  } else if (isValidUtf8(raw)) {
    // UTF-8 declared, or undeclared UTF-8 (a common vendor habit): keep it.
    return withoutControlCharacters(raw);
  }
  if (!warnedFallback_) {
    warnings_.push_back("character-set: text not valid in the declared character set, read as ISO 8859-1");
    warnedFallback_ = true;
  }
  return withoutControlCharacters(latin1ToUtf8(raw));
}

}  // namespace divitor::dicom
