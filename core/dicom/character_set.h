#pragma once
// Text of a dataset converted to UTF-8 from its SpecificCharacterSet (0008,0005),
// through DCMTK's DcmSpecificCharacterSet (iconv in Debian's build). A value that
// cannot be converted (unknown character set, bytes illegal in it) is decoded as
// ISO 8859-1, which accepts every byte, and a warning says so: text is never dropped.
#include <memory>
#include <string>
#include <vector>

class DcmSpecificCharacterSet;

namespace divitor::dicom {

class TextDecoder {
 public:
  // specificCharacterSet: the raw (0008,0005) value, backslash-separated; "" = default repertoire.
  TextDecoder(const std::string& specificCharacterSet, std::vector<std::string>& warnings);
  ~TextDecoder();
  TextDecoder(const TextDecoder&) = delete;
  TextDecoder& operator=(const TextDecoder&) = delete;

  // delimiters: characters that reset ISO 2022 code extensions ("\\^=" for PN, "\\" otherwise).
  std::string toUtf8(const std::string& raw, const char* delimiters = "\\");

 private:
  std::unique_ptr<DcmSpecificCharacterSet> converter_;  // null: default repertoire or UTF-8
  std::vector<std::string>& warnings_;
  bool warnedFallback_ = false;
};

bool isValidUtf8(const std::string& s);
std::string latin1ToUtf8(const std::string& s);
// Removes C0 control characters other than TAB, LF, CR (they cannot live in XML).
std::string withoutControlCharacters(std::string s);

}  // namespace divitor::dicom
