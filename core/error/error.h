#pragma once
// The one error type of DIVITOR. Every failure that reaches a user names what went
// wrong and where (a file, a DICOM tag, a line, a UID), as "WHERE: WHAT".
#include <stdexcept>
#include <string>

namespace divitor {

enum class ErrorKind {
  BadInput,     // the input is malformed or inconsistent (exit code 1)
  Unsupported,  // well-formed but not something DIVITOR handles, e.g. a transfer syntax (exit 1)
  Io,           // the operating system refused a read or write (exit 1)
  Usage,        // the command line or a call was wrong (exit 2)
  Internal,     // a broken invariant: a bug in DIVITOR
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string where, std::string what);
  ErrorKind kind() const { return kind_; }
  const std::string& where() const { return where_; }
  const std::string& detail() const { return detail_; }

 private:
  ErrorKind kind_;
  std::string where_;
  std::string detail_;
};

[[noreturn]] void throwBadInput(std::string where, std::string what);
[[noreturn]] void throwUnsupported(std::string where, std::string what);
[[noreturn]] void throwIo(std::string where, std::string what);  // appends strerror(errno) when errno is set
[[noreturn]] void throwUsage(std::string what);

const char* kindName(ErrorKind kind);
int exitCode(ErrorKind kind);  // 1 for bad input/unsupported/io, 2 for usage, 3 for internal

}  // namespace divitor
