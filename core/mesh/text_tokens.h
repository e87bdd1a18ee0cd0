#pragma once
// Whitespace-separated tokens with line numbers, for the ASCII STL, PLY and OBJ readers:
// errors read "FILE:LINE: what".
#include <string>
#include <string_view>

namespace divitor::meshio {

class TextTokens {
 public:
  TextTokens(std::string_view text, std::string file, size_t firstLine = 1)
      : text_(text), file_(std::move(file)), line_(firstLine) {}
  // Next token on any line; empty at the end of the text.
  std::string_view next();
  // Next token, which must exist: BadInput "expected <what>" otherwise.
  std::string_view expect(const char* what);
  void expectWord(std::string_view word);
  double number(const char* what);  // finite double
  long long integer(const char* what);
  // Skips the rest of the current line.
  void skipLine();
  // Remaining tokens on the current line only; empty when the line is done.
  std::string_view nextOnLine();
  bool atEnd();
  size_t line() const { return line_; }
  std::string where() const { return file_ + ":" + std::to_string(line_); }
  // The place of the next token (skips the whitespace before it).
  std::string whereNext() {
    skipSpaces(true);
    return where();
  }
  [[noreturn]] void fail(const std::string& what) const;

 private:
  void skipSpaces(bool crossLines);
  std::string_view text_;
  std::string file_;
  size_t pos_ = 0;
  size_t line_;
};

}  // namespace divitor::meshio
