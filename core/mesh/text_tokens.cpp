#include "core/mesh/text_tokens.h"

#include <charconv>
#include <cmath>

#include "core/error/error.h"

namespace divitor::meshio {

namespace {
bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
}  // namespace

void TextTokens::skipSpaces(bool crossLines) {
  while (pos_ < text_.size() && isSpace(text_[pos_])) {
    if (text_[pos_] == '\n') {
      if (!crossLines) return;
      ++line_;
    }
    ++pos_;
  }
}

std::string_view TextTokens::next() {
  skipSpaces(true);
  const size_t start = pos_;
  while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
  return text_.substr(start, pos_ - start);
}

std::string_view TextTokens::nextOnLine() {
  skipSpaces(false);
  const size_t start = pos_;
  while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
  return text_.substr(start, pos_ - start);
}

bool TextTokens::atEnd() {
  skipSpaces(true);
  return pos_ >= text_.size();
}

void TextTokens::skipLine() {
  while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
}

void TextTokens::fail(const std::string& what) const { throwBadInput(where(), what); }

std::string_view TextTokens::expect(const char* what) {
  const std::string_view t = next();
  if (t.empty()) fail(std::string("unexpected end of file, expected ") + what);
  return t;
}

void TextTokens::expectWord(std::string_view word) {
  const std::string_view t = next();
  if (t.empty()) fail("unexpected end of file, expected '" + std::string(word) + "'");
  if (t != word) fail("expected '" + std::string(word) + "', found '" + std::string(t.substr(0, 40)) + "'");
}

double TextTokens::number(const char* what) {
  std::string_view t = expect(what);
  if (t.size() > 1 && t[0] == '+') t.remove_prefix(1);  // some exporters write "+1.0e+00"
  double v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size())
    fail(std::string(what) + ": '" + std::string(t.substr(0, 40)) + "' is not a number");
  if (!std::isfinite(v)) fail(std::string(what) + ": '" + std::string(t.substr(0, 40)) + "' is not finite");
  return v;
}

long long TextTokens::integer(const char* what) {
  const std::string_view t = expect(what);
  long long v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size())
    fail(std::string(what) + ": '" + std::string(t.substr(0, 40)) + "' is not a whole number");
  return v;
}

}  // namespace divitor::meshio
